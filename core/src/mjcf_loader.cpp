#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/robot_description.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};

std::string nameOf(const mjModel* m, const int* adr, int i, const std::string& fallback) {
  const char* n = m->names + adr[i];
  return (n != nullptr && *n != '\0') ? std::string(n) : fallback + std::to_string(i);
}

Vec3 vec3(const mjtNum* p) { return Vec3(p[0], p[1], p[2]); }
Transform posQuat(const mjtNum* pos, const mjtNum* quat) { return makeTransform(vec3(pos), quat[0], quat[1], quat[2], quat[3]); }

std::shared_ptr<const Mesh> geomMesh(const mjModel* m, int g, std::vector<std::shared_ptr<const Mesh>>& mesh_cache) {
  const mjtNum* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: return std::make_shared<const Mesh>(makeSphere(s[0], 8, 16));
    case mjGEOM_CAPSULE: return std::make_shared<const Mesh>(makeCapsule(s[0], 2.0 * s[1], 16, 4));
    case mjGEOM_ELLIPSOID: return std::make_shared<const Mesh>(makeEllipsoid(vec3(s)));
    case mjGEOM_CYLINDER: return std::make_shared<const Mesh>(makeCylinder(s[0], 2.0 * s[1], 16));
    case mjGEOM_BOX: return std::make_shared<const Mesh>(makeBox(2.0 * vec3(s)));
    case mjGEOM_MESH: {
      const int id = m->geom_dataid[g];
      if (id < 0) return nullptr;
      if (!mesh_cache[id]) {
        std::vector<Vec3> v;
        std::vector<std::array<int, 3>> f;
        for (int i = 0; i < m->mesh_vertnum[id]; ++i) {
          const float* p = m->mesh_vert + 3 * (m->mesh_vertadr[id] + i);
          v.emplace_back(p[0], p[1], p[2]);
        }
        for (int i = 0; i < m->mesh_facenum[id]; ++i) {
          const int* t = m->mesh_face + 3 * (m->mesh_faceadr[id] + i);
          f.push_back({t[0], t[1], t[2]});
        }
        mesh_cache[id] = std::make_shared<const Mesh>(Mesh(std::move(v), std::move(f)));
      }
      return mesh_cache[id];
    }
    default: return nullptr;  // planes and height fields are scenery, not robot links
  }
}

struct Coupling {
  int leader = -1;
  double multiplier = 1.0;
  double offset = 0.0;
};

// The root of a joint's chain of leaders.
int independentOf(const std::vector<Coupling>& coupling, int j) {
  while (coupling[j].leader >= 0) j = coupling[j].leader;
  return j;
}

