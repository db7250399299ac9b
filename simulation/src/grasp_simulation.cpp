#include "eigengrasp/simulation/grasp_simulation.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/renderer.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/planning/grasp_wrench_space.hpp"

namespace eigengrasp {

const char* toString(SimProtocol p) {
  return p == SimProtocol::Force ? "force" : "tabletop";
}
std::optional<SimProtocol> parseSimProtocol(const std::string& t) {
  if (t == "force") return SimProtocol::Force;
  if (t == "tabletop") return SimProtocol::Tabletop;
  return std::nullopt;
}

SqueezeOptions squeezeOptions(const SimSettings& s) {
  SqueezeOptions o;
  o.recipe = s.squeeze_recipe;
  o.kp = s.kp;
  o.prismatic_kp = s.prismatic_kp;
  o.prismatic_scale = s.prismatic_scale;
  o.test_friction = s.friction;
  o.plan_friction = s.plan_friction;
  o.push_force = s.force_per_mass * s.object_mass;
  o.safety = s.squeeze_safety;
  o.max_offset = s.max_squeeze_offset;
  o.squeeze = s.squeeze;
  o.squeeze_depth = s.squeeze_depth;
  o.pre_open = s.pre_open;
  return o;
}

const char* toString(SimOutcome o) {
  switch (o) {
    case SimOutcome::Held:
      return "held";
    case SimOutcome::Slipped:
      return "slipped";
    case SimOutcome::Ejected:
      return "ejected";
    case SimOutcome::Dropped:
      return "dropped";
    case SimOutcome::Penetrating:
      return "penetrating";
    case SimOutcome::Unstable:
      return "unstable";
  }
  return "?";
}

const char* pushDirectionName(int d) {
  static const char* names[kPushDirections] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  return d >= 0 && d < kPushDirections ? names[d] : "";
}
Vec3 pushDirection(int d) {
  Vec3 v = Vec3::Zero();
  if (d >= 0 && d < kPushDirections) v[d / 2] = (d % 2 == 0) ? 1.0 : -1.0;
  return v;
}

namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
std::string exact(double v) {  // every digit: joint limits compile to the hand's own
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string vec(const Vec3& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}
std::string quat(const Mat3& R) {
  const Eigen::Quaterniond q(R);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
std::string xmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

Transform jointMotion(const Joint& j, double value) {
  Transform M = Transform::Identity();
  if (j.type == JointType::Revolute) M.linear() = Eigen::AngleAxisd(value, j.axis.normalized()).toRotationMatrix();
  if (j.type == JointType::Prismatic) M.translation() = value * j.axis.normalized();
  return M;
}

// A process-wide lock around MuJoCo's XML compiler (its parser keeps global state in 2.2).
std::mutex& compilerMutex() {
  static std::mutex m;
  return m;
}

// MuJoCo prints its warnings to the console; the simulation reads them from mjData instead (finiteState).
void quietWarnings(const char*) {}

mjModel* compileXml(const std::string& xml, std::string& error) {
  static std::once_flag quiet;
  std::call_once(quiet, [] { mju_user_warning = quietWarnings; });
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "eigengrasp_simulation.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    error = "cannot hold the model in MuJoCo's virtual file system";
    return nullptr;
  }
  const int i = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char err[1000] = "";
  mjModel* m = nullptr;
  {
    std::lock_guard<std::mutex> lock(compilerMutex());
    m = mj_loadXML(name, vfs.get(), err, sizeof err);
  }
  mj_deleteVFS(vfs.get());
  if (!m) {
    error = err;
    std::replace(error.begin(), error.end(), '\n', ' ');  // one line
  }
  return m;
}

}  // namespace

struct SimulationModel::Impl {
  const HandModel* hand = nullptr;
  SimSettings settings;
  std::string xml;
  std::unique_ptr<mjModel, ModelDeleter> m;
  // Per simulated joint: the tree joint, its MuJoCo joint id, qpos address, actuator id (-1: fixed at rest).
  struct SimJoint {
    int tree_joint = -1;
    int qpos = -1;
    int actuator = -1;
  };
  std::vector<SimJoint> joints;
  std::vector<int> link_body;  // per tree link, its MuJoCo body
  int object_body = -1, root_body = -1, mocap = -1;
  int root_qpos = -1, object_dof = -1;
  int first_object_geom = 0, end_object_geom = 0;  // object geoms are [first, end)
  int pieces = 0;
  int table_geom = -1;        // tabletop only
  std::vector<bool> dropped;  // per object piece: left out because MuJoCo refused it
  int dropped_pieces = 0;
  double dropped_volume = 0.0;  // m³
  double dropped_fraction = 0.0;
  Transform T_root_palm{Transform::Identity()};  // the tree root in the palm frame at rest
  Vec3 center{Vec3::Zero()};                     // the object's centre of mass (object frame)
  double max_radius = 1.0;                       // the farthest piece vertex from it, m
  Eigen::VectorXd stiffness;  // per posture joint: the servos' K (servoStiffness), for a given squeeze's torques
};

struct SimulationData::Impl {
  const SimulationModel::Impl* model = nullptr;
  std::unique_ptr<mjData, DataDeleter> d;
  // The state after the squeeze, restored before each push (MuJoCo's whole state; mj_copyData would also
  // copy the solver's megabytes of stack).
  double time = 0.0;
  std::vector<mjtNum> qpos, qvel, act, warmstart, ctrl, mocap_pos, mocap_quat;
  void save(const mjModel* m) {
    time = d->time;
    qpos.assign(d->qpos, d->qpos + m->nq);
    qvel.assign(d->qvel, d->qvel + m->nv);
    act.assign(d->act, d->act + m->na);
    warmstart.assign(d->qacc_warmstart, d->qacc_warmstart + m->nv);
    ctrl.assign(d->ctrl, d->ctrl + m->nu);
    mocap_pos.assign(d->mocap_pos, d->mocap_pos + 3 * m->nmocap);
    mocap_quat.assign(d->mocap_quat, d->mocap_quat + 4 * m->nmocap);
  }
  void restore(const mjModel* m) {
    d->time = time;
    std::copy(qpos.begin(), qpos.end(), d->qpos);
    std::copy(qvel.begin(), qvel.end(), d->qvel);
    std::copy(act.begin(), act.end(), d->act);
    std::copy(warmstart.begin(), warmstart.end(), d->qacc_warmstart);
    std::copy(ctrl.begin(), ctrl.end(), d->ctrl);
    std::copy(mocap_pos.begin(), mocap_pos.end(), d->mocap_pos);
    std::copy(mocap_quat.begin(), mocap_quat.end(), d->mocap_quat);
    std::fill(d->xfrc_applied, d->xfrc_applied + 6 * m->nbody, 0.0);
    std::fill(d->qfrc_applied, d->qfrc_applied + m->nv, 0.0);
    for (int w = 0; w < mjNWARNING; ++w) d->warning[w].number = 0;
  }
};

SimulationModel::SimulationModel(const HandModel& hand, const ConvexDecomposition& object, const SimSettings& s,
                                 const std::string& object_name)
    : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.hand = &hand;
  I.settings = s;
  const KinematicTree& tree = hand.tree();
  const std::string where = hand.source().string();
  if (object.pieces.empty()) throw Error(ErrorCode::InvalidArgument, object_name, "the object has no convex pieces");
  if (!(s.timestep > 0) || s.test_steps < 1 || !(s.kp > 0) || !(s.prismatic_kp > 0) || !(s.prismatic_scale > 0) ||
      !(s.object_mass > 0) || s.check_every < 1)
    throw Error(ErrorCode::InvalidArgument, "simulation settings",
                "timestep, kp, object mass, test and check steps must be > 0");

