#pragma once
/// \file search_space.hpp
/// The planner's variables (eq. 4): b eigengrasp amplitudes a₁…a_b, then the wrist pose in the object
/// frame as an approach: the approach point (x, y, z), the approach direction (polar θ ∈ [0, π],
/// azimuth φ ∈ [−π, π), circular) and the roll ψ ∈ [−π, π), circular, about that direction.
///
///   T_object_approach = Trans(x, y, z) · Rz(φ) · Ry(θ) · Rz(ψ),  T_object_palm = T_object_approach · T_palm_approach⁻¹
///
/// so the hand's approach axis (z) points along (sinθ cosφ, sinθ sinφ, cosθ).
#include <string>
#include <vector>

#include "eigengrasp/core/mesh.hpp"
#include "eigengrasp/hand/hand_model.hpp"
#include "eigengrasp/planning/annealing.hpp"

namespace eigengrasp {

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
  /// Sets an operator target (section III-B). Throws on an unknown name, a value outside the variable's
  /// range, or σ ∉ [0, 1].
  void setTarget(const std::string& name, double value, double confidence);
  void clearTargets();

  Eigen::VectorXd amplitudes(const std::vector<double>& values) const;
  Transform T_object_palm(const std::vector<double>& values, const Transform& T_palm_approach) const;
  /// The wrist variables (x, y, z, θ, φ, ψ) of a palm pose, the inverse of T_object_palm.
  std::vector<double> wristValues(const Transform& T_object_palm, const Transform& T_palm_approach) const;
  std::vector<double> values() const;
  void setValues(const std::vector<double>& values);

private:
  std::vector<SearchVariable> variables_;
  std::vector<std::string> aliases_;  ///< the eigengrasps' own names, by index
  int amplitudes_ = 0;
};

}  // namespace eigengrasp
