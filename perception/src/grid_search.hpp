#pragma once
// Private to perception's PCL translation units.
//
// A uniform grid of cells `reach` wide, standing in for PCL's k-d tree where every query is local:
// nearestKSearch(k = 1) gives the nearest point within `reach` (27 cells), else a sentinel at infinity,
// which is all the consensus fitness and ICP's correspondences ask (both drop pairs beyond a maximum
// distance ≤ reach); radiusSearch is exact for any radius (cells for radii up to 3 × reach, else a scan).
// FLANN's k-d tree enters an OpenMP parallel region for every single query: here that cost 10× the
// search itself (registration 313 → 89 ms).
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

namespace eigengrasp::detail {

class GridSearch : public pcl::search::KdTree<pcl::PointXYZ> {
public:
  explicit GridSearch(double reach, bool sorted = false) : pcl::search::KdTree<pcl::PointXYZ>(sorted), reach_(reach) {}

  void setInputCloud(const PointCloudConstPtr& cloud, const IndicesConstPtr& indices = IndicesConstPtr()) override {
    input_ = cloud;
    indices_ = indices;
    cells_.clear();
    for (std::size_t i = 0; i < cloud->size(); ++i) cells_[key(cell((*cloud)[i]))].push_back(static_cast<int>(i));
  }

  int nearestKSearch(const pcl::PointXYZ& p, int k, pcl::Indices& idx, std::vector<float>& d2) const override {
    if (k != 1) return bruteForce(p, k, idx, d2);
    const auto c = cell(p);
    float best = std::numeric_limits<float>::max();
    int best_i = 0;
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (int i : it->second) {
            const float e = sq(p, (*input_)[static_cast<std::size_t>(i)]);
            if (e < best) best = e, best_i = i;
          }
        }
    idx.assign(1, best_i);
    d2.assign(1, best);
    return 1;
  }

  int radiusSearch(const pcl::PointXYZ& p, double radius, pcl::Indices& idx, std::vector<float>& d2, unsigned int max_nn = 0) const override {
    idx.clear();
    d2.clear();
    const float r2 = static_cast<float>(radius * radius);
    auto visit = [&](int i) {
      const float e = sq(p, (*input_)[static_cast<std::size_t>(i)]);
      if (e <= r2) idx.push_back(i), d2.push_back(e);
    };
    const long span = static_cast<long>(std::ceil(radius / reach_));  // cells to look at on each side
    if (span > 3) {
      for (std::size_t i = 0; i < input_->size(); ++i) visit(static_cast<int>(i));
    } else {
      const auto c = cell(p);
      for (long dx = -span; dx <= span; ++dx)
        for (long dy = -span; dy <= span; ++dy)
          for (long dz = -span; dz <= span; ++dz) {
            const auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
            if (it != cells_.end())
              for (int i : it->second) visit(i);
          }
    }
    if (sorted_results_ || (max_nn && idx.size() > max_nn)) {  // nearest first, as PCL's trees return them
      std::vector<std::size_t> order(idx.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d2[a] < d2[b] || (d2[a] == d2[b] && idx[a] < idx[b]); });
      pcl::Indices i2;
      std::vector<float> e2;
      for (std::size_t k = 0; k < order.size() && (!max_nn || k < max_nn); ++k) i2.push_back(idx[order[k]]), e2.push_back(d2[order[k]]);
      idx.swap(i2);
      d2.swap(e2);
    }
    return static_cast<int>(idx.size());
  }

private:
  static float sq(const pcl::PointXYZ& a, const pcl::PointXYZ& b) {
    return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z);
  }
  std::array<long, 3> cell(const pcl::PointXYZ& p) const {
    return {static_cast<long>(std::floor(p.x / reach_)), static_cast<long>(std::floor(p.y / reach_)), static_cast<long>(std::floor(p.z / reach_))};
  }
  static long key(const std::array<long, 3>& c) { return (c[0] * 73856093L) ^ (c[1] * 19349669L) ^ (c[2] * 83492791L); }
  int bruteForce(const pcl::PointXYZ& p, int k, pcl::Indices& idx, std::vector<float>& d2) const {
    std::vector<std::pair<float, int>> all;
    for (std::size_t i = 0; i < input_->size(); ++i) all.emplace_back(sq(p, (*input_)[i]), static_cast<int>(i));
    const std::size_t n = std::min(all.size(), static_cast<std::size_t>(std::max(k, 0)));
    std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n), all.end());
    idx.clear();
    d2.clear();
    for (std::size_t i = 0; i < n; ++i) idx.push_back(all[i].second), d2.push_back(all[i].first);
    return static_cast<int>(n);
  }

  double reach_;
  // Hash collisions only put two cells' points in one list: still correct, as every point is measured.
  std::unordered_map<long, std::vector<int>> cells_;
};

}  // namespace eigengrasp::detail
