// eigengrasp localize: objects from what a camera sees. The image form detects AprilTags and, with a
// registry, the objects they are on; without one, --tag-size reports each tag alone.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/perception/objects.hpp"

namespace eigengrasp::cli {
using json = nlohmann::ordered_json;

namespace {
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
}  // namespace

int localizeCommand(const LocalizeArgs& args) {
  if (!args.cloud.empty()) return localizeCloudCommand(args);
  if (args.image.empty()) throw Error(ErrorCode::InvalidArgument, "localize", "give --image (with --camera) or --cloud");
  if (args.camera.empty()) throw Error(ErrorCode::InvalidArgument, "localize", "--camera is required with --image (the intrinsics)");
  if (args.registry.empty() && !(args.tag_size > 0.0)) throw Error(ErrorCode::InvalidArgument, "localize", "give --registry, or --tag-size METRES for tags alone");
  if (args.tag_size != 0.0 && !(args.tag_size >= kMinTagSize && args.tag_size <= kMaxTagSize))
    throw Error(ErrorCode::InvalidArgument, "--tag-size", "must be in [0.001, 10] m (the black square's edge)");
  if (!args.camera_pose.empty()) cameraPoseFrom(args.camera_pose);  // bad input before any work
  const PinholeCamera camera = loadCamera(args.camera);
  TagRegistry registry;
  if (!args.registry.empty()) registry = TagRegistry::load(args.registry);
  TagDetectorOptions o;
  o.family = args.registry.empty() ? args.family : registry.family;
  o.quad_decimate = args.decimate;
  o.threads = args.threads;
  o.refine_edges = !args.no_refine;
  const TagPoseMethod method = args.pose == "apriltag" ? TagPoseMethod::AprilTag : TagPoseMethod::IppeSquare;
  if (args.pose != "apriltag" && args.pose != "ippe") throw Error(ErrorCode::InvalidArgument, "--pose", "unknown method '" + args.pose + "' (ippe, apriltag)");
  const TagDetector detector(o);
  const GrayImage image = loadGrayImage(args.image);
  camera.requireImageSize(image.width, image.height, args.image);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<TagDetection> detections = detector.detect(image);
  const double detect_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  json out;
  out["format"] = "eigengrasp.localize/1";
  out["frame"] = "camera: metres; x right, y down, z forward (optical axis)";
  out["source"] = {{"image", args.image}, {"camera", args.camera}, {"family", o.family}};
  out["detect_s"] = detect_s;
  out["tags"] = json::array();
  std::vector<std::optional<TagPose>> poses;  // none for a tag without a size (not in the registry, no --tag-size)
  for (const auto& d : detections) {
    double size = args.tag_size;
    for (const auto& e : registry.objects)
      if (e.T_object_tag.count(d.id)) size = e.tag_size;
    json t{{"id", d.id}, {"family", d.family}, {"hamming", d.hamming}, {"decision_margin", d.decision_margin}};
    t["corners_px"] = json::array();
    for (const auto& c : d.corners) t["corners_px"].push_back({c.x(), c.y()});
    if (size > 0.0) {
      const TagPose p = estimateTagPose(d, camera, size, method);
      poses.push_back(p);
      t["tag_size_m"] = size;
      t["T_camera_tag"] = poseJson(p.T_camera_tag);
      t["reprojection_error_px"] = p.reprojection_error;
    } else {
      poses.emplace_back();
    }
    out["tags"].push_back(t);
  }
  out["objects"] = json::array();
  std::size_t found = detections.size();
  if (!args.registry.empty()) {
    // The meshes are loaded: an object whose mesh cannot be read is bad input, never "found".
    const std::vector<LocalizedObject> objects = localizeTags(detections, camera, registry, method, true);
    for (const auto& ob : objects) {
      json j{{"id", ob.id}, {"name", ob.name}, {"mesh", ob.mesh_path.string()}, {"source", ob.source}, {"reconstructed", ob.reconstructed}};
      j["T_camera_object"] = poseJson(ob.T_camera_object);
      j["tags"] = ob.tags;
      j["reprojection_error_px"] = number(ob.reprojection_error);
      j["translation_spread_m"] = number(ob.translation_spread);
      j["rotation_spread_rad"] = number(ob.rotation_spread);
      out["objects"].push_back(j);
    }
    found = objects.size();
  }
  out["status"] = found > 0 ? "found" : (detections.empty() ? "no_tag" : "no_object");
  out["reason"] = found > 0 ? std::to_string(found) + (args.registry.empty() ? " tags" : " objects") + " found"
                            : (detections.empty() ? "no " + o.family + " tag in the image"
                                                  : std::to_string(detections.size()) + " tags seen, none of them in the registry");
  std::printf("%s: %s (%zu tags, detection %.1f ms)\n", out["status"].get<std::string>().c_str(), out["reason"].get<std::string>().c_str(),
              detections.size(), 1e3 * detect_s);
  for (std::size_t i = 0; i < detections.size(); ++i)
    if (poses[i]) {
      const Vec3 t = poses[i]->T_camera_tag.translation();
      std::printf("  tag %d at (%.3f, %.3f, %.3f) m, reprojection %.2f px\n", detections[i].id, t.x(), t.y(), t.z(), poses[i]->reprojection_error);
    }
  addWorldPoses(out, args.camera_pose);
  writeJsonFile(out, args.out);
  if (!args.annotate.empty()) {
    double axis = args.tag_size > 0 ? 0.5 * args.tag_size : 0.03;
    if (!registry.objects.empty()) axis = 0.5 * registry.objects.front().tag_size;
    saveAnnotatedImage(args.image, detections, poses, camera, axis, args.annotate);
    std::printf("wrote %s\n", args.annotate.c_str());
  }
  return found > 0 ? 0 : 1;
}

}  // namespace eigengrasp::cli
