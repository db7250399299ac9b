#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/hand/auto_grasp.hpp"
#include "eigengrasp/hand/hand_scene.hpp"
#include "eigengrasp/hand/posture_csv.hpp"
#include "eigengrasp/pipelines/hand_new.hpp"
#include "eigengrasp/planning/grasp_wrench_space.hpp"

namespace eigengrasp::cli {
using nlohmann::json;

namespace {


Eigen::VectorXd amplitudesOrOrigin(const HandModel& hand, const std::vector<double>& a) {
  const int b = hand.eigengrasps().dimension();
  if (a.empty()) return Eigen::VectorXd::Zero(b);
  if (static_cast<int>(a.size()) != b)
    throw Error(ErrorCode::InvalidArgument, "--amplitudes",
                "hand '" + hand.name() + "' has " + std::to_string(b) + " eigengrasps, got " + std::to_string(a.size()) + " amplitudes");
  Eigen::VectorXd out = Eigen::Map<const Eigen::VectorXd>(a.data(), b);
  for (int i = 0; i < b; ++i) {
    requireFinite(out[i], "--amplitudes", "amplitude " + std::to_string(i + 1));
    const double lo = hand.eigengrasps().amplitudeMin()[i], hi = hand.eigengrasps().amplitudeMax()[i];
    if (out[i] < lo || out[i] > hi)
      throw Error(ErrorCode::InvalidArgument, "--amplitudes",
                  "amplitude " + std::to_string(i + 1) + " = " + std::to_string(out[i]) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return out;
}

}  // namespace

int handInfo(const HandInfoArgs& args) {
  const HandModel hand = HandModel::load(resolveHandFile(args.hand));
  const KinematicTree& tree = hand.tree();
  json j;
  j["name"] = hand.name();
  j["source"] = hand.source().string();
  j["links"] = tree.links().size();
  j["palm_link"] = tree.links()[hand.palmLink()].name;
  j["dofs"] = json::array();
  for (int d = 0; d < tree.numDofs(); ++d) {
    const Joint& J = tree.joints()[tree.dofJoint(d)];
    j["dofs"].push_back({{"name", J.name}, {"type", toString(J.type)}, {"lower", J.lower}, {"upper", J.upper}});
  }
  j["mimic_joints"] = json::array();
  for (std::size_t i = 0; i < tree.joints().size(); ++i) {
    const Joint& J = tree.joints()[i];
    if (!J.mimic_joint.empty())
      j["mimic_joints"].push_back({{"name", J.name}, {"follows", J.mimic_joint}, {"multiplier", J.multiplier}, {"offset", J.offset}});
  }
  j["posture_joints"] = hand.postureJoints();
  const EigengraspSubspace& eg = hand.eigengrasps();
  j["eigengrasps"] = json::array();
  for (int i = 0; i < eg.dimension(); ++i)
    j["eigengrasps"].push_back({{"name", eg.names()[i]}, {"eigenvalue", eg.eigenvalues()[i]}, {"min", eg.amplitudeMin()[i]},
                                {"max", eg.amplitudeMax()[i]}, {"values", vec(Eigen::VectorXd(eg.basis().row(i).transpose()))}});
  j["origin"] = vec(eg.origin());
  j["closing"] = vec(hand.closingDirection());
  j["virtual_contacts"] = json::array();
  for (const auto& vc : hand.contacts())
    j["virtual_contacts"].push_back({{"link", tree.links()[vc.link].name}, {"position", vec(vc.position)}, {"normal", vec(vc.normal)}, {"mu", vc.mu}, {"torsion", vc.torsion}});
  j["parallel_jaws"] = json::array();
  for (const JawPair& jp : hand.jawPairs())
    j["parallel_jaws"].push_back({{"contacts", {jp.contact_a, jp.contact_b}}, {"dof", tree.dofName(jp.dof)}, {"axis", vec(jp.axis)}, {"opening", jp.opening}});
  if (args.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "hand " << hand.name() << "  (" << hand.source().string() << ")\n"
            << "  links: " << tree.links().size() << ", palm: " << j["palm_link"].get<std::string>() << "\n"
            << "  DOFs: " << tree.numDofs() << " independent, " << j["mimic_joints"].size() << " mimic\n";
  for (const auto& d : j["dofs"])
    std::cout << "    " << d["name"].get<std::string>() << " (" << d["type"].get<std::string>() << ") ["
              << d["lower"].get<double>() << ", " << d["upper"].get<double>() << "]\n";
  for (const auto& m : j["mimic_joints"])
    std::cout << "    " << m["name"].get<std::string>() << " = " << m["multiplier"].get<double>() << " * "
              << m["follows"].get<std::string>() << " + " << m["offset"].get<double>() << "\n";
  std::cout << "  eigengrasps: " << eg.dimension() << " over " << hand.postureSize() << " posture joints\n";
  for (const auto& e : j["eigengrasps"])
    std::cout << "    " << e["name"].get<std::string>() << ": eigenvalue " << e["eigenvalue"].get<double>() << ", amplitude ["
              << e["min"].get<double>() << ", " << e["max"].get<double>() << "]\n";
  std::cout << "  virtual contacts: " << hand.contacts().size() << "\n";
  for (const auto& jp : j["parallel_jaws"])
    std::cout << "  parallel jaw: contacts " << jp["contacts"].dump() << " on " << jp["dof"].get<std::string>() << ", open "
              << jp["opening"].get<double>() << " m\n";
  for (const auto& c : j["virtual_contacts"]) {
    std::cout << "    " << c["link"].get<std::string>() << "  p=" << c["position"].dump() << "  n=" << c["normal"].dump()
              << "  mu=" << c["mu"].get<double>();
    if (c["torsion"].get<double>() > 0.0) std::cout << "  soft, torsion=" << c["torsion"].get<double>() << " m";
    std::cout << "\n";
  }
  return 0;
}

int handRender(const HandRenderArgs& args) {
  const HandModel hand = HandModel::load(resolveHandFile(args.hand));
  HandState state(hand);
  state.setAmplitudes(amplitudesOrOrigin(hand, args.amplitudes));
  renderGrasp(hand, state, nullptr, {}, args.out, args.size);
  std::cout << "wrote " << args.out << "\n";
  return 0;
}

int handNew(const HandNewArgs& args) {
  NewHandOptions o;
  o.draft.name = args.name;
  o.draft.palm = args.palm;
  if (!args.approach.empty()) o.draft.approach = Vec3(args.approach[0], args.approach[1], args.approach[2]);
  o.check_objects = args.check;
  if (o.check_objects.size() == 1 && o.check_objects[0] == "none") o.check_objects.clear();
  o.check_steps = args.check_steps;
  if (!std::filesystem::exists(args.from)) throw Error(ErrorCode::FileNotFound, args.from, "no such file");
  const NewHandReport r = newHand(args.from, args.out, o);
  std::cout << "drafted " << r.draft.name << ": palm " << r.draft.palm << ", " << r.draft.fingers.size() << " fingers, "
            << r.draft.posture_joints.size() << " posture joints (" << r.draft.flexion.size() << " flexion, " << r.draft.spread.size()
            << " spread), " << r.draft.contacts << " virtual contacts\n";
  for (const std::string& n : r.draft.notes) std::cout << "  " << n << "\n";
  for (const HandCheckResult& c : r.checks)
    std::cout << "  check " << c.object << ": " << (c.found ? "form-closure grasp" : "no grasp") << " (" << c.reason << ")\n";
  std::cout << "wrote " << r.yaml.string() << (r.picture.empty() ? "" : " and " + r.picture.string()) << "\n";
  if (!args.json.empty()) {
    if (args.json == "-") std::cout << newHandJson(r);
    else io::writeFile(args.json, newHandJson(r));
  }
  if (!r.plans()) std::cerr << "eigengrasp: the drafted hand found no form-closure grasp on every check object: edit " << r.yaml.string() << "\n";
  return r.plans() ? 0 : 1;
}

int pca(const PcaArgs& args) {
  const PostureTable table = readPostureCsv(args.csv);
  const PcaFit fit = fitPca(table.values, args.components);
  const EigengraspSubspace& s = fit.subspace;
  saveEigengraspYaml(s, table.joints, args.out, fit.variance_explained,
                     "Eigengrasps fitted by `eigengrasp pca` to " + std::to_string(table.values.rows()) + " postures of " +
                         args.csv + ". Use as a hand.yaml's eigengrasps: block, or name this file there.");
  std::cout << "fitted " << s.dimension() << " eigengrasps to " << table.values.rows() << " postures of " << table.joints.size() << " joints\n";
  double cumulative = 0.0;
  for (int i = 0; i < s.dimension(); ++i) {
    cumulative += fit.variance_explained[i];
    std::printf("  %s: %5.1f%% of the variance (cumulative %5.1f%%)\n", s.names()[i].c_str(), 100.0 * fit.variance_explained[i], 100.0 * cumulative);
  }
  std::cout << "wrote " << args.out << "\n";
  return 0;
}

int autoGraspCommand(const AutoGraspArgs& args) {
  const HandModel hand = HandModel::load(resolveHandFile(args.hand));
  const MeshLoadResult object = loadMesh(resolveObjectFile(args.object));
  if (args.approach.size() != 3) throw Error(ErrorCode::InvalidArgument, "--approach", "expected x,y,z");
  const Vec3 dir(args.approach[0], args.approach[1], args.approach[2]);
  if (!dir.allFinite() || dir.norm() < 1e-9) throw Error(ErrorCode::InvalidArgument, "--approach", "direction must be a finite non-zero vector");
  requireFinite(args.roll, "--roll", "roll");
  requireFinite(args.standoff, "--standoff", "standoff");
  if (args.standoff < 0.0 || args.standoff > 1.0) throw Error(ErrorCode::InvalidArgument, "--standoff", "must be in [0, 1] m");

  HandState state(hand);
  state.setAmplitudes(amplitudesOrOrigin(hand, args.amplitudes));
  if (args.open) state.setPosture(hand.openPosture());
  HandScene hs = HandScene::build(hand, std::make_shared<const Mesh>(object.mesh), Transform::Identity(), false);
  // Aim the approach axis through the centre of mass; stop `standoff` short of the first surface hit.
  const Vec3 com = object.mesh.centerOfMass();
  const Vec3 z = dir.normalized();
  const double far = 2.0 * object.mesh.maxRadius() + 1.0;
  const RayHit hit = hs.scene.castRay({com - far * z, z, 0.0, 2.0 * far}, hs.object);
  if (!hit.hit) throw Error(ErrorCode::InvalidArgument, "--approach", "the approach line misses the object");
  Transform T_world_approach = frameFromZAxis(hit.point - args.standoff * z, z);
  T_world_approach.rotate(Eigen::AngleAxisd(args.roll, Vec3::UnitZ()));
  state.setPalmPose(T_world_approach * hand.T_palm_approach().inverse(Eigen::Isometry));

  const auto t0 = std::chrono::steady_clock::now();
  AutoGraspOptions options;
  options.measure_penetration = true;
  const AutoGraspResult r = centerOnObject(state, hs, autoGrasp(state, hs, options), options);  // a gripper centres its jaws
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  json j;
  j["format"] = "eigengrasp.autograsp/1";
  j["frame"] = "object (world = object frame; metres, radians)";
  j["hand"] = hand.name();
  j["object"] = args.object;
  j["approach"] = {dir.normalized().x(), dir.normalized().y(), dir.normalized().z()};
  j["roll"] = args.roll;
  j["standoff"] = args.standoff;
  j["status"] = toString(r.status);
  j["reason"] = r.reason;
  j["iterations"] = r.iterations;
  j["distance_queries"] = r.distance_queries;
  j["time_ms"] = ms;
  j["max_penetration"] = r.max_penetration;
  // The closed grasp's quality, as the planner measures it (8-edge cones, torques over the object's radius).
  std::vector<WrenchContact> wc;
  for (const auto& c : r.contacts) wc.push_back({c.point, c.normal, c.mu, c.torsion});
  const GraspQuality quality = evaluateGrasp(wc, 8, com, object.mesh.maxRadius());
  j["force_closure"] = quality.force_closure;
  j["epsilon"] = quality.epsilon;
  j["volume"] = quality.volume;
  const Eigen::Quaterniond q_palm(state.T_world_palm().linear());
  j["T_world_palm"] = {{"translation", vec(Vec3(state.T_world_palm().translation()))},
                       {"quaternion_wxyz", {q_palm.w(), q_palm.x(), q_palm.y(), q_palm.z()}}};
  j["posture"] = json::object();
  const Eigen::VectorXd posture = hand.postureOf(state.configuration());
  for (int i = 0; i < hand.postureSize(); ++i) j["posture"][hand.postureJoints()[i]] = posture[i];
  j["contacts"] = json::array();
  for (const auto& c : r.contacts)
    j["contacts"].push_back({{"link", hand.tree().links()[c.link].name}, {"point", vec(c.point)}, {"normal", vec(c.normal)},
                             {"gap", c.distance}, {"mu", c.mu}, {"torsion", c.torsion}});
  // With --json - the JSON owns stdout and the human summary moves to stderr.
  std::ostream& log = args.json == "-" ? std::cerr : std::cout;
  log << hand.name() << " on " << args.object << ": " << toString(r.status) << " (" << r.reason << ") in " << r.iterations
            << " iterations, " << ms << " ms; " << (quality.force_closure ? "form closure, eps " + std::to_string(quality.epsilon) : "no form closure")
            << "\n";
  for (const auto& c : j["contacts"]) log << "  contact on " << c["link"].get<std::string>() << " at " << c["point"].dump() << "\n";
  if (!args.json.empty()) {
    if (args.json == "-") {
      std::cout << j.dump(2) << "\n";
    } else {
      std::ofstream f(args.json);
      if (!f) throw Error(ErrorCode::FileNotFound, args.json, "cannot write");
      f << j.dump(2) << "\n";
    }
  }
  if (!args.out.empty() && args.out != "none") {
    renderGrasp(hand, state, std::make_shared<const Mesh>(object.mesh), r.contacts, args.out, args.size);
    log << "wrote " << args.out << "\n";
  }
  return r.status == AutoGraspStatus::StartsInCollision ? 1 : 0;
}

int meshInfo(const MeshInfoArgs& args) {
  const MeshLoadResult r = loadMesh(args.file, {args.scale});
  const Bounds b = r.mesh.bounds();
  json j = {{"file", args.file}, {"vertices", r.mesh.numVertices()}, {"triangles", r.mesh.numFaces()},
            {"dropped_degenerate", r.dropped_degenerate}, {"welded_vertices", r.welded_vertices}, {"closed", r.closed},
            {"volume_m3", r.mesh.volume()}, {"area_m2", r.mesh.area()}, {"center_of_mass", vec(r.mesh.centerOfMass())},
            {"max_radius", r.mesh.maxRadius()}, {"bounds_min", vec(b.min)}, {"bounds_max", vec(b.max)}};
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace eigengrasp::cli
