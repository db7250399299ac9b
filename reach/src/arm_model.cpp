#include "eigengrasp/reach/arm_model.hpp"

#include <tinyxml.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/robot_description.hpp"
#include "eigengrasp/hand/hand_state.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {

// The hand's approach direction along the flange's z, its approach point on the flange's axis, and the
// back of its palm (the palm mesh's extreme point against the approach) on the flange plane.
Transform autoMount(const HandModel& hand) {
  const Transform& A = hand.T_palm_approach();
  const Vec3 d = A.linear().col(2), o = A.translation();
  const Mat3 R = A.linear().transpose();  // palm → a frame whose z is the approach direction
  double back = o.dot(d);
  if (const auto& mesh = hand.linkGeometry()[static_cast<std::size_t>(hand.palmLink())].collision; mesh && !mesh->vertices().empty()) {
    back = std::numeric_limits<double>::infinity();
    for (const Vec3& v : mesh->vertices()) back = std::min(back, v.dot(d));
  }
  Transform T = Transform::Identity();
  T.linear() = R;
  T.translation() = -R * o + Vec3(0, 0, o.dot(d) - back);
  return T;
}

struct Srdf {
  std::vector<std::pair<std::string, std::string>> disabled;
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, double>>>> states;
};

Srdf loadSrdf(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(ErrorCode::FileNotFound, path.string(), "no such SRDF");
  TiXmlDocument doc;
  if (!doc.LoadFile(path.string())) throw Error(ErrorCode::ParseError, path.string(), std::string("malformed SRDF: ") + doc.ErrorDesc());
  const TiXmlElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Value()) != "robot") throw Error(ErrorCode::ParseError, path.string(), "the root element is not <robot>");
  Srdf s;
  for (const TiXmlElement* e = robot->FirstChildElement("disable_collisions"); e; e = e->NextSiblingElement("disable_collisions")) {
    const char *a = e->Attribute("link1"), *b = e->Attribute("link2");
    if (!a || !b) throw Error(ErrorCode::ParseError, path.string(), "<disable_collisions> without link1 and link2");
    s.disabled.emplace_back(a, b);
  }
  for (const TiXmlElement* g = robot->FirstChildElement("group_state"); g; g = g->NextSiblingElement("group_state")) {
    const char* name = g->Attribute("name");
    if (!name) throw Error(ErrorCode::ParseError, path.string(), "<group_state> without a name");
    std::vector<std::pair<std::string, double>> joints;
    for (const TiXmlElement* j = g->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const char *jn = j->Attribute("name"), *jv = j->Attribute("value");
      if (!jn || !jv) throw Error(ErrorCode::ParseError, path.string(), std::string("group_state '") + name + "': a <joint> without name and value");
      char* end = nullptr;
      const double v = std::strtod(jv, &end);
      if (end == jv || !std::isfinite(v)) throw Error(ErrorCode::ParseError, path.string(), std::string("group_state '") + name + "': joint '" + jn + "' value '" + jv + "' is not a number");
      joints.emplace_back(jn, v);
    }
    s.states.emplace_back(name, std::move(joints));
  }
  return s;
}

}  // namespace

ArmModel ArmModel::load(const fs::path& arm_yaml, const std::string& hand_name, const std::optional<Transform>& mount) {
  return internal::guarded(arm_yaml, [&] { return loadChecked(arm_yaml, hand_name, mount); });
}

