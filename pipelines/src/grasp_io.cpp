// Grasps and trajectories in and out (docs/FORMATS.md).
#include "eigengrasp/pipelines/grasp_io.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"
#include "support.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace io {
json squeezeJson(const HandModel& hand, const SqueezePlan& s) {
  if (s.posture.size() != hand.postureSize() || s.pre_grasp.size() != hand.postureSize() ||
      s.torques.size() != hand.postureSize())
    return nullptr;
  json sq;
  sq["recipe"] = toString(s.recipe);
  sq["force_plan"] = toString(s.status);
  sq["pre_grasp"] = json::object();
  sq["posture"] = json::object();
  sq["torques"] = json::object();
  for (int i = 0; i < hand.postureSize(); ++i) {
    sq["pre_grasp"][hand.postureJoints()[i]] = s.pre_grasp[i];
    sq["posture"][hand.postureJoints()[i]] = s.posture[i];
    sq["torques"][hand.postureJoints()[i]] = s.torques[i];
  }
  sq["forces_n"] = json::array();
  for (const Vec3& f : s.forces) sq["forces_n"].push_back(vec(f));
  sq["grip_n"] = s.grip;
  sq["margin_n"] = s.margin;
  sq["clamped"] = s.clamped;
  return sq;
}

json graspJson(const HandModel& hand, const GraspSearchSpace& space, const PlannedGrasp& g) {
  const Eigen::Quaterniond q(g.T_object_palm.linear());
  json j;
  j["T_object_palm"] = {{"translation", vec(Vec3(g.T_object_palm.translation()))},
                        {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
  j["amplitudes"] = vec(g.amplitudes);
  j["posture"] = json::object();
  j["pre_grasp"] = json::object();
  for (int i = 0; i < hand.postureSize(); ++i) {
    j["posture"][hand.postureJoints()[i]] = g.posture[i];
    j["pre_grasp"][hand.postureJoints()[i]] = g.pre_grasp[i];
  }
  j["epsilon"] = g.quality.epsilon;
  j["volume"] = g.quality.volume;
  j["energy"] = g.energy;
  j["time_found_s"] = g.time_found;
  j["time_evaluated_s"] = g.time_evaluated;
  j["chain"] = g.chain;
  writeIntent(j, space, g);
  j["contacts"] = json::array();
  for (const auto& c : g.contacts) {
    json cj = {
        {"link", hand.tree().links()[c.link].name}, {"point", vec(c.point)}, {"normal", vec(c.normal)}, {"mu", c.mu}};
    if (c.torsion > 0.0) cj["torsion"] = c.torsion;  // a soft contact's γ, m
    j["contacts"].push_back(cj);
  }
  if (json sq = squeezeJson(hand, g.squeeze); !sq.is_null()) j["squeeze"] = std::move(sq);
  return j;
}
}  // namespace io

std::string graspsJson(const HandModel& hand, const GraspSearchSpace& space, const PlanResult& result,
                       const GraspsHeader& header) {
  json out;
  out["format"] = "eigengrasp.grasps/1";
  out["frame"] = "object (metres, radians)";
  out["hand"] = header.hand.empty() ? hand.name() : header.hand;
  out["object"] = header.object;
  out["status"] = toString(result.status);
  out["reason"] = result.reason;
  out["steps"] = result.steps;
  out["seconds"] = result.seconds;
  out["answering"] = result.answering;
  out["candidates"] = {{"tried", result.candidates},
                       {"started_in_collision", result.candidates_colliding},
                       {"not_closed", result.candidates_open},
                       {"self_colliding", result.candidates_self_colliding},
                       {"weak", result.candidates_weak}};
  out["targets"] = json::array();
  for (const auto& t : header.targets)
    out["targets"].push_back({{"variable", t.variable}, {"value", t.value}, {"confidence", t.confidence}});
  out["grasps"] = json::array();
  for (const auto& g : result.grasps) out["grasps"].push_back(io::graspJson(hand, space, g));
  return out.dump(2) + "\n";
}

void saveGrasps(const fs::path& path, const HandModel& hand, const GraspSearchSpace& space, const PlanResult& result,
                const GraspsHeader& header) {
  io::writeFile(path, graspsJson(hand, space, result, header));
}

namespace io {
nlohmann::json readJson(const fs::path& path, const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw Error(ErrorCode::FileNotFound, path.string(), std::string("no such ") + what + " file");
  std::ifstream f(path);
  try {
    return nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::ParseError, path.string(), std::string("malformed JSON: ") + e.what());
  }
}

// The keys `plan --out` writes; any other is a typo or another format, and an error.
void requireKnownJsonKeys(const nlohmann::json& j, const std::string& file, const std::string& path,
                          std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : j.items())
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw Error(ErrorCode::ParseError, file,
                  internal::keyPath(path, key) + ": unknown key (allowed here: " + list + ")");
    }
}

