#pragma once
/// \file experiment.hpp
/// The paper's two experiments (section IV) with operators the planner did not make
/// (operator_model.hpp): `monkey` (Fig. 3: the planned grasps against the input over σ) and `human` (64
/// targets). A trial succeeds as the paper counts it: a form-closure grasp that answers the input within
/// the budget, "answers" being GraspIt!'s on-line acceptance (distanceOutsideApproach ≤ 1).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/core/termination.hpp"
#include "eigengrasp/pipelines/operator_model.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

namespace eigengrasp {

struct ExperimentOptions {
  std::string kind = "monkey";   ///< monkey | human
  std::string op = "glove";      ///< the operator's noise: glove or cortical (noiseModel)
  int trials = 5;                ///< monkey: generated inputs per object (each planned at every σ), [1, 1000]
  double confidence = 0.5;       ///< human: σ of every target
  double budget = 0.0;           ///< s per trial; 0: 2 s (monkey), 10 s (human)
  std::uint64_t seed = 1;
  int threads = 2;
  long max_steps = 0;            ///< per trial, besides the budget (0: none): the same trials on any thread count
  /// After each trial: done, total, what.
  std::function<void(int, int, const std::string&)> progress;
};

struct ExperimentObject {
  std::string name;
  std::shared_ptr<const Mesh> mesh;
  std::string description;
};
struct ExperimentTrial {
  std::string object;
  int input = 0;
  double sigma = -1.0;    ///< −1: no target
  std::uint64_t seed = 0;
  bool closure = false;   ///< a form-closure grasp within the budget
  bool answers = false;   ///< … that answers the input (distanceOutsideApproach ≤ 1)
  double time = 0.0;      ///< to the first answering grasp (budget if none)
  double a1_input = 0, a1_searched = 0, a1_planned = 0, a1_distance = 0, orientation = 0, position = 0, outside = 0, epsilon = 0;
};
/// Per σ: success both ways; distances (mean ± sd) over the trials with a form-closure grasp.
struct ExperimentStat {
  double sigma = -1.0;
  int n = 0, closure = 0, answers = 0, answers_within1 = 0;
  double a_mean = 0, a_sd = 0, s_mean = 0, s_sd = 0, o_mean = 0, o_sd = 0, t_mean = 0, t_sd = 0;
};
/// An input and the grasp planned for it, for the report's pictures.
struct ExperimentExample {
  std::string object;
  std::shared_ptr<const Mesh> mesh;
  OperatorInput input;
  PlannedGrasp planned;
  double sigma = -1.0;
};
struct ExperimentResult {
  ExperimentOptions options;      ///< as run (budget filled in)
  std::shared_ptr<const HandModel> hand;
  const NoiseModel* noise = nullptr;
  std::vector<ExperimentObject> objects;
  std::vector<double> sigmas;
  std::vector<ExperimentTrial> trials;
  std::vector<ExperimentStat> stats;
  std::vector<ExperimentExample> examples;
  int total_closure = 0, total_answers = 0;
  double mean_time = 0.0;         ///< s to the answering grasp, over the trials that answered (NaN: none)
  StopReason stopped = StopReason::None;
};

/// Runs the experiment. Throws InvalidArgument for an unknown kind or operator, or options out of range.
/// `stop` is asked before each trial and passed to its planner.
ExperimentResult runExperiment(const ExperimentOptions& options, const TerminationCondition& stop = TerminationCondition::never());
/// trials.csv, the plots (gnuplot; fig3.png for the monkey), the renders and index.html in `out`.
void writeExperimentReport(const ExperimentResult& result, const std::filesystem::path& out);

}  // namespace eigengrasp
