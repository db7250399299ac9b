// eigengrasp eval: parses, calls runEval / mergeTrials (eigengrasp/pipelines/eval.hpp), says what it did.
#include <cstdio>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/pipelines/eval.hpp"

namespace eigengrasp::cli {
namespace fs = std::filesystem;

int evalCommand(const EvalArgs& a) {
  const fs::path out = a.out;
  if (a.merge) {
    std::vector<fs::path> dirs(a.inputs.begin(), a.inputs.end());
    const EvalDataset d = a.dataset.empty() ? EvalDataset{} : loadEvalDataset(a.dataset);  // bad input before any work
    const std::size_t n = mergeTrials(dirs, out);
    writeEvalReport(out, readTrials(out / "trials.csv"), a.dataset.empty() ? nullptr : &d);
    std::printf("merged %zu trials into %s; report %s\n", n, (out / "trials.csv").c_str(),
                (out / "index.html").c_str());
    return 0;
  }
  int shard = 0, shards = 1;
  if (!a.shard.empty()) {
    const auto slash = a.shard.find('/');
    if (slash == std::string::npos) throw Error(ErrorCode::InvalidArgument, "--shard", "'" + a.shard + "' is not i/n");
    shard = static_cast<int>(parseNumber(a.shard.substr(0, slash), "--shard"));
    shards = static_cast<int>(parseNumber(a.shard.substr(slash + 1), "--shard"));
    if (shards < 1 || shard < 0 || shard >= shards)
      throw Error(ErrorCode::InvalidArgument, "--shard", "'" + a.shard + "': need 0 ≤ i < n");
  }
  EvalDataset d = loadEvalDataset(a.dataset);
  if (!a.simulate.empty()) {
    d.simulate = parseSimProtocol(a.simulate);
    if (!d.simulate)
      throw Error(ErrorCode::InvalidArgument, "--simulate", "'" + a.simulate + "' is not force or tabletop");
  }
  if (a.validate_in_simulation) {
    d.validate_in_simulation = true;
    if (!d.simulate) d.simulate = SimProtocol::Force;
  }
  if (!a.plan_for.empty()) {
    const std::optional<PlanFor> f = parsePlanFor(a.plan_for);
    if (!f) throw Error(ErrorCode::InvalidArgument, "--plan-for", "'" + a.plan_for + "' is not physics or geometry");
    d.plan_for = *f;
  }
  if (!a.plan_on.empty()) {
    const std::optional<PlanOn> on = parsePlanOn(a.plan_on);
    if (!on) throw Error(ErrorCode::InvalidArgument, "--plan-on", "'" + a.plan_on + "' is not mesh or hulls");
    d.plan.plan_on = *on;
  }
  if (a.closure_friction >= 0.0) d.plan.closure_friction = a.closure_friction;
  if (a.min_epsilon >= 0.0) d.plan.min_epsilon = a.min_epsilon;
  if (a.min_margin >= 0.0) d.plan.min_margin = a.min_margin;
  EvalOptions o;
  o.out = out;
  o.shard = shard, o.shards = shards;
  o.workers = a.workers;
  o.report = !a.no_report;
  const int total = static_cast<int>(evalTrials(d, shard, shards).size());
  Progress progress{0};
  o.progress = [&](int done, int n, const std::string& what) {
    progress.total = n;
    progress.done = done - 1;
    progress.tick(what);
  };
  std::fprintf(stderr, "eval: %d trials in this shard (%d/%d), %d workers\n", total, shard, shards, a.workers);
  const EvalSummary s = runEval(d, o);
  if (s.already_done > 0) std::fprintf(stderr, "eval: %d already done (resumed)\n", s.already_done);
  if (s.ran > 0)
    std::printf("eval: %d trials in %.1f s (%.1f trials/s)\n", s.ran, s.seconds,
                static_cast<double>(s.ran) / s.seconds);
  if (o.report) std::printf("wrote %s (trials.csv, plots, renders)\n", (out / "index.html").c_str());
  return 0;
}

}  // namespace eigengrasp::cli
