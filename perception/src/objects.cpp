#include "eigengrasp/perception/objects.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"

namespace eigengrasp {

TagRegistry TagRegistry::load(const std::filesystem::path& path) { return internal::guarded(path, [&] { return loadChecked(path); }); }

TagRegistry TagRegistry::loadChecked(const std::filesystem::path& path) {
  using namespace internal;
  const std::string file = path.string();
  const YAML::Node root = loadYaml(path, "registry");
  if (!root.IsMap()) throw Error(ErrorCode::ParseError, file, "expected a map (family, objects)");
  requireKnownKeys(root, file, "", {"family", "objects"});
  TagRegistry reg;
  if (root["family"]) reg.family = text(root["family"], file, "family");
  const YAML::Node objects = root["objects"];
  if (!objects || !objects.IsSequence() || objects.size() == 0) throw Error(ErrorCode::ParseError, file, "objects: missing (a list of objects)");
  std::map<int, std::string> owner;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const YAML::Node o = objects[i];
    const std::string key = "objects[" + std::to_string(i) + "]";
    if (!o.IsMap()) throw Error(ErrorCode::ParseError, file, key + ": expected a map (name, mesh, tag_size, tags)");
    requireKnownKeys(o, file, key, {"name", "mesh", "tag_size", "tags"});
    Entry e;
    if (!o["name"]) throw Error(ErrorCode::ParseError, file, key + ".name: missing");
    e.name = text(o["name"], file, key + ".name");
    for (const auto& other : reg.objects)
      if (other.name == e.name) throw Error(ErrorCode::ParseError, file, key + ".name: a second object named '" + e.name + "'");
    if (!o["mesh"]) throw Error(ErrorCode::ParseError, file, key + ".mesh: missing");
    e.mesh = text(o["mesh"], file, key + ".mesh");
    if (e.mesh.is_relative()) e.mesh = path.parent_path() / e.mesh;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(e.mesh, ec)) throw Error(ErrorCode::FileNotFound, file, key + ".mesh: no such file " + e.mesh.string());
    if (!o["tag_size"]) throw Error(ErrorCode::ParseError, file, key + ".tag_size: missing");
    e.tag_size = numberIn(o["tag_size"], file, key + ".tag_size", kMinTagSize, kMaxTagSize, "m");
    const YAML::Node tags = o["tags"];
    if (!tags || !tags.IsSequence() || tags.size() == 0) throw Error(ErrorCode::ParseError, file, key + ".tags: missing (a list of {id, T_object_tag})");
    for (std::size_t k = 0; k < tags.size(); ++k) {
      const YAML::Node t = tags[k];
      const std::string tk = key + ".tags[" + std::to_string(k) + "]";
      requireKnownKeys(t, file, tk, {"id", "T_object_tag"});
      if (!t["id"]) throw Error(ErrorCode::ParseError, file, tk + ".id: missing");
      const int id = static_cast<int>(integerIn(t["id"], file, tk + ".id", 0, 1 << 20));
      if (owner.count(id)) throw Error(ErrorCode::ParseError, file, tk + ".id: tag " + std::to_string(id) + " is already on " + owner[id]);
      owner[id] = e.name;
      e.T_object_tag[id] = pose(t["T_object_tag"], file, tk + ".T_object_tag");
    }
    reg.objects.push_back(std::move(e));
  }
  return reg;
}

Transform averageTransforms(const std::vector<Transform>& Ts) {
  if (Ts.empty()) throw Error(ErrorCode::InvalidArgument, "average", "no transforms");
  Vec3 t = Vec3::Zero();
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (const auto& T : Ts) {
    t += T.translation();
    const Eigen::Quaterniond q(T.linear());
    const Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
    M += v * v.transpose();  // sign-free: q and −q are the same rotation
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
  const Eigen::Vector4d v = es.eigenvectors().col(3);
  const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  return makeTransform(t / static_cast<double>(Ts.size()), q.normalized().toRotationMatrix());
}

std::vector<LocalizedObject> localizeTags(const std::vector<TagDetection>& detections, const PinholeCamera& camera,
                                          const TagRegistry& registry, TagPoseMethod method, bool load_meshes) {
  std::vector<LocalizedObject> out;
  for (const auto& entry : registry.objects) {
    std::vector<Transform> estimates;
    std::vector<int> ids;
    double sq = 0.0;
    for (const auto& d : detections) {
      const auto it = entry.T_object_tag.find(d.id);
      if (it == entry.T_object_tag.end() || d.family != registry.family) continue;
      const TagPose p = estimateTagPose(d, camera, entry.tag_size, method);
      estimates.push_back(p.T_camera_tag * it->second.inverse(Eigen::Isometry));
      ids.push_back(d.id);
      sq += p.reprojection_error * p.reprojection_error;
    }
    if (estimates.empty()) continue;
    LocalizedObject o;
    o.id = o.name = entry.name;
    o.mesh_path = entry.mesh;
    o.source = "apriltag";
    o.tags = ids;
    o.T_camera_object = averageTransforms(estimates);
    o.reprojection_error = std::sqrt(sq / static_cast<double>(estimates.size()));
    o.translation_spread = o.rotation_spread = 0.0;
    for (const auto& T : estimates) {
      o.translation_spread = std::max(o.translation_spread, (T.translation() - o.T_camera_object.translation()).norm());
      o.rotation_spread = std::max(o.rotation_spread, Eigen::AngleAxisd(T.linear().transpose() * o.T_camera_object.linear()).angle());
    }
    if (load_meshes) o.mesh = std::make_shared<const Mesh>(loadMesh(entry.mesh).mesh);
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace eigengrasp
