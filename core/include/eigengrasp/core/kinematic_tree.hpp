#pragma once
/// \file kinematic_tree.hpp
/// A tree of links joined by revolute, prismatic and fixed joints, with mimic (coupled) joints.
///
/// Model/Data split as in Pinocchio: KinematicTree is immutable after finalize(); KinematicData is the
/// preallocated workspace that forwardKinematics() fills. q holds the independent DOFs only (not mimics).
#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/core/mesh.hpp"

namespace eigengrasp {

enum class JointType { Fixed, Revolute, Prismatic };
const char* toString(JointType type);

/// A shape attached to a link.
struct Geometry {
  Transform T_link_geometry{Transform::Identity()};
  std::shared_ptr<const Mesh> mesh;
  Vec3 rgb{0.7, 0.7, 0.7};
};

struct Link {
  std::string name;
  int parent_joint = -1;  ///< -1 for the root
  std::vector<Geometry> visuals;
  std::vector<Geometry> collisions;
};

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;
  int child_link = -1;
  /// T_parent_child(q) = T_parent_joint · motion(axis, value) · T_joint_child.
  Transform T_parent_joint{Transform::Identity()};
  Transform T_joint_child{Transform::Identity()};  ///< identity for URDF; MJCF joint anchors use it
  Vec3 axis{Vec3::UnitZ()};                        ///< unit, joint frame
  double lower = 0.0;                              ///< rad or m
  double upper = 0.0;
  double velocity = 0.0;  ///< speed limit, rad/s or m/s (URDF <limit velocity>); 0: none given
  /// Mimic: value = multiplier · value(mimic_joint) + offset (URDF <mimic>, MJCF joint equality/tendon).
  std::string mimic_joint;
  double multiplier = 1.0;
  double offset = 0.0;
};

/// How a joint's value follows q after finalize(): value = multiplier·q[dof] + offset (dof = -1: fixed).
struct JointDrive {
  int dof = -1;
  double multiplier = 1.0;
  double offset = 0.0;
};

struct KinematicData {
  std::vector<Transform> T_root_link;  ///< one per link, root frame
};

class KinematicTree {
 public:
  /// Adds a link; returns its index. Names must be unique.
  int addLink(Link link);
  /// Adds a joint between two existing links (by index).
  int addJoint(Joint joint);
  /// Checks the structure (one root, no cycles, resolvable mimics, sane limits) and assigns DOFs.
  /// `source` names the file in error messages.
  void finalize(const std::string& source);

  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const JointDrive& drive(int joint) const { return drives_[joint]; }
  int root() const { return root_; }
  int numDofs() const { return static_cast<int>(dof_joints_.size()); }
  /// The joint an independent DOF belongs to.
  int dofJoint(int dof) const { return dof_joints_[dof]; }
  const std::string& dofName(int dof) const { return joints_[dof_joints_[dof]].name; }
  int linkIndex(const std::string& name) const;                  ///< -1 if absent
  int jointIndex(const std::string& name) const;                 ///< -1 if absent
  int dofIndex(const std::string& joint_name) const;             ///< -1 if absent or not independent
  const Eigen::VectorXd& lowerLimits() const { return lower_; }  ///< per DOF, rad or m
  const Eigen::VectorXd& upperLimits() const { return upper_; }
  /// q clamped into the joint limits.
  Eigen::VectorXd clamp(const Eigen::VectorXd& q) const;
  /// The link a link hangs from (-1 for the root).
  int parentLink(int link) const {
    const int j = links_[static_cast<std::size_t>(link)].parent_joint;
    return j < 0 ? -1 : joints_[static_cast<std::size_t>(j)].parent_link;
  }
  /// Whether `ancestor` is `link` or one of the links it hangs from.
  bool isAncestor(int ancestor, int link) const {
    for (int x = link; x >= 0; x = parentLink(x))
      if (x == ancestor) return true;
    return false;
  }
  /// Whether `link` is `to` or hangs from it through fixed joints only (one rigid body with it).
  bool fixedTo(int link, int to) const {
    for (int x = link; x >= 0; x = parentLink(x)) {
      if (x == to) return true;
      const int j = links_[static_cast<std::size_t>(x)].parent_joint;
      if (j < 0 || joints_[static_cast<std::size_t>(j)].type != JointType::Fixed) return false;
    }
    return false;
  }
  /// The DOFs whose motion moves a link (its ancestors' drives), sorted.
  const std::vector<int>& dofsMovingLink(int link) const { return link_dofs_[link]; }

  /// A joint's value (rad / m) for the independent DOFs q: multiplier × q[dof] + offset (a joint
  /// without a DOF: its offset).
  double jointValue(int joint, const Eigen::VectorXd& q) const {
    const JointDrive& d = drives_[static_cast<std::size_t>(joint)];
    return d.dof < 0 ? d.offset : d.multiplier * q[d.dof] + d.offset;
  }
  KinematicData makeData() const;
  /// Fills data.T_root_link. \param q independent DOFs (size numDofs()), rad / m.
  void forwardKinematics(const Eigen::VectorXd& q, KinematicData& data) const;
  /// Geometric Jacobian (6×numDofs, linear rows first) of a point fixed to a link, root frame,
  /// evaluated at the data of the last forwardKinematics(q) call.
  Eigen::Matrix<double, 6, Eigen::Dynamic> pointJacobian(const Eigen::VectorXd& q, const KinematicData& data, int link,
                                                         const Vec3& p_link) const;

 private:
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<JointDrive> drives_;
  std::vector<int> joint_order_;  ///< joints sorted parent before child
  std::vector<int> dof_joints_;
  std::vector<std::vector<int>> link_dofs_;
  std::vector<bool> has_post_;  ///< T_joint_child is not identity
  Eigen::VectorXd lower_, upper_;
  int root_ = -1;
  bool finalized_ = false;
};

}  // namespace eigengrasp
