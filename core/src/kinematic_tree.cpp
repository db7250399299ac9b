#include "eigengrasp/core/kinematic_tree.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

const char* toString(JointType type) {
  switch (type) {
    case JointType::Fixed: return "fixed";
    case JointType::Revolute: return "revolute";
    case JointType::Prismatic: return "prismatic";
  }
  return "?";
}

int KinematicTree::addLink(Link link) {
  links_.push_back(std::move(link));
  finalized_ = false;
  return static_cast<int>(links_.size()) - 1;
}

int KinematicTree::addJoint(Joint joint) {
  joints_.push_back(std::move(joint));
  finalized_ = false;
  return static_cast<int>(joints_.size()) - 1;
}

int KinematicTree::linkIndex(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

int KinematicTree::jointIndex(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

int KinematicTree::dofIndex(const std::string& joint_name) const {
  for (std::size_t d = 0; d < dof_joints_.size(); ++d)
    if (joints_[dof_joints_[d]].name == joint_name) return static_cast<int>(d);
  return -1;
}

void KinematicTree::finalize(const std::string& source) {
  const int nl = static_cast<int>(links_.size());
  if (nl == 0) throw Error(ErrorCode::ParseError, source, "the robot has no links");
  std::set<std::string> names;
  for (const auto& l : links_)
    if (!names.insert(l.name).second) throw Error(ErrorCode::ParseError, source, "duplicate link name '" + l.name + "'");
  names.clear();
  for (auto& l : links_) l.parent_joint = -1;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    Joint& J = joints_[j];
    if (!names.insert(J.name).second) throw Error(ErrorCode::ParseError, source, "duplicate joint name '" + J.name + "'");
    if (J.parent_link < 0 || J.parent_link >= nl || J.child_link < 0 || J.child_link >= nl)
      throw Error(ErrorCode::ParseError, source, "joint '" + J.name + "' connects unknown links");
    if (links_[J.child_link].parent_joint >= 0)
      throw Error(ErrorCode::ParseError, source, "link '" + links_[J.child_link].name + "' has two parent joints");
    links_[J.child_link].parent_joint = static_cast<int>(j);
    if (J.type != JointType::Fixed) {
      if (!J.axis.allFinite() || J.axis.norm() < 1e-12)
        throw Error(ErrorCode::ParseError, source, "joint '" + J.name + "' has a zero or non-finite axis");
      J.axis.normalize();
      if (!std::isfinite(J.lower) || !std::isfinite(J.upper) || J.lower > J.upper)
        throw Error(ErrorCode::ParseError, source,
                    "joint '" + J.name + "' has invalid limits [" + std::to_string(J.lower) + ", " + std::to_string(J.upper) + "]");
    }
    if (!J.T_parent_joint.matrix().allFinite() || !J.T_joint_child.matrix().allFinite())
      throw Error(ErrorCode::ParseError, source, "joint '" + J.name + "' has a non-finite origin");
  }
  root_ = -1;
  for (int l = 0; l < nl; ++l) {
    if (links_[l].parent_joint >= 0) continue;
    if (root_ >= 0) throw Error(ErrorCode::ParseError, source, "more than one root link ('" + links_[root_].name + "', '" + links_[l].name + "')");
    root_ = l;
  }
  if (root_ < 0) throw Error(ErrorCode::ParseError, source, "the joints form a cycle (no root link)");

  // Parent-before-child order by depth-first walk from the root; every link must be reached.
  std::vector<std::vector<int>> children(nl);
  for (std::size_t j = 0; j < joints_.size(); ++j) children[joints_[j].parent_link].push_back(static_cast<int>(j));
  joint_order_.clear();
  std::vector<int> stack{root_};
  std::vector<bool> seen(nl, false);
  seen[root_] = true;
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    for (int j : children[l]) {
      joint_order_.push_back(j);
      seen[joints_[j].child_link] = true;
      stack.push_back(joints_[j].child_link);
    }
  }
  if (std::find(seen.begin(), seen.end(), false) != seen.end())
    throw Error(ErrorCode::ParseError, source, "some links are not connected to the root");

  // Independent DOFs: moving joints that mimic nothing, in file order.
  dof_joints_.clear();
  drives_.assign(joints_.size(), JointDrive{});
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (joints_[j].type == JointType::Fixed || !joints_[j].mimic_joint.empty()) continue;
    drives_[j].dof = static_cast<int>(dof_joints_.size());
    dof_joints_.push_back(static_cast<int>(j));
  }
  // Mimics resolve to an independent DOF (chains allowed, cycles rejected).
  std::function<JointDrive(int, int)> resolve = [&](int j, int depth) -> JointDrive {
    const Joint& J = joints_[j];
    if (J.type == JointType::Fixed) return {};
    if (J.mimic_joint.empty()) return drives_[j];
    if (depth > static_cast<int>(joints_.size()))
      throw Error(ErrorCode::ParseError, source, "mimic joints form a cycle at '" + J.name + "'");
    const int m = jointIndex(J.mimic_joint);
    if (m < 0) throw Error(ErrorCode::ParseError, source, "joint '" + J.name + "' mimics unknown joint '" + J.mimic_joint + "'");
    const JointDrive base = resolve(m, depth + 1);
    if (base.dof < 0) throw Error(ErrorCode::ParseError, source, "joint '" + J.name + "' mimics a fixed joint");
    return {base.dof, J.multiplier * base.multiplier, J.multiplier * base.offset + J.offset};
  };
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (!std::isfinite(joints_[j].multiplier) || !std::isfinite(joints_[j].offset))
      throw Error(ErrorCode::ParseError, source, "joint '" + joints_[j].name + "' has a non-finite mimic coefficient");
    drives_[j] = resolve(static_cast<int>(j), 0);
  }

  link_dofs_.assign(nl, {});
  for (int j : joint_order_) {
    const Joint& J = joints_[j];
    auto dofs = link_dofs_[J.parent_link];
    if (drives_[j].dof >= 0) dofs.push_back(drives_[j].dof);
    std::sort(dofs.begin(), dofs.end());
    dofs.erase(std::unique(dofs.begin(), dofs.end()), dofs.end());
    link_dofs_[J.child_link] = std::move(dofs);
  }
  lower_.resize(numDofs());
  upper_.resize(numDofs());
  for (int d = 0; d < numDofs(); ++d) {
    lower_[d] = joints_[dof_joints_[d]].lower;
    upper_[d] = joints_[dof_joints_[d]].upper;
  }
  has_post_.assign(joints_.size(), false);
  for (std::size_t j = 0; j < joints_.size(); ++j)
    has_post_[j] = !joints_[j].T_joint_child.isApprox(Transform::Identity(), 0.0);
  finalized_ = true;
}

