#pragma once
/// \file primitives.hpp
/// Tessellated primitive shapes (URDF and MJCF geometry), centred at the origin, metres.
#include "eigengrasp/core/mesh.hpp"

namespace eigengrasp {

Mesh makeBox(const Vec3& size);                                    ///< full extents along x, y, z
Mesh makeSphere(double radius, int rings = 12, int segments = 24);
/// Axis along z; `rings` > 1 splits the side along its length, so no edge is much longer than the chord.
Mesh makeCylinder(double radius, double length, int segments = 24, int rings = 1);
/// Axis along z, base (radius) at −height/2, apex at +height/2; `rings` splits the side along its length.
Mesh makeCone(double radius, double height, int segments = 24, int rings = 4);
Mesh makeCapsule(double radius, double length, int segments = 24, int rings = 6);  ///< axis z; length of the cylinder part
Mesh makeEllipsoid(const Vec3& radii, int rings = 12, int segments = 24);

}  // namespace eigengrasp
