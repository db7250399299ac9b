#pragma once
/// \file posture_csv.hpp
/// Recorded postures: a CSV whose header names the joints and whose rows are joint values (rad / m).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace eigengrasp {

struct PostureTable {
  std::vector<std::string> joints;
  Eigen::MatrixXd values;  ///< rows × joints
};

/// Reads a posture CSV. Throws Error naming the file, row and column of any problem.
PostureTable readPostureCsv(const std::filesystem::path& path);
void writePostureCsv(const PostureTable& table, const std::filesystem::path& path);

}  // namespace eigengrasp
