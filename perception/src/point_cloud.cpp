// Voxels, the tabletop plane and clusters (PCL's clouds, our grid search), hulls (qhull). One of the two PCL TUs.
#include "eigengrasp/perception/point_cloud.hpp"

#include "eigengrasp/core/convex_hull.hpp"

#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <map>
#include <cmath>
#include <cstdio>
#include <random>
#include <array>
#include <cstdint>
#include <set>
#include <unordered_map>

#include "eigengrasp/core/error.hpp"
#include "grid_search.hpp"
#include "planar.hpp"

namespace eigengrasp {

const char* toString(TabletopResult::Status s) {
  switch (s) {
    case TabletopResult::Status::Ok: return "ok";
    case TabletopResult::Status::NoPlane: return "no_plane";
    case TabletopResult::Status::NoObjects: return "no_objects";
  }
  return "?";
}

std::vector<int> voxelDownsample(const PointCloud& cloud, double leaf) {
  if (!(leaf > 0.0)) throw Error(ErrorCode::InvalidArgument, "voxel", "the leaf size must be positive");
  struct Cell {
    Vec3 sum{Vec3::Zero()};
    int n = 0;
    int order = 0;
  };
  auto key = [&](const Vec3& p) {
    const long long x = static_cast<long long>(std::floor(p.x() / leaf)), y = static_cast<long long>(std::floor(p.y() / leaf)),
                    z = static_cast<long long>(std::floor(p.z() / leaf));
    return (x * 73856093LL) ^ (y * 19349669LL) ^ (z * 83492791LL) ^ ((x & 0xffff) << 40) ^ ((y & 0xffff) << 20);
  };
  // Hash collisions between distinct voxels only merge two cells: harmless for a downsampling.
  std::unordered_map<long long, Cell> cells;
  cells.reserve(cloud.points.size() / 4 + 16);
  std::vector<Cell*> of(cloud.points.size());  // each point's cell (node pointers stay valid on rehash)
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    auto [it, fresh] = cells.try_emplace(key(cloud.points[i]));
    if (fresh) it->second.order = static_cast<int>(cells.size()) - 1;
    it->second.sum += cloud.points[i];
    ++it->second.n;
    of[i] = &it->second;
  }
  std::vector<int> best(cells.size(), -1);
  std::vector<double> dist(cells.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Cell& c = *of[i];
    const double d = (cloud.points[i] - c.sum / c.n).squaredNorm();
    if (d < dist[static_cast<std::size_t>(c.order)]) dist[static_cast<std::size_t>(c.order)] = d, best[static_cast<std::size_t>(c.order)] = static_cast<int>(i);
  }
  return best;
}

namespace {
// Calls f(i, j, d²) once for every pair of points closer than `radius`: a grid of radius-wide cells, each
// cell against itself and 13 of its 26 neighbours (the other 13 see it from their side).
template <class F>
void forEachPair(const pcl::PointCloud<pcl::PointXYZ>& pts, double radius, F&& f) {
  const std::size_t n = pts.size();
  auto cell = [&](const pcl::PointXYZ& p) {
    return std::array<long, 3>{static_cast<long>(std::floor(p.x / radius)), static_cast<long>(std::floor(p.y / radius)), static_cast<long>(std::floor(p.z / radius))};
  };
  auto key = [](const std::array<long, 3>& c) {
    auto b = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1FFFFFu; };
    return (b(c[0]) << 42) | (b(c[1]) << 21) | b(c[2]);
  };
  std::vector<std::pair<std::uint64_t, int>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) keyed[i] = {key(cell(pts[i])), static_cast<int>(i)};
  std::sort(keyed.begin(), keyed.end());
  std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j < n && keyed[j].first == keyed[i].first) ++j;
    runs.emplace(keyed[i].first, std::make_pair(i, j));
    i = j;
  }
  const float r2 = static_cast<float>(radius * radius);
  auto d2 = [&](int i, int j) {
    const auto &a = pts[static_cast<std::size_t>(i)], &b = pts[static_cast<std::size_t>(j)];
    return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z);
  };
  for (const auto& [k, run] : runs) {
    const auto c = cell(pts[static_cast<std::size_t>(keyed[run.first].second)]);
    for (std::size_t u = run.first; u < run.second; ++u)
      for (std::size_t v = u + 1; v < run.second; ++v)
        if (const float e = d2(keyed[u].second, keyed[v].second); e <= r2) f(keyed[u].second, keyed[v].second, e);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          if (dx < 0 || (dx == 0 && (dy < 0 || (dy == 0 && dz <= 0)))) continue;  // the forward half
          const auto it = runs.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == runs.end()) continue;
          for (std::size_t u = run.first; u < run.second; ++u)
            for (std::size_t v = it->second.first; v < it->second.second; ++v)
              if (const float e = d2(keyed[u].second, keyed[v].second); e <= r2) f(keyed[u].second, keyed[v].second, e);
        }
  }
}

