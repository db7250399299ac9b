#include "reach_scene.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <fstream>
#include <nlohmann/json.hpp>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/renderer.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"

namespace eigengrasp::cli {
namespace fs = std::filesystem;

YAML::Node loadYamlFile(const fs::path& path, const std::string& what) { return internal::loadYaml(path, what); }

Transform yamlPose(const YAML::Node& n, const std::string& file, const std::string& key) { return internal::pose(n, file, key); }

SceneObject sceneObjectFromYaml(const YAML::Node& n, const fs::path& scene, const std::string& key) {
  const std::string file = scene.string();
  if (!n.IsMap()) throw Error(ErrorCode::ParseError, file, key + ": expected a map with name, mesh or box, pose");
  internal::requireKnownKeys(n, file, key, {"name", "mesh", "box", "pose"});
  if (n["mesh"] && n["box"]) throw Error(ErrorCode::ParseError, file, key + ": give mesh or box, not both");
  SceneObject o;
  o.name = n["name"] ? internal::text(n["name"], file, key + ".name") : key;
  o.T_base_object = yamlPose(n["pose"], file, key + ".pose");
  if (n["box"]) {
    const auto s = internal::numbers(n["box"], 3, file, key + ".box");
    o.box = true;
    o.size = Vec3(s[0], s[1], s[2]);
    if (!(o.size.array() > 0).all()) throw Error(ErrorCode::ParseError, file, key + ".box: the extents must be positive");
    o.mesh = std::make_shared<const Mesh>(makeBox(o.size));
  } else if (n["mesh"]) {
    const std::string ref = internal::text(n["mesh"], file, key + ".mesh");
    const fs::path rel = scene.parent_path() / ref;
    std::error_code ec;
    const fs::path mesh_file = fs::is_regular_file(rel, ec) ? rel : resolveObjectFile(ref);
    o.mesh = std::make_shared<const Mesh>(loadMesh(mesh_file).mesh);
    if (o.mesh->faces().empty()) throw Error(ErrorCode::ParseError, file, key + ".mesh: '" + ref + "' has no triangles");
  } else {
    throw Error(ErrorCode::ParseError, file, key + ": needs a mesh (a name under datasets/objects or a path) or a box [x, y, z]");
  }
  return o;
}

namespace {
ReachScene loadReachSceneChecked(const fs::path& path, const std::string& hand_hint);
}

ReachScene loadReachScene(const fs::path& path, const std::string& hand_hint) {
  return internal::guarded(path, [&] { return loadReachSceneChecked(path, hand_hint); });
}

namespace {
ReachScene loadReachSceneChecked(const fs::path& path, const std::string& hand_hint) {
  const std::string file = path.string();
  std::error_code ec;
  YAML::Node root = loadYamlFile(path, "scene");
  if (!root.IsMap()) throw Error(ErrorCode::ParseError, file, "expected a map (arm, hand, table, objects, target)");
  internal::requireKnownKeys(root, file, "", {"arm", "hand", "mount", "table", "objects", "target", "start"});
  ReachScene s;
  const std::string arm_ref = root["arm"] ? internal::text(root["arm"], file, "arm") : "panda";
  std::string hand = root["hand"] ? internal::text(root["hand"], file, "hand") : hand_hint;
  const fs::path arm_rel = path.parent_path() / arm_ref;
  const fs::path arm_file = fs::is_regular_file(arm_rel, ec) ? arm_rel : resolveArmFile(arm_ref);
  std::optional<Transform> mount;
  if (root["mount"]) mount = yamlPose(root["mount"], file, "mount");
  s.arm = std::make_shared<const ArmModel>(ArmModel::load(arm_file, hand, mount));
  if (root["table"]) {
    SceneObject t = sceneObjectFromYaml(root["table"], path, "table");
    if (!root["table"]["name"]) t.name = "table";
    s.objects.push_back(std::move(t));
  }
  if (const YAML::Node objs = root["objects"]) {
    if (!objs.IsSequence()) throw Error(ErrorCode::ParseError, file, "objects: expected a list");
    for (std::size_t i = 0; i < objs.size(); ++i) s.objects.push_back(sceneObjectFromYaml(objs[i], path, "objects[" + std::to_string(i) + "]"));
  }
  for (std::size_t a = 0; a < s.objects.size(); ++a)
    for (std::size_t b = a + 1; b < s.objects.size(); ++b)
      if (s.objects[a].name == s.objects[b].name) throw Error(ErrorCode::ParseError, file, "two objects named '" + s.objects[a].name + "'");
  if (!root["target"] || !root["target"].IsScalar()) throw Error(ErrorCode::ParseError, file, "target: missing (the name of the object to grasp)");
  s.target = root["target"].Scalar();
  if (std::none_of(s.objects.begin(), s.objects.end(), [&](const SceneObject& o) { return o.name == s.target; }))
    throw Error(ErrorCode::ParseError, file, "target: no object named '" + s.target + "'");
  s.start = s.arm->home();
  if (const YAML::Node st = root["start"]; st && st.IsSequence()) {
    const auto v = internal::numbers(st, static_cast<std::size_t>(s.arm->armDofs()), file, "start");
    s.start.head(s.arm->armDofs()) = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    for (int i = 0; i < s.arm->armDofs(); ++i)
      if (!(v[static_cast<std::size_t>(i)] >= s.arm->tree().lowerLimits()[i] && v[static_cast<std::size_t>(i)] <= s.arm->tree().upperLimits()[i]))
        throw Error(ErrorCode::ParseError, file, "start: joint '" + s.arm->tree().dofName(i) + "' is outside its limits");
  } else if (st && !st.IsScalar()) {
    throw Error(ErrorCode::ParseError, file, "start: expected home, an SRDF state name or one value per arm joint");
  } else if (st && st.Scalar() != "home") {
    const std::string name = st.Scalar();
    const auto& named = s.arm->namedStates();
    const auto it = std::find_if(named.begin(), named.end(), [&](const auto& n) { return n.first == name; });
    if (it == named.end()) throw Error(ErrorCode::ParseError, file, "start: no named state '" + name + "' (home, or one of the SRDF's)");
    s.start.head(s.arm->armDofs()) = it->second;
  }
  return s;
}

}  // namespace

SceneObject tableFromPlane(const Vec3& normal, double d, const std::vector<Vec3>& points, const Transform& T_base_cloud, double band,
                           double thickness, double margin) {
  if (!normal.allFinite() || !(normal.norm() > 0) || !std::isfinite(d)) throw Error(ErrorCode::InvalidArgument, "table", "the plane is not finite");
  if (!(band > 0) || !(thickness > 0) || !(margin >= 0)) throw Error(ErrorCode::InvalidArgument, "table", "band and thickness must be positive, margin not negative");
  const Vec3 n = normal.normalized();
  const double dn = d / normal.norm();
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> on;
  for (const Vec3& p : points)
    if (std::abs(n.dot(p) + dn) <= band) on.emplace_back(e1.dot(p), e2.dot(p));
  if (on.size() < 3) throw Error(ErrorCode::InvalidArgument, "table", "fewer than 3 points on the plane");
  // Principal directions of the table points in the plane, then their extent along them.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : on) mean += q;
  mean /= static_cast<double>(on.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& q : on) cov += (q - mean) * (q - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d a = eig.eigenvectors().col(1), b = eig.eigenvectors().col(0);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& q : on) {
    const Eigen::Vector2d c((q - mean).dot(a), (q - mean).dot(b));
    lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  }
  const Eigen::Vector2d mid2 = mean + a * 0.5 * (lo.x() + hi.x()) + b * 0.5 * (lo.y() + hi.y());
  const Vec3 ax = a.x() * e1 + a.y() * e2, ay = n.cross(ax);
  const Vec3 top_centre = mid2.x() * e1 + mid2.y() * e2 - dn * n;  // on the plane
  Mat3 R;
  R << ax, ay, n;
  SceneObject t;
  t.name = "table";
  t.box = true;
  t.size = Vec3(hi.x() - lo.x() + 2 * margin, hi.y() - lo.y() + 2 * margin, thickness);
  t.mesh = std::make_shared<const Mesh>(makeBox(t.size));
  t.T_base_object = T_base_cloud * makeTransform(top_centre - 0.5 * thickness * n, R);
  return t;
}

// The target is orange, the table brown, the arm grey, the hand skin-coloured.
Scene sceneWithArm(const ReachScene& s, const Eigen::VectorXd& q) {
  Scene scene;
  for (const auto& o : s.objects) {
    const int b = scene.addBody(o.mesh, o.T_base_object, o.name);
    scene.setColor(b, o.name == s.target ? Vec3(0.95, 0.55, 0.15) : o.name == "table" ? Vec3(0.6, 0.45, 0.3) : Vec3(0.45, 0.6, 0.8));
  }
  const ArmModel& arm = *s.arm;
  KinematicData d = arm.tree().makeData();
  arm.tree().forwardKinematics(q, d);
  for (std::size_t l = 0; l < arm.tree().links().size(); ++l) {
    const Link& link = arm.tree().links()[l];
    const auto& shapes = link.visuals.empty() ? link.collisions : link.visuals;
    for (const Geometry& g : shapes) {
      if (!g.mesh) continue;
      const int b = scene.addBody(g.mesh, d.T_root_link[l] * g.T_link_geometry, link.name);
      scene.setColor(b, arm.isHandLink(static_cast<int>(l)) ? Vec3(0.85, 0.7, 0.6) : Vec3(0.82, 0.82, 0.85));
    }
  }
  scene.commit();
  return scene;
}

namespace {
Image hstack(const std::vector<Image>& tiles) {
  Image out;
  out.height = tiles.front().height;
  for (const auto& t : tiles) out.width += t.width;
  out.rgb.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3, 0);
  int x0 = 0;
  for (const auto& t : tiles) {
    for (int y = 0; y < t.height; ++y)
      std::copy_n(t.rgb.begin() + static_cast<std::ptrdiff_t>(y) * t.width * 3, t.width * 3,
                  out.rgb.begin() + (static_cast<std::ptrdiff_t>(y) * out.width + x0) * 3);
    x0 += t.width;
  }
  return out;
}

// Three tiles: the arm at the pre-grasp, at the grasp, and the grasp close up.
}  // namespace

