#pragma once
/// \file termination.hpp
/// When a search stops, as in OMPL: a time budget, a step limit, the first solution, or an external
/// cancel. Conditions compose with `||`; every search takes one (the planner, IK, OMPL's reach, the
/// reachability ranking and the pipelines' stages), so nothing loops forever. A condition says *why* it
/// fired (`StopReason`), so a search's status can tell a cancel from a spent budget without text.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>

namespace eigengrasp {

/// Why a termination condition fired (None: it has not).
enum class StopReason { None, Time, Steps, Solutions, Cancelled, Other };
const char* toString(StopReason reason);

class TerminationCondition {
public:
  /// Progress a search reports to its condition. What a step is belongs to the search: an annealing
  /// step, an IK iteration, an OMPL planner iteration, a grasp tried.
  struct Progress {
    long steps = 0;
    int solutions = 0;
  };
  using Predicate = std::function<StopReason(const Progress&)>;

  /// A condition from a predicate that says why it fires (StopReason::None: go on).
  explicit TerminationCondition(Predicate predicate) : predicate_(std::move(predicate)) {}
  /// A condition from a plain yes/no predicate (its reason is StopReason::Other).
  static TerminationCondition when(std::function<bool(const Progress&)> fires);

  bool operator()(const Progress& p) const { return predicate_(p) != StopReason::None; }
  StopReason why(const Progress& p) const { return predicate_(p); }

  /// Never fires (a search bounded by its own limits).
  static TerminationCondition never();
  /// Stops once `seconds` have passed since this condition was made. Throws on a negative or NaN budget.
  static TerminationCondition timeBudget(double seconds);
  static TerminationCondition stepLimit(long steps);
  static TerminationCondition solutions(int count);  ///< stops after `count` solutions (1: the first)
  /// Stops `seconds` after it first sees a solution (an anytime search's "a little more for a better
  /// one"); its reason is Time. Throws on a negative or NaN time.
  static TerminationCondition settle(double seconds);
  /// Stops when the flag becomes true (set from another thread).
  static TerminationCondition cancelled(std::shared_ptr<const std::atomic<bool>> flag);

  /// Fires when either does; the reason is the first's when both do.
  friend TerminationCondition operator||(TerminationCondition a, TerminationCondition b) {
    return TerminationCondition([a = std::move(a), b = std::move(b)](const Progress& p) {
      const StopReason r = a.why(p);
      return r != StopReason::None ? r : b.why(p);
    });
  }

private:
  Predicate predicate_;
};

}  // namespace eigengrasp