// Euclidean clustering that does not join across concave creases, after the local convexity criterion
// of LCCP (Stein et al., CVPR 2014): with normals n towards the viewpoint, the pair (i, j) is concave
// when (nᵢ − nⱼ)·(pᵢ − pⱼ) < 0, and it is cut when the normals are also more than concave_tolerance
// apart. Pieces smaller than min_cluster_points rejoin the neighbour they were cut from most often.
std::vector<std::vector<int>> concaveAwareClusters(const pcl::PointCloud<pcl::PointXYZ>& pts, const Vec3& viewpoint, const Plane& plane,
                                                   const TabletopOptions& o) {
  const std::size_t n = pts.size();
  auto at = [&](std::size_t i) { return Vec3(pts[i].x, pts[i].y, pts[i].z); };
  const bool split = o.concave_tolerance < M_PI;
  std::vector<Vec3> normal(n, Vec3::Zero());
  std::vector<char> valley(n, 0);  // behind its neighbours' mean: in a concave crease, where normals blend
  if (split) {
    // PCA of each point's neighbours within normal_radius (itself included), from running sums.
    std::vector<Vec3> sum(n);
    std::vector<Eigen::Matrix3d> outer(n);
    std::vector<int> count(n, 1);
    for (std::size_t i = 0; i < n; ++i) sum[i] = at(i), outer[i] = at(i) * at(i).transpose();
    forEachPair(pts, o.normal_radius, [&](int i, int j, float) {
      const Vec3 pi = at(static_cast<std::size_t>(i)), pj = at(static_cast<std::size_t>(j));
      sum[static_cast<std::size_t>(i)] += pj, outer[static_cast<std::size_t>(i)] += pj * pj.transpose(), ++count[static_cast<std::size_t>(i)];
      sum[static_cast<std::size_t>(j)] += pi, outer[static_cast<std::size_t>(j)] += pi * pi.transpose(), ++count[static_cast<std::size_t>(j)];
    });
    for (std::size_t i = 0; i < n; ++i) {
      if (count[i] < 3) continue;  // no normal: never cut
      const Vec3 mean = sum[i] / count[i];
      const Eigen::Matrix3d cov = outer[i] / count[i] - mean * mean.transpose();
      Vec3 nn = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
      if (nn.dot(viewpoint - at(i)) < 0) nn = -nn;
      normal[i] = nn;
      valley[i] = nn.dot(at(i) - mean) < -o.valley_depth;
    }
  }
  const double cos_tol = std::cos(o.concave_tolerance);
  std::vector<int> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  };
  // A pair across a crease (normals more than the tolerance apart) is cut when the crease is concave, when
  // it is longer than convex_reach (a long pair can step over a concave crease from one convex edge to the
  // next), or when it runs along the crease line nᵢ × nⱼ (within 60°: LCCP's sanity test): two surfaces
  // that only pass each other, as a silhouette in front of the object behind it.
  const double cos_sanity = 0.5;
  const double convex_reach2 = o.convex_reach * o.convex_reach;
  auto breaks = [&](const Vec3& ni, const Vec3& nj, const Vec3& d) {
    if (ni.dot(nj) >= cos_tol) return false;
    if ((ni - nj).dot(d) < 0 || d.squaredNorm() > convex_reach2) return true;
    if (ni.dot(nj) < 0) return false;  // a fold (a rim, a thin wall): the crease line is ill-defined
    const Vec3 line = ni.cross(nj);
    return std::abs(line.dot(d)) > cos_sanity * line.norm() * d.norm();
  };
  std::vector<std::pair<int, int>> cut;
  forEachPair(pts, o.cluster_tolerance, [&](int i, int j, float) {
    const std::size_t a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
    if (split && (valley[a] || valley[b] || breaks(normal[a], normal[b], at(a) - at(b)))) {
      cut.emplace_back(i, j);
      return;
    }
    parent[static_cast<std::size_t>(find(i))] = find(j);
  });
  // Small pieces (a crease's points, a noisy rim) rejoin the neighbour they were cut from most often, until
  // no small piece has one. Each round keeps only the cut pairs that still join two pieces.
  std::vector<int> size(n, 0);
  for (bool merged = true; merged;) {
    merged = false;
    std::fill(size.begin(), size.end(), 0);
    for (std::size_t i = 0; i < n; ++i) ++size[static_cast<std::size_t>(find(static_cast<int>(i)))];
    std::unordered_map<std::uint64_t, int> links;  // (small piece, neighbour) → cut pairs
    std::size_t kept = 0;
    for (const auto& [i, j] : cut) {
      const int a = find(i), b = find(j);
      if (a == b) continue;
      cut[kept++] = {i, j};
      auto pack = [](int x, int y) { return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) | static_cast<std::uint32_t>(y); };
      if (size[static_cast<std::size_t>(a)] < o.min_cluster_points) ++links[pack(a, b)];
      if (size[static_cast<std::size_t>(b)] < o.min_cluster_points) ++links[pack(b, a)];
    }
    cut.resize(kept);
    std::unordered_map<int, std::pair<int, int>> best;  // small piece → (links, neighbour)
    for (const auto& [ab, k] : links) {
      const int a = static_cast<int>(ab >> 32), b = static_cast<int>(ab & 0xFFFFFFFFu);
      auto& e = best[a];
      if (k > e.first || (k == e.first && b < e.second)) e = {k, b};
    }
    for (const auto& [a, kb] : best)
      if (find(a) != find(kb.second)) {
        parent[static_cast<std::size_t>(find(a))] = find(kb.second);
        merged = true;
      }
  }
  std::map<int, std::vector<int>> groups;
  for (std::size_t i = 0; i < n; ++i) groups[find(static_cast<int>(i))].push_back(static_cast<int>(i));
  // A piece that floats (its lowest point support_gap above min_height) and rests on no other piece (no
  // cut pair with any) is held up by something the camera cannot see. When it is in front of a piece
  // (nearer the viewpoint) whose footprint comes within overhang_reach and which rises above the piece's
  // lowest point, it is that piece's overhang seen across a gap in the depth (a bowl's front wall over
  // its foot). Behind a piece, it is an object that piece hides; above a piece's top, one lying on it.
  if (o.support_gap > 0 && groups.size() > 1) {
    const Vec3 e1 = plane.normal.unitOrthogonal(), e2 = plane.normal.cross(e1);
    pcl::PointCloud<pcl::PointXYZ>::Ptr foot(new pcl::PointCloud<pcl::PointXYZ>);
    for (std::size_t i = 0; i < n; ++i) foot->points.emplace_back(static_cast<float>(e1.dot(at(i))), static_cast<float>(e2.dot(at(i))), 0.0f);
    detail::GridSearch foot_grid(o.overhang_reach);
    foot_grid.setInputCloud(foot);
    pcl::Indices nb;
    std::vector<float> d2;
    std::set<int> touching;
    for (const auto& [i, j] : cut)
      if (find(i) != find(j)) touching.insert(find(i)), touching.insert(find(j));
    std::unordered_map<int, double> depth, low, high;  // piece → distance of its centroid from the viewpoint, height range
    for (const auto& [root, g] : groups) {
      Vec3 c = Vec3::Zero();
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int i : g) {
        c += at(static_cast<std::size_t>(i));
        const double h = plane.signedDistance(at(static_cast<std::size_t>(i)));
        lo = std::min(lo, h), hi = std::max(hi, h);
      }
      depth[root] = (c / static_cast<double>(g.size()) - viewpoint).norm();
      low[root] = lo, high[root] = hi;
    }
    std::vector<std::pair<int, int>> joins;  // (floating piece, the piece it overhangs)
    for (const auto& [root, g] : groups) {
      if (low[root] < o.min_height + o.support_gap || touching.count(root)) continue;
      std::map<int, float> gap;  // other piece → nearest footprint distance²
      for (int i : g) {
        foot_grid.radiusSearch(foot->points[static_cast<std::size_t>(i)], o.overhang_reach, nb, d2);
        for (std::size_t k = 0; k < nb.size(); ++k) {
          const int other = find(nb[k]);
          if (other == root || depth[root] >= depth[other] || high[other] < low[root]) continue;
          auto [it, fresh] = gap.try_emplace(other, d2[k]);
          if (!fresh) it->second = std::min(it->second, d2[k]);
        }
      }
      if (!gap.empty())
        joins.emplace_back(root, std::min_element(gap.begin(), gap.end(), [](const auto& a, const auto& b) { return a.second < b.second; })->first);
    }
    if (!joins.empty()) {
      for (const auto& [a, b] : joins) parent[static_cast<std::size_t>(find(a))] = find(b);
      groups.clear();
      for (std::size_t i = 0; i < n; ++i) groups[find(static_cast<int>(i))].push_back(static_cast<int>(i));
    }
  }
  std::vector<std::vector<int>> out;
  for (auto& [root, g] : groups)
    if (static_cast<int>(g.size()) >= o.min_cluster_points && static_cast<int>(g.size()) <= o.max_cluster_points) out.push_back(std::move(g));
  return out;
}
// The dominant plane by RANSAC, as PCL's SACSegmentation (plane model, RANSAC, optimised coefficients)
// finds it: planes through three random points, the one with the most points within `distance` wins,
// the draws stopping once one all-inlier draw is 99 % sure (at most `iterations`); the winner is refitted
// to its inliers by least squares (the least principal axis) and its inliers taken again. Its own
// generator, seeded alike every call: the same cloud gives the same plane. Coefficients (n, d), |n| = 1.
bool dominantPlane(const pcl::PointCloud<pcl::PointXYZ>& pts, double distance, int iterations, Eigen::Vector4d& coeff, std::vector<int>& inliers) {
  const std::size_t n = pts.size();
  inliers.clear();
  if (n < 3) return false;
  auto at = [&](std::size_t i) { return Vec3(pts[i].x, pts[i].y, pts[i].z); };
  auto within = [&](const Eigen::Vector4d& c, std::vector<int>* out) {
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(c.head<3>().dot(at(i)) + c[3]) <= distance) {
        ++count;
        if (out) out->push_back(static_cast<int>(i));
      }
    return count;
  };
  std::mt19937 rng(12345);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::size_t best = 0;
  Eigen::Vector4d best_c = Eigen::Vector4d::Zero();
  double needed = static_cast<double>(iterations);
  for (int it = 0, skipped = 0; it < iterations && static_cast<double>(it) < needed && skipped < 10 * iterations;) {
    const Vec3 a = at(pick(rng)), b = at(pick(rng)), c = at(pick(rng));
    Vec3 normal = (b - a).cross(c - a);
    if (normal.norm() < 1e-12) {
      ++skipped;  // collinear or repeated: not a draw
      continue;
    }
    ++it;
    normal.normalize();
    const Eigen::Vector4d plane(normal.x(), normal.y(), normal.z(), -normal.dot(a));
    const std::size_t count = within(plane, nullptr);
    if (count > best) {
      best = count, best_c = plane;
      const double w = static_cast<double>(best) / static_cast<double>(n);
      const double miss = 1.0 - w * w * w;
      needed = miss <= 0.0 ? 0.0 : miss >= 1.0 ? static_cast<double>(iterations) : std::log(0.01) / std::log(miss);
    }
  }
  if (best < 3) return false;
  std::vector<int> first;
  within(best_c, &first);
  Vec3 mean = Vec3::Zero();
  for (int i : first) mean += at(static_cast<std::size_t>(i));
  mean /= static_cast<double>(first.size());
  Mat3 C = Mat3::Zero();
  for (int i : first) C += (at(static_cast<std::size_t>(i)) - mean) * (at(static_cast<std::size_t>(i)) - mean).transpose();
  const Vec3 normal = Eigen::SelfAdjointEigenSolver<Mat3>(C).eigenvectors().col(0);
  coeff << normal, -normal.dot(mean);
  within(coeff, &inliers);
  return true;
}

