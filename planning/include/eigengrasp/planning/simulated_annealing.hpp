#pragma once
/// \file simulated_annealing.hpp
/// One annealing chain: every variable moves at once (graspit.md §1.5), Metropolis acceptance on the
/// acceptance temperature, and the step k always advances, so a chain stuck among illegal states still
/// cools and ends (GraspIt! does not advance k then, the hang of its issue #131).
///
/// Legality is checked only for a neighbour the Metropolis test would accept: a rejected neighbour is
/// kept out whether legal or not, so the chain is the same as checking every neighbour, at a fraction
/// of the cost (most neighbours are rejected once the chain cools).
#include <functional>
#include <random>
#include <vector>

#include "eigengrasp/planning/annealing.hpp"

namespace eigengrasp {

class SimulatedAnnealing {
public:
  enum class Outcome { Jump, Keep, Illegal };
  /// The energy of a candidate (the variable values); called first.
  using Energy = std::function<double(const std::vector<double>& values)>;
  /// Whether that same candidate is legal; called only if the Metropolis test accepts it.
  using Legal = std::function<bool(const std::vector<double>& values)>;

  SimulatedAnnealing(const AnnealingParams& params, std::uint64_t seed);

  /// One step from `variables` (whose values are the current state, of energy `energy`). On Jump the
  /// values and energy are replaced by the neighbour's.
  Outcome iterate(std::vector<SearchVariable>& variables, double& energy, const Energy& energy_of, const Legal& legal);
  /// Back to the start of the schedule (re-annealing).
  void restart() { k_ = params_.K0; }
  double step() const { return k_; }
  const AnnealingParams& params() const { return params_; }
  std::mt19937_64& rng() { return rng_; }

private:
  AnnealingParams params_;
  std::mt19937_64 rng_;
  double k_;
  std::vector<double> candidate_;
};

}  // namespace eigengrasp
