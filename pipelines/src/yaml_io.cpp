// The YAML pieces the scene readers share, and the reach scene file (docs/FORMATS.md, reach scene).
#include "yaml_io.hpp"

#include <algorithm>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"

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
}  // namespace eigengrasp
