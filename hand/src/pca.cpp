#include <Eigen/Dense>
#include <yaml-cpp/yaml.h>

#include <fstream>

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

void saveEigengraspYaml(const EigengraspSubspace& s, const std::vector<std::string>& joints, const std::filesystem::path& path,
                        const Eigen::VectorXd& variance_explained, const std::string& comment) {
  if (static_cast<int>(joints.size()) != s.postureSize())
    throw Error(ErrorCode::InvalidArgument, path.string(), "one joint name per posture value expected");
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap << YAML::Key << "origin" << YAML::Value << YAML::BeginMap;
  for (std::size_t c = 0; c < joints.size(); ++c) out << YAML::Key << joints[c] << YAML::Value << s.origin()[static_cast<Eigen::Index>(c)];
  out << YAML::EndMap << YAML::Key << "components" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < s.dimension(); ++i) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.names()[i];
    out << YAML::Key << "eigenvalue" << YAML::Value << s.eigenvalues()[i];
    if (variance_explained.size() == s.dimension())
      out << YAML::Key << "variance_explained" << YAML::Value << variance_explained[i];
    out << YAML::Key << "range" << YAML::Value << YAML::Flow << std::vector<double>{s.amplitudeMin()[i], s.amplitudeMax()[i]};
    out << YAML::Key << "values" << YAML::Value << YAML::BeginMap;
    for (std::size_t c = 0; c < joints.size(); ++c) out << YAML::Key << joints[c] << YAML::Value << s.basis()(i, static_cast<Eigen::Index>(c));
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream file(path);
  if (!file) throw Error(ErrorCode::FileNotFound, path.string(), "cannot write");
  if (!comment.empty()) file << "# " << comment << "\n";
  file << out.c_str() << "\n";
  if (!file) throw Error(ErrorCode::FileNotFound, path.string(), "write failed");
}

}  // namespace eigengrasp
