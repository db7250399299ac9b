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
#include <cstdint>
#include <limits>
#include <vector>

namespace eigengrasp::detail {

class GridSearch : public pcl::search::KdTree<pcl::PointXYZ> {
public:
  explicit GridSearch(double reach, bool sorted = false)
      : pcl::search::KdTree<pcl::PointXYZ>(sorted),
        reach_(reach),
        inv_reach_(1.0 / reach),
        none_(std::nextafter(static_cast<float>(reach * reach), std::numeric_limits<float>::max())) {}
  double reach() const { return reach_; }

  // The points are stored sorted by cell, each cell a contiguous run found through an open-addressing
  // table keyed by the exact cell (no two cells share a run, so no point is visited twice).
  void setInputCloud(const PointCloudConstPtr& cloud, const IndicesConstPtr& indices = IndicesConstPtr()) override {
    input_ = cloud;
    indices_ = indices;
    const std::size_t n = cloud->size();
    std::vector<std::pair<std::uint64_t, int>> keyed(n);
    for (std::size_t i = 0; i < n; ++i) keyed[i] = {key(cell((*cloud)[i])), static_cast<int>(i)};
    std::sort(keyed.begin(), keyed.end());
    ids_.resize(n);
    xyz_.resize(n);
    std::size_t cells = 0;
    for (std::size_t i = 0; i < n; ++i) {
      ids_[i] = keyed[i].second;
      const auto& q = (*cloud)[static_cast<std::size_t>(keyed[i].second)];
      xyz_[i] = {q.x, q.y, q.z};
      cells += i == 0 || keyed[i].first != keyed[i - 1].first;
    }
    // The cells' runs: by a dense index over the points' box of cells when it is small (a model's or a
    // cluster's: one array read a cell), else by the hash table.
    lo_ = {0, 0, 0};
    dims_ = {0, 0, 0};
    dense_.clear();
    slots_.clear();
    if (n > 0) {
      std::array<long, 3> lo = cell((*cloud)[0]), hi = lo;
      for (std::size_t i = 1; i < n; ++i) {
        const auto c = cell((*cloud)[i]);
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
      }
      const std::array<long, 3> dims = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
      if (static_cast<double>(dims[0]) * static_cast<double>(dims[1]) * static_cast<double>(dims[2]) <= static_cast<double>(kDenseCells)) {
        lo_ = lo, dims_ = dims;
        dense_.assign(static_cast<std::size_t>(dims[0] * dims[1] * dims[2]), Run{});
        for (std::size_t i = 0; i < n;) {
          std::size_t j = i;
          while (j < n && keyed[j].first == keyed[i].first) ++j;
          const auto c = cell((*cloud)[static_cast<std::size_t>(keyed[i].second)]);
          dense_[static_cast<std::size_t>(((c[0] - lo[0]) * dims[1] + (c[1] - lo[1])) * dims[2] + (c[2] - lo[2]))] = {static_cast<std::uint32_t>(i),
                                                                                                                    static_cast<std::uint32_t>(j)};
          i = j;
        }
        return;
      }
    }
    std::size_t cap = 16;
    while (cap < 2 * cells) cap *= 2;
    mask_ = cap - 1;
    slots_.assign(cap, Slot{});
    for (std::size_t i = 0; i < n;) {
      std::size_t j = i;
      while (j < n && keyed[j].first == keyed[i].first) ++j;
      std::size_t h = hash(keyed[i].first);
      while (slots_[h].end != 0) h = (h + 1) & mask_;
      slots_[h] = {keyed[i].first, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)};
      i = j;
    }
  }

