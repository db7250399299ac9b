#include "eigengrasp/perception/camera.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"

namespace eigengrasp {

namespace {
// Distortion (OpenCV's model) of normalised coordinates.
Eigen::Vector2d distort(const std::vector<double>& k, double x, double y) {
  auto c = [&](std::size_t i) { return i < k.size() ? k[i] : 0.0; };
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + c(0) * r2 + c(1) * r4 + c(4) * r6) / (1 + c(5) * r2 + c(6) * r4 + c(7) * r6);
  return {x * radial + 2 * c(2) * x * y + c(3) * (r2 + 2 * x * x), y * radial + c(2) * (r2 + 2 * y * y) + 2 * c(3) * x * y};
}
}  // namespace

Eigen::Vector2d PinholeCamera::project(const Vec3& p) const {
  if (!(p.z() > 0.0)) throw Error(ErrorCode::InvalidArgument, "camera", "point behind the camera");
  const Eigen::Vector2d d = distort(distortion, p.x() / p.z(), p.y() / p.z());
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Vec3 PinholeCamera::ray(const Eigen::Vector2d& px) const {
  // Undo the distortion by fixed-point iteration (OpenCV's undistortPoints does the same); bounded.
  const double xd = (px.x() - cx) / fx, yd = (px.y() - cy) / fy;
  double x = xd, y = yd;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d d = distort(distortion, x, y);
    x += xd - d.x();
    y += yd - d.y();
  }
  return Vec3(x, y, 1.0).normalized();
}

void PinholeCamera::validate(const std::string& where) const {
  auto positive = [&](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw Error(ErrorCode::InvalidArgument, where, std::string(name) + " must be a positive number");
  };
  positive(fx, "fx");
  positive(fy, "fy");
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw Error(ErrorCode::InvalidArgument, where, "cx, cy must be finite");
  for (double k : distortion)
    if (!std::isfinite(k)) throw Error(ErrorCode::InvalidArgument, where, "a distortion coefficient is not finite");
  if (!distortion.empty() && distortion.size() != 4 && distortion.size() != 5 && distortion.size() != 8)
    throw Error(ErrorCode::InvalidArgument, where, "distortion needs 4, 5 or 8 coefficients, got " + std::to_string(distortion.size()));
  // The image size: both or neither (0), each in [1, kMaxImageSide]; the principal point inside the image.
  if ((width == 0) != (height == 0) || width < 0 || height < 0 || width > kMaxImageSide || height > kMaxImageSide)
    throw Error(ErrorCode::InvalidArgument, where, "image_width and image_height must both be given, each in [1, " + std::to_string(kMaxImageSide) + "] px (got " +
                                                       std::to_string(width) + " × " + std::to_string(height) + ")");
  if (width > 0 && (cx < -0.5 || cx > width - 0.5 || cy < -0.5 || cy > height - 0.5))
    throw Error(ErrorCode::InvalidArgument, where, "the principal point (" + std::to_string(cx) + ", " + std::to_string(cy) + ") lies outside the " +
                                                       std::to_string(width) + " × " + std::to_string(height) + " image");
  // A focal length under a pixel, or over a million, is no camera (a typo in units or digits).
  if (fx < 1.0 || fy < 1.0 || fx > 1e6 || fy > 1e6) throw Error(ErrorCode::InvalidArgument, where, "fx and fy must be in [1, 1e6] px");
}

void PinholeCamera::requireImageSize(int image_width, int image_height, const std::string& where) const {
  if (width > 0 && (width != image_width || height != image_height))
    throw Error(ErrorCode::InvalidArgument, where, "the camera is calibrated for " + std::to_string(width) + " × " + std::to_string(height) + " px, the image is " +
                                                       std::to_string(image_width) + " × " + std::to_string(image_height));
}

