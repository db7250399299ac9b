#include "eigengrasp/simulation/convex_decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <unordered_map>

#include "eigengrasp/core/convex_hull.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/scene.hpp"

namespace eigengrasp {
namespace {

// Points on a mesh's surface about `spacing` apart (area-weighted, seeded), its vertices first.
std::vector<Vec3> sampleSurfacePoints(const Mesh& mesh, double spacing, std::uint64_t seed, std::size_t cap, bool with_vertices) {
  const auto& v = mesh.vertices();
  const auto& f = mesh.faces();
  std::vector<Vec3> out;
  if (with_vertices) out = v;
  std::vector<double> cumulative;
  cumulative.reserve(f.size());
  double total = 0.0;
  for (const auto& t : f) cumulative.push_back(total += 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm());
  if (!(total > 0.0)) return out;
  const std::size_t n = std::min(cap, std::max<std::size_t>(16, static_cast<std::size_t>(total / (spacing * spacing))));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) - cumulative.begin());
    const auto& t = f[std::min(k, f.size() - 1)];
    double a = u(rng), b = u(rng);
    if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
    out.push_back(v[t[0]] + a * (v[t[1]] - v[t[0]]) + b * (v[t[2]] - v[t[0]]));
  }
  return out;
}

struct Piece {
  std::vector<Vec3> points;
  Mesh hull;
  double deviation = 0.0;  // max distance of the hull's outside surface from the mesh
  bool final = false;
};

// Distances from the mesh's surface of the hull's surface points that lie outside the mesh.
std::vector<double> excess(const Scene& scene, int body, const Mesh& hull, double spacing, std::uint64_t seed) {
  std::vector<double> d;
  for (const Vec3& p : sampleSurfacePoints(hull, spacing, seed, 3000, true)) {
    if (scene.contains(body, p)) continue;
    d.push_back(scene.closestPoint(p, body).distance);
  }
  return d;
}

double maxOf(const std::vector<double>& d) { return d.empty() ? 0.0 : *std::max_element(d.begin(), d.end()); }

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  return h;
}

std::uint64_t hashOf(const Mesh& mesh, const DecompositionOptions& o) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const Vec3& v : mesh.vertices()) h = fnv(h, v.data(), sizeof(double) * 3);
  for (const auto& f : mesh.faces()) h = fnv(h, f.data(), sizeof(int) * 3);
  const double nums[] = {o.tolerance, static_cast<double>(o.max_pieces), o.sample_spacing, o.min_piece_extent, static_cast<double>(o.seed), static_cast<double>(o.max_hull_vertices), 3.0 /* format */};
  return fnv(h, nums, sizeof nums);
}

constexpr char kMagic[8] = {'E', 'G', 'D', 'E', 'C', 'O', 'M', '1'};

bool readCache(const std::filesystem::path& path, ConvexDecomposition& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char magic[8];
  in.read(magic, 8);
  if (!in || std::memcmp(magic, kMagic, 8) != 0) return false;
  std::uint32_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in || n == 0 || n > 4096) return false;
  ConvexDecomposition d;
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint32_t nv = 0, nf = 0;
    in.read(reinterpret_cast<char*>(&nv), sizeof nv);
    if (!in || nv < 4 || nv > 1'000'000) return false;
    std::vector<Vec3> v(nv);
    for (auto& p : v) in.read(reinterpret_cast<char*>(p.data()), sizeof(double) * 3);
    in.read(reinterpret_cast<char*>(&nf), sizeof nf);
    if (!in || nf < 4 || nf > 2'000'000) return false;
    std::vector<std::array<int, 3>> f(nf);
    for (auto& t : f) in.read(reinterpret_cast<char*>(t.data()), sizeof(int) * 3);
    if (!in) return false;
    for (const auto& t : f)
      for (int k : t)
        if (k < 0 || k >= static_cast<int>(nv)) return false;
    for (const auto& p : v)
      if (!p.allFinite()) return false;
    d.pieces.emplace_back(std::move(v), std::move(f));
  }
  double nums[6];
  std::uint8_t convex = 0;
  std::int32_t samples = 0;
  in.read(reinterpret_cast<char*>(nums), sizeof nums);
  in.read(reinterpret_cast<char*>(&convex), 1);
  in.read(reinterpret_cast<char*>(&samples), sizeof samples);
  if (!in) return false;
  d.deviation = {nums[0], nums[1], nums[2], nums[3], samples};
  d.hull_volume = nums[4];
  d.convex = convex != 0;
  out = std::move(d);
  return true;
}

