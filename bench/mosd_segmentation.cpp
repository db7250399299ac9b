// Tabletop segmentation against the labelled mOSD scenes (TU Wien OSD), default options: per scene the
// clusters, the ground-truth objects, and object precision and recall. A cluster matches an object when
// their intersection over union, on the downsampled points, is at least 0.5. Labels: 0 NaN, 1–9 table,
// 20–29 object 1, 30–39 object 2, … (an object's parts share the tens digit).
//
// Run: build/bench/mosd_segmentation [-v] [--euclidean] [scene.pcd ...]
//   -v: each cluster's size and best match; --euclidean: plain Euclidean clusters (no creases, no overhangs);
//   --concave RAD, --valley M, --convex-reach M: those TabletopOptions   (default: the seven scenes in ../shared/data)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "eigengrasp/perception/point_cloud.hpp"

using namespace eigengrasp;

int main(int argc, char** argv) {
  std::vector<std::string> scenes;
  bool verbose = false;
  TabletopOptions options;
  for (int a = 1; a < argc; ++a) {
    if (std::string(argv[a]) == "-v") verbose = true;
    else if (std::string(argv[a]) == "--euclidean") options.concave_tolerance = M_PI, options.support_gap = 0;
    else if (std::string(argv[a]) == "--concave" && a + 1 < argc) options.concave_tolerance = std::atof(argv[++a]);
    else if (std::string(argv[a]) == "--valley" && a + 1 < argc) options.valley_depth = std::atof(argv[++a]);
    else if (std::string(argv[a]) == "--convex-reach" && a + 1 < argc) options.convex_reach = std::atof(argv[++a]);
    else scenes.emplace_back(argv[a]);
  }
  if (scenes.empty())
    for (const char* s : {"test/test0", "learn/learn33", "test/test31", "test/test16", "test/test24", "test/test43", "test/test55"})
      scenes.push_back(std::string(EIGENGRASP_SHARED_DATA) + "/pcl-data/segmentation/mOSD/" + s + ".pcd");
  std::printf("%-60s %8s %8s %9s %6s\n", "scene", "clusters", "objects", "precision", "recall");
  for (const auto& path : scenes) {
    const PointCloud cloud = loadPointCloud(path);
    if (cloud.labels.size() != cloud.points.size()) {
      std::fprintf(stderr, "mosd_segmentation: %s has no labels\n", path.c_str());
      return 2;
    }
    const TabletopResult seg = segmentTabletop(cloud, options);
    std::map<int, std::set<int>> objects;
    for (int i : seg.sample)
      if (cloud.labels[static_cast<std::size_t>(i)] >= 20) objects[cloud.labels[static_cast<std::size_t>(i)] / 10].insert(i);
    int matched_clusters = 0;
    std::set<int> matched_objects;
    for (const auto& c : seg.clusters) {
      double best_iou = 0.0;
      int best_obj = -1;
      for (const auto& [obj, pts] : objects) {
        std::size_t inter = 0;
        for (int i : c) inter += pts.count(i);
        const double iou = static_cast<double>(inter) / static_cast<double>(c.size() + pts.size() - inter);
        if (iou > best_iou) best_iou = iou, best_obj = obj;
      }
      if (best_iou >= 0.5) {
        ++matched_clusters;
        matched_objects.insert(best_obj);
      }
      if (verbose) std::printf("  cluster of %zu points: best object %d (IoU %.2f)\n", c.size(), best_obj, best_iou);
    }
    if (verbose)
      for (const auto& [obj, pts] : objects) std::printf("  object %d: %zu points\n", obj, pts.size());
    std::printf("%-60s %8zu %8zu %9.2f %6.2f\n", path.c_str(), seg.clusters.size(), objects.size(),
                seg.clusters.empty() ? 0.0 : static_cast<double>(matched_clusters) / static_cast<double>(seg.clusters.size()),
                objects.empty() ? 0.0 : static_cast<double>(matched_objects.size()) / static_cast<double>(objects.size()));
  }
  return 0;
}
