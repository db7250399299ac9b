#pragma once
// Objects from a tabletop point cloud: segmentation, registration of known models, convex hulls of the
// rest. Shared by `eigengrasp localize --cloud` and `eigengrasp run`.
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eigengrasp/perception/objects.hpp"
#include "eigengrasp/perception/point_cloud.hpp"

namespace eigengrasp::cli {

struct CloudModel {
  std::string name;
  std::filesystem::path file;
  PointCloud cloud;                  ///< what is registered
  std::shared_ptr<const Mesh> mesh;  ///< what the planner grasps: the mesh, or a cloud model's convex hull
  double diagonal = 0.0;             ///< of its bounding box, m
};
/// Every PCD, PLY, OBJ or STL in a folder (none for an empty name). Throws for a missing or empty folder.
std::vector<CloudModel> loadCloudModels(const std::string& folder);

struct CloudObjects {
  TabletopResult seg;
  double segmentation_seconds = 0.0;
  std::vector<LocalizedObject> objects;  ///< camera (cloud) frame; `cluster` set
  nlohmann::ordered_json clusters;       ///< per cluster: points, centroid, each registration tried
};
/// Registers every model to every cluster of a plausible size and keeps the best accepted fit; clusters
/// no model fits become convex hulls when `unknown_as_hull` is set.
CloudObjects localizeCloud(const PointCloud& cloud, const std::vector<CloudModel>& models, bool unknown_as_hull, const TabletopOptions& options = {});

}  // namespace eigengrasp::cli
