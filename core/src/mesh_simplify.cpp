#include "eigengrasp/core/mesh_simplify.hpp"

#include <meshoptimizer.h>

#include <cmath>
#include <vector>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

SimplifyResult simplifyMesh(const Mesh& mesh, double tolerance, std::size_t min_faces) {
  if (mesh.empty()) throw Error(ErrorCode::InvalidArgument, "simplify", "the mesh is empty");
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) throw Error(ErrorCode::InvalidArgument, "simplify", "the tolerance must be a finite length ≥ 0");
  if (tolerance == 0.0 || mesh.numFaces() <= min_faces) return {mesh, 0.0};
  std::vector<float> xyz;
  xyz.reserve(3 * mesh.numVertices());
  for (const Vec3& v : mesh.vertices()) xyz.insert(xyz.end(), {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())});
  std::vector<unsigned> in;
  in.reserve(3 * mesh.numFaces());
  for (const auto& f : mesh.faces()) in.insert(in.end(), {static_cast<unsigned>(f[0]), static_cast<unsigned>(f[1]), static_cast<unsigned>(f[2])});
  // meshoptimizer measures the error relative to the mesh's extent.
  const float scale = meshopt_simplifyScale(xyz.data(), mesh.numVertices(), 3 * sizeof(float));
  std::vector<unsigned> out(in.size());
  float relative = 0.0f;
  const std::size_t n = meshopt_simplify(out.data(), in.data(), in.size(), xyz.data(), mesh.numVertices(), 3 * sizeof(float), 3 * min_faces,
                                         static_cast<float>(tolerance / scale), 0, &relative);
  // Keep the vertices used, in order of first use.
  std::vector<int> index(mesh.numVertices(), -1);
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> faces;
  faces.reserve(n / 3);
  for (std::size_t t = 0; t + 2 < n; t += 3) {
    std::array<int, 3> f{};
    for (int k = 0; k < 3; ++k) {
      int& i = index[out[t + static_cast<std::size_t>(k)]];
      if (i < 0) {
        i = static_cast<int>(vertices.size());
        vertices.push_back(mesh.vertices()[out[t + static_cast<std::size_t>(k)]]);
      }
      f[static_cast<std::size_t>(k)] = i;
    }
    faces.push_back(f);
  }
  if (faces.empty()) return {mesh, 0.0};
  return {Mesh(std::move(vertices), std::move(faces)), static_cast<double>(relative) * scale};
}

}  // namespace eigengrasp
