#include "eigengrasp/core/mesh_io.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/ply.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, double scale,
             std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& faces) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const int base = static_cast<int>(vertices.size());
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D p = T * mesh->mVertices[i];
      vertices.emplace_back(scale * p.x, scale * p.y, scale * p.z);
    }
    for (unsigned i = 0; i < mesh->mNumFaces; ++i) {
      const aiFace& f = mesh->mFaces[i];
      if (f.mNumIndices != 3) continue;  // points and lines carry no surface
      if (f.mIndices[0] >= mesh->mNumVertices || f.mIndices[1] >= mesh->mNumVertices || f.mIndices[2] >= mesh->mNumVertices)
        throw Error(ErrorCode::ParseError, "mesh", "a face names a vertex the file does not have");
      faces.push_back({base + static_cast<int>(f.mIndices[0]), base + static_cast<int>(f.mIndices[1]),
                       base + static_cast<int>(f.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], T, scale, vertices, faces);
}

// Native readers for the two formats the project loads most (YCB's OBJ, URDF's STL): a 16k-triangle
// OBJ parses in a few ms here against ~50 ms through Assimp. They read coordinates in single precision,
// as Assimp does, so either path gives the same mesh; anything they do not handle (an OBJ with polygons,
// which Assimp triangulates by ear clipping, or any other format) goes to Assimp. They fill raw corner
// positions and triangles; loadMesh welds and cleans both paths alike.
struct RawMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> faces;
};

bool readFile(const fs::path& path, std::string& bytes) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  f.seekg(0, std::ios::end);
  bytes.resize(static_cast<std::size_t>(f.tellg()));
  f.seekg(0);
  return static_cast<bool>(f.read(bytes.data(), static_cast<std::streamsize>(bytes.size())));
}

const char* skipBlanks(const char* p, const char* end) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  return p;
}

// Three numbers from p on (single precision, as Assimp reads them), scaled, appended to `points`.
bool readPoint(const char* p, const char* eol, double scale, std::vector<Vec3>& points) {
  float c[3];
  for (float& x : c) {
    p = skipBlanks(p, eol);
    if (p < eol && *p == '+') ++p;
    const auto r = std::from_chars(p, eol, x);
    if (r.ec != std::errc()) return false;
    p = r.ptr;
  }
  points.emplace_back(scale * c[0], scale * c[1], scale * c[2]);
  return true;
}

[[noreturn]] void malformed(const fs::path& path, const std::string& why) { throw Error(ErrorCode::ParseError, path.string(), why); }

// A polygon (indices into `v`) cut into triangles by ear clipping in the plane it spans most (Newell's
// normal): convex polygons come out as a fan from their first corner. A polygon with no ear left (self-
// intersecting, or degenerate) has the rest fanned; zero-area pieces are dropped by loadMesh.
constexpr std::size_t kMaxPolygon = 4096;

void triangulate(const std::vector<Vec3>& v, const std::vector<int>& poly, std::vector<std::array<int, 3>>& faces) {
  Vec3 n = Vec3::Zero();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec3& a = v[static_cast<std::size_t>(poly[i])];
    const Vec3& b = v[static_cast<std::size_t>(poly[(i + 1) % poly.size()])];
    n += Vec3((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()), (a.x() - b.x()) * (a.y() + b.y()));
  }
  Eigen::Index drop;
  n.cwiseAbs().maxCoeff(&drop);
  const int u = drop == 0 ? 1 : 0, w = drop == 2 ? 1 : 2;
  const double sign = n[drop] >= 0 ? 1.0 : -1.0;  // so that the polygon winds counter-clockwise in (u, w)
  auto p2 = [&](int i) { return Eigen::Vector2d(v[static_cast<std::size_t>(i)][u], sign * v[static_cast<std::size_t>(i)][w]); };
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  std::vector<int> rest = poly;
  while (rest.size() > 3) {
    bool clipped = false;
    for (std::size_t k = 1; k <= rest.size() && !clipped; ++k) {
      const std::size_t i = k % rest.size(), prev = (i + rest.size() - 1) % rest.size(), next = (i + 1) % rest.size();
      const Eigen::Vector2d a = p2(rest[prev]), b = p2(rest[i]), c = p2(rest[next]);
      if (cross(a, b, c) <= 0) continue;  // a reflex (or flat) corner is no ear
      bool empty = true;
      for (std::size_t j = 0; j < rest.size() && empty; ++j) {
        if (j == prev || j == i || j == next) continue;
        const Eigen::Vector2d p = p2(rest[j]);
        empty = !(cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0);
      }
      if (!empty) continue;
      faces.push_back({rest[prev], rest[i], rest[next]});
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) break;
  }
  for (std::size_t i = 1; i + 1 < rest.size(); ++i) faces.push_back({rest[0], rest[i], rest[i + 1]});
}

