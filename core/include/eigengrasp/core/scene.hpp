#pragma once
/// \file scene.hpp
/// An Embree 3 scene of rigid bodies (triangle meshes) with movable poses.
///
/// Create → add bodies → commit → query, as in Embree. Each body has its own BVH in its local frame, so
/// moving a body is a pose update, never a rebuild. Queries are const and thread-safe once committed.
/// Embree works in float; every result is recomputed in double on the triangle Embree selected, so
/// distances and ray parameters agree with a double-precision brute force.
#include <limits>
#include <memory>
#include <span>
#include <string>

#include "eigengrasp/core/mesh.hpp"

namespace eigengrasp {

/// Closest point on a body's surface to a query point (world frame).
struct ClosestPoint {
  bool found = false;  ///< false if nothing lies within the query radius
  Vec3 point{Vec3::Zero()};
  Vec3 normal{Vec3::Zero()};  ///< outward unit face normal at the closest point
  double distance = std::numeric_limits<double>::infinity();
  int body = -1;
  int face = -1;
};

/// A ray (world frame). The direction need not be unit; t is in units of |direction|.
struct Ray {
  Vec3 origin{Vec3::Zero()};
  Vec3 direction{Vec3::UnitZ()};
  double tnear = 0.0;
  double tfar = std::numeric_limits<double>::infinity();
};

struct RayHit {
  bool hit = false;
  double t = std::numeric_limits<double>::infinity();
  Vec3 point{Vec3::Zero()};
  Vec3 normal{Vec3::Zero()};  ///< unit face normal of the hit triangle (world frame)
  int body = -1;
  int face = -1;
};

/// Result of an exact surface–surface and containment test between two bodies.
struct CollisionResult {
  bool colliding = false;
  /// Largest distance from a vertex of one body that lies inside the other (closed) body to that
  /// body's surface, metres; 0 when only the surfaces cross without an enclosed vertex.
  double penetration_depth = 0.0;
  /// Edges of one body that cross a triangle of the other: all of them when the depth is asked for,
  /// else at least one when colliding (the test stops at the first).
  int crossing_edges = 0;
};

class Scene {
public:
  Scene();
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;

  /// Adds a body; returns its index. The mesh is shared, not copied.
  int addBody(std::shared_ptr<const Mesh> mesh, const Transform& T_world_body = Transform::Identity(),
              std::string name = {});
  /// Moves a body. Closest-point and collision queries see the new pose at once; ray queries after commit().
  void setPose(int body, const Transform& T_world_body);
  const Transform& pose(int body) const;
  /// Excludes a body from scene-wide queries (rays, closestPoint over all bodies) without removing it.
  void setEnabled(int body, bool enabled);
  bool enabled(int body) const;
  void setColor(int body, const Vec3& rgb);  ///< rgb in [0,1], used by the renderer
  const Vec3& color(int body) const;
  const std::string& name(int body) const;
  const Mesh& mesh(int body) const;
  int numBodies() const;
  /// World-frame bounds of the enabled bodies.
  Bounds bounds() const;

  /// Builds new BVHs and refreshes the instance transforms. Required before ray queries.
  void commit();

  /// Closest point on one body, searching within max_distance (a finite radius is ~20× faster).
  ClosestPoint closestPoint(const Vec3& p_world, int body,
                            double max_distance = std::numeric_limits<double>::infinity()) const;
  /// True if some point of the body's surface lies within `radius` of p_world; stops at the first one found,
  /// so it costs much less than closestPoint.
  bool anyWithin(const Vec3& p_world, int body, double radius) const;
  /// Closest point over all enabled bodies.
  ClosestPoint closestPointAny(const Vec3& p_world,
                               double max_distance = std::numeric_limits<double>::infinity()) const;
  /// First hit along a ray among the enabled bodies.
  RayHit castRay(const Ray& ray) const;
  /// First hit along a ray on one body only (enabled or not); needs no commit().
  RayHit castRay(const Ray& ray, int body) const;
  /// Many rays, traced in packets of 16. hits.size() must equal rays.size().
  void castRays(std::span<const Ray> rays, std::span<RayHit> hits) const;
  /// True if the segment from a to b crosses the surface of body (an occlusion query).
  bool segmentHits(const Vec3& a_world, const Vec3& b_world, int body) const;
  /// Exact collision between the surfaces of two bodies, plus containment for closed meshes.
  /// `with_depth` = false skips the penetration depth (the costly part when they collide).
  CollisionResult collide(int body_a, int body_b, bool with_depth = true) const;
  /// The same with body_a at T_world_a instead of its stored pose: several threads can test one shared
  /// scene at their own poses.
  CollisionResult collide(int body_a, const Transform& T_world_a, int body_b, bool with_depth = true) const;
  /// True if p_world lies inside the closed mesh of body (ray parity).
  bool contains(int body, const Vec3& p_world) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eigengrasp
