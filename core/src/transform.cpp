#include "eigengrasp/core/transform.hpp"

#include <algorithm>

namespace eigengrasp {

Mat3 rotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

Transform makeTransform(const Vec3& translation, double qw, double qx, double qy, double qz) {
  Eigen::Quaterniond q(qw, qx, qy, qz);
  q.normalize();
  return makeTransform(translation, q.toRotationMatrix());
}

Transform makeTransform(const Vec3& translation, const Mat3& rotation) {
  Transform T = Transform::Identity();
  T.linear() = rotation;
  T.translation() = translation;
  return T;
}

Transform frameFromZAxis(const Vec3& origin, const Vec3& z_axis) {
  const Vec3 z = z_axis.normalized();
  // Mirrors GraspIt!'s approach frame: x = (1,0,0) unless nearly parallel to z, then (0,1,0).
  Vec3 x = std::abs(z.x()) > 0.9 ? Vec3::UnitY() : Vec3::UnitX();
  x = (x - x.dot(z) * z).normalized();
  const Vec3 y = z.cross(x);
  Mat3 R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return makeTransform(origin, R);
}

double orthonormalityError(const Mat3& R) {
  const double e1 = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  return std::max(e1, std::abs(R.determinant() - 1.0));
}

}  // namespace eigengrasp
