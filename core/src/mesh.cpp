#include "eigengrasp/core/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

Mesh::Mesh(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> faces)
    : vertices_(std::move(vertices)), faces_(std::move(faces)) {
  const int n = static_cast<int>(vertices_.size());
  for (const auto& v : vertices_) {
    if (!v.allFinite()) throw Error(ErrorCode::InvalidArgument, "mesh", "vertex with a NaN or infinite coordinate");
  }
  for (const auto& f : faces_) {
    for (int i : f) {
      if (i < 0 || i >= n) {
        throw Error(ErrorCode::InvalidArgument, "mesh",
                    "face index " + std::to_string(i) + " out of range [0, " + std::to_string(n) + ")");
      }
    }
  }
  computeDerived();
}

void Mesh::computeDerived() {
  face_normals_.assign(faces_.size(), Vec3::Zero());
  vertex_normals_.assign(vertices_.size(), Vec3::Zero());
  for (std::size_t i = 0; i < faces_.size(); ++i) {
    const auto& f = faces_[i];
    const Vec3 n = (vertices_[f[1]] - vertices_[f[0]]).cross(vertices_[f[2]] - vertices_[f[0]]);
    const double len = n.norm();
    if (len > 0.0) face_normals_[i] = n / len;
    for (int v : f) vertex_normals_[v] += n;  // area weighted: |n| = 2·area
  }
  for (auto& n : vertex_normals_) {
    const double len = n.norm();
    if (len > 0.0) n /= len;
  }
  closed_ = computeClosed();
  center_of_mass_ = computeCenterOfMass();
  max_radius_ = 0.0;
  for (const auto& v : vertices_) max_radius_ = std::max(max_radius_, (v - center_of_mass_).norm());
}

Bounds Mesh::bounds() const {
  Bounds b;
  if (vertices_.empty()) return b;
  b.min = b.max = vertices_.front();
  for (const auto& v : vertices_) {
    b.min = b.min.cwiseMin(v);
    b.max = b.max.cwiseMax(v);
  }
  return b;
}

double Mesh::area() const {
  double a = 0.0;
  for (const auto& f : faces_) {
    a += 0.5 * (vertices_[f[1]] - vertices_[f[0]]).cross(vertices_[f[2]] - vertices_[f[0]]).norm();
  }
  return a;
}

double Mesh::volume() const {
  double v = 0.0;
  for (const auto& f : faces_) v += vertices_[f[0]].dot(vertices_[f[1]].cross(vertices_[f[2]])) / 6.0;
  return v;
}

Vec3 Mesh::computeCenterOfMass() const {
  // Sum of signed tetrahedra (origin, a, b, c): centroid (a+b+c)/4 weighted by volume.
  double vol = 0.0;
  Vec3 c = Vec3::Zero();
  for (const auto& f : faces_) {
    const Vec3& a = vertices_[f[0]];
    const Vec3& b = vertices_[f[1]];
    const Vec3& d = vertices_[f[2]];
    const double v = a.dot(b.cross(d)) / 6.0;
    vol += v;
    c += v * (a + b + d) / 4.0;
  }
  const double scale = bounds().size().norm();
  if (std::abs(vol) > 1e-12 * scale * scale * scale && closed_) return c / vol;
  // Open or flat: area-weighted centroid of the surface.
  double area_sum = 0.0;
  Vec3 s = Vec3::Zero();
  for (const auto& f : faces_) {
    const double a = 0.5 * (vertices_[f[1]] - vertices_[f[0]]).cross(vertices_[f[2]] - vertices_[f[0]]).norm();
    area_sum += a;
    s += a * (vertices_[f[0]] + vertices_[f[1]] + vertices_[f[2]]) / 3.0;
  }
  return area_sum > 0.0 ? Vec3(s / area_sum) : bounds().center();
}

bool Mesh::computeClosed() const {
  if (faces_.empty()) return false;
  // Watertight and consistently oriented: every directed edge a→b is matched by as many b→a. This admits
  // pinched vertices (scanned meshes have a few) but no boundary and no flipped face.
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(faces_.size() * 3);
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b); };
  for (const auto& f : faces_)
    for (int k = 0; k < 3; ++k) ++directed[key(f[k], f[(k + 1) % 3])];
  for (const auto& [k, count] : directed) {
    const int a = static_cast<int>(k >> 32);
    const int b = static_cast<int>(k & 0xffffffffu);
    const auto it = directed.find(key(b, a));
    if (it == directed.end() || it->second != count) return false;
  }
  return true;
}

Mesh Mesh::transformed(const Transform& T) const {
  std::vector<Vec3> v;
  v.reserve(vertices_.size());
  for (const auto& p : vertices_) v.push_back(T * p);
  return Mesh(std::move(v), faces_);
}

void Mesh::append(const Mesh& other) {
  const int base = static_cast<int>(vertices_.size());
  vertices_.insert(vertices_.end(), other.vertices_.begin(), other.vertices_.end());
  for (auto f : other.faces_) faces_.push_back({f[0] + base, f[1] + base, f[2] + base});
  computeDerived();
}

}  // namespace eigengrasp