double finiteJson(const nlohmann::json& v, const std::string& file, const std::string& key) {
  if (!v.is_number()) throw Error(ErrorCode::ParseError, file, key + ": expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Error(ErrorCode::ParseError, file, key + ": not finite");
  return d;
}
}  // namespace io
using io::finiteJson;
using io::readJson;
using io::requireKnownJsonKeys;

std::string plannedGraspsHand(const fs::path& path) {
  const nlohmann::json j = readJson(path);
  return j.contains("hand") && j["hand"].is_string() ? j["hand"].get<std::string>() : "";
}

PlannedGrasps loadPlannedGrasps(const fs::path& path, const HandModel& hand) {
  const std::string file = path.string();
  const nlohmann::json j = readJson(path);
  if (!j.is_object() || !j.contains("grasps") || !j["grasps"].is_array())
    throw Error(ErrorCode::ParseError, file, "no \"grasps\" list (the output of eigengrasp plan --out)");
  requireKnownJsonKeys(j, file, "",
                       {"format", "frame", "hand", "object", "status", "reason", "steps", "seconds", "answering",
                        "candidates", "targets", "grasps"});
  if (j.contains("format") && j["format"] != "eigengrasp.grasps/1")
    throw Error(ErrorCode::ParseError, file, "format: expected \"eigengrasp.grasps/1\"");
  for (const char* key : {"hand", "object"})
    if (j.contains(key) && !j[key].is_string())
      throw Error(ErrorCode::ParseError, file, std::string(key) + ": expected a string");
  PlannedGrasps g;
  g.hand = j.value("hand", "");
  g.object = j.value("object", "");
  if (!g.hand.empty() && g.hand != hand.name())
    throw Error(ErrorCode::InvalidArgument, file,
                "the grasps are for hand '" + g.hand + "', not '" + hand.name() + "'");
  try {
    for (std::size_t k = 0; k < j["grasps"].size(); ++k) {
      const auto& e = j["grasps"][k];
      const std::string key = "grasps[" + std::to_string(k) + "]";
      if (!e.is_object()) throw Error(ErrorCode::ParseError, file, key + ": expected an object");
      requireKnownJsonKeys(
          e, file, key,
          {"T_object_palm", "amplitudes", "pre_grasp", "posture", "epsilon", "volume", "energy", "time_found_s",
           "time_evaluated_s", "chain", "variables", "target_distance", "intent_distance", "contacts", "squeeze"});
      const auto& p = e.at("T_object_palm");
      if (!p.is_object())
        throw Error(ErrorCode::ParseError, file, key + ".T_object_palm: expected {translation, quaternion_wxyz}");
      requireKnownJsonKeys(p, file, key + ".T_object_palm", {"translation", "quaternion_wxyz"});
      const auto& tj = p.at("translation");
      const auto& qj = p.at("quaternion_wxyz");
      if (!tj.is_array() || tj.size() != 3 || !qj.is_array() || qj.size() != 4)
        throw Error(ErrorCode::ParseError, file, key + ".T_object_palm: translation [3] and quaternion_wxyz [4]");
      std::vector<double> t, q;
      for (std::size_t i = 0; i < 3; ++i) t.push_back(finiteJson(tj[i], file, key + ".T_object_palm.translation"));
      for (std::size_t i = 0; i < 4; ++i) q.push_back(finiteJson(qj[i], file, key + ".T_object_palm.quaternion_wxyz"));
      internal::requireUnitQuaternion(q, file, key + ".T_object_palm.quaternion_wxyz");
      const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
      g.T_object_palm.push_back(makeTransform(Vec3(t[0], t[1], t[2]), quat.normalized().toRotationMatrix()));
      auto postureIn = [&](const nlohmann::json& from, const std::string& key, const char* name) {
        Eigen::VectorXd v(hand.postureSize());
        if (!from.contains(name)) throw Error(ErrorCode::ParseError, file, key + "." + name + ": missing");
        const auto& m = from.at(name);
        if (!m.is_object()) throw Error(ErrorCode::ParseError, file, key + "." + name + ": expected {joint: value}");
        for (const auto& [joint, value] : m.items())
          if (std::find(hand.postureJoints().begin(), hand.postureJoints().end(), joint) == hand.postureJoints().end())
            throw Error(ErrorCode::ParseError, file,
                        key + "." + name + "." + joint + ": not a posture joint of hand '" + hand.name() + "'");
        for (int i = 0; i < hand.postureSize(); ++i) {
          const std::string& joint = hand.postureJoints()[static_cast<std::size_t>(i)];
          if (!m.contains(joint))
            throw Error(ErrorCode::ParseError, file, key + "." + name + ": no value for joint '" + joint + "'");
          v[i] = finiteJson(m.at(joint), file, key + "." + name + "." + joint);
        }
        return v;
      };
      auto posture = [&](const char* name) { return postureIn(e, key, name); };
      g.pre_grasp.push_back(posture("pre_grasp"));
      g.grasp.push_back(posture("posture"));
      // The grasp's physics (written by plan --out since the squeeze was planned): its closing start and squeeze.
      Eigen::VectorXd close_from, squeeze;
      if (e.contains("squeeze")) {
        const auto& sq = e["squeeze"];
        const std::string sk = key + ".squeeze";
        if (!sq.is_object()) throw Error(ErrorCode::ParseError, file, sk + ": expected {pre_grasp, posture, ...}");
        requireKnownJsonKeys(
            sq, file, sk,
            {"recipe", "force_plan", "pre_grasp", "posture", "torques", "forces_n", "grip_n", "margin_n", "clamped"});
        close_from = postureIn(sq, sk, "pre_grasp");
        squeeze = postureIn(sq, sk, "posture");
      }
      g.closing_start.push_back(close_from);
      g.squeeze.push_back(squeeze);
      g.epsilon.push_back(e.contains("epsilon") ? finiteJson(e["epsilon"], file, key + ".epsilon") : 0.0);
      std::vector<GraspContact> contacts;
      if (e.contains("contacts")) {
        const auto& cs = e["contacts"];
        if (!cs.is_array()) throw Error(ErrorCode::ParseError, file, key + ".contacts: expected a list");
        for (std::size_t ci = 0; ci < cs.size(); ++ci) {
          const std::string ck = key + ".contacts[" + std::to_string(ci) + "]";
          const auto& c = cs[ci];
          if (!c.is_object()) throw Error(ErrorCode::ParseError, file, ck + ": expected {link, point, normal, mu}");
          requireKnownJsonKeys(c, file, ck, {"link", "point", "normal", "mu", "torsion", "distance"});
          if (!c.contains("link") || !c["link"].is_string())
            throw Error(ErrorCode::ParseError, file, ck + ".link: expected a link name");
          GraspContact gc;
          gc.link = hand.tree().linkIndex(c["link"].get<std::string>());
          if (gc.link < 0)
            throw Error(
                ErrorCode::ParseError, file,
                ck + ".link: '" + c["link"].get<std::string>() + "' is not a link of hand '" + hand.name() + "'");
          auto v3 = [&](const char* name) {
            const auto& a = c.at(name);
            if (!a.is_array() || a.size() != 3)
              throw Error(ErrorCode::ParseError, file, ck + "." + name + ": expected [x, y, z]");
            return Vec3(finiteJson(a[0], file, ck + "." + name), finiteJson(a[1], file, ck + "." + name),
                        finiteJson(a[2], file, ck + "." + name));
          };
          gc.point = v3("point");
          gc.normal = v3("normal");
          if (std::abs(gc.normal.norm() - 1.0) > 0.01)
            throw Error(ErrorCode::ParseError, file, ck + ".normal: not of unit length");
          if (c.contains("mu")) gc.mu = finiteJson(c["mu"], file, ck + ".mu");
          if (c.contains("torsion")) gc.torsion = finiteJson(c["torsion"], file, ck + ".torsion");
          if (gc.mu < 0.0 || gc.torsion < 0.0)
            throw Error(ErrorCode::ParseError, file, ck + ": mu and torsion must be ≥ 0");
          contacts.push_back(gc);
        }
      }
      g.contacts.push_back(std::move(contacts));
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::ParseError, file, std::string("a grasp is malformed: ") + e.what());
  }
  return g;
}