  // The posture's DOFs are simulated; the rest stay at rest (the planner never moves them).
  const Eigen::VectorXd rest_q = hand.treeConfiguration(hand.eigengrasps().origin());
  std::vector<bool> posture_dof(static_cast<std::size_t>(tree.numDofs()), false);
  for (int d : hand.postureDofs()) posture_dof[static_cast<std::size_t>(d)] = true;
  auto driven = [&](int j) {
    const JointDrive& dr = tree.drive(j);
    return tree.joints()[static_cast<std::size_t>(j)].type != JointType::Fixed && dr.dof >= 0 &&
           posture_dof[static_cast<std::size_t>(dr.dof)];
  };
  auto valueAtRest = [&](int j) { return tree.jointValue(j, rest_q); };

  std::vector<std::vector<int>> child_joints(tree.links().size());
  for (int j = 0; j < static_cast<int>(tree.joints().size()); ++j)
    child_joints[static_cast<std::size_t>(tree.joints()[static_cast<std::size_t>(j)].parent_link)].push_back(j);

  std::ostringstream assets, body, actuators;
  int mesh_count = 0;
  const std::string hand_class = "eg_hand";
  // One body per link, its frame the link's; each collision shape one hull.
  std::function<void(int, int)> emitLink = [&](int link, int depth) {
    const Link& L = tree.links()[static_cast<std::size_t>(link)];
    const std::string pad(static_cast<std::size_t>(2 * depth + 4), ' ');
    std::vector<Vec3> all;
    for (const Geometry& g : L.collisions) {
      if (!g.mesh || g.mesh->numVertices() < 4) continue;
      std::vector<Vec3> pts;
      pts.reserve(g.mesh->numVertices());
      for (const Vec3& v : g.mesh->vertices()) pts.push_back(g.T_link_geometry * v);
      Mesh hull;
      try {
        hull = convexHullLimited(pts, s.max_hull_vertices);
      } catch (const Error&) {
        continue;  // a flat shape has no volume to collide with
      }
      if (!(hull.volume() > 1e-10)) continue;
      const std::string mname = "eg_hm" + std::to_string(mesh_count++);
      assets << "    <mesh name=\"" << mname << "\" vertex=\"";
      for (const Vec3& v : hull.vertices()) assets << vec(v) << ' ';
      assets << "\"/>\n";
      body << pad << "  <geom class=\"" << hand_class << "\" type=\"mesh\" mesh=\"" << mname << "\"/>\n";
      all.insert(all.end(), hull.vertices().begin(), hull.vertices().end());
    }
    // Explicit inertia (MuJoCo would reject the massless links of generated hands): a solid box of
    // half the density of water over the link's hulls; tiny for links without geometry.
    // The root (palm and wrist) carries the arm's end at least: 0.5 kg, 5e-4 kg·m², or the fingers'
    // reactions spin a palm of a few grams against its weld faster than a 4 ms step can follow.
    const bool is_root = link == tree.root();
    if (all.empty()) {
      body << pad << "  <inertial pos=\"0 0 0\" mass=\"" << (is_root ? "0.5" : "0.005") << "\" diaginertia=\""
           << (is_root ? "5e-4 5e-4 5e-4" : "1e-6 1e-6 1e-6") << "\"/>\n";
    } else {
      Vec3 lo = all[0], hi = all[0];
      for (const Vec3& v : all) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
      const Vec3 e = (hi - lo).cwiseMax(Vec3::Constant(1e-3));
      const double mass = is_root ? std::max(0.5, 500.0 * e.prod()) : std::clamp(500.0 * e.prod(), 0.01, 2.0);
      const Vec3 I3 = Vec3(mass / 12 * (e.y() * e.y() + e.z() * e.z()), mass / 12 * (e.x() * e.x() + e.z() * e.z()),
                           mass / 12 * (e.x() * e.x() + e.y() * e.y()))
                          .cwiseMax(Vec3::Constant(is_root ? 5e-4 : 1e-6));
      body << pad << "  <inertial pos=\"" << vec(0.5 * (lo + hi)) << "\" mass=\"" << num(mass) << "\" diaginertia=\""
           << vec(I3) << "\"/>\n";
    }
    for (int j : child_joints[static_cast<std::size_t>(link)]) {
      const Joint& J = tree.joints()[static_cast<std::size_t>(j)];
      const Link& C = tree.links()[static_cast<std::size_t>(J.child_link)];
      if (driven(j)) {
        const Transform B = J.T_parent_joint * J.T_joint_child;
        const Transform Cj = J.T_joint_child.inverse(Eigen::Isometry);
        body << pad << "  <body name=\"h_" << xmlEscape(C.name) << "\" pos=\"" << vec(B.translation()) << "\" quat=\""
             << quat(B.linear()) << "\">\n";
        body << pad << "    <joint name=\"" << xmlEscape(J.name) << "\" type=\""
             << (J.type == JointType::Revolute ? "hinge" : "slide") << "\" pos=\"" << vec(Cj.translation())
             << "\" axis=\"" << vec(Cj.linear() * J.axis.normalized()) << "\" range=\"" << exact(J.lower) << " "
             << exact(J.upper) << "\""
             << (J.type == JointType::Prismatic ? " damping=\"" + num(s.prismatic_damping) + "\"" : std::string())
             << "/>\n";
        const bool slide = J.type == JointType::Prismatic;
        actuators << "    <position name=\"eg_a_" << xmlEscape(J.name) << "\" joint=\"" << xmlEscape(J.name)
                  << "\" kp=\"" << num(slide ? s.prismatic_kp : s.kp) << "\" ctrllimited=\"true\" ctrlrange=\""
                  << exact(J.lower) << " " << exact(J.upper) << "\"/>\n";
      } else {
        const Transform B = J.T_parent_joint * jointMotion(J, valueAtRest(j)) * J.T_joint_child;
        body << pad << "  <body name=\"h_" << xmlEscape(C.name) << "\" pos=\"" << vec(B.translation()) << "\" quat=\""
             << quat(B.linear()) << "\">\n";
      }
      emitLink(J.child_link, depth + 1);
      body << pad << "  </body>\n";
    }
  };
  const Link& root = tree.links()[static_cast<std::size_t>(tree.root())];
  body << "    <body name=\"h_" << xmlEscape(root.name) << "\" childclass=\"" << hand_class
       << "\">\n      <freejoint name=\"eg_hand_root\"/>\n";
  emitLink(tree.root(), 0);
  body << "    </body>\n";

