// eigengrasp run: parses, calls runScene (eigengrasp/pipelines/run.hpp), writes its outputs.
#include <cstdio>

#include "commands.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/pipelines/run.hpp"

namespace eigengrasp::cli {

// Exit codes: 0 a grasp and its reach; 1 no grasp possible (nothing in view, no grasp found, none
// reachable); 2 bad input.
int runCommand(const RunArgs& args) {
  RunScene scene;
  RunOptions options;
  if (args.seed >= 0) options.seed = static_cast<std::uint64_t>(args.seed);
  const RunResult result = runScene(args.scene, scene, options);
  const int code = result.ok() ? 0 : result.outcome == RunOutcome::BadInput ? 2 : 1;
  if (!result.ok()) {
    for (const auto& s : result.stages)
      if (s.status == StageStatus::BadInput || s.status == StageStatus::Failed || s.status == StageStatus::Stopped)
        std::fprintf(stderr, "eigengrasp run: %s: %s\n", toString(s.stage), s.reason.c_str());
  }
  for (const auto& p : saveRunOutputs(result, scene, args.out, args.no_render ? 0 : args.size)) std::printf("wrote %s\n", p.c_str());
  if (result.ok()) {
    const PlannedGrasp& g = *result.chosenGrasp();
    std::printf("run: %s, grasp %d (ε %.3f) reached; localize %.1f ms, plan %.1f ms, reach %.1f ms\n", result.target.c_str(), result.chosen, g.quality.epsilon,
                1e3 * result.stage(RunStage::Localize).seconds, 1e3 * result.stage(RunStage::Plan).seconds, 1e3 * result.stage(RunStage::Reach).seconds);
  }
  return code;
}

}  // namespace eigengrasp::cli
