#pragma once
/// \file eval_dataset.hpp
/// The evaluation dataset (docs/FORMATS.md): every value read and checked before a trial runs.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "eigengrasp/reach/reach_planner.hpp"

namespace eigengrasp::cli {

struct EvalDataset {
  std::vector<std::pair<std::string, std::filesystem::path>> objects;  // name, mesh file
  std::vector<std::string> hands;
  std::vector<double> sigmas;  // < 0: no target
  double budget = 1.0;
  long max_steps = 0;  // per trial (0: none): with one chain a trial, the same result on any machine
  int seeds = 10;
  std::vector<double> report_budgets{0.01, 0.03, 0.1, 0.3, 1.0};
  // Optional reach: each object stands on a table in front of the arm; a trial's grasp must pass the
  // approach test while planning (PlannerOptions::accept) and is then reached (planReach).
  bool reach = false;
  std::string arm = "panda";
  Vec3 place{0.5, 0.0, 0.0};   // where the object's lowest point stands, on the table top (z = place.z), arm base frame
  double yaw = 0.0;            // its turn about the vertical, rad
  ReachOptions reach_options;
};

/// Reads and checks a dataset. Throws Error naming the file and the key: an unknown key (with the keys
/// allowed there), a scalar where a list belongs, an empty list, a value outside its range, an object or
/// hand that does not resolve.
EvalDataset loadEvalDataset(const std::filesystem::path& path);

}  // namespace eigengrasp::cli