// An OBJ of "v" and "f" lines (v, v/t, v//n, v/t/n; negative indices count back). A malformed vertex or
// face, or an index that names no vertex defined before it, is an error with its line. Polygons are
// triangulated here (ear clipping), so no OBJ goes to Assimp.
void readObj(const fs::path& path, const std::string& text, double scale, RawMesh& out) {
  const char* p = text.data();
  const char* const end = p + text.size();
  std::vector<int> polygon;
  for (long line = 1; p < end; ++line) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (!eol) eol = end;
    const char* q = skipBlanks(p, eol);
    const auto at = [line] { return "line " + std::to_string(line) + ": "; };
    if (q + 1 < eol && q[0] == 'v' && (q[1] == ' ' || q[1] == '\t')) {
      if (!readPoint(q + 2, eol, scale, out.vertices)) malformed(path, at() + "a vertex needs three numbers (x y z)");
    } else if (q + 1 < eol && q[0] == 'f' && (q[1] == ' ' || q[1] == '\t')) {
      std::vector<int>& f = polygon;
      f.clear();
      q += 2;
      for (;;) {
        q = skipBlanks(q, eol);
        if (q >= eol) break;
        long idx = 0;
        const auto r = std::from_chars(q, eol, idx);
        if (r.ec != std::errc() || idx == 0) malformed(path, at() + "a face index is not a non-zero integer");
        q = r.ptr;
        while (q < eol && *q != ' ' && *q != '\t' && *q != '\r') ++q;  // the /t/n part
        const long nv = static_cast<long>(out.vertices.size());
        const long i = idx > 0 ? idx - 1 : nv + idx;
        if (i < 0 || i >= nv) malformed(path, at() + "face index " + std::to_string(idx) + " names no vertex (" + std::to_string(nv) + " defined before it)");
        if (f.size() == kMaxPolygon) malformed(path, at() + "a face with more than " + std::to_string(kMaxPolygon) + " vertices");
        f.push_back(static_cast<int>(i));
      }
      if (f.size() < 3) malformed(path, at() + "a face needs at least three vertices");
      if (f.size() == 3) out.faces.push_back({f[0], f[1], f[2]});
      else triangulate(out.vertices, f, out.faces);
    }
    p = eol + 1;
  }
}