ArmModel ArmModel::loadChecked(const fs::path& arm_yaml, const std::string& hand_name, const std::optional<Transform>& mount) {
  const std::string file = arm_yaml.string();
  std::error_code ec;
  if (!fs::is_regular_file(arm_yaml, ec)) throw Error(ErrorCode::FileNotFound, file, "no such arm file");
  const YAML::Node root = internal::loadYaml(arm_yaml, "arm");
  if (!root.IsMap()) throw Error(ErrorCode::ParseError, file, "expected a map (name, description, base_link, flange_link, home, hand, mounts)");
  internal::requireKnownKeys(root, file, "", {"name", "description", "srdf", "base_link", "flange_link", "home", "hand", "mounts", "velocity_limits", "acceleration_limits"});
  if (root["mounts"] && !root["mounts"].IsMap()) throw Error(ErrorCode::ParseError, file, "mounts: expected a map {hand: pose}");
  auto text = [&](const char* key) {
    const YAML::Node n = root[key];
    if (!n || !n.IsScalar()) throw Error(ErrorCode::ParseError, file, std::string(key) + ": missing (a string)");
    return n.Scalar();
  };
  ArmModel m;
  m.name_ = root["name"] ? internal::text(root["name"], file, "name") : arm_yaml.parent_path().filename().string();
  const KinematicTree arm = loadRobotDescription(arm_yaml.parent_path() / text("description"));
  const std::string hand_ref = hand_name.empty() ? text("hand") : hand_name;
  m.hand_ = std::make_shared<const HandModel>(HandModel::load(resolveHandFile(hand_ref)));
  const HandModel& hand = *m.hand_;

  // The combined tree: the arm's links and joints as they are, then the hand's, then the mount.
  for (const Link& l : arm.links()) m.tree_.addLink(l);
  for (const Joint& j : arm.joints()) m.tree_.addJoint(j);
  m.arm_dofs_ = arm.numDofs();
  const int base = arm.linkIndex(text("base_link"));
  const int flange = arm.linkIndex(text("flange_link"));
  if (base < 0) throw Error(ErrorCode::ParseError, file, "base_link: no link '" + text("base_link") + "' in the arm");
  if (flange < 0) throw Error(ErrorCode::ParseError, file, "flange_link: no link '" + text("flange_link") + "' in the arm");
  if (base != arm.root()) throw Error(ErrorCode::Unsupported, file, "base_link '" + text("base_link") + "' is not the arm's root link");
  m.base_link_ = base;
  m.flange_link_ = flange;
  m.first_hand_link_ = static_cast<int>(arm.links().size());
  const int offset = m.first_hand_link_;
  for (const Link& l : hand.tree().links()) {
    if (arm.linkIndex(l.name) >= 0) throw Error(ErrorCode::InvalidArgument, file, "hand '" + hand.name() + "' has a link named like an arm link: '" + l.name + "'");
    Link c = l;
    c.parent_joint = -1;
    m.hand_links_.push_back(m.tree_.addLink(std::move(c)));
  }
  for (const Joint& j : hand.tree().joints()) {
    if (arm.jointIndex(j.name) >= 0) throw Error(ErrorCode::InvalidArgument, file, "hand '" + hand.name() + "' has a joint named like an arm joint: '" + j.name + "'");
    Joint c = j;
    c.parent_link += offset;
    c.child_link += offset;
    m.tree_.addJoint(std::move(c));
  }
  if (mount) {
    m.T_flange_palm_ = *mount;
  } else if (const YAML::Node mounts = root["mounts"]; mounts && mounts.IsMap() && mounts[hand.name()]) {
    m.T_flange_palm_ = internal::pose(mounts[hand.name()], file, "mounts." + hand.name());
  } else {
    m.T_flange_palm_ = autoMount(hand);
  }
  // The palm is the hand's placed link; the hand tree's root must be it (or carry it rigidly).
  const int palm_in_hand = hand.palmLink();
  Transform T_root_palm = Transform::Identity();
  {
    // Joints between the hand's root and its palm (a wrist) stay at their rest values: they are not
    // posture joints, so the palm is rigid on the root.
    for (int dof : hand.tree().dofsMovingLink(palm_in_hand))
      if (std::find(hand.postureDofs().begin(), hand.postureDofs().end(), dof) != hand.postureDofs().end())
        throw Error(ErrorCode::Unsupported, hand.source().string(), "the palm moves with posture joint '" + hand.tree().dofName(dof) + "'; it cannot be mounted rigidly");
    KinematicData d = hand.tree().makeData();
    hand.tree().forwardKinematics(hand.treeConfiguration(hand.openPosture()), d);
    T_root_palm = d.T_root_link[static_cast<std::size_t>(palm_in_hand)];
  }
  Joint mj;
  mj.name = "hand_mount";
  mj.type = JointType::Fixed;
  mj.parent_link = flange;
  mj.child_link = offset + hand.tree().root();
  mj.T_parent_joint = m.T_flange_palm_ * T_root_palm.inverse(Eigen::Isometry);
  m.tree_.addJoint(std::move(mj));
  m.tree_.finalize(file);
  m.palm_link_ = offset + palm_in_hand;

  // Disabled pairs: adjacent links (through fixed joints too), the SRDF's, the hand's own, and the hand
  // against the flange and the link that carries it.
  std::set<std::pair<int, int>> off;
  auto disable = [&](int a, int b) {
    if (a != b && a >= 0 && b >= 0) off.insert({std::min(a, b), std::max(a, b)});
  };
  for (const Joint& j : m.tree_.joints()) disable(j.parent_link, j.child_link);
  // Links joined by fixed joints are one body: disable each against the other's neighbours.
  for (const Joint& j : m.tree_.joints())
    if (j.type == JointType::Fixed)
      for (const Joint& k : m.tree_.joints()) {
        if (k.parent_link == j.child_link) disable(j.parent_link, k.child_link);
        if (k.child_link == j.parent_link) disable(k.parent_link, j.child_link);
      }
  if (root["srdf"]) {
    const fs::path srdf_path = arm_yaml.parent_path() / text("srdf");
    const Srdf srdf = loadSrdf(srdf_path);
    for (const auto& [a, b] : srdf.disabled) disable(m.tree_.linkIndex(a), m.tree_.linkIndex(b));  // unknown links (the gripper it replaces): skipped
    for (const auto& [state, joints] : srdf.states) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(m.arm_dofs_);
      int found = 0;
      for (const auto& [jn, v] : joints) {
        const int dof = m.tree_.dofIndex(jn);
        if (dof >= 0 && dof < m.arm_dofs_) q[dof] = v, ++found;
      }
      if (found == m.arm_dofs_) m.named_.emplace_back(state, q);
    }
  }
  const int carrier = arm.joints()[static_cast<std::size_t>(arm.links()[static_cast<std::size_t>(flange)].parent_joint)].parent_link;
  for (int h : m.hand_links_) {
    for (int g : m.hand_links_) disable(h, g);
    disable(h, flange);
    if (arm.links()[static_cast<std::size_t>(flange)].parent_joint >= 0) disable(h, carrier);
  }
  m.disabled_.assign(off.begin(), off.end());

  m.velocity_ = Eigen::VectorXd::Ones(m.tree_.numDofs());
  for (int d = 0; d < m.tree_.numDofs(); ++d) {
    const double v = m.tree_.joints()[static_cast<std::size_t>(m.tree_.dofJoint(d))].velocity;
    if (v > 0) m.velocity_[d] = v;
  }
  // The maker's speed limits, where the file gives them, over the URDF's (one per arm joint).
  if (const YAML::Node v = root["velocity_limits"]) {
    if (!v.IsSequence() || static_cast<int>(v.size()) != m.arm_dofs_)
      throw Error(ErrorCode::ParseError, file, "velocity_limits: expected " + std::to_string(m.arm_dofs_) + " values, one per arm joint (rad/s)");
    for (int i = 0; i < m.arm_dofs_; ++i)
      m.velocity_[i] = internal::numberIn(v[static_cast<std::size_t>(i)], file, "velocity_limits[" + std::to_string(i) + "]", 1e-3, 100.0, "rad/s");
  }
  // Accelerations: URDF has none. The arm's from the file (one per arm joint), else 5 × its speed limit
  // per second (full speed in 0.2 s); the hand's DOFs always so.
  m.acceleration_ = 5.0 * m.velocity_;
  if (const YAML::Node a = root["acceleration_limits"]) {
    if (!a.IsSequence() || static_cast<int>(a.size()) != m.arm_dofs_)
      throw Error(ErrorCode::ParseError, file, "acceleration_limits: expected " + std::to_string(m.arm_dofs_) + " values, one per arm joint (rad/s²)");
    for (int i = 0; i < m.arm_dofs_; ++i)
      m.acceleration_[i] = internal::numberIn(a[static_cast<std::size_t>(i)], file, "acceleration_limits[" + std::to_string(i) + "]", 1e-3, 1e4, "rad/s²");
  }
  // Home.
  Eigen::VectorXd home_arm = Eigen::VectorXd::Zero(m.arm_dofs_);
  if (const YAML::Node h = root["home"]; h && h.IsScalar()) {
    const std::string name = h.Scalar();
    const auto it = std::find_if(m.named_.begin(), m.named_.end(), [&](const auto& s) { return s.first == name; });
    if (it == m.named_.end()) throw Error(ErrorCode::ParseError, file, "home: no SRDF state '" + name + "' over the arm's joints");
    home_arm = it->second;
  } else if (h && h.IsSequence()) {
    if (static_cast<int>(h.size()) != m.arm_dofs_) throw Error(ErrorCode::ParseError, file, "home: " + std::to_string(h.size()) + " values, the arm has " + std::to_string(m.arm_dofs_) + " joints");
    for (int i = 0; i < m.arm_dofs_; ++i) home_arm[i] = internal::number(h[static_cast<std::size_t>(i)], file, "home[" + std::to_string(i) + "]");
  }
  for (int i = 0; i < m.arm_dofs_; ++i)
    if (!(home_arm[i] >= m.tree_.lowerLimits()[i] && home_arm[i] <= m.tree_.upperLimits()[i]))
      throw Error(ErrorCode::InvalidArgument, file, "home: joint '" + m.tree_.dofName(i) + "' at " + std::to_string(home_arm[i]) + " is outside its limits");
  m.home_ = m.configuration(home_arm, hand.openPosture());
  // The reach bound: along the chain from the palm to the base, every joint's offsets (and a prismatic
  // joint's travel) at full length.
  for (int l = m.palm_link_; l != m.base_link_;) {
    const auto j = std::find_if(m.tree_.joints().begin(), m.tree_.joints().end(), [&](const Joint& jt) { return jt.child_link == l; });
    if (j == m.tree_.joints().end()) break;
    m.reach_ += j->T_parent_joint.translation().norm() + j->T_joint_child.translation().norm();
    if (j->type == JointType::Prismatic) m.reach_ += std::max(std::abs(j->lower), std::abs(j->upper));
    l = j->parent_link;
  }
  if (m.arm_dofs_ >= 2) {
    KinematicData data = m.tree_.makeData();
    m.tree_.forwardKinematics(m.home_, data);
    m.shoulder_ = data.T_root_link[static_cast<std::size_t>(m.tree_.joints()[static_cast<std::size_t>(m.tree_.dofJoint(1))].child_link)].translation();
  }
  HandState open(hand);
  open.setPosture(hand.openPosture());
  for (std::size_t l = 0; l < hand.linkGeometry().size(); ++l)
    if (const LinkGeometry& g = hand.linkGeometry()[l]; !g.samples.empty())
      m.hand_extent_ = std::max(m.hand_extent_, (open.T_world_link(static_cast<int>(l)) * g.sphere_center - open.T_world_palm().translation()).norm() + g.sphere_radius);
  return m;
}

bool ArmModel::pairDisabled(int a, int b) const {
  return std::binary_search(disabled_.begin(), disabled_.end(), std::make_pair(std::min(a, b), std::max(a, b)));
}

std::vector<std::string> ArmModel::armJointNames() const {
  std::vector<std::string> names;
  for (int d = 0; d < arm_dofs_; ++d) names.push_back(tree_.dofName(d));
  return names;
}

Eigen::VectorXd ArmModel::configuration(const Eigen::VectorXd& arm_q, const Eigen::VectorXd& hand_posture) const {
  if (arm_q.size() != arm_dofs_) throw Error(ErrorCode::InvalidArgument, "arm configuration", std::to_string(arm_q.size()) + " values for " + std::to_string(arm_dofs_) + " arm joints");
  const Eigen::VectorXd hq = hand_->treeConfiguration(hand_posture);
  Eigen::VectorXd q(tree_.numDofs());
  q << arm_q, hq;
  return q;
}

Transform ArmModel::T_base_palm(const Eigen::VectorXd& q, KinematicData& data) const {
  tree_.forwardKinematics(q, data);
  return data.T_root_link[static_cast<std::size_t>(palm_link_)];
}

}  // namespace eigengrasp