void renderReachPicture(const ReachScene& s, const Eigen::VectorXd& q_pre, const Eigen::VectorXd& q_grasp, const std::string& path, int size) {
  // The target's middle (a registered cloud model's frame may be far from its points).
  const SceneObject& to = s.targetObject();
  const Bounds tb = to.mesh->bounds();
  const Vec3 target = to.T_base_object * (0.5 * (tb.min + tb.max));
  // From in front of the arm (it faces +x of its base), a little to the side and above.
  Camera wide;
  wide.target = 0.5 * target + Vec3(0, 0, 0.3);
  wide.eye = wide.target + Vec3(1.6, 0.5, 0.7);
  wide.fov_y = 0.75;
  wide.width = wide.height = size;
  Camera close = wide;
  close.target = target + Vec3(0, 0, 0.05);
  close.eye = close.target + 0.45 * (wide.eye - wide.target).normalized() + Vec3(0, 0, 0.15);
  close.fov_y = 0.7;
  const Scene pre = sceneWithArm(s, q_pre), grasp = sceneWithArm(s, q_grasp);
  savePng(hstack({render(pre, wide), render(grasp, wide), render(grasp, close)}), path);
}


std::vector<std::string> dofNames(const ArmModel& arm) {
  std::vector<std::string> names;
  for (int d = 0; d < arm.tree().numDofs(); ++d) names.push_back(arm.tree().dofName(d));
  return names;
}

