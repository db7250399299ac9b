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

Kind sniff(const fs::path& path) {
  unsigned char head[8] = {};
  std::ifstream f(path, std::ios::binary);
  f.read(reinterpret_cast<char*>(head), 8);
  if (f.gcount() >= 8 && std::memcmp(head, "\x89PNG\r\n\x1a\n", 8) == 0) return Kind::Png;
  if (f.gcount() >= 3 && head[0] == 0xFF && head[1] == 0xD8 && head[2] == 0xFF) return Kind::Jpeg;
  return Kind::Other;
}

// libpng's simplified API: `format` is PNG_FORMAT_RGB or PNG_FORMAT_GRAY; colour to grey is done by the
// caller, so only grey files are read as grey here.
std::vector<std::uint8_t> readPng(const fs::path& path, png_uint_32 format, int& width, int& height, bool& grey_file) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) throw Error(ErrorCode::ParseError, path.string(), std::string("unreadable PNG: ") + png.message);
  grey_file = (png.format & PNG_FORMAT_FLAG_COLOR) == 0;
  png.format = format;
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
  jpeg_destroy_decompress(&cinfo);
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
  bool grey_file = false;
  switch (sniff(path)) {
    case Kind::Png: img.rgb = readPng(path, PNG_FORMAT_RGB, img.width, img.height, grey_file); break;
    case Kind::Jpeg: img.rgb = readJpeg(path, false, img.width, img.height); break;
    case Kind::Other: throw Error(ErrorCode::ParseError, path.string(), "unreadable image (not a PNG or JPEG file)");
  }
  return img;
}

GrayImage loadGrayImage(const fs::path& path) {
  checkFile(path);
  GrayImage g;
  const Kind kind = sniff(path);
  if (kind == Kind::Other) throw Error(ErrorCode::ParseError, path.string(), "unreadable image (not a PNG or JPEG file)");
  if (kind == Kind::Jpeg) {
    g.pixels = readJpeg(path, true, g.width, g.height);
    return g;
  }
  bool grey_file = false;
  {
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str())) throw Error(ErrorCode::ParseError, path.string(), std::string("unreadable PNG: ") + png.message);
    grey_file = (png.format & PNG_FORMAT_FLAG_COLOR) == 0;
    png_image_free(&png);
  }
  if (grey_file) {
    g.pixels = readPng(path, PNG_FORMAT_GRAY, g.width, g.height, grey_file);
    return g;
  }
  const std::vector<std::uint8_t> rgb = readPng(path, PNG_FORMAT_RGB, g.width, g.height, grey_file);
  g.pixels.resize(rgb.size() / 3);
  // cvtColor's fixed point: Y = (R·4899 + G·9617 + B·1868 + 2^13) >> 14.
  for (std::size_t i = 0; i < g.pixels.size(); ++i)
    g.pixels[i] = static_cast<std::uint8_t>((rgb[3 * i] * 4899u + rgb[3 * i + 1] * 9617u + rgb[3 * i + 2] * 1868u + 8192u) >> 14);
  return g;
}

}  // namespace eigengrasp
