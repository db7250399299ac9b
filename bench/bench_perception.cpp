// Perception speed: AprilTag detection on 640×480 frames (ViSP's render of 5 tag36h11 tags, and the real
// photo of 12), by quad decimation, one thread; and the tabletop pipeline on a Kinect frame.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <system_error>

#include "eigengrasp/perception/apriltag.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "eigengrasp/pipelines/localize_cloud.hpp"

using namespace eigengrasp;

static void BM_AprilTag_640x480(benchmark::State& st) {
  const std::string d = std::string(EIGENGRASP_SHARED_DATA) + "/visp-images/AprilTag/";
  const GrayImage img = loadGrayImage(st.range(1) == 0 ? d + "benchmark/640x480/tag36_11_640x480.png" : d + "AprilTag.png");
  TagDetectorOptions o;
  o.quad_decimate = static_cast<double>(st.range(0));
  const TagDetector det(o);
  std::size_t n = 0;
  for (auto _ : st) n = det.detect(img).size();
  st.counters["tags"] = static_cast<double>(n);
  st.SetLabel(st.range(1) == 0 ? "ViSP render, 5 tags" : "real photo, 12 tags");
}
BENCHMARK(BM_AprilTag_640x480)->Args({1, 0})->Args({2, 0})->Args({1, 1})->Args({2, 1})->Unit(benchmark::kMillisecond);

// The tabletop pipeline on the 640×480 Kinect frame of the milk carton and the Clorox jug (307 200 points,
// NaN-free ones loaded beforehand): segmentation alone, and registration of the milk model to its cluster.
namespace {
const PointCloud& milkScene() {
  static const PointCloud c = loadPointCloud(std::string(EIGENGRASP_SHARED_DATA) + "/pcl/test/milk_cartoon_all_small_clorox.pcd");
  return c;
}
}  // namespace

// Reading the Kinect frame (307 200 points, binary_compressed), as `localize --cloud` does first.
static void BM_ReadPcd_KinectFrame(benchmark::State& st) {
  std::size_t points = 0;
  for (auto _ : st) points = loadPointCloud(std::string(EIGENGRASP_SHARED_DATA) + "/pcl/test/milk_cartoon_all_small_clorox.pcd").points.size();
  st.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_ReadPcd_KinectFrame)->Unit(benchmark::kMillisecond);

static void BM_Tabletop_KinectFrame(benchmark::State& st) {
  std::size_t clusters = 0;
  for (auto _ : st) clusters = segmentTabletop(milkScene()).clusters.size();
  st.counters["clusters"] = static_cast<double>(clusters);
}
BENCHMARK(BM_Tabletop_KinectFrame)->Unit(benchmark::kMillisecond);

static void BM_Register_Milk(benchmark::State& st) {
  const PointCloud milk = loadPointCloud(std::string(EIGENGRASP_SHARED_DATA) + "/pcl/test/milk.pcd");
  const TabletopResult seg = segmentTabletop(milkScene());
  PointCloud best;
  double dist = 1e9;
  Vec3 mc = Vec3::Zero();
  for (const auto& p : milk.points) mc += p;
  mc /= static_cast<double>(milk.points.size());
  for (const auto& c : seg.clusters) {
    PointCloud part;
    Vec3 s = Vec3::Zero();
    for (int i : c) part.points.push_back(milkScene().points[static_cast<std::size_t>(i)]), s += part.points.back();
    if ((s / static_cast<double>(c.size()) - mc).norm() < dist) dist = (s / static_cast<double>(c.size()) - mc).norm(), best = part;
  }
  RegistrationOptions o;
  o.hypotheses = static_cast<int>(st.range(0));
  const RegistrationModel model(milk, o);  // made once, as localizeCloud's models are
  double fitness = 0.0;
  for (auto _ : st) fitness = registerModel(model, best, o).fitness;
  st.counters["fitness"] = fitness;
}
BENCHMARK(BM_Register_Milk)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);

