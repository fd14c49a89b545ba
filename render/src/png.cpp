// PNG in and out with libpng; its errors become RenderError (no setjmp/longjmp).

#include <png.h>

#include <cstdio>
#include <memory>

#include "skyrelay/render/renderer.hpp"

namespace skyrelay::render {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

[[noreturn]] void on_error(png_structp, png_const_charp message) {
  // Thrown instead of libpng's longjmp: x86-64 C code carries unwind tables, and the
  // guards below free libpng's structs on the way out.
  throw RenderError(std::string("libpng: ") + message);
}
void on_warning(png_structp, png_const_charp) {}

}  // namespace

void write_png(const std::string& path, const Image& image) {
  File file(std::fopen(path.c_str(), "wb"));
  if (!file) throw RenderError("cannot write " + path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  struct Guard {
    png_structp* p;
    png_infop* i;
    ~Guard() { png_destroy_write_struct(p, i); }
  } guard{&png, &info};
  if (!png || !info) throw RenderError("libpng: out of memory writing " + path);
  png_init_io(png, file.get());
  // Level 1 + the Sub filter: about 3x faster than the default with a modest size cost,
  // which matters at 30 frames per second.
  png_set_compression_level(png, 1);
  png_set_filter(png, 0, PNG_FILTER_SUB);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png, image.rgb.data() + static_cast<std::size_t>(y) * 3 * image.width);
  }
  png_write_end(png, nullptr);
  file.reset();
}

Image read_png(const std::string& path) {
  File file(std::fopen(path.c_str(), "rb"));
  if (!file) throw RenderError("cannot read " + path);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  struct Guard {
    png_structp* p;
    png_infop* i;
    ~Guard() { png_destroy_read_struct(p, i, nullptr); }
  } guard{&png, &info};
  if (!png || !info) throw RenderError("libpng: out of memory reading " + path);
  png_init_io(png, file.get());
  png_read_info(png, info);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_palette_to_rgb(png);
  png_set_gray_to_rgb(png);
  png_read_update_info(png, info);
  Image img;
  img.width = static_cast<int>(png_get_image_width(png, info));
  img.height = static_cast<int>(png_get_image_height(png, info));
  if (png_get_rowbytes(png, info) != static_cast<std::size_t>(3 * img.width)) {
    throw RenderError(path + ": unsupported PNG layout");
  }
  img.rgb.resize(static_cast<std::size_t>(3 * img.width * img.height));
  for (int y = 0; y < img.height; ++y) {
    png_read_row(png, img.rgb.data() + static_cast<std::size_t>(y) * 3 * img.width, nullptr);
  }
  return img;
}

}  // namespace skyrelay::render
