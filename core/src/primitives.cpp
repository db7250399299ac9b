#include "eigengrasp/core/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace eigengrasp {
namespace {

// A closed surface of revolution about z from a profile (r, z), bottom to top; poles where r == 0.
Mesh revolve(const std::vector<std::pair<double, double>>& profile, int segments) {
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> f;
  std::vector<int> ring_start;
  for (const auto& [r, z] : profile) {
    ring_start.push_back(static_cast<int>(v.size()));
    if (r == 0.0) {
      v.emplace_back(0.0, 0.0, z);
    } else {
      for (int s = 0; s < segments; ++s) {
        const double a = 2.0 * std::numbers::pi * s / segments;
        v.emplace_back(r * std::cos(a), r * std::sin(a), z);
      }
    }
  }
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    const bool pole0 = profile[i].first == 0.0;
    const bool pole1 = profile[i + 1].first == 0.0;
    const int a0 = ring_start[i];
    const int b0 = ring_start[i + 1];
    for (int s = 0; s < segments; ++s) {
      const int s1 = (s + 1) % segments;
      if (pole0 && !pole1) {
        f.push_back({a0, b0 + s1, b0 + s});
      } else if (!pole0 && pole1) {
        f.push_back({a0 + s, a0 + s1, b0});
      } else if (!pole0 && !pole1) {
        f.push_back({a0 + s, a0 + s1, b0 + s1});
        f.push_back({a0 + s, b0 + s1, b0 + s});
      }
    }
  }
  return Mesh(std::move(v), std::move(f));
}

}  // namespace

Mesh makeBox(const Vec3& size) {
  const Vec3 h = 0.5 * size;
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) {
    v.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  std::vector<std::array<int, 3>> f = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                       {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return Mesh(std::move(v), std::move(f));
}

Mesh makeSphere(double radius, int rings, int segments) { return makeEllipsoid(Vec3::Constant(radius), rings, segments); }

Mesh makeEllipsoid(const Vec3& radii, int rings, int segments) {
  std::vector<std::pair<double, double>> profile;
  for (int i = 0; i <= rings; ++i) {
    const double phi = std::numbers::pi * i / rings;  // from the south pole
    profile.emplace_back(i == 0 || i == rings ? 0.0 : std::sin(phi), -std::cos(phi));
  }
  Mesh unit = revolve(profile, segments);
  std::vector<Vec3> v = unit.vertices();
  for (auto& p : v) p = p.cwiseProduct(radii);
  return Mesh(std::move(v), unit.faces());
}

Mesh makeCylinder(double radius, double length, int segments, int rings) {
  const double h = 0.5 * length;
  std::vector<std::pair<double, double>> profile{{0.0, -h}};
  rings = std::max(rings, 1);
  for (int i = 0; i <= rings; ++i) profile.emplace_back(radius, -h + length * i / rings);
  profile.emplace_back(0.0, h);
  return revolve(profile, segments);
}

Mesh makeCone(double radius, double height, int segments, int rings) {
  const double h = 0.5 * height;
  rings = std::max(rings, 1);
  std::vector<std::pair<double, double>> profile{{0.0, -h}};
  for (int i = 0; i < rings; ++i) profile.emplace_back(radius * (1.0 - static_cast<double>(i) / rings), -h + height * i / rings);
  profile.emplace_back(0.0, h);
  return revolve(profile, segments);
}

Mesh makeCapsule(double radius, double length, int segments, int rings) {
  const double h = 0.5 * length;
  std::vector<std::pair<double, double>> profile;
  for (int i = 0; i <= rings; ++i) {  // bottom hemisphere
    const double phi = 0.5 * std::numbers::pi * i / rings;
    profile.emplace_back(i == 0 ? 0.0 : radius * std::sin(phi), -h - radius * std::cos(phi));
  }
  for (int i = rings; i >= 0; --i) {  // top hemisphere
    const double phi = 0.5 * std::numbers::pi * i / rings;
    profile.emplace_back(i == 0 ? 0.0 : radius * std::sin(phi), h + radius * std::cos(phi));
  }
  return revolve(profile, segments);
}

}  // namespace eigengrasp
