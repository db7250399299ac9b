#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/perception/apriltag.hpp"
#include "eigengrasp/perception/objects.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {

fs::path visp() { return test::sharedData() / "visp-images/AprilTag"; }

double angleDeg(const Mat3& a, const Mat3& b) { return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI; }

// ViSP's tag frame has y up and z out of the tag: ours turned by π about x.
Mat3 fromVisp(const Mat3& R) { return R * Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix(); }

const TagDetection* findId(const std::vector<TagDetection>& ds, int id) {
  for (const auto& d : ds)
    if (d.id == id) return &d;
  return nullptr;
}

// Renders tag `id` of tag36h11 (from its bitmap) into a grey image at T_camera_tag, on a mid-grey background.
GrayImage renderTag(int id, const PinholeCamera& cam, const Transform& T_camera_tag, double tag_size) {
  char name[64];
  std::snprintf(name, sizeof name, "tag36_11_%05d.png", id);
  // Tags 0–49, kept in tests/data (apriltag-imgs, BSD-2).
  cv::Mat bitmap = cv::imread((test::fixtures() / "apriltag-imgs/tag36h11" / name).string(), cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(bitmap.empty());
  const int scale = 40;  // upsample before warping (build notes, pitfall 3)
  cv::Mat big;
  cv::resize(bitmap, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  // The bitmap is 10 cells: the 8-cell black square (tag_size) plus a white cell each side.
  const double cell = tag_size / 8.0, half = 5.0 * cell;
  // The bitmap's corners, top-left first and clockwise as printed; y is down as printed in the tag frame.
  const Vec3 corners[4] = {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
  std::vector<cv::Point2f> src{{0, 0}, {static_cast<float>(big.cols), 0}, {static_cast<float>(big.cols), static_cast<float>(big.rows)}, {0, static_cast<float>(big.rows)}};
  // The bitmap's pixel corners (OpenCV: pixel centres at integers, so the image spans −0.5 … n − 0.5).
  for (auto& p : src) p -= cv::Point2f(0.5f, 0.5f);
  std::vector<cv::Point2f> dst;
  for (const auto& c : corners) {
    const Eigen::Vector2d px = cam.project(T_camera_tag * c);
    dst.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
  }
  const cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::Mat out(cam.height, cam.width, CV_8U, cv::Scalar(128));
  cv::warpPerspective(big, out, H, out.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  GrayImage img;
  img.width = out.cols;
  img.height = out.rows;
  img.pixels.assign(out.data, out.data + out.total());
  return img;
}

}  // namespace

TEST(Camera, calibration_files_round_trip_and_bad_ones_are_named) {
  PinholeCamera cam{612.5, 611.0, 320.2, 241.7, 640, 480, {0.1, -0.05, 0.001, -0.002, 0.01}};
  const fs::path dir = test::tempDir("camera");
  for (const char* ext : {"yaml", "xml"}) {
    const fs::path p = dir / (std::string("cam.") + ext);
    saveCamera(cam, p);
    const PinholeCamera back = loadCamera(p);
    EXPECT_DOUBLE_EQ(back.fx, cam.fx);
    EXPECT_DOUBLE_EQ(back.cy, cam.cy);
    EXPECT_EQ(back.width, 640);
    ASSERT_EQ(back.distortion.size(), 5u);
    EXPECT_DOUBLE_EQ(back.distortion[4], 0.01);
  }
  // project and ray invert each other, with distortion.
  for (const Vec3& p : {Vec3(0.1, -0.05, 0.8), Vec3(-0.3, 0.2, 1.5), Vec3(0, 0, 2)}) {
    const Vec3 r = cam.ray(cam.project(p));
    EXPECT_LT((r - p.normalized()).norm(), 1e-9);
  }
  EXPECT_THROW(loadCamera(dir / "none.yaml"), Error);
  test::writeFile(dir / "nok.yaml", "%YAML:1.0\n---\nimage_width: 640\n");
  try {
    loadCamera(dir / "nok.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera_matrix: missing"), std::string::npos) << e.what();
  }
  // Found by fuzz_yaml_camera: a matrix header claiming more values than a camera has made OpenCV's
  // FileStorage allocate over 2 GiB. The YAML reader is the project's own now and bounds each size first.
  const std::string head = "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 700., 0., 320., 0., 700., 240., 0., 0., 1. ]\n";
  for (const char* d : {"distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 100000000\n   dt: d\n   data: [ 0. ]\n",
                        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: <\n   dt: d\n   data: [ 0. ]\n",
                        "distortion_coefficients: [1, 2]\n"}) {
    test::writeFile(dir / "huge.yaml", head + d);
    EXPECT_THROW(loadCamera(dir / "huge.yaml"), Error) << d;
  }
}

TEST(TagDetector, bad_options_are_refused) {
  TagDetectorOptions o;
  o.family = "tag99h1";
  try {
    TagDetector d(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tag36h11"), std::string::npos);  // names the known families
  }
  o = {};
  o.quad_decimate = 0.0;
  EXPECT_THROW(TagDetector{o}, Error);
  EXPECT_THROW(loadGrayImage("/no/such.png"), Error);
  EXPECT_THROW(TagDetector().detect(GrayImage{}), Error);
}

TEST(AprilTag, visp_renders_every_family_corners_and_poses) {
  // 640×480 renders of 5 tags per family with exact poses: fx = fy = 700, (320, 240); tags 0–2 are 0.25 m
  // across, 3–4 0.125 m, the black square 8/10 of that for 36h11-like families (ViSP's layout).
  EIGENGRASP_REQUIRE_SHARED("visp-images/AprilTag/benchmark/640x480");
  const PinholeCamera cam{700, 700, 320, 240, 640, 480, {}};
  const fs::path dir = visp() / "benchmark/640x480";
  const struct {
    const char* family;
    const char* file;
    double black;  // black square / full tag, for the classic families (0: corners only)
  } families[] = {{"tag36h11", "36_11", 0.8},      {"tag25h9", "25_09", 7.0 / 9.0},   {"tag16h5", "16_05", 6.0 / 8.0},
                  {"tagStandard41h12", "41_12", 0}, {"tagStandard52h13", "52_13", 0}, {"tagCircle21h7", "21_07", 0},
                  {"tagCircle49h12", "49_12", 0},   {"tagCustom48h12", "48_12", 0}};
  for (const auto& f : families) {
    TagDetectorOptions o;
    o.family = f.family;
    o.quad_decimate = 1.0;
    const std::vector<TagDetection> ds = TagDetector(o).detect(loadGrayImage(dir / (std::string("tag") + f.file + "_640x480.png")));
    std::ifstream cf(dir / (std::string("corners_tag") + f.file + ".txt"));
    ASSERT_TRUE(cf) << f.family;
    int id;
    while (cf >> id) {
      Eigen::Vector2d c[4];
      for (auto& p : c) cf >> p.x() >> p.y();
      const TagDetection* d = findId(ds, id);
      ASSERT_NE(d, nullptr) << f.family << " tag " << id;
      for (int k = 0; k < 4; ++k)  // the ground truth puts pixel centres at +0.5
        EXPECT_LT((d->corners[static_cast<std::size_t>(k)] + Eigen::Vector2d(0.5, 0.5) - c[k]).norm(), 0.5) << f.family << " tag " << id << " corner " << k;
      if (f.black == 0.0) continue;
      std::ifstream mf(dir / ("cMo_" + std::to_string(id) + ".txt"));
      Eigen::Matrix4d M;
      for (int r = 0; r < 4; ++r)
        for (int k = 0; k < 4; ++k) mf >> M(r, k);
      const double size = (id <= 2 ? 0.25 : 0.125) * f.black;
      for (TagPoseMethod m : {TagPoseMethod::IppeSquare, TagPoseMethod::AprilTag}) {
        const TagPose p = estimateTagPose(*d, cam, size, m);
        const Vec3 t = M.block<3, 1>(0, 3);
        EXPECT_LT((p.T_camera_tag.translation() - t).norm(), 0.01 * t.norm()) << f.family << " tag " << id;
        EXPECT_LT(angleDeg(p.T_camera_tag.linear(), fromVisp(M.block<3, 3>(0, 0))), 1.0) << f.family << " tag " << id;
        EXPECT_LT(p.reprojection_error, 0.5);
      }
    }
  }
}

TEST(AprilTag, real_photo_corners_and_poses) {
  // ViSP's AprilTag.png: 12 tag36h11 of 0.053 m, its intrinsics, corners as (v u), poses as (t, θu).
  EIGENGRASP_REQUIRE_SHARED("visp-images/AprilTag/AprilTag.png");
  const PinholeCamera cam{615.1674805, 615.1675415, 312.1889954, 243.4373779, 640, 480, {}};
  TagDetectorOptions o;
  o.quad_decimate = 1.0;
  const std::vector<TagDetection> ds = TagDetector(o).detect(loadGrayImage(visp() / "AprilTag.png"));
  std::ifstream cf(visp() / "ground_truth_detection.txt"), pf(visp() / "ground_truth_pose.txt");
  std::string label;
  int checked = 0;
  while (cf >> label) {
    const int id = std::stoi(label.substr(label.rfind('_') + 1));
    Eigen::Vector2d c[4];
    for (auto& p : c) cf >> p.y() >> p.x();
    std::string plabel;
    pf >> plabel;
    ASSERT_EQ(plabel, label);
    Vec3 t, tu;
    pf >> t.x() >> t.y() >> t.z() >> tu.x() >> tu.y() >> tu.z();
    const TagDetection* d = findId(ds, id);
    ASSERT_NE(d, nullptr) << "tag " << id;
    for (int k = 0; k < 4; ++k) EXPECT_LT((d->corners[static_cast<std::size_t>(k)] + Eigen::Vector2d(0.5, 0.5) - c[k]).norm(), 0.5) << id;
    const TagPose p = estimateTagPose(*d, cam, 0.053);
    EXPECT_LT((p.T_camera_tag.translation() - t).norm(), 0.01 * t.norm()) << "tag " << id;
    const Mat3 R = Eigen::AngleAxisd(tu.norm(), tu.normalized()).toRotationMatrix();
    EXPECT_LT(angleDeg(p.T_camera_tag.linear(), fromVisp(R)), 2.0) << "tag " << id;
    ++checked;
  }
  EXPECT_EQ(checked, 12);
}

TEST(AprilTag, dt_apriltags_rotations_recover_the_tilt_angle) {
  // The same tag rotated about the camera's optical axis by the angle in the file name; 0.065 m tags.
  EIGENGRASP_REQUIRE_SHARED("dt-apriltags/test/test_files");
  const PinholeCamera cam{329.8729619143081, 332.94611303946357, 528.0, 396.0, 1056, 792, {}};
  const fs::path dir = test::sharedData() / "dt-apriltags/test/test_files";
  const TagDetector det;
  auto poseOf = [&](int angle) {
    const auto ds = det.detect(loadGrayImage(dir / ("test_image_rotation_" + std::to_string(angle) + ".png")));
    EXPECT_EQ(ds.size(), 1u) << angle;
    return estimateTagPose(ds.at(0), cam, 0.065).T_camera_tag;
  };
  // The stated position (0.30, 0, 0.05) m is not in the camera frame (the tag is seen 0.21 m away in every
  // image); what the images do share is one tag tilted about its own y axis by the angle in the name.
  const Transform T0 = poseOf(0);
  for (int angle : {-70, -50, -30, -10, 10, 30, 50, 70}) {
    const Transform T = poseOf(angle);
    const Eigen::AngleAxisd rel(T0.linear().transpose() * T.linear());  // in the tag frame
    // Near face-on, a planar tag's tilt is poorly determined (the two IPPE solutions are close): 10° comes
    // out as 5°; from 30° on it is within 2°.
    EXPECT_NEAR(rel.angle() * 180.0 / M_PI, std::abs(angle), std::abs(angle) <= 10 ? 6.0 : 2.0) << angle;
    if (std::abs(angle) >= 30) {
      EXPECT_GT(std::abs(rel.axis().y()), 0.95) << angle;
    }
    EXPECT_NEAR(T.translation().norm(), T0.translation().norm(), 0.012) << angle;
  }
}

TEST(AprilTag, regression_corners_of_the_detector_on_real_photos) {
  // libapriltag's own regression output (decimate 1, no edge refinement), in its pixel convention. The
  // reference decoded the JPEGs with libapriltag's own baseline decoder (pjpeg), we with OpenCV's libjpeg:
  // the pixels differ slightly, and so do a few corners (185 of 188 within 0.1 px, all within 0.15).
  // Without the shared data, the one photo kept in tests/data (21 tags).
  TagDetectorOptions o;
  o.quad_decimate = 1.0;
  o.refine_edges = false;
  const TagDetector det(o);
  const bool all = test::haveShared("apriltag/test/data");
  const fs::path dir = all ? test::sharedData() / "apriltag/test/data" : test::fixtures() / "apriltag";
  std::vector<std::string> stems{"34085369442_304b6bafd9_c"};
  if (all) stems = {"33369213973_9d9bb4cc96_c", "34085369442_304b6bafd9_c", "34139872896_defdb2f8d9_c"};
  const std::regex line(R"((\d+), \(([-\d.]+) ([-\d.]+)\), \(([-\d.]+) ([-\d.]+)\), \(([-\d.]+) ([-\d.]+)\), \(([-\d.]+) ([-\d.]+)\))");
  int matched = 0, within = 0;
  for (const std::string& stem : stems) {
    const std::vector<TagDetection> ds = det.detect(loadGrayImage(dir / (std::string(stem) + ".jpg")));
    std::ifstream f(dir / (std::string(stem) + ".txt"));
    std::string text;
    int expected = 0;
    while (std::getline(f, text)) {
      std::smatch m;
      if (!std::regex_match(text, m, line)) continue;
      ++expected;
      const int id = std::stoi(m[1]);
      Eigen::Vector2d c[4];
      for (int k = 0; k < 4; ++k) c[k] = {std::stod(m[2 + 2 * k]), std::stod(m[3 + 2 * k])};
      // Several tags share an id: take the detection whose first corner is nearest.
      double best = 1e9;
      const TagDetection* hit = nullptr;
      for (const auto& d : ds)
        if (d.id == id && (d.corners[0] + Eigen::Vector2d(0.5, 0.5) - c[0]).norm() < best) best = (d.corners[0] + Eigen::Vector2d(0.5, 0.5) - c[0]).norm(), hit = &d;
      ASSERT_NE(hit, nullptr) << stem << ": " << text;
      for (int k = 0; k < 4; ++k) {
        const double e = (hit->corners[static_cast<std::size_t>(k)] + Eigen::Vector2d(0.5, 0.5) - c[k]).norm();
        EXPECT_LT(e, 0.15) << stem << ": " << text;
        within += e <= 0.1;
      }
      ++matched;
    }
    EXPECT_EQ(static_cast<int>(ds.size()), expected) << stem;
  }
  EXPECT_EQ(matched, all ? 47 : 25);
  EXPECT_GE(within, all ? 183 : 97);  // ≥ 97 % of the corners within 0.1 px (188, or 100 in the one photo)
}

TEST(AprilTag, own_renders_at_random_poses) {
  // tag36h11 bitmaps warped into a 640×480 image at random poses in front of the camera.
  const PinholeCamera cam{600, 600, 319.5, 239.5, 640, 480, {}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TagDetector det;
  int seen = 0;
  std::vector<double> rotation_errors;
  for (int trial = 0; trial < 40; ++trial) {
    const double size = 0.05 + 0.05 * (u(rng) + 1.0);
    const Vec3 t(0.15 * u(rng), 0.1 * u(rng), 0.5 + 0.3 * (u(rng) + 1.0));
    // Facing the camera (its z, into the tag, pointing away from the camera), tilted by up to 50°.
    const Mat3 R = Eigen::AngleAxisd(0.87 * u(rng), Vec3(u(rng), u(rng), 0).normalized()).toRotationMatrix() *
                   Eigen::AngleAxisd(M_PI * u(rng), Vec3::UnitZ()).toRotationMatrix();
    const Transform T = makeTransform(t, R);
    const int id = static_cast<int>(rng() % 50);
    const auto ds = det.detect(renderTag(id, cam, T, size));
    ASSERT_EQ(ds.size(), 1u) << "trial " << trial;
    EXPECT_EQ(ds[0].id, id);
    const TagPose p = estimateTagPose(ds[0], cam, size);
    EXPECT_LT((p.T_camera_tag.translation() - t).norm(), 0.01 * t.norm()) << "trial " << trial;
    rotation_errors.push_back(angleDeg(p.T_camera_tag.linear(), R));
    ++seen;
  }
  EXPECT_EQ(seen, 40);
  // The orientation of a small planar tag is the weak part (near face-on its two pose solutions are
  // close): the median is within 1°, the worst of these 40 (30–230 px across) within 4°.
  std::sort(rotation_errors.begin(), rotation_errors.end());
  EXPECT_LT(rotation_errors[20], 1.0);
  EXPECT_LT(rotation_errors.back(), 4.0);
}

TEST(TagRegistry, objects_fuse_their_tags_and_bad_files_are_named) {
  // Two tags on one box, seen at a known pose: the fused object pose is the truth.
  const PinholeCamera cam{600, 600, 319.5, 239.5, 640, 480, {}};
  const fs::path dir = test::tempDir("registry");
  test::writeFile(dir / "tags.yaml", R"(family: tag36h11
objects:
  - name: box
    mesh: box.obj
    tag_size: 0.06
    tags:
      - {id: 3, T_object_tag: {translation: [-0.05, 0, 0.02], rpy: [0, 0, 0]}}
      - {id: 7, T_object_tag: {translation: [0.05, 0, 0.02], rpy: [0, 0, 0.3]}}
)");
  test::writeFile(dir / "box.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  test::writeFile(dir / "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const TagRegistry reg = TagRegistry::load(dir / "tags.yaml");
  ASSERT_EQ(reg.objects.size(), 1u);
  const Transform T_camera_object = makeTransform(Vec3(0.02, -0.01, 0.7), Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized()).toRotationMatrix());
  std::vector<TagDetection> seen;
  for (const auto& [id, T_object_tag] : reg.objects[0].T_object_tag) {
    const auto ds = TagDetector().detect(renderTag(id, cam, T_camera_object * T_object_tag, 0.06));
    ASSERT_EQ(ds.size(), 1u);
    seen.push_back(ds[0]);
  }
  const auto objects = localizeTags(seen, cam, reg, TagPoseMethod::IppeSquare, false);
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].name, "box");
  EXPECT_EQ(objects[0].tags.size(), 2u);
  EXPECT_LT((objects[0].T_camera_object.translation() - T_camera_object.translation()).norm(), 0.005);
  EXPECT_LT(angleDeg(objects[0].T_camera_object.linear(), T_camera_object.linear()), 1.0);
  EXPECT_LT(objects[0].translation_spread, 0.01);
  test::writeFile(dir / "bad.yaml", "objects:\n  - name: a\n    mesh: a.obj\n    tags: [{id: 1}]\n");
  try {
    TagRegistry::load(dir / "bad.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tag_size: missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(TagRegistry::load(dir / "none.yaml"), Error);
  // A quaternion is read as such (an unread one once left the identity in its place), and an unknown key
  // or both forms are errors, not silently ignored.
  test::writeFile(dir / "quat.yaml", "objects:\n  - {name: a, mesh: a.obj, tag_size: 0.05, tags: [{id: 1, T_object_tag: {translation: [0, 0, 0], "
                                      "quaternion_wxyz: [0.9238795, 0, 0, 0.3826834]}}]}\n");
  const TagRegistry q = TagRegistry::load(dir / "quat.yaml");
  EXPECT_NEAR(Eigen::AngleAxisd(q.objects[0].T_object_tag.at(1).linear()).angle(), M_PI / 4, 1e-6);
  for (const char* pose : {"{translation: [0, 0, 0], quat: [1, 0, 0, 0]}", "{translation: [0, 0, 0], rpy: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}"}) {
    test::writeFile(dir / "badpose.yaml", std::string("objects:\n  - {name: a, mesh: a.obj, tag_size: 0.05, tags: [{id: 1, T_object_tag: ") + pose + "}]}\n");
    EXPECT_THROW(TagRegistry::load(dir / "badpose.yaml"), Error) << pose;
  }
}

TEST(ImageIo, png_and_jpeg_read_as_opencv_reads_them) {
  // Our libpng/libjpeg readers against OpenCV's imread (the tests still link imgcodecs): every pixel.
  // The grey PNG is written here by OpenCV (a real photo's tile); ViSP's grey photo is added when present.
  const auto tmp = test::tempDir("image_io_grey");
  {
    const cv::Mat photo = cv::imread((test::fixtures() / "apriltag/34085369442_304b6bafd9_c.jpg").string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(photo.empty());
    cv::imwrite((tmp / "grey.png").string(), photo(cv::Rect(100, 50, 300, 200)));
  }
  std::vector<fs::path> files = {tmp / "grey.png",                                                    // grey PNG
                                 test::fixtures() / "apriltag-imgs/tag36h11/tag36_11_00001.png",    // RGBA PNG
                                 test::datasets() / "scenes/tabletop/image.png",                    // RGB PNG
                                 test::fixtures() / "apriltag/34085369442_304b6bafd9_c.jpg"};       // JPEG
  if (test::haveShared("visp-images/AprilTag/AprilTag.png")) files.push_back(test::sharedData() / "visp-images/AprilTag/AprilTag.png");
  for (const fs::path& f : files) {
    const cv::Mat bgr = cv::imread(f.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(bgr.empty()) << f;
    const Image rgb = loadImage(f);
    ASSERT_EQ(rgb.width, bgr.cols) << f;
    ASSERT_EQ(rgb.height, bgr.rows) << f;
    int worst = 0;
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x)
        for (int c = 0; c < 3; ++c)
          worst = std::max(worst, std::abs(int(rgb.rgb[3 * (static_cast<std::size_t>(y) * rgb.width + x) + c]) - int(bgr.at<cv::Vec3b>(y, x)[2 - c])));
    EXPECT_EQ(worst, 0) << f;
    // Grey: a grey PNG as it is, a colour PNG through cvtColor's weights, a JPEG as its luma (imread's own grey).
    cv::Mat grey;
    if (f.extension() == ".jpg") grey = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    else cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    const GrayImage g = loadGrayImage(f);
    ASSERT_EQ(g.width, grey.cols);
    int gworst = 0;
    for (int y = 0; y < grey.rows; ++y)
      for (int x = 0; x < grey.cols; ++x) gworst = std::max(gworst, std::abs(int(g.at(x, y)) - int(grey.at<std::uint8_t>(y, x))));
    EXPECT_LE(gworst, f.extension() == ".png" && f.filename() != "AprilTag.png" && f.filename() != "grey.png" ? 1 : 0) << f;  // cvtColor's SIMD path rounds a hair differently
  }
  const auto dir = test::tempDir("image_io");
  test::writeFile(dir / "fake.png", "\x89PNG\r\n\x1a\nnot really");
  test::writeFile(dir / "text.jpg", "hello");
  test::writeFile(dir / "cut.jpg", "\xFF\xD8\xFF\xE0 truncated");
  for (const char* name : {"fake.png", "text.jpg", "cut.jpg"}) {
    EXPECT_THROW(loadImage(dir / name), Error) << name;
    EXPECT_THROW(loadGrayImage(dir / name), Error) << name;
  }
  EXPECT_THROW(loadImage(dir / "absent.png"), Error);
}
