#include "gibbsflock/memory_budget.hpp"

#include <sstream>
#include <stdexcept>

namespace gibbsflock {

std::string MemoryBudget::configure_error(int members, int64_t pair_entries, bool filter, bool current_input) const {
  const double pair = mib(pair_entries);
  const double scratch = mib(int64_t{capacity_} * candidate_doubles(members + 1));
  if (!(pair + scratch > limit_mib_)) return "";
  std::ostringstream msg;
  msg << "the sampler offers up to " << capacity_ << " candidates per robot"
      << (filter ? " (one more with the safety filter)" : "") << ": ";
  if (pair_entries > 0)
    msg << "one pair matrix of " << capacity_ << " x " << (current_input ? 1 : capacity_) << " doubles takes " << pair
        << " MiB and ";
  msg << "the candidate buffers for cliques of up to " << members << " member(s) take " << scratch
      << " MiB, more than inference.memory_mib (" << limit_mib_
      << " MiB); use fewer candidates (k_theta, k_phi, n_u) or raise inference.memory_mib";
  return msg.str();
}

void MemoryBudget::over(int c, int64_t pairs, double need) const {
  std::ostringstream msg;
  msg << "the clique of " << c << " members";
  if (pairs >= 0) msg << " (" << pairs << " pairs within r_s)";
  msg << " needs " << (pairs == -2 ? "at least " : "") << need << " MiB for its "
      << (pairs >= 0 ? "pair matrices and candidate buffers" : "candidate buffers") << ", more than inference.memory_mib ("
      << limit_mib_ << " MiB); use fewer candidates or raise inference.memory_mib";
  throw std::runtime_error(msg.str());
}

}  // namespace gibbsflock