void writeCache(const std::filesystem::path& path, const ConvexDecomposition& d) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  const std::filesystem::path tmp = path.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) return;  // a cache that cannot be written is only slower next time
    out.write(kMagic, 8);
    const auto n = static_cast<std::uint32_t>(d.pieces.size());
    out.write(reinterpret_cast<const char*>(&n), sizeof n);
    for (const Mesh& m : d.pieces) {
      const auto nv = static_cast<std::uint32_t>(m.numVertices()), nf = static_cast<std::uint32_t>(m.numFaces());
      out.write(reinterpret_cast<const char*>(&nv), sizeof nv);
      for (const Vec3& p : m.vertices()) out.write(reinterpret_cast<const char*>(p.data()), sizeof(double) * 3);
      out.write(reinterpret_cast<const char*>(&nf), sizeof nf);
      for (const auto& t : m.faces()) out.write(reinterpret_cast<const char*>(t.data()), sizeof(int) * 3);
    }
    const double nums[6] = {d.deviation.max, d.deviation.p95, d.deviation.mean, d.deviation.single_hull_max, d.hull_volume, 0.0};
    const std::uint8_t convex = d.convex ? 1 : 0;
    const std::int32_t samples = d.deviation.samples;
    out.write(reinterpret_cast<const char*>(nums), sizeof nums);
    out.write(reinterpret_cast<const char*>(&convex), 1);
    out.write(reinterpret_cast<const char*>(&samples), sizeof samples);
    if (!out) {
      out.close();
      std::filesystem::remove(tmp, ec);
      return;
    }
  }
  std::filesystem::rename(tmp, path, ec);  // atomic: concurrent writers leave one whole file
  if (ec) std::filesystem::remove(tmp, ec);
}

}  // namespace

