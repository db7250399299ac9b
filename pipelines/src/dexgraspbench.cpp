// DexGraspBench's grasp layout in and out (docs/FORMATS.md, "DexGraspBench grasps").
#include "eigengrasp/pipelines/dexgraspbench.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"
#include "support.hpp"

namespace eigengrasp {
namespace {

using json = nlohmann::json;
constexpr const char* kQposKeys[3] = {"pregrasp_qpos", "grasp_qpos", "squeeze_qpos"};

Eigen::VectorXd numbers(const json& a, const std::string& file, const std::string& key) {
  if (!a.is_array()) throw Error(ErrorCode::ParseError, file, key + ": expected a list of numbers");
  if (a.size() > 100000)
    throw Error(ErrorCode::ParseError, file, key + ": " + std::to_string(a.size()) + " values (at most 100000)");
  Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = io::finiteJson(a[i], file, key + "[" + std::to_string(i) + "]");
  return v;
}

// x y z, w x y z: a pose whose quaternion must be of unit length.
Transform pose7(const Eigen::VectorXd& v, const std::string& file, const std::string& key) {
  internal::requireUnitQuaternion({v[3], v[4], v[5], v[6]}, file, key);
  return makeTransform(Vec3(v[0], v[1], v[2]),
                       Eigen::Quaterniond(v[3], v[4], v[5], v[6]).normalized().toRotationMatrix());
}

// The tree root in the palm's frame at rest, as the simulation places the hand (SimulationModel).
Transform restRootInPalm(const HandModel& hand) {
  return hand.T_palm_root(hand.treeConfiguration(hand.eigengrasps().origin()));
}

}  // namespace

DexGraspBenchGrasps parseDexGraspBench(const std::string& text, const std::string& file) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(ErrorCode::ParseError, file, std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object())
    throw Error(ErrorCode::ParseError, file,
                "expected an object with joint_names and the grasps (DexGraspBench's layout)");
  const bool listed = j.contains("grasps");
  if (listed)
    io::requireKnownJsonKeys(j, file, "", {"format", "hand", "object", "joint_names", "grasps"});
  else
    io::requireKnownJsonKeys(j, file, "",
                             {"format", "hand", "object", "joint_names", "pregrasp_qpos", "grasp_qpos", "squeeze_qpos",
                              "obj_scale", "obj_pose", "obj_path", "approach_qpos"});
  if (j.contains("format") && j["format"] != "dexgraspbench")
    throw Error(ErrorCode::ParseError, file, "format: expected \"dexgraspbench\"");
  DexGraspBenchGrasps out;
  if (!j.contains("joint_names") || !j["joint_names"].is_array())
    throw Error(ErrorCode::ParseError, file, "joint_names: expected a list of the hand's joint names");
  for (std::size_t i = 0; i < j["joint_names"].size(); ++i) {
    const auto& n = j["joint_names"][i];
    if (!n.is_string())
      throw Error(ErrorCode::ParseError, file, "joint_names[" + std::to_string(i) + "]: expected a string");
    if (std::find(out.joint_names.begin(), out.joint_names.end(), n.get<std::string>()) != out.joint_names.end())
      throw Error(ErrorCode::ParseError, file,
                  "joint_names[" + std::to_string(i) + "]: '" + n.get<std::string>() + "' is named twice");
    out.joint_names.push_back(n.get<std::string>());
  }
  const std::size_t width = 7 + out.joint_names.size();

