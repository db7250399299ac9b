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
#include "eigengrasp/pipelines/localize_cloud.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "eigengrasp/perception/symmetry.hpp"

namespace eigengrasp::cli {
using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {
// A found model's symmetry (FORMATS: localize, symmetry): its kind, axes and the size of its finite group.
json symmetryJson(const ModelSymmetry& s) {
  json axes = json::array();
  for (const SymmetryAxis& a : s.axes)
    axes.push_back({{"axis", {a.axis.x(), a.axis.y(), a.axis.z()}}, {"point", {a.point.x(), a.point.y(), a.point.z()}}, {"order", a.order}});
  json j = {{"kind", toString(s.kind())}, {"description", s.describe()}, {"axes", std::move(axes)},
            {"rotations", s.rotations.size()}, {"open_in_view", s.open_in_view}};
  if (s.axis_open > 0.0) j["axis_open_deg"] = s.axis_open * 180.0 / M_PI;
  return j;
}
}  // namespace

int localizeCloudCommand(const LocalizeArgs& args) {
  if (!args.camera_pose.empty()) cameraPoseFrom(args.camera_pose);  // bad input before any work
  const auto t0 = std::chrono::steady_clock::now();
  const PointCloud cloud = loadPointCloud(args.cloud);
  const std::vector<CloudModel> models = loadCloudModels(args.models);
  TabletopOptions seg_options;
  seg_options.voxel = args.voxel;
  seg_options.cluster_tolerance = args.cluster_tolerance;
  if (args.euclidean) seg_options.concave_tolerance = M_PI, seg_options.support_gap = 0.0;
  const CloudObjects found_objects = localizeCloud(cloud, models, args.unknown_as_hull, seg_options, TerminationCondition::never(), 0, !args.upright_only);
  json out;
  out["format"] = "eigengrasp.localize/1";
  out["frame"] = "the cloud's (a Kinect's: camera, metres, x right, y down, z forward)";
  const TabletopResult& seg = found_objects.seg;
  out["source"] = {{"cloud", args.cloud}, {"points", cloud.points.size()}};
  out["segmentation"] = {{"status", toString(seg.status)}, {"reason", seg.reason}, {"seconds", found_objects.segmentation_seconds}, {"sampled_points", seg.sample.size()}};
  out["plane"] = {{"normal", {seg.plane.normal.x(), seg.plane.normal.y(), seg.plane.normal.z()}}, {"d", seg.plane.d}, {"inliers", seg.plane_inliers}};
  out["clusters"] = json::array();
  for (const auto& cl : found_objects.clusters) {
    json cj{{"index", cl.index}, {"points", cl.points}, {"centroid", {cl.centroid.x(), cl.centroid.y(), cl.centroid.z()}}};
    if (!models.empty()) {
      cj["registration"] = json::array();
      for (const auto& t : cl.registration) {
        if (t.size_mismatch) cj["registration"].push_back({{"model", t.model}, {"ok", false}, {"reason", t.reason}});
        else {
          json a{{"model", t.model}, {"ok", t.ok}, {"fitness", t.fitness}, {"coverage", t.coverage}, {"inlier_rmse_m", t.inlier_rmse}, {"seconds", t.seconds}, {"reason", t.reason}};
          if (t.open_turn) a["open_turn"] = true;
          if (t.checked)
            a["view_check"] = {{"status", toString(t.check.status)}, {"confidence", t.check.confidence}, {"rays", t.check.rays}, {"supported", t.check.supported},
                               {"violating", t.check.violating}, {"occluded", t.check.occluded}, {"unobserved", t.check.unobserved}, {"reason", t.check.reason}};
          cj["registration"].push_back(std::move(a));
        }
      }
    }
    out["clusters"].push_back(std::move(cj));
  }
  out["objects"] = json::array();
  const int found = static_cast<int>(found_objects.objects.size());
  for (const auto& o : found_objects.objects) {
    if (!o.reconstructed) {
      out["objects"].push_back({{"id", o.id}, {"name", o.name}, {"mesh", o.mesh_path.string()}, {"source", o.source}, {"reconstructed", false}, {"cluster", o.cluster},
                                {"T_camera_object", poseJson(o.T_camera_object)}, {"fitness", o.fitness}, {"inlier_rmse_m", o.inlier_rmse}, {"confidence", o.confidence},
                                {"symmetry", o.symmetry ? symmetryJson(*o.symmetry) : json(nullptr)}});
    } else {
      const fs::path mesh_path = (args.out.empty() ? fs::path("cluster") : fs::path(args.out).replace_extension("")).string() + "_cluster" + std::to_string(o.cluster) + ".ply";
      saveMesh(*o.mesh, mesh_path);
      out["objects"].push_back({{"id", o.id}, {"name", o.name}, {"mesh", mesh_path.string()}, {"source", o.source}, {"reconstructed", true}, {"cluster", o.cluster},
                                {"T_camera_object", poseJson(o.T_camera_object)}, {"hull_volume_m3", o.mesh->volume()}, {"completion", o.completion}});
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
