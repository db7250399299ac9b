#include "eigengrasp/pipelines/localize_cloud.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {
double diagonal(const PointCloud& pc) {
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (const auto& p : pc.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}
}  // namespace

std::vector<CloudModel> loadCloudModels(const std::string& folder) {
  std::vector<CloudModel> models;
  if (folder.empty()) return models;
  if (!fs::is_directory(folder)) throw Error(ErrorCode::FileNotFound, folder, "no such models folder");
  for (const auto& e : fs::directory_iterator(folder)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    CloudModel m{e.path().stem().string(), e.path(), {}, nullptr, 0.0, nullptr};
    if (ext == ".pcd" || ext == ".ply") {
      m.cloud = loadPointCloud(e.path());
      m.mesh = std::make_shared<const Mesh>(convexHullMesh(m.cloud.points));  // a cloud model's hull, its frame
    } else if (ext == ".obj" || ext == ".stl") {
      m.mesh = std::make_shared<const Mesh>(loadMesh(e.path()).mesh);
      m.cloud = sampleSurface(*m.mesh, 0.003);
    } else {
      continue;
    }
    m.diagonal = diagonal(m.cloud);
    // A mesh is rendered by rays; a scanned model by its own points (its hull would bulge).
    m.verifier = ext == ".pcd" || ext == ".ply" ? std::make_shared<const PoseVerifier>(m.cloud) : std::make_shared<const PoseVerifier>(m.mesh);
    models.push_back(std::move(m));
  }
  std::sort(models.begin(), models.end(), [](const CloudModel& a, const CloudModel& b) { return a.name < b.name; });
  if (models.empty()) throw Error(ErrorCode::InvalidArgument, folder, "no model (PCD, PLY, OBJ, STL) in the folder");
  return models;
}

CloudObjects localizeCloud(const PointCloud& cloud, const std::vector<CloudModel>& models, bool unknown_as_hull, const TabletopOptions& options,
                           const TerminationCondition& stop) {
  CloudObjects r;
  const auto t0 = std::chrono::steady_clock::now();
  r.seg = segmentTabletop(cloud, options);
  r.segmentation_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const RangeImage view(cloud);  // what the sensor saw, for the pose checks
  for (std::size_t k = 0; k < r.seg.clusters.size(); ++k) {
    if (const StopReason why = stop.why({static_cast<long>(k), static_cast<int>(r.objects.size())}); why != StopReason::None) {
      r.stopped = why;
      break;
    }
    PointCloud part;
    for (int i : r.seg.clusters[k]) part.points.push_back(cloud.points[static_cast<std::size_t>(i)]);
    Vec3 c = Vec3::Zero();
    for (const auto& p : part.points) c += p;
    c /= static_cast<double>(part.points.size());
    ClusterReport cj{static_cast<int>(k), part.points.size(), c, {}};
    // Known models first: the best accepted fit.
    RegistrationResult best;
    PoseCheck best_check;
    const CloudModel* best_model = nullptr;
    std::vector<RegistrationAttempt>& tried = cj.registration;
    const double part_diagonal = diagonal(part);
    for (const auto& m : models) {
      // A cluster far smaller or larger than the model is not it (a view shows at least a third of it).
      const double ratio = part_diagonal / std::max(m.diagonal, 1e-9);
      if (ratio < 0.3 || ratio > 1.5) {
        tried.push_back({m.name, false, true, 0.0, 0.0, 0.0, 0.0, "size does not match (cluster / model extent " + std::to_string(ratio) + ")", false, {}});
        continue;
      }
      const RegistrationResult reg = registerModel(m.cloud, part);
      RegistrationAttempt a{m.name, reg.ok, false, reg.fitness, reg.coverage, reg.inlier_rmse, reg.seconds, reg.reason, false, {}};
      if (reg.ok) {
        // A fit is only a hypothesis: the placed model must also be what the sensor saw.
        a.checked = true;
        a.check = m.verifier ? m.verifier->check(view, reg.T_scene_model) : PoseVerifier(m.cloud).check(view, reg.T_scene_model);
        a.ok = a.check.ok();
        if (!a.ok) a.reason = a.check.reason;
      }
      if (a.ok && (!best_model || reg.fitness > best.fitness)) best = reg, best_check = a.check, best_model = &m;
      tried.push_back(std::move(a));
    }
    LocalizedObject o;
    o.cluster = static_cast<int>(k);
    if (best_model) {
      o.id = o.name = best_model->name;
      o.mesh = best_model->mesh;
      o.mesh_path = best_model->file;
      o.T_camera_object = best.T_scene_model;
      o.source = "registration";
      o.fitness = best.fitness;
      o.inlier_rmse = best.inlier_rmse;
      o.confidence = best_check.confidence;
      r.objects.push_back(std::move(o));
    } else if (unknown_as_hull) {
      // Reconstructed: the cluster's convex hull, in a frame at its centroid.
      std::vector<Vec3> local;
      for (const auto& p : part.points) local.push_back(p - c);
      o.id = "cluster_" + std::to_string(k);
      o.name = "unknown";
      o.mesh = std::make_shared<const Mesh>(convexHullMesh(local));
      o.T_camera_object = makeTransform(c, Mat3::Identity());
      o.source = "reconstructed";
      o.reconstructed = true;
      r.objects.push_back(std::move(o));
    }
    r.clusters.push_back(std::move(cj));
  }
  return r;
}

}  // namespace eigengrasp
