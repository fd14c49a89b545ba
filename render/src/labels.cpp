#include "skyrelay/render/labels.hpp"

#include <algorithm>
#include <numeric>

namespace skyrelay::render {

std::vector<LabelPlacement> place_labels(const std::vector<LabelRequest>& labels,
                                         const std::vector<PixelRect>& obstacles,
                                         const PixelRect& bounds, double gap_px, int rings) {
  std::vector<LabelPlacement> out(labels.size());
  std::vector<std::size_t> order(labels.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return labels[a].priority < labels[b].priority;
  });
  const double pad = 0.5 * std::max(gap_px, 0.0);  // keeps placed labels apart, not touching
  std::vector<PixelRect> taken;
  auto free_at = [&](const PixelRect& b, std::size_t self) {
    if (!bounds.contains(b)) return false;
    for (const PixelRect& o : obstacles) {
      if (b.intersects(o)) return false;
    }
    // Another label's marker blocks too: a label must not hide what another one names. Its
    // own is round (GN ring, BS disc, UAV halo): a diagonal spot may reach into the corner of
    // its bounding box.
    for (std::size_t k = 0; k < labels.size(); ++k) {
      if (k != self && b.intersects(labels[k].marker)) return false;
    }
    const PixelRect grown{b.x0 - pad, b.y0 - pad, b.x1 + pad, b.y1 + pad};
    for (const PixelRect& t : taken) {
      if (grown.intersects(t)) return false;
    }
    return true;
  };
  for (const std::size_t i : order) {
    const LabelRequest& l = labels[i];
    const PixelRect& m = l.marker;
    const double w = l.width_px, h = l.height_px;
    const double cx = 0.5 * (m.x0 + m.x1), cy = 0.5 * (m.y0 + m.y1);
    // Diagonal spots hug the marker's corners at 70 % of its half size (round markers).
    const double dx = 0.35 * m.width(), dy = 0.35 * m.height();
    for (int ring = 0; ring <= rings && !out[i].placed; ++ring) {
      const double d = gap_px + ring * (h + gap_px);
      const PixelRect right{m.x1 + d, cy - h / 2, m.x1 + d + w, cy + h / 2};
      const PixelRect left{m.x0 - d - w, cy - h / 2, m.x0 - d, cy + h / 2};
      const PixelRect above{cx - w / 2, m.y0 - d - h, cx + w / 2, m.y0 - d};
      const PixelRect below{cx - w / 2, m.y1 + d, cx + w / 2, m.y1 + d + h};
      const PixelRect up_right{cx + dx + d, cy - dy - d - h, cx + dx + d + w, cy - dy - d};
      const PixelRect up_left{cx - dx - d - w, cy - dy - d - h, cx - dx - d, cy - dy - d};
      const PixelRect down_right{cx + dx + d, cy + dy + d, cx + dx + d + w, cy + dy + d + h};
      const PixelRect down_left{cx - dx - d - w, cy + dy + d, cx - dx - d, cy + dy + d + h};
      const PixelRect side_first[] = {right,    left,    above,      below,
                                      up_right, up_left, down_right, down_left};
      const PixelRect top_first[] = {above,    right,   left,       below,
                                     up_right, up_left, down_right, down_left};
      for (const PixelRect& c : l.above_first ? top_first : side_first) {
        if (free_at(c, i)) {
          out[i] = {true, c, ring > 0};
          taken.push_back(c);
          break;
        }
      }
    }
  }
  return out;
}

}  // namespace skyrelay::render
