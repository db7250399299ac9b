#include "eigengrasp/core/mesh_io.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>

#include "eigengrasp/core/error.hpp"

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
      faces.push_back({base + static_cast<int>(f.mIndices[0]), base + static_cast<int>(f.mIndices[1]),
                       base + static_cast<int>(f.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], T, scale, vertices, faces);
}

}  // namespace

MeshLoadResult loadMesh(const fs::path& path, const MeshLoadOptions& options) {
  const std::string where = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(ErrorCode::FileNotFound, where, "no such mesh file");
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
    throw Error(ErrorCode::InvalidArgument, where, "mesh scale must be a positive number");
  }
  Assimp::Importer importer;
  // Keep Assimp from welding or dropping anything itself: we weld by exact position and report drops.
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "not a mesh Assimp can read";
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw Error(ErrorCode::ParseError, where, why);
  }
  std::vector<Vec3> raw_vertices;
  std::vector<std::array<int, 3>> raw_faces;
  collect(scene, scene->mRootNode, aiMatrix4x4(), options.scale, raw_vertices, raw_faces);
  if (raw_faces.empty()) throw Error(ErrorCode::ParseError, where, "the file holds no triangles");
  for (const auto& v : raw_vertices) {
    if (!v.allFinite()) throw Error(ErrorCode::ParseError, where, "a vertex has a NaN or infinite coordinate");
  }

  MeshLoadResult result;
  // Weld vertices at identical positions (OBJ splits them by texture coordinate).
  std::map<std::array<double, 3>, int> index_of;
  std::vector<int> remap(raw_vertices.size());
  std::vector<Vec3> vertices;
  for (std::size_t i = 0; i < raw_vertices.size(); ++i) {
    const std::array<double, 3> key{raw_vertices[i].x(), raw_vertices[i].y(), raw_vertices[i].z()};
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
