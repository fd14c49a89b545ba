// Label placement on the CPU (no GL): on layouts where anchors collide, no two placed labels
// overlap, none covers another label's marker or an obstacle, all stay in bounds; the
// placement prefers the spot right of (or above) a marker, lets higher priorities keep it,
// and leaves a label out rather than overlap when there is no room.

#include "skyrelay/render/labels.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace skyrelay::render {
namespace {

PixelRect around(double x, double y, double r) {
  return {x - r, y - r, x + r, y + r};
}

/// Every placed label in bounds, clear of other labels, of other markers and of obstacles.
void expect_clear(const std::vector<LabelRequest>& req, const std::vector<LabelPlacement>& out,
                  const std::vector<PixelRect>& obstacles, const PixelRect& bounds) {
  ASSERT_EQ(out.size(), req.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!out[i].placed) continue;
    const PixelRect& b = out[i].box;
    EXPECT_TRUE(bounds.contains(b)) << i;
    EXPECT_NEAR(b.width(), req[i].width_px, 1e-9) << i;
    EXPECT_NEAR(b.height(), req[i].height_px, 1e-9) << i;
    for (const PixelRect& o : obstacles) EXPECT_FALSE(b.intersects(o)) << i;
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (k == i) continue;
      EXPECT_FALSE(b.intersects(req[k].marker)) << i << " covers marker " << k;
      if (out[k].placed) {
        EXPECT_FALSE(b.intersects(out[k].box)) << i << " overlaps " << k;
      }
    }
  }
}

TEST(LabelPlacement, CollidingAnchorsGetLabelsThatNeverOverlap) {
  // The default flight's top view in miniature: GN5 and GN7 nearly on top of each other,
  // GN9 right beside the BS, the UAV hovering over the BS, GN0 next to GN6. Two-line labels
  // (name and bits), as the top view writes them.
  const double r = 14, w = 70, h = 30;
  struct Anchor {
    const char* name;
    double x, y;
    int priority;
  };
  const std::vector<Anchor> anchors = {
      {"UAV", 400, 300, 0}, {"BS", 400, 300, 2},  {"GN9", 425, 290, 3}, {"GN5", 700, 250, 3},
      {"GN7", 690, 252, 3}, {"GN6", 470, 90, 1},  {"GN0", 505, 95, 3},  {"GN3", 410, 350, 3},
      {"GN1", 360, 280, 3}, {"GN2", 300, 290, 3}, {"GN8", 760, 40, 3},  {"GN4", 420, 560, 3}};
  std::vector<LabelRequest> req;
  for (const Anchor& a : anchors) req.push_back({around(a.x, a.y, r), w, h, a.priority, false});
  const PixelRect bounds{0, 0, 800, 600};
  const std::vector<PixelRect> axis = {{0, 580, 800, 600}};  // numbers along the lower edge
  const auto out = place_labels(req, axis, bounds, 3.0);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_TRUE(out[i].placed) << anchors[i].name;  // there is room for every one
  }
  expect_clear(req, out, axis, bounds);
  // Each stays near what it names (within a few label heights of its marker).
  for (std::size_t i = 0; i < out.size(); ++i) {
    const PixelRect& b = out[i].box;
    const double dx = std::max({req[i].marker.x0 - b.x1, b.x0 - req[i].marker.x1, 0.0});
    const double dy = std::max({req[i].marker.y0 - b.y1, b.y0 - req[i].marker.y1, 0.0});
    EXPECT_LT(std::hypot(dx, dy), 4 * h) << anchors[i].name;
    // A leader line exactly when the label had to move off its marker's side.
    EXPECT_EQ(out[i].leader, std::hypot(dx, dy) > 3.0 + 1e-9) << anchors[i].name;
  }
}

TEST(LabelPlacement, PrefersTheRightAndLetsPriorityKeepIt) {
  const PixelRect bounds{0, 0, 400, 300};
  // Alone: right of its marker, gap_px away, centred on it.
  const LabelRequest lone{around(100, 100, 10), 40, 16, 0, false};
  const auto a = place_labels({lone}, {}, bounds, 3.0);
  ASSERT_TRUE(a[0].placed);
  EXPECT_DOUBLE_EQ(a[0].box.x0, 113.0);
  EXPECT_DOUBLE_EQ(a[0].box.y0, 92.0);
  EXPECT_FALSE(a[0].leader);
  // Above first when asked (pole tops in perspective views).
  LabelRequest up = lone;
  up.above_first = true;
  const auto b = place_labels({up}, {}, bounds, 3.0);
  EXPECT_DOUBLE_EQ(b[0].box.y1, 87.0);
  // Two markers side by side wanting the same spot: the one placed first (lower priority
  // value) gets its first choice, whatever the order of the requests.
  const LabelRequest left{around(100, 100, 10), 60, 16, 5, false};
  const LabelRequest right{around(130, 100, 10), 60, 16, 1, false};
  const auto c = place_labels({left, right}, {}, bounds, 3.0);
  ASSERT_TRUE(c[0].placed && c[1].placed);
  EXPECT_DOUBLE_EQ(c[1].box.x0, 143.0);  // right of the right marker
  EXPECT_FALSE(c[0].box.intersects(c[1].box));
  EXPECT_LT(c[0].box.x0, 100.0);  // the other went left
  // At the frame's right edge the label goes left instead.
  const LabelRequest edge{around(390, 100, 8), 40, 16, 0, false};
  const auto d = place_labels({edge}, {}, bounds, 3.0);
  ASSERT_TRUE(d[0].placed);
  EXPECT_LT(d[0].box.x1, 382.0);
}

TEST(LabelPlacement, LeavesALabelOutRatherThanOverlap) {
  // A strip with room for two labels beside the marker, none above or below: three labels
  // want it.
  const PixelRect bounds{0, 0, 60, 18};
  std::vector<LabelRequest> req;
  for (int i = 0; i < 3; ++i) req.push_back({around(30, 9, 2), 24, 14, i, false});
  const auto out = place_labels(req, {}, bounds, 2.0);
  expect_clear(req, out, {}, bounds);
  EXPECT_TRUE(out[0].placed);
  EXPECT_TRUE(out[1].placed);
  EXPECT_FALSE(out[2].placed);
}

TEST(LabelPlacement, DenseRandomLayoutsNeverOverlap) {
  std::uint32_t seed = 2024;
  auto rnd = [&seed](double lo, double hi) {
    seed = seed * 1664525u + 1013904223u;
    return lo + (hi - lo) * (seed >> 8) / double(1u << 24);
  };
  const PixelRect bounds{0, 0, 640, 360};
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<LabelRequest> req;
    const int n = 5 + trial % 20;
    for (int i = 0; i < n; ++i) {
      // Clustered: half of them within 60 px of the middle.
      const bool near = i % 2 == 0;
      const double x = near ? rnd(290, 350) : rnd(20, 620), y = near ? rnd(150, 210) : rnd(20, 340);
      req.push_back(
          {around(x, y, rnd(3, 12)), rnd(20, 70), rnd(12, 30), int(rnd(0, 4)), rnd(0, 1) < 0.5});
    }
    const std::vector<PixelRect> obstacles = {{0, 330, 640, 360}, {600, 0, 640, 40}};
    const auto out = place_labels(req, obstacles, bounds, 3.0);
    expect_clear(req, out, obstacles, bounds);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "trial " << trial;
      return;
    }
  }
}

}  // namespace
}  // namespace skyrelay::render
