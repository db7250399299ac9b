#include "eigengrasp/core/convex_hull.hpp"

#include <libqhull_r/qhull_ra.h>

#include <algorithm>
#include <cstdio>
#include <unordered_map>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

Mesh convexHull(const std::vector<Vec3>& points) {
  if (points.size() < 4) throw Error(ErrorCode::InvalidArgument, "convex hull", "fewer than 4 points");
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const auto& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  qhT qh_storage;
  qhT* qh = &qh_storage;
  FILE* null_file = std::fopen("/dev/null", "w");
  qh_zero(qh, null_file);
  char flags[] = "qhull Qt";
  const int code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, flags, nullptr, null_file);
  Mesh out;
  if (code == 0) {
    std::vector<Vec3> vertices;
    std::unordered_map<int, int> index;
    std::vector<std::array<int, 3>> faces;
    facetT* facet;
    FORALLfacets {
      std::array<int, 3> f{};
      int k = 0;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        const int id = qh_pointid(qh, vertex->point);
        auto [it, fresh] = index.try_emplace(id, static_cast<int>(vertices.size()));
        if (fresh) vertices.push_back(points[static_cast<std::size_t>(id)]);
        if (k < 3) f[static_cast<std::size_t>(k)] = it->second;
        ++k;
      }
      if (k != 3) continue;
      // qhull's facet normal is outward: order the triangle to match it.
      const Vec3 n(facet->normal[0], facet->normal[1], facet->normal[2]);
      const Vec3& a = vertices[static_cast<std::size_t>(f[0])];
      const Vec3 nrm = (vertices[static_cast<std::size_t>(f[1])] - a).cross(vertices[static_cast<std::size_t>(f[2])] - a);
      if (nrm.dot(n) < 0) std::swap(f[1], f[2]);
      faces.push_back(f);
    }
    if (faces.size() >= 4) out = Mesh(std::move(vertices), std::move(faces));
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  std::fclose(null_file);
  if (code != 0 || out.empty()) throw Error(ErrorCode::InvalidArgument, "convex hull", "the points are flat or degenerate (qhull found no hull)");
  return out;
}

Mesh convexHullLimited(const std::vector<Vec3>& points, int max_vertices) {
  Mesh full = convexHull(points);
  if (max_vertices < 4 || static_cast<int>(full.numVertices()) <= max_vertices) return full;
  const auto& v = full.vertices();
  // Farthest-point sampling from the vertex farthest from the centroid.
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : v) c += p;
  c /= static_cast<double>(v.size());
  std::vector<double> dist(v.size());
  std::size_t first = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if ((v[i] - c).squaredNorm() > (v[first] - c).squaredNorm()) first = i;
  std::vector<Vec3> chosen{v[first]};
  for (std::size_t i = 0; i < v.size(); ++i) dist[i] = (v[i] - v[first]).squaredNorm();
  while (static_cast<int>(chosen.size()) < max_vertices) {
    const auto k = static_cast<std::size_t>(std::max_element(dist.begin(), dist.end()) - dist.begin());
    chosen.push_back(v[k]);
    for (std::size_t i = 0; i < v.size(); ++i) dist[i] = std::min(dist[i], (v[i] - v[k]).squaredNorm());
  }
  try {
    return convexHull(chosen);
  } catch (const Error&) {
    return full;
  }
}

}  // namespace eigengrasp