  const std::string hand_assets = assets.str();
  I.dropped.assign(object.pieces.size(), false);
  std::string error;
  double density = 0.0, zmin = 0.0;
  for (;;) {
    // The object: one free body of convex pieces, density scaled to the mass.
    double volume = 0.0;
    for (std::size_t i = 0; i < object.pieces.size(); ++i)
      if (!I.dropped[i]) volume += std::max(0.0, object.pieces[i].volume());
    if (!(volume > 0))
      throw Error(ErrorCode::InvalidArgument, object_name, "the object's convex pieces have no volume");
    density = s.object_mass / volume;
    std::ostringstream obj;
    obj << "    <body name=\"eg_object\">\n      <freejoint name=\"eg_object_root\"/>\n";
    zmin = std::numeric_limits<double>::infinity();
    std::ostringstream assets;
    assets << hand_assets;
    for (std::size_t i = 0; i < object.pieces.size(); ++i) {
      if (I.dropped[i]) continue;
      const std::string mname = "eg_om" + std::to_string(i);
      assets << "    <mesh name=\"" << mname << "\" vertex=\"";
      for (const Vec3& v : object.pieces[i].vertices()) {
        assets << vec(v) << ' ';
        zmin = std::min(zmin, v.z());
      }
      assets << "\"/>\n";
      obj << "      <geom class=\"eg_object\" type=\"mesh\" mesh=\"" << mname << "\" density=\"" << num(density)
          << "\"/>\n";
    }
    obj << "    </body>\n";

    const bool tabletop = s.protocol == SimProtocol::Tabletop;
    const std::string fr = num(s.friction) + " " + num(s.torsional_friction) + " 0.0001";
    std::ostringstream x;
    x << "<mujoco model=\"eigengrasp " << xmlEscape(hand.name()) << " + " << xmlEscape(object_name) << " ("
      << toString(s.protocol) << ")\">\n"
      << "  <!-- Written by eigengrasp (docs/SIMULATION.md): DexGraspBench's force-closure protocol. -->\n"
      << "  <compiler angle=\"radian\" inertiafromgeom=\"auto\"/>\n"
      << "  <option timestep=\"" << num(s.timestep) << "\" gravity=\"0 0 "
      << (tabletop ? num(-s.gravity) : std::string("0")) << "\" cone=\"elliptic\" impratio=\"" << num(s.impratio)
      << "\" noslip_iterations=\"" << s.noslip_iterations << "\" iterations=\"" << s.solver_iterations
      << "\" tolerance=\"" << num(s.solver_tolerance) << "\"/>\n"
      << "  <size njmax=\"600\" nconmax=\"150\"/>\n"
      << "  <default>\n"
      << "    <default class=\"" << hand_class << "\">\n"
      << "      <geom contype=\"0\" conaffinity=\"1\" condim=\"4\" friction=\"" << fr
      << "\" solimp=\"0.5 0.99 0.0001\" solref=\"0.005 1\" rgba=\"0.8 0.7 0.6 1\"/>\n"
      << "      <joint damping=\"" << num(s.joint_damping) << "\" limited=\"true\"/>\n"
      << "    </default>\n"
      << "    <default class=\"eg_object\">\n"
      << "      <geom contype=\"1\" conaffinity=\"1\" condim=\"4\" friction=\"" << fr << "\" rgba=\"0.3 0.5 0.8 1\"/>\n"
      << "    </default>\n"
      << "  </default>\n"
      << "  <asset>\n"
      << assets.str() << "  </asset>\n"
      << "  <worldbody>\n"
      << "    <light pos=\"0 0 1\" dir=\"0 0 -1\" directional=\"true\"/>\n"
      << "    <body name=\"eg_hand_mocap\" mocap=\"true\"/>\n";
    if (tabletop)
      x << "    <geom name=\"eg_table\" type=\"box\" size=\"0.5 0.5 0.01\" pos=\"0 0 " << num(zmin - 0.01)
        << "\" contype=\"1\" conaffinity=\"1\" condim=\"4\" friction=\"" << fr << "\" rgba=\"0.6 0.6 0.6 1\"/>\n";
    x << body.str() << obj.str() << "  </worldbody>\n"
      << "  <equality>\n    <weld name=\"eg_wrist\" body1=\"eg_hand_mocap\" body2=\"h_" << xmlEscape(root.name)
      << "\" solimp=\"0.9 0.95 0.001 0.5 2\"/>\n  </equality>\n"
      << "  <actuator>\n"
      << actuators.str() << "  </actuator>\n"
      << "</mujoco>\n";
    I.xml = x.str();

    error.clear();
    I.m.reset(compileXml(I.xml, error));
    if (I.m) break;
    // A piece MuJoCo refuses (a sliver whose inertia it cannot take: "... mesh inertia ...: eg_om8") is
    // dropped and the model compiled again; the report says how much of the object went with it. Any
    // other refusal names the file it comes from: the object's pieces, or the hand.
    const auto at = error.rfind("eg_om");
    if (at != std::string::npos) {
      const std::size_t piece = std::strtoul(error.c_str() + at + 5, nullptr, 10);
      if (piece < object.pieces.size() && !I.dropped[piece] &&
          I.dropped_pieces + 1 < static_cast<int>(object.pieces.size())) {
        I.dropped[piece] = true;
        ++I.dropped_pieces;
        I.dropped_volume += std::max(0.0, object.pieces[piece].volume());
        continue;
      }
      throw Error(ErrorCode::InvalidArgument, object_name, "MuJoCo refused the object's convex pieces: " + error);
    }
    if (error.find("eg_object") != std::string::npos)
      throw Error(ErrorCode::InvalidArgument, object_name, "MuJoCo refused the object: " + error);
    throw Error(ErrorCode::InvalidArgument, where, "MuJoCo refused the hand's simulation model: " + error);
  }
  mjModel* m = I.m.get();

