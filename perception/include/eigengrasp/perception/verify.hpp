#pragma once
/// \file verify.hpp
/// Is a registered pose what the sensor saw? The model is rendered at its pose into the sensor's view
/// (Embree rays from the viewpoint) and compared, ray by ray, with the observed depth: where the observed
/// surface lies farther than the model's, the sensor saw through the model (a free-space violation);
/// where it agrees, the model is supported; where something nearer hides it, nothing is known. A pose
/// that violates free space is not the object's, however well its points fit the cluster.
#include <memory>
#include <string>

#include "eigengrasp/core/mesh.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/perception/point_cloud.hpp"

namespace eigengrasp {

/// What a cloud shows from its viewpoint: the nearest point's range in each direction bin (azimuth and
/// elevation about the viewpoint, `bin` rad each; a Kinect's pixel is 0.0019 rad). Built once a cloud.
class RangeImage {
public:
  /// Throws InvalidArgument for an empty cloud or a bin outside [1e-4, 0.1] rad.
  explicit RangeImage(const PointCloud& cloud, double bin = 0.002);
  const Vec3& viewpoint() const { return viewpoint_; }
  double bin() const { return bin_; }
  /// The observed range in the bin of a direction (NaN where no point fell).
  double range(const Vec3& direction) const;
  /// The bin's index pair of a direction, and the unit direction through a bin's centre.
  bool binOf(const Vec3& direction, int& u, int& v) const;
  Vec3 direction(int u, int v) const;
  int width() const { return width_; }
  int height() const { return height_; }
  double at(int u, int v) const { return ranges_[static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(u)]; }

private:
  bool binOfAngles(double az, double el, int& u, int& v) const;
  Vec3 viewpoint_;
  double bin_ = 0.002, az0_ = 0.0, el0_ = 0.0;
  int width_ = 0, height_ = 0;
  std::vector<float> ranges_;
};

struct PoseCheckOptions {
  /// Two ranges agree within tolerance + tolerance_r2·r² (m; the Kinect's depth noise grows as r²).
  double tolerance = 0.006;
  double tolerance_r2 = 0.006;
  double max_violation = 0.05;  ///< a pose whose model rays see through it in more than this share of its supported + violating rays fails
  int min_supported = 25;      ///< … and one with fewer supported rays is not confirmed by the view
};

/// Why a pose passed or failed the check.
/// InsideSupport: the view may agree, but the placed model sinks into the table it stands on (set by
/// localizeCloud, which knows the table; the check itself sees only the view).
enum class PoseCheckStatus { Confirmed, FreeSpaceViolation, Unsupported, NotInView, InsideSupport };
const char* toString(PoseCheckStatus status);

struct PoseCheck {
  PoseCheckStatus status = PoseCheckStatus::NotInView;
  std::string reason;
  int rays = 0;        ///< rays that hit the placed model
  int supported = 0;   ///< … where the observed range agrees with the model's
  int violating = 0;   ///< … where the sensor saw farther than the model's surface: free space the model fills
  int occluded = 0;    ///< … where something nearer hides the model
  int unobserved = 0;  ///< … where the view has no point (a dropout, or outside it)
  /// supported / (supported + violating): the share of the model's observable surface the view confirms
  /// (0 when nothing is observable). The pose's documented confidence (docs/FORMATS.md).
  double confidence = 0.0;
  bool ok() const { return status == PoseCheckStatus::Confirmed; }
};

/// A model ready to be rendered into views, built once: a mesh in an Embree scene (one ray per bin of
/// its footprint), or a point model's points (each splatted into its bin: a point the model's own front
/// hides is then nearer-observed, "occluded", so no visibility test is needed; the convex hull of a
/// one-sided scan would bulge in front of the surface it was scanned from).
class PoseVerifier {
public:
  /// Throws InvalidArgument for a null or empty mesh.
  explicit PoseVerifier(std::shared_ptr<const Mesh> model);
  /// Throws InvalidArgument for an empty cloud.
  explicit PoseVerifier(const PointCloud& model);
  /// The check of the model placed at T_view_model (the cloud's frame) against the view. Bounded: at
  /// most 200 000 rays (a mesh) or one per model point.
  PoseCheck check(const RangeImage& view, const Transform& T_view_model, const PoseCheckOptions& options = {}) const;

private:
  std::shared_ptr<const Mesh> model_;
  std::vector<Vec3> points_;
  Scene scene_;
  int body_ = -1;
};

}  // namespace eigengrasp