nlohmann::ordered_json waypointsJson(const std::vector<Waypoint>& trajectory) {
  nlohmann::ordered_json w = nlohmann::ordered_json::array();
  for (const auto& p : trajectory) w.push_back({{"t", p.t}, {"segment", p.segment}, {"q", std::vector<double>(p.q.data(), p.q.data() + p.q.size())}});
  return w;
}

CollisionWorld ReachScene::world() const {
  CollisionWorld w(arm);
  for (const auto& o : objects) {
    if (o.box) w.addBox(o.name, o.size, o.T_base_object);
    else w.addMesh(o.name, o.mesh, o.T_base_object);
  }
  return w;
}

const SceneObject& ReachScene::targetObject() const {
  for (const auto& o : objects)
    if (o.name == target) return o;
  throw Error(ErrorCode::InvalidArgument, "scene", "no target '" + target + "'");
}

namespace {
nlohmann::json readJson(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(ErrorCode::FileNotFound, path.string(), "no such grasps file");
  std::ifstream f(path);
  try {
    return nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::ParseError, path.string(), std::string("malformed JSON: ") + e.what());
  }
}

// The keys `plan --out` writes; any other is a typo or another format, and an error.
void requireKnownJsonKeys(const nlohmann::json& j, const std::string& file, const std::string& path, std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : j.items())
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw Error(ErrorCode::ParseError, file, internal::keyPath(path, key) + ": unknown key (allowed here: " + list + ")");
    }
}

double finiteJson(const nlohmann::json& v, const std::string& file, const std::string& key) {
  if (!v.is_number()) throw Error(ErrorCode::ParseError, file, key + ": expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Error(ErrorCode::ParseError, file, key + ": not finite");
  return d;
}
}  // namespace

std::string plannedGraspsHand(const fs::path& path) {
  const nlohmann::json j = readJson(path);
  return j.contains("hand") && j["hand"].is_string() ? j["hand"].get<std::string>() : "";
}

