#pragma once
// Internal: meshes shared between links while one robot description is loaded.
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "eigengrasp/core/mesh_io.hpp"

namespace eigengrasp::detail {

class MeshCache {
public:
  std::shared_ptr<const Mesh> load(const std::filesystem::path& path, const Vec3& scale) {
    const std::string key = path.string() + "|" + std::to_string(scale.x()) + "," + std::to_string(scale.y()) + "," +
                            std::to_string(scale.z());
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    Mesh mesh = loadMesh(path).mesh;
    if (scale != Vec3::Ones()) {
      std::vector<Vec3> v = mesh.vertices();
      for (auto& p : v) p = p.cwiseProduct(scale);
      auto faces = mesh.faces();
      if (scale.prod() < 0.0)  // a mirroring scale flips the winding
        for (auto& f : faces) std::swap(f[1], f[2]);
      mesh = Mesh(std::move(v), std::move(faces));
    }
    auto shared = std::make_shared<const Mesh>(std::move(mesh));
    cache_.emplace(key, shared);
    return shared;
  }

private:
  std::map<std::string, std::shared_ptr<const Mesh>> cache_;
};

}  // namespace eigengrasp::detail
