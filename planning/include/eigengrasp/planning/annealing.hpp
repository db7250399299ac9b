#pragma once
/// \file annealing.hpp
/// Ingber's very fast simulated re-annealing as the paper uses it (section III-A/B, eqs. 5–8), with
/// GraspIt!'s parameter sets. Everything here is free of hands and geometry: variables, the generating
/// function, the target/confidence sampler, the cooling schedule and the acceptance rule.
#include <random>
#include <string>
#include <vector>

namespace eigengrasp {

/// Ingber's generating function y(u, T) = sgn(u)·T·((1 + 1/T)^|u| − 1), u ∈ [−1, 1] → y ∈ [−1, 1] (eq. 5).
double generatingFunction(double u, double temperature);
/// Its exact inverse: u = sgn(y)·ln(1 + |y|/T) / ln(1 + 1/T).
double generatingFunctionInverse(double y, double temperature);
/// CDF of y when u ~ U[−1, 1]: F(y) = ½ + ½·sgn(y)·ln(1 + |y|/T) / ln(1 + 1/T), for the statistical tests.
double generatingFunctionCdf(double y, double temperature);

/// An operator's wish for one variable: a target value and a confidence σ ∈ [0, 1] (section III-B).
struct VariableTarget {
  bool active = false;
  double value = 0.0;
  double confidence = 0.0;
  /// Half-width of the trust region about the target that the search keeps to, in the variable's units
  /// (GraspSearchSpace sets it to (1 − σ)·H for the variable's kind, docs/ONLINE.md). ≤ 0 with σ < 1,
  /// or wider than the range: the whole range, the paper's eqs. 7–8 alone.
  double reach = 0.0;
};

/// One search variable: an eigengrasp amplitude or a wrist-pose coordinate.
struct SearchVariable {
  std::string name;
  double min = 0.0;
  double max = 1.0;
  /// Scale of one jump: α' = α + y·jump. The paper's eq. 6 uses (max − min), the default (jump ≤ 0);
  /// GraspIt! uses a smaller max jump. σ = 1 reaches any target in one step only with the full range.
  double jump = 0.0;
  bool circular = false;  ///< wraps around (angles such as a roll)
  bool fixed = false;     ///< not searched: keeps its value
  double value = 0.0;
  VariableTarget target;

  double range() const { return max - min; }
  /// True when a target confines the search to its trust region [target − reach, target + reach].
  bool confined() const { return target.active && target.reach > 0.0 && 2.0 * target.reach < range(); }
  /// The bounds the search keeps to: the trust region (held inside [min, max], except that a circular
  /// variable's region may run past them, unwrapped about the target) or the whole range.
  double lower() const;
  double upper() const;
  /// Scale of one jump: the trust region's width when confined (so eqs. 6–8 act within it), else
  /// `jump` if set, else the range.
  double jumpScale() const { return confined() ? upper() - lower() : jump > 0.0 ? jump : max - min; }
  /// Whether a value lies in the search bounds (circular: after unwrapping about the target).
  bool inBounds(double x) const;
  /// A value held into the search bounds (the trust region when confined; the target at σ = 1); a
  /// circular variable's comes back wrapped into [min, max).
  double held(double x) const;
};

/// Draws α' for one variable at neighbour temperature T (eqs. 6–8). Without a target u ~ U[−1, 1];
/// with one, u ~ N(u_t, 1 − σ) truncated to [−1, 1] where u_t = y⁻¹(target_jmp), and eq. 7's range is
/// the trust region's width when the target confines the variable. σ = 1 returns the target (the
/// paper's one-step jump). Results outside the search bounds are redrawn a bounded number of times,
/// then clamped (unconfined circular variables wrap), so it never loops forever (GraspIt! issue #131).
double sampleNeighbor(const SearchVariable& var, double temperature, std::mt19937_64& rng);

/// GraspIt!'s annealing parameters (graspit.md §1.2). T(k) = T0·exp(−c·k^(1/d)).
struct AnnealingParams {
  double YC = 7.0;        ///< neighbour schedule constant c
  double HC = 7.0;        ///< acceptance schedule constant c
  double YDIMS = 8.0;     ///< neighbour schedule dimension d
  double HDIMS = 8.0;     ///< acceptance schedule dimension d
  double NBR_ADJ = 1.0;   ///< multiplies the neighbour temperature
  double ERR_ADJ = 1e-6;  ///< multiplies energies in the acceptance test
  double T0 = 1e6;
  double K0 = 30000;      ///< starting step

  static AnnealingParams graspitDefault();  ///< ANNEAL_DEFAULT
  static AnnealingParams loop();            ///< ANNEAL_LOOP
  static AnnealingParams modified();        ///< ANNEAL_MODIFIED
  static AnnealingParams strict();          ///< ANNEAL_STRICT
  static AnnealingParams online();          ///< ANNEAL_ONLINE
  /// A named set: "default", "loop", "modified", "strict", "online". Throws InvalidArgument otherwise.
  static AnnealingParams named(const std::string& set);
  /// Sets one parameter by name (YC, HC, YDIMS, HDIMS, NBR_ADJ, ERR_ADJ, T0, K0). Throws on an unknown
  /// name or a value out of its domain.
  void set(const std::string& name, double value);
  static const std::vector<std::string>& parameterNames();

  /// T0·exp(−c·k^(1/d)).
  static double cooling(double T0, double c, double k, double d);
  double neighborTemperature(double k) const { return cooling(T0, YC, k, YDIMS) * NBR_ADJ; }
  double acceptanceTemperature(double k) const { return cooling(T0, HC, k, HDIMS); }
  /// Metropolis: 1 if E_new < E_old, else exp(ERR_ADJ·(E_old − E_new)/T_h).
  double acceptanceProbability(double e_old, double e_new, double k) const;
};

}  // namespace eigengrasp
