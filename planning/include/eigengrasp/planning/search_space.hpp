#pragma once
/// \file search_space.hpp
/// The planner's variables (eq. 4): b eigengrasp amplitudes a₁…a_b, then the wrist pose in the object
/// frame as an approach: the approach point (x, y, z), the approach direction (polar θ ∈ [0, π],
/// azimuth φ ∈ [−π, π), circular) and the roll ψ ∈ [−π, π), circular, about that direction.
///
///   T_object_approach = Trans(x, y, z) · Rz(φ) · Ry(θ) · Rz(ψ),  T_object_palm = T_object_approach · T_palm_approach⁻¹
///
/// so the hand's approach axis (z) points along (sinθ cosφ, sinθ sinφ, cosθ).
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "eigengrasp/core/mesh.hpp"
#include "eigengrasp/hand/hand_model.hpp"
#include "eigengrasp/planning/annealing.hpp"

namespace eigengrasp {

/// How far from its target a targeted variable may be searched: the trust region is (1 − σ)·H about the
/// target, H by the variable's kind. At σ = 1 it is the target alone; at σ = 0 it is H, still narrower
/// than the whole range for the wrist. Inside it the neighbours follow the paper's eqs. 6–8 with the
/// region as the variable's range. docs/ONLINE.md ("What σ means") gives the reasons for the defaults.
struct TrustRegion {
  double amplitude = 0.5;                   ///< × the amplitude's range: σ = 0 spans a full range about the target
  double position = 0.10;                   ///< m, each of x, y, z
  double angle = std::numbers::pi / 3.0;    ///< rad, each of θ, φ, ψ: GraspIt!'s on-line approach space (wrist ±π/3)
};

/// How far a grasp is from the operator's intent (a field is NaN when its variables have no target).
/// The searched pre-grasp is compared with the targets: closing then moves the palm only along its
/// approach direction, which GraspIt!'s on-line planner ignores too (`outside_approach`).
struct IntentDistance {
  std::vector<double> variable;  ///< |value − target| / range per search variable (circular: the short way round)
  double orientation = std::numeric_limits<double>::quiet_NaN();  ///< rad: palm vs target palm, when θ, φ, ψ all have targets
  /// m: the pre-grasp palm's origin vs the target palm's when all six wrist variables have targets; the
  /// approach points' distance when only x, y, z have.
  double position = std::numeric_limits<double>::quiet_NaN();
  /// GraspIt!'s distanceOutsideApproach of the closed palm from the target palm (all six wrist targets):
  /// max(angle / 45°, |Δ across the target's approach direction| / 50 mm); ≤ 1 is what its on-line
  /// planner offers the operator.
  double outside_approach = std::numeric_limits<double>::quiet_NaN();
  /// max over targeted variables of |value − target| / trust-region half-width: ≤ 1 answers the intent
  /// (0 with no target; ∞ where a σ = 1 target is missed).
  double worst = 0.0;
  bool answers = true;  ///< worst ≤ 1: every targeted variable within its trust region
};

/// GraspIt!'s OnLinePlanner::distanceOutsideApproach between two approach frames (palm pose ·
/// T_palm_approach): max(angle / 45°, |Δ across `target`'s approach direction| / 50 mm); motion along
/// the approach is ignored. ≤ 1 is what its on-line planner offers the operator.
double distanceOutsideApproach(const Transform& T_object_approach_target, const Transform& T_object_approach);

class GraspSearchSpace {
public:
  /// \param object_bounds the object's bounds in its frame; the approach point ranges over them grown by
  ///        `margin` (m) on every side.
  GraspSearchSpace(const HandModel& hand, const Bounds& object_bounds, double margin = 0.05);

  const std::vector<SearchVariable>& variables() const { return variables_; }
  std::vector<SearchVariable>& variables() { return variables_; }
  int amplitudeCount() const { return amplitudes_; }
  /// Index of a variable by name: "a1".."ab" (or the eigengrasp's own name), "x", "y", "z", "theta",
  /// "phi", "roll". Throws InvalidArgument naming the known variables.
  int index(const std::string& name) const;
  /// Sets an operator target (section III-B) and its trust region (TrustRegion). Throws on an unknown
  /// name, a value outside the variable's range, or σ ∉ [0, 1].
  void setTarget(const std::string& name, double value, double confidence);
  void clearTargets();
  bool hasTargets() const;
  /// The trust regions of targets set from now on (and of those set already).
  void setTrustRegion(const TrustRegion& region);
  const TrustRegion& trustRegion() const { return region_; }

  /// The distance of a grasp to the current targets: `searched` are its search variables,
  /// T_object_palm_closed its closed palm pose.
  IntentDistance distanceToIntent(const std::vector<double>& searched, const Transform& T_object_palm_closed,
                                  const Transform& T_palm_approach) const;
  /// The palm pose the wrist targets describe (untargeted wrist variables at their current values).
  Transform targetPalm(const Transform& T_palm_approach) const;

  Eigen::VectorXd amplitudes(const std::vector<double>& values) const;
  Transform T_object_palm(const std::vector<double>& values, const Transform& T_palm_approach) const;
  /// The wrist variables (x, y, z, θ, φ, ψ) of a palm pose, the inverse of T_object_palm.
  std::vector<double> wristValues(const Transform& T_object_palm, const Transform& T_palm_approach) const;
  std::vector<double> values() const;
  void setValues(const std::vector<double>& values);

private:
  double reachOf(std::size_t i, double confidence) const;
  TrustRegion region_;
  std::vector<SearchVariable> variables_;
  std::vector<std::string> aliases_;  ///< the eigengrasps' own names, by index
  int amplitudes_ = 0;
};

}  // namespace eigengrasp