// A binary STL (80-byte header, a count, 50 bytes per triangle) or an ASCII one ("vertex x y z" …
// "endsolid"). A size that matches neither, or an ASCII file without its end, is an error.
void readStl(const fs::path& path, const std::string& bytes, double scale, RawMesh& out) {
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50 * static_cast<std::size_t>(count)) {
      out.vertices.reserve(3 * static_cast<std::size_t>(count));
      for (std::uint32_t t = 0; t < count; ++t) {
        const char* tri = bytes.data() + 84 + 50 * static_cast<std::size_t>(t) + 12;
        for (int k = 0; k < 3; ++k) {
          float c[3];
          std::memcpy(c, tri + 12 * k, 12);
          out.vertices.emplace_back(scale * c[0], scale * c[1], scale * c[2]);
        }
        const int b = static_cast<int>(3 * t);
        out.faces.push_back({b, b + 1, b + 2});
      }
      return;
    }
    if (bytes.compare(0, 5, "solid") != 0)
      malformed(path, "binary STL: the header says " + std::to_string(count) + " triangles (" + std::to_string(84 + 50 * static_cast<std::size_t>(count)) +
                          " bytes), the file has " + std::to_string(bytes.size()));
  }
  if (bytes.compare(0, 5, "solid") != 0) malformed(path, "not an STL file (neither 'solid' nor a binary header)");
  const char* p = bytes.data();
  const char* const end = p + bytes.size();
  int corners = 0;
  bool ended = false;
  for (long line = 1; p < end; ++line) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (!eol) eol = end;
    const char* q = skipBlanks(p, eol);
    if (eol - q > 7 && std::memcmp(q, "vertex", 6) == 0 && (q[6] == ' ' || q[6] == '\t')) {
      if (corners == std::numeric_limits<int>::max() - 3) malformed(path, "too many triangles");
      if (!readPoint(q + 7, eol, scale, out.vertices)) malformed(path, "line " + std::to_string(line) + ": a vertex needs three numbers");
      if (++corners % 3 == 0) out.faces.push_back({corners - 3, corners - 2, corners - 1});
    } else if (eol - q >= 8 && std::memcmp(q, "endsolid", 8) == 0) {
      ended = true;
    }
    p = eol + 1;
  }
  if (corners % 3 != 0) malformed(path, "ASCII STL: " + std::to_string(corners) + " vertices, not a whole number of triangles");
  if (!ended) malformed(path, "ASCII STL without 'endsolid': the file is cut short");
}

// A PLY's "vertex" (x, y, z) and "face" (vertex_indices or vertex_index) elements; polygons are split
// into a fan. Every index must be a whole number naming a vertex.
void readPlyMesh(const fs::path& path, const std::string& bytes, double scale, RawMesh& out) {
  const PlyData ply = readPly(bytes, path.string());
  const PlyElement* v = ply.element("vertex");
  if (!v) malformed(path, "PLY: no vertex element");
  const int px = v->property("x"), py = v->property("y"), pz = v->property("z");
  if (px < 0 || py < 0 || pz < 0) malformed(path, "PLY: the vertex element has no x, y, z");
  for (int k : {px, py, pz})
    if (v->properties[static_cast<std::size_t>(k)].list) malformed(path, "PLY: vertex x, y, z must be scalars");
  const auto& X = v->columns[static_cast<std::size_t>(px)].values;
  const auto& Y = v->columns[static_cast<std::size_t>(py)].values;
  const auto& Z = v->columns[static_cast<std::size_t>(pz)].values;
  if (v->count > static_cast<std::size_t>(std::numeric_limits<int>::max())) malformed(path, "PLY: too many vertices");
  out.vertices.reserve(v->count);
  for (std::size_t i = 0; i < v->count; ++i)  // single precision, as Assimp and the other readers
    out.vertices.emplace_back(scale * static_cast<float>(X[i]), scale * static_cast<float>(Y[i]), scale * static_cast<float>(Z[i]));
  const PlyElement* f = ply.element("face");
  if (!f) return;
  int pi = f->property("vertex_indices");
  if (pi < 0) pi = f->property("vertex_index");
  if (pi < 0 || !f->properties[static_cast<std::size_t>(pi)].list) malformed(path, "PLY: the face element has no vertex_indices list");
  const PlyColumn& c = f->columns[static_cast<std::size_t>(pi)];
  const double nv = static_cast<double>(v->count);
  for (std::size_t r = 0; r < f->count; ++r) {
    const std::size_t b = c.offsets[r], e = c.offsets[r + 1];
    if (e - b < 3) malformed(path, "PLY: face " + std::to_string(r) + " has " + std::to_string(e - b) + " vertices");
    for (std::size_t k = b; k < e; ++k)
      if (!(c.values[k] >= 0.0 && c.values[k] < nv) || c.values[k] != std::floor(c.values[k]))
      {
        char index[32];
        std::snprintf(index, sizeof index, "%.17g", c.values[k]);
        malformed(path, "PLY: face " + std::to_string(r) + " names vertex " + index + "; there are " + std::to_string(v->count));
      }
    for (std::size_t k = b + 1; k + 1 < e; ++k)
      out.faces.push_back({static_cast<int>(c.values[b]), static_cast<int>(c.values[k]), static_cast<int>(c.values[k + 1])});
  }
}

}  // namespace