  // One grasp's fields, from its own object (listed) or from row `row` of the batched top level.
  auto readGrasp = [&](const json& e, const std::string& key, std::optional<std::size_t> row) {
    DexGraspBenchGrasp g;
    auto field = [&](const char* name) -> const json& {
      if (!e.contains(name)) throw Error(ErrorCode::ParseError, file, internal::keyPath(key, name) + ": missing");
      return e[name];
    };
    auto rowOf = [&](const json& a, const std::string& k) -> std::pair<const json&, std::string> {
      if (row && a.is_array() && !a.empty() && a[0].is_array()) {
        if (*row >= a.size())
          throw Error(ErrorCode::ParseError, file,
                      k + ": " + std::to_string(a.size()) + " rows, fewer than the grasps");
        return {a[*row], k + "[" + std::to_string(*row) + "]"};
      }
      return {a, k};
    };
    Eigen::VectorXd* slots[3] = {&g.pregrasp_qpos, &g.grasp_qpos, &g.squeeze_qpos};
    for (int s = 0; s < 3; ++s) {
      const auto [a, k] = rowOf(field(kQposKeys[s]), internal::keyPath(key, kQposKeys[s]));
      *slots[s] = numbers(a, file, k);
      if (static_cast<std::size_t>(slots[s]->size()) != width)
        throw Error(ErrorCode::ParseError, file,
                    k + ": " + std::to_string(slots[s]->size()) + " values; 7 root values and " +
                        std::to_string(out.joint_names.size()) + " joints need " + std::to_string(width));
      pose7(*slots[s], file, k + " (its quaternion w x y z, values 3-6)");
    }
    {
      const json& sc = field("obj_scale");
      const std::string k = internal::keyPath(key, "obj_scale");
      double v = 0.0;
      if (sc.is_array()) {
        const std::size_t r = row.value_or(0);
        if (sc.empty() || (sc.size() != 1 && r >= sc.size()))
          throw Error(ErrorCode::ParseError, file, k + ": no scale for this grasp");
        v = io::finiteJson(sc[sc.size() == 1 ? 0 : r], file, k);
      } else {
        v = io::finiteJson(sc, file, k);
      }
      if (!(v > 0) || v > 100)
        throw Error(ErrorCode::InvalidArgument, file, k + ": " + std::to_string(v) + " is not a scale in (0, 100]");
      g.obj_scale = v;
    }
    if (e.contains("obj_pose")) {
      const auto [a, k] = rowOf(e["obj_pose"], internal::keyPath(key, "obj_pose"));
      const Eigen::VectorXd p = numbers(a, file, k);
      if (p.size() != 7) throw Error(ErrorCode::ParseError, file, k + ": expected 7 values (x y z, w x y z)");
      g.T_world_object = pose7(p, file, k);
    }
    return g;
  };

  if (listed) {
    const json& list = j["grasps"];
    if (!list.is_array()) throw Error(ErrorCode::ParseError, file, "grasps: expected a list");
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string key = "grasps[" + std::to_string(k) + "]";
      if (!list[k].is_object()) throw Error(ErrorCode::ParseError, file, key + ": expected an object");
      io::requireKnownJsonKeys(
          list[k], file, key,
          {"pregrasp_qpos", "grasp_qpos", "squeeze_qpos", "obj_scale", "obj_pose", "obj_path", "approach_qpos"});
      out.grasps.push_back(readGrasp(list[k], key, std::nullopt));
    }
  } else {
    if (!j.contains("grasp_qpos") || !j["grasp_qpos"].is_array())
      throw Error(ErrorCode::ParseError, file, "grasp_qpos: missing (or give a \"grasps\" list)");
    const bool batched = !j["grasp_qpos"].empty() && j["grasp_qpos"][0].is_array();
    const std::size_t n = batched ? j["grasp_qpos"].size() : 1;
    for (std::size_t r = 0; r < n; ++r)
      out.grasps.push_back(readGrasp(j, "", batched ? std::optional<std::size_t>(r) : std::nullopt));
  }
  return out;
}

DexGraspBenchGrasps loadDexGraspBench(const std::filesystem::path& path) {
  return parseDexGraspBench(io::readJson(path, "DexGraspBench grasps").dump(), path.string());
}