// The figure: segmentation of the frame plus registration of the milk model to the cluster
// nearest it, default options (2 hypotheses).
static void BM_TabletopAndRegister_Milk(benchmark::State& st) {
  const PointCloud milk = loadPointCloud(std::string(EIGENGRASP_SHARED_DATA) + "/pcl/test/milk.pcd");
  Vec3 mc = Vec3::Zero();
  for (const auto& p : milk.points) mc += p;
  mc /= static_cast<double>(milk.points.size());
  double fitness = 0.0;
  for (auto _ : st) {
    const TabletopResult seg = segmentTabletop(milkScene());
    PointCloud best;
    double dist = 1e9;
    for (const auto& c : seg.clusters) {
      Vec3 s = Vec3::Zero();
      for (int i : c) s += milkScene().points[static_cast<std::size_t>(i)];
      s /= static_cast<double>(c.size());
      if ((s - mc).norm() < dist) {
        dist = (s - mc).norm();
        best.points.clear();
        for (int i : c) best.points.push_back(milkScene().points[static_cast<std::size_t>(i)]);
      }
    }
    fitness = registerModel(milk, best).fitness;
  }
  st.counters["fitness"] = fitness;
}
BENCHMARK(BM_TabletopAndRegister_Milk)->Unit(benchmark::kMillisecond);

namespace {
namespace fs = std::filesystem;
// A models folder of the milk (n = 1), or the milk and nine YCB meshes (the cracker and sugar boxes, the
// soup, mustard, bleach, pitcher and mug, the power drill and the wrench), as symbolic links; removed by
// the caller.
fs::path modelFolder(long n) {
  const fs::path dir = fs::temp_directory_path() / ("eigengrasp_bench_models_" + std::to_string(n));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  fs::create_symlink(std::string(EIGENGRASP_SHARED_DATA) + "/pcl/test/milk.pcd", dir / "milk.pcd");
  if (n > 1)
    for (const char* name : {"003_cracker_box", "004_sugar_box", "005_tomato_soup_can", "006_mustard_bottle", "021_bleach_cleanser", "019_pitcher_base", "025_mug",
                             "035_power_drill", "042_adjustable_wrench"})
      fs::create_symlink(std::string(EIGENGRASP_SHARED_DATA) + "/ycb-elpis/ycb/" + name + "/google_16k/textured.obj", dir / (std::string(name) + ".obj"));
  return dir;
}
}  // namespace

// Loading those models (`loadCloudModels`: meshes, their samples, features and Embree scenes), as
// `localize --cloud --models` does before it localizes.
static void BM_LoadCloudModels(benchmark::State& st) {
  const fs::path dir = modelFolder(st.range(0));
  std::size_t models = 0;
  for (auto _ : st) models = loadCloudModels(dir.string()).size();
  st.counters["models"] = static_cast<double>(models);
  std::error_code ec;
  fs::remove_all(dir, ec);
}
BENCHMARK(BM_LoadCloudModels)->Arg(1)->Arg(10)->Unit(benchmark::kMillisecond);

// What `localize --cloud` does after reading its files, warm (the models loaded once, as a long-lived
// process or the Python module holds them): the Kinect frame with the milk model alone (1), and with the
// nine YCB models besides (10); the cluster workers on both cores (threads = 0) or one (1); the models
// also tried lying on their other faces (1, the default) or standing as scanned only (0: --upright-only).
static void BM_LocalizeCloud_Kinect(benchmark::State& st) {
  const fs::path dir = modelFolder(st.range(0));
  const std::vector<CloudModel> models = loadCloudModels(dir.string());
  std::size_t found = 0;
  for (auto _ : st)
    found = localizeCloud(milkScene(), models, true, {}, TerminationCondition::never(), static_cast<int>(st.range(1)), st.range(2) != 0).objects.size();
  st.counters["models"] = static_cast<double>(models.size());
  st.counters["objects"] = static_cast<double>(found);
  std::error_code ec;
  fs::remove_all(dir, ec);
}
BENCHMARK(BM_LocalizeCloud_Kinect)
    ->Args({1, 0, 1})
    ->Args({1, 1, 1})
    ->Args({10, 0, 1})
    ->Args({10, 1, 1})
    ->Args({1, 0, 0})
    ->Args({10, 0, 0})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
