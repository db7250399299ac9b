#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/hand/eigengrasp_subspace.hpp"
#include "eigengrasp/hand/posture_csv.hpp"
#include "test_support.hpp"

using namespace eigengrasp;

namespace {
EigengraspSubspace randomSubspace(std::mt19937& rng, int b, int d) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd E(b, d);
  Eigen::VectorXd o(d);
  for (int i = 0; i < b; ++i)
    for (int j = 0; j < d; ++j) E(i, j) = n(rng);
  for (int j = 0; j < d; ++j) o[j] = n(rng);
  return EigengraspSubspace(E, o, Eigen::VectorXd::Constant(b, -4), Eigen::VectorXd::Constant(b, 4));
}
}  // namespace

TEST(EigengraspSubspace, project_of_reconstruct_is_the_identity) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const EigengraspSubspace s = randomSubspace(rng, 1 + trial % 4, 6 + trial % 15);
    Eigen::VectorXd a(s.dimension());
    for (int i = 0; i < a.size(); ++i) a[i] = n(rng);
    EXPECT_LT((s.project(s.posture(a)) - a).norm(), 1e-10);
  }
}

TEST(EigengraspSubspace, projection_is_least_squares) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  const EigengraspSubspace s = randomSubspace(rng, 3, 10);
  Eigen::VectorXd p(10);
  for (int i = 0; i < 10; ++i) p[i] = n(rng);
  const Eigen::VectorXd a = s.project(p);
  const Eigen::VectorXd residual = s.posture(a) - p;
  // Optimality: the residual is orthogonal to every eigengrasp.
  EXPECT_LT((s.basis() * residual).norm(), 1e-10);
}

TEST(EigengraspSubspace, normalizing_keeps_the_subspace_and_the_stated_limits) {
  std::mt19937 rng(3);
  const EigengraspSubspace s = randomSubspace(rng, 2, 8);
  const EigengraspSubspace u = s.normalized();
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(u.basis().row(i).norm(), 1.0, 1e-12);
  const Eigen::Vector2d a(1.5, -0.5);
  const Eigen::VectorXd p = s.posture(a);
  EXPECT_LT((u.posture(u.project(p)) - p).norm(), 1e-10);
  // GraspIt!'s convention: the limits hold for the unit vectors (±4 stays ±4, not ±4·|e|).
  EXPECT_EQ(u.amplitudeMax()[0], s.amplitudeMax()[0]);
  EXPECT_EQ(u.amplitudeMin()[1], s.amplitudeMin()[1]);
}

TEST(EigengraspSubspace, rejects_bad_sizes_nan_and_dependent_rows) {
  const Eigen::MatrixXd E = Eigen::MatrixXd::Identity(2, 4);
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(2, -1), hi = Eigen::VectorXd::Constant(2, 1);
  EXPECT_THROW(EigengraspSubspace(E, Eigen::VectorXd::Zero(3), lo, hi), Error);
  EXPECT_THROW(EigengraspSubspace(E, Eigen::VectorXd::Zero(4), lo, Eigen::VectorXd::Constant(3, 1)), Error);
  EXPECT_THROW(EigengraspSubspace(E, Eigen::VectorXd::Zero(4), hi, lo), Error);
  Eigen::MatrixXd nan = E;
  nan(0, 0) = std::nan("");
  EXPECT_THROW(EigengraspSubspace(nan, Eigen::VectorXd::Zero(4), lo, hi), Error);
  Eigen::MatrixXd dependent = E;
  dependent.row(1) = 2.0 * dependent.row(0);
  EXPECT_THROW(EigengraspSubspace(dependent, Eigen::VectorXd::Zero(4), lo, hi), Error);
  const EigengraspSubspace ok(E, Eigen::VectorXd::Zero(4), lo, hi);
  EXPECT_THROW(ok.posture(Eigen::VectorXd::Zero(3)), Error);
  EXPECT_THROW(ok.project(Eigen::VectorXd::Zero(5)), Error);
}

