#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/robot_description.hpp"
#include "geometry_cache.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {

// urdfdom drops a <collision> or <visual> whose geometry it cannot read (a radius of "nan", an unknown
// shape) without a word: count each link's elements in the XML and refuse the file when some went missing.
void requireEveryGeometryRead(const std::string& xml, const urdf::ModelInterface& model, const std::string& where) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.RootElement();
  if (!robot) return;  // urdfdom read it; nothing to compare against
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const char* name = l->Attribute("name");
    if (!name) continue;
    const auto it = model.links_.find(name);
    if (it == model.links_.end()) continue;
    for (const char* kind : {"collision", "visual"}) {
      std::size_t n = 0;
      for (const TiXmlElement* e = l->FirstChildElement(kind); e; e = e->NextSiblingElement(kind)) ++n;
      const std::size_t read = std::string(kind) == "collision" ? it->second->collision_array.size() : it->second->visual_array.size();
      if (read < n)
        throw Error(ErrorCode::ParseError, where, std::string("link '") + name + "': a <" + kind + "> geometry could not be read (a size that is not a number, or an unknown shape)");
    }
  }
}

Transform toTransform(const urdf::Pose& pose) {
  return makeTransform(Vec3(pose.position.x, pose.position.y, pose.position.z), pose.rotation.w, pose.rotation.x,
                       pose.rotation.y, pose.rotation.z);
}

// package://pkg/rel → a file next to the URDF or in one of its parent folders.
fs::path resolveMeshPath(const std::string& uri, const fs::path& urdf_dir, const std::string& where) {
  std::string rest = uri;
  std::string package;
  if (rest.rfind("package://", 0) == 0) {
    rest = rest.substr(10);
    const auto slash = rest.find('/');
    package = rest.substr(0, slash);
    rest = slash == std::string::npos ? "" : rest.substr(slash + 1);
  } else if (rest.rfind("file://", 0) == 0) {
    rest = rest.substr(7);
  }
  fs::path p(rest);
  if (p.is_absolute()) {
    if (fs::exists(p)) return p;
  } else {
    fs::path dir = urdf_dir;
    for (int up = 0; up < 5 && !dir.empty(); ++up) {
      for (const fs::path& c : {dir / p, dir / package / p}) {
        if (fs::exists(c)) return c;
      }
      if (dir == dir.parent_path()) break;
      dir = dir.parent_path();
    }
  }
  throw Error(ErrorCode::FileNotFound, where, "mesh '" + uri + "' not found");
}

// A primitive's sizes: each a positive, finite number of metres, at most 100 (urdfdom reads "-1" and "nan").
void requireSizes(std::initializer_list<double> sizes, const std::string& where, const char* what) {
  for (double s : sizes)
    if (!(s > 0.0 && s <= 100.0)) throw Error(ErrorCode::ParseError, where, std::string(what) + ": a size of " + std::to_string(s) + " m (each must be in (0, 100] m)");
}

std::shared_ptr<const Mesh> toMesh(const urdf::GeometrySharedPtr& g, const fs::path& dir, const std::string& where,
                                   detail::MeshCache& cache) {
  if (!g) return nullptr;
  switch (g->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*g);
      requireSizes({b.dim.x, b.dim.y, b.dim.z}, where, "box");
      return std::make_shared<const Mesh>(makeBox(Vec3(b.dim.x, b.dim.y, b.dim.z)));
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*g);
      requireSizes({c.radius, c.length}, where, "cylinder");
      // Rings along the length keep edges short, which keeps surface samples dense (auto-grasp).
      const int rings = std::clamp(static_cast<int>(std::ceil(c.length / (2.0 * M_PI * c.radius / 16.0))), 1, 16);
      return std::make_shared<const Mesh>(makeCylinder(c.radius, c.length, 16, rings));
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(*g);
      requireSizes({s.radius}, where, "sphere");
      return std::make_shared<const Mesh>(makeSphere(s.radius, 8, 16));
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*g);
      for (double s : {m.scale.x, m.scale.y, m.scale.z})
        if (!(std::abs(s) > 1e-9 && std::abs(s) <= 1e6)) throw Error(ErrorCode::ParseError, where, "mesh '" + m.filename + "': a scale of " + std::to_string(s));
      return cache.load(resolveMeshPath(m.filename, dir, where), Vec3(m.scale.x, m.scale.y, m.scale.z));
    }
  }
  return nullptr;
}

}  // namespace