  I.link_body.assign(tree.links().size(), -1);
  for (std::size_t l = 0; l < tree.links().size(); ++l)
    I.link_body[l] = mj_name2id(m, mjOBJ_BODY, ("h_" + tree.links()[l].name).c_str());
  for (int j = 0; j < static_cast<int>(tree.joints().size()); ++j) {
    if (!driven(j)) continue;
    Impl::SimJoint sj;
    sj.tree_joint = j;
    const std::string& n = tree.joints()[static_cast<std::size_t>(j)].name;
    const int mj_joint = mj_name2id(m, mjOBJ_JOINT, n.c_str());
    sj.actuator = mj_name2id(m, mjOBJ_ACTUATOR, ("eg_a_" + n).c_str());
    if (mj_joint < 0 || sj.actuator < 0)
      throw Error(ErrorCode::Internal, where, "simulation model lost joint '" + n + "'");
    sj.qpos = m->jnt_qposadr[mj_joint];
    I.joints.push_back(sj);
  }
  I.object_body = mj_name2id(m, mjOBJ_BODY, "eg_object");
  I.root_body = I.link_body[static_cast<std::size_t>(tree.root())];
  I.mocap = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, "eg_hand_mocap")];
  I.object_dof = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "eg_object_root")];
  I.root_qpos = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "eg_hand_root")];
  I.first_object_geom = m->body_geomadr[I.object_body];
  I.end_object_geom = I.first_object_geom + m->body_geomnum[I.object_body];
  I.pieces = static_cast<int>(object.pieces.size()) - I.dropped_pieces;
  double all_volume = 0.0;
  for (const Mesh& piece : object.pieces) all_volume += std::max(0.0, piece.volume());
  I.dropped_fraction = all_volume > 0 ? I.dropped_volume / all_volume : 0.0;
  I.center =
      Vec3(m->body_ipos[3 * I.object_body], m->body_ipos[3 * I.object_body + 1], m->body_ipos[3 * I.object_body + 2]);
  I.stiffness = servoStiffness(*I.hand, I.settings.kp, I.settings.prismatic_kp);
  I.max_radius = 1e-3;
  for (std::size_t i = 0; i < object.pieces.size(); ++i)
    for (const Vec3& v : object.pieces[i].vertices()) I.max_radius = std::max(I.max_radius, (v - I.center).norm());
  I.table_geom = mj_name2id(m, mjOBJ_GEOM, "eg_table");
  // Exact mass whatever MuJoCo's hull volumes came to.
  if (m->body_mass[I.object_body] > 0) {
    const double k = s.object_mass / m->body_mass[I.object_body];
    m->body_mass[I.object_body] *= k;
    for (int a = 0; a < 3; ++a) m->body_inertia[3 * I.object_body + a] *= k;
    // The exported text says the same: the object's density as MuJoCo's own volumes need it.
    const std::string from = "density=\"" + num(density) + "\"", to = "density=\"" + num(density * k) + "\"";
    for (std::size_t at = I.xml.find(from); at != std::string::npos; at = I.xml.find(from, at + to.size()))
      I.xml.replace(at, from.size(), to);
  }
  // The tree root in the palm's frame at rest.
  I.T_root_palm = hand.T_palm_root(rest_q);
}

