#pragma once
// Glyph atlas rasterised once with FreeType (no GL here): an 8-bit coverage bitmap plus
// per-glyph metrics in pixels. Internal to render/.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace skyrelay::render::text {

struct Glyph {
  int atlas_x = 0, atlas_y = 0;      ///< top-left texel in the atlas
  int width = 0, height = 0;         ///< bitmap size, px
  int bearing_x = 0, bearing_y = 0;  ///< from pen position to bitmap top-left (y up), px
  int advance = 0;                   ///< px
};

struct Font {
  int size_px = 0;
  int ascender = 0, line_height = 0;  ///< px
  std::map<char32_t, Glyph> glyphs;
};

struct Atlas {
  int width = 0, height = 0;
  std::vector<std::uint8_t> coverage;  ///< width * height, row 0 at the top
  std::vector<Font> fonts;             ///< in the order requested
};

struct FontRequest {
  std::string path;
  int size_px = 0;
};

/// Rasterises ASCII plus a few symbols (degree, middle dot, Delta, em dash, >=) of every
/// requested font. Throws RenderError naming the file if FreeType cannot load it.
Atlas build_atlas(const std::vector<FontRequest>& fonts);

/// Decodes UTF-8 (invalid bytes become '?').
std::u32string decode_utf8(const std::string& s);

}  // namespace skyrelay::render::text
