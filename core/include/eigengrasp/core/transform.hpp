#pragma once
/// \file transform.hpp
/// Rigid transforms. Frames are named in variables: T_world_palm maps palm coordinates to world.
#include <Eigen/Geometry>

namespace eigengrasp {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
/// A rigid transform (rotation + translation), metres.
using Transform = Eigen::Isometry3d;

/// Rotation from roll-pitch-yaw (URDF convention: R = Rz(yaw)·Ry(pitch)·Rx(roll)), radians.
Mat3 rotationFromRpy(double roll, double pitch, double yaw);

/// A transform from a translation and a quaternion given as (w, x, y, z); the quaternion is normalised.
Transform makeTransform(const Vec3& translation, double qw, double qx, double qy, double qz);

/// A transform from a translation and a rotation matrix.
Transform makeTransform(const Vec3& translation, const Mat3& rotation);

/// A frame whose z axis is `z` (normalised) and origin `origin`; x is chosen perpendicular to z.
Transform frameFromZAxis(const Vec3& origin, const Vec3& z);

/// Largest deviation of R from a proper rotation: max(|RᵀR − I|, |det R − 1|).
double orthonormalityError(const Mat3& R);

}  // namespace eigengrasp