SimulationModel::~SimulationModel() = default;
SimulationModel::SimulationModel(SimulationModel&&) noexcept = default;
SimulationModel& SimulationModel::operator=(SimulationModel&&) noexcept = default;

const HandModel& SimulationModel::hand() const {
  return *impl_->hand;
}
const SimSettings& SimulationModel::settings() const {
  return impl_->settings;
}
const std::string& SimulationModel::mjcf() const {
  return impl_->xml;
}
int SimulationModel::numGeoms() const {
  return impl_->m->ngeom;
}
int SimulationModel::objectPieces() const {
  return impl_->pieces;
}
int SimulationModel::droppedPieces() const {
  return impl_->dropped_pieces;
}
double SimulationModel::droppedVolumeFraction() const {
  return impl_->dropped_fraction;
}

std::vector<SimulationModel::JointInfo> SimulationModel::joints() const {
  std::vector<JointInfo> out;
  const mjModel* m = impl_->m.get();
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] == mjJNT_FREE) continue;
    JointInfo ji;
    ji.name = mj_id2name(m, mjOBJ_JOINT, j);
    ji.lower = m->jnt_range[2 * j];
    ji.upper = m->jnt_range[2 * j + 1];
    for (int a = 0; a < m->nu; ++a)
      if (m->actuator_trnid[2 * a] == j) ji.actuated = true;
    out.push_back(ji);
  }
  return out;
}

