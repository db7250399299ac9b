#include "eigengrasp/hand/hand_model.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <thread>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/robot_description.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxSamplesPerLink = 160;
constexpr std::size_t kClusterSize = 32;
// auto_grasp.cpp orders a link's clusters in a fixed array of 64.
static_assert((kMaxSamplesPerLink + kClusterSize - 1) / kClusterSize <= 64);

// Reads YAML with errors that name the file and the key path.
struct YamlReader {
  std::string file;

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw Error(ErrorCode::ParseError, file, key + ": " + problem);
  }
  YAML::Node require(const YAML::Node& node, const std::string& key, const std::string& path) const {
    if (!node.IsMap() || !node[key]) fail(path.empty() ? key : path + "." + key, "missing");
    return node[key];
  }
  double number(const YAML::Node& node, const std::string& path) const {
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(path, "expected a number");
    }
    if (!std::isfinite(v)) throw Error(ErrorCode::InvalidArgument, file, path + ": value is not finite");
    return v;
  }
  std::string text(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(path, "expected a string");
    return node.as<std::string>();
  }
  Vec3 vec3(const YAML::Node& node, const std::string& path) const {
    if (!node.IsSequence() || node.size() != 3) fail(path, "expected [x, y, z]");
    return Vec3(number(node[0], path + "[0]"), number(node[1], path + "[1]"), number(node[2], path + "[2]"));
  }
  // A per-joint vector given as a list (in posture order) or a map {joint: value} (missing = 0).
  Eigen::VectorXd jointVector(const YAML::Node& node, const std::vector<std::string>& joints,
                              const std::string& path) const {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(joints.size()));
    if (node.IsSequence()) {
      if (node.size() != joints.size())
        throw Error(ErrorCode::InvalidArgument, file,
                    path + ": has " + std::to_string(node.size()) + " values, the hand has " +
                        std::to_string(joints.size()) + " posture joints");
      for (std::size_t i = 0; i < joints.size(); ++i)
        out[static_cast<Eigen::Index>(i)] = number(node[i], path + "[" + std::to_string(i) + "]");
      return out;
    }
    if (!node.IsMap()) fail(path, "expected a list or a map of joint values");
    for (const auto& kv : node) {
      const std::string joint = kv.first.as<std::string>();
      const auto it = std::find(joints.begin(), joints.end(), joint);
      if (it == joints.end()) throw Error(ErrorCode::InvalidArgument, file, path + ": unknown joint '" + joint + "'");
      out[it - joints.begin()] = number(kv.second, path + "." + joint);
    }
    return out;
  }
};

std::shared_ptr<const Mesh> merge(const std::vector<Geometry>& shapes) {
  if (shapes.empty()) return nullptr;
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> faces;
  for (const auto& g : shapes) {
    const int base = static_cast<int>(vertices.size());
    for (const auto& v : g.mesh->vertices()) vertices.push_back(g.T_link_geometry * v);
    for (const auto& f : g.mesh->faces()) faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  }
  return std::make_shared<const Mesh>(Mesh(std::move(vertices), std::move(faces)));  // derived quantities once
}

// Points on a surface: every triangle is split at the midpoint of its longest edge until no edge is longer
// than the spacing; the pieces' corners are the points. The spacing starts at 2 mm (the contact distance)
// and grows until the points number at most kMaxDensePoints (or the mesh's own edges are shorter).
constexpr std::size_t kMaxDensePoints = 4000;

struct SurfaceSamples {
  std::vector<Vec3> points;
  double piece_edge = 0.0;  // longest edge of any piece: every surface point is this close to a point
};

