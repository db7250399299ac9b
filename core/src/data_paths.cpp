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

namespace {
// A file given by path, by a folder holding `file`, or by name: datasets/<kind>/<name>/<file>.
fs::path resolveNamed(const std::string& name_or_path, const char* kind, const char* file, const char* what) {
  std::error_code ec;
  const fs::path p(name_or_path);
  if (fs::is_regular_file(p, ec)) return p;
  if (fs::is_directory(p, ec) && fs::is_regular_file(p / file, ec)) return p / file;
  if (name_or_path.find('/') == std::string::npos && !name_or_path.empty()) {
    const fs::path candidate = datasetsDir() / kind / name_or_path / file;
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  throw Error(ErrorCode::FileNotFound, name_or_path, std::string("no such ") + what + " (give a name from datasets/" + kind + " or a " + file + " path)");
}
}  // namespace

fs::path resolveHandFile(const std::string& name_or_path) { return resolveNamed(name_or_path, "hands", "hand.yaml", "hand"); }

fs::path resolveArmFile(const std::string& name_or_path) { return resolveNamed(name_or_path, "arms", "arm.yaml", "arm"); }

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
