#include "eigengrasp/core/termination.hpp"

#include <cmath>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

const char* toString(StopReason r) {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::Time: return "time";
    case StopReason::Steps: return "steps";
    case StopReason::Solutions: return "solutions";
    case StopReason::Cancelled: return "cancelled";
    case StopReason::Other: return "other";
  }
  return "?";
}

TerminationCondition TerminationCondition::when(std::function<bool(const Progress&)> fires) {
  return TerminationCondition([f = std::move(fires)](const Progress& p) { return f(p) ? StopReason::Other : StopReason::None; });
}

TerminationCondition TerminationCondition::never() {
  return TerminationCondition([](const Progress&) { return StopReason::None; });
}

TerminationCondition TerminationCondition::timeBudget(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds))
    throw Error(ErrorCode::InvalidArgument, "termination", "time budget must be a finite number of seconds ≥ 0");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                                 std::chrono::duration<double>(seconds));
  return TerminationCondition([deadline](const Progress&) { return std::chrono::steady_clock::now() >= deadline ? StopReason::Time : StopReason::None; });
}

TerminationCondition TerminationCondition::stepLimit(long steps) {
  return TerminationCondition([steps](const Progress& p) { return p.steps >= steps ? StopReason::Steps : StopReason::None; });
}

TerminationCondition TerminationCondition::solutions(int count) {
  return TerminationCondition([count](const Progress& p) { return p.solutions >= count ? StopReason::Solutions : StopReason::None; });
}

TerminationCondition TerminationCondition::cancelled(std::shared_ptr<const std::atomic<bool>> flag) {
  return TerminationCondition(
      [flag = std::move(flag)](const Progress&) { return flag->load(std::memory_order_relaxed) ? StopReason::Cancelled : StopReason::None; });
}

}  // namespace eigengrasp
