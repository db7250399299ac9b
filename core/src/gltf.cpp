#include "eigengrasp/core/gltf.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

namespace {
std::string base64(const std::vector<std::uint8_t>& data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < data.size(); i += 3) {
    const std::uint32_t n = (static_cast<std::uint32_t>(data[i]) << 16) | (i + 1 < data.size() ? static_cast<std::uint32_t>(data[i + 1]) << 8 : 0u) |
                            (i + 2 < data.size() ? static_cast<std::uint32_t>(data[i + 2]) : 0u);
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < data.size() ? table[(n >> 6) & 63] : '=';
    out += i + 2 < data.size() ? table[n & 63] : '=';
  }
  return out;
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o + "\"";
}

template <class T>
void append(std::vector<std::uint8_t>& buf, const T& v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  buf.insert(buf.end(), p, p + sizeof(T));
}
void align4(std::vector<std::uint8_t>& buf) {
  while (buf.size() % 4) buf.push_back(0);
}

// A unit normal per vertex: the mesh's, or where that is zero (a vertex of no face, or of degenerate
// faces only) the first face's through it, or +z (glTF requires unit normals).
std::vector<Eigen::Vector3f> unitNormals(const Mesh& m) {
  const auto& ns = m.vertexNormals();
  std::vector<Eigen::Vector3f> out(m.vertices().size(), Eigen::Vector3f::Zero());
  for (std::size_t i = 0; i < out.size() && i < ns.size(); ++i) {
    const Eigen::Vector3f n = ns[i].cast<float>();
    if (n.allFinite() && n.norm() > 1e-6f) out[i] = n.normalized();
  }
  for (std::size_t f = 0; f < m.faces().size(); ++f)
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3f& n = out[static_cast<std::size_t>(m.faces()[f][static_cast<std::size_t>(k)])];
      if (n.norm() > 0.5f || f >= m.faceNormals().size()) continue;
      const Eigen::Vector3f fn = m.faceNormals()[f].cast<float>();
      if (fn.allFinite() && fn.norm() > 1e-6f) n = fn.normalized();
    }
  for (auto& n : out)
    if (n.norm() < 0.5f) n = Eigen::Vector3f::UnitZ();
  return out;
}

void matrixJson(std::ostream& o, const Transform& T) {
  const Eigen::Matrix4d M = T.matrix();
  o << "\"matrix\":[";
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) o << (col || row ? "," : "") << M(row, col);  // column-major
  o << "]";
}
}  // namespace

