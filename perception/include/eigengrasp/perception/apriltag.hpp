#pragma once
/// \file apriltag.hpp
/// Fiducial detection with libapriltag and tag poses from the camera and the tag size (section "Camera
/// and AprilTag" of the perception issue).
///
/// Conventions. Corners are OpenCV pixels (libapriltag's +0.5 px offset removed), in libapriltag's
/// order: the tag's (−1, 1), (1, 1), (1, −1), (−1, −1) in its own frame, that is bottom-left,
/// bottom-right, top-right, top-left as the tag is printed. The tag frame has its origin at the tag's
/// centre, x to the right and y down as the tag is printed, and z into the tag's face (away from a camera
/// that sees it): libapriltag's own pose frame. (ViSP's is this one turned by π about x.) The tag size is
/// the edge of the black square, metres.
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/core/image_io.hpp"

#include "eigengrasp/perception/camera.hpp"

namespace eigengrasp {

/// Tag sizes read (the black square's edge): 1 mm to 10 m. Outside that, a size is a typo in units.
constexpr double kMinTagSize = 0.001;
constexpr double kMaxTagSize = 10.0;
/// The smallest image the detector is given: libapriltag crashes on images of a few pixels, and no tag fits
/// in fewer than 16 px a side. A smaller image has no detections.
constexpr int kMinTagImageSide = 16;

// GrayImage and loadGrayImage (PNG or JPEG, as grey) come from core/image_io.hpp.

struct TagDetectorOptions {
  std::string family = "tag36h11";  ///< tag16h5, tag25h9, tag36h11, tagCircle21h7, tagCircle49h12, tagStandard41h12, tagStandard52h13, tagCustom48h12
  double quad_decimate = 2.0;       ///< detect quads on an image decimated by this (1: full resolution)
  double quad_sigma = 0.0;          ///< Gaussian blur before quad detection, px
  int threads = 1;
  bool refine_edges = true;         ///< snap quad edges to strong gradients
  /// Bit errors corrected; −1: 2, or 1 for the families with tens of thousands of codes (tagStandard52h13,
  /// tagCircle49h12, tagCustom48h12), whose hamming-2 tables take 14–28 s to build here.
  int max_hamming = -1;
};

struct TagDetection {
  int id = -1;
  std::string family;
  int hamming = 0;
  double decision_margin = 0.0;
  std::array<Eigen::Vector2d, 4> corners;  ///< px, OpenCV convention, libapriltag's order (see above)
  Eigen::Vector2d center{0, 0};            ///< px
};

class TagDetector {
public:
  /// Throws InvalidArgument for an unknown family (naming the known ones) or an option out of range.
  explicit TagDetector(TagDetectorOptions options = {});
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  std::vector<TagDetection> detect(const GrayImage& image) const;
  const TagDetectorOptions& options() const { return options_; }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  TagDetectorOptions options_;
};

enum class TagPoseMethod {
  IppeSquare,  ///< cv::solvePnP with SOLVEPNP_IPPE_SQUARE (distortion honoured), the default
  AprilTag,    ///< libapriltag's estimate_tag_pose (orthogonal iteration; no distortion)
};

struct TagPose {
  Transform T_camera_tag{Transform::Identity()};
  double reprojection_error = 0.0;  ///< RMS over the four corners, px
};

/// Throws InvalidArgument for a tag size ≤ 0 or a camera without intrinsics.
TagPose estimateTagPose(const TagDetection& detection, const PinholeCamera& camera, double tag_size,
                        TagPoseMethod method = TagPoseMethod::IppeSquare);

}  // namespace eigengrasp

namespace eigengrasp {

/// Writes `image_path` in colour with each tag's outline (green), id, and — where it has a pose — its
/// axes projected (x red, y green, z blue, `axis_length` m). Throws on an unreadable image or unwritable
/// output.
void saveAnnotatedImage(const std::filesystem::path& image_path, const std::vector<TagDetection>& detections,
                        const std::vector<std::optional<TagPose>>& poses, const PinholeCamera& camera, double axis_length,
                        const std::filesystem::path& out_path);

}  // namespace eigengrasp
