#pragma once
/// \file point_cloud.hpp
/// Point clouds (PCD and PLY through PCL), tabletop segmentation, registration of known models and
/// convex-hull reconstruction of unknown ones. PCL stays inside perception/src (its headers are slow to
/// compile); this header has none. Units: metres, in the cloud's own frame (the camera's for a Kinect).
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/core/mesh.hpp"

namespace eigengrasp {

struct PointCloud {
  std::vector<Vec3> points;
  std::vector<int> labels;  ///< per point, when the file has a "label" field (else empty)
  Vec3 viewpoint{Vec3::Zero()};  ///< where the sensor was, in the cloud's frame (a PCD's VIEWPOINT), m
  bool empty() const { return points.empty(); }
};

/// Reads a PCD or PLY cloud. Points with a NaN or infinite coordinate are dropped (a Kinect frame marks
/// missing depth so). Throws FileNotFound, or ParseError for an unreadable file or one with no finite point.
PointCloud loadPointCloud(const std::filesystem::path& path);
void savePointCloudPcd(const PointCloud& cloud, const std::filesystem::path& path);

/// One point per occupied voxel: the input point nearest the voxel's centroid (so labels carry over);
/// returns indices into `cloud`, ordered by voxel. leaf > 0, m.
std::vector<int> voxelDownsample(const PointCloud& cloud, double leaf);

struct Plane {
  Vec3 normal{Vec3::UnitZ()};  ///< unit; points above the table have n·p + d > 0
  double d = 0.0;
  double signedDistance(const Vec3& p) const { return normal.dot(p) + d; }
};

struct TabletopOptions {
  double voxel = 0.005;              ///< m
  double plane_distance = 0.01;      ///< RANSAC inlier band, m
  int plane_iterations = 1000;
  double min_height = 0.01;          ///< points this far above the plane and more belong to objects, m
  double max_height = 0.5;           ///< … and less
  /// Hysteresis below min_height, for flat objects (a wrench lying down is mostly under 1 cm): a cluster
  /// that rises no more than grow_max_height above the plane takes in the lower points next to it (within
  /// grow_radius, and on from those) that stand at least this high and whose neighbourhood's median
  /// height is as high; the table's noise does not pass a median. A taller object keeps its cut (the
  /// table's points by its foot would pass and pull its fit down). 0: never, m.
  double grow_height = 0.004;
  double grow_max_height = 0.03;     ///< m
  double grow_radius = 0.01;         ///< m
  double cluster_tolerance = 0.02;   ///< Euclidean clustering distance, m
  /// Two points within cluster_tolerance are not joined when they meet at a concave crease: their normals
  /// (towards the viewpoint) turn towards each other by more than this, rad. Touching and stacked objects
  /// meet at such creases; an object's own faces meet at convex edges. π: plain Euclidean clustering.
  double concave_tolerance = 0.35;
  double normal_radius = 0.015;      ///< support of the normals (PCA of the neighbours), m
  double convex_reach = 0.0125;        ///< points across a convex edge are joined up to this far apart, m
  /// A point this far behind its neighbours' mean (along its normal, away from the viewpoint) lies in a
  /// concave crease, where normals blend across it: it joins nothing until the pieces are formed, m.
  double valley_depth = 0.001;
  /// A piece whose lowest point is this far above min_height, resting on no other piece, joins a piece
  /// behind it (seen from the viewpoint) that rises above that point and whose footprint (on the plane)
  /// comes within overhang_reach: an overhang seen across a gap in the depth. 0: never, m.
  double support_gap = 0.015;
  double overhang_reach = 0.04;  ///< m
  int min_cluster_points = 50;       ///< after downsampling
  int max_cluster_points = 100000;
  double min_plane_fraction = 0.05;  ///< a plane with fewer inliers (of the downsampled cloud) is not a table
};

struct TabletopResult {
  enum class Status { Ok, NoPlane, NoObjects };
  Status status = Status::NoPlane;
  std::string reason;
  Plane plane;
  int plane_inliers = 0;
  std::vector<int> sample;                 ///< the downsampled points, as indices into the input cloud
  std::vector<std::vector<int>> clusters;  ///< objects above the table, indices into the input cloud; largest first
};
const char* toString(TabletopResult::Status status);

/// Voxel downsampling, the dominant plane by RANSAC, the points between min and max height above it on
/// the side where most of them are, and Euclidean clusters of those. Throws InvalidArgument for an empty
/// cloud or an option out of range; a scene without a table or objects is a status with its reason.
TabletopResult segmentTabletop(const PointCloud& cloud, const TabletopOptions& options = {});

struct RegistrationOptions {
  double voxel = 0.005;                ///< both clouds are downsampled to this for ICP and the fit, m
  double coarse_voxel = 0.01;          ///< … and to this for the features and the coarse pose, m
  double normal_radius = 0.02;         ///< m
  double feature_radius = 0.04;        ///< FPFH support, m
  int ransac_iterations = 1000;        ///< the prerejective consensus, per hypothesis
  int hypotheses = 2;                  ///< coarse poses tried (each refined by ICP); the best fit wins
  double similarity = 0.9;             ///< edge-length similarity of the prerejective test
  double inlier_fraction = 0.5;        ///< a coarse pose keeps at least this share of the scene within 1.5 coarse voxels
  int icp_iterations = 50;
  double inlier_distance = 0.005;      ///< m: a scene point with a model point this close is an inlier
  double min_fitness = 0.8;            ///< below this, the fit is rejected (a true one explains nearly all of its cluster: ≥ 0.96 in bench/single_view)
  double min_coverage = 0.2;           ///< … and below this share of the model's points near the scene
  unsigned seed = 1;
  /// When set: a coarse pose (after its ICP, and past the coarse fit's gate) this refuses is not refined
  /// further (localizeCloud: the view's free space, checked on the model's coarse points before the fine
  /// ICP, which is most of a registration's time). Called from the registering thread.
  std::function<bool(const Transform& T_scene_model)> plausible;
};

/// One coarse hypothesis after ICP.
struct RegistrationCandidate {
  Transform T_scene_model{Transform::Identity()};
  double fitness = 0.0, inlier_rmse = 0.0, coverage = 0.0;
};
struct RegistrationResult {
  /// Every hypothesis that converged, refined, best fitness first (the result below is the first);
  /// a caller that can test poses (PoseVerifier) picks among them.
  std::vector<RegistrationCandidate> candidates;
  bool ok = false;
  std::string reason;  ///< why it was rejected, if so
  Transform T_scene_model{Transform::Identity()};
  double fitness = 0.0;      ///< share of the scene's points with a placed model point within inlier_distance
  double inlier_rmse = 0.0;  ///< m, over those
  double coverage = 0.0;     ///< share of the model's points with a scene point within inlier_distance
  double seconds = 0.0;
};

/// A cloud made ready for registration, once for every registration it takes part in (a model's, for
/// every scene it is registered to; a scene cluster's, for every model tried on it): its points at both
/// voxel sizes and its coarse points' FPFH features (the options' voxel, coarse_voxel, normal_radius and
/// feature_radius are the model's; the scene's side uses the same). Immutable: one may be shared by
/// threads registering it at once. Throws InvalidArgument for an empty cloud.
class RegistrationModel {
public:
  explicit RegistrationModel(const PointCloud& model, const RegistrationOptions& options = {});
  const PointCloud& cloud() const;
  struct Data;  ///< private to perception/src
  const Data& data() const { return *data_; }

private:
  std::shared_ptr<const Data> data_;
};

/// Coarse pose by FPFH features and a prerejective RANSAC (as PCL's SampleConsensusPrerejective:
/// three correspondences among each scene point's five most similar model features, kept only when
/// their edge lengths agree, the pose that keeps most scene points within 1.5 coarse voxels of the
/// model; its own generator, seeded from `seed`, so registrations may run in parallel and repeat), each
/// hypothesis refined by ICP. Throws on an empty cloud.
RegistrationResult registerModel(const RegistrationModel& model, const RegistrationModel& scene, const RegistrationOptions& options = {});
RegistrationResult registerModel(const RegistrationModel& model, const PointCloud& scene, const RegistrationOptions& options = {});
RegistrationResult registerModel(const PointCloud& model, const PointCloud& scene, const RegistrationOptions& options = {});

/// Hypotheses for a model resting upright on the table (its +z up, as YCB's meshes are scanned): the
/// model's base on the plane, its footprint's principal axis turned onto the cluster's (both ways, and
/// every 45° when either footprint is nearly round), centred on the cluster, each refined by ICP. What
/// features cannot align (a box's flat faces, a wrench lying flat); the candidates are hypotheses, to be
/// checked against the view. `rest` turns the model onto another resting face first (restingPoses): the
/// same, with the turned model's +z up. With `refine` > 0, only that many of the guesses are refined:
/// those that fit the cluster best as they stand, none that leaves half of its coarse points more than
/// 1.5 coarse voxels from the placed model. Throws on an empty cloud.
std::vector<RegistrationCandidate> registerOnPlane(const RegistrationModel& model, const PointCloud& scene, const Plane& plane,
                                                   const RegistrationOptions& options = {}, const Mat3& rest = Mat3::Identity(), int refine = 0);
std::vector<RegistrationCandidate> registerOnPlane(const PointCloud& model, const PointCloud& scene, const Plane& plane,
                                                   const RegistrationOptions& options = {});

/// A way a model can rest on a table: the rotation (model frame → resting frame, +z up) that turns a face
/// of its convex hull down, and that face's share of the stable faces' area.
struct RestingPose {
  Mat3 rotation{Mat3::Identity()};
  double share = 0.0;
};
/// The faces of a mesh's convex hull (its triangles with normals within 1° merged) it can rest on: the
/// centre of mass over the face, 2 mm in from each edge. In the hull's order; the shares sum to 1.
std::vector<RestingPose> restingPoses(const Mesh& mesh);
/// A pose polished by ICP from a guess (model frame → scene), correspondences up to 2 voxels, and its fit
/// and coverage as registerModel measures them. Throws on an empty cloud.
RegistrationCandidate refinePose(const RegistrationModel& model, const PointCloud& scene, const Transform& T_scene_model, const RegistrationOptions& options = {});
/// A pose's fit and coverage as registerModel measures them, the pose left as it is (no ICP: PCL's ICP
/// takes one step even when allowed none). Throws on an empty cloud.
RegistrationCandidate measurePose(const RegistrationModel& model, const PointCloud& scene, const Transform& T_scene_model, const RegistrationOptions& options = {});

/// A closed mesh of the points' convex hull (qhull), outward normals. Throws InvalidArgument when the
/// points are fewer than 4 or flat.
Mesh convexHullMesh(const std::vector<Vec3>& points);

/// Points on a mesh's surface, area-weighted and reproducible, about one per spacing² of area.
PointCloud sampleSurface(const Mesh& mesh, double spacing, unsigned seed = 1);

}  // namespace eigengrasp

namespace eigengrasp {

/// A picture of a segmented cloud: table points grey, each cluster in its own colour, the rest dark. Seen
/// through a Kinect-like pinhole from the origin (fx = fy = 525 px, 640 × 480) when the cloud lies in
/// front of it, else from above the plane. Throws if the file cannot be written.
void saveSegmentationImage(const PointCloud& cloud, const TabletopResult& segmentation, const std::filesystem::path& path);

}  // namespace eigengrasp
