// The (theta, phi, magnitude) grid of candidate controls of the paper's
// eq. (19), shared by the samplers `uniform` and `heuristic_cone`.
//
// Directions e(theta, phi) = [cos phi cos theta, cos phi sin theta, sin phi],
// theta = k1 2pi/k_theta, phi = k2 2pi/k_phi, k1 in [0, k_theta), k2 in [0, k_phi).
// The grid repeats directions (the poles for every theta; phi beyond pi/2 gives
// the direction of pi - phi at theta + pi); only the first occurrence in grid
// order (k2 outer, k1 inner) is kept. Magnitudes u_max/n_u, ..., u_max.
#pragma once
#include <vector>

#include "gibbsflock/bind.hpp"

namespace gibbsflock {

// Distinct unit directions of the grid, in grid order, first occurrence kept.
std::vector<Vec3> grid_directions(int k_theta, int k_phi);

// The grid's parameters, declared at a sampler's top level with
// fields_of(&Sampler::grid_).
struct ControlGrid {
  int k_theta = 12;
  int k_phi = 12;
  int n_u = 2;
  bool include_zero = false;

  static const ParamBindings<ControlGrid>& bindings();
  std::vector<Vec3> directions() const { return grid_directions(k_theta, k_phi); }
};

}  // namespace gibbsflock