namespace {
ojson xyz(const Vec3& v) {
  return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}};
}
std::vector<double> values(const Eigen::VectorXd& q) {
  return {q.data(), q.data() + q.size()};
}
}  // namespace

std::string moveItGraspsJson(const HandModel& hand, const std::vector<PlannedGrasp>& grasps, const std::string& object,
                             const MoveItGraspOptions& o) {
  if (!(o.approach_min >= 0 && o.approach_desired >= o.approach_min && o.retreat_min >= 0 &&
        o.retreat_desired >= o.retreat_min) ||
      !(o.retreat_direction.norm() > 0) || !o.retreat_direction.allFinite() ||
      !(o.stage_duration > 0 && o.stage_duration <= 60))
    throw Error(
        ErrorCode::InvalidArgument, "moveit grasps",
        "distances must be ≥ 0 with desired ≥ min, the retreat direction non-zero and the stage duration in (0, 60] s");
  const int n = hand.postureSize();
  ojson out;
  out["format"] = "eigengrasp.moveit_grasps/2";
  out["comment"] =
      "moveit_msgs/Grasp fields; poses are the palm's (the hand's frame) in frame_id; metres, radians, seconds, N·m "
      "(N)";
  out["grasps"] = ojson::array();
  for (std::size_t k = 0; k < grasps.size(); ++k) {
    const PlannedGrasp& pg = grasps[k];
    const SqueezePlan& sq = pg.squeeze;
    const bool squeezes = sq.posture.size() == n;
    if (pg.pre_grasp.size() != n || pg.posture.size() != n || (sq.posture.size() != 0 && !squeezes) ||
        (squeezes && sq.torques.size() != n))
      throw Error(ErrorCode::InvalidArgument, "moveit grasps",
                  "grasp " + std::to_string(k) + "'s postures do not fit hand " + hand.name());
    const Transform T = o.T_frame_object * pg.T_object_palm;
    const Eigen::Quaterniond q(T.linear());
    // The approach in the frame: the hand's approach axis (z of T_palm_approach) at this grasp.
    const Vec3 approach = (T.linear() * hand.T_palm_approach().linear().col(2)).normalized();
    ojson g;
    g["id"] = object + "_" + std::to_string(k);
    g["pre_grasp_posture"] = {
        {"joint_names", hand.postureJoints()},
        {"points", ojson::array({{{"positions", values(pg.pre_grasp)}, {"time_from_start", 0.0}}})}};
    // The closing to touch, then the squeeze with its efforts (what a gripper controller commands last).
    ojson points = ojson::array({{{"positions", values(pg.posture)}, {"time_from_start", o.stage_duration}}});
    if (squeezes)
      points.push_back({{"positions", values(sq.posture)},
                        {"effort", values(sq.torques)},
                        {"time_from_start", 2.0 * o.stage_duration}});
    g["grasp_posture"] = {{"joint_names", hand.postureJoints()}, {"points", std::move(points)}};
    g["grasp_pose"] = {{"header", {{"frame_id", o.frame_id}}},
                       {"pose",
                        {{"position", xyz(T.translation())},
                         {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}}}};
    g["grasp_quality"] = pg.quality.epsilon;
    g["pre_grasp_approach"] = {{"direction", {{"header", {{"frame_id", o.frame_id}}}, {"vector", xyz(approach)}}},
                               {"desired_distance", o.approach_desired},
                               {"min_distance", o.approach_min}};
    g["post_grasp_retreat"] = {
        {"direction", {{"header", {{"frame_id", o.frame_id}}}, {"vector", xyz(o.retreat_direction.normalized())}}},
        {"desired_distance", o.retreat_desired},
        {"min_distance", o.retreat_min}};
    g["post_place_retreat"] = g["post_grasp_retreat"];
    double largest = 0.0;  // the squeeze's largest planned contact force
    for (const Vec3& f : sq.forces) largest = std::max(largest, f.norm());
    g["max_contact_force"] =
        o.max_contact_force > 0 ? o.max_contact_force : (largest > 0 ? o.force_allowance * largest : 0.0);
    g["allowed_touch_objects"] = {object};
    out["grasps"].push_back(std::move(g));
  }
  return out.dump(2) + "\n";
}

