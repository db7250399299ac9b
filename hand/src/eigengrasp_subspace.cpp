#include "eigengrasp/hand/eigengrasp_subspace.hpp"

#include <Eigen/Dense>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

EigengraspSubspace::EigengraspSubspace(Eigen::MatrixXd basis, Eigen::VectorXd origin, Eigen::VectorXd amplitude_min,
                                       Eigen::VectorXd amplitude_max, std::vector<std::string> names,
                                       Eigen::VectorXd eigenvalues)
    : basis_(std::move(basis)),
      origin_(std::move(origin)),
      amin_(std::move(amplitude_min)),
      amax_(std::move(amplitude_max)),
      eigenvalues_(std::move(eigenvalues)),
      names_(std::move(names)) {
  const auto b = basis_.rows(), d = basis_.cols();
  const std::string where = "eigengrasps";
  if (b == 0 || d == 0) throw Error(ErrorCode::InvalidArgument, where, "the basis is empty");
  if (b > d) throw Error(ErrorCode::InvalidArgument, where, "more eigengrasps (" + std::to_string(b) + ") than joints (" + std::to_string(d) + ")");
  if (origin_.size() != d)
    throw Error(ErrorCode::InvalidArgument, where, "origin has " + std::to_string(origin_.size()) + " values, basis has " + std::to_string(d) + " joints");
  if (amin_.size() != b || amax_.size() != b)
    throw Error(ErrorCode::InvalidArgument, where, "expected " + std::to_string(b) + " amplitude limits");
  if (!basis_.allFinite() || !origin_.allFinite() || !amin_.allFinite() || !amax_.allFinite())
    throw Error(ErrorCode::InvalidArgument, where, "a basis, origin or limit value is not finite");
  for (Eigen::Index i = 0; i < b; ++i)
    if (amin_[i] > amax_[i]) throw Error(ErrorCode::InvalidArgument, where, "eigengrasp " + std::to_string(i + 1) + " has min > max");
  if (names_.empty())
    for (Eigen::Index i = 0; i < b; ++i) names_.push_back("EG" + std::to_string(i + 1));
  if (static_cast<Eigen::Index>(names_.size()) != b) throw Error(ErrorCode::InvalidArgument, where, "one name per eigengrasp expected");
  if (eigenvalues_.size() == 0) eigenvalues_ = Eigen::VectorXd::Ones(b);
  const Eigen::MatrixXd gram = basis_ * basis_.transpose();
  Eigen::LDLT<Eigen::MatrixXd> ldlt(gram);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(basis_);
  const double smax = svd.singularValues()(0), smin = svd.singularValues()(b - 1);
  if (!(smin > 1e-9 * smax)) throw Error(ErrorCode::InvalidArgument, where, "the eigengrasps are linearly dependent");
  pseudo_inverse_ = ldlt.solve(basis_);
}

Eigen::VectorXd EigengraspSubspace::posture(const Eigen::VectorXd& a) const {
  if (a.size() != dimension())
    throw Error(ErrorCode::InvalidArgument, "eigengrasps", "expected " + std::to_string(dimension()) + " amplitudes, got " + std::to_string(a.size()));
  return origin_ + basis_.transpose() * a;
}

Eigen::VectorXd EigengraspSubspace::project(const Eigen::VectorXd& p) const {
  if (p.size() != postureSize())
    throw Error(ErrorCode::InvalidArgument, "eigengrasps", "expected a posture of " + std::to_string(postureSize()) + " joints, got " + std::to_string(p.size()));
  return pseudo_inverse_ * (p - origin_);
}

EigengraspSubspace EigengraspSubspace::normalized() const {
  Eigen::MatrixXd E = basis_;
  for (Eigen::Index i = 0; i < E.rows(); ++i) E.row(i) /= E.row(i).norm();
  return EigengraspSubspace(E, origin_, amin_, amax_, names_, eigenvalues_);  // limits on the unit vectors
}

}  // namespace eigengrasp
