#pragma once
/// \file symmetry.hpp
/// A model's rotational symmetries: the rotations that carry its surface onto itself, within a tolerance.
/// A view cannot tell apart poses that differ by one of them, so a pose of a symmetric object is a pose up
/// to its symmetry: every pose T·S, S in the group, is as true as T (docs/FORMATS.md, `symmetry`).
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/core/mesh.hpp"
#include "eigengrasp/perception/point_cloud.hpp"

namespace eigengrasp {

/// One symmetry axis, in the model's frame: turning the model by 2π/order about it (through `point`)
/// leaves its surface in place. order 0: every angle (a surface of revolution).
struct SymmetryAxis {
  Vec3 axis{Vec3::UnitZ()};   ///< unit
  Vec3 point{Vec3::Zero()};   ///< a point of the axis (fitted: near the surface's centroid), m
  int order = 0;              ///< 2, 3, 4, 6, or 0 for continuous
};

/// What kind of symmetry: none, finitely many turns, a surface of revolution (and maybe its flip), or a
/// sphere.
enum class SymmetryKind { None, Discrete, Continuous, Spherical };
const char* toString(SymmetryKind kind);

struct ModelSymmetry {
  std::vector<SymmetryAxis> axes;   ///< what was found; empty: no symmetry
  /// The finite rotations that map the surface onto itself (each about its axis's point), identity first: the group
  /// the discrete axes generate, or, about a continuous axis, the identity and a half turn that flips
  /// it. At most 24.
  std::vector<Mat3> rotations{Mat3::Identity()};
  bool spherical = false;           ///< two or more continuous axes: every rotation
  /// An axis about which the surface is nearly one of revolution, all but a feature (at most 15 % of the
  /// surface: a mug's handle): the turn about it is decided by that feature alone, so a fit of the rest
  /// says little about it. Only where no axis is continuous.
  std::optional<SymmetryAxis> near_axis;
  /// Not the model's own symmetry but a view's: the near axis taken as continuous (first in `axes`),
  /// because the view did not show the feature that breaks it; or the model's near-symmetries (its
  /// symmetries when a tenth of its surface may break them), because the view supports a turn by one
  /// about as well as the pose (localizeCloud).
  bool open_in_view = false;
  /// Not the model's but a view's too: the continuous axis's direction is known only within this, rad
  /// (localizeCloud: a nearly round model of revolution, an apple, whose axis the view supports tilted so
  /// far about as well as where it is); 0: as well as the pose's check resolves it. Set with open_in_view.
  double axis_open = 0.0;
  /// The continuous axis, when there is one (nullptr otherwise).
  const SymmetryAxis* continuousAxis() const;
  bool none() const { return axes.empty(); }
  SymmetryKind kind() const;
  /// "none", "spherical", "continuous about (x, y, z)", "continuous about (…) and a half turn", or
  /// "order n about (…)" joined by "; ".
  std::string describe() const;
};

struct SymmetryOptions {
  /// A rotation is a symmetry when the turned surface lies within mean_tolerance of the original on
  /// average, and no more than outlier_share of it farther than outlier_distance (a mug's handle breaks
  /// its symmetry with a few percent of the surface).
  double mean_tolerance = 0.002;   ///< m
  double outlier_distance = 0.005; ///< m
  double outlier_share = 0.02;
  int samples = 1500;              ///< surface points tested (spread evenly over the given ones)
};

/// The symmetries of a mesh (distances to its triangles, by Embree). The candidate axes are the
/// principal axes of the surface and the frame's x, y and z; orders 2, 3, 4, 6 and continuous are
/// tried on each. Throws InvalidArgument for an empty mesh or an option out of range.
ModelSymmetry detectSymmetry(const Mesh& mesh, const SymmetryOptions& options = {});
/// … of a point model (distances to its nearest points: sparse points need a looser tolerance).
ModelSymmetry detectSymmetry(const PointCloud& model, const SymmetryOptions& options = {});

/// The rotation between two orientations of a model up to its symmetry: the least angle from R_a to any
/// R_b·S (S in the group), rad. About a continuous axis only the axis's direction counts, less the
/// symmetry's axis_open; a sphere's error is 0.
double rotationErrorUpToSymmetry(const ModelSymmetry& symmetry, const Mat3& R_a, const Mat3& R_b);

}  // namespace eigengrasp
