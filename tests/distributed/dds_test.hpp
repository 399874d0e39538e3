// Shared by the distributed tests: every test runs on loopback with the shipped
// configuration (framework/dds/loopback.xml) and its own DDS domain id, so that
// tests running at the same time do not hear each other.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/plugin_test.hpp"

namespace gibbsflock::testing::dds {

inline const std::string kSrc = GIBBSFLOCK_SOURCE_DIR;
inline const std::string kDoors = kSrc + "/scenarios/doors.yaml";
inline const std::string kLoopback = kSrc + "/framework/dds/loopback.xml";

inline std::string read(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline nlohmann::json metrics(const std::string& dir) { return nlohmann::json::parse(read(dir + "/metrics.json")); }

// `gibbsflock launch SCENE --transport dds` on a domain, with the shipped loopback configuration.
inline int launch(const std::string& args, int domain, std::string* out) {
  return run_cli("launch " + args + " --transport dds --domain " + std::to_string(domain) + " --dds-config " + kLoopback +
                     " --quiet --force",
                 out);
}

struct Row {
  double t;
  int id;
  double p[3], v[3];
};
// trajectory.csv: t, group, id, px, py, pz, vx, vy, vz, ...
inline std::vector<Row> trajectory(const std::string& dir) {
  std::istringstream in(read(dir + "/trajectory.csv"));
  std::string line;
  std::getline(in, line);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string f;
    std::vector<std::string> c;
    while (std::getline(ls, f, ',')) c.push_back(f);
    if (c.size() < 9) continue;
    Row r{};
    r.t = std::stod(c[0]);
    r.id = std::stoi(c[2]);
    for (int a = 0; a < 3; ++a) {
      r.p[a] = std::stod(c[3 + a]);
      r.v[a] = std::stod(c[6 + a]);
    }
    rows.push_back(r);
  }
  return rows;
}

}  // namespace gibbsflock::testing::dds