std::string gltfText(const GltfDocument& doc) {
  const int n_nodes = static_cast<int>(doc.nodes.size());
  for (int i = 0; i < n_nodes; ++i)
    if (doc.nodes[static_cast<std::size_t>(i)].parent >= i || doc.nodes[static_cast<std::size_t>(i)].parent < -1)
      throw Error(ErrorCode::InvalidArgument, "gltf", "node '" + doc.nodes[static_cast<std::size_t>(i)].name + "': its parent must come before it");
  std::vector<std::uint8_t> buf;
  std::ostringstream views, accessors, meshes, nodes, materials, animations;
  nodes.precision(17);  // poses exact to double precision (6 digits moved bodies by 0.1 mm)
  materials.precision(6);
  int view = 0, accessor = 0, mesh_count = 0;
  auto bufferView = [&](std::size_t off, std::size_t len, int target) {
    views << (view ? "," : "") << "{\"buffer\":0,\"byteOffset\":" << off << ",\"byteLength\":" << len;
    if (target) views << ",\"target\":" << target;
    views << "}";
    return view++;
  };
  // Children lists; node 0 is the root that turns z up into y up, document node i is glTF node i + 1.
  std::vector<std::vector<int>> children(static_cast<std::size_t>(n_nodes) + 1);
  for (int i = 0; i < n_nodes; ++i) children[static_cast<std::size_t>(doc.nodes[static_cast<std::size_t>(i)].parent + 1)].push_back(i + 1);
  auto childList = [&](std::ostream& o, int g) {
    const auto& c = children[static_cast<std::size_t>(g)];
    if (c.empty()) return;
    o << ",\"children\":[";
    for (std::size_t k = 0; k < c.size(); ++k) o << (k ? "," : "") << c[k];
    o << "]";
  };
  nodes << "{\"name\":\"z_up_to_y_up\",\"rotation\":[-0.70710678118654757,0,0,0.70710678118654757]";
  childList(nodes, 0);
  nodes << "}";
  for (int i = 0; i < n_nodes; ++i) {
    const GltfNode& nd = doc.nodes[static_cast<std::size_t>(i)];
    nodes << ",{\"name\":" << quoted(nd.name);
    if (nd.mesh && !nd.mesh->faces().empty()) {
      const Mesh& m = *nd.mesh;
      const auto& vs = m.vertices();
      const std::vector<Eigen::Vector3f> ns = unitNormals(m);
      // Positions (float32 ×3), with their bounds as stored (glTF requires min and max for positions).
      Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
      const std::size_t pos_offset = buf.size();
      for (const Vec3& v : vs) {
        const Eigen::Vector3f f = v.cast<float>();
        for (int k = 0; k < 3; ++k) append(buf, f[k]);
        lo = lo.cwiseMin(f), hi = hi.cwiseMax(f);
      }
      const std::size_t nrm_offset = buf.size();
      for (const auto& nv : ns)
        for (int k = 0; k < 3; ++k) append(buf, nv[k]);
      const std::size_t idx_offset = buf.size();
      for (const auto& f : m.faces())
        for (int k = 0; k < 3; ++k) append(buf, static_cast<std::uint32_t>(f[static_cast<std::size_t>(k)]));
      const std::size_t end = buf.size();
      const int vp = bufferView(pos_offset, nrm_offset - pos_offset, 34962), vn = bufferView(nrm_offset, idx_offset - nrm_offset, 34962),
                vi = bufferView(idx_offset, end - idx_offset, 34963);
      char bounds[256];
      std::snprintf(bounds, sizeof bounds, ",\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]", lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z());
      accessors << (accessor ? "," : "") << "{\"bufferView\":" << vp << ",\"componentType\":5126,\"count\":" << vs.size() << ",\"type\":\"VEC3\"" << bounds << "}";
      accessors << ",{\"bufferView\":" << vn << ",\"componentType\":5126,\"count\":" << vs.size() << ",\"type\":\"VEC3\"}";
      accessors << ",{\"bufferView\":" << vi << ",\"componentType\":5125,\"count\":" << 3 * m.faces().size() << ",\"type\":\"SCALAR\"}";
      meshes << (mesh_count ? "," : "") << "{\"name\":" << quoted(nd.name) << ",\"primitives\":[{\"attributes\":{\"POSITION\":" << accessor
             << ",\"NORMAL\":" << accessor + 1 << "},\"indices\":" << accessor + 2 << ",\"material\":" << mesh_count << "}]}";
      accessor += 3;
      const Vec3 c = nd.color.cwiseMax(0.0).cwiseMin(1.0);
      materials << (mesh_count ? "," : "") << "{\"name\":" << quoted(nd.name) << ",\"pbrMetallicRoughness\":{\"baseColorFactor\":[" << c.x() << "," << c.y()
                << "," << c.z() << ",1],\"metallicFactor\":0,\"roughnessFactor\":0.8}}";
      nodes << ",\"mesh\":" << mesh_count++;
    }
    // An animated node takes translation and rotation (glTF forbids a matrix on an animation's target).
    bool animated = false;
    for (const auto& a : doc.animations)
      for (const auto& ch : a.channels) animated = animated || ch.node == i;
    if (animated) {
      const Eigen::Quaterniond q(nd.T_parent_node.linear());
      const Vec3 t = nd.T_parent_node.translation();
      nodes << ",\"translation\":[" << t.x() << "," << t.y() << "," << t.z() << "],\"rotation\":[" << q.x() << "," << q.y() << "," << q.z() << "," << q.w() << "]";
    } else if (!nd.T_parent_node.isApprox(Transform::Identity(), 0.0)) {
      nodes << ",";
      matrixJson(nodes, nd.T_parent_node);
    }
    childList(nodes, i + 1);
    nodes << "}";
  }
  for (std::size_t a = 0; a < doc.animations.size(); ++a) {
    const GltfAnimation& an = doc.animations[a];
    if (an.times.empty()) throw Error(ErrorCode::InvalidArgument, "gltf", "animation '" + an.name + "' has no times");
    for (std::size_t k = 1; k < an.times.size(); ++k)
      if (!(static_cast<float>(an.times[k]) > static_cast<float>(an.times[k - 1])))
        throw Error(ErrorCode::InvalidArgument, "gltf", "animation '" + an.name + "': the times must increase");
    // One input accessor (the times), then per channel a translation and a rotation output.
    align4(buf);
    const std::size_t t_off = buf.size();
    for (double t : an.times) append(buf, static_cast<float>(t));
    const int tv = bufferView(t_off, buf.size() - t_off, 0);
    char tb[128];
    std::snprintf(tb, sizeof tb, ",\"min\":[%.9g],\"max\":[%.9g]", static_cast<float>(an.times.front()), static_cast<float>(an.times.back()));
    accessors << (accessor ? "," : "") << "{\"bufferView\":" << tv << ",\"componentType\":5126,\"count\":" << an.times.size() << ",\"type\":\"SCALAR\"" << tb << "}";
    const int input = accessor++;
    std::ostringstream samplers, channels;
    int s = 0;
    for (const auto& ch : an.channels) {
      if (ch.node < 0 || ch.node >= n_nodes || ch.T_parent_node.size() != an.times.size())
        throw Error(ErrorCode::InvalidArgument, "gltf", "animation '" + an.name + "': a channel needs a node and one pose per time");
      const std::size_t tr_off = buf.size();
      for (const auto& T : ch.T_parent_node)
        for (int k = 0; k < 3; ++k) append(buf, static_cast<float>(T.translation()[k]));
      const std::size_t rot_off = buf.size();
      Eigen::Quaterniond last(1, 0, 0, 0);
      for (const auto& T : ch.T_parent_node) {
        Eigen::Quaterniond q(T.linear());
        q.normalize();
        if (q.dot(last) < 0) q.coeffs() = -q.coeffs();  // the short way round between keys
        last = q;
        for (double c : {q.x(), q.y(), q.z(), q.w()}) append(buf, static_cast<float>(c));
      }
      const std::size_t end = buf.size();
      const int trv = bufferView(tr_off, rot_off - tr_off, 0), rov = bufferView(rot_off, end - rot_off, 0);
      accessors << ",{\"bufferView\":" << trv << ",\"componentType\":5126,\"count\":" << an.times.size() << ",\"type\":\"VEC3\"}";
      accessors << ",{\"bufferView\":" << rov << ",\"componentType\":5126,\"count\":" << an.times.size() << ",\"type\":\"VEC4\"}";
      for (int k = 0; k < 2; ++k) {
        samplers << (s ? "," : "") << "{\"input\":" << input << ",\"output\":" << accessor + k << ",\"interpolation\":\"LINEAR\"}";
        channels << (s ? "," : "") << "{\"sampler\":" << s << ",\"target\":{\"node\":" << ch.node + 1 << ",\"path\":\"" << (k ? "rotation" : "translation") << "\"}}";
        ++s;
      }
      accessor += 2;
    }
    animations << (a ? "," : "") << "{\"name\":" << quoted(an.name) << ",\"samplers\":[" << samplers.str() << "],\"channels\":[" << channels.str() << "]}";
  }
  std::ostringstream f;
  f << "{\"asset\":{\"version\":\"2.0\",\"generator\":\"eigengrasp\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[" << nodes.str() << "]";
  if (mesh_count) f << ",\"meshes\":[" << meshes.str() << "],\"materials\":[" << materials.str() << "]";
  if (!doc.animations.empty()) f << ",\"animations\":[" << animations.str() << "]";
  if (accessor) f << ",\"accessors\":[" << accessors.str() << "],\"bufferViews\":[" << views.str() << "]";
  if (!buf.empty()) f << ",\"buffers\":[{\"byteLength\":" << buf.size() << ",\"uri\":\"data:application/octet-stream;base64," << base64(buf) << "\"}]";
  f << "}\n";
  return f.str();
}

void saveGltf(const GltfDocument& doc, const std::filesystem::path& path) {
  const std::string text = gltfText(doc);
  std::ofstream f(path);
  if (!f) throw Error(ErrorCode::InvalidArgument, path.string(), "cannot write");
  f << text;
  if (!f) throw Error(ErrorCode::InvalidArgument, path.string(), "cannot write");
}

void saveGltf(const Scene& scene, const std::filesystem::path& path) {
  GltfDocument doc;
  for (int b = 0; b < scene.numBodies(); ++b) {
    GltfNode n;
    n.name = scene.name(b);
    n.T_parent_node = scene.pose(b);
    n.mesh = std::shared_ptr<const Mesh>(std::shared_ptr<const Mesh>(), &scene.mesh(b));  // not owned: written before the scene goes
    n.color = scene.color(b);
    doc.nodes.push_back(std::move(n));
  }
  saveGltf(doc, path);
}

}  // namespace eigengrasp