// The hysteresis of TabletopOptions::grow_height: breadth-first from the points of each cluster no
// taller than grow_max_height through the low points (grow_height up to min_height, inside the table's
// outline) whose neighbours within grow_radius have a median height of grow_height or more. A point joins
// the first cluster to reach it, so growth never joins two clusters. The clusters hold indices into pts;
// each point is visited once.
void growDown(const pcl::PointCloud<pcl::PointXYZ>& pts, TabletopResult& r, const std::vector<Eigen::Vector2d>& outline, const Vec3& e1,
              const Vec3& e2, const TabletopOptions& o) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr band(new pcl::PointCloud<pcl::PointXYZ>);  // the table's surface and the low points
  std::vector<int> band_index;                                                    // into pts
  std::vector<float> height;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3 p(pts[i].x, pts[i].y, pts[i].z);
    const double s = r.plane.signedDistance(p);
    if (s > -o.min_height && s <= o.min_height && detail::insideConvex(outline, {e1.dot(p), e2.dot(p)})) {
      band->points.push_back(pts[i]);
      band_index.push_back(static_cast<int>(i));
      height.push_back(static_cast<float>(s));
    }
  }
  if (band->empty()) return;
  band->width = static_cast<std::uint32_t>(band->size());
  band->height = 1;
  detail::GridSearch grid(o.grow_radius);
  grid.setInputCloud(band);
  pcl::Indices nb;
  std::vector<float> d2, hs;
  std::vector<char> state(band->size(), 0);  // 0 unseen, 1 joined, 2 refused
  auto passes = [&](int k) {
    if (height[static_cast<std::size_t>(k)] < o.grow_height) return false;
    grid.radiusSearch(band->points[static_cast<std::size_t>(k)], o.grow_radius, nb, d2);
    hs.clear();
    for (int j : nb) hs.push_back(height[static_cast<std::size_t>(j)]);
    std::nth_element(hs.begin(), hs.begin() + static_cast<std::ptrdiff_t>(hs.size() / 2), hs.end());
    return hs[hs.size() / 2] >= o.grow_height;
  };
  pcl::Indices reach;
  std::vector<float> reach_d2;
  for (auto& c : r.clusters) {
    double top = 0.0;
    for (int k : c) top = std::max(top, r.plane.signedDistance(Vec3(pts[static_cast<std::size_t>(k)].x, pts[static_cast<std::size_t>(k)].y, pts[static_cast<std::size_t>(k)].z)));
    if (top > o.grow_max_height) continue;
    std::vector<pcl::PointXYZ> frontier;
    for (int k : c) frontier.push_back(pts[static_cast<std::size_t>(k)]);
    while (!frontier.empty()) {
      const pcl::PointXYZ p = frontier.back();
      frontier.pop_back();
      grid.radiusSearch(p, o.grow_radius, reach, reach_d2);
      for (int k : reach) {
        char& st = state[static_cast<std::size_t>(k)];
        if (st) continue;
        st = passes(k) ? 1 : 2;
        if (st == 2) continue;
        c.push_back(band_index[static_cast<std::size_t>(k)]);
        frontier.push_back(band->points[static_cast<std::size_t>(k)]);
      }
    }
  }
}
}  // namespace