namespace {

// Servo targets (per simulated joint) for a posture.
Eigen::VectorXd jointTargets(const SimulationModel::Impl& I, const Eigen::VectorXd& posture) {
  const Eigen::VectorXd q = I.hand->treeConfiguration(posture);
  Eigen::VectorXd t(static_cast<Eigen::Index>(I.joints.size()));
  for (std::size_t i = 0; i < I.joints.size(); ++i) {
    const Joint& J = I.hand->tree().joints()[static_cast<std::size_t>(I.joints[i].tree_joint)];
    const JointDrive& dr = I.hand->tree().drive(I.joints[i].tree_joint);
    t[static_cast<Eigen::Index>(i)] = std::clamp(dr.multiplier * q[dr.dof] + dr.offset, J.lower, J.upper);
  }
  return t;
}

void setPose(mjtNum* pos, mjtNum* quat, const Transform& T) {
  const Eigen::Quaterniond q(T.linear());
  for (int a = 0; a < 3; ++a) pos[a] = T.translation()[a];
  quat[0] = q.w(), quat[1] = q.x(), quat[2] = q.y(), quat[3] = q.z();
}

Transform bodyPose(const mjData* d, int body) {
  Transform T = Transform::Identity();
  const Eigen::Quaterniond q(d->xquat[4 * body], d->xquat[4 * body + 1], d->xquat[4 * body + 2],
                             d->xquat[4 * body + 3]);
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Vec3(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  return T;
}

// The hand at a pose and a posture, the object at its start, everything at rest.
void placeHand(const SimulationModel::Impl& I, mjData* d, const Transform& T_world_root,
               const Eigen::VectorXd& targets) {
  const mjModel* m = I.m.get();
  mj_resetData(m, d);
  setPose(d->mocap_pos + 3 * I.mocap, d->mocap_quat + 4 * I.mocap, T_world_root);
  setPose(d->qpos + I.root_qpos, d->qpos + I.root_qpos + 3, T_world_root);
  for (std::size_t i = 0; i < I.joints.size(); ++i) {
    d->qpos[I.joints[i].qpos] = targets[static_cast<Eigen::Index>(i)];
    d->ctrl[I.joints[i].actuator] = targets[static_cast<Eigen::Index>(i)];
  }
}

}  // namespace

SqueezePlan simulationSqueeze(const SimulationModel& model, const SimGrasp& g) {
  const SimulationModel::Impl& I = *model.impl_;
  const SimSettings& s = I.settings;
  if (g.squeeze.size()) {
    SqueezePlan p;
    p.posture = g.squeeze;
    p.recipe = SqueezeRecipe::Given;
    p.pre_grasp = g.pre_grasp.size() ? g.pre_grasp : openedPosture(*I.hand, g.grasp, s.pre_open, s.prismatic_scale);
    p.torques = I.stiffness.cwiseProduct(g.squeeze - g.grasp);
    return p;
  }
  SqueezeInput in;
  in.T_object_palm = g.T_object_palm;
  in.grasp = g.grasp;
  in.pre_grasp = g.pre_grasp;
  in.center = I.center;
  in.radius = I.max_radius;
  for (const SimContact& c : g.contacts) {
    GraspContact gc;
    gc.link = c.link;
    gc.point = c.point;
    gc.normal = c.normal.normalized();
    in.contacts.push_back(gc);
  }
  try {
    return planSqueeze(*I.hand, in, squeezeOptions(s));
  } catch (const Error& e) {
    throw Error(ErrorCode::InvalidArgument, "simulation", e.what());
  }
}

namespace {

bool isObjectGeom(const SimulationModel::Impl& I, int g) {
  return g >= I.first_object_geom && g < I.end_object_geom;
}
bool isHandGeom(const SimulationModel::Impl& I, const mjModel* m, int g) {
  return !isObjectGeom(I, g) && m->geom_bodyid[g] != 0;
}

bool finiteState(const mjModel* m, const mjData* d) {
  for (int i = 0; i < m->nq; ++i)
    if (!std::isfinite(d->qpos[i])) return false;
  // A full contact or constraint list drops contacts silently: that answer would be wrong, not unstable
  // physics, but it is reported the same way (never as held).
  return d->warning[mjWARN_BADQACC].number == 0 && d->warning[mjWARN_BADQVEL].number == 0 &&
         d->warning[mjWARN_BADQPOS].number == 0 && d->warning[mjWARN_CONTACTFULL].number == 0 &&
         d->warning[mjWARN_CNSTRFULL].number == 0;
}

}  // namespace

SimulationData::SimulationData(const SimulationModel& model) : impl_(std::make_unique<Impl>()) {
  impl_->model = model.impl_.get();
  impl_->d.reset(mj_makeData(model.impl_->m.get()));
  if (!impl_->d) throw Error(ErrorCode::Internal, "simulation", "MuJoCo could not allocate its data");
}
SimulationData::~SimulationData() = default;

SimResult simulateGrasp(const SimulationModel& model, SimulationData& data, const SimGrasp& grasp) {
  const SimulationModel::Impl& I = *model.impl_;
  if (data.impl_->model != &I)
    throw Error(ErrorCode::InvalidArgument, "simulation", "the data belongs to another model");
  const HandModel& hand = *I.hand;
  const SimSettings& s = I.settings;
  const int n = hand.postureSize();
  if (grasp.grasp.size() != n || (grasp.pre_grasp.size() != 0 && grasp.pre_grasp.size() != n) ||
      (grasp.squeeze.size() != 0 && grasp.squeeze.size() != n))
    throw Error(ErrorCode::InvalidArgument, "simulation",
                "a posture of " + std::to_string(grasp.grasp.size()) + " values for " + hand.name() + "'s " +
                    std::to_string(n) + " posture joints");
  if (!grasp.grasp.allFinite() || !grasp.pre_grasp.allFinite() || !grasp.squeeze.allFinite() ||
      !grasp.T_object_palm.matrix().allFinite())
    throw Error(ErrorCode::InvalidArgument, "simulation", "a grasp with a non-finite value");
  const mjModel* m = I.m.get();
  mjData* d = data.impl_->d.get();
  SimResult r;

  const Transform T_world_root = grasp.T_object_palm * I.T_root_palm;
  const SqueezePlan squeeze = simulationSqueeze(model, grasp);
  const Eigen::VectorXd pre = jointTargets(I, squeeze.pre_grasp);
  const Eigen::VectorXd mid = jointTargets(I, grasp.grasp);
  const Eigen::VectorXd sq = jointTargets(I, squeeze.posture);
  r.squeeze_recipe = squeeze.recipe;
  r.force_plan = squeeze.status;
  r.force_margin = squeeze.margin;

  // Penetration at the pre-grasp posture, where DexGraspBench checks it (before anything moves): of the
  // object, and of the table (tabletop: a grasp planned through the table cannot close, and lifting it
  // drags the table's contacts).
  double table_penetration = 0.0;
  placeHand(I, d, T_world_root, pre);
  mj_forward(m, d);
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const bool ho = (isObjectGeom(I, con.geom1) && isHandGeom(I, m, con.geom2)) ||
                    (isObjectGeom(I, con.geom2) && isHandGeom(I, m, con.geom1));
    if (ho) r.penetration = std::max(r.penetration, -con.dist);
    const bool ht = I.table_geom >= 0 && ((con.geom1 == I.table_geom && isHandGeom(I, m, con.geom2)) ||
                                          (con.geom2 == I.table_geom && isHandGeom(I, m, con.geom1)));
    if (ht) table_penetration = std::max(table_penetration, -con.dist);
  }
  auto finish = [&](SimOutcome o, std::string why) {
    r.outcome = o;
    r.reason = std::move(why);
    r.T_world_object = bodyPose(d, I.object_body);
    r.T_world_link.resize(I.link_body.size());
    for (std::size_t l = 0; l < I.link_body.size(); ++l)
      r.T_world_link[l] = I.link_body[l] >= 0 ? bodyPose(d, I.link_body[l]) : Transform::Identity();
    return r;
  };
  if (r.penetration > s.max_penetration) {
    char b[96];
    std::snprintf(b, sizeof b, "the hand starts %.1f mm inside the object at its pre-grasp (limit %.1f mm)",
                  1e3 * r.penetration, 1e3 * s.max_penetration);
    return finish(SimOutcome::Penetrating, b);
  }
  if (table_penetration > s.max_penetration) {
    char b[96];
    std::snprintf(b, sizeof b, "the hand starts %.1f mm inside the table at its pre-grasp (limit %.1f mm)",
                  1e3 * table_penetration, 1e3 * s.max_penetration);
    return finish(SimOutcome::Penetrating, b);
  }