SurfaceSamples sampleSurface(const Mesh& mesh) {
  const auto& v = mesh.vertices();
  double longest = 0.0;
  for (const auto& f : mesh.faces())
    for (int k = 0; k < 3; ++k) longest = std::max(longest, (v[f[k]] - v[f[(k + 1) % 3]]).norm());
  SurfaceSamples out;
  for (double h = 0.002;; h *= 1.5) {
    const double spacing = std::min(h, longest);
    out.points.clear();
    out.piece_edge = 0.0;
    std::vector<std::array<Vec3, 3>> stack;
    bool too_many = false;
    for (const auto& f : mesh.faces()) {
      stack.push_back({v[f[0]], v[f[1]], v[f[2]]});
      while (!stack.empty() && !too_many) {
        const std::array<Vec3, 3> t = stack.back();
        stack.pop_back();
        int e = 0;
        double len = 0.0;
        for (int k = 0; k < 3; ++k) {
          const double l = (t[k] - t[(k + 1) % 3]).norm();
          if (l > len) len = l, e = k;
        }
        if (len <= spacing * (1.0 + 1e-9)) {
          out.points.insert(out.points.end(), t.begin(), t.end());
          out.piece_edge = std::max(out.piece_edge, len);
          too_many = out.points.size() > 6 * kMaxDensePoints && spacing < longest;
          continue;
        }
        const Vec3 m = 0.5 * (t[e] + t[(e + 1) % 3]);
        const Vec3& opposite = t[(e + 2) % 3];
        stack.push_back({t[e], m, opposite});
        stack.push_back({m, t[(e + 1) % 3], opposite});
      }
      if (too_many) break;
    }
    if (too_many) continue;
    // Shared corners appear once per piece: keep one of each (on a 0.1 µm grid, as a midpoint computed
    // from either side of a shared edge can differ by rounding).
    using Key = std::array<long long, 3>;
    std::vector<std::pair<Key, Vec3>> keyed;
    keyed.reserve(out.points.size());
    for (const auto& p : out.points)
      keyed.push_back({Key{std::llround(p.x() * 1e7), std::llround(p.y() * 1e7), std::llround(p.z() * 1e7)}, p});
    std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    out.points.clear();
    for (std::size_t i = 0; i < keyed.size(); ++i)
      if (i == 0 || keyed[i].first != keyed[i - 1].first) out.points.push_back(keyed[i].second);
    if (out.points.size() <= kMaxDensePoints || spacing >= longest) return out;
  }
}

// At most n of the points, spread evenly (farthest-point sampling from the first point; deterministic),
// and how far the farthest of the points lies from its nearest chosen one (the sampling's last distances
// are every point's to the chosen set: measuring it again took as long as the sampling).
std::vector<Vec3> farthestPointSubset(const std::vector<Vec3>& points, std::size_t n, double& farthest) {
  farthest = 0.0;
  if (points.size() <= n) return points;
  std::vector<Vec3> out;
  std::vector<double> d(points.size(), std::numeric_limits<double>::infinity());
  std::size_t next = 0;
  double best = 0.0;
  while (out.size() < n) {
    const Vec3 current = points[next];
    out.push_back(current);
    best = -1.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      d[i] = std::min(d[i], (points[i] - current).squaredNorm());
      if (d[i] > best) best = d[i], next = i;
    }
  }
  farthest = std::sqrt(best);
  return out;
}

