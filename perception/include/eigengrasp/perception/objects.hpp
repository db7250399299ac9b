#pragma once
/// \file objects.hpp
/// What perception hands the planner: objects with a pose, a mesh and an id; and the registry that maps
/// AprilTag ids to known objects (docs/FORMATS.md, tag registry).
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/core/mesh.hpp"
#include "eigengrasp/perception/apriltag.hpp"

namespace eigengrasp {

struct ModelSymmetry;

struct LocalizedObject {
  std::string id;    ///< the registry's object name, or "cluster_<k>" for an unknown one
  std::string name;
  std::shared_ptr<const Mesh> mesh;  ///< object frame, m (null if the registry's mesh was not loaded)
  std::filesystem::path mesh_path;
  Transform T_camera_object{Transform::Identity()};
  std::string source;  ///< "apriltag", "registration" or "reconstructed"
  bool reconstructed = false;
  /// How a reconstructed object's unseen side was filled in: "extruded_to_table" (the hull of the seen
  /// points and their drop onto the table), or "" (the seen points' hull alone).
  std::string completion;
  // Error estimates (NaN when they do not apply):
  double reprojection_error = std::nan("");  ///< px, RMS over the tags' corners (apriltag)
  double translation_spread = std::nan("");  ///< m, largest distance of one tag's estimate from the fused one
  double rotation_spread = std::nan("");     ///< rad, the same for the orientation
  double fitness = std::nan("");             ///< registration: share of model points with a scene point within the inlier distance
  double inlier_rmse = std::nan("");         ///< registration: m
  /// registration: the share of the placed model's observable surface the view confirms (PoseCheck)
  double confidence = std::nan("");
  /// registration: the model's symmetry (perception/symmetry.hpp); the pose is one of T·S, S in its group,
  /// all equally true. Null when not known (tags, hulls); a model without symmetry has an empty one.
  std::shared_ptr<const ModelSymmetry> symmetry;
  std::vector<int> tags;                     ///< the tag ids it was seen by
  int cluster = -1;                          ///< the segmentation cluster it came from (point clouds)
};

/// Known objects by tag: each has a mesh, a tag size and the pose of each of its tags on it.
struct TagRegistry {
  struct Entry {
    std::string name;
    std::filesystem::path mesh;  ///< absolute, or relative to the registry file as written
    double tag_size = 0.0;       ///< m, the black square's edge
    std::map<int, Transform> T_object_tag;
  };
  std::vector<Entry> objects;
  std::string family = "tag36h11";

  /// Reads a registry YAML. Throws FileNotFound, or ParseError naming the file and key.
  static TagRegistry load(const std::filesystem::path& path);

private:
  static TagRegistry loadChecked(const std::filesystem::path& path);

public:
};

/// Objects of the registry seen in `detections`: each tag's pose, then the object pose fused over its
/// tags (translation mean, rotation by quaternion averaging), with the spread as its error. Tags that are
/// not in the registry are ignored. Meshes are loaded when `load_meshes` is set.
std::vector<LocalizedObject> localizeTags(const std::vector<TagDetection>& detections, const PinholeCamera& camera,
                                          const TagRegistry& registry, TagPoseMethod method = TagPoseMethod::IppeSquare,
                                          bool load_meshes = true);

/// The average of rigid transforms: mean translation, and the rotation whose quaternion is the principal
/// eigenvector of Σ q qᵀ (Markley et al.). Throws on an empty list.
Transform averageTransforms(const std::vector<Transform>& transforms);

}  // namespace eigengrasp
