// libFuzzer harness: PNG images through loadImage and loadGrayImage, then the tag detector on the grey image.
#include "fuzz_support.hpp"
#include "eigengrasp/core/image_io.hpp"
#include "eigengrasp/perception/apriltag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = eigengrasp::fuzz::inputFile(data, size, "input.png");
  eigengrasp::fuzz::read([&] { eigengrasp::loadImage(path); });
  eigengrasp::fuzz::read([&] {
    static const eigengrasp::TagDetector detector;
    const eigengrasp::GrayImage g = eigengrasp::loadGrayImage(path);
    if (static_cast<long long>(g.width) * g.height <= 1 << 20) detector.detect(g);  // detection is bounded by pixels; keep it quick
  });
  return 0;
}
