#pragma once
/// \file convex_decomposition.hpp
/// An approximate convex decomposition of a triangle mesh, for physics engines that collide convex
/// shapes (MuJoCo hulls every mesh). Debian ships no decomposer, so this is the project's own: the
/// surface is sampled densely; a piece whose hull strays farther than `tolerance` from the mesh is cut
/// by the axis-aligned plane (three axes × three quantiles of its points) that leaves the least hull
/// volume, worst piece first, up to `max_pieces`; each piece is qhull's hull of its points.
///
/// The deviation is measured, not assumed: points sampled on every hull's surface that lie outside the
/// mesh (the hulls' excess, e.g. a lid over a mug's opening) are measured to the mesh's surface.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <memory>
#include <vector>

#include "eigengrasp/core/convex_hull.hpp"
#include "eigengrasp/core/mesh.hpp"

namespace eigengrasp {

struct DecompositionOptions {
  double tolerance = 0.008;    ///< m: a piece whose hull strays farther from the mesh than this is cut
  int max_hull_vertices = 64;  ///< per piece (convexHullLimited)
  int max_pieces = 32;
  double sample_spacing = 0.002;  ///< m between surface samples (the pieces' points)
  double min_piece_extent = 0.006;  ///< m: a piece smaller than this in every direction is not cut again
  std::uint64_t seed = 1;
};

/// How far the decomposition's surface lies from the mesh's (m), over points sampled on the hulls'
/// surfaces that lie outside the mesh. The samples of the mesh's own surface are inside the union of
/// the hulls by construction (each belongs to a piece), so the union covers the mesh up to the spacing.
struct DecompositionDeviation {
  double max = 0.0;
  double p95 = 0.0;
  double mean = 0.0;
  double single_hull_max = 0.0;  ///< the same maximum for one hull of the whole mesh (what a convex stand-in costs)
  int samples = 0;
};

struct ConvexDecomposition {
  std::vector<Mesh> pieces;  ///< closed convex meshes, outward faces, the input's frame
  DecompositionDeviation deviation;
  double hull_volume = 0.0;  ///< Σ pieces' volumes, m³ (they may overlap along the cuts)
  bool convex = false;       ///< one hull was within tolerance
};

/// Decomposes a closed (or nearly closed) mesh. Throws InvalidArgument for an empty or flat mesh.
ConvexDecomposition decomposeConvex(const Mesh& mesh, const DecompositionOptions& options = {});

/// The same, through a cache: `cache_dir/<hash of the mesh and options>.decomp` is read when present
/// (a cache that fails to read is recomputed and rewritten), written otherwise. An empty cache_dir
/// uses defaultDecompositionCache().
ConvexDecomposition decomposeConvexCached(const Mesh& mesh, const DecompositionOptions& options = {},
                                          const std::filesystem::path& cache_dir = {});
/// The pieces as one closed mesh (overlapping where the pieces overlap, so its volume counts the
/// overlaps twice): the object as the simulation sees it. Grasps planned on it touch what the
/// simulation will touch: a finger 1 mm from the mesh can be 4 mm inside a hull that bridges a
/// concavity (PlanOn::Hulls, docs/SIMULATION.md).
Mesh simulatedShape(const ConvexDecomposition& decomposition);

/// What the planner plans on: the object's mesh, or its convex decomposition (simulatedShape).
enum class PlanOn { Mesh, Hulls };
const char* toString(PlanOn on);
std::optional<PlanOn> parsePlanOn(const std::string& text);  ///< "mesh" or "hulls"; nullopt otherwise

/// $EIGENGRASP_CACHE, else $XDG_CACHE_HOME/eigengrasp, else ~/.cache/eigengrasp; its `decompositions`.
std::filesystem::path defaultDecompositionCache();

}  // namespace eigengrasp
