// libFuzzer harness: binary and ASCII STL meshes through loadMesh.
#include "fuzz_support.hpp"
#include "eigengrasp/core/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = eigengrasp::fuzz::inputFile(data, size, "input.stl");
  eigengrasp::fuzz::read([&] { eigengrasp::loadMesh(path); });
  return 0;
}
