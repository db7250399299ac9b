#include "eigengrasp/pipelines/reach_scene.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <fstream>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/renderer.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"
#include "yaml_io.hpp"

namespace eigengrasp {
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

ReachScene ReachScene::load(const fs::path& path, const std::string& hand_hint) {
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
// The arm's links as glTF nodes, parents first (from the root down), each link's shapes as child nodes.
struct ArmNodes {
  std::vector<int> link_node;  // per link, its node
};
ArmNodes addArm(GltfDocument& doc, const ArmModel& arm, const KinematicData& d) {
  const KinematicTree& tree = arm.tree();
  const std::size_t L = tree.links().size();
  ArmNodes out{std::vector<int>(L, -1)};
  std::vector<std::vector<int>> kids(L);
  std::vector<int> roots;
  for (std::size_t l = 0; l < L; ++l) {
    const int j = tree.links()[l].parent_joint;
    if (j < 0) roots.push_back(static_cast<int>(l));
    else kids[static_cast<std::size_t>(tree.joints()[static_cast<std::size_t>(j)].parent_link)].push_back(static_cast<int>(l));
  }
  std::vector<std::pair<int, int>> queue;  // (link, parent link)
  for (int r : roots) queue.emplace_back(r, -1);
  for (std::size_t k = 0; k < queue.size(); ++k) {
    const auto [l, parent] = queue[k];
    const Link& link = tree.links()[static_cast<std::size_t>(l)];
    const Transform T = parent < 0 ? d.T_root_link[static_cast<std::size_t>(l)]
                                   : Transform(d.T_root_link[static_cast<std::size_t>(parent)].inverse() * d.T_root_link[static_cast<std::size_t>(l)]);
    doc.nodes.push_back({link.name, parent < 0 ? -1 : out.link_node[static_cast<std::size_t>(parent)], T, nullptr, {}});
    out.link_node[static_cast<std::size_t>(l)] = static_cast<int>(doc.nodes.size()) - 1;
    const auto& shapes = link.visuals.empty() ? link.collisions : link.visuals;
    const Vec3 color = arm.isHandLink(l) ? Vec3(0.85, 0.7, 0.6) : Vec3(0.82, 0.82, 0.85);
    for (std::size_t g = 0; g < shapes.size(); ++g)
      if (shapes[g].mesh)
        doc.nodes.push_back({link.name + "_shape" + std::to_string(g), out.link_node[static_cast<std::size_t>(l)], shapes[g].T_link_geometry, shapes[g].mesh, color});
    for (int c : kids[static_cast<std::size_t>(l)]) queue.emplace_back(c, l);
  }
  return out;
}
void addObjects(GltfDocument& doc, const ReachScene& s) {
  for (const auto& o : s.objects)
    doc.nodes.push_back({o.name, -1, o.T_base_object, o.mesh,
                         o.name == s.target ? Vec3(0.95, 0.55, 0.15) : o.name == "table" ? Vec3(0.6, 0.45, 0.3) : Vec3(0.45, 0.6, 0.8)});
}
Eigen::VectorXd configurationAt(const TimedTrajectory& t, double time) {
  // The cubic between the knots' positions and velocities: the spline itself (trajectory.hpp).
  const auto& A = t.arm.points;
  const auto& H = t.hand.points;
  std::size_t i = 0;
  while (i + 2 < A.size() && A[i + 1].time_from_start < time) ++i;
  const double h = A[i + 1].time_from_start - A[i].time_from_start;
  const double u = std::clamp((time - A[i].time_from_start) / h, 0.0, 1.0);
  auto full = [&](std::size_t k, auto member) {
    Eigen::VectorXd x(A[k].positions.size() + H[k].positions.size());
    x << A[k].*member, H[k].*member;
    return x;
  };
  const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u, h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
  return full(i, &TrajectoryPoint::positions) * h00 + full(i, &TrajectoryPoint::velocities) * (h10 * h) + full(i + 1, &TrajectoryPoint::positions) * h01 +
         full(i + 1, &TrajectoryPoint::velocities) * (h11 * h);
}
}  // namespace

GltfDocument reachGltf(const ReachScene& s, const Eigen::VectorXd& q) {
  GltfDocument doc;
  addObjects(doc, s);
  KinematicData d = s.arm->tree().makeData();
  s.arm->tree().forwardKinematics(q, d);
  addArm(doc, *s.arm, d);
  return doc;
}

GltfDocument reachGltf(const ReachScene& s, const ReachResult& r, double fps) {
  if (r.timed.arm.points.size() < 2) return reachGltf(s, r.q_grasp.size() ? r.q_grasp : s.start);
  if (!(fps > 0 && fps <= 1000)) throw Error(ErrorCode::InvalidArgument, "gltf", "fps must be in (0, 1000]");
  GltfDocument doc;
  addObjects(doc, s);
  const KinematicTree& tree = s.arm->tree();
  KinematicData d = tree.makeData();
  tree.forwardKinematics(configurationAt(r.timed, 0.0), d);
  const ArmNodes nodes = addArm(doc, *s.arm, d);
  GltfAnimation a{"reach", {}, {}};
  std::vector<double> times;
  for (const auto& p : r.timed.arm.points) times.push_back(p.time_from_start);
  for (double t = 0.0; t < r.timed.duration; t += 1.0 / fps) times.push_back(t);
  std::sort(times.begin(), times.end());
  for (double t : times)
    if (a.times.empty() || static_cast<float>(t) > static_cast<float>(a.times.back()) + 1e-4f) a.times.push_back(t);
  for (std::size_t l = 0; l < tree.links().size(); ++l)
    if (tree.links()[l].parent_joint >= 0 && tree.joints()[static_cast<std::size_t>(tree.links()[l].parent_joint)].type != JointType::Fixed)
      a.channels.push_back({nodes.link_node[l], {}});
  for (double t : a.times) {
    tree.forwardKinematics(configurationAt(r.timed, t), d);
    std::size_t c = 0;
    for (std::size_t l = 0; l < tree.links().size(); ++l) {
      const int j = tree.links()[l].parent_joint;
      if (j < 0 || tree.joints()[static_cast<std::size_t>(j)].type == JointType::Fixed) continue;
      const int parent = tree.joints()[static_cast<std::size_t>(j)].parent_link;
      a.channels[c++].T_parent_node.push_back(Transform(d.T_root_link[static_cast<std::size_t>(parent)].inverse() * d.T_root_link[l]));
    }
  }
  doc.animations.push_back(std::move(a));
  return doc;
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

SupportPlane supportPlane(const Transform& T_world_object, const Vec3& up, const Vec3& point) {
  const Transform T_object_world = T_world_object.inverse();
  const Vec3 n = T_object_world.linear() * up;
  return {n, n.dot(T_object_world * point)};
}

std::optional<SupportPlane> tableSupport(const ReachScene& scene) {
  const SceneObject* t = scene.table();
  if (!t || !t->box) return std::nullopt;  // a mesh table is left to the reach's collision checks
  return supportPlane(scene.T_world_target(), t->T_base_object.linear().col(2), t->T_base_object * Vec3(0.0, 0.0, 0.5 * t->size.z()));
}

std::function<GraspVerdict(const PlannedGrasp&)> approachTest(std::shared_ptr<const CollisionWorld> world, const ReachScene& scene,
                                                             const ReachOptions& options) {
  if (!world) throw Error(ErrorCode::InvalidArgument, "approach test", "no collision world");
  validateReachOptions(options, "reach");
  const int target = world->objectIndex(scene.target);
  return [world = std::move(world), start = scene.start, T = scene.T_world_target(), target, options](const PlannedGrasp& g) {
    auto r = std::make_shared<const ReachResult>(planApproach(*world, start, {T * g.T_object_palm, g.pre_grasp, g.posture, nullptr}, target, options));
    return r->ok() ? GraspVerdict::kept(std::shared_ptr<const ReachResult>(r)) : GraspVerdict::dropped(r->reason);
  };
}

ReachGoal reachGoal(const ReachScene& scene, const PlannedGrasp& g) {
  ReachGoal goal{scene.T_world_target() * g.T_object_palm, g.pre_grasp, g.posture, nullptr};
  if (const auto* a = std::any_cast<std::shared_ptr<const ReachResult>>(&g.accepted)) goal.approach = *a;
  return goal;
}

ReachScene ReachScene::fromLocalized(std::shared_ptr<const ArmModel> arm, const std::vector<LocalizedObject>& objects, const Transform& T_world_camera,
                                     const std::optional<SceneObject>& table, const std::string& target) {
  if (!arm) throw Error(ErrorCode::InvalidArgument, "reach scene", "no arm");
  ReachScene s;
  s.arm = std::move(arm);
  if (table) s.objects.push_back(*table);
  for (const auto& o : objects) {
    if (!o.mesh) throw Error(ErrorCode::InvalidArgument, "reach scene", "object '" + o.name + "' has no mesh");
    s.objects.push_back({o.name, o.mesh, false, Vec3::Zero(), T_world_camera * o.T_camera_object});
  }
  s.target = target;
  s.targetObject();  // throws for an unknown target
  s.start = s.arm->home();
  return s;
}

ReachScene ReachScene::objectOnTable(std::shared_ptr<const ArmModel> arm, const std::string& name, std::shared_ptr<const Mesh> mesh, const Vec3& place,
                                     double yaw, const Vec3& table_size, const Vec3& table_offset) {
  if (!arm || !mesh || mesh->vertices().empty()) throw Error(ErrorCode::InvalidArgument, "reach scene", "an arm and a non-empty mesh are needed");
  if (!place.allFinite() || !std::isfinite(yaw) || !(table_size.array() > 0).all() || !table_offset.allFinite())
    throw Error(ErrorCode::InvalidArgument, "reach scene", "the place, yaw and table must be finite (the table's size positive)");
  const Mat3 R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  double low = std::numeric_limits<double>::infinity();
  for (const Vec3& v : mesh->vertices()) low = std::min(low, (R * v).z());
  ReachScene s;
  s.arm = std::move(arm);
  SceneObject t{"table", std::make_shared<const Mesh>(makeBox(table_size)), true, table_size,
                makeTransform(place + table_offset - Vec3(0, 0, 0.5 * table_size.z() + 0.001), Mat3::Identity())};
  s.objects.push_back(std::move(t));
  s.objects.push_back({name, std::move(mesh), false, Vec3::Zero(), makeTransform(place - Vec3(0, 0, low), R)});
  s.target = name;
  s.start = s.arm->home();
  return s;
}

const SceneObject* ReachScene::table() const {
  for (const auto& o : objects)
    if (o.name == "table") return &o;
  return nullptr;
}

}  // namespace eigengrasp
