#pragma once
/// \file arm_model.hpp
/// An arm with a hand mounted on its flange, as one kinematic tree: the arm's joints first (tree DOFs
/// 0 … armDofs()−1, in the URDF's order), then the hand's. Loaded from datasets/arms/<name>/arm.yaml
/// (format in docs/FORMATS.md): the arm's URDF, MoveIt's SRDF (disabled collision pairs, named states),
/// the base and flange links, the home state, and the hand with its mount transform.
///
/// Immutable after load and shared; per-query state (KinematicData) belongs to the caller.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "eigengrasp/core/kinematic_tree.hpp"
#include "eigengrasp/hand/hand_model.hpp"

namespace eigengrasp {

class ArmModel {
public:
  /// Loads an arm.yaml. `hand` overrides the file's hand (a name under datasets/hands or a hand.yaml);
  /// `T_flange_palm` overrides its mount. Throws Error naming the file and the problem (a malformed URDF
  /// or SRDF, an unknown link, a hand link named like an arm link, a home outside the limits, …).
  static ArmModel load(const std::filesystem::path& arm_yaml, const std::string& hand = "",
                       const std::optional<Transform>& T_flange_palm = std::nullopt);

  const std::string& name() const { return name_; }
  const KinematicTree& tree() const { return tree_; }
  const HandModel& hand() const { return *hand_; }
  std::shared_ptr<const HandModel> handPtr() const { return hand_; }

  int armDofs() const { return arm_dofs_; }
  int baseLink() const { return base_link_; }
  int flangeLink() const { return flange_link_; }
  int palmLink() const { return palm_link_; }  ///< the hand's palm, in the combined tree
  const Transform& T_flange_palm() const { return T_flange_palm_; }
  /// The hand's approach frame in its palm frame (z: the direction the hand moves to reach an object).
  const Transform& T_palm_approach() const { return hand_->T_palm_approach(); }
  /// Combined-tree links that belong to the hand.
  const std::vector<int>& handLinks() const { return hand_links_; }
  bool isHandLink(int link) const { return link >= first_hand_link_; }

  /// Link pairs never checked against each other: the SRDF's, adjacent links, every hand–hand pair, the
  /// hand against the flange and its parent link; sorted (a < b).
  const std::vector<std::pair<int, int>>& disabledPairs() const { return disabled_; }
  bool pairDisabled(int a, int b) const;

  /// Names of the arm's joints, in DOF order.
  std::vector<std::string> armJointNames() const;
  /// Speed limit per tree DOF: arm.yaml's `velocity_limits` for the arm where given (the maker's), else
  /// the URDF's velocity, 1 rad/s where none is given; rad/s or m/s.
  const Eigen::VectorXd& velocityLimits() const { return velocity_; }
  /// Acceleration limit per tree DOF: arm.yaml's `acceleration_limits` for the arm (the maker's figures),
  /// 5 × the speed limit per second elsewhere; rad/s² or m/s².
  const Eigen::VectorXd& accelerationLimits() const { return acceleration_; }
  /// Home: the arm at its home state, the hand at its open posture (full tree configuration).
  const Eigen::VectorXd& home() const { return home_; }
  /// The SRDF's named arm states (group_state), arm DOFs only.
  const std::vector<std::pair<std::string, Eigen::VectorXd>>& namedStates() const { return named_; }

  /// A full tree configuration: arm joints (size armDofs()) and a hand posture (size hand().postureSize()).
  Eigen::VectorXd configuration(const Eigen::VectorXd& arm_q, const Eigen::VectorXd& hand_posture) const;
  /// The arm part of a full configuration.
  Eigen::VectorXd armPart(const Eigen::VectorXd& q) const { return q.head(arm_dofs_); }
  /// An upper bound on the palm's distance from the base link's origin over every configuration: the
  /// joint offsets along the chain at full length, m. A goal farther than this cannot be reached.
  double reach() const { return reach_; }
  /// How far the open hand extends from its palm (its links' bounding spheres), m: an object farther
  /// than reach() + handExtent() from the base cannot be touched.
  double handExtent() const { return hand_extent_; }
  /// The shoulder, base frame: the origin of the link the arm's second joint moves, at home (for a 6- or
  /// 7-joint arm, the point its reach swings about; the base's origin for a one-joint arm), m.
  const Vec3& shoulder() const { return shoulder_; }
  /// The palm in the base frame for a full configuration.
  Transform T_base_palm(const Eigen::VectorXd& q, KinematicData& data) const;

private:
  static ArmModel loadChecked(const std::filesystem::path& arm_yaml, const std::string& hand, const std::optional<Transform>& T_flange_palm);
  std::string name_;
  KinematicTree tree_;
  std::shared_ptr<const HandModel> hand_;
  double reach_ = 0.0, hand_extent_ = 0.0;
  Vec3 shoulder_{Vec3::Zero()};
  int arm_dofs_ = 0, base_link_ = -1, flange_link_ = -1, palm_link_ = -1, first_hand_link_ = 0;
  Transform T_flange_palm_{Transform::Identity()};
  std::vector<int> hand_links_;
  std::vector<std::pair<int, int>> disabled_;
  Eigen::VectorXd velocity_, acceleration_, home_;
  std::vector<std::pair<std::string, Eigen::VectorXd>> named_;
};

}  // namespace eigengrasp