LinkGeometry buildLinkGeometry(const Link& link) {
  LinkGeometry g;
  g.collision = merge(link.collisions.empty() ? link.visuals : link.collisions);
  g.visual = merge(link.visuals.empty() ? link.collisions : link.visuals);
  if (!link.visuals.empty()) g.visual_rgb = link.visuals.front().rgb;
  if (!g.collision) return g;
  const auto& v = g.collision->vertices();
  const SurfaceSamples dense = sampleSurface(*g.collision);
  double farthest = 0.0;  // every dense point lies within this of a sample
  g.samples = farthestPointSubset(dense.points, kMaxSamplesPerLink, farthest);
  const Bounds b = g.collision->bounds();
  g.sphere_center = b.center();
  for (const auto& p : v) g.sphere_radius = std::max(g.sphere_radius, (p - g.sphere_center).norm());
  // Clusters of ~kClusterSize samples in slabs along the longest axis, each with its bounding sphere, so a
  // distance query skips the samples of clusters that cannot be nearest.
  Eigen::Index axis;
  b.size().maxCoeff(&axis);
  std::sort(g.samples.begin(), g.samples.end(), [axis](const Vec3& a, const Vec3& c) { return a[axis] < c[axis]; });
  for (std::size_t start = 0; start < g.samples.size(); start += kClusterSize) {
    const std::size_t end = std::min(g.samples.size(), start + kClusterSize);
    Vec3 c = Vec3::Zero();
    for (std::size_t i = start; i < end; ++i) c += g.samples[i];
    c /= static_cast<double>(end - start);
    double r = 0.0;
    for (std::size_t i = start; i < end; ++i) r = std::max(r, (g.samples[i] - c).norm());
    g.cluster_center.push_back(c);
    g.cluster_radius.push_back(r);
    g.cluster_begin.push_back(static_cast<int>(start));
  }
  g.cluster_begin.push_back(static_cast<int>(g.samples.size()));
  // Every surface point lies within its piece's longest edge of a dense point, and every dense point
  // within `farthest` of a sample.
  g.cover_radius = farthest + dense.piece_edge;
  return g;
}

}  // namespace

HandModel HandModel::load(const fs::path& yaml_path) {
  return internal::guarded(yaml_path, [&] { return loadChecked(yaml_path); });
}

