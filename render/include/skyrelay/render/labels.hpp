#pragma once
// Where the text labels of a frame go (GN, BS and UAV names): beside their markers, never
// over one another or over another marker. A pure function on screen rectangles, no GL
// (target skyrelay::render_scene); the renderer calls it every frame with its fonts'
// metrics. Pixels in image coordinates: x right, y down from the top-left corner.

#include <vector>

namespace skyrelay::render {

/// An axis-aligned rectangle in pixels, x0 <= x1, y0 <= y1.
struct PixelRect {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  /// Interiors overlap (rectangles that only touch do not).
  bool intersects(const PixelRect& o) const {
    return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
  }
  bool contains(const PixelRect& o) const {
    return o.x0 >= x0 && o.x1 <= x1 && o.y0 >= y0 && o.y1 <= y1;
  }
};

struct LabelRequest {
  PixelRect marker;  ///< what the label names, on screen: the label goes beside it
  double width_px = 0.0, height_px = 0.0;  ///< the text's box
  int priority = 0;                        ///< lower is placed first and keeps the best spot
  bool above_first = false;                ///< try above the marker first (perspective: pole tops)
};

struct LabelPlacement {
  bool placed = false;  ///< false: no free spot within reach, the label is left out
  PixelRect box;        ///< the text's box
  bool leader = false;  ///< moved away from its marker: draw a line from the marker to it
};

/// Greedy by priority (ties in input order): each label takes the first candidate spot that
/// lies inside `bounds` and overlaps none of the labels placed before it (grown by half of
/// gap_px), no other label's marker and none of `obstacles`. Candidates: gap_px beside its marker
/// to the right, left, above, below (above first if asked), then at the four diagonals; then the
/// same directions further out, in steps of the label's height plus gap_px, up to `rings`
/// times, with a leader line. Returns one placement per request, in request order.
std::vector<LabelPlacement> place_labels(const std::vector<LabelRequest>& labels,
                                         const std::vector<PixelRect>& obstacles,
                                         const PixelRect& bounds, double gap_px, int rings = 6);

}  // namespace skyrelay::render
