#include <opencv2/imgproc.hpp>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/image_io.hpp"
#include "opencv_png.hpp"
#include "eigengrasp/perception/apriltag.hpp"

namespace eigengrasp {

void saveAnnotatedImage(const std::filesystem::path& image_path, const std::vector<TagDetection>& detections,
                        const std::vector<std::optional<TagPose>>& poses, const PinholeCamera& camera, double axis_length,
                        const std::filesystem::path& out_path) {
  Image in = loadImage(image_path);
  cv::Mat img;
  cv::cvtColor(cv::Mat(in.height, in.width, CV_8UC3, in.rgb.data()), img, cv::COLOR_RGB2BGR);
  auto pt = [](const Eigen::Vector2d& p) { return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))); };
  const int thick = std::max(1, img.cols / 400);
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const TagDetection& d = detections[i];
    for (int k = 0; k < 4; ++k) cv::line(img, pt(d.corners[static_cast<std::size_t>(k)]), pt(d.corners[static_cast<std::size_t>((k + 1) % 4)]), {0, 220, 0}, thick, cv::LINE_AA);
    if (i < poses.size() && poses[i]) {
      const Transform& T = poses[i]->T_camera_tag;
      const Vec3 o = T.translation();
      const cv::Scalar colours[3] = {{0, 0, 255}, {0, 200, 0}, {255, 0, 0}};  // BGR: x red, y green, z blue
      for (int a = 0; a < 3; ++a) {
        const Vec3 tip = o + axis_length * T.linear().col(a);
        if (o.z() > 0 && tip.z() > 0) cv::line(img, pt(camera.project(o)), pt(camera.project(tip)), colours[a], thick + 1, cv::LINE_AA);
      }
    }
    cv::putText(img, std::to_string(d.id), pt(d.center) + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.5 * thick, {0, 255, 255}, thick, cv::LINE_AA);
  }
  writeBgrPng(img, out_path);
}

}  // namespace eigengrasp
