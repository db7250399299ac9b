#include "eigengrasp/core/data_paths.hpp"

#include <cstdlib>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

fs::path datasetsDir() {
  std::error_code ec;
  if (const char* env = std::getenv("EIGENGRASP_DATASETS"); env != nullptr && *env != '\0') {
    if (fs::is_directory(env, ec)) return env;
    throw Error(ErrorCode::FileNotFound, env, "EIGENGRASP_DATASETS is not a directory");
  }
  for (const char* candidate : {EIGENGRASP_SOURCE_DATASETS, EIGENGRASP_INSTALL_DATASETS}) {
    if (fs::is_directory(candidate, ec)) return candidate;
  }
  throw Error(ErrorCode::FileNotFound, "datasets", "no datasets folder found; set EIGENGRASP_DATASETS");
}

fs::path resolveHandFile(const std::string& name_or_path) {
  std::error_code ec;
  const fs::path p(name_or_path);
  if (fs::is_regular_file(p, ec)) return p;
  if (fs::is_directory(p, ec) && fs::is_regular_file(p / "hand.yaml", ec)) return p / "hand.yaml";
  if (name_or_path.find('/') == std::string::npos && !name_or_path.empty()) {
    const fs::path candidate = datasetsDir() / "hands" / name_or_path / "hand.yaml";
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  throw Error(ErrorCode::FileNotFound, name_or_path, "no such hand (give a name from datasets/hands or a hand.yaml path)");
}

fs::path resolveArmFile(const std::string& name_or_path) {
  std::error_code ec;
  const fs::path p(name_or_path);
  if (fs::is_regular_file(p, ec)) return p;
  if (fs::is_directory(p, ec) && fs::is_regular_file(p / "arm.yaml", ec)) return p / "arm.yaml";
  if (name_or_path.find('/') == std::string::npos && !name_or_path.empty()) {
    const fs::path candidate = datasetsDir() / "arms" / name_or_path / "arm.yaml";
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  throw Error(ErrorCode::FileNotFound, name_or_path, "no such arm (give a name from datasets/arms or an arm.yaml path)");
}

fs::path resolveObjectFile(const std::string& name_or_path) {
  std::error_code ec;
  const fs::path p(name_or_path);
  if (fs::is_regular_file(p, ec)) return p;
  if (name_or_path.find('/') == std::string::npos && !name_or_path.empty()) {
    const fs::path dir = datasetsDir() / "objects" / name_or_path;
    for (const char* file : {"mesh.obj", "mesh.ply", "mesh.stl"}) {
      if (fs::is_regular_file(dir / file, ec)) return dir / file;
    }
  }
  throw Error(ErrorCode::FileNotFound, name_or_path, "no such object (give a name from datasets/objects or a mesh path)");
}

}  // namespace eigengrasp
