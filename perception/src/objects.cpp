#include "eigengrasp/perception/objects.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"

namespace eigengrasp {

namespace {
[[noreturn]] void bad(const std::filesystem::path& file, const std::string& key, const std::string& why) {
  throw Error(ErrorCode::ParseError, file.string(), key + ": " + why);
}
std::vector<double> numbers(const YAML::Node& n, const std::filesystem::path& file, const std::string& key, std::size_t size) {
  if (!n || !n.IsSequence() || n.size() != size) bad(file, key, "expected " + std::to_string(size) + " numbers");
  std::vector<double> v;
  for (const auto& x : n) {
    double d = 0.0;
    try {
      d = x.as<double>();
    } catch (const YAML::Exception&) {
      bad(file, key, "not a number");
    }
    if (!std::isfinite(d)) bad(file, key, "not finite");
    v.push_back(d);
  }
  return v;
}
}  // namespace

TagRegistry TagRegistry::load(const std::filesystem::path& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::BadFile&) {
    throw Error(ErrorCode::FileNotFound, path.string(), "no such registry file");
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::ParseError, path.string(), "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  TagRegistry reg;
  if (root["family"]) reg.family = root["family"].as<std::string>();
  if (!root["objects"] || !root["objects"].IsSequence()) bad(path, "objects", "missing (a list of objects)");
  std::map<int, std::string> owner;
  for (std::size_t i = 0; i < root["objects"].size(); ++i) {
    const YAML::Node o = root["objects"][i];
    const std::string key = "objects[" + std::to_string(i) + "]";
    Entry e;
    if (!o["name"]) bad(path, key + ".name", "missing");
    e.name = o["name"].as<std::string>();
    if (!o["mesh"]) bad(path, key + ".mesh", "missing");
    e.mesh = o["mesh"].as<std::string>();
    if (e.mesh.is_relative()) e.mesh = path.parent_path() / e.mesh;
    if (!o["tag_size"]) bad(path, key + ".tag_size", "missing");
    e.tag_size = numbers(YAML::Node(std::vector<double>{o["tag_size"].as<double>()}), path, key + ".tag_size", 1)[0];
    if (!(e.tag_size > 0.0)) bad(path, key + ".tag_size", "must be positive (m)");
    if (!o["tags"] || !o["tags"].IsSequence() || o["tags"].size() == 0) bad(path, key + ".tags", "missing (a list of {id, T_object_tag})");
    for (std::size_t k = 0; k < o["tags"].size(); ++k) {
      const YAML::Node t = o["tags"][k];
      const std::string tk = key + ".tags[" + std::to_string(k) + "]";
      if (!t["id"]) bad(path, tk + ".id", "missing");
      const int id = t["id"].as<int>();
      if (owner.count(id)) bad(path, tk + ".id", "tag " + std::to_string(id) + " is already on " + owner[id]);
      owner[id] = e.name;
      Transform T = Transform::Identity();
      if (t["T_object_tag"]) {
        const YAML::Node p = t["T_object_tag"];
        if (!p.IsMap()) bad(path, tk + ".T_object_tag", "expected {translation, rpy} or {translation, quaternion_wxyz}");
        for (const auto& kv : p) {
          const std::string k2 = kv.first.as<std::string>();
          if (k2 != "translation" && k2 != "rpy" && k2 != "quaternion_wxyz") bad(path, tk + ".T_object_tag." + k2, "unknown key (translation, rpy, quaternion_wxyz)");
        }
        if (p["rpy"] && p["quaternion_wxyz"]) bad(path, tk + ".T_object_tag", "give rpy or quaternion_wxyz, not both");
        const auto tr = numbers(p["translation"], path, tk + ".T_object_tag.translation", 3);
        Mat3 R = Mat3::Identity();
        if (p["quaternion_wxyz"]) {
          const auto q = numbers(p["quaternion_wxyz"], path, tk + ".T_object_tag.quaternion_wxyz", 4);
          const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
          if (!(quat.norm() > 1e-9)) bad(path, tk + ".T_object_tag.quaternion_wxyz", "zero");
          R = quat.normalized().toRotationMatrix();
        } else if (p["rpy"]) {
          const auto rpy = numbers(p["rpy"], path, tk + ".T_object_tag.rpy", 3);
          R = rotationFromRpy(rpy[0], rpy[1], rpy[2]);
        }
        T = makeTransform(Vec3(tr[0], tr[1], tr[2]), R);
      }
      e.T_object_tag[id] = T;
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
