#include "text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <memory>

#include "skyrelay/render/renderer.hpp"

namespace skyrelay::render::text {
namespace {

struct LibraryDeleter {
  void operator()(FT_Library l) const { FT_Done_FreeType(l); }
};
struct FaceDeleter {
  void operator()(FT_Face f) const { FT_Done_Face(f); }
};
using Library = std::unique_ptr<std::remove_pointer_t<FT_Library>, LibraryDeleter>;
using Face = std::unique_ptr<std::remove_pointer_t<FT_Face>, FaceDeleter>;

std::vector<char32_t> charset() {
  std::vector<char32_t> out;
  for (char32_t c = 32; c < 127; ++c) out.push_back(c);
  for (char32_t c : {U'\u00b0', U'\u00b7', U'\u0394', U'\u2014', U'\u2265', U'\u2192'}) {
    out.push_back(c);
  }
  return out;
}

struct Bitmap {
  char32_t code;
  std::size_t font;
  Glyph glyph;
  std::vector<std::uint8_t> pixels;
};

}  // namespace

std::u32string decode_utf8(const std::string& s) {
  std::u32string out;
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    const int extra = c < 0x80           ? 0
                      : (c >> 5) == 0x6  ? 1
                      : (c >> 4) == 0xe  ? 2
                      : (c >> 3) == 0x1e ? 3
                                         : -1;
    bool ok = extra >= 0 && i + static_cast<std::size_t>(extra) < s.size();
    char32_t cp = extra <= 0 ? c : (c & (0x3fu >> extra));
    for (int k = 1; ok && k <= extra; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      ok = (cc >> 6) == 0x2;
      cp = (cp << 6) | (cc & 0x3fu);
    }
    if (!ok) {
      out.push_back(U'?');
      ++i;
      continue;
    }
    out.push_back(cp);
    i += static_cast<std::size_t>(extra) + 1;
  }
  return out;
}

Atlas build_atlas(const std::vector<FontRequest>& requests) {
  FT_Library raw_lib = nullptr;
  if (FT_Init_FreeType(&raw_lib) != 0) throw RenderError("FreeType: cannot initialise");
  const Library lib(raw_lib);
  Atlas atlas;
  std::vector<Bitmap> bitmaps;
  for (std::size_t f = 0; f < requests.size(); ++f) {
    FT_Face raw_face = nullptr;
    if (FT_New_Face(lib.get(), requests[f].path.c_str(), 0, &raw_face) != 0) {
      throw RenderError("FreeType: cannot load font " + requests[f].path +
                        " (install fonts-dejavu-core or set the font path)");
    }
    const Face face(raw_face);
    FT_Set_Pixel_Sizes(face.get(), 0, static_cast<FT_UInt>(requests[f].size_px));
    Font font;
    font.size_px = requests[f].size_px;
    font.ascender = static_cast<int>(face->size->metrics.ascender >> 6);
    font.line_height = static_cast<int>(face->size->metrics.height >> 6);
    for (char32_t c : charset()) {
      if (FT_Load_Char(face.get(), c, FT_LOAD_RENDER) != 0) continue;
      const FT_GlyphSlot g = face->glyph;
      Bitmap b{c, f, {}, {}};
      b.glyph.width = static_cast<int>(g->bitmap.width);
      b.glyph.height = static_cast<int>(g->bitmap.rows);
      b.glyph.bearing_x = g->bitmap_left;
      b.glyph.bearing_y = g->bitmap_top;
      b.glyph.advance = static_cast<int>(g->advance.x >> 6);
      b.pixels.resize(static_cast<std::size_t>(b.glyph.width * b.glyph.height));
      for (int y = 0; y < b.glyph.height; ++y) {
        const unsigned char* row = g->bitmap.buffer + y * g->bitmap.pitch;
        std::copy(row, row + b.glyph.width, b.pixels.begin() + y * b.glyph.width);
      }
      bitmaps.push_back(std::move(b));
    }
    atlas.fonts.push_back(std::move(font));
  }
  // Shelf packing into a square power of two that grows until everything fits.
  for (int side = 256;; side *= 2) {
    int x = 1, y = 1, shelf = 0;
    bool fits = true;
    for (Bitmap& b : bitmaps) {
      if (x + b.glyph.width + 1 > side) {
        x = 1;
        y += shelf + 1;
        shelf = 0;
      }
      if (y + b.glyph.height + 1 > side) {
        fits = false;
        break;
      }
      b.glyph.atlas_x = x;
      b.glyph.atlas_y = y;
      x += b.glyph.width + 1;
      shelf = std::max(shelf, b.glyph.height);
    }
    if (!fits) continue;
    atlas.width = atlas.height = side;
    atlas.coverage.assign(static_cast<std::size_t>(side * side), 0);
    for (const Bitmap& b : bitmaps) {
      for (int r = 0; r < b.glyph.height; ++r) {
        std::copy(b.pixels.begin() + r * b.glyph.width, b.pixels.begin() + (r + 1) * b.glyph.width,
                  atlas.coverage.begin() + (b.glyph.atlas_y + r) * side + b.glyph.atlas_x);
      }
      atlas.fonts[b.font].glyphs[b.code] = b.glyph;
    }
    return atlas;
  }
}

}  // namespace skyrelay::render::text
