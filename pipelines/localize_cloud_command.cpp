// eigengrasp localize --cloud: tabletop segmentation, registration of known models (--models), convex
// hulls of the rest (--unknown-as-hull).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/perception/point_cloud.hpp"

namespace eigengrasp::cli {
using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {
struct Model {
  std::string name;
  fs::path file;
  PointCloud cloud;
  double diagonal = 0.0;  // of its bounding box, m
};
double diagonal(const PointCloud& pc) {
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (const auto& p : pc.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}
}  // namespace

int localizeCloudCommand(const LocalizeArgs& args) {
  if (!args.camera_pose.empty()) cameraPoseFrom(args.camera_pose);  // bad input before any work
  const auto t0 = std::chrono::steady_clock::now();
  const PointCloud cloud = loadPointCloud(args.cloud);
  std::vector<Model> models;
  if (!args.models.empty()) {
    if (!fs::is_directory(args.models)) throw Error(ErrorCode::FileNotFound, args.models, "no such models folder");
    for (const auto& e : fs::directory_iterator(args.models)) {
      const std::string ext = e.path().extension().string();
      if (ext == ".pcd" || ext == ".ply") models.push_back({e.path().stem().string(), e.path(), loadPointCloud(e.path())});
      else if (ext == ".obj" || ext == ".stl") models.push_back({e.path().stem().string(), e.path(), sampleSurface(loadMesh(e.path()).mesh, 0.003)});
    }
    std::sort(models.begin(), models.end(), [](const Model& a, const Model& b) { return a.name < b.name; });
    for (auto& m : models) m.diagonal = diagonal(m.cloud);
    if (models.empty()) throw Error(ErrorCode::InvalidArgument, args.models, "no model (PCD, PLY, OBJ, STL) in the folder");
  }
  TabletopOptions seg_options;
  seg_options.voxel = args.voxel;
  seg_options.cluster_tolerance = args.cluster_tolerance;
  if (args.euclidean) seg_options.concave_tolerance = M_PI, seg_options.support_gap = 0.0;
  const TabletopResult seg = segmentTabletop(cloud, seg_options);
  const double seg_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json out;
  out["format"] = "eigengrasp.localize/1";
  out["frame"] = "the cloud's (a Kinect's: camera, metres, x right, y down, z forward)";
  out["source"] = {{"cloud", args.cloud}, {"points", cloud.points.size()}};
  out["segmentation"] = {{"status", toString(seg.status)}, {"reason", seg.reason}, {"seconds", seg_s}, {"sampled_points", seg.sample.size()}};
  out["plane"] = {{"normal", {seg.plane.normal.x(), seg.plane.normal.y(), seg.plane.normal.z()}}, {"d", seg.plane.d}, {"inliers", seg.plane_inliers}};
  out["clusters"] = json::array();
  out["objects"] = json::array();
  int found = 0;
  for (std::size_t k = 0; k < seg.clusters.size(); ++k) {
    PointCloud part;
    for (int i : seg.clusters[k]) part.points.push_back(cloud.points[static_cast<std::size_t>(i)]);
    Vec3 c = Vec3::Zero();
    for (const auto& p : part.points) c += p;
    c /= static_cast<double>(part.points.size());
    json cj{{"index", k}, {"points", part.points.size()}, {"centroid", {c.x(), c.y(), c.z()}}};
    // Known models first: the best accepted fit.
    RegistrationResult best;
    const Model* best_model = nullptr;
    json tried = json::array();
    const double part_diagonal = diagonal(part);
    for (const auto& m : models) {
      // A cluster far smaller or larger than the model is not it (a view shows at least a third of it).
      const double ratio = part_diagonal / std::max(m.diagonal, 1e-9);
      if (ratio < 0.3 || ratio > 1.5) {
        tried.push_back({{"model", m.name}, {"ok", false}, {"reason", "size does not match (cluster / model extent " + std::to_string(ratio) + ")"}});
        continue;
      }
      const RegistrationResult r = registerModel(m.cloud, part);
      tried.push_back({{"model", m.name}, {"ok", r.ok}, {"fitness", r.fitness}, {"coverage", r.coverage}, {"inlier_rmse_m", r.inlier_rmse}, {"seconds", r.seconds}, {"reason", r.reason}});
      if (r.ok && (!best_model || r.fitness > best.fitness)) best = r, best_model = &m;
    }
    if (!models.empty()) cj["registration"] = tried;
    if (best_model) {
      out["objects"].push_back({{"id", best_model->name}, {"name", best_model->name}, {"mesh", best_model->file.string()}, {"source", "registration"},
                                {"reconstructed", false}, {"cluster", k}, {"T_camera_object", poseJson(best.T_scene_model)},
                                {"fitness", best.fitness}, {"inlier_rmse_m", best.inlier_rmse}});
      ++found;
    } else if (args.unknown_as_hull) {
      // Reconstructed: the cluster's convex hull, in a frame at its centroid, written beside the JSON.
      std::vector<Vec3> local;
      for (const auto& p : part.points) local.push_back(p - c);
      const Mesh hull = convexHullMesh(local);
      const fs::path mesh_path = (args.out.empty() ? fs::path("cluster") : fs::path(args.out).replace_extension("")).string() + "_cluster" + std::to_string(k) + ".ply";
      saveMesh(hull, mesh_path);
      out["objects"].push_back({{"id", "cluster_" + std::to_string(k)}, {"name", "unknown"}, {"mesh", mesh_path.string()}, {"source", "reconstructed"},
                                {"reconstructed", true}, {"cluster", k}, {"T_camera_object", poseJson(makeTransform(c, Mat3::Identity()))},
                                {"hull_volume_m3", hull.volume()}});
      ++found;
    }
    out["clusters"].push_back(cj);
  }
  out["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out["status"] = found > 0 ? "found" : (seg.status == TabletopResult::Status::NoPlane ? "no_plane" : "no_object");
  out["reason"] = found > 0 ? std::to_string(found) + " objects" : seg.status != TabletopResult::Status::Ok ? seg.reason
                                                           : models.empty() && !args.unknown_as_hull
                                                               ? std::to_string(seg.clusters.size()) + " clusters; give --models or --unknown-as-hull to make objects of them"
                                                               : "no cluster matched a model";
  std::printf("%s: %s; %s (%.0f ms)\n", out["status"].get<std::string>().c_str(), out["reason"].get<std::string>().c_str(), seg.reason.c_str(),
              1e3 * out["seconds"].get<double>());
  addWorldPoses(out, args.camera_pose);
  writeJsonFile(out, args.out);
  if (!args.annotate.empty()) {
    saveSegmentationImage(cloud, seg, args.annotate);
    std::printf("wrote %s\n", args.annotate.c_str());
  }
  return found > 0 ? 0 : 1;
}

}  // namespace eigengrasp::cli