PlannedGrasps loadPlannedGrasps(const fs::path& path, const HandModel& hand) {
  const std::string file = path.string();
  const nlohmann::json j = readJson(path);
  if (!j.is_object() || !j.contains("grasps") || !j["grasps"].is_array()) throw Error(ErrorCode::ParseError, file, "no \"grasps\" list (the output of eigengrasp plan --out)");
  requireKnownJsonKeys(j, file, "", {"format", "frame", "hand", "object", "status", "reason", "steps", "seconds", "answering", "candidates", "targets", "grasps"});
  if (j.contains("format") && j["format"] != "eigengrasp.grasps/1") throw Error(ErrorCode::ParseError, file, "format: expected \"eigengrasp.grasps/1\"");
  for (const char* key : {"hand", "object"})
    if (j.contains(key) && !j[key].is_string()) throw Error(ErrorCode::ParseError, file, std::string(key) + ": expected a string");
  PlannedGrasps g;
  g.hand = j.value("hand", "");
  g.object = j.value("object", "");
  if (!g.hand.empty() && g.hand != hand.name()) throw Error(ErrorCode::InvalidArgument, file, "the grasps are for hand '" + g.hand + "', the arm carries '" + hand.name() + "'");
  try {
    for (std::size_t k = 0; k < j["grasps"].size(); ++k) {
      const auto& e = j["grasps"][k];
      const std::string key = "grasps[" + std::to_string(k) + "]";
      if (!e.is_object()) throw Error(ErrorCode::ParseError, file, key + ": expected an object");
      requireKnownJsonKeys(e, file, key, {"T_object_palm", "amplitudes", "pre_grasp", "posture", "epsilon", "volume", "energy", "time_found_s",
                                          "time_evaluated_s", "chain", "variables", "target_distance", "intent_distance", "contacts"});
      const auto& p = e.at("T_object_palm");
      if (!p.is_object()) throw Error(ErrorCode::ParseError, file, key + ".T_object_palm: expected {translation, quaternion_wxyz}");
      requireKnownJsonKeys(p, file, key + ".T_object_palm", {"translation", "quaternion_wxyz"});
      const auto& tj = p.at("translation");
      const auto& qj = p.at("quaternion_wxyz");
      if (!tj.is_array() || tj.size() != 3 || !qj.is_array() || qj.size() != 4)
        throw Error(ErrorCode::ParseError, file, key + ".T_object_palm: translation [3] and quaternion_wxyz [4]");
      std::vector<double> t, q;
      for (std::size_t i = 0; i < 3; ++i) t.push_back(finiteJson(tj[i], file, key + ".T_object_palm.translation"));
      for (std::size_t i = 0; i < 4; ++i) q.push_back(finiteJson(qj[i], file, key + ".T_object_palm.quaternion_wxyz"));
      internal::requireUnitQuaternion(q, file, key + ".T_object_palm.quaternion_wxyz");
      const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
      g.T_object_palm.push_back(makeTransform(Vec3(t[0], t[1], t[2]), quat.normalized().toRotationMatrix()));
      auto posture = [&](const char* name) {
        Eigen::VectorXd v(hand.postureSize());
        const auto& m = e.at(name);
        if (!m.is_object()) throw Error(ErrorCode::ParseError, file, key + "." + name + ": expected {joint: value}");
        for (const auto& [joint, value] : m.items())
          if (std::find(hand.postureJoints().begin(), hand.postureJoints().end(), joint) == hand.postureJoints().end())
            throw Error(ErrorCode::ParseError, file, key + "." + name + "." + joint + ": not a posture joint of hand '" + hand.name() + "'");
        for (int i = 0; i < hand.postureSize(); ++i) {
          const std::string& joint = hand.postureJoints()[static_cast<std::size_t>(i)];
          if (!m.contains(joint)) throw Error(ErrorCode::ParseError, file, key + "." + name + ": no value for joint '" + joint + "'");
          v[i] = finiteJson(m.at(joint), file, key + "." + name + "." + joint);
        }
        return v;
      };
      g.pre_grasp.push_back(posture("pre_grasp"));
      g.grasp.push_back(posture("posture"));
      g.epsilon.push_back(e.contains("epsilon") ? finiteJson(e["epsilon"], file, key + ".epsilon") : 0.0);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::ParseError, file, std::string("a grasp is malformed: ") + e.what());
  }
  return g;
}

SupportPlane supportPlane(const Transform& T_world_object, const Vec3& up, const Vec3& point) {
  const Transform T_object_world = T_world_object.inverse();
  const Vec3 n = T_object_world.linear() * up;
  return {n, n.dot(T_object_world * point)};
}

std::function<std::string(const PlannedGrasp&)> approachTest(const CollisionWorld& world, const Eigen::VectorXd& start, const Transform& T_world_object,
                                                             int target, const ReachOptions& options) {
  return [&world, start, T_world_object, target, options](const PlannedGrasp& g) {
    const ReachResult r = planApproach(world, start, {T_world_object * g.T_object_palm, g.pre_grasp, g.posture}, target, options);
    return r.ok() ? std::string() : r.reason;
  };
}

}  // namespace eigengrasp::cli