bool readNativeMesh(const fs::path& path, double scale, std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& faces) {
  const std::string ext = lowerExtension(path);
  if (ext != ".obj" && ext != ".stl" && ext != ".ply") return false;
  std::string bytes;
  if (!readFile(path, bytes)) throw Error(ErrorCode::FileNotFound, path.string(), "cannot read the mesh file");
  RawMesh raw;
  if (ext == ".obj") {
    readObj(path, bytes, scale, raw);
  } else if (ext == ".stl") {
    readStl(path, bytes, scale, raw);
  } else {
    readPlyMesh(path, bytes, scale, raw);
  }
  vertices = std::move(raw.vertices);
  faces = std::move(raw.faces);
  return true;
}

MeshLoadResult loadMesh(const fs::path& path, const MeshLoadOptions& options) {
  const std::string where = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(ErrorCode::FileNotFound, where, "no such mesh file");
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
    throw Error(ErrorCode::InvalidArgument, where, "mesh scale must be a positive number");
  }
  std::vector<Vec3> raw_vertices;
  std::vector<std::array<int, 3>> raw_faces;
  if (options.assimp_only || !readNativeMesh(path, options.scale, raw_vertices, raw_faces)) {  // it fills them only on success
    // Assimp allocates what a header announces: a file over kMaxMeshFileBytes is refused before it reads.
    if (fs::file_size(path, ec) > kMaxMeshFileBytes)
      throw Error(ErrorCode::ParseError, where, "the file is over " + std::to_string(kMaxMeshFileBytes >> 20) + " MiB, the most read");
    Assimp::Importer importer;
    // Keep Assimp from welding or dropping anything itself: we weld by exact position and report drops.
    const aiScene* scene = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_SortByPType);
    if (scene == nullptr || scene->mRootNode == nullptr) {
      std::string why = importer.GetErrorString();
      if (why.empty()) why = "not a mesh Assimp can read";
      std::replace(why.begin(), why.end(), '\n', ' ');
      throw Error(ErrorCode::ParseError, where, why);
    }
    try {
      collect(scene, scene->mRootNode, aiMatrix4x4(), options.scale, raw_vertices, raw_faces);
    } catch (const Error&) {
      throw Error(ErrorCode::ParseError, where, "a face names a vertex the file does not have");
    }
  }
  if (raw_faces.empty()) throw Error(ErrorCode::ParseError, where, "the file holds no triangles");
  for (const auto& v : raw_vertices) {
    if (!v.allFinite()) throw Error(ErrorCode::ParseError, where, "a vertex has a NaN or infinite coordinate");
  }

  MeshLoadResult result;
  // Weld vertices at identical positions (OBJ splits them by texture coordinate). Keyed by bit pattern,
  // with −0 made +0 first so the two zeros weld.
  struct KeyHash {
    std::size_t operator()(const std::array<double, 3>& k) const {
      std::uint64_t h = 1469598103934665603ULL;
      for (double d : k) {
        std::uint64_t b;
        std::memcpy(&b, &d, 8);
        h = (h ^ b) * 1099511628211ULL;
        h ^= h >> 29;
      }
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<std::array<double, 3>, int, KeyHash> index_of;
  index_of.reserve(raw_vertices.size());
  std::vector<int> remap(raw_vertices.size());
  std::vector<Vec3> vertices;
  for (std::size_t i = 0; i < raw_vertices.size(); ++i) {
    const std::array<double, 3> key{raw_vertices[i].x() + 0.0, raw_vertices[i].y() + 0.0, raw_vertices[i].z() + 0.0};
    auto [it, inserted] = index_of.emplace(key, static_cast<int>(vertices.size()));
    if (inserted) vertices.push_back(raw_vertices[i]);
    remap[i] = it->second;
  }
  result.welded_vertices = raw_vertices.size() - vertices.size();

  // Drop zero-area triangles (repeated indices or collinear corners).
  std::vector<std::array<int, 3>> faces;
  faces.reserve(raw_faces.size());
  for (const auto& f : raw_faces) {
    const std::array<int, 3> g{remap[f[0]], remap[f[1]], remap[f[2]]};
    const bool repeated = g[0] == g[1] || g[1] == g[2] || g[0] == g[2];
    if (repeated || (vertices[g[1]] - vertices[g[0]]).cross(vertices[g[2]] - vertices[g[0]]).squaredNorm() == 0.0) {
      ++result.dropped_degenerate;
      continue;
    }
    faces.push_back(g);
  }
  if (faces.empty()) throw Error(ErrorCode::ParseError, where, "every triangle is degenerate");

  // Drop vertices no face uses, so counts and bounds describe the surface.
  std::vector<int> used(vertices.size(), -1);
  std::vector<Vec3> compact;
  for (auto& f : faces) {
    for (int& i : f) {
      if (used[i] < 0) {
        used[i] = static_cast<int>(compact.size());
        compact.push_back(vertices[i]);
      }
      i = used[i];
    }
  }
  result.mesh = Mesh(std::move(compact), std::move(faces));
  result.closed = result.mesh.closed();
  return result;
}

void saveMesh(const Mesh& mesh, const fs::path& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".ply") return saveMesh(mesh, path, MeshFormat::Ply);
  if (ext == ".gltf" || ext == ".glb") return saveMesh(mesh, path, MeshFormat::Gltf);
  throw Error(ErrorCode::InvalidArgument, path.string(), "unknown mesh output format '" + ext + "' (use .ply or .gltf)");
}

