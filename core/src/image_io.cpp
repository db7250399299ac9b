#include "eigengrasp/core/image_io.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
// jpeglib.h needs FILE and size_t first.
#include <jpeglib.h>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {

enum class Kind { Png, Jpeg, Other };

void checkSize(const fs::path& path, long long width, long long height) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide || width * height > kMaxImagePixels)
    throw Error(ErrorCode::ParseError, path.string(), "the image declares " + std::to_string(width) + " × " + std::to_string(height) +
                                                          " px; at most " + std::to_string(kMaxImageSide) + " a side and " + std::to_string(kMaxImagePixels / (1024 * 1024)) +
                                                          " megapixels are read");
}

Kind sniff(const fs::path& path) {
  unsigned char head[8] = {};
  std::ifstream f(path, std::ios::binary);
  f.read(reinterpret_cast<char*>(head), 8);
  if (f.gcount() >= 8 && std::memcmp(head, "\x89PNG\r\n\x1a\n", 8) == 0) return Kind::Png;
  if (f.gcount() >= 3 && head[0] == 0xFF && head[1] == 0xD8 && head[2] == 0xFF) return Kind::Jpeg;
  return Kind::Other;
}

// libpng's simplified API, as RGB, or as grey when `grey` is asked and the file is grey (colour to grey
// is the caller's, with OpenCV's weights). `channels` says which it read: 1 or 3.
std::vector<std::uint8_t> readPng(const fs::path& path, bool grey, int& width, int& height, int& channels) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) throw Error(ErrorCode::ParseError, path.string(), std::string("unreadable PNG: ") + png.message);
  try {
    checkSize(path, png.width, png.height);
  } catch (...) {
    png_image_free(&png);
    throw;
  }
  const bool grey_file = (png.format & PNG_FORMAT_FLAG_COLOR) == 0;
  png.format = grey && grey_file ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
  channels = grey && grey_file ? 1 : 3;
  std::vector<std::uint8_t> px(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, px.data(), 0, nullptr)) {
    const std::string why = png.message;
    png_image_free(&png);
    throw Error(ErrorCode::ParseError, path.string(), "corrupt PNG: " + why);
  }
  width = static_cast<int>(png.width);
  height = static_cast<int>(png.height);
  return px;
}

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void jpegFail(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}

// `grey`: decode to luma (libjpeg's JCS_GRAYSCALE), else RGB.
std::vector<std::uint8_t> readJpeg(const fs::path& path, bool grey, int& width, int& height) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw Error(ErrorCode::FileNotFound, path.string(), "cannot open the image");
  jpeg_decompress_struct cinfo;
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpegFail;
  std::vector<std::uint8_t> px;
  // Nothing with a destructor may be created between here and the last libjpeg call (longjmp).
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    throw Error(ErrorCode::ParseError, path.string(), std::string("corrupt JPEG: ") + err.message);
  }
  jpeg_create_decompress(&cinfo);
  jpeg_stdio_src(&cinfo, file.get());
  jpeg_read_header(&cinfo, TRUE);
  if (cinfo.image_width < 1 || cinfo.image_height < 1 || cinfo.image_width > static_cast<unsigned>(kMaxImageSide) ||
      cinfo.image_height > static_cast<unsigned>(kMaxImageSide) ||
      static_cast<long long>(cinfo.image_width) * cinfo.image_height > kMaxImagePixels) {
    const long long w = cinfo.image_width, h = cinfo.image_height;
    jpeg_destroy_decompress(&cinfo);
    checkSize(path, w, h);  // throws: no libjpeg call follows
  }
  cinfo.out_color_space = grey ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_start_decompress(&cinfo);
  width = static_cast<int>(cinfo.output_width);
  height = static_cast<int>(cinfo.output_height);
  const std::size_t row = static_cast<std::size_t>(width) * static_cast<std::size_t>(cinfo.output_components);
  px.resize(row * static_cast<std::size_t>(height));
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW r = px.data() + row * cinfo.output_scanline;
    jpeg_read_scanlines(&cinfo, &r, 1);
  }
  jpeg_finish_decompress(&cinfo);
  // libjpeg only warns on a cut or damaged stream, and fills the rest with grey: here that is an error.
  const long warnings = err.mgr.num_warnings;
  jpeg_destroy_decompress(&cinfo);
  if (warnings > 0) throw Error(ErrorCode::ParseError, path.string(), "corrupt JPEG: the data is cut short or damaged");
  return px;
}

void checkFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(ErrorCode::FileNotFound, path.string(), "no such image");
}

}  // namespace

Image loadImage(const fs::path& path) {
  checkFile(path);
  Image img;
  int channels = 3;
  switch (sniff(path)) {
    case Kind::Png: img.rgb = readPng(path, false, img.width, img.height, channels); break;
    case Kind::Jpeg: img.rgb = readJpeg(path, false, img.width, img.height); break;
    case Kind::Other: throw Error(ErrorCode::ParseError, path.string(), "unreadable image (not a PNG or JPEG file)");
  }
  return img;
}

GrayImage loadGrayImage(const fs::path& path) {
  checkFile(path);
  GrayImage g;
  int channels = 1;
  switch (sniff(path)) {
    case Kind::Png: g.pixels = readPng(path, true, g.width, g.height, channels); break;
    case Kind::Jpeg: g.pixels = readJpeg(path, true, g.width, g.height); break;
    case Kind::Other: throw Error(ErrorCode::ParseError, path.string(), "unreadable image (not a PNG or JPEG file)");
  }
  if (channels == 3) {  // a colour PNG: cvtColor's fixed point, Y = (R·4899 + G·9617 + B·1868 + 2^13) >> 14
    const std::vector<std::uint8_t> rgb = std::move(g.pixels);
    g.pixels.resize(rgb.size() / 3);
    for (std::size_t i = 0; i < g.pixels.size(); ++i)
      g.pixels[i] = static_cast<std::uint8_t>((rgb[3 * i] * 4899u + rgb[3 * i + 1] * 9617u + rgb[3 * i + 2] * 1868u + 8192u) >> 14);
  }
  return g;
}

}  // namespace eigengrasp
