#include "eigengrasp/core/data_paths.hpp"

#include <dlfcn.h>

#include <cstdlib>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {
// share/eigengrasp/datasets beside an installed file: from its folder up to 4 levels (lib/, bin/,
// lib/python3/dist-packages/eigengrasp/), so a prefix found where it was installed, or moved, works.
fs::path installedBeside(const fs::path& file) {
  std::error_code ec;
  fs::path dir = fs::weakly_canonical(file, ec).parent_path();
  for (int up = 0; up < 5 && !dir.empty(); ++up, dir = dir.parent_path()) {
    const fs::path candidate = dir / "share" / "eigengrasp" / "datasets";
    if (fs::is_directory(candidate, ec)) return candidate;
    if (dir == dir.parent_path()) break;
  }
  return {};
}
}  // namespace

fs::path datasetsDir() {
  std::error_code ec;
  if (const char* env = std::getenv("EIGENGRASP_DATASETS"); env != nullptr && *env != '\0') {
    if (fs::is_directory(env, ec)) return env;
    throw Error(ErrorCode::FileNotFound, env, "EIGENGRASP_DATASETS is not a directory");
  }
  // Where this code is (the shared library, or the program or Python module it is linked into), then
  // the running program: an install prefix's own datasets first, wherever the prefix now is.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&installedBeside), &info) != 0 && info.dli_fname != nullptr)
    if (fs::path p = installedBeside(info.dli_fname); !p.empty()) return p;
  if (fs::path p = installedBeside(fs::read_symlink("/proc/self/exe", ec)); !ec && !p.empty()) return p;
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