namespace {

// An OpenCV matrix in YAML ({rows, cols, dt, data}, tagged !!opencv-matrix), of at most max_values values.
std::vector<double> yamlMatrix(const YAML::Node& n, const std::string& file, const std::string& key, int& rows, int& cols, int max_values) {
  if (!n.IsMap()) throw Error(ErrorCode::ParseError, file, key + ": expected an opencv-matrix {rows, cols, dt, data}");
  rows = static_cast<int>(internal::integerIn(n["rows"], file, key + ".rows", 0, max_values));
  cols = static_cast<int>(internal::integerIn(n["cols"], file, key + ".cols", 0, max_values));
  if (rows * cols > max_values) throw Error(ErrorCode::ParseError, file, key + ": " + std::to_string(rows) + " × " + std::to_string(cols) + " is too large");
  const YAML::Node data = n["data"];
  if (!data || !data.IsSequence() || data.size() != static_cast<std::size_t>(rows * cols))
    throw Error(ErrorCode::ParseError, file, key + ".data: expected rows × cols = " + std::to_string(rows * cols) + " numbers");
  std::vector<double> v;
  for (std::size_t i = 0; i < data.size(); ++i) v.push_back(internal::number(data[i], file, key + ".data[" + std::to_string(i) + "]"));
  return v;
}

// OpenCV's calibration YAML read with yaml-cpp: the project's own bounds on every size before anything is
// allocated (OpenCV's FileStorage allocates whatever rows × cols a file claims).
PinholeCamera readCameraYaml(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCode::FileNotFound, file, "no such camera file");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.rfind("%YAML:", 0) == 0) text.erase(0, text.find('\n'));  // OpenCV's "%YAML:1.0" is not YAML's directive
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::ParseError, file, "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw Error(ErrorCode::ParseError, file, "not an OpenCV calibration file (expected a map with camera_matrix)");
  PinholeCamera cam;
  if (root["image_width"]) cam.width = static_cast<int>(internal::integerIn(root["image_width"], file, "image_width", 0, kMaxImageSide));
  if (root["image_height"]) cam.height = static_cast<int>(internal::integerIn(root["image_height"], file, "image_height", 0, kMaxImageSide));
  if (!root["camera_matrix"]) throw Error(ErrorCode::ParseError, file, "camera_matrix: missing (the intrinsics)");
  int rows = 0, cols = 0;
  const std::vector<double> K = yamlMatrix(root["camera_matrix"], file, "camera_matrix", rows, cols, 9);
  if (rows != 3 || cols != 3) throw Error(ErrorCode::ParseError, file, "camera_matrix: expected 3 × 3");
  if (K[1] != 0.0) throw Error(ErrorCode::ParseError, file, "camera_matrix: a skew (row 1, column 2) is not supported; it must be 0");
  if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) throw Error(ErrorCode::ParseError, file, "camera_matrix: expected [fx 0 cx; 0 fy cy; 0 0 1]");
  cam.fx = K[0], cam.cx = K[2], cam.fy = K[4], cam.cy = K[5];
  if (const YAML::Node D = root["distortion_coefficients"]) {
    cam.distortion = yamlMatrix(D, file, "distortion_coefficients", rows, cols, 14);
    if (rows > 1 && cols > 1) throw Error(ErrorCode::ParseError, file, "distortion_coefficients: expected a row or a column");
  }
  cam.validate(file);
  return cam;
}

}  // namespace

PinholeCamera loadCamera(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw Error(ErrorCode::FileNotFound, path.string(), "no such camera file");
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".yaml" || ext == ".yml") return internal::guarded(path, [&] { return readCameraYaml(path); });
  cv::FileStorage fs;
  try {
    if (!fs.open(path.string(), cv::FileStorage::READ)) throw Error(ErrorCode::ParseError, path.string(), "not an OpenCV YAML/XML file");
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::ParseError, path.string(), "not an OpenCV YAML/XML file: " + e.msg);
  }
  PinholeCamera cam;
  cv::Mat K, D;
  try {
    fs["camera_matrix"] >> K;
    fs["distortion_coefficients"] >> D;
    if (!fs["image_width"].empty()) fs["image_width"] >> cam.width;
    if (!fs["image_height"].empty()) fs["image_height"] >> cam.height;
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::ParseError, path.string(), "malformed calibration: " + e.msg);
  }
  if (K.empty()) throw Error(ErrorCode::ParseError, path.string(), "camera_matrix: missing (the intrinsics)");
  if (K.rows != 3 || K.cols != 3) throw Error(ErrorCode::ParseError, path.string(), "camera_matrix: expected 3 × 3");
  K.convertTo(K, CV_64F);
  // OpenCV's model: no skew, and a last row of (0, 0, 1). Anything else is not a pinhole we can use.
  if (K.at<double>(0, 1) != 0.0) throw Error(ErrorCode::ParseError, path.string(), "camera_matrix: a skew (row 1, column 2) is not supported; it must be 0");
  if (K.at<double>(1, 0) != 0.0 || K.at<double>(2, 0) != 0.0 || K.at<double>(2, 1) != 0.0 || K.at<double>(2, 2) != 1.0)
    throw Error(ErrorCode::ParseError, path.string(), "camera_matrix: expected [fx 0 cx; 0 fy cy; 0 0 1]");
  cam.fx = K.at<double>(0, 0);
  cam.fy = K.at<double>(1, 1);
  cam.cx = K.at<double>(0, 2);
  cam.cy = K.at<double>(1, 2);
  if (!D.empty()) {
    D.convertTo(D, CV_64F);
    for (int i = 0; i < static_cast<int>(D.total()); ++i) cam.distortion.push_back(D.at<double>(i));
  }
  cam.validate(path.string());
  return cam;
}

void saveCamera(const PinholeCamera& cam, const std::filesystem::path& path) {
  cam.validate(path.string());
  cv::FileStorage fs;
  try {
    if (!fs.open(path.string(), cv::FileStorage::WRITE)) throw Error(ErrorCode::InvalidArgument, path.string(), "cannot write");
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::InvalidArgument, path.string(), "cannot write: " + e.msg);
  }
  const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  fs << "image_width" << cam.width << "image_height" << cam.height << "camera_matrix" << K;
  cv::Mat D(1, static_cast<int>(cam.distortion.size()), CV_64F);
  for (std::size_t i = 0; i < cam.distortion.size(); ++i) D.at<double>(0, static_cast<int>(i)) = cam.distortion[i];
  fs << "distortion_coefficients" << D;
}

}  // namespace eigengrasp
