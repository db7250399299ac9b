#pragma once
/// \file convex_hull.hpp
/// Convex hulls (qhull) as meshes: of a cloud's points (perception's unknown objects), of a piece of a
/// convex decomposition, of a link's collision shape (the simulation's hulls).
#include <vector>

#include "eigengrasp/core/mesh.hpp"

namespace eigengrasp {

/// The convex hull of points, triangulated, faces outward. Throws InvalidArgument for fewer than 4
/// points or points that are flat or degenerate.
Mesh convexHull(const std::vector<Vec3>& points);
/// The hull of at most `max_vertices` of the points' hull vertices, chosen by farthest-point sampling
/// (it lies inside the full hull; the cost of a physics engine's convex collisions grows with the count).
Mesh convexHullLimited(const std::vector<Vec3>& points, int max_vertices);

}  // namespace eigengrasp
