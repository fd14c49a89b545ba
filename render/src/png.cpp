// PNG in and out through libpng's simplified API (png_image_*): libpng handles its own errors
// inside and returns a status with a message, so no exception or longjmp crosses our frames.

#include <png.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "skyrelay/render/renderer.hpp"

namespace skyrelay::render {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

/// Frees libpng's state on every path (png_image_free is a no-op once it is freed).
struct PngImage {
  png_image image;
  PngImage() {
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
  }
  ~PngImage() { png_image_free(&image); }
  PngImage(const PngImage&) = delete;
  PngImage& operator=(const PngImage&) = delete;
};

}  // namespace

void write_png(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(3 * image.width * image.height)) {
    throw RenderError("cannot write " + path + ": not an RGB image of its size");
  }
  File file(std::fopen(path.c_str(), "wb"));
  if (!file) throw RenderError("cannot write " + path + ": " + std::strerror(errno));
  PngImage png;
  png.image.width = static_cast<png_uint_32>(image.width);
  png.image.height = static_cast<png_uint_32>(image.height);
  png.image.format = PNG_FORMAT_RGB;
  // FAST: no filter, zlib level 3. On 1280x720 frames it writes about as fast as the level 1
  // + Sub filter used before, with files 10-20 % smaller (at 30 frames/s speed matters).
  png.image.flags = PNG_IMAGE_FLAG_FAST;
  errno = 0;
  if (png_image_write_to_stdio(&png.image, file.get(), 0, image.rgb.data(), 0, nullptr) == 0) {
    // libpng says "Write Error"; the failed fwrite's errno says why (a full disk).
    const int err = errno;
    std::string why = png.image.message;
    if (std::ferror(file.get()) != 0 && err != 0) why += std::string(": ") + std::strerror(err);
    throw RenderError("libpng: " + why + " writing " + path);
  }
  std::FILE* f = file.release();
  if (std::fflush(f) != 0 || std::ferror(f) != 0) {
    const std::string why = std::strerror(errno);
    std::fclose(f);
    throw RenderError("cannot write " + path + ": " + why);
  }
  if (std::fclose(f) != 0) throw RenderError("cannot write " + path + ": " + std::strerror(errno));
}

Image read_png(const std::string& path) {
  PngImage png;
  if (png_image_begin_read_from_file(&png.image, path.c_str()) == 0) {
    throw RenderError("cannot read " + path + ": " + png.image.message);
  }
  // Read as RGBA and drop the alpha channel: opaque pixels keep their colour whatever the
  // file's layout (gray, palette, RGB, RGBA; 16-bit is reduced to 8).
  png.image.format = PNG_FORMAT_RGBA;
  const std::size_t w = png.image.width, h = png.image.height;
  std::vector<std::uint8_t> rgba(PNG_IMAGE_SIZE(png.image));
  if (png_image_finish_read(&png.image, nullptr, rgba.data(), 0, nullptr) == 0) {
    throw RenderError("libpng: " + std::string(png.image.message) + " reading " + path);
  }
  Image img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.rgb.resize(3 * w * h);
  for (std::size_t i = 0; i < w * h; ++i) {
    std::memcpy(&img.rgb[3 * i], &rgba[4 * i], 3);
  }
  return img;
}

}  // namespace skyrelay::render
