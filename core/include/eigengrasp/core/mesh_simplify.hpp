#pragma once
/// \file mesh_simplify.hpp
/// Fewer triangles for the same shape, for collision checking: meshoptimizer's quadric edge collapse
/// (Garland & Heckbert), which keeps a subset of the original vertices.
#include "eigengrasp/core/mesh.hpp"

namespace eigengrasp {

struct SimplifyResult {
  Mesh mesh;
  double error = 0.0;  ///< meshoptimizer's own estimate of the deviation, m (its quadric error, not a bound)
};

/// Collapses edges while the estimated deviation stays under `tolerance` (m), down to `min_faces` at the
/// fewest. The vertices kept are original ones. Throws InvalidArgument for an empty mesh or a tolerance
/// that is negative or not finite; a tolerance of 0 returns the mesh as it is.
SimplifyResult simplifyMesh(const Mesh& mesh, double tolerance, std::size_t min_faces = 200);

}  // namespace eigengrasp
