#pragma once
/// \file hand_model.hpp
/// A hand: its kinematic tree, palm and approach frame, virtual contacts, eigengrasps and closing
/// direction, loaded from datasets/hands/<name>/hand.yaml (format in docs/FORMATS.md).
///
/// The model is immutable and shared; per-thread mutable state lives in HandState.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/core/kinematic_tree.hpp"
#include "eigengrasp/hand/eigengrasp_subspace.hpp"

namespace eigengrasp {

/// A pre-specified contact location on a link (GraspIt!'s virtual contact); normal points outward.
struct VirtualContact {
  int link = -1;
  Vec3 position{Vec3::Zero()};  ///< link frame, m
  Vec3 normal{Vec3::UnitZ()};   ///< link frame, unit, outward
  double mu = 0.5;              ///< Coulomb friction coefficient
  /// Edges of the linearised friction cone in the potential-quality energy (GraspIt!'s virtual-contact
  /// files give each contact its own; 8 is its PointContact's count). hand.yaml `edges`.
  int cone_edges = 8;
  /// Soft-finger torsional friction γ of its link, m (HandModel::linkTorsion; 0: a point contact).
  double torsion = 0.0;
};

/// Points and a bounding sphere of one link's collision geometry, in the link frame.
struct LinkGeometry {
  std::shared_ptr<const Mesh> collision;  ///< all collision shapes merged (null if the link has none)
  std::shared_ptr<const Mesh> visual;     ///< all visual shapes merged (falls back to collision)
  Vec3 visual_rgb{0.8, 0.7, 0.6};
  std::vector<Vec3> samples;  ///< surface points used for distance queries, grouped by cluster
  /// A second level of bounding spheres: cluster c holds samples [cluster_begin[c], cluster_begin[c+1]).
  std::vector<Vec3> cluster_center;
  std::vector<double> cluster_radius;
  std::vector<int> cluster_begin;
  Vec3 sphere_center{Vec3::Zero()};
  double sphere_radius = 0.0;
  /// Every point of the collision surface lies within this distance of a sample (the farthest vertex from
  /// its nearest sample plus the longest edge): if every sample is farther than this from another surface,
  /// the two surfaces cannot cross.
  double cover_radius = 0.0;
};

/// Two virtual contacts that face each other across a parallel jaw: on links of separate branches (neither
/// is the other's ancestor), moved by one closing DOF, their normals opposed (cos < −0.7) at the open posture.
struct JawPair {
  int contact_a = -1, contact_b = -1;  ///< indices into HandModel::contacts()
  int dof = -1;                        ///< the closing tree DOF that moves both
  Vec3 axis{Vec3::UnitY()};            ///< unit, palm frame, from a's contact to b's at the open posture
  double opening = 0.0;                ///< m: the contacts' distance at the open posture
  Vec3 center{Vec3::Zero()};           ///< palm frame, m: the contacts' midpoint at the open posture
};

class HandModel {
 public:
  /// Loads a hand.yaml. Throws Error naming the file and the problem.
  static HandModel load(const std::filesystem::path& yaml_path);

  const std::string& name() const { return name_; }
  const std::filesystem::path& source() const { return source_; }
  const KinematicTree& tree() const { return tree_; }
  int palmLink() const { return palm_link_; }
  /// Approach frame in the palm frame: origin at the reference point, z along the approach direction.
  const Transform& T_palm_approach() const { return T_palm_approach_; }
  const std::vector<VirtualContact>& contacts() const { return contacts_; }
  const EigengraspSubspace& eigengrasps() const { return subspace_; }
  /// The joints the posture vector (and the eigengrasps) range over, in order.
  const std::vector<std::string>& postureJoints() const { return posture_joints_; }
  int postureSize() const { return static_cast<int>(posture_dofs_.size()); }
  /// Tree DOF of each posture joint.
  const std::vector<int>& postureDofs() const { return posture_dofs_; }
  /// Auto-grasp closing direction in posture space (rad per unit step), size postureSize().
  const Eigen::VectorXd& closingDirection() const { return closing_; }
  const std::vector<LinkGeometry>& linkGeometry() const { return link_geometry_; }
  /// A link's soft-finger torsional friction γ, m: its contacts resist a moment about their normal of up
  /// to γ × normal force (hand.yaml `soft_contacts`; 0: point contacts, GraspIt!'s PointContact).
  double linkTorsion(int link) const;
  /// Whether any link makes soft contacts (the potential-quality energy then works in the 6-D wrench space).
  bool hasSoftContacts() const;
  /// The parallel jaws (empty for hands whose fingers have DOFs of their own): the closing centres such a
  /// gripper on the object, and the planner seeds its roll across the object's narrow side.
  const std::vector<JawPair>& jawPairs() const { return jaw_pairs_; }

  /// Tree configuration (all DOFs) for a posture; joints outside the posture keep their rest value.
  /// Clamped to joint limits.
  Eigen::VectorXd treeConfiguration(const Eigen::VectorXd& posture) const;
  /// The tree's root in the palm's frame at a tree configuration (where the hand description's frame
  /// stands when the palm is placed).
  Transform T_palm_root(const Eigen::VectorXd& tree_configuration) const;
  /// Posture for amplitudes (eq. 2), clamped to joint limits. Throws on a wrong size or NaN.
  Eigen::VectorXd postureFromAmplitudes(const Eigen::VectorXd& amplitudes) const;
  /// Posture part of a tree configuration.
  Eigen::VectorXd postureOf(const Eigen::VectorXd& tree_q) const;
  /// The fully open posture: every closing joint at the limit it closes away from, the rest at the
  /// eigengrasp origin (clamped). A safe start for auto-grasp.
  Eigen::VectorXd openPosture() const;
  /// Closing direction as a tree-DOF velocity.
  Eigen::VectorXd treeClosingDirection() const;

 private:
  static HandModel loadChecked(const std::filesystem::path& yaml_path);
  void findJawPairs();
  std::string name_;
  std::filesystem::path source_;
  KinematicTree tree_;
  int palm_link_ = -1;
  Transform T_palm_approach_{Transform::Identity()};
  std::vector<VirtualContact> contacts_;
  EigengraspSubspace subspace_;
  std::vector<std::string> posture_joints_;
  std::vector<int> posture_dofs_;
  Eigen::VectorXd rest_q_;
  Eigen::VectorXd closing_;
  std::vector<LinkGeometry> link_geometry_;
  std::vector<double> link_torsion_;  // per tree link
  std::vector<JawPair> jaw_pairs_;
};

}  // namespace eigengrasp