void saveMesh(const Mesh& mesh, const fs::path& path, MeshFormat format) {
  if (mesh.empty()) throw Error(ErrorCode::InvalidArgument, path.string(), "cannot save an empty mesh");
  aiScene scene;
  scene.mRootNode = new aiNode();
  scene.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene.mNumMaterials = 1;
  auto* out = new aiMesh();
  scene.mMeshes = new aiMesh*[1]{out};
  scene.mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mRootNode->mNumMeshes = 1;
  out->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  out->mMaterialIndex = 0;
  out->mNumVertices = static_cast<unsigned>(mesh.numVertices());
  out->mVertices = new aiVector3D[out->mNumVertices];
  out->mNormals = new aiVector3D[out->mNumVertices];
  for (unsigned i = 0; i < out->mNumVertices; ++i) {
    const Vec3& v = mesh.vertices()[i];
    const Vec3& n = mesh.vertexNormals()[i];
    out->mVertices[i] = aiVector3D(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
    out->mNormals[i] = aiVector3D(static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()));
  }
  out->mNumFaces = static_cast<unsigned>(mesh.numFaces());
  out->mFaces = new aiFace[out->mNumFaces];
  for (unsigned i = 0; i < out->mNumFaces; ++i) {
    out->mFaces[i].mNumIndices = 3;
    out->mFaces[i].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) out->mFaces[i].mIndices[k] = static_cast<unsigned>(mesh.faces()[i][k]);
  }
  const char* id = format == MeshFormat::Ply ? "plyb" : (lowerExtension(path) == ".glb" ? "glb2" : "gltf2");
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, id, path.string()) != AI_SUCCESS) {
    std::string why = exporter.GetErrorString();
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw Error(ErrorCode::Internal, path.string(), "could not write mesh: " + why);
  }
}

}  // namespace eigengrasp