// Closed chains: each active `connect` equality closes a loop (a four-bar linkage). The loop's joints that
// no actuator drives and no coupling ties (the passive ones) follow the actuated joint of the loop; how is
// MuJoCo's own answer: for 11 values over the driver's range the driver (and whatever follows it) is held
// while the model settles without gravity or contacts under its springs, limits and constraints, and each
// passive joint gets the least-squares line through its settled values (kept within its limits).
void fitClosedChains(mjModel* m, const std::string& where, std::vector<Coupling>& coupling) {
  std::vector<bool> actuated(static_cast<std::size_t>(m->njnt), false);
  for (int a = 0; a < m->nu; ++a) {
    const int id = m->actuator_trnid[2 * a];
    if (m->actuator_trntype[a] == mjTRN_JOINT && id >= 0) actuated[id] = true;
    if (m->actuator_trntype[a] == mjTRN_TENDON && id >= 0)
      for (int w = m->tendon_adr[id]; w < m->tendon_adr[id] + m->tendon_num[id]; ++w)
        if (m->wrap_type[w] == mjWRAP_JOINT) actuated[m->wrap_objid[w]] = true;
  }
  std::vector<int> passive, drivers;
  for (int e = 0; e < m->neq; ++e) {
    if (m->eq_type[e] != mjEQ_CONNECT || !m->eq_active[e]) continue;
    // The joints on the two paths from the bodies up to their common ancestor.
    std::vector<int> up1, up2;
    for (int b = m->eq_obj1id[e]; b > 0; b = m->body_parentid[b]) up1.push_back(b);
    for (int b = m->eq_obj2id[e]; b > 0; b = m->body_parentid[b]) up2.push_back(b);
    std::vector<int> loop_bodies;
    for (int b : up1)
      if (std::find(up2.begin(), up2.end(), b) == up2.end()) loop_bodies.push_back(b);
    for (int b : up2)
      if (std::find(up1.begin(), up1.end(), b) == up1.end()) loop_bodies.push_back(b);
    int driver = -1;
    std::vector<int> loop_passive;
    for (int b : loop_bodies)
      for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
        if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) continue;
        if (actuated[j] || coupling[j].leader >= 0) driver = independentOf(coupling, j);
        else loop_passive.push_back(j);
      }
    if (driver < 0)
      throw Error(ErrorCode::Unsupported, where, "a closed chain (connect constraint " + std::to_string(e) + ") with no actuated joint to follow");
    for (int j : loop_passive)
      if (std::find(passive.begin(), passive.end(), j) == passive.end()) passive.push_back(j), drivers.push_back(driver);
  }
  if (passive.empty()) return;
  // Settle the linkage at each sample of each driver.
  m->opt.gravity[0] = m->opt.gravity[1] = m->opt.gravity[2] = 0.0;
  m->opt.disableflags |= mjDSBL_CONTACT;
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  auto follows = [&](int j, int root) { return independentOf(coupling, j) == root; };
  std::vector<int> done;
  for (std::size_t p = 0; p < passive.size(); ++p) {
    const int root = drivers[p];
    if (std::find(done.begin(), done.end(), root) != done.end()) continue;
    done.push_back(root);
    const double lo = m->jnt_limited[root] ? m->jnt_range[2 * root] : -1.0, hi = m->jnt_limited[root] ? m->jnt_range[2 * root + 1] : 1.0;
    constexpr int kSamples = 11;
    std::vector<double> xs;
    std::vector<std::vector<double>> ys(passive.size());
    for (int s = 0; s < kSamples; ++s) {
      const double v = lo + (hi - lo) * s / (kSamples - 1);
      mj_resetData(m, d.get());
      auto pin = [&] {  // the driver and its followers at v
        for (int j = 0; j < m->njnt; ++j) {
          if (j != root && !(coupling[j].leader >= 0 && follows(j, root))) continue;
          double value = v;
          std::vector<int> chain;
          for (int x = j; x != root; x = coupling[x].leader) chain.push_back(x);
          for (auto it = chain.rbegin(); it != chain.rend(); ++it) value = coupling[*it].multiplier * value + coupling[*it].offset;
          d->qpos[m->jnt_qposadr[j]] = value;
          d->qvel[m->jnt_dofadr[j]] = 0.0;
        }
      };
      pin();
      for (int k = 0; k < 3000; ++k) {
        mj_step(m, d.get());
        pin();
      }
      mj_forward(m, d.get());
      xs.push_back(v);
      for (std::size_t q = 0; q < passive.size(); ++q) ys[q].push_back(d->qpos[m->jnt_qposadr[passive[q]]]);
    }
    for (std::size_t q = 0; q < passive.size(); ++q) {
      if (drivers[q] != root) continue;
      // Least squares y = a x + b.
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      const double n = static_cast<double>(xs.size());
      for (std::size_t i = 0; i < xs.size(); ++i) sx += xs[i], sy += ys[q][i], sxx += xs[i] * xs[i], sxy += xs[i] * ys[q][i];
      const double den = n * sxx - sx * sx;
      const double a = den != 0.0 ? (n * sxy - sx * sy) / den : 0.0, b = (sy - a * sx) / n;
      double b_in = b;
      // The line stays within the follower's limits over the driver's range (the settled values do; the
      // fit could stray a hair past a limit the joint rests on).
      const int j = passive[q];
      if (m->jnt_limited[j]) {
        const double y_lo = a * lo + b, y_hi = a * hi + b;
        const double top = std::max(y_lo, y_hi), bottom = std::min(y_lo, y_hi);
        if (top > m->jnt_range[2 * j + 1]) b_in -= top - m->jnt_range[2 * j + 1];
        else if (bottom < m->jnt_range[2 * j]) b_in += m->jnt_range[2 * j] - bottom;
      }
      coupling[j] = {root, a, b_in};
    }
  }
}

}  // namespace

