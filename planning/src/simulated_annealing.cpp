#include "eigengrasp/planning/simulated_annealing.hpp"

namespace eigengrasp {

SimulatedAnnealing::SimulatedAnnealing(const AnnealingParams& params, std::uint64_t seed)
    : params_(params), rng_(seed), k_(params.K0) {}

SimulatedAnnealing::Outcome SimulatedAnnealing::iterate(std::vector<SearchVariable>& vars, double& energy,
                                                        const Energy& energy_of, const Legal& legal) {
  const double T_y = params_.neighborTemperature(k_);
  candidate_.resize(vars.size());
  for (std::size_t i = 0; i < vars.size(); ++i) candidate_[i] = sampleNeighbor(vars[i], T_y, rng_);  // eqs. 5–8
  const double e = energy_of(candidate_);
  const double k = k_;
  k_ += 1.0;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (params_.acceptanceProbability(energy, e, k) <= u(rng_)) return Outcome::Keep;
  if (!legal(candidate_)) return Outcome::Illegal;
  for (std::size_t i = 0; i < vars.size(); ++i) vars[i].value = candidate_[i];
  energy = e;
  return Outcome::Jump;
}

}  // namespace eigengrasp
