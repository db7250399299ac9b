// eigengrasp experiment monkey|human: parses, calls runExperiment (eigengrasp/pipelines/experiment.hpp),
// writes the report and says what it found.
#include <cmath>
#include <cstdio>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/pipelines/experiment.hpp"

namespace eigengrasp::cli {

int experimentCommand(const ExperimentArgs& args) {
  ExperimentOptions o;
  o.kind = args.kind;
  o.op = args.op;
  o.trials = args.trials;
  o.confidence = args.confidence;
  o.budget = args.budget.empty() ? 0.0 : parseBudget(args.budget);
  o.seed = args.seed;
  o.threads = args.threads;
  o.max_steps = args.max_steps;
  Progress progress{0};
  o.progress = [&](int done, int total, const std::string& what) {
    progress.total = total;
    progress.done = done - 1;
    progress.tick(what);
  };
  const ExperimentResult r = runExperiment(o);
  writeExperimentReport(r, args.out);
  std::printf("experiment %s (%s): %zu trials, %d answered the input within %.3g s (%d with any form closure); mean time to answer %.1f ms\n",
              args.kind.c_str(), args.op.c_str(), r.trials.size(), r.total_answers, r.options.budget, r.total_closure, 1e3 * r.mean_time);
  for (const auto& s : r.stats)
    std::printf("  sigma %-5s  answering %3d/%3d  any %3d  |da1|/range %.3f ± %.3f  orientation/pi %.3f ± %.3f  mean %.1f ms\n",
                s.sigma < 0 ? "none" : std::to_string(s.sigma).substr(0, 4).c_str(), s.answers, s.n, s.closure, s.a_mean, s.a_sd, s.o_mean, s.o_sd,
                1e3 * s.t_mean);
  std::printf("wrote %s (trials.csv, plots, renders)\n", (std::filesystem::path(args.out) / "index.html").c_str());
  return 0;
}

}  // namespace eigengrasp::cli
