#pragma once
/// \file mesh.hpp
/// A triangle mesh with the derived quantities grasp planning needs (volume, centre of mass, max radius).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "eigengrasp/core/transform.hpp"

namespace eigengrasp {

/// Axis-aligned bounds.
struct Bounds {
  Vec3 min{Vec3::Constant(0.0)};
  Vec3 max{Vec3::Constant(0.0)};
  Vec3 size() const { return max - min; }
  Vec3 center() const { return 0.5 * (min + max); }
};

/// An indexed triangle mesh in metres. Faces are counter-clockwise seen from outside.
class Mesh {
public:
  Mesh() = default;
  /// Builds a mesh and computes its normals. Throws InvalidArgument on bad indices or non-finite vertices.
  Mesh(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> faces);

  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<std::array<int, 3>>& faces() const { return faces_; }
  /// Unit face normals (size = faces()).
  const std::vector<Vec3>& faceNormals() const { return face_normals_; }
  /// Area-weighted unit vertex normals (size = vertices()).
  const std::vector<Vec3>& vertexNormals() const { return vertex_normals_; }

  std::size_t numVertices() const { return vertices_.size(); }
  std::size_t numFaces() const { return faces_.size(); }
  bool empty() const { return faces_.empty(); }

  Bounds bounds() const;
  double area() const;
  /// Signed volume by the divergence theorem (m³); meaningful when closed().
  double volume() const;
  /// Centre of mass of the solid of uniform density (divergence theorem); for an open or
  /// zero-volume mesh, the area-weighted surface centroid. Computed once, with the mesh.
  const Vec3& centerOfMass() const { return center_of_mass_; }
  /// Largest distance from the centre of mass to a vertex: GraspIt!'s torque scale.
  double maxRadius() const { return max_radius_; }
  /// True if watertight and consistently oriented: each directed edge a→b is matched by as many b→a.
  bool closed() const { return closed_; }

  /// The mesh with every vertex mapped by T.
  Mesh transformed(const Transform& T) const;
  /// Appends another mesh (for building compound shapes).
  void append(const Mesh& other);

private:
  void computeDerived();  // normals, closed, centre of mass, max radius
  bool computeClosed() const;
  Vec3 computeCenterOfMass() const;
  std::vector<Vec3> vertices_;
  std::vector<std::array<int, 3>> faces_;
  std::vector<Vec3> face_normals_;
  std::vector<Vec3> vertex_normals_;
  bool closed_ = false;
  Vec3 center_of_mass_{Vec3::Zero()};
  double max_radius_ = 0.0;
};

}  // namespace eigengrasp
