#pragma once
/// \file termination.hpp
/// When a search stops, as in OMPL: a time budget, a step limit, the first solution, or an external
/// cancel. Conditions compose with `||`; every search takes one, so nothing loops forever.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>

namespace eigengrasp {

class TerminationCondition {
public:
  /// Progress a search reports to its condition.
  struct Progress {
    long steps = 0;
    int solutions = 0;
  };
  using Predicate = std::function<bool(const Progress&)>;

  explicit TerminationCondition(Predicate predicate) : predicate_(std::move(predicate)) {}
  bool operator()(const Progress& p) const { return predicate_(p); }

  /// Stops once `seconds` have passed since this condition was made. Throws on a negative or NaN budget.
  static TerminationCondition timeBudget(double seconds);
  static TerminationCondition stepLimit(long steps);
  static TerminationCondition solutions(int count);  ///< stops after `count` solutions (1: the first)
  /// Stops when the flag becomes true (set from another thread).
  static TerminationCondition cancelled(std::shared_ptr<const std::atomic<bool>> flag);

  friend TerminationCondition operator||(TerminationCondition a, TerminationCondition b) {
    return TerminationCondition([a = std::move(a), b = std::move(b)](const Progress& p) { return a(p) || b(p); });
  }

private:
  Predicate predicate_;
};

}  // namespace eigengrasp
