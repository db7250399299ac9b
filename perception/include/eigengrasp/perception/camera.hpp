#pragma once
/// \file camera.hpp
/// A pinhole camera with OpenCV's distortion model, read from and written to OpenCV calibration files
/// (cv::FileStorage YAML or XML: camera_matrix, distortion_coefficients, image_width, image_height, the
/// keys calibrateCamera's tools write). Pixels: OpenCV's convention, (0, 0) the centre of the top-left
/// pixel. Camera frame: x right, y down, z forward (optical axis), metres.
#include <filesystem>
#include <string>
#include <vector>

#include "eigengrasp/core/image_io.hpp"
#include "eigengrasp/core/transform.hpp"

namespace eigengrasp {

struct PinholeCamera {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  ///< px
  int width = 0, height = 0;                      ///< px
  /// OpenCV order: k1, k2, p1, p2[, k3[, k4, k5, k6]]; empty or zeros for none.
  std::vector<double> distortion;

  /// Projects a point in the camera frame to pixels (with distortion). The point must be in front (z > 0).
  Eigen::Vector2d project(const Vec3& p_camera) const;
  /// The unit ray through a pixel (distortion undone), camera frame.
  Vec3 ray(const Eigen::Vector2d& pixel) const;
  /// Throws InvalidArgument for impossible intrinsics: fx, fy outside [1, 1e6] px, non-finite values, a
  /// distortion of the wrong length, only one of width and height, or a principal point outside the image.
  void validate(const std::string& where) const;
  /// Throws InvalidArgument when the camera has a size (width > 0) and the image is of another.
  void requireImageSize(int image_width, int image_height, const std::string& where) const;
};

/// Reads an OpenCV calibration file (.yaml, .yml, .xml). Throws FileNotFound, or ParseError naming the
/// missing or malformed key.
PinholeCamera loadCamera(const std::filesystem::path& path);
/// Writes one, in the same keys (the format follows the extension).
void saveCamera(const PinholeCamera& camera, const std::filesystem::path& path);

}  // namespace eigengrasp