void saveMoveItGrasps(const fs::path& path, const std::string& json_text) {
  io::writeFile(path, json_text);
}

namespace {
ojson groupJson(const JointTrajectory& t) {
  ojson g;
  g["joint_names"] = t.joint_names;
  g["points"] = ojson::array();
  auto v = [](const Eigen::VectorXd& x) { return std::vector<double>(x.data(), x.data() + x.size()); };
  for (const auto& p : t.points)
    g["points"].push_back({{"positions", v(p.positions)},
                           {"velocities", v(p.velocities)},
                           {"accelerations", v(p.accelerations)},
                           {"time_from_start", p.time_from_start}});
  return g;
}
}  // namespace

namespace io {
ojson trajectoryValue(const ArmModel& arm, const ReachResult& r) {
  ojson t;
  t["format"] = "eigengrasp.trajectory/2";
  t["frame"] = "arm base (metres, radians, seconds)";
  t["arm_name"] = arm.name();
  t["hand_name"] = arm.hand().name();
  t["status"] = toString(r.status);
  t["duration_s"] = r.timed.duration;
  t["limits"] = {
      {"velocity",
       std::vector<double>(arm.velocityLimits().data(), arm.velocityLimits().data() + arm.velocityLimits().size())},
      {"acceleration", std::vector<double>(arm.accelerationLimits().data(),
                                           arm.accelerationLimits().data() + arm.accelerationLimits().size())}};
  t["max_deviation"] = r.timed.max_deviation;
  t["arm"] = groupJson(r.timed.arm);
  t["hand"] = groupJson(r.timed.hand);
  t["segments"] = ojson::array();
  for (const PathSegment s : r.timed.segments) t["segments"].push_back(toString(s));
  t["waypoints"] = ojson::array();
  for (const auto& p : r.trajectory)
    t["waypoints"].push_back({{"t", p.t},
                              {"segment", toString(p.segment)},
                              {"q", std::vector<double>(p.q.data(), p.q.data() + p.q.size())}});
  return t;
}
}  // namespace io