KinematicTree loadUrdf(const fs::path& path) {
  const std::string where = path.string();
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::FileNotFound, where, "no such URDF file");
  std::stringstream text;
  text << in.rdbuf();
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // we report errors ourselves
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text.str());
  } catch (const std::exception& e) {
    throw Error(ErrorCode::ParseError, where, std::string("malformed URDF: ") + e.what());
  }
  if (!model) throw Error(ErrorCode::ParseError, where, "malformed URDF (urdfdom could not parse it)");
  requireEveryGeometryRead(text.str(), *model, where);

  const fs::path dir = path.parent_path();
  detail::MeshCache cache;
  KinematicTree tree;
  std::map<std::string, int> link_index;
  for (const auto& [name, link] : model->links_) {
    Link L;
    L.name = name;
    for (const auto& v : link->visual_array) {
      Geometry g;
      g.T_link_geometry = toTransform(v->origin);
      try {
        g.mesh = toMesh(v->geometry, dir, where, cache);
      } catch (const Error& e) {
        // Visual meshes are optional (datasets often ship collision meshes only); collision ones are not.
        if (e.code() != ErrorCode::FileNotFound) throw;
        continue;
      }
      if (v->material) g.rgb = Vec3(v->material->color.r, v->material->color.g, v->material->color.b);
      if (g.mesh) L.visuals.push_back(std::move(g));
    }
    for (const auto& c : link->collision_array) {
      Geometry g;
      g.T_link_geometry = toTransform(c->origin);
      g.mesh = toMesh(c->geometry, dir, where, cache);
      if (g.mesh) L.collisions.push_back(std::move(g));
    }
    link_index[name] = tree.addLink(std::move(L));
  }
  // urdfdom keeps joints in a name-sorted map; restore the file order so q follows the file.
  std::vector<urdf::JointSharedPtr> ordered;
  for (const auto& [name, joint] : model->joints_) ordered.push_back(joint);
  const std::string xml = text.str();
  auto position = [&](const std::string& name) {
    const auto at = xml.find("name=\"" + name + "\"");
    return at == std::string::npos ? xml.size() : at;
  };
  std::stable_sort(ordered.begin(), ordered.end(),
                   [&](const auto& a, const auto& b) { return position(a->name) < position(b->name); });
  for (const auto& joint : ordered) {
    const std::string& name = joint->name;
    Joint J;
    J.name = name;
    J.parent_link = link_index.at(joint->parent_link_name);
    J.child_link = link_index.at(joint->child_link_name);
    J.T_parent_joint = toTransform(joint->parent_to_joint_origin_transform);
    J.axis = Vec3(joint->axis.x, joint->axis.y, joint->axis.z);
    switch (joint->type) {
      case urdf::Joint::REVOLUTE: J.type = JointType::Revolute; break;
      case urdf::Joint::CONTINUOUS: J.type = JointType::Revolute; break;
      case urdf::Joint::PRISMATIC: J.type = JointType::Prismatic; break;
      case urdf::Joint::FIXED: J.type = JointType::Fixed; break;
      default:
        throw Error(ErrorCode::Unsupported, where, "joint '" + name + "' is floating or planar, which hands do not use");
    }
    if (joint->type == urdf::Joint::CONTINUOUS) {
      J.lower = -std::numbers::pi;
      J.upper = std::numbers::pi;
    } else if (J.type != JointType::Fixed) {
      if (!joint->limits) throw Error(ErrorCode::ParseError, where, "joint '" + name + "' has no <limit>");
      J.lower = joint->limits->lower;
      J.upper = joint->limits->upper;
    }
    if (joint->limits && joint->limits->velocity > 0) J.velocity = joint->limits->velocity;
    if (joint->mimic) {
      J.mimic_joint = joint->mimic->joint_name;
      J.multiplier = joint->mimic->multiplier;
      J.offset = joint->mimic->offset;
    }
    tree.addJoint(std::move(J));
  }
  tree.finalize(where);
  return tree;
}

KinematicTree loadRobotDescription(const fs::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".urdf") return loadUrdf(path);
  if (ext == ".xml" || ext == ".mjcf") {
    std::ifstream in(path);
    if (!in) throw Error(ErrorCode::FileNotFound, path.string(), "no such robot description");
    std::string head(512, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    if (head.find("<robot") != std::string::npos && head.find("<mujoco") == std::string::npos) return loadUrdf(path);
    return loadMjcf(path);
  }
  throw Error(ErrorCode::InvalidArgument, path.string(), "unknown robot description type '" + ext + "' (use .urdf or an MJCF .xml)");
}

}  // namespace eigengrasp
