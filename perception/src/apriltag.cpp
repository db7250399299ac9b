#include "eigengrasp/perception/apriltag.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

namespace {
struct Family {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};
const Family kFamilies[] = {
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
};
}  // namespace

struct TagDetector::Impl {
  const Family* family = nullptr;
  apriltag_family_t* tf = nullptr;
  apriltag_detector_t* td = nullptr;
  ~Impl() {
    if (td) apriltag_detector_destroy(td);
    if (tf) family->destroy(tf);
  }
};

TagDetector::TagDetector(TagDetectorOptions options) : impl_(std::make_unique<Impl>()), options_(std::move(options)) {
  for (const auto& f : kFamilies)
    if (options_.family == f.name) impl_->family = &f;
  if (!impl_->family) {
    std::string known;
    for (const auto& f : kFamilies) known += std::string(known.empty() ? "" : ", ") + f.name;
    throw Error(ErrorCode::InvalidArgument, "apriltag", "unknown tag family '" + options_.family + "' (known: " + known + ")");
  }
  if (!(options_.quad_decimate >= 1.0) || options_.quad_decimate > 16.0)
    throw Error(ErrorCode::InvalidArgument, "apriltag", "quad_decimate must be in [1, 16]");
  if (!(options_.quad_sigma >= 0.0)) throw Error(ErrorCode::InvalidArgument, "apriltag", "quad_sigma must be ≥ 0");
  if (options_.threads < 1 || options_.threads > 64) throw Error(ErrorCode::InvalidArgument, "apriltag", "threads must be in [1, 64]");
  if (options_.max_hamming < -1 || options_.max_hamming > 3) throw Error(ErrorCode::InvalidArgument, "apriltag", "max_hamming must be in [0, 3] (or −1: automatic)");
  impl_->tf = impl_->family->create();
  int hamming = options_.max_hamming;
  if (hamming < 0) hamming = impl_->tf->ncodes > 10000 ? 1 : 2;
  impl_->td = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl_->td, impl_->tf, hamming);
  impl_->td->quad_decimate = static_cast<float>(options_.quad_decimate);
  impl_->td->quad_sigma = static_cast<float>(options_.quad_sigma);
  impl_->td->nthreads = options_.threads;
  impl_->td->refine_edges = options_.refine_edges;
}

TagDetector::~TagDetector() = default;

std::vector<TagDetection> TagDetector::detect(const GrayImage& image) const {
  if (image.width <= 0 || image.height <= 0 || image.pixels.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height))
    throw Error(ErrorCode::InvalidArgument, "apriltag", "empty or inconsistent image");
  if (image.width < kMinTagImageSide || image.height < kMinTagImageSide) return {};
  if (static_cast<long long>(image.width) * image.height > kMaxImagePixels) throw Error(ErrorCode::InvalidArgument, "apriltag", "the image is over the pixel limit");
  image_u8_t im{image.width, image.height, image.width, const_cast<std::uint8_t*>(image.pixels.data())};
  zarray_t* found = apriltag_detector_detect(impl_->td, &im);
  std::vector<TagDetection> out;
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* d;
    zarray_get(found, i, &d);
    TagDetection t;
    t.id = d->id;
    t.family = impl_->family->name;
    t.hamming = d->hamming;
    t.decision_margin = d->decision_margin;
    // libapriltag puts pixel centres at +0.5; OpenCV at 0.
    for (int k = 0; k < 4; ++k) t.corners[static_cast<std::size_t>(k)] = {d->p[k][0] - 0.5, d->p[k][1] - 0.5};
    t.center = {d->c[0] - 0.5, d->c[1] - 0.5};
    out.push_back(t);
  }
  apriltag_detections_destroy(found);
  return out;
}

TagPose estimateTagPose(const TagDetection& det, const PinholeCamera& camera, double tag_size, TagPoseMethod method) {
  if (!(tag_size >= kMinTagSize && tag_size <= kMaxTagSize))
    throw Error(ErrorCode::InvalidArgument, "tag pose", "the tag size must be in [" + std::to_string(kMinTagSize) + ", " + std::to_string(kMaxTagSize) + "] m");
  camera.validate("tag pose");
  const double h = 0.5 * tag_size;
  const std::vector<cv::Point3d> object{{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};  // libapriltag's corner order
  std::vector<cv::Point2d> image;
  for (const auto& c : det.corners) image.emplace_back(c.x(), c.y());
  const cv::Mat K = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat D(1, static_cast<int>(camera.distortion.size()), CV_64F);
  for (std::size_t i = 0; i < camera.distortion.size(); ++i) D.at<double>(0, static_cast<int>(i)) = camera.distortion[i];
  TagPose pose;
  if (method == TagPoseMethod::IppeSquare) {
    cv::Mat rvec, tvec;
    cv::solvePnP(object, image, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE);
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    Mat3 Re;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Re(r, c) = R.at<double>(r, c);
    pose.T_camera_tag = makeTransform(Vec3(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)), Re);
  } else {
    // libapriltag's own estimate, on its pixel convention (the same object points, so the same frame).
    apriltag_detection_t d{};
    for (int k = 0; k < 4; ++k) d.p[k][0] = det.corners[static_cast<std::size_t>(k)].x() + 0.5, d.p[k][1] = det.corners[static_cast<std::size_t>(k)].y() + 0.5;
    d.c[0] = det.center.x() + 0.5;
    d.c[1] = det.center.y() + 0.5;
    // The homography from tag corners (±1) to pixels, which estimate_tag_pose starts from.
    std::vector<cv::Point2d> unit{{-1, 1}, {1, 1}, {1, -1}, {-1, -1}}, pix;
    for (int k = 0; k < 4; ++k) pix.emplace_back(d.p[k][0], d.p[k][1]);
    const cv::Mat H = cv::getPerspectiveTransform(std::vector<cv::Point2f>(unit.begin(), unit.end()), std::vector<cv::Point2f>(pix.begin(), pix.end()));
    d.H = static_cast<matd_t*>(std::calloc(1, sizeof(matd_t) + 9 * sizeof(double)));  // matd_create is not exported
    d.H->nrows = d.H->ncols = 3;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) MATD_EL(d.H, r, c) = H.at<double>(r, c);
    apriltag_detection_info_t info{&d, tag_size, camera.fx, camera.fy, camera.cx + 0.5, camera.cy + 0.5};
    apriltag_pose_t p{};
    estimate_tag_pose(&info, &p);
    Mat3 R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = MATD_EL(p.R, r, c);
    const Vec3 t(MATD_EL(p.t, 0, 0), MATD_EL(p.t, 1, 0), MATD_EL(p.t, 2, 0));
    std::free(p.R);  // each matd_t is one calloc'ed block (matd_destroy is not exported)
    std::free(p.t);
    std::free(d.H);
    pose.T_camera_tag = makeTransform(t, R);
  }
  // Reprojection error, with the distortion.
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) {
    const Vec3 pc = pose.T_camera_tag * Vec3(object[static_cast<std::size_t>(k)].x, object[static_cast<std::size_t>(k)].y, 0.0);
    sum += pc.z() > 0 ? (camera.project(pc) - det.corners[static_cast<std::size_t>(k)]).squaredNorm() : 1e12;
  }
  pose.reprojection_error = std::sqrt(sum / 4.0);
  return pose;
}

}  // namespace eigengrasp
