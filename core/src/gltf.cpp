#include "eigengrasp/core/gltf.hpp"

#include <cstdint>
#include <cstdio>
#include <limits>
#include <fstream>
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
}  // namespace

void saveGltf(const Scene& scene, const std::filesystem::path& path) {
  std::vector<std::uint8_t> buf;
  std::ostringstream views, accessors, meshes, nodes, materials;
  nodes.precision(17);  // poses exact to double precision (the default 6 digits moved bodies by 0.1 mm)
  materials.precision(6);
  int view = 0, accessor = 0;
  int k = 0;  // bodies written (one without triangles would be left out: glTF accessors need a count ≥ 1)
  for (int b = 0; b < scene.numBodies(); ++b) {
    const Mesh& m = scene.mesh(b);
    if (m.faces().empty()) continue;
    const auto& vs = m.vertices();
    const auto& ns = m.vertexNormals();
    // Positions (float32 ×3), with their bounds (glTF requires min and max for positions).
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    const std::size_t pos_offset = buf.size();
    for (const Vec3& v : vs) {
      for (int k = 0; k < 3; ++k) append(buf, static_cast<float>(v[k]));
      lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    }
    const std::size_t nrm_offset = buf.size();
    for (std::size_t i = 0; i < vs.size(); ++i)
      for (int k = 0; k < 3; ++k) append(buf, static_cast<float>(i < ns.size() ? ns[i][k] : 0.0));
    const std::size_t idx_offset = buf.size();
    for (const auto& f : m.faces())
      for (int k = 0; k < 3; ++k) append(buf, static_cast<std::uint32_t>(f[static_cast<std::size_t>(k)]));
    const std::size_t end = buf.size();
    auto bufferView = [&](std::size_t off, std::size_t len, int target) {
      views << (view ? "," : "") << "{\"buffer\":0,\"byteOffset\":" << off << ",\"byteLength\":" << len << ",\"target\":" << target << "}";
      return view++;
    };
    const int vp = bufferView(pos_offset, nrm_offset - pos_offset, 34962), vn = bufferView(nrm_offset, idx_offset - nrm_offset, 34962),
              vi = bufferView(idx_offset, end - idx_offset, 34963);
    char bounds[256];
    std::snprintf(bounds, sizeof bounds, ",\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]", lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z());
    accessors << (accessor ? "," : "") << "{\"bufferView\":" << vp << ",\"componentType\":5126,\"count\":" << vs.size() << ",\"type\":\"VEC3\"" << bounds
              << "}";
    accessors << ",{\"bufferView\":" << vn << ",\"componentType\":5126,\"count\":" << vs.size() << ",\"type\":\"VEC3\"}";
    accessors << ",{\"bufferView\":" << vi << ",\"componentType\":5125,\"count\":" << 3 * m.faces().size() << ",\"type\":\"SCALAR\"}";
    meshes << (k ? "," : "") << "{\"name\":" << quoted(scene.name(b)) << ",\"primitives\":[{\"attributes\":{\"POSITION\":" << accessor
           << ",\"NORMAL\":" << accessor + 1 << "},\"indices\":" << accessor + 2 << ",\"material\":" << k << "}]}";
    accessor += 3;
    const Vec3& c = scene.color(b);
    materials << (k ? "," : "") << "{\"name\":" << quoted(scene.name(b)) << ",\"pbrMetallicRoughness\":{\"baseColorFactor\":[" << c.x() << "," << c.y() << ","
              << c.z() << ",1],\"metallicFactor\":0,\"roughnessFactor\":0.8}}";
    const Eigen::Matrix4d M = scene.pose(b).matrix();
    nodes << (k ? "," : "") << "{\"name\":" << quoted(scene.name(b)) << ",\"mesh\":" << k << ",\"matrix\":[";
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row) nodes << (col || row ? "," : "") << M(row, col);  // column-major
    nodes << "]}";
    ++k;
  }
  std::ofstream f(path);
  if (!f) throw Error(ErrorCode::InvalidArgument, path.string(), "cannot write");
  f << "{\"asset\":{\"version\":\"2.0\",\"generator\":\"eigengrasp\"},\"scene\":0,\"scenes\":[{\"nodes\":[";
  for (int b = 0; b < k; ++b) f << (b ? "," : "") << b;
  f << "]}],\"nodes\":[" << nodes.str() << "],\"meshes\":[" << meshes.str() << "],\"materials\":[" << materials.str() << "],\"accessors\":["
    << accessors.str() << "],\"bufferViews\":[" << views.str() << "],\"buffers\":[{\"byteLength\":" << buf.size()
    << ",\"uri\":\"data:application/octet-stream;base64," << base64(buf) << "\"}]}\n";
  if (!f) throw Error(ErrorCode::InvalidArgument, path.string(), "cannot write");
}

}  // namespace eigengrasp
