#include "eigengrasp/hand/posture_csv.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

namespace {
std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
}  // namespace

PostureTable readPostureCsv(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::FileNotFound, where, "no such posture CSV");
  std::string line;
  PostureTable table;
  std::vector<std::vector<double>> rows;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const auto cells = splitCsv(line);
    if (table.joints.empty()) {
      table.joints = cells;
      for (std::size_t c = 0; c < table.joints.size(); ++c) {
        if (table.joints[c].empty()) throw Error(ErrorCode::ParseError, where, "line " + std::to_string(line_no) + ": empty joint name in the header");
        for (std::size_t k = 0; k < c; ++k)
          if (table.joints[k] == table.joints[c]) throw Error(ErrorCode::ParseError, where, "line " + std::to_string(line_no) + ": joint '" + table.joints[c] + "' appears twice in the header");
      }
      continue;
    }
    if (cells.size() != table.joints.size())
      throw Error(ErrorCode::ParseError, where, "line " + std::to_string(line_no) + ": " + std::to_string(cells.size()) +
                                                    " values, header has " + std::to_string(table.joints.size()));
    std::vector<double> row;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(cells[c], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != cells[c].size() || cells[c].empty())
        throw Error(ErrorCode::ParseError, where, "line " + std::to_string(line_no) + ", column '" + table.joints[c] + "': '" + cells[c] + "' is not a number");
      if (!std::isfinite(v))
        throw Error(ErrorCode::InvalidArgument, where, "line " + std::to_string(line_no) + ", column '" + table.joints[c] + "': value is not finite");
      row.push_back(v);
    }
    rows.push_back(std::move(row));
  }
  if (table.joints.empty()) throw Error(ErrorCode::ParseError, where, "empty file (expected a header of joint names)");
  table.values.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(table.joints.size()));
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c) table.values(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
  return table;
}

void writePostureCsv(const PostureTable& table, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw Error(ErrorCode::FileNotFound, path.string(), "cannot write");
  for (std::size_t c = 0; c < table.joints.size(); ++c) out << (c ? "," : "") << table.joints[c];
  out << "\n";
  out.precision(10);
  for (Eigen::Index r = 0; r < table.values.rows(); ++r) {
    for (Eigen::Index c = 0; c < table.values.cols(); ++c) out << (c ? "," : "") << table.values(r, c);
    out << "\n";
  }
}

}  // namespace eigengrasp
