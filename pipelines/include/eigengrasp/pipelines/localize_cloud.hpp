#pragma once
/// \file localize_cloud.hpp
/// Objects from a tabletop point cloud: segmentation, registration of known models, convex hulls of the
/// rest. What `eigengrasp localize --cloud` and `eigengrasp run` call.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/perception/objects.hpp"
#include "eigengrasp/core/termination.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "eigengrasp/perception/symmetry.hpp"
#include "eigengrasp/perception/verify.hpp"

namespace eigengrasp {

class ModelCache;  ///< private to localize_cloud.cpp
struct CloudModel {
  std::string name;
  std::filesystem::path file;
  PointCloud cloud;                  ///< what is registered
  std::shared_ptr<const Mesh> mesh;  ///< what the planner grasps: the mesh, or a cloud model's convex hull
  double diagonal = 0.0;             ///< of its bounding box, m
  std::shared_ptr<const PoseVerifier> verifier;  ///< `mesh` in a ray-casting scene: checks a pose against the view
  bool scanned = false;  ///< a point model (PCD, PLY): `mesh` is only its points' convex hull
  /// Its symmetry (detectSymmetry), when made beforehand; else localizeCloud makes it for each call that
  /// needs it (a model found, or one nearly of revolution to be turned).
  std::shared_ptr<const ModelSymmetry> symmetry;
  /// Its points and features made ready for registration (loadCloudModels makes it; else localizeCloud
  /// makes it for each call).
  std::shared_ptr<const RegistrationModel> registration;
  /// Where what localizeCloud makes of a model only when it needs it is kept (its symmetry, when
  /// `symmetry` is empty, and its near-symmetries; its extent standing and the faces it can rest on):
  /// made by the first call that needs it, then shared by the later calls and their threads. loadCloudModels gives every model one; without it, each call
  /// makes its own.
  std::shared_ptr<ModelCache> cache;
};
/// An empty cache, for a CloudModel made by the caller.
std::shared_ptr<ModelCache> makeModelCache();
/// Every PCD, PLY, OBJ or STL in a folder (none for an empty name). Throws for a missing or empty folder.
std::vector<CloudModel> loadCloudModels(const std::string& folder);

/// One model tried on one cluster.
struct RegistrationAttempt {
  std::string model;
  bool ok = false;             ///< registered and confirmed by the view: a candidate for the cluster
  bool size_mismatch = false;  ///< not registered: the cluster's extent does not fit the model's
  double fitness = 0.0, coverage = 0.0, inlier_rmse = 0.0, seconds = 0.0;
  std::string reason;          ///< why it was rejected: the registration's, or the view check's
  bool checked = false;        ///< the registration fitted, and its pose went to the view check
  PoseCheck check;             ///< that check (when `checked`)
  Transform T_camera_object{Transform::Identity()};  ///< the registered pose (when `checked`), confirmed or not
  /// Confirmed, but the view leaves the turn about the model's near axis (ModelSymmetry::near_axis) open:
  /// the feature that decides it is hidden. The object's symmetry then says so.
  bool open_turn = false;
};
struct ClusterReport {
  int index = 0;
  std::size_t points = 0;
  Vec3 centroid{Vec3::Zero()};
  std::vector<RegistrationAttempt> registration;  ///< every model tried, in the models' order
};
struct CloudObjects {
  TabletopResult seg;
  double segmentation_seconds = 0.0;
  std::vector<LocalizedObject> objects;  ///< camera (cloud) frame; `cluster` set
  std::vector<ClusterReport> clusters;   ///< per cluster: points, centroid, each registration tried
  StopReason stopped = StopReason::None; ///< the condition fired before every cluster was tried
};
/// Registers every model to every cluster of a plausible size, checks each fitted pose against the view
/// (the cloud seen from its viewpoint: PoseVerifier) and keeps the best fit the view confirms; a fit the
/// view refutes is a rejected attempt with its reason, never an object. Clusters no model fits become
/// convex hulls when `unknown_as_hull` is set. Clusters are tried by `threads` workers (0: one a core),
/// the result the same for any number; `stop` is asked before each cluster (steps: the clusters started).
/// A model is tried standing as it was scanned (its +z up) and, with `resting_faces`, lying on each of
/// its other stable faces whose extent the cluster fits (a box on its side; slower where many clusters
/// fit some face). Throws InvalidArgument for threads outside [0, 256].
CloudObjects localizeCloud(const PointCloud& cloud, const std::vector<CloudModel>& models, bool unknown_as_hull, const TabletopOptions& options = {},
                           const TerminationCondition& stop = TerminationCondition::never(), int threads = 0, bool resting_faces = true);

}  // namespace eigengrasp
