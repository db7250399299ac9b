// Perception speed: AprilTag detection on 640×480 frames (ViSP's render of 5 tag36h11 tags, and the real
// photo of 12), by quad decimation, one thread.
#include <benchmark/benchmark.h>

#include "eigengrasp/perception/apriltag.hpp"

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

BENCHMARK_MAIN();
