// Builds datasets/scenes/tabletop/: a rendered tabletop with tagged YCB objects and its ground truth, for
// `eigengrasp run`. The table, the objects and the Panda at home are ray-cast with the project's renderer
// from a camera whose intrinsics match it exactly; each object's tag (tag36h11, from ../shared/data's
// apriltag-imgs bitmaps) lies flat on the table beside it and is warped into the picture.
//
// Run: build/pipelines/make_tabletop_scene ../shared/data/apriltag-imgs/tag36h11 datasets/scenes/tabletop
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/renderer.hpp"
#include "eigengrasp/perception/camera.hpp"
#include "eigengrasp/reach/arm_model.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
struct Placed {
  std::string name, mesh_name;
  int tag;
  Transform T_world_object;
  Transform T_object_tag;
};

std::string poseYaml(const Transform& T) {
  const Eigen::Quaterniond q(T.linear());
  char buf[256];
  std::snprintf(buf, sizeof buf, "{translation: [%.6f, %.6f, %.6f], quaternion_wxyz: [%.9f, %.9f, %.9f, %.9f]}", T.translation().x(),
                T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z());
  return buf;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_tabletop_scene TAG36H11_DIR OUT_DIR\n");
    return 2;
  }
  const fs::path tags_dir = argv[1], out = argv[2];
  fs::create_directories(out);
  const double tag_size = 0.05;  // the black square, m
  // Each tag lies on the table (its z into the table, down), 9 cm in front of its object's origin (+x,
  // towards the camera); T_object_tag is that pose in the object frame.
  std::vector<Placed> placed = {
      {"mug", "mug", 1, makeTransform(Vec3(0.50, -0.02, 0.0006), Eigen::AngleAxisd(0.4, Vec3::UnitZ()).toRotationMatrix()), Transform::Identity()},
      {"soup_can", "soup_can", 2, makeTransform(Vec3(0.48, 0.22, 0.0), Eigen::AngleAxisd(-0.3, Vec3::UnitZ()).toRotationMatrix()), Transform::Identity()},
  };
  for (auto& o : placed) {
    const Transform T_world_tag = makeTransform(o.T_world_object.translation() + Vec3(0.09, 0, 0.0005), Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix());
    o.T_object_tag = o.T_world_object.inverse(Eigen::Isometry) * T_world_tag;
  }
  // The scene: table top 2 mm below the arm's base, the objects, the arm at home.
  Scene scene;
  const Vec3 table_size(1.6, 1.2, 0.04);
  const Transform T_table = makeTransform(Vec3(0.3, 0, -0.022), Mat3::Identity());
  scene.setColor(scene.addBody(std::make_shared<const Mesh>(makeBox(table_size)), T_table, "table"), Vec3(0.62, 0.5, 0.36));
  for (const auto& o : placed) {
    const int b = scene.addBody(std::make_shared<const Mesh>(loadMesh(resolveObjectFile(o.mesh_name)).mesh), o.T_world_object, o.name);
    scene.setColor(b, o.name == "mug" ? Vec3(0.9, 0.5, 0.15) : Vec3(0.75, 0.15, 0.12));
  }
  const ArmModel arm = ArmModel::load(resolveArmFile("panda"));
  KinematicData d = arm.tree().makeData();
  arm.tree().forwardKinematics(arm.home(), d);
  for (std::size_t l = 0; l < arm.tree().links().size(); ++l)
    for (const auto& g : arm.tree().links()[l].collisions)
      if (g.mesh) scene.setColor(scene.addBody(g.mesh, d.T_root_link[l] * g.T_link_geometry, arm.tree().links()[l].name), Vec3(0.85, 0.85, 0.88));
  scene.commit();

  // The camera, in front of the arm and above the table, looking at the objects; intrinsics that match
  // the renderer's rays (principal point at the image centre, square pixels).
  Camera view;
  view.width = 640, view.height = 480, view.fov_y = 50.0 * M_PI / 180.0;
  view.eye = Vec3(1.25, 0.25, 0.65);
  view.target = Vec3(0.5, 0.08, 0.02);
  view.up = Vec3::UnitZ();
  PinholeCamera cam;
  cam.width = view.width, cam.height = view.height;
  cam.fy = cam.fx = 0.5 * view.height / std::tan(0.5 * view.fov_y);
  cam.cx = 0.5 * view.width - 0.5, cam.cy = 0.5 * view.height - 0.5;
  const Vec3 forward = (view.target - view.eye).normalized(), right = forward.cross(view.up).normalized(), up = right.cross(forward);
  Transform T_world_camera = Transform::Identity();
  T_world_camera.linear() << right, -up, forward;  // OpenCV: x right, y down, z forward
  T_world_camera.translation() = view.eye;
  const Image rgb = render(scene, view);
  cv::Mat img(rgb.height, rgb.width, CV_8UC3);
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x)
      for (int c = 0; c < 3; ++c) img.at<cv::Vec3b>(y, x)[2 - c] = rgb.rgb[(static_cast<std::size_t>(y) * rgb.width + x) * 3 + c];
  // Each tag's bitmap (10 cells: the 8-cell black square plus a white border) warped onto the picture.
  for (const auto& o : placed) {
    char name[64];
    std::snprintf(name, sizeof name, "tag36_11_%05d.png", o.tag);
    cv::Mat bitmap = cv::imread((tags_dir / name).string(), cv::IMREAD_GRAYSCALE);
    if (bitmap.empty()) {
      std::fprintf(stderr, "make_tabletop_scene: cannot read %s\n", (tags_dir / name).c_str());
      return 2;
    }
    cv::Mat big, big_rgb;
    cv::resize(bitmap, big, cv::Size(), 40, 40, cv::INTER_NEAREST);
    cv::cvtColor(big, big_rgb, cv::COLOR_GRAY2BGR);
    const double half = 5.0 * tag_size / 8.0;
    const Vec3 corners[4] = {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
    std::vector<cv::Point2f> src{{-0.5f, -0.5f}, {big.cols - 0.5f, -0.5f}, {big.cols - 0.5f, big.rows - 0.5f}, {-0.5f, big.rows - 0.5f}}, dst;
    const Transform T_camera_tag = T_world_camera.inverse(Eigen::Isometry) * o.T_world_object * o.T_object_tag;
    for (const auto& c : corners) {
      const Eigen::Vector2d px = cam.project(T_camera_tag * c);
      dst.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
    }
    cv::warpPerspective(big_rgb, img, cv::getPerspectiveTransform(src, dst), img.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  }
  cv::imwrite((out / "image.png").string(), img);
  saveCamera(cam, out / "camera.yaml");
  std::ofstream reg(out / "tags.yaml");
  reg << "# Which tags are on which objects (docs/FORMATS.md, tag registry). Written by make_tabletop_scene.\nfamily: tag36h11\nobjects:\n";
  for (const auto& o : placed)
    reg << "  - name: " << o.name << "\n    mesh: ../../objects/" << o.mesh_name << "/mesh.obj\n    tag_size: " << tag_size << "\n    tags:\n      - {id: " << o.tag
        << ", T_object_tag: " << poseYaml(o.T_object_tag) << "}\n";
  std::ofstream truth(out / "truth.yaml");
  truth << "# Ground truth of the rendered scene, arm base frame (m). Written by make_tabletop_scene.\nobjects:\n";
  for (const auto& o : placed) truth << "  " << o.name << ": " << poseYaml(o.T_world_object) << "\n";
  truth << "T_world_camera: " << poseYaml(T_world_camera) << "\n";
  std::ofstream run(out / "run.yaml");
  run << "# An eigengrasp run scene (docs/FORMATS.md): a rendered tabletop with two tagged YCB objects.\n"
      << "# Everything in the arm's base frame (the world), metres and radians. Written by make_tabletop_scene.\n"
      << "camera: camera.yaml\nT_world_camera: " << poseYaml(T_world_camera) << "\n"
      << "image: image.png\nregistry: tags.yaml\narm: panda\nhand: human20\n"
      << "table: {box: [" << table_size.x() << ", " << table_size.y() << ", " << table_size.z() << "], pose: " << poseYaml(T_table) << "}\n"
      << "target: {name: mug}\nplan: {budget: 1.0, max_grasps: 5, seed: 1}\nreach: {count: 1, planner: RRTConnect, plan_time: 1.0}\n";
  std::printf("wrote %s: image.png, camera.yaml, tags.yaml, truth.yaml, run.yaml\n", out.c_str());
  return 0;
}
