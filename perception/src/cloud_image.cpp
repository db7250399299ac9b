#include <opencv2/imgproc.hpp>

#include "eigengrasp/core/error.hpp"
#include "opencv_png.hpp"
#include "eigengrasp/perception/point_cloud.hpp"

namespace eigengrasp {

void saveSegmentationImage(const PointCloud& cloud, const TabletopResult& seg, const std::filesystem::path& path) {
  const int W = 640, H = 480;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(30, 30, 30));
  std::vector<int> owner(cloud.points.size(), -1);  // −2: table, k ≥ 0: cluster k
  for (int i : seg.sample)
    if (std::abs(seg.plane.signedDistance(cloud.points[static_cast<std::size_t>(i)])) < 0.01) owner[static_cast<std::size_t>(i)] = -2;
  for (std::size_t k = 0; k < seg.clusters.size(); ++k)
    for (int i : seg.clusters[k]) owner[static_cast<std::size_t>(i)] = static_cast<int>(k);
  std::size_t in_front = 0;
  for (const auto& p : cloud.points) in_front += p.z() > 0.05;
  const bool pinhole = in_front >= 0.9 * static_cast<double>(cloud.points.size());
  // From above the plane: an orthographic view of its two in-plane axes, fitted to the image.
  const Vec3 e1 = seg.plane.normal.unitOrthogonal(), e2 = seg.plane.normal.cross(e1);
  double lo1 = 1e9, hi1 = -1e9, lo2 = 1e9, hi2 = -1e9;
  for (const auto& p : cloud.points) lo1 = std::min(lo1, e1.dot(p)), hi1 = std::max(hi1, e1.dot(p)), lo2 = std::min(lo2, e2.dot(p)), hi2 = std::max(hi2, e2.dot(p));
  const double scale = 0.95 * std::min(W / std::max(hi1 - lo1, 1e-6), H / std::max(hi2 - lo2, 1e-6));
  static const cv::Scalar palette[] = {{60, 60, 230}, {60, 200, 60}, {230, 120, 40}, {40, 200, 230}, {200, 60, 200}, {230, 230, 60}, {120, 60, 230}, {60, 160, 160}};
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Vec3& p = cloud.points[i];
    int x, y;
    if (pinhole) {
      if (p.z() <= 0.05) continue;
      x = static_cast<int>(525.0 * p.x() / p.z() + 319.5);
      y = static_cast<int>(525.0 * p.y() / p.z() + 239.5);
    } else {
      x = static_cast<int>((e1.dot(p) - lo1) * scale + 0.025 * W);
      y = static_cast<int>((e2.dot(p) - lo2) * scale + 0.025 * H);
    }
    if (x < 0 || y < 0 || x >= W || y >= H) continue;
    const int o = owner[i];
    const cv::Scalar c = o >= 0 ? palette[static_cast<std::size_t>(o) % 8] : o == -2 ? cv::Scalar(150, 150, 150) : cv::Scalar(80, 80, 80);
    cv::circle(img, {x, y}, 1, c, cv::FILLED);
  }
  for (std::size_t k = 0; k < seg.clusters.size() && k < 8; ++k)
    cv::putText(img, "cluster " + std::to_string(k) + ": " + std::to_string(seg.clusters[k].size()) + " points", {10, 20 + 18 * static_cast<int>(k)},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, palette[k % 8], 1, cv::LINE_AA);
  writeBgrPng(img, path);
}

}  // namespace eigengrasp