KinematicTree loadMjcf(const fs::path& path) {
  const std::string where = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(ErrorCode::FileNotFound, where, "no such MJCF file");
  char err[1024] = {0};
  std::unique_ptr<mjModel, ModelDeleter> model(mj_loadXML(path.c_str(), nullptr, err, sizeof(err)));
  if (!model) {
    std::string why(err);
    for (auto& c : why)
      if (c == '\n') c = ' ';
    throw Error(ErrorCode::ParseError, where, "MuJoCo could not load it: " + why);
  }
  mjModel* m = model.get();
  KinematicTree tree;
  std::vector<std::shared_ptr<const Mesh>> mesh_cache(static_cast<std::size_t>(m->nmesh));
  std::vector<int> body_link(static_cast<std::size_t>(m->nbody), -1);
  std::vector<std::string> joint_names(static_cast<std::size_t>(m->njnt));
  for (int j = 0; j < m->njnt; ++j) joint_names[j] = nameOf(m, m->name_jntadr, j, "joint");

  // Couplings: joint equality constraints (q1 = c0 + c1·q2) and two-joint fixed tendons (c1·q1 = c2·q2).
  std::vector<Coupling> coupling(static_cast<std::size_t>(m->njnt));
  // A coupling that would close a cycle of followers restates one already read (a linkage's tendon that
  // splits the actuator between two joints an equality already ties): it is skipped.
  auto couple = [&](int follower, int leader, double multiplier, double offset) {
    if (follower < 0 || leader < 0 || follower == leader || coupling[follower].leader >= 0) return;
    for (int x = leader; x >= 0; x = coupling[x].leader)
      if (x == follower) return;
    coupling[follower] = {leader, multiplier, offset};
  };
  for (int e = 0; e < m->neq; ++e) {
    if (m->eq_type[e] != mjEQ_JOINT || !m->eq_active[e] || m->eq_obj2id[e] < 0) continue;
    const mjtNum* c = m->eq_data + mjNEQDATA * e;
    couple(m->eq_obj1id[e], m->eq_obj2id[e], c[1], c[0]);
  }
  for (int t = 0; t < m->ntendon; ++t) {
    if (m->tendon_num[t] != 2) continue;
    const int a = m->tendon_adr[t];
    if (m->wrap_type[a] != mjWRAP_JOINT || m->wrap_type[a + 1] != mjWRAP_JOINT) continue;
    const double c1 = m->wrap_prm[a], c2 = m->wrap_prm[a + 1];
    // The second joint follows the first: an actuated sum tendon splits its travel by the coefficients.
    if (c2 != 0.0) couple(m->wrap_objid[a + 1], m->wrap_objid[a], c1 / c2, 0.0);
  }
  fitClosedChains(model.get(), where, coupling);

  for (int b = 0; b < m->nbody; ++b) {
    const std::string body_name = b == 0 ? "world" : nameOf(m, m->name_bodyadr, b, "body");
    Link L;
    L.name = body_name;
    for (int g = m->body_geomadr[b]; g >= 0 && g < m->body_geomadr[b] + m->body_geomnum[b]; ++g) {
      Geometry geo;
      geo.mesh = geomMesh(m, g, mesh_cache);
      if (!geo.mesh) continue;
      geo.T_link_geometry = posQuat(m->geom_pos + 3 * g, m->geom_quat + 4 * g);
      const float* rgba = m->geom_matid[g] >= 0 ? m->mat_rgba + 4 * m->geom_matid[g] : m->geom_rgba + 4 * g;
      geo.rgb = Vec3(rgba[0], rgba[1], rgba[2]);
      const bool collides = (m->geom_contype[g] | m->geom_conaffinity[g]) != 0;
      (collides ? L.collisions : L.visuals).push_back(std::move(geo));
    }
    if (b == 0) {
      body_link[0] = tree.addLink(std::move(L));
      continue;
    }
    // A body with k joints becomes a chain of k joints; MuJoCo applies them in order in the body frame.
    int parent = body_link[m->body_parentid[b]];
    Transform T_parent_body = posQuat(m->body_pos + 3 * b, m->body_quat + 4 * b);
    std::vector<int> moving;
    for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      if (m->jnt_type[j] == mjJNT_FREE) continue;  // the hand's pose is set by the planner, not by a free joint
      if (m->jnt_type[j] == mjJNT_BALL)
        throw Error(ErrorCode::Unsupported, where, "joint '" + joint_names[j] + "' is a ball joint, which is not supported");
      moving.push_back(j);
    }
    if (moving.empty()) {
      Joint J;
      J.name = body_name + "_fixed";
      J.type = JointType::Fixed;
      J.parent_link = parent;
      J.T_parent_joint = T_parent_body;
      const int child = tree.addLink(std::move(L));
      J.child_link = child;
      tree.addJoint(std::move(J));
      body_link[b] = child;
      continue;
    }
    for (std::size_t k = 0; k < moving.size(); ++k) {
      const int j = moving[k];
      Joint J;
      J.name = joint_names[j];
      J.type = m->jnt_type[j] == mjJNT_HINGE ? JointType::Revolute : JointType::Prismatic;
      J.parent_link = parent;
      const Vec3 anchor = vec3(m->jnt_pos + 3 * j);
      J.T_parent_joint = (k == 0 ? T_parent_body : Transform::Identity()) * Transform(Eigen::Translation3d(anchor));
      J.T_joint_child = Transform(Eigen::Translation3d(-anchor));
      J.axis = vec3(m->jnt_axis + 3 * j);
      if (coupling[j].leader >= 0) {
        J.mimic_joint = joint_names[coupling[j].leader];
        J.multiplier = coupling[j].multiplier;
        J.offset = coupling[j].offset;
      }
      if (m->jnt_limited[j]) {
        J.lower = m->jnt_range[2 * j];
        J.upper = m->jnt_range[2 * j + 1];
      } else {
        J.lower = J.type == JointType::Revolute ? -std::numbers::pi : -1.0;
        J.upper = -J.lower;
      }
      Link part;
      part.name = k + 1 == moving.size() ? body_name : body_name + "_" + J.name;
      if (k + 1 == moving.size()) part = std::move(L);
      const int child = tree.addLink(std::move(part));
      J.child_link = child;
      tree.addJoint(std::move(J));
      parent = child;
    }
    body_link[b] = parent;
  }

  tree.finalize(where);
  return tree;
}

}  // namespace eigengrasp
