#include "eigengrasp/pipelines/hand_new.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/hand/hand_state.hpp"
#include "eigengrasp/pipelines/pictures.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

namespace eigengrasp {

std::string newHandJson(const NewHandReport& r) {
  using nlohmann::ordered_json;
  auto v3 = [](const Vec3& v) { return std::vector<double>{v.x(), v.y(), v.z()}; };
  ordered_json j;
  j["format"] = "eigengrasp.hand_new/1";
  j["hand"] = r.draft.name;
  j["yaml"] = r.yaml.string();
  j["picture"] = r.picture.string();
  j["palm"] = r.draft.palm;
  j["approach"] = {{"origin", v3(r.draft.approach_origin)}, {"direction", v3(r.draft.approach)}};
  j["posture_joints"] = r.draft.posture_joints;
  j["flexion"] = r.draft.flexion;
  j["spread"] = r.draft.spread;
  j["fingers"] = ordered_json::array();
  for (const DraftFinger& f : r.draft.fingers)
    j["fingers"].push_back(
        {{"distal", f.distal}, {"middle", f.middle}, {"joints", f.joints}, {"opposing", f.opposing}});
  j["virtual_contacts"] = r.draft.contacts;
  j["parallel_jaw"] = r.draft.parallel_jaw;
  j["notes"] = r.draft.notes;
  j["checks"] = ordered_json::array();
  for (const HandCheckResult& c : r.checks)
    j["checks"].push_back({{"object", c.object},
                           {"found", c.found},
                           {"seconds", c.seconds},
                           {"epsilon", c.epsilon},
                           {"steps", c.steps},
                           {"reason", c.reason}});
  j["plans"] = r.plans();
  return j.dump(2) + "\n";
}

bool NewHandReport::plans() const {
  return std::all_of(checks.begin(), checks.end(), [](const HandCheckResult& c) { return c.found; });
}

NewHandReport newHand(const std::filesystem::path& description, const std::filesystem::path& out_dir,
                      const NewHandOptions& o) {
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
    const PlanResult p =
        planner.plan({}, TerminationCondition::stepLimit(o.check_steps) || TerminationCondition::solutions(1));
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
