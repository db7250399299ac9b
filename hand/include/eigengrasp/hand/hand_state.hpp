#pragma once
/// \file hand_state.hpp
/// The mutable state of one hand (configuration, wrist pose, link poses): one per thread.
#include "eigengrasp/hand/hand_model.hpp"

namespace eigengrasp {

class HandState {
public:
  explicit HandState(const HandModel& model);

  const HandModel& model() const { return *model_; }
  /// Sets all tree DOFs (clamped to limits) and recomputes link poses.
  void setConfiguration(const Eigen::VectorXd& tree_q);
  void setPosture(const Eigen::VectorXd& posture);
  void setAmplitudes(const Eigen::VectorXd& amplitudes);
  /// Places the palm in the world.
  void setPalmPose(const Transform& T_world_palm);
  /// Amplitudes and palm pose at once: one forward-kinematics pass instead of two (the planner's step).
  void setAmplitudesAndPalmPose(const Eigen::VectorXd& amplitudes, const Transform& T_world_palm);

  const Eigen::VectorXd& configuration() const { return q_; }
  const Transform& T_world_palm() const { return T_world_palm_; }
  /// World pose of a link (valid after any setter).
  const Transform& T_world_link(int link) const { return T_world_link_[link]; }
  /// World position and normal of a virtual contact.
  Vec3 contactPosition(int contact) const;
  Vec3 contactNormal(int contact) const;

private:
  void update();
  const HandModel* model_;
  Eigen::VectorXd q_;
  KinematicData data_;
  Transform T_world_palm_{Transform::Identity()};
  std::vector<Transform> T_world_link_;
};

}  // namespace eigengrasp