  // The object's displacement from its start (the object frame: identity).
  auto displacement = [&] {
    const Transform T = bodyPose(d, I.object_body);
    return std::pair<double, double>(T.translation().norm(), Eigen::AngleAxisd(T.linear()).angle());
  };
  auto drive = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to, int steps) {
    const int stages = std::min(10, std::max(1, steps));  // the targets move in 10 stages, held for steps/10 each
    for (int k = 1; k <= steps; ++k) {
      const double t = std::ceil(static_cast<double>(k) * stages / steps) / stages;
      for (std::size_t i = 0; i < I.joints.size(); ++i)
        d->ctrl[I.joints[i].actuator] =
            (1 - t) * from[static_cast<Eigen::Index>(i)] + t * to[static_cast<Eigen::Index>(i)];
      mj_step(m, d);
      ++r.steps;
    }
    return finiteState(m, d);
  };

  placeHand(I, d, T_world_root, pre);
  mj_forward(m, d);
  if (!drive(pre, mid, s.approach_steps) || !drive(mid, sq, s.squeeze_steps) ||
      (s.settle_steps > 0 && !drive(sq, sq, s.settle_steps)))
    return finish(SimOutcome::Unstable, "the simulation diverged while the hand closed");
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const bool a = isObjectGeom(I, con.geom1) && isHandGeom(I, m, con.geom2),
               b = isObjectGeom(I, con.geom2) && isHandGeom(I, m, con.geom1);
    if (!a && !b) continue;
    ++r.contacts;
    const int body = m->geom_bodyid[a ? con.geom2 : con.geom1];
    for (std::size_t l = 0; l < I.link_body.size(); ++l)
      if (I.link_body[l] == body) r.contact_links.push_back(static_cast<int>(l));
  }
  std::sort(r.contact_links.begin(), r.contact_links.end());
  r.contact_links.erase(std::unique(r.contact_links.begin(), r.contact_links.end()), r.contact_links.end());
  if (const auto dr = displacement(); dr.first >= s.max_translation || dr.second >= s.max_rotation) {
    r.translation = dr.first;
    r.rotation = dr.second;
    char b[160];
    std::snprintf(b, sizeof b,
                  "the closing pushed the object %.1f mm and %.1f° away before any push (limits %.0f mm, %.0f°)",
                  1e3 * dr.first, dr.second * 180 / M_PI, 1e3 * s.max_translation, s.max_rotation * 180 / M_PI);
    return finish(SimOutcome::Ejected, b);
  }

  auto outOfBounds = [&](std::pair<double, double> dr) {
    return dr.first >= s.max_translation || dr.second >= s.max_rotation;
  };
  auto describe = [&](const char* what, std::pair<double, double> dr) {
    char b[160];
    std::snprintf(b, sizeof b, "%s: the object moved %.1f mm and %.1f° (limits %.0f mm, %.0f°)", what, 1e3 * dr.first,
                  dr.second * 180 / M_PI, 1e3 * s.max_translation, s.max_rotation * 180 / M_PI);
    return std::string(b);
  };

  if (s.protocol == SimProtocol::Force) {
    data.impl_->save(m);
    const double force = s.force_per_mass * s.object_mass;
    for (int dir = 0; dir < kPushDirections; ++dir) {
      data.impl_->restore(m);
      const Vec3 f = force * pushDirection(dir);
      for (int a = 0; a < 3; ++a) d->xfrc_applied[6 * I.object_body + a] = f[a];
      PushResult p;
      p.direction = dir;
      p.held = true;
      bool diverged = false;
      int at_rest = 0;
      for (int k = 1; k <= s.test_steps; ++k) {
        mj_step(m, d);
        ++r.steps;
        ++p.steps;
        if (k % s.check_every == 0 || k == s.test_steps) {
          if (!finiteState(m, d)) {
            diverged = true;
            break;
          }
          const auto dr = displacement();
          if (outOfBounds(dr)) {
            p.held = false;
            break;
          }
          // At rest, or creeping: at twice its present speed for the rest of the push the object would
          // still stay within half the bounds, for rest_checks checks running.
          if (s.rest_checks > 0) {
            const double remaining = (s.test_steps - k) * s.timestep;
            const double* v = d->qvel + I.object_dof;  // free joint: linear, then angular (world frame)
            const double lin = Vec3(v[0], v[1], v[2]).norm(), ang = Vec3(v[3], v[4], v[5]).norm();
            const bool rest = lin < s.rest_speed && ang < s.rest_angular_speed &&
                              dr.first + 2 * lin * remaining < 0.5 * s.max_translation &&
                              dr.second + 2 * ang * remaining < 0.5 * s.max_rotation;
            at_rest = rest ? at_rest + 1 : 0;
            if (at_rest >= s.rest_checks) break;
          }
        }
      }
      const auto dr = displacement();
      p.translation = dr.first;
      p.rotation = dr.second;
      r.pushes.push_back(p);
      if (diverged)
        return finish(SimOutcome::Unstable,
                      std::string("the simulation diverged under the ") + pushDirectionName(dir) + " push");
      if (!p.held) {
        r.failed_direction = dir;
        r.translation = p.translation;
        r.rotation = p.rotation;
        return finish(SimOutcome::Slipped,
                      describe((std::string("pushed along ") + pushDirectionName(dir)).c_str(), dr));
      }
      r.translation = std::max(r.translation, p.translation);
      r.rotation = std::max(r.rotation, p.rotation);
    }
    return finish(SimOutcome::Held, "held against all six pushes");
  }

  // Tabletop: lift the hand, then hold; the object must come along, still in the hand.
  const Transform T_palm_object0 = bodyPose(d, I.root_body).inverse(Eigen::Isometry) * bodyPose(d, I.object_body);
  const Vec3 p0(d->mocap_pos[3 * I.mocap], d->mocap_pos[3 * I.mocap + 1], d->mocap_pos[3 * I.mocap + 2]);
  for (int k = 1; k <= s.lift_steps + s.hold_steps; ++k) {
    const double t = std::min(1.0, static_cast<double>(k) / std::max(1, s.lift_steps));
    d->mocap_pos[3 * I.mocap + 2] = p0.z() + t * s.lift_height;
    mj_step(m, d);
    ++r.steps;
    if (k % s.check_every == 0 && !finiteState(m, d))
      return finish(SimOutcome::Unstable, "the simulation diverged during the lift");
  }
  const Transform T_palm_object = bodyPose(d, I.root_body).inverse(Eigen::Isometry) * bodyPose(d, I.object_body);
  const Transform D = T_palm_object0.inverse(Eigen::Isometry) * T_palm_object;
  const std::pair<double, double> dr(D.translation().norm(), Eigen::AngleAxisd(D.linear()).angle());
  r.translation = dr.first;
  r.rotation = dr.second;
  const double rise = bodyPose(d, I.object_body).translation().z();
  if (rise < 0.5 * s.lift_height || outOfBounds(dr)) return finish(SimOutcome::Dropped, describe("lifted", dr));
  return finish(SimOutcome::Held, "lifted and held");
}

