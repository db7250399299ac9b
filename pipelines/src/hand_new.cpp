#include "eigengrasp/pipelines/hand_new.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/hand/hand_state.hpp"
#include "eigengrasp/pipelines/pictures.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

namespace eigengrasp {

bool NewHandReport::plans() const {
  return std::all_of(checks.begin(), checks.end(), [](const HandCheckResult& c) { return c.found; });
}

NewHandReport newHand(const std::filesystem::path& description, const std::filesystem::path& out_dir, const NewHandOptions& o) {
  NewHandReport r;
  r.draft = draftHand(description, out_dir, o.draft);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw Error(ErrorCode::InvalidArgument, out_dir.string(), "cannot create the folder: " + ec.message());
  r.yaml = out_dir / "hand.yaml";
  {
    std::ofstream out(r.yaml);
    out << r.draft.yaml;
    if (!out) throw Error(ErrorCode::InvalidArgument, r.yaml.string(), "cannot write the file");
  }
  const HandModel hand = HandModel::load(r.yaml);  // the draft must be a hand
  if (o.render) {
    HandState state(hand);
    r.picture = out_dir / "hand.png";
    renderGrasp(hand, state, nullptr, {}, r.picture, 320);
  }
  for (const std::string& name : o.check_objects) {
    HandCheckResult c;
    c.object = name;
    const auto mesh = std::make_shared<const Mesh>(loadMesh(resolveObjectFile(name)).mesh);
    PlannerOptions po;
    po.max_grasps = 1;
    po.seed = 1;
    const GraspPlanner planner(hand, mesh, po);
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult p = planner.plan({}, TerminationCondition::stepLimit(o.check_steps) || TerminationCondition::solutions(1));
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    c.found = p.status == PlanStatus::Found && !p.grasps.empty();
    if (c.found) c.seconds = p.grasps[0].time_found, c.epsilon = p.grasps[0].quality.epsilon;
    c.steps = p.steps;
    c.reason = p.reason;
    r.checks.push_back(c);
  }
  return r;
}

}  // namespace eigengrasp