std::vector<SimGrasp> dexGraspBenchSimGrasps(const DexGraspBenchGrasps& in, const HandModel& hand,
                                             const std::string& file, double max_root_distance) {
  const KinematicTree& tree = hand.tree();
  // Each listed name's tree joint.
  std::vector<int> listed;
  for (std::size_t i = 0; i < in.joint_names.size(); ++i) {
    const int j = tree.jointIndex(in.joint_names[i]);
    if (j < 0 || tree.joints()[static_cast<std::size_t>(j)].type == JointType::Fixed)
      throw Error(ErrorCode::InvalidArgument, file,
                  "joint_names[" + std::to_string(i) + "]: '" + in.joint_names[i] +
                      "' is not a moving joint of hand '" + hand.name() + "'");
    listed.push_back(j);
  }
  // Each posture joint's source: its own column, else a listed mimic of it.
  const int n = hand.postureSize();
  std::vector<int> column(static_cast<std::size_t>(n), -1);
  for (int p = 0; p < n; ++p) {
    const int dof = hand.postureDofs()[static_cast<std::size_t>(p)];
    for (std::size_t i = 0; i < listed.size() && column[static_cast<std::size_t>(p)] < 0; ++i)
      if (listed[i] == tree.dofJoint(dof)) column[static_cast<std::size_t>(p)] = static_cast<int>(i);
    for (std::size_t i = 0; i < listed.size() && column[static_cast<std::size_t>(p)] < 0; ++i)
      if (tree.drive(listed[i]).dof == dof && std::abs(tree.drive(listed[i]).multiplier) > 1e-9)
        column[static_cast<std::size_t>(p)] = static_cast<int>(i);
    if (column[static_cast<std::size_t>(p)] < 0)
      throw Error(ErrorCode::InvalidArgument, file,
                  "joint_names: no value for " + hand.name() + "'s posture joint '" +
                      hand.postureJoints()[static_cast<std::size_t>(p)] + "'");
  }
  const Eigen::VectorXd rest_q = hand.treeConfiguration(hand.eigengrasps().origin());
  std::vector<bool> simulated(static_cast<std::size_t>(tree.numDofs()), false);
  for (int d : hand.postureDofs()) simulated[static_cast<std::size_t>(d)] = true;
  const Transform T_root_palm = restRootInPalm(hand).inverse(Eigen::Isometry);

  std::vector<SimGrasp> out;
  for (std::size_t k = 0; k < in.grasps.size(); ++k) {
    const DexGraspBenchGrasp& g = in.grasps[k];
    const std::string key = "grasps[" + std::to_string(k) + "]";
    SimGrasp s;
    const Eigen::VectorXd* qs[3] = {&g.pregrasp_qpos, &g.grasp_qpos, &g.squeeze_qpos};
    Eigen::VectorXd* postures[3] = {&s.pre_grasp, &s.grasp, &s.squeeze};
    for (int st = 0; st < 3; ++st) {
      const Eigen::VectorXd& q = *qs[st];
      const std::string qk = key + "." + kQposKeys[st];
      // The root: where the hand description's frame stands, in the object's frame.
      const Transform T_object_root =
          g.T_world_object.inverse(Eigen::Isometry) *
          makeTransform(Vec3(q[0], q[1], q[2]),
                        Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized().toRotationMatrix());
      if (T_object_root.translation().norm() > max_root_distance) {
        char b[160];
        std::snprintf(b, sizeof b, ": the hand's root stands %.2f m from the object (at most %.2f m)",
                      T_object_root.translation().norm(), max_root_distance);
        throw Error(ErrorCode::InvalidArgument, file, qk + b);
      }
      if (st == 1) s.T_object_palm = T_object_root * T_root_palm;
      Eigen::VectorXd posture(n);
      for (int p = 0; p < n; ++p) {
        const int c = column[static_cast<std::size_t>(p)];
        const JointDrive& dr = tree.drive(listed[static_cast<std::size_t>(c)]);
        posture[p] = (q[7 + c] - dr.offset) / dr.multiplier;
      }
      // A joint the simulation holds at rest must be at rest in the grasp.
      for (std::size_t i = 0; i < listed.size(); ++i) {
        const JointDrive& dr = tree.drive(listed[i]);
        if (dr.dof >= 0 && simulated[static_cast<std::size_t>(dr.dof)]) continue;
        const double rest = tree.jointValue(listed[i], rest_q);
        if (std::abs(q[static_cast<Eigen::Index>(7 + i)] - rest) > 1e-3) {
          char b[200];
          std::snprintf(
              b, sizeof b,
              ": joint '%s' is held at %.4g by %s's simulation (not a posture joint); the grasp sets it to %.4g",
              in.joint_names[i].c_str(), rest, hand.name().c_str(), q[static_cast<Eigen::Index>(7 + i)]);
          throw Error(ErrorCode::InvalidArgument, file, qk + b);
        }
      }
      *postures[st] = posture;
    }
    // The wrist is the grasp's: a pre-grasp or squeeze that moves it is not what the simulation replays.
    for (int st : {0, 2}) {
      const Eigen::VectorXd& q = *qs[st];
      const Eigen::VectorXd& m = g.grasp_qpos;
      const double dq = std::abs(Eigen::Quaterniond(q[3], q[4], q[5], q[6])
                                     .normalized()
                                     .angularDistance(Eigen::Quaterniond(m[3], m[4], m[5], m[6]).normalized()));
      if ((q.head<3>() - m.head<3>()).norm() > 1e-4 || dq > 1e-3)
        throw Error(ErrorCode::Unsupported, file,
                    key + "." + kQposKeys[st] +
                        ": its root differs from grasp_qpos's (a moving wrist is not replayed; the hand is welded at "
                        "the grasp's)");
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::string dexGraspBenchJson(const HandModel& hand, const std::vector<SimGrasp>& grasps, double obj_scale) {
  const KinematicTree& tree = hand.tree();
  nlohmann::ordered_json j;
  j["format"] = "dexgraspbench";
  j["hand"] = hand.name();
  std::vector<int> moving;
  j["joint_names"] = nlohmann::ordered_json::array();
  for (int k = 0; k < static_cast<int>(tree.joints().size()); ++k)
    if (tree.joints()[static_cast<std::size_t>(k)].type != JointType::Fixed) {
      moving.push_back(k);
      j["joint_names"].push_back(tree.joints()[static_cast<std::size_t>(k)].name);
    }
  const Transform T_palm_root = restRootInPalm(hand);
  j["grasps"] = nlohmann::ordered_json::array();
  for (std::size_t g = 0; g < grasps.size(); ++g) {
    const SimGrasp& s = grasps[g];
    const int n = hand.postureSize();
    if (s.grasp.size() != n || s.pre_grasp.size() != n || s.squeeze.size() != n)
      throw Error(ErrorCode::InvalidArgument, "DexGraspBench grasps",
                  "grasp " + std::to_string(g) + " lacks its pre-grasp, grasp or squeeze for " + hand.name());
    const Transform T = s.T_object_palm * T_palm_root;
    const Eigen::Quaterniond q(T.linear());
    auto qpos = [&](const Eigen::VectorXd& posture) {
      const Eigen::VectorXd tq = hand.treeConfiguration(posture);
      nlohmann::ordered_json a = {
          T.translation().x(), T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z()};
      for (int k : moving) a.push_back(tree.jointValue(k, tq));
      return a;
    };
    j["grasps"].push_back({{"pregrasp_qpos", qpos(s.pre_grasp)},
                           {"grasp_qpos", qpos(s.grasp)},
                           {"squeeze_qpos", qpos(s.squeeze)},
                           {"obj_scale", obj_scale},
                           {"obj_pose", {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0}}});
  }
  return j.dump(2) + "\n";
}

void saveDexGraspBench(const std::filesystem::path& path, const std::string& json_text) {
  io::writeFile(path, json_text);
}

}  // namespace eigengrasp