std::vector<Transform> simulatedLinkPoses(const SimulationModel& model, SimulationData& data,
                                          const Transform& T_object_palm, const Eigen::VectorXd& posture) {
  const SimulationModel::Impl& I = *model.impl_;
  if (posture.size() != I.hand->postureSize() || !posture.allFinite() || !T_object_palm.matrix().allFinite())
    throw Error(ErrorCode::InvalidArgument, "simulation",
                "a posture that does not fit " + I.hand->name() + ", or a non-finite value");
  mjData* d = data.impl_->d.get();
  placeHand(I, d, T_object_palm * I.T_root_palm, jointTargets(I, posture));
  mj_kinematics(I.m.get(), d);
  std::vector<Transform> out(I.link_body.size(), Transform::Identity());
  for (std::size_t l = 0; l < I.link_body.size(); ++l)
    if (I.link_body[l] >= 0) out[l] = bodyPose(d, I.link_body[l]);
  return out;
}

std::string SimulationModel::mjcfWithKeyframes(const std::vector<SimGrasp>& grasps) const {
  const Impl& I = *impl_;
  if (grasps.empty()) return I.xml;
  auto d = std::unique_ptr<mjData, DataDeleter>(mj_makeData(I.m.get()));
  std::ostringstream k;
  k << "  <keyframe>\n";
  for (std::size_t g = 0; g < grasps.size(); ++g) {
    const SimGrasp& gr = grasps[g];
    if (gr.grasp.size() != I.hand->postureSize()) continue;
    const SqueezePlan sq = simulationSqueeze(*this, gr);
    const Eigen::VectorXd t = jointTargets(I, sq.pre_grasp);
    placeHand(I, d.get(), gr.T_object_palm * I.T_root_palm, t);
    k << "    <key name=\"grasp " << g << "\" qpos=\"";
    for (int i = 0; i < I.m->nq; ++i) k << (i ? " " : "") << num(d->qpos[i]);
    k << "\" mpos=\"" << num(d->mocap_pos[0]) << ' ' << num(d->mocap_pos[1]) << ' ' << num(d->mocap_pos[2])
      << "\" mquat=\"" << num(d->mocap_quat[0]) << ' ' << num(d->mocap_quat[1]) << ' ' << num(d->mocap_quat[2]) << ' '
      << num(d->mocap_quat[3]) << "\" ctrl=\"";
    const Eigen::VectorXd c = jointTargets(I, sq.posture);
    for (int a = 0; a < I.m->nu; ++a) {
      double v = 0;
      for (std::size_t i = 0; i < I.joints.size(); ++i)
        if (I.joints[i].actuator == a) v = c[static_cast<Eigen::Index>(i)];
      k << (a ? " " : "") << num(v);
    }
    k << "\"/>\n";
  }
  k << "  </keyframe>\n";
  std::string xml = I.xml;
  const auto at = xml.rfind("</mujoco>");
  xml.insert(at, k.str());
  return xml;
}

void saveSimulationPicture(const HandModel& hand, const Mesh& object, const SimResult& result,
                           const std::filesystem::path& path, int tile) {
  Scene scene;
  const int ob = scene.addBody(std::make_shared<const Mesh>(object), result.T_world_object, "object");
  scene.setColor(ob, result.held() ? Vec3(0.35, 0.6, 0.35) : Vec3(0.75, 0.35, 0.3));
  const auto& geo = hand.linkGeometry();
  for (std::size_t l = 0; l < geo.size() && l < result.T_world_link.size(); ++l) {
    const auto& mesh = geo[l].visual ? geo[l].visual : geo[l].collision;
    if (!mesh || mesh->empty()) continue;
    const int b = scene.addBody(mesh, result.T_world_link[l], hand.tree().links()[l].name);
    scene.setColor(b, geo[l].visual_rgb);
  }
  scene.commit();
  savePng(renderViews(scene, standardViews(scene.bounds(), tile)), path);
}

}  // namespace eigengrasp
