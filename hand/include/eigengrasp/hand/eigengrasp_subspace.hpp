#pragma once
/// \file eigengrasp_subspace.hpp
/// A low-dimensional posture subspace: p = p_m + Σ aᵢ eᵢ (paper eq. 2).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace eigengrasp {

class EigengraspSubspace {
public:
  EigengraspSubspace() = default;
  /// \param basis b×d, one eigengrasp per row (rows need not be unit; see normalized())
  /// \param origin p_m, size d (rad / m)
  /// \param amplitude_min, amplitude_max size b
  /// Throws InvalidArgument on size mismatches, non-finite values, min > max or a rank-deficient basis.
  EigengraspSubspace(Eigen::MatrixXd basis, Eigen::VectorXd origin, Eigen::VectorXd amplitude_min,
                     Eigen::VectorXd amplitude_max, std::vector<std::string> names = {},
                     Eigen::VectorXd eigenvalues = {});

  int dimension() const { return static_cast<int>(basis_.rows()); }     ///< b
  int postureSize() const { return static_cast<int>(basis_.cols()); }   ///< d
  const Eigen::MatrixXd& basis() const { return basis_; }
  const Eigen::VectorXd& origin() const { return origin_; }
  const Eigen::VectorXd& amplitudeMin() const { return amin_; }
  const Eigen::VectorXd& amplitudeMax() const { return amax_; }
  const std::vector<std::string>& names() const { return names_; }
  const Eigen::VectorXd& eigenvalues() const { return eigenvalues_; }

  /// p = p_m + Eᵀa (eq. 2), not clamped; the hand clamps to its joint limits.
  Eigen::VectorXd posture(const Eigen::VectorXd& amplitudes) const;
  /// Least-squares amplitudes: argmin_a |p_m + Eᵀa − p|.
  Eigen::VectorXd project(const Eigen::VectorXd& posture) const;
  /// The same subspace with unit-length eigengrasps, as GraspIt! loads them. The amplitude limits stay
  /// as stated: they are limits on the unit vectors' amplitudes (GraspIt!'s planner searches ±4 on unit
  /// vectors), so a stated ±4 is ±4 rad along each unit direction, whatever the vector's written length.
  /// The postures the subspace spans are the same; the span of each amplitude is |eᵢ| times smaller.
  EigengraspSubspace normalized() const;

private:
  Eigen::MatrixXd basis_;
  Eigen::VectorXd origin_, amin_, amax_, eigenvalues_;
  std::vector<std::string> names_;
  Eigen::MatrixXd pseudo_inverse_;  ///< (E Eᵀ)⁻¹ E, d → b
};

/// What a PCA fit found.
struct PcaFit {
  EigengraspSubspace subspace;
  Eigen::VectorXd variance;            ///< variance along every principal direction, descending (size d)
  Eigen::VectorXd variance_explained;  ///< fraction of the total for each kept component (size k)
};

/// Fits k eigengrasps to recorded postures (rows, n×d) by PCA: origin = mean, basis = top-k principal
/// directions, amplitude limits = the range the data spans along each. Throws InvalidArgument if
/// n < 2, k ∉ [1, d] or the data are not finite.
PcaFit fitPca(const Eigen::MatrixXd& postures, int k);

/// Writes a subspace as the `eigengrasps:` block of a hand.yaml (docs/FORMATS.md), joints by name;
/// `variance_explained` (optional, size b) is written beside each component. Throws Error on I/O failure.
void saveEigengraspYaml(const EigengraspSubspace& subspace, const std::vector<std::string>& joints,
                        const std::filesystem::path& path, const Eigen::VectorXd& variance_explained = {},
                        const std::string& comment = {});

}  // namespace eigengrasp
