#include "eigengrasp/core/termination.hpp"

#include <cmath>
#include <limits>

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

TerminationCondition TerminationCondition::settle(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds))
    throw Error(ErrorCode::InvalidArgument, "termination", "settle time must be a finite number of seconds ≥ 0");
  using clock = std::chrono::steady_clock;
  const auto wait = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(seconds));
  // The deadline, set by the first call that sees a solution (the searches ask from several threads).
  auto deadline = std::make_shared<std::atomic<clock::rep>>(std::numeric_limits<clock::rep>::max());
  return TerminationCondition([deadline, wait](const Progress& p) {
    if (p.solutions < 1) return StopReason::None;
    const clock::time_point now = clock::now();
    clock::rep unset = std::numeric_limits<clock::rep>::max();
    deadline->compare_exchange_strong(unset, (now + wait).time_since_epoch().count());
    return now.time_since_epoch().count() >= deadline->load() ? StopReason::Time : StopReason::None;
  });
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