ConvexDecomposition decomposeConvex(const Mesh& mesh, const DecompositionOptions& o) {
  if (mesh.empty()) throw Error(ErrorCode::InvalidArgument, "convex decomposition", "empty mesh");
  if (!(o.tolerance > 0) || !(o.sample_spacing > 0) || o.max_pieces < 1)
    throw Error(ErrorCode::InvalidArgument, "convex decomposition", "tolerance and spacing must be > 0, max_pieces ≥ 1");
  Scene scene;
  const int body = scene.addBody(std::make_shared<const Mesh>(mesh));
  scene.commit();
  // Enough samples to hull every piece; bounded whatever the spacing asked for.
  const std::vector<Vec3> samples = sampleSurfacePoints(mesh, o.sample_spacing, o.seed, 200'000, true);
  const double check_spacing = 2.0 * o.sample_spacing;

  std::vector<Piece> pieces(1);
  pieces[0].points = samples;
  pieces[0].hull = convexHull(samples);
  pieces[0].deviation = maxOf(excess(scene, body, pieces[0].hull, check_spacing, o.seed));
  ConvexDecomposition out;
  out.deviation.single_hull_max = pieces[0].deviation;
  out.convex = pieces[0].deviation <= o.tolerance;

  while (static_cast<int>(pieces.size()) < o.max_pieces) {
    int worst = -1;
    for (int i = 0; i < static_cast<int>(pieces.size()); ++i)
      if (!pieces[i].final && pieces[i].deviation > o.tolerance && (worst < 0 || pieces[i].deviation > pieces[worst].deviation)) worst = i;
    if (worst < 0) break;
    Piece& p = pieces[worst];
    const Bounds b = p.hull.bounds();
    if (b.size().maxCoeff() < o.min_piece_extent) {
      p.final = true;
      continue;
    }
    // The cut that leaves the least hull volume (V-HACD's criterion), over 3 axes × 3 quantiles.
    double best_volume = std::numeric_limits<double>::infinity();
    Piece best_a, best_b;
    std::vector<double> coord(p.points.size());
    for (int axis = 0; axis < 3; ++axis) {
      if (b.size()[axis] < 0.5 * o.min_piece_extent) continue;
      for (std::size_t i = 0; i < p.points.size(); ++i) coord[i] = p.points[i][axis];
      for (double q : {0.25, 0.5, 0.75}) {
        std::vector<double> c = coord;
        const auto k = static_cast<std::size_t>(q * static_cast<double>(c.size() - 1));
        std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(k), c.end());
        const double cut = c[k];
        Piece a, bb;
        for (const Vec3& pt : p.points) (pt[axis] <= cut ? a.points : bb.points).push_back(pt);
        if (a.points.size() < 8 || bb.points.size() < 8) continue;
        try {
          a.hull = convexHull(a.points);
          bb.hull = convexHull(bb.points);
        } catch (const Error&) {
          continue;  // a flat side: not this cut
        }
        const double v = a.hull.volume() + bb.hull.volume();
        if (v < best_volume) {
          best_volume = v;
          best_a = std::move(a);
          best_b = std::move(bb);
        }
      }
    }
    if (!std::isfinite(best_volume)) {
      p.final = true;
      continue;
    }
    best_a.deviation = maxOf(excess(scene, body, best_a.hull, check_spacing, o.seed + pieces.size()));
    best_b.deviation = maxOf(excess(scene, body, best_b.hull, check_spacing, o.seed + pieces.size() + 7));
    pieces[worst] = std::move(best_a);
    pieces.push_back(std::move(best_b));
  }

  std::vector<double> all;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    Mesh hull = convexHullLimited(pieces[i].hull.vertices(), o.max_hull_vertices);
    out.hull_volume += hull.volume();
    const auto d = excess(scene, body, hull, check_spacing, o.seed + 1000 + i);
    all.insert(all.end(), d.begin(), d.end());
    out.pieces.push_back(std::move(hull));
  }
  out.deviation.samples = static_cast<int>(all.size());
  if (!all.empty()) {
    std::sort(all.begin(), all.end());
    out.deviation.max = all.back();
    out.deviation.p95 = all[static_cast<std::size_t>(0.95 * static_cast<double>(all.size() - 1))];
    double s = 0.0;
    for (double d : all) s += d;
    out.deviation.mean = s / static_cast<double>(all.size());
  }
  return out;
}

std::filesystem::path defaultDecompositionCache() {
  if (const char* e = std::getenv("EIGENGRASP_CACHE"); e && *e) return std::filesystem::path(e) / "decompositions";
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "eigengrasp" / "decompositions";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "eigengrasp" / "decompositions";
  return std::filesystem::temp_directory_path() / "eigengrasp" / "decompositions";
}

ConvexDecomposition decomposeConvexCached(const Mesh& mesh, const DecompositionOptions& options, const std::filesystem::path& cache_dir) {
  const std::filesystem::path dir = cache_dir.empty() ? defaultDecompositionCache() : cache_dir;
  char name[40];
  std::snprintf(name, sizeof name, "%016llx.decomp", static_cast<unsigned long long>(hashOf(mesh, options)));
  const std::filesystem::path path = dir / name;
  ConvexDecomposition d;
  if (readCache(path, d)) return d;
  d = decomposeConvex(mesh, options);
  writeCache(path, d);
  return d;
}

Mesh simulatedShape(const ConvexDecomposition& decomposition) {
  if (decomposition.pieces.empty()) throw Error(ErrorCode::InvalidArgument, "simulation", "a decomposition without pieces");
  Mesh out;
  for (const Mesh& piece : decomposition.pieces) out.append(piece);
  return out;
}

const char* toString(PlanOn on) { return on == PlanOn::Hulls ? "hulls" : "mesh"; }

std::optional<PlanOn> parsePlanOn(const std::string& text) {
  for (const PlanOn on : {PlanOn::Mesh, PlanOn::Hulls})
    if (text == toString(on)) return on;
  return std::nullopt;
}

}  // namespace eigengrasp
