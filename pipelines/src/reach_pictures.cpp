// The reach scene drawn: the arm among the objects as pictures and as glTF (the arm nested as its tree,
// the reach animated).
#include <algorithm>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/renderer.hpp"
#include "eigengrasp/pipelines/reach_scene.hpp"

namespace eigengrasp {
// The target is orange, the table brown, the arm grey, the hand skin-coloured.
Scene sceneWithArm(const ReachScene& s, const Eigen::VectorXd& q) {
  Scene scene;
  for (const auto& o : s.objects) {
    const int b = scene.addBody(o.mesh, o.T_base_object, o.name);
    scene.setColor(b, o.name == s.target ? Vec3(0.95, 0.55, 0.15) : o.name == "table" ? Vec3(0.6, 0.45, 0.3) : Vec3(0.45, 0.6, 0.8));
  }
  const ArmModel& arm = *s.arm;
  KinematicData d = arm.tree().makeData();
  arm.tree().forwardKinematics(q, d);
  for (std::size_t l = 0; l < arm.tree().links().size(); ++l) {
    const Link& link = arm.tree().links()[l];
    const auto& shapes = link.visuals.empty() ? link.collisions : link.visuals;
    for (const Geometry& g : shapes) {
      if (!g.mesh) continue;
      const int b = scene.addBody(g.mesh, d.T_root_link[l] * g.T_link_geometry, link.name);
      scene.setColor(b, arm.isHandLink(static_cast<int>(l)) ? Vec3(0.85, 0.7, 0.6) : Vec3(0.82, 0.82, 0.85));
    }
  }
  scene.commit();
  return scene;
}

namespace {
// The arm's links as glTF nodes, parents first (from the root down), each link's shapes as child nodes.
struct ArmNodes {
  std::vector<int> link_node;  // per link, its node
};
ArmNodes addArm(GltfDocument& doc, const ArmModel& arm, const KinematicData& d) {
  const KinematicTree& tree = arm.tree();
  const std::size_t L = tree.links().size();
  ArmNodes out{std::vector<int>(L, -1)};
  std::vector<std::vector<int>> kids(L);
  std::vector<int> roots;
  for (std::size_t l = 0; l < L; ++l) {
    const int j = tree.links()[l].parent_joint;
    if (j < 0) roots.push_back(static_cast<int>(l));
    else kids[static_cast<std::size_t>(tree.joints()[static_cast<std::size_t>(j)].parent_link)].push_back(static_cast<int>(l));
  }
  std::vector<std::pair<int, int>> queue;  // (link, parent link)
  for (int r : roots) queue.emplace_back(r, -1);
  for (std::size_t k = 0; k < queue.size(); ++k) {
    const auto [l, parent] = queue[k];
    const Link& link = tree.links()[static_cast<std::size_t>(l)];
    const Transform T = parent < 0 ? d.T_root_link[static_cast<std::size_t>(l)]
                                   : Transform(d.T_root_link[static_cast<std::size_t>(parent)].inverse() * d.T_root_link[static_cast<std::size_t>(l)]);
    doc.nodes.push_back({link.name, parent < 0 ? -1 : out.link_node[static_cast<std::size_t>(parent)], T, nullptr, {}});
    out.link_node[static_cast<std::size_t>(l)] = static_cast<int>(doc.nodes.size()) - 1;
    const auto& shapes = link.visuals.empty() ? link.collisions : link.visuals;
    const Vec3 color = arm.isHandLink(l) ? Vec3(0.85, 0.7, 0.6) : Vec3(0.82, 0.82, 0.85);
    for (std::size_t g = 0; g < shapes.size(); ++g)
      if (shapes[g].mesh)
        doc.nodes.push_back({link.name + "_shape" + std::to_string(g), out.link_node[static_cast<std::size_t>(l)], shapes[g].T_link_geometry, shapes[g].mesh, color});
    for (int c : kids[static_cast<std::size_t>(l)]) queue.emplace_back(c, l);
  }
  return out;
}
void addObjects(GltfDocument& doc, const ReachScene& s) {
  for (const auto& o : s.objects)
    doc.nodes.push_back({o.name, -1, o.T_base_object, o.mesh,
                         o.name == s.target ? Vec3(0.95, 0.55, 0.15) : o.name == "table" ? Vec3(0.6, 0.45, 0.3) : Vec3(0.45, 0.6, 0.8)});
}
Eigen::VectorXd configurationAt(const TimedTrajectory& t, double time) {
  // The cubic between the knots' positions and velocities: the spline itself (trajectory.hpp).
  const auto& A = t.arm.points;
  const auto& H = t.hand.points;
  std::size_t i = 0;
  while (i + 2 < A.size() && A[i + 1].time_from_start < time) ++i;
  const double h = A[i + 1].time_from_start - A[i].time_from_start;
  const double u = std::clamp((time - A[i].time_from_start) / h, 0.0, 1.0);
  auto full = [&](std::size_t k, auto member) {
    Eigen::VectorXd x(A[k].positions.size() + H[k].positions.size());
    x << A[k].*member, H[k].*member;
    return x;
  };
  const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u, h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
  return full(i, &TrajectoryPoint::positions) * h00 + full(i, &TrajectoryPoint::velocities) * (h10 * h) + full(i + 1, &TrajectoryPoint::positions) * h01 +
         full(i + 1, &TrajectoryPoint::velocities) * (h11 * h);
}
}  // namespace

GltfDocument reachGltf(const ReachScene& s, const Eigen::VectorXd& q) {
  GltfDocument doc;
  addObjects(doc, s);
  KinematicData d = s.arm->tree().makeData();
  s.arm->tree().forwardKinematics(q, d);
  addArm(doc, *s.arm, d);
  return doc;
}

GltfDocument reachGltf(const ReachScene& s, const ReachResult& r, double fps) {
  if (r.timed.arm.points.size() < 2) return reachGltf(s, r.q_grasp.size() ? r.q_grasp : s.start);
  if (!(fps > 0 && fps <= 1000)) throw Error(ErrorCode::InvalidArgument, "gltf", "fps must be in (0, 1000]");
  GltfDocument doc;
  addObjects(doc, s);
  const KinematicTree& tree = s.arm->tree();
  KinematicData d = tree.makeData();
  tree.forwardKinematics(configurationAt(r.timed, 0.0), d);
  const ArmNodes nodes = addArm(doc, *s.arm, d);
  GltfAnimation a{"reach", {}, {}};
  std::vector<double> times;
  for (const auto& p : r.timed.arm.points) times.push_back(p.time_from_start);
  for (double t = 0.0; t < r.timed.duration; t += 1.0 / fps) times.push_back(t);
  std::sort(times.begin(), times.end());
  for (double t : times)
    if (a.times.empty() || static_cast<float>(t) > static_cast<float>(a.times.back()) + 1e-4f) a.times.push_back(t);
  for (std::size_t l = 0; l < tree.links().size(); ++l)
    if (tree.links()[l].parent_joint >= 0 && tree.joints()[static_cast<std::size_t>(tree.links()[l].parent_joint)].type != JointType::Fixed)
      a.channels.push_back({nodes.link_node[l], {}});
  for (double t : a.times) {
    tree.forwardKinematics(configurationAt(r.timed, t), d);
    std::size_t c = 0;
    for (std::size_t l = 0; l < tree.links().size(); ++l) {
      const int j = tree.links()[l].parent_joint;
      if (j < 0 || tree.joints()[static_cast<std::size_t>(j)].type == JointType::Fixed) continue;
      const int parent = tree.joints()[static_cast<std::size_t>(j)].parent_link;
      a.channels[c++].T_parent_node.push_back(Transform(d.T_root_link[static_cast<std::size_t>(parent)].inverse() * d.T_root_link[l]));
    }
  }
  doc.animations.push_back(std::move(a));
  return doc;
}

namespace {
Image hstack(const std::vector<Image>& tiles) {
  Image out;
  out.height = tiles.front().height;
  for (const auto& t : tiles) out.width += t.width;
  out.rgb.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3, 0);
  int x0 = 0;
  for (const auto& t : tiles) {
    for (int y = 0; y < t.height; ++y)
      std::copy_n(t.rgb.begin() + static_cast<std::ptrdiff_t>(y) * t.width * 3, t.width * 3,
                  out.rgb.begin() + (static_cast<std::ptrdiff_t>(y) * out.width + x0) * 3);
    x0 += t.width;
  }
  return out;
}

// Three tiles: the arm at the pre-grasp, at the grasp, and the grasp close up.
}  // namespace

void renderReachPicture(const ReachScene& s, const Eigen::VectorXd& q_pre, const Eigen::VectorXd& q_grasp, const std::string& path, int size) {
  // The target's middle (a registered cloud model's frame may be far from its points).
  const SceneObject& to = s.targetObject();
  const Bounds tb = to.mesh->bounds();
  const Vec3 target = to.T_base_object * (0.5 * (tb.min + tb.max));
  // From in front of the arm (it faces +x of its base), a little to the side and above.
  Camera wide;
  wide.target = 0.5 * target + Vec3(0, 0, 0.3);
  wide.eye = wide.target + Vec3(1.6, 0.5, 0.7);
  wide.fov_y = 0.75;
  wide.width = wide.height = size;
  Camera close = wide;
  close.target = target + Vec3(0, 0, 0.05);
  close.eye = close.target + 0.45 * (wide.eye - wide.target).normalized() + Vec3(0, 0, 0.15);
  close.fov_y = 0.7;
  const Scene pre = sceneWithArm(s, q_pre), grasp = sceneWithArm(s, q_grasp);
  savePng(hstack({render(pre, wide), render(grasp, wide), render(grasp, close)}), path);
}


}  // namespace eigengrasp
