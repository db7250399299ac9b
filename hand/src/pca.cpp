#include <Eigen/Dense>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/hand/eigengrasp_subspace.hpp"

namespace eigengrasp {

PcaFit fitPca(const Eigen::MatrixXd& X, int k) {
  const auto n = X.rows(), d = X.cols();
  if (n < 2) throw Error(ErrorCode::InvalidArgument, "pca", "need at least 2 postures, got " + std::to_string(n));
  if (k < 1 || k > d) throw Error(ErrorCode::InvalidArgument, "pca", "components must be in [1, " + std::to_string(d) + "], got " + std::to_string(k));
  if (!X.allFinite()) throw Error(ErrorCode::InvalidArgument, "pca", "the postures contain NaN or infinite values");
  const Eigen::VectorXd mean = X.colwise().mean();
  const Eigen::MatrixXd centred = X.rowwise() - mean.transpose();
  // Principal directions are the right singular vectors of the centred data.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  Eigen::VectorXd variance = Eigen::VectorXd::Zero(d);
  for (Eigen::Index i = 0; i < s.size(); ++i) variance[i] = s[i] * s[i] / static_cast<double>(n - 1);
  const double total = variance.sum();
  if (!(total > 0.0)) throw Error(ErrorCode::InvalidArgument, "pca", "all postures are identical");
  if (k > s.size() || !(variance[k - 1] > 1e-12 * total))
    throw Error(ErrorCode::InvalidArgument, "pca", "the data span fewer than " + std::to_string(k) + " directions");
  Eigen::MatrixXd E = svd.matrixV().leftCols(k).transpose();  // k×d
  for (int i = 0; i < k; ++i) {  // sign convention: largest component positive, so fits are reproducible
    Eigen::Index arg;
    E.row(i).cwiseAbs().maxCoeff(&arg);
    if (E(i, arg) < 0) E.row(i) *= -1.0;
  }
  const Eigen::MatrixXd amplitudes = centred * E.transpose();  // n×k
  PcaFit fit{EigengraspSubspace(E, mean, amplitudes.colwise().minCoeff().transpose(),
                                amplitudes.colwise().maxCoeff().transpose(), {}, variance.head(k)),
             variance, variance.head(k) / total};
  return fit;
}

}  // namespace eigengrasp