TabletopResult segmentTabletop(const PointCloud& cloud, const TabletopOptions& o) {
  if (cloud.empty()) throw Error(ErrorCode::InvalidArgument, "tabletop", "the cloud is empty");
  if (!(o.voxel > 0) || !(o.plane_distance > 0) || o.plane_iterations < 1 || !(o.cluster_tolerance > 0) || !(o.max_height > o.min_height) ||
      o.min_cluster_points < 1 || !(o.normal_radius > 0) || !(o.concave_tolerance > 0 && o.concave_tolerance <= M_PI) || !(o.valley_depth > 0) ||
      !(o.support_gap >= 0) || !(o.overhang_reach > 0) || !(o.grow_height >= 0 && o.grow_height < o.min_height) || !(o.grow_radius > 0) || !(o.grow_max_height >= 0))
    throw Error(ErrorCode::InvalidArgument, "tabletop",
                "voxel, plane distance, cluster tolerance, normal radius, valley depth, overhang reach and iterations must be positive, "
                "support gap not negative, max height above min height, grow height in [0, min height), grow radius positive, grow max height not negative, concave tolerance in (0, π]");
  TabletopResult r;
  r.sample = voxelDownsample(cloud, o.voxel);
  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i : r.sample) {
    const Vec3& p = cloud.points[static_cast<std::size_t>(i)];
    pts->points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  pts->width = static_cast<std::uint32_t>(pts->points.size());
  pts->height = 1;
  if (pts->size() < 3) {
    r.reason = "too few points for a plane";
    return r;
  }
  std::vector<int> inliers;
  Eigen::Vector4d coeff;
  const bool found = dominantPlane(*pts, o.plane_distance, o.plane_iterations, coeff, inliers);
  r.plane_inliers = static_cast<int>(inliers.size());
  if (!found || r.plane_inliers < o.min_plane_fraction * static_cast<double>(pts->size())) {
    r.status = TabletopResult::Status::NoPlane;
    r.reason = "no plane holds " + std::to_string(static_cast<int>(100 * o.min_plane_fraction)) + " % of the points (best: " +
               std::to_string(r.plane_inliers) + " of " + std::to_string(pts->size()) + ")";
    return r;
  }
  Vec3 n = coeff.head<3>();
  double d = coeff[3];
  const double len = n.norm();
  n /= len;
  d /= len;
  // The table's top is the side with more points in the object band.
  int above = 0, below = 0;
  for (const auto& p : pts->points) {
    const double s = n.dot(Vec3(p.x, p.y, p.z)) + d;
    above += s > o.min_height && s < o.max_height;
    below += -s > o.min_height && -s < o.max_height;
  }
  if (below > above) n = -n, d = -d;
  r.plane = {n, d};
  // Only what stands on the table: the object points must project inside the table's outline (the 2-D
  // convex hull of the plane's inliers), so walls and clutter beyond its edge are not objects.
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> outline;
  for (int k : inliers) {
    const auto& p = pts->points[static_cast<std::size_t>(k)];
    outline.emplace_back(e1.dot(Vec3(p.x, p.y, p.z)), e2.dot(Vec3(p.x, p.y, p.z)));
  }
  outline = detail::convexHull2d(std::move(outline));
  pcl::PointCloud<pcl::PointXYZ>::Ptr objects(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> object_index;  // into r.sample
  for (std::size_t i = 0; i < pts->size(); ++i) {
    const auto& p = pts->points[i];
    const double s = r.plane.signedDistance(Vec3(p.x, p.y, p.z));
    if (s > o.min_height && s < o.max_height && detail::insideConvex(outline, {e1.dot(Vec3(p.x, p.y, p.z)), e2.dot(Vec3(p.x, p.y, p.z))})) {
      objects->points.push_back(p);
      object_index.push_back(static_cast<int>(i));
    }
  }
  objects->width = static_cast<std::uint32_t>(objects->points.size());
  objects->height = 1;
  r.status = TabletopResult::Status::NoObjects;
  if (objects->empty()) {
    r.reason = "nothing between " + std::to_string(o.min_height) + " and " + std::to_string(o.max_height) + " m above the plane";
    return r;
  }
  for (const auto& c : concaveAwareClusters(*objects, cloud.viewpoint, r.plane, o)) {
    std::vector<int> idx;  // into r.sample, until the growth below
    for (int k : c) idx.push_back(object_index[static_cast<std::size_t>(k)]);
    r.clusters.push_back(std::move(idx));
  }
  if (o.grow_height > 0 && !r.clusters.empty()) growDown(*pts, r, outline, e1, e2, o);
  for (auto& c : r.clusters)
    for (int& k : c) k = r.sample[static_cast<std::size_t>(k)];
  std::sort(r.clusters.begin(), r.clusters.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  if (r.clusters.empty()) {
    r.reason = std::to_string(objects->size()) + " points above the table, no cluster of " + std::to_string(o.min_cluster_points) + " or more";
    return r;
  }
  r.status = TabletopResult::Status::Ok;
  r.reason = std::to_string(r.clusters.size()) + " objects on a plane of " + std::to_string(r.plane_inliers) + " points";
  return r;
}

Mesh convexHullMesh(const std::vector<Vec3>& points) { return convexHull(points); }

PointCloud sampleSurface(const Mesh& mesh, double spacing, unsigned seed) {
  if (mesh.empty() || !(spacing > 0.0)) throw Error(ErrorCode::InvalidArgument, "sample", "empty mesh or spacing ≤ 0");
  const auto& v = mesh.vertices();
  const auto& f = mesh.faces();
  std::vector<double> cumulative;
  double total = 0.0;
  for (const auto& t : f) cumulative.push_back(total += 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm());
  const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(total / (spacing * spacing)));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) - cumulative.begin());
    const auto& t = f[std::min(k, f.size() - 1)];
    double a = u(rng), b = u(rng);
    if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
    out.points.push_back(v[t[0]] + a * (v[t[1]] - v[t[0]]) + b * (v[t[2]] - v[t[0]]));
  }
  return out;
}

}  // namespace eigengrasp