std::string trajectoryJson(const ArmModel& arm, const ReachResult& r) {
  return io::trajectoryValue(arm, r).dump(2) + "\n";
}

void saveTrajectory(const fs::path& path, const ArmModel& arm, const ReachResult& reach) {
  io::writeFile(path, trajectoryJson(arm, reach));
}

TimedTrajectory loadTrajectory(const fs::path& path) {
  const std::string file = path.string();
  const json j = readJson(path, "trajectory");
  auto group = [&](const char* name) {
    JointTrajectory g;
    if (!j.contains(name) || !j[name].is_object())
      throw Error(ErrorCode::ParseError, file, std::string(name) + ": missing (a JointTrajectory group)");
    const json& o = j[name];
    if (!o.contains("joint_names") || !o["joint_names"].is_array() || !o.contains("points") || !o["points"].is_array())
      throw Error(ErrorCode::ParseError, file, std::string(name) + ": needs joint_names and points");
    for (const auto& n : o["joint_names"]) {
      if (!n.is_string())
        throw Error(ErrorCode::ParseError, file, std::string(name) + ".joint_names: expected strings");
      g.joint_names.push_back(n.get<std::string>());
    }
    const std::size_t n = g.joint_names.size();
    double last = -1.0;
    for (std::size_t k = 0; k < o["points"].size(); ++k) {
      const json& p = o["points"][k];
      const std::string key = std::string(name) + ".points[" + std::to_string(k) + "]";
      if (!p.is_object()) throw Error(ErrorCode::ParseError, file, key + ": expected an object");
      auto vecOf = [&](const char* field) {
        if (!p.contains(field) || !p[field].is_array() || p[field].size() != n)
          throw Error(ErrorCode::ParseError, file, key + "." + field + ": expected " + std::to_string(n) + " numbers");
        Eigen::VectorXd v(static_cast<Eigen::Index>(n));
        for (std::size_t i = 0; i < n; ++i)
          v[static_cast<Eigen::Index>(i)] = finiteJson(p[field][i], file, key + "." + field);
        return v;
      };
      TrajectoryPoint tp{vecOf("positions"), vecOf("velocities"), vecOf("accelerations"), 0.0};
      if (!p.contains("time_from_start")) throw Error(ErrorCode::ParseError, file, key + ".time_from_start: missing");
      tp.time_from_start = finiteJson(p["time_from_start"], file, key + ".time_from_start");
      if (!(tp.time_from_start > last) && k > 0)
        throw Error(ErrorCode::ParseError, file, key + ".time_from_start: not after the point before");
      last = tp.time_from_start;
      g.points.push_back(std::move(tp));
    }
    return g;
  };
  try {
    if (j.value("format", "") != "eigengrasp.trajectory/2")
      throw Error(ErrorCode::ParseError, file, "format: expected \"eigengrasp.trajectory/2\"");
    TimedTrajectory t;
    t.arm = group("arm");
    t.hand = group("hand");
    if (t.arm.points.size() != t.hand.points.size())
      throw Error(ErrorCode::ParseError, file, "the arm and hand groups have different numbers of points");
    for (std::size_t k = 0; k < t.arm.points.size(); ++k)
      if (t.arm.points[k].time_from_start != t.hand.points[k].time_from_start)
        throw Error(ErrorCode::ParseError, file, "the groups' times differ");
    t.duration = t.arm.points.empty() ? 0.0 : t.arm.points.back().time_from_start;
    return t;
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::ParseError, file, std::string("malformed trajectory: ") + e.what());
  }
}

}  // namespace eigengrasp