HandModel HandModel::loadChecked(const fs::path& yaml_path) {
  using internal::requireKnownKeys;
  const std::string file = yaml_path.string();
  std::error_code ec;
  if (!fs::is_regular_file(yaml_path, ec)) throw Error(ErrorCode::FileNotFound, file, "no such hand file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::ParseError, file,
                "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const YamlReader y{file};
  if (!root.IsMap()) y.fail("(root)", "expected a map");
  requireKnownKeys(root, file, "",
                   {"name", "description", "palm_link", "approach", "posture_joints", "eigengrasps", "closing",
                    "virtual_contacts", "soft_contacts"});

  HandModel h;
  h.source_ = yaml_path;
  h.name_ = y.text(y.require(root, "name", ""), "name");
  const fs::path description = yaml_path.parent_path() / y.text(y.require(root, "description", ""), "description");
  try {
    h.tree_ = loadRobotDescription(description);
  } catch (const Error& e) {
    throw Error(e.code(), file, std::string("description: ") + e.what());
  }

  const std::string palm = y.text(y.require(root, "palm_link", ""), "palm_link");
  h.palm_link_ = h.tree_.linkIndex(palm);
  if (h.palm_link_ < 0) throw Error(ErrorCode::InvalidArgument, file, "palm_link: unknown link '" + palm + "'");

  const YAML::Node approach = y.require(root, "approach", "");
  requireKnownKeys(approach, file, "approach", {"origin", "direction"});
  const Vec3 a_origin = y.vec3(y.require(approach, "origin", "approach"), "approach.origin");
  const Vec3 a_dir = y.vec3(y.require(approach, "direction", "approach"), "approach.direction");
  if (a_dir.norm() < 1e-9) throw Error(ErrorCode::InvalidArgument, file, "approach.direction: zero vector");
  h.T_palm_approach_ = frameFromZAxis(a_origin, a_dir);

  // Posture joints: the listed ones, or every independent DOF.
  if (root["posture_joints"]) {
    const YAML::Node pj = root["posture_joints"];
    if (!pj.IsSequence() || pj.size() == 0) y.fail("posture_joints", "expected a non-empty list of joint names");
    for (std::size_t i = 0; i < pj.size(); ++i) {
      const std::string name = y.text(pj[i], "posture_joints[" + std::to_string(i) + "]");
      const int dof = h.tree_.dofIndex(name);
      if (dof < 0)
        throw Error(ErrorCode::InvalidArgument, file,
                    "posture_joints: '" + name + "' is not an independent joint of " + description.filename().string());
      h.posture_joints_.push_back(name);
      h.posture_dofs_.push_back(dof);
    }
  } else {
    for (int d = 0; d < h.tree_.numDofs(); ++d) {
      h.posture_joints_.push_back(h.tree_.dofName(d));
      h.posture_dofs_.push_back(d);
    }
  }
  h.rest_q_ = h.tree_.clamp(Eigen::VectorXd::Zero(h.tree_.numDofs()));

  // Eigengrasps.
  YAML::Node eg = y.require(root, "eigengrasps", "");
  if (eg.IsScalar()) {  // eigengrasps: <file>, e.g. the output of `eigengrasp pca`
    const fs::path eg_path = yaml_path.parent_path() / internal::text(eg, file, "eigengrasps");
    if (!fs::is_regular_file(eg_path, ec))
      throw Error(ErrorCode::FileNotFound, file, "eigengrasps: no such file " + eg_path.string());
    try {
      eg = YAML::LoadFile(eg_path.string());
    } catch (const YAML::Exception& e) {
      throw Error(ErrorCode::ParseError, eg_path.string(),
                  "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
  }
  requireKnownKeys(eg, file, "eigengrasps", {"origin", "components", "normalize"});
  const Eigen::VectorXd origin =
      y.jointVector(y.require(eg, "origin", "eigengrasps"), h.posture_joints_, "eigengrasps.origin");
  const YAML::Node comps = y.require(eg, "components", "eigengrasps");
  if (!comps.IsSequence() || comps.size() == 0) y.fail("eigengrasps.components", "expected a non-empty list");
  const auto b = static_cast<Eigen::Index>(comps.size());
  Eigen::MatrixXd E(b, h.postureSize());
  Eigen::VectorXd lo(b), hi(b), ev(b);
  std::vector<std::string> names;
  for (Eigen::Index i = 0; i < b; ++i) {
    const std::string path = "eigengrasps.components[" + std::to_string(i) + "]";
    const YAML::Node c = comps[static_cast<std::size_t>(i)];
    requireKnownKeys(c, file, path, {"name", "eigenvalue", "variance_explained", "range", "values"});
    E.row(i) = y.jointVector(y.require(c, "values", path), h.posture_joints_, path + ".values").transpose();
    names.push_back(c["name"] ? y.text(c["name"], path + ".name") : "EG" + std::to_string(i + 1));
    ev[i] = c["eigenvalue"] ? y.number(c["eigenvalue"], path + ".eigenvalue") : 1.0;
    const YAML::Node range = y.require(c, "range", path);
    if (!range.IsSequence() || range.size() != 2) y.fail(path + ".range", "expected [min, max]");
    lo[i] = y.number(range[0], path + ".range[0]");
    hi[i] = y.number(range[1], path + ".range[1]");
  }
  try {
    h.subspace_ = EigengraspSubspace(E, origin, lo, hi, names, ev);
    if (eg["normalize"] && internal::boolean(eg["normalize"], file, "eigengrasps.normalize"))
      h.subspace_ = h.subspace_.normalized();
  } catch (const Error& e) {
    throw Error(ErrorCode::InvalidArgument, file, e.what());
  }

  h.closing_ = y.jointVector(y.require(root, "closing", ""), h.posture_joints_, "closing");
  if (h.closing_.isZero()) throw Error(ErrorCode::InvalidArgument, file, "closing: every joint velocity is zero");

  // Soft contacts: {torsional_friction: γ (m), links: [...] (default: every link)}.
  h.link_torsion_.assign(h.tree_.links().size(), 0.0);
  if (const YAML::Node sc = root["soft_contacts"]) {
    if (!sc.IsMap()) y.fail("soft_contacts", "expected a map {torsional_friction, links}");
    requireKnownKeys(sc, file, "soft_contacts", {"torsional_friction", "links"});
    const double gamma =
        y.number(y.require(sc, "torsional_friction", "soft_contacts"), "soft_contacts.torsional_friction");
    if (!(gamma >= 0.0) || gamma > 0.1)
      throw Error(ErrorCode::InvalidArgument, file,
                  "soft_contacts.torsional_friction: expected a length in [0, 0.1] m");
    if (const YAML::Node ls = sc["links"]) {
      if (!ls.IsSequence()) y.fail("soft_contacts.links", "expected a list of link names");
      for (std::size_t i = 0; i < ls.size(); ++i) {
        const std::string name = y.text(ls[i], "soft_contacts.links[" + std::to_string(i) + "]");
        const int l = h.tree_.linkIndex(name);
        if (l < 0)
          throw Error(ErrorCode::InvalidArgument, file,
                      "soft_contacts.links[" + std::to_string(i) + "]: unknown link '" + name + "'");
        h.link_torsion_[static_cast<std::size_t>(l)] = gamma;
      }
    } else {
      std::fill(h.link_torsion_.begin(), h.link_torsion_.end(), gamma);
    }
  }

  if (root["virtual_contacts"]) {
    const YAML::Node vcs = root["virtual_contacts"];
    if (!vcs.IsSequence()) y.fail("virtual_contacts", "expected a list");
    for (std::size_t i = 0; i < vcs.size(); ++i) {
      const std::string path = "virtual_contacts[" + std::to_string(i) + "]";
      VirtualContact vc;
      requireKnownKeys(vcs[i], file, path, {"link", "position", "normal", "mu", "edges"});
      const std::string link = y.text(y.require(vcs[i], "link", path), path + ".link");
      vc.link = h.tree_.linkIndex(link);
      if (vc.link < 0) throw Error(ErrorCode::InvalidArgument, file, path + ".link: unknown link '" + link + "'");
      vc.position = y.vec3(y.require(vcs[i], "position", path), path + ".position");
      vc.normal = y.vec3(y.require(vcs[i], "normal", path), path + ".normal");
      if (vc.normal.norm() < 1e-9) throw Error(ErrorCode::InvalidArgument, file, path + ".normal: zero vector");
      vc.normal.normalize();
      vc.mu = vcs[i]["mu"] ? y.number(vcs[i]["mu"], path + ".mu") : 0.5;
      if (vc.mu < 0.0) throw Error(ErrorCode::InvalidArgument, file, path + ".mu: friction must be ≥ 0");
      if (vcs[i]["edges"])
        vc.cone_edges = static_cast<int>(internal::integerIn(vcs[i]["edges"], file, path + ".edges", 3, 64));
      vc.torsion = h.link_torsion_[static_cast<std::size_t>(vc.link)];
      h.contacts_.push_back(vc);
    }
  }
  // Each link's geometry is independent of the others': two threads (the machine's two cores) share them.
  const auto& links = h.tree_.links();
  h.link_geometry_.resize(links.size());
  std::atomic<std::size_t> next{0};
  std::exception_ptr failed[2];
  auto build = [&](int who) {
    try {
      for (std::size_t l; (l = next.fetch_add(1)) < links.size();) h.link_geometry_[l] = buildLinkGeometry(links[l]);
    } catch (...) {
      failed[who] = std::current_exception();
      next = links.size();
    }
  };
  std::thread helper(build, 1);
  build(0);
  helper.join();
  for (const auto& e : failed)
    if (e) std::rethrow_exception(e);
  h.findJawPairs();
  return h;
}

void HandModel::findJawPairs() {
  jaw_pairs_.clear();
  const Eigen::VectorXd v = treeClosingDirection();
  KinematicData kd = tree_.makeData();
  tree_.forwardKinematics(treeConfiguration(openPosture()), kd);
  const Transform T_palm_root = kd.T_root_link[static_cast<std::size_t>(palm_link_)].inverse(Eigen::Isometry);
  auto inPalm = [&](const VirtualContact& vc, Vec3& p, Vec3& n) {
    const Transform T = T_palm_root * kd.T_root_link[static_cast<std::size_t>(vc.link)];
    p = T * vc.position;
    n = T.linear() * vc.normal;
  };
  for (std::size_t a = 0; a < contacts_.size(); ++a)
    for (std::size_t b = a + 1; b < contacts_.size(); ++b) {
      const int la = contacts_[a].link, lb = contacts_[b].link;
      if (tree_.isAncestor(la, lb) || tree_.isAncestor(lb, la)) continue;
      const auto& da = tree_.dofsMovingLink(la);
      const auto& db = tree_.dofsMovingLink(lb);
      int dof = -1;
      for (int d : da)
        if (v[d] != 0.0 && std::find(db.begin(), db.end(), d) != db.end()) dof = d;
      if (dof < 0) continue;
      Vec3 pa, na, pb, nb;
      inPalm(contacts_[a], pa, na);
      inPalm(contacts_[b], pb, nb);
      if (na.dot(nb) > -0.7 || (pb - pa).norm() < 1e-6) continue;
      JawPair jp;
      jp.contact_a = static_cast<int>(a);
      jp.contact_b = static_cast<int>(b);
      jp.dof = dof;
      jp.axis = (pb - pa).normalized();
      jp.opening = (pb - pa).norm();
      jp.center = 0.5 * (pa + pb);
      jaw_pairs_.push_back(jp);
    }
}

double HandModel::linkTorsion(int link) const {
  return link >= 0 && link < static_cast<int>(link_torsion_.size()) ? link_torsion_[static_cast<std::size_t>(link)]
                                                                    : 0.0;
}

bool HandModel::hasSoftContacts() const {
  return std::any_of(link_torsion_.begin(), link_torsion_.end(), [](double g) { return g > 0.0; });
}

Transform HandModel::T_palm_root(const Eigen::VectorXd& tree_configuration) const {
  KinematicData kd = tree_.makeData();
  tree_.forwardKinematics(tree_configuration, kd);
  return kd.T_root_link[static_cast<std::size_t>(palm_link_)].inverse(Eigen::Isometry);
}

Eigen::VectorXd HandModel::treeConfiguration(const Eigen::VectorXd& posture) const {
  if (posture.size() != postureSize())
    throw Error(
        ErrorCode::InvalidArgument, name_,
        "expected a posture of " + std::to_string(postureSize()) + " joints, got " + std::to_string(posture.size()));
  if (!posture.allFinite()) throw Error(ErrorCode::InvalidArgument, name_, "posture contains NaN or infinite values");
  Eigen::VectorXd q = rest_q_;
  for (int i = 0; i < postureSize(); ++i) q[posture_dofs_[i]] = posture[i];
  return tree_.clamp(q);
}

Eigen::VectorXd HandModel::postureFromAmplitudes(const Eigen::VectorXd& a) const {
  if (!a.allFinite()) throw Error(ErrorCode::InvalidArgument, name_, "amplitudes contain NaN or infinite values");
  return postureOf(treeConfiguration(subspace_.posture(a)));
}

Eigen::VectorXd HandModel::postureOf(const Eigen::VectorXd& q) const {
  Eigen::VectorXd p(postureSize());
  for (int i = 0; i < postureSize(); ++i) p[i] = q[posture_dofs_[i]];
  return p;
}

Eigen::VectorXd HandModel::openPosture() const {
  Eigen::VectorXd p = postureOf(treeConfiguration(subspace_.origin()));
  const Eigen::VectorXd lo = tree_.lowerLimits(), hi = tree_.upperLimits();
  for (int i = 0; i < postureSize(); ++i) {
    if (closing_[i] > 0.0) p[i] = lo[posture_dofs_[i]];
    if (closing_[i] < 0.0) p[i] = hi[posture_dofs_[i]];
  }
  return p;
}

Eigen::VectorXd HandModel::treeClosingDirection() const {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(tree_.numDofs());
  for (int i = 0; i < postureSize(); ++i) v[posture_dofs_[i]] = closing_[i];
  return v;
}

}  // namespace eigengrasp
