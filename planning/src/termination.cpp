#include "eigengrasp/planning/termination.hpp"

#include <cmath>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

TerminationCondition TerminationCondition::timeBudget(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds))
    throw Error(ErrorCode::InvalidArgument, "termination", "time budget must be a finite number of seconds ≥ 0");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                                 std::chrono::duration<double>(seconds));
  return TerminationCondition([deadline](const Progress&) { return std::chrono::steady_clock::now() >= deadline; });
}

TerminationCondition TerminationCondition::stepLimit(long steps) {
  return TerminationCondition([steps](const Progress& p) { return p.steps >= steps; });
}

TerminationCondition TerminationCondition::solutions(int count) {
  return TerminationCondition([count](const Progress& p) { return p.solutions >= count; });
}

TerminationCondition TerminationCondition::cancelled(std::shared_ptr<const std::atomic<bool>> flag) {
  return TerminationCondition([flag = std::move(flag)](const Progress&) { return flag->load(std::memory_order_relaxed); });
}

}  // namespace eigengrasp
