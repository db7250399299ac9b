// eigengrasp localize --cloud: tabletop segmentation, registration of known models (--models), convex
// hulls of the rest (--unknown-as-hull).
#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "localize_cloud.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/perception/point_cloud.hpp"

namespace eigengrasp::cli {
using json = nlohmann::ordered_json;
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
    CloudModel m{e.path().stem().string(), e.path(), {}, nullptr, 0.0};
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
    models.push_back(std::move(m));
  }
  std::sort(models.begin(), models.end(), [](const CloudModel& a, const CloudModel& b) { return a.name < b.name; });
  if (models.empty()) throw Error(ErrorCode::InvalidArgument, folder, "no model (PCD, PLY, OBJ, STL) in the folder");
  return models;
}

CloudObjects localizeCloud(const PointCloud& cloud, const std::vector<CloudModel>& models, bool unknown_as_hull, const TabletopOptions& options) {
  CloudObjects r;
  r.clusters = nlohmann::ordered_json::array();
  const auto t0 = std::chrono::steady_clock::now();
  r.seg = segmentTabletop(cloud, options);
  r.segmentation_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (std::size_t k = 0; k < r.seg.clusters.size(); ++k) {
    PointCloud part;
    for (int i : r.seg.clusters[k]) part.points.push_back(cloud.points[static_cast<std::size_t>(i)]);
    Vec3 c = Vec3::Zero();
    for (const auto& p : part.points) c += p;
    c /= static_cast<double>(part.points.size());
    nlohmann::ordered_json cj{{"index", k}, {"points", part.points.size()}, {"centroid", {c.x(), c.y(), c.z()}}};
    // Known models first: the best accepted fit.
    RegistrationResult best;
    const CloudModel* best_model = nullptr;
    nlohmann::ordered_json tried = nlohmann::ordered_json::array();
    const double part_diagonal = diagonal(part);
    for (const auto& m : models) {
      // A cluster far smaller or larger than the model is not it (a view shows at least a third of it).
      const double ratio = part_diagonal / std::max(m.diagonal, 1e-9);
      if (ratio < 0.3 || ratio > 1.5) {
        tried.push_back({{"model", m.name}, {"ok", false}, {"reason", "size does not match (cluster / model extent " + std::to_string(ratio) + ")"}});
        continue;
      }
      const RegistrationResult reg = registerModel(m.cloud, part);
      tried.push_back({{"model", m.name}, {"ok", reg.ok}, {"fitness", reg.fitness}, {"coverage", reg.coverage}, {"inlier_rmse_m", reg.inlier_rmse}, {"seconds", reg.seconds}, {"reason", reg.reason}});
      if (reg.ok && (!best_model || reg.fitness > best.fitness)) best = reg, best_model = &m;
    }
    if (!models.empty()) cj["registration"] = tried;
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
    r.clusters.push_back(cj);
  }
  return r;
}

int localizeCloudCommand(const LocalizeArgs& args) {
  if (!args.camera_pose.empty()) cameraPoseFrom(args.camera_pose);  // bad input before any work
  const auto t0 = std::chrono::steady_clock::now();
  const PointCloud cloud = loadPointCloud(args.cloud);
  const std::vector<CloudModel> models = loadCloudModels(args.models);
  TabletopOptions seg_options;
  seg_options.voxel = args.voxel;
  seg_options.cluster_tolerance = args.cluster_tolerance;
  if (args.euclidean) seg_options.concave_tolerance = M_PI, seg_options.support_gap = 0.0;
  const CloudObjects found_objects = localizeCloud(cloud, models, args.unknown_as_hull, seg_options);
  json out;
  out["format"] = "eigengrasp.localize/1";
  out["frame"] = "the cloud's (a Kinect's: camera, metres, x right, y down, z forward)";
  const TabletopResult& seg = found_objects.seg;
  out["source"] = {{"cloud", args.cloud}, {"points", cloud.points.size()}};
  out["segmentation"] = {{"status", toString(seg.status)}, {"reason", seg.reason}, {"seconds", found_objects.segmentation_seconds}, {"sampled_points", seg.sample.size()}};
  out["plane"] = {{"normal", {seg.plane.normal.x(), seg.plane.normal.y(), seg.plane.normal.z()}}, {"d", seg.plane.d}, {"inliers", seg.plane_inliers}};
  out["clusters"] = found_objects.clusters;
  out["objects"] = json::array();
  const int found = static_cast<int>(found_objects.objects.size());
  for (const auto& o : found_objects.objects) {
    if (!o.reconstructed) {
      out["objects"].push_back({{"id", o.id}, {"name", o.name}, {"mesh", o.mesh_path.string()}, {"source", o.source}, {"reconstructed", false}, {"cluster", o.cluster},
                                {"T_camera_object", poseJson(o.T_camera_object)}, {"fitness", o.fitness}, {"inlier_rmse_m", o.inlier_rmse}});
    } else {
      const fs::path mesh_path = (args.out.empty() ? fs::path("cluster") : fs::path(args.out).replace_extension("")).string() + "_cluster" + std::to_string(o.cluster) + ".ply";
      saveMesh(*o.mesh, mesh_path);
      out["objects"].push_back({{"id", o.id}, {"name", o.name}, {"mesh", mesh_path.string()}, {"source", o.source}, {"reconstructed", true}, {"cluster", o.cluster},
                                {"T_camera_object", poseJson(o.T_camera_object)}, {"hull_volume_m3", o.mesh->volume()}});
    }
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