  int nearestKSearch(const pcl::PointXYZ& p, int k, pcl::Indices& idx, std::vector<float>& d2) const override {
    if (k != 1) return bruteForce(p, k, idx, d2);
    const auto c = cell(p);
    // Only a point within reach is looked for: a cell whose nearest face is beyond it is not scanned.
    float best = none_;
    std::size_t best_i = 0;
    // The point's own cell first; then a neighbour only when its nearest face is nearer than the best
    // found (a dense cell's nearest point is usually closer than every face but one or two).
    const float r = static_cast<float>(reach_);
    const float f[3] = {p.x - static_cast<float>(c[0]) * r, p.y - static_cast<float>(c[1]) * r, p.z - static_cast<float>(c[2]) * r};
    auto gap = [&](int axis, long d) { return d < 0 ? f[axis] : d > 0 ? r - f[axis] : 0.0f; };
    auto scan = [&](long dx, long dy, long dz) {
      const Run s = run({c[0] + dx, c[1] + dy, c[2] + dz});
      for (std::uint32_t i = s.begin; i < s.end; ++i) {
        const float e = sq(p, xyz_[i]);
        if (e < best) best = e, best_i = i;
      }
    };
    scan(0, 0, 0);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const float gx = gap(0, dx), gy = gap(1, dy), gz = gap(2, dz);
          if (gx * gx + gy * gy + gz * gz >= best) continue;
          scan(dx, dy, dz);
        }
    idx.resize(1);
    d2.resize(1);
    idx[0] = best == none_ ? 0 : ids_[best_i];
    d2[0] = best == none_ ? std::numeric_limits<float>::max() : best;
    return 1;
  }

  int radiusSearch(const pcl::PointXYZ& p, double radius, pcl::Indices& idx, std::vector<float>& d2, unsigned int max_nn = 0) const override {
    idx.clear();
    d2.clear();
    const float r2 = static_cast<float>(radius * radius);
    auto visit = [&](std::size_t i) {
      const float e = sq(p, xyz_[i]);
      if (e <= r2) idx.push_back(ids_[i]), d2.push_back(e);
    };
    const long span = static_cast<long>(std::ceil(radius / reach_));  // cells to look at on each side
    if (span > 3) {
      for (std::size_t i = 0; i < xyz_.size(); ++i) visit(i);
    } else {
      const auto c = cell(p);
      for (long dx = -span; dx <= span; ++dx)
        for (long dy = -span; dy <= span; ++dy)
          for (long dz = -span; dz <= span; ++dz)
            for (Run s = run({c[0] + dx, c[1] + dy, c[2] + dz}); s.begin < s.end; ++s.begin) visit(s.begin);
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
  static constexpr std::size_t kDenseCells = std::size_t{1} << 20;  // 8 MB of runs at most
  struct Run {
    std::uint32_t begin = 0, end = 0;
  };
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t begin = 0, end = 0;  // end == 0: empty (a filled slot holds at least one point)
  };
  static float sq(const pcl::PointXYZ& a, const std::array<float, 3>& b) {
    return (a.x - b[0]) * (a.x - b[0]) + (a.y - b[1]) * (a.y - b[1]) + (a.z - b[2]) * (a.z - b[2]);
  }
  static float sq(const pcl::PointXYZ& a, const pcl::PointXYZ& b) {
    return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z);
  }
  std::array<long, 3> cell(const pcl::PointXYZ& p) const {  // by one multiplication a coordinate, not a division
    return {static_cast<long>(std::floor(p.x * inv_reach_)), static_cast<long>(std::floor(p.y * inv_reach_)), static_cast<long>(std::floor(p.z * inv_reach_))};
  }
  // 21 bits a coordinate, offset: exact for cells within ±2²⁰ of the origin (5 km at 5 mm cells).
  static std::uint64_t key(const std::array<long, 3>& c) {
    auto b = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1FFFFFu; };
    return (b(c[0]) << 42) | (b(c[1]) << 21) | b(c[2]);
  }
  std::size_t hash(std::uint64_t k) const { return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20) & mask_; }
  // A cell's run of points (empty when it holds none).
  Run run(const std::array<long, 3>& c) const {
    if (!dense_.empty()) {
      const long x = c[0] - lo_[0], y = c[1] - lo_[1], z = c[2] - lo_[2];
      if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) return {};
      return dense_[static_cast<std::size_t>((x * dims_[1] + y) * dims_[2] + z)];
    }
    const Slot* s = find(c);
    return s ? Run{s->begin, s->end} : Run{};
  }
  const Slot* find(const std::array<long, 3>& c) const {
    if (slots_.empty()) return nullptr;
    const std::uint64_t k = key(c);
    for (std::size_t h = hash(k);; h = (h + 1) & mask_) {
      const Slot& s = slots_[h];
      if (s.end == 0) return nullptr;
      if (s.key == k) return &s;
    }
  }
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

  double reach_, inv_reach_;
  float none_;  // just past reach², squared (float): no point within reach
  std::vector<int> ids_;                   // input index of each stored point, sorted by cell
  std::vector<std::array<float, 3>> xyz_;  // the points in that order
  std::vector<Run> dense_;  // the dense index, x-major over the box of cells from lo_ (dims_ cells)
  std::array<long, 3> lo_{}, dims_{};
  std::vector<Slot> slots_;  // else the hash table
  std::size_t mask_ = 0;
};

}  // namespace eigengrasp::detail
