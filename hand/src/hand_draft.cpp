#include "eigengrasp/hand/hand_draft.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/robot_description.hpp"

namespace eigengrasp {

namespace {

namespace fs = std::filesystem;

std::string num(double v) {
  if (std::abs(v) < 5e-7) return "0";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
std::string vec3(const Vec3& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
}

bool hasGeometry(const Link& l) {
  return std::any_of(l.collisions.begin(), l.collisions.end(),
                     [](const Geometry& g) { return g.mesh && g.mesh->numVertices() > 0; });
}

// A link's collision vertices in its own frame.
std::vector<Vec3> linkPoints(const Link& l) {
  std::vector<Vec3> out;
  for (const Geometry& g : l.collisions)
    if (g.mesh)
      for (const Vec3& v : g.mesh->vertices()) out.push_back(g.T_link_geometry * v);
  return out;
}

Vec3 centroid(const std::vector<Vec3>& pts) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : pts) c += p;
  return pts.empty() ? c : Vec3(c / static_cast<double>(pts.size()));
}

}  // namespace

HandDraft draftHand(const fs::path& description, const fs::path& out_dir, const HandDraftOptions& o) {
  const std::string file = description.string();
  const KinematicTree tree = loadRobotDescription(description);
  const auto& links = tree.links();
  const auto& joints = tree.joints();
  const int nl = static_cast<int>(links.size());
  HandDraft d;
  d.name = o.name.empty() ? description.stem().string() : o.name;

  auto parentLink = [&](int l) { return tree.parentLink(l); };
  auto ancestors = [&](int l) {  // l, its parent, … the root
    std::vector<int> a;
    for (int x = l; x >= 0; x = parentLink(x)) a.push_back(x);
    return a;
  };
  std::vector<int> children(static_cast<std::size_t>(nl), 0);
  for (const Joint& j : joints) ++children[static_cast<std::size_t>(j.parent_link)];

  // Fingertips: for each leaf, the deepest link with collision geometry on its way up, below a movable joint.
  std::vector<int> tips;
  for (int l = 0; l < nl; ++l) {
    if (children[static_cast<std::size_t>(l)] != 0) continue;
    for (int x = l; x >= 0; x = parentLink(x)) {
      if (!hasGeometry(links[static_cast<std::size_t>(x)])) continue;
      if (!tree.dofsMovingLink(x).empty() && std::find(tips.begin(), tips.end(), x) == tips.end()) tips.push_back(x);
      break;
    }
  }
  // The palm: given, or the deepest common ancestor of the tips.
  int palm = -1;
  if (!o.palm.empty()) {
    palm = tree.linkIndex(o.palm);
    if (palm < 0) throw Error(ErrorCode::InvalidArgument, file, "--palm: no link '" + o.palm + "'");
  } else {
    if (tips.size() < 2)
      throw Error(ErrorCode::InvalidArgument, file,
                  "found " + std::to_string(tips.size()) +
                      " fingertip(s): a hand needs two or more links with geometry at the ends of movable chains");
    std::vector<int> common = ancestors(tips[0]);
    for (std::size_t t = 1; t < tips.size(); ++t) {
      const std::vector<int> a = ancestors(tips[t]);
      std::erase_if(common, [&](int x) { return std::find(a.begin(), a.end(), x) == a.end(); });
    }
    if (common.empty()) throw Error(ErrorCode::InvalidArgument, file, "the fingertips share no ancestor");
    palm = common.front();  // the deepest
    // A palm without geometry (a frame): take the nearest ancestor that has some.
    for (int x = palm; x >= 0; x = parentLink(x))
      if (hasGeometry(links[static_cast<std::size_t>(x)])) {
        palm = x;
        break;
      }
  }
  std::erase_if(tips, [&](int t) { return t == palm || !tree.isAncestor(palm, t); });
  // A linkage's inner bar (a closed chain's coupler, a leaf once the loop is cut) moves with the same DOFs
  // as a fingertip well beyond it: not a finger.
  {
    KinematicData rest = tree.makeData();
    tree.forwardKinematics(tree.clamp(Eigen::VectorXd::Zero(tree.numDofs())), rest);
    auto at = [&](int l) {
      return Vec3(rest.T_root_link[static_cast<std::size_t>(l)] *
                  centroid(linkPoints(links[static_cast<std::size_t>(l)])));
    };
    const Vec3 p0 = rest.T_root_link[static_cast<std::size_t>(palm)].translation();
    const std::vector<int> all = tips;
    std::erase_if(tips, [&](int t) {
      return std::any_of(all.begin(), all.end(), [&](int u) {
        return u != t && tree.dofsMovingLink(u) == tree.dofsMovingLink(t) &&
               (at(u) - p0).norm() > 1.3 * (at(t) - p0).norm();
      });
    });
  }
  if (tips.size() < 2)
    throw Error(ErrorCode::InvalidArgument, file,
                "fewer than two fingertips below the palm '" + links[static_cast<std::size_t>(palm)].name + "'");
  d.palm = links[static_cast<std::size_t>(palm)].name;

  // Posture joints: the independent DOFs below the palm (not a wrist or an arm above it).
  const auto& palm_dofs = tree.dofsMovingLink(palm);
  std::vector<int> dofs;
  for (int k = 0; k < tree.numDofs(); ++k)
    if (std::find(palm_dofs.begin(), palm_dofs.end(), k) == palm_dofs.end()) dofs.push_back(k);
  if (dofs.empty()) throw Error(ErrorCode::InvalidArgument, file, "no movable joint below the palm '" + d.palm + "'");

  const Eigen::VectorXd lo = tree.lowerLimits(), hi = tree.upperLimits();
  const Eigen::VectorXd q0 = tree.clamp(Eigen::VectorXd::Zero(tree.numDofs()));
  KinematicData kd = tree.makeData();
  auto fk = [&](const Eigen::VectorXd& q) {
    tree.forwardKinematics(q, kd);
    const Transform T_palm_root = kd.T_root_link[static_cast<std::size_t>(palm)].inverse(Eigen::Isometry);
    std::vector<Transform> T(static_cast<std::size_t>(nl));
    for (int l = 0; l < nl; ++l)
      T[static_cast<std::size_t>(l)] = T_palm_root * kd.T_root_link[static_cast<std::size_t>(l)];
    return T;
  };
  std::vector<Vec3> tip_local(tips.size());
  for (std::size_t t = 0; t < tips.size(); ++t)
    tip_local[t] = centroid(linkPoints(links[static_cast<std::size_t>(tips[t])]));
  auto tipPositions = [&](const Eigen::VectorXd& q) {
    const auto T = fk(q);
    std::vector<Vec3> p(tips.size());
    for (std::size_t t = 0; t < tips.size(); ++t) p[t] = T[static_cast<std::size_t>(tips[t])] * tip_local[t];
    return p;
  };
  const std::vector<Vec3> tip0 = tipPositions(q0);
  const std::vector<Vec3> palm_pts = linkPoints(links[static_cast<std::size_t>(palm)]);
  const Vec3 palm_c = palm_pts.empty() ? Vec3::Zero() : centroid(palm_pts);
  const Vec3 tips_c = centroid(tip0);

  // The tip each DOF moves (the first tip below it), and the DOF's motion of that tip.
  auto tipOf = [&](int dof) {
    for (std::size_t t = 0; t < tips.size(); ++t) {
      const auto& m = tree.dofsMovingLink(tips[t]);
      if (std::find(m.begin(), m.end(), dof) != m.end()) return static_cast<int>(t);
    }
    return -1;
  };
  auto tipMotionFrom = [&](const Eigen::VectorXd& base, int dof, double at, double delta,
                           int tip = -1) {  // a tip's displacement, dof at `at` moved by delta
    Eigen::VectorXd a = base, b = base;
    a[dof] = at;
    b[dof] = std::clamp(at + delta, lo[dof], hi[dof]);
    const int t = tip >= 0 ? tip : tipOf(dof);
    if (t < 0) return Vec3(Vec3::Zero());
    return Vec3(tipPositions(b)[static_cast<std::size_t>(t)] - tipPositions(a)[static_cast<std::size_t>(t)]);
  };
  auto tipMotion = [&](int dof, double at, double delta, int tip = -1) {
    return tipMotionFrom(q0, dof, at, delta, tip);
  };

  // The approach: the palm's inner normal.
  Vec3 n;
  bool jaws_meet = false;  // the fingers close towards each other: the grasp centre is between them
  if (o.approach) {
    if (!(o.approach->norm() > 1e-9) || !o.approach->allFinite())
      throw Error(ErrorCode::InvalidArgument, file, "--approach: a finite, non-zero direction");
    n = o.approach->normalized();
  } else {
    // Each tip's motion when its most distal DOF closes over its longer range (fingers flex far more than
    // they extend), summed: the side the fingers curl to. Its part across the palm-to-tips direction.
    Vec3 curl = Vec3::Zero();
    for (std::size_t t = 0; t < tips.size(); ++t) {
      const auto& m = tree.dofsMovingLink(tips[t]);
      int last = -1;
      // The deepest: the DOF whose joint's child is nearest the tip (the longest ancestor chain).
      std::size_t depth = 0;
      for (int k : m) {
        if (std::find(palm_dofs.begin(), palm_dofs.end(), k) != palm_dofs.end()) continue;
        const std::size_t dk = ancestors(joints[static_cast<std::size_t>(tree.dofJoint(k))].child_link).size();
        if (dk >= depth) depth = dk, last = k;
      }
      if (last < 0) continue;
      const double up = hi[last] - q0[last], down = q0[last] - lo[last];
      const Vec3 v = tipMotion(last, q0[last], up >= down ? up : -down, static_cast<int>(t));
      curl += v.normalized();
    }
    Vec3 f = tips_c - palm_c;
    f = f.norm() > 1e-9 ? Vec3(f.normalized()) : Vec3::UnitZ();
    n = curl - curl.dot(f) * f;
    if (!(n.norm() > 1e-6)) n = curl;
    // Fingers that close towards each other (a gripper's jaws) curl to no side: it approaches along them.
    if (curl.norm() < 0.3 * static_cast<double>(tips.size())) n = f, jaws_meet = true;
    if (!(n.norm() > 1e-6))
      throw Error(ErrorCode::InvalidArgument, file, "cannot tell the palm's inner side: give --approach");
    n.normalize();
    d.notes.push_back("approach: the side the fingers curl to, " + vec3(n) +
                      " in the palm frame (override with --approach)");
  }
  double front = 0.0;  // the palm's surface along n
  for (const Vec3& p : palm_pts) front = std::max(front, (p - palm_c).dot(n));
  d.approach = n;
  // A gripper's approach point is between its pads (so "into the object" means the pads straddle it);
  // a hand's is on its palm.
  d.approach_origin = jaws_meet ? Vec3(palm_c + (tips_c - palm_c).dot(n) * n) : Vec3(palm_c + front * n);
  // The grasp centre: in front of the palm, halfway out along the fingers.
  const Vec3 along = tips_c - palm_c - (tips_c - palm_c).dot(n) * n;
  const double reach = std::max(0.02, (tips_c - palm_c).norm());
  const Vec3 centre = jaws_meet ? tips_c : Vec3(d.approach_origin + 0.5 * along + 0.3 * reach * n);

  // Closing: a revolute joint whose axis (at rest, palm frame) lies along the approach is a spread joint
  // (abduction turns a finger about the palm's normal); the others flex, closing the way that moves their
  // tip towards the centre. A joint whose tip lies on its axis at rest (a straight finger's twist) is read
  // again with the flexion joints half closed.
  // A configuration's link poses and fingertips, made once for every joint read there.
  struct Posed {
    std::vector<Transform> T;
    std::vector<Vec3> tips;
  };
  auto posed = [&](const Eigen::VectorXd& q) { return Posed{fk(q), tipPositions(q)}; };
  const Posed rest{fk(q0), tip0};
  auto axisAlongApproach = [&](const Posed& at, int k) {  // or along its finger: a twist, which spreads a bent finger
    const Joint& J = joints[static_cast<std::size_t>(tree.dofJoint(k))];
    if (J.type != JointType::Revolute) return false;
    const Transform T_joint = at.T[static_cast<std::size_t>(J.parent_link)] * J.T_parent_joint;
    const Vec3 a = T_joint.linear() * J.axis.normalized();
    const int t = tipOf(k);
    Vec3 finger = t >= 0 ? Vec3(at.tips[static_cast<std::size_t>(t)] - T_joint.translation()) : Vec3::Zero();
    const bool twist = finger.norm() > 1e-6 && std::abs(a.dot(finger.normalized())) > 0.9;
    return std::abs(a.dot(n)) > 0.7 || twist;
  };
  std::vector<double> closing(dofs.size(), 0.0), open(dofs.size()), shut(dofs.size());
  std::vector<bool> flex(dofs.size(), false), spread(dofs.size(), false);
  // `axes`: the configuration the spread test reads the joint's axis and finger at (the rest, but for a
  // thumb swung into opposition).
  auto classify = [&](const Eigen::VectorXd& base, std::size_t i, const Posed& axes) {
    const int k = dofs[i];
    const int t = tipOf(k);
    const double span = hi[k] - lo[k];
    if (t < 0 || !(span > 0)) return false;
    const Vec3 v = tipMotionFrom(base, k, base[k], 1e-3 * span) / (1e-3 * span);
    const Vec3 tip = tipPositions(base)[static_cast<std::size_t>(t)];
    const Vec3 to = centre - tip;
    if (!(v.norm() > 1e-4 * reach) || !(to.norm() > 1e-9)) return false;  // under 0.1 mm of tip per rad per 10 cm
    const double c = v.normalized().dot(to.normalized());
    if (std::abs(c) >= 0.5 || (!axisAlongApproach(axes, k) && std::abs(c) >= 0.2)) {
      flex[i] = true;
      closing[i] = c > 0 ? 1.0 : -1.0;
      open[i] = c > 0 ? lo[k] : hi[k];
      shut[i] = c > 0 ? hi[k] : lo[k];
    } else {
      spread[i] = true;
    }
    return true;
  };
  std::vector<bool> read(dofs.size(), false);
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    open[i] = shut[i] = q0[dofs[i]];
    read[i] = classify(q0, i, rest);
  }
  Eigen::VectorXd bent = q0;
  for (std::size_t i = 0; i < dofs.size(); ++i)
    if (flex[i]) bent[dofs[i]] = 0.5 * (open[i] + shut[i]);
  for (std::size_t i = 0; i < dofs.size(); ++i)
    if (!read[i]) classify(bent, i, rest);
  // Opposition: a finger that reads as at most one flexion joint among two or more spread ones is a
  // thumb mounted with its flexion axes along the palm's normal (Allegro's): at rest its joints move the
  // tip across the palm, not towards the centre. Swung into opposition (its flexion joints closed) its
  // spread joints are read again, and again with each one found to flex closed too, until none changes.
  std::vector<bool> opposing(tips.size(), false);
  for (std::size_t t = 0; t < tips.size(); ++t) {
    std::vector<std::size_t> mine;
    const auto& m = tree.dofsMovingLink(tips[t]);
    for (std::size_t i = 0; i < dofs.size(); ++i)
      if (std::find(m.begin(), m.end(), dofs[i]) != m.end()) mine.push_back(i);
    const auto count = [&](const std::vector<bool>& v) {
      return std::count_if(mine.begin(), mine.end(), [&](std::size_t i) { return v[i]; });
    };
    if (count(flex) > 1 || count(spread) < 2) continue;
    for (std::size_t round = 0; round < mine.size(); ++round) {
      Eigen::VectorXd opposed = q0;
      for (std::size_t i : mine)
        if (flex[i]) opposed[dofs[i]] = shut[i];
      const Posed swung = posed(opposed);
      bool changed = false;
      for (std::size_t i : mine) {
        if (!spread[i]) continue;
        spread[i] = false;
        classify(opposed, i, swung);
        if (flex[i])
          changed = true;
        else
          spread[i] = true;
      }
      if (!changed) break;
    }
    if (count(flex) > 1) {
      opposing[t] = true;
      d.notes.push_back("finger " + links[static_cast<std::size_t>(tips[t])].name +
                        ": read as an opposing thumb (its joints read again swung into opposition)");
    }
  }
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    if (flex[i]) d.flexion.push_back(tree.dofName(dofs[i]));
    if (spread[i]) d.spread.push_back(tree.dofName(dofs[i]));
  }
  if (d.flexion.empty())
    throw Error(ErrorCode::InvalidArgument, file,
                "no joint moves a fingertip towards the palm's front: give --approach");

  // Fingers: per tip, its distal link and the next link up with geometry below a posture joint.
  for (std::size_t t = 0; t < tips.size(); ++t) {
    DraftFinger fg;
    fg.distal = links[static_cast<std::size_t>(tips[t])].name;
    fg.opposing = opposing[t];
    for (int x = parentLink(tips[t]); x >= 0 && x != palm; x = parentLink(x)) {
      if (!hasGeometry(links[static_cast<std::size_t>(x)]) || tree.dofsMovingLink(x).empty()) continue;
      fg.middle = links[static_cast<std::size_t>(x)].name;
      break;
    }
    for (std::size_t i = 0; i < dofs.size(); ++i) {
      const auto& m = tree.dofsMovingLink(tips[t]);
      if (std::find(m.begin(), m.end(), dofs[i]) != m.end()) fg.joints.push_back(tree.dofName(dofs[i]));
    }
    d.fingers.push_back(fg);
  }
  d.parallel_jaw = tips.size() == 2 && dofs.size() == 1;

  // Virtual contacts where the distal and middle links face the centre, half closed.
  Eigen::VectorXd half = q0;
  for (std::size_t i = 0; i < dofs.size(); ++i)
    if (flex[i]) half[dofs[i]] = 0.5 * (open[i] + shut[i]);
  const auto T_half = fk(jaws_meet ? q0 : half);  // jaws: at rest, level with the centre between them
  struct Contact {
    std::string link;
    Vec3 p, n;
    double mu;
  };
  std::vector<Contact> contacts;
  auto face = [&](int l, double mu) {
    const std::vector<Vec3> pts = linkPoints(links[static_cast<std::size_t>(l)]);
    if (pts.empty()) return;
    const Transform& T = T_half[static_cast<std::size_t>(l)];
    const Vec3 c_local = centroid(pts);
    Vec3 u = T.inverse(Eigen::Isometry) * centre - c_local;
    if (!(u.norm() > 1e-9)) return;
    u.normalize();
    double top = -std::numeric_limits<double>::infinity();
    for (const Vec3& p : pts) top = std::max(top, p.dot(u));
    // The vertices within 1 mm of the extreme along u: their centroid, put back on that plane.
    std::vector<Vec3> cap;
    for (const Vec3& p : pts)
      if (p.dot(u) >= top - 0.001) cap.push_back(p);
    Vec3 p = centroid(cap);
    p += (top - p.dot(u)) * u;
    contacts.push_back({links[static_cast<std::size_t>(l)].name, p, u, mu});
  };
  for (const DraftFinger& fg : d.fingers) {
    face(tree.linkIndex(fg.distal), o.tip_friction);
    if (!fg.middle.empty() && !d.parallel_jaw) face(tree.linkIndex(fg.middle), o.link_friction);
  }
  if (!palm_pts.empty() && !d.parallel_jaw) contacts.push_back({d.palm, d.approach_origin, n, o.link_friction});
  d.contacts = static_cast<int>(contacts.size());

  // The text.
  for (int k : dofs) d.posture_joints.push_back(tree.dofName(k));
  std::ostringstream y;
  std::error_code ec;
  fs::path rel = fs::relative(fs::absolute(description), fs::absolute(out_dir), ec);
  if (ec || rel.empty()) rel = fs::absolute(description);
  y << "# Drafted by `eigengrasp hand new` from " << description.filename().string() << " (docs/ADD_A_HAND.md).\n"
    << "# The palm, the approach, the closing, the eigengrasps and the virtual contacts are guesses: check the\n"
    << "# render (hand.png) and the planning check, then edit what is wrong.\n"
    << "name: " << d.name << "\n"
    << "description: " << rel.generic_string() << "\n"
    << "palm_link: " << d.palm << "\n"
    << "approach:\n  origin: " << vec3(d.approach_origin) << "\n  direction: " << vec3(n) << "\n"
    << "posture_joints: [";
  for (std::size_t i = 0; i < dofs.size(); ++i) y << (i ? ", " : "") << tree.dofName(dofs[i]);
  y << "]\neigengrasps:\n  normalize: false\n  origin: [";
  // Origin: flexion joints a fifth of the way from open to closed; spread joints at rest.
  std::vector<double> origin(dofs.size());
  for (std::size_t i = 0; i < dofs.size(); ++i) origin[i] = flex[i] ? open[i] + 0.2 * (shut[i] - open[i]) : q0[dofs[i]];
  for (std::size_t i = 0; i < dofs.size(); ++i) y << (i ? ", " : "") << num(origin[i]);
  y << "]\n  components:\n    - name: close           # -0.2: open; 0.8: every flexion joint at its closing limit\n    "
       "  range: [-0.2, 0.8]\n      values: [";
  for (std::size_t i = 0; i < dofs.size(); ++i) y << (i ? ", " : "") << num(flex[i] ? shut[i] - open[i] : 0.0);
  y << "]\n";
  if (!d.spread.empty()) {
    y << "    - name: spread\n      range: [-1, 1]\n      values: [";
    for (std::size_t i = 0; i < dofs.size(); ++i) {
      double v = 0.0;
      if (!flex[i]) {
        const int k = dofs[i];
        const int t = tipOf(k);
        if (!spread[i]) {
          y << (i ? ", " : "") << "0";
          continue;
        }
        const Vec3 m = tipMotionFrom(bent, k, bent[k], 1e-3 * (hi[k] - lo[k]));
        const std::vector<Vec3> tips_bent = tipPositions(bent);
        const double away = t >= 0 ? m.dot(tips_bent[static_cast<std::size_t>(t)] - centroid(tips_bent)) : 0.0;
        const double room = std::min(hi[k] - q0[k], q0[k] - lo[k]);
        v = (away >= 0 ? 1.0 : -1.0) * std::max(room, 0.25 * (hi[k] - lo[k]));
      }
      y << (i ? ", " : "") << num(v);
    }
    y << "]\n";
  }
  y << "closing: [";
  for (std::size_t i = 0; i < dofs.size(); ++i) y << (i ? ", " : "") << num(closing[i]);
  y << "]\nvirtual_contacts:\n";
  for (const Contact& c : contacts)
    y << "  - {link: " << c.link << ", position: " << vec3(c.p) << ", normal: " << vec3(c.n) << ", mu: " << num(c.mu)
      << "}\n";
  if (d.parallel_jaw && o.jaw_torsion > 0) {
    // Each pad with the links fixed to it (a silicone skin modelled as its own body): one rigid pad.
    std::string links;
    for (const auto& f : {d.fingers[0].distal, d.fingers[1].distal}) {
      const int pad = tree.linkIndex(f);
      for (int l = 0; l < static_cast<int>(tree.links().size()); ++l) {
        if (tree.fixedTo(l, pad)) links += (links.empty() ? "" : ", ") + tree.links()[static_cast<std::size_t>(l)].name;
      }
    }
    y << "soft_contacts:\n  torsional_friction: " << num(o.jaw_torsion) << "\n  links: [" << links << "]\n";
    d.notes.push_back("a parallel jaw: soft pads (γ " + num(o.jaw_torsion) + " m) on both fingers");
  }
  d.yaml = y.str();
  d.notes.push_back("palm: " + d.palm +
                    (o.palm.empty() ? " (the links every fingertip hangs from; override with --palm)" : ""));
  d.notes.push_back(std::to_string(d.fingers.size()) + " fingers, " + std::to_string(d.flexion.size()) +
                    " flexion and " + std::to_string(d.spread.size()) + " spread joints, " +
                    std::to_string(d.contacts) + " virtual contacts");
  return d;
}

}  // namespace eigengrasp