Eigen::VectorXd KinematicTree::clamp(const Eigen::VectorXd& q) const { return q.cwiseMax(lower_).cwiseMin(upper_); }

KinematicData KinematicTree::makeData() const {
  KinematicData d;
  d.T_root_link.assign(links_.size(), Transform::Identity());
  return d;
}

void KinematicTree::forwardKinematics(const Eigen::VectorXd& q, KinematicData& data) const {
  if (!finalized_) throw Error(ErrorCode::Internal, "kinematics", "forwardKinematics before finalize()");
  if (q.size() != numDofs())
    throw Error(ErrorCode::InvalidArgument, "kinematics",
                "expected " + std::to_string(numDofs()) + " joint values, got " + std::to_string(q.size()));
  if (data.T_root_link.size() != links_.size()) data.T_root_link.assign(links_.size(), Transform::Identity());
  data.T_root_link[root_].setIdentity();
  for (int j : joint_order_) {
    const Joint& J = joints_[j];
    const JointDrive& D = drives_[j];
    Transform T = data.T_root_link[J.parent_link] * J.T_parent_joint;
    if (D.dof >= 0) {
      const double v = D.multiplier * q[D.dof] + D.offset;
      if (J.type == JointType::Revolute) {
        T.linear() = T.linear() * Eigen::AngleAxisd(v, J.axis).toRotationMatrix();
      } else {
        T.translation() += T.linear() * (v * J.axis);
      }
    }
    data.T_root_link[J.child_link] = has_post_[j] ? T * J.T_joint_child : T;
  }
}

Eigen::Matrix<double, 6, Eigen::Dynamic> KinematicTree::pointJacobian(const Eigen::VectorXd& q, const KinematicData& data,
                                                                      int link, const Vec3& p_link) const {
  (void)q;
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jac = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, numDofs());
  const Vec3 p = data.T_root_link[link] * p_link;
  for (int l = link; links_[l].parent_joint >= 0;) {
    const int j = links_[l].parent_joint;
    const Joint& J = joints_[j];
    const JointDrive& D = drives_[j];
    if (D.dof >= 0) {
      // The joint frame after motion: parent · origin · motion (rotation about the axis leaves it in place).
      const Transform T_joint = data.T_root_link[J.child_link] * (has_post_[j] ? J.T_joint_child.inverse(Eigen::Isometry) : Transform::Identity());
      const Vec3 axis = T_joint.linear() * J.axis;
      if (J.type == JointType::Revolute) {
        Jac.block<3, 1>(0, D.dof) += D.multiplier * axis.cross(p - T_joint.translation());
        Jac.block<3, 1>(3, D.dof) += D.multiplier * axis;
      } else {
        Jac.block<3, 1>(0, D.dof) += D.multiplier * axis;
      }
    }
    l = J.parent_link;
  }
  return Jac;
}

}  // namespace eigengrasp