TEST(Pca, recovers_a_known_basis_from_synthetic_postures) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  const int d = 20, samples = 500;
  // A known orthonormal 2-D subspace with variances 9 and 1, plus small isotropic noise.
  Eigen::MatrixXd Q = Eigen::MatrixXd::NullaryExpr(d, d, [&] { return n(rng); });
  Q = Eigen::HouseholderQR<Eigen::MatrixXd>(Q).householderQ();
  const Eigen::MatrixXd E_true = Q.leftCols(2).transpose();
  Eigen::VectorXd mean(d);
  for (int j = 0; j < d; ++j) mean[j] = 0.3 * n(rng);
  Eigen::MatrixXd X(samples, d);
  for (int i = 0; i < samples; ++i) {
    Eigen::VectorXd p = mean + 3.0 * n(rng) * E_true.row(0).transpose() + 1.0 * n(rng) * E_true.row(1).transpose();
    for (int j = 0; j < d; ++j) p[j] += 0.01 * n(rng);
    X.row(i) = p.transpose();
  }
  const PcaFit fit = fitPca(X, 2);
  // Each fitted direction matches a true one up to sign; the fitted plane is the true plane.
  EXPECT_GT(std::abs(fit.subspace.basis().row(0).dot(E_true.row(0))), 0.999);
  EXPECT_GT(std::abs(fit.subspace.basis().row(1).dot(E_true.row(1))), 0.999);
  EXPECT_GT(fit.variance_explained[0], fit.variance_explained[1]);
  EXPECT_NEAR(fit.variance_explained.sum(), 10.0 / (10.0 + d * 1e-4), 0.01);
  EXPECT_NEAR(fit.variance[0] / fit.variance[1], 9.0, 1.5);
  EXPECT_LT((fit.subspace.origin() - mean).norm(), 0.4);
  // Every recorded posture's amplitudes lie inside the fitted limits.
  for (int i = 0; i < samples; ++i) {
    const Eigen::VectorXd a = fit.subspace.project(X.row(i).transpose());
    EXPECT_TRUE((a.array() >= fit.subspace.amplitudeMin().array() - 1e-9).all());
    EXPECT_TRUE((a.array() <= fit.subspace.amplitudeMax().array() + 1e-9).all());
  }
}

TEST(Pca, rejects_bad_input) {
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 4);
  EXPECT_THROW(fitPca(one, 1), Error);
  Eigen::MatrixXd X = Eigen::MatrixXd::Random(10, 4);
  EXPECT_THROW(fitPca(X, 0), Error);
  EXPECT_THROW(fitPca(X, 5), Error);
  X(3, 2) = std::nan("");
  EXPECT_THROW(fitPca(X, 2), Error);
  EXPECT_THROW(fitPca(Eigen::MatrixXd::Ones(10, 4), 1), Error);  // no variance at all
}

TEST(PostureCsv, reads_and_reports_the_line_of_a_bad_value) {
  const auto dir = test::tempDir("csv");
  test::writeFile(dir / "ok.csv", "# comment\na,b,c\n0.1,0.2,0.3\n1,2,3\n");
  const PostureTable t = readPostureCsv(dir / "ok.csv");
  EXPECT_EQ(t.joints, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(t.values.rows(), 2);
  EXPECT_DOUBLE_EQ(t.values(1, 2), 3.0);
  test::writeFile(dir / "bad.csv", "a,b\n0.1,0.2\n0.3,oops\n");
  try {
    readPostureCsv(dir / "bad.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'b'"), std::string::npos) << e.what();
  }
  test::writeFile(dir / "short.csv", "a,b\n0.1\n");
  EXPECT_THROW(readPostureCsv(dir / "short.csv"), Error);
  test::writeFile(dir / "nan.csv", "a,b\n0.1,nan\n");
  EXPECT_THROW(readPostureCsv(dir / "nan.csv"), Error);
  EXPECT_THROW(readPostureCsv(dir / "missing.csv"), Error);
}
