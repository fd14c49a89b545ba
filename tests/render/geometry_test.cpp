// The frame geometry built on the CPU (no GL): what is static stays put and independent of
// the frame's state, what is dynamic follows the UAV and the GN states, sizes and bounds are
// those of the scene.

#include "skyrelay/render/geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <optional>
#include <vector>

#include "synthetic_scene.hpp"

namespace skyrelay::render {
namespace {

bool same_bytes(const std::vector<MeshVertex>& a, const std::vector<MeshVertex>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(MeshVertex)) == 0);
}
bool same_bytes(const std::vector<LineVertex>& a, const std::vector<LineVertex>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(LineVertex)) == 0);
}

double dist(const float p[3], const Vec3& c) {
  return std::sqrt(std::pow(p[0] - c.x, 2) + std::pow(p[1] - c.y, 2) + std::pow(p[2] - c.z, 2));
}

TEST(GeometryView, TopViewIsFlatAndEnlargesTheUav) {
  const Scene s = testing::synthetic_scene();
  const GeometryView chase = geometry_view(s, CameraKind::chase);
  EXPECT_TRUE(chase.perspective);
  EXPECT_DOUBLE_EQ(chase.uav_scale, 1.0);  // real size behind the UAV
  EXPECT_DOUBLE_EQ(chase.marker_span_m, s.area_side_m);
  // The whole area: the UAV spans a 13th of it, markers are sized on the area.
  const GeometryView full = geometry_view(s, CameraKind::top, TopExtent::full);
  EXPECT_FALSE(full.perspective);
  EXPECT_NEAR(full.uav_scale * s.uav.frame_diagonal_m, s.area_side_m / 13.0, 1e-9);
  EXPECT_NEAR(full.marker_span_m, s.area_side_m, 1e-9);
  // The flight: markers and UAV follow the (smaller) ground shown, so they keep their size on
  // screen.
  const GeometryView flight = geometry_view(s, CameraKind::top, TopExtent::flight);
  const GroundRect r = top_view_extent(s, TopExtent::flight);
  EXPECT_NEAR(flight.marker_span_m, std::max(r.width_m(), r.height_m()) / 1.08, 1e-9);
  EXPECT_NEAR(flight.uav_scale * s.uav.frame_diagonal_m, flight.marker_span_m / 13.0, 1e-9);
  EXPECT_TRUE(geometry_view(s, CameraKind::orbit).perspective);
}

bool inside(const GroundRect& r, double x, double y, double margin = 0.0) {
  return x >= r.x0_m + margin && x <= r.x1_m - margin && y >= r.y0_m + margin &&
         y <= r.y1_m - margin;
}

TEST(TopViewExtent, FlightFramesThePathTheServedGnsAndTheBs) {
  Scene s = testing::synthetic_scene();  // area 400 m, every GN served, path within +-80 m
  // A GN that receives nothing, far out in a corner: left out of the flight view.
  GroundNode idle;
  idle.position_m = {-190, 190, 0};
  idle.target_bits = 0.0;
  s.gns.push_back(idle);
  const GroundRect r = top_view_extent(s, TopExtent::flight);
  EXPECT_FALSE(inside(r, -190, 190));
  // Every served GN, the BS and every waypoint inside, with room for their markers (1.75
  // GN radii, 1.9 % of the area) to spare.
  const double room = 0.02 * s.area_side_m;
  for (const GroundNode& g : s.gns) {
    if (g.target_bits > 0) {
      EXPECT_TRUE(inside(r, g.position_m.x, g.position_m.y, room));
    }
  }
  EXPECT_TRUE(inside(r, s.bs_position_m.x, s.bs_position_m.y, room));
  for (const Vec3& p : s.planned_path_m) EXPECT_TRUE(inside(r, p.x, p.y, room));
  // Tight: the served GNs span 270 x 230 m; the view is that plus a 12 % margin.
  EXPECT_NEAR(r.width_m(), 270.0 * 1.24, 1e-6);
  EXPECT_NEAR(r.height_m(), 230.0 + 2 * 0.12 * 270.0, 1e-6);
  // The whole area is the other choice.
  const GroundRect full = top_view_extent(s, TopExtent::full);
  EXPECT_TRUE(inside(full, -190, 190));
  EXPECT_NEAR(full.width_m(), 1.08 * s.area_side_m, 1e-9);
}

TEST(TopViewExtent, HoldsStillWhileTheFlightStaysInItAndGrowsWhenItLeaves) {
  Scene s = testing::synthetic_scene();
  const GroundRect r0 = top_view_extent(s, TopExtent::flight);
  Scene later = s;  // UAV elsewhere on its plan, a longer flown path, other GN states
  later.uav.position_m = {-80, 80, 100};
  later.flown_path_m.push_back({-80, 80, 100});
  later.gns[1].state = GnState::served;
  const GroundRect r1 = top_view_extent(later, TopExtent::flight);
  EXPECT_DOUBLE_EQ(r1.x0_m, r0.x0_m);
  EXPECT_DOUBLE_EQ(r1.y1_m, r0.y1_m);
  EXPECT_DOUBLE_EQ(r1.width_m(), r0.width_m());
  // Off the plan, beyond the view: the view takes it in.
  Scene astray = s;
  astray.uav.position_m = {400, 0, 100};
  astray.flown_path_m.push_back(astray.uav.position_m);
  const GroundRect r2 = top_view_extent(astray, TopExtent::flight);
  EXPECT_TRUE(inside(r2, 400, 0));
  // A hover over one spot still shows its neighbourhood: at least a fifth of the area.
  Scene hover;
  hover.area_side_m = 1000;
  hover.planned_path_m = {{0, 0, 50}};
  const GroundRect r3 = top_view_extent(hover, TopExtent::flight);
  EXPECT_GE(r3.width_m(), 200.0);
  EXPECT_GE(r3.height_m(), 200.0);
}

TEST(NameTables, EveryChoiceRoundTrips) {
  for (const auto& [name, value] : kCameraNames) {
    EXPECT_EQ(value_of(kCameraNames, name), value);
    EXPECT_EQ(name_of(kCameraNames, value), name);
  }
  for (const auto& [name, value] : kTopExtentNames) {
    EXPECT_EQ(value_of(kTopExtentNames, name), value);
    EXPECT_EQ(name_of(kTopExtentNames, value), name);
  }
  EXPECT_FALSE(value_of(kTopExtentNames, "area").has_value());
}

TEST(StaticGeometry, IsTheSameWhateverTheFrameState) {
  // Everything but area, BS, GN positions and planned path changes between these frames.
  const Scene a = testing::synthetic_scene();
  Scene b = a;
  b.uav.position_m = {-50.0, 20.0, 80.0};
  b.uav.heading_rad = 2.0;
  b.gns[1].state = GnState::served;
  b.gns[0].delivered_bits = 9e6;
  b.flown_path_m.push_back({0, 0, 100});
  b.link.active = false;
  b.overlay.time_s = 77.0;
  ASSERT_TRUE(static_world(a) == static_world(b));
  for (CameraKind cam : {CameraKind::chase, CameraKind::top}) {
    const StaticGeometry ga = build_static_geometry(static_world(a), geometry_view(a, cam));
    const StaticGeometry gb = build_static_geometry(static_world(b), geometry_view(b, cam));
    EXPECT_TRUE(same_bytes(ga.ground, gb.ground));
    EXPECT_TRUE(same_bytes(ga.opaque, gb.opaque));
    EXPECT_TRUE(same_bytes(ga.planned, gb.planned));
  }
}

TEST(StaticGeometry, ChangesWhenTheStaticWorldDoes) {
  const Scene a = testing::synthetic_scene();
  Scene moved = a;
  moved.gns[2].position_m.x += 1.0;
  EXPECT_FALSE(static_world(a) == static_world(moved));
  Scene replanned = a;
  replanned.planned_path_m.pop_back();
  EXPECT_FALSE(static_world(a) == static_world(replanned));
  Scene bigger = a;
  bigger.area_side_m *= 2;
  EXPECT_FALSE(static_world(a) == static_world(bigger));
  const GeometryView v = geometry_view(a, CameraKind::chase);
  EXPECT_FALSE(same_bytes(build_static_geometry(static_world(a), v).opaque,
                          build_static_geometry(static_world(moved), v).opaque));
}

TEST(StaticGeometry, CountsAndBoundsFollowTheScene) {
  const Scene s = testing::synthetic_scene();
  const GeometryView v = geometry_view(s, CameraKind::chase);
  const StaticGeometry g = build_static_geometry(static_world(s), v);
  // Ground: one quad at z = 0 reaching 12 area sides out.
  ASSERT_EQ(g.ground.size(), 6u);
  for (const MeshVertex& p : g.ground) {
    EXPECT_EQ(p.p[2], 0.0f);
    EXPECT_EQ(std::max(std::abs(p.p[0]), std::abs(p.p[1])), 12.0f * 400.0f);
  }
  EXPECT_DOUBLE_EQ(g.ground_half_m, 12.0 * 400.0);
  // Triangles; every GN adds the same number of vertices.
  EXPECT_EQ(g.opaque.size() % 3, 0u);
  Scene more = s;
  more.gns.push_back(more.gns[0]);
  more.gns.back().position_m = {10.0, -150.0, 0.0};
  const std::size_t per_gn =
      build_static_geometry(static_world(more), v).opaque.size() - g.opaque.size();
  EXPECT_GT(per_gn, 0u);
  Scene none = s;
  none.gns.clear();
  EXPECT_EQ(g.opaque.size() - build_static_geometry(static_world(none), v).opaque.size(),
            4 * per_gn);
  // The top view draws no poles: fewer vertices per GN.
  const StaticGeometry top =
      build_static_geometry(static_world(s), geometry_view(s, CameraKind::top));
  EXPECT_LT(top.opaque.size(), g.opaque.size());
  // Within the area (GN rings reach 1.75 GN radii = 1.9 % of the side beyond a GN), on or
  // above the ground and no higher than the BS light.
  for (const MeshVertex& p : g.opaque) {
    EXPECT_LE(std::max(std::abs(p.p[0]), std::abs(p.p[1])), 200.0f + 400.0f * 0.02f);
    EXPECT_GE(p.p[2], 0.0f);
    EXPECT_LE(p.p[2], 15.0f * 1.2f);
  }
  // The planned path: one segment per leg, `along` running on from leg to leg.
  ASSERT_EQ(g.planned.size(), 2 * (s.planned_path_m.size() - 1));
  for (std::size_t i = 0; i + 2 < g.planned.size(); i += 2) {
    EXPECT_FLOAT_EQ(g.planned[i + 1].along, g.planned[i + 2].along);
  }
  EXPECT_FLOAT_EQ(g.planned.back().along, 4 * 160.0f);  // the square's perimeter
}

TEST(DynamicGeometry, UavPartMovesWithTheUavAndTheRestStays) {
  Scene a = testing::synthetic_scene();
  a.link.active = false;  // the link would move too
  Scene b = a;
  const Vec3 d{-25.0, 12.5, -30.0};
  b.uav.position_m = {a.uav.position_m.x + d.x, a.uav.position_m.y + d.y, a.uav.position_m.z + d.z};
  const GeometryView v = geometry_view(a, CameraKind::orbit);
  const DynamicGeometry ga = build_dynamic_geometry(a, v), gb = build_dynamic_geometry(b, v);
  EXPECT_TRUE(same_bytes(ga.gn_discs, gb.gn_discs));
  ASSERT_EQ(ga.opaque.size(), gb.opaque.size());
  std::size_t moved = 0, still = 0;
  for (std::size_t i = 0; i < ga.opaque.size(); ++i) {
    const MeshVertex &p = ga.opaque[i], &q = gb.opaque[i];
    const bool same = p.p[0] == q.p[0] && p.p[1] == q.p[1] && p.p[2] == q.p[2];
    if (same) {
      ++still;  // a GN marker
      continue;
    }
    ++moved;
    EXPECT_NEAR(q.p[0] - p.p[0], d.x, 1e-3) << i;
    EXPECT_NEAR(q.p[1] - p.p[1], d.y, 1e-3) << i;
    EXPECT_NEAR(q.p[2] - p.p[2], d.z, 1e-3) << i;
    EXPECT_EQ(std::memcmp(p.n, q.n, sizeof p.n), 0) << i;  // translated, not turned
  }
  EXPECT_GT(moved, 500u);  // the UAV is a detailed mesh
  EXPECT_GT(still, 0u);    // share arcs and GN spheres
  // The shadow follows on the ground, the drop line from the ground up to the UAV.
  ASSERT_EQ(gb.drop.size(), 2u);
  EXPECT_FLOAT_EQ(gb.drop[0].p[2], 0.0f);
  EXPECT_NEAR(dist(gb.drop[1].p, b.uav.position_m), 0.0, 1e-3);
}

TEST(DynamicGeometry, UavIsDrawnAtItsSizeAndScale) {
  const Scene s = testing::synthetic_scene();
  for (CameraKind cam : {CameraKind::chase, CameraKind::top}) {
    const GeometryView v = geometry_view(s, cam);
    Scene no_gns = s;
    no_gns.gns.clear();
    no_gns.link.active = false;
    const DynamicGeometry g = build_dynamic_geometry(no_gns, v);
    ASSERT_FALSE(g.opaque.empty());
    const double size = s.uav.frame_diagonal_m * v.uav_scale;
    double far = 0;
    for (const MeshVertex& p : g.opaque) far = std::max(far, dist(p.p, s.uav.position_m));
    // Blade tips reach up to 0.74 diagonals from the centre; the payload hangs within that.
    EXPECT_LT(far, 0.8 * size) << static_cast<int>(cam);
    EXPECT_GT(far, 0.7 * size) << static_cast<int>(cam);
  }
}

TEST(DynamicGeometry, GnMarkersCarryTheirState) {
  const Scene s = testing::synthetic_scene();
  const DynamicGeometry g = build_dynamic_geometry(s, geometry_view(s, CameraKind::top));
  // One disc per GN, all of the same size, in the GN's state colour.
  ASSERT_EQ(g.gn_discs.size() % s.gns.size(), 0u);
  const std::size_t per = g.gn_discs.size() / s.gns.size();
  for (std::size_t k = 0; k < s.gns.size(); ++k) {
    const auto c = gn_state_colour(s.gns[k].state);
    for (std::size_t i = k * per; i < (k + 1) * per; ++i) {
      const MeshVertex& p = g.gn_discs[i];
      EXPECT_EQ(p.c[0], c[0]);
      EXPECT_EQ(p.c[1], c[1]);
      EXPECT_EQ(p.c[2], c[2]);
      EXPECT_LE(std::hypot(p.p[0] - s.gns[k].position_m.x, p.p[1] - s.gns[k].position_m.y),
                400.0 * 0.011 + 1e-3);
    }
  }
  // The served and the outage GN have a halo, the waiting ones none: 2 halos + the UAV's.
  Scene idle = s;
  for (GroundNode& gn : idle.gns) gn.state = GnState::waiting;
  const DynamicGeometry gi = build_dynamic_geometry(idle, geometry_view(idle, CameraKind::top));
  EXPECT_GT(g.translucent.size(), gi.translucent.size());
  EXPECT_EQ((g.translucent.size() - gi.translucent.size()) % 2, 0u);
}

TEST(DynamicGeometry, LinkRunsFromTheGnThroughTheUavToTheBs) {
  const Scene s = testing::synthetic_scene();  // GN0 served at 12 dB
  const DynamicGeometry g = build_dynamic_geometry(s, geometry_view(s, CameraKind::chase));
  ASSERT_EQ(g.link.size(), 4u);
  EXPECT_FLOAT_EQ(g.link[0].p[0], float(s.gns[0].position_m.x));
  EXPECT_FLOAT_EQ(g.link[0].p[1], float(s.gns[0].position_m.y));
  EXPECT_NEAR(dist(g.link[1].p, s.uav.position_m), 0.0, 1e-3);
  EXPECT_NEAR(dist(g.link[2].p, s.uav.position_m), 0.0, 1e-3);
  EXPECT_NEAR(dist(g.link[3].p, s.bs_position_m), 0.0, 1e-3);
  EXPECT_FLOAT_EQ(g.link[1].along, g.link[2].along);
  EXPECT_GT(g.link[3].along, g.link[1].along);
  const auto c = snr_colour(12.0, -10.0, 30.0);
  EXPECT_EQ(g.link[0].c[0], c[0]);
  EXPECT_EQ(g.link[0].c[1], c[1]);
  Scene idle = s;
  idle.link.active = false;
  EXPECT_TRUE(build_dynamic_geometry(idle, geometry_view(idle, CameraKind::chase)).link.empty());
  // Flown path: a segment per pair of consecutive points.
  EXPECT_EQ(g.flown.size(), 2 * (s.flown_path_m.size() - 1));
}

// ---------------------------------------------------------------- TileCover

/// Column-major perspective view-projection looking from `eye` along +y (up +z), as the
/// renderer builds them: a camera among the geometry, so that some of it is behind.
ClipMatrix camera_matrix(double ex, double ey, double ez, double fovy_deg, double aspect) {
  const double f = 1.0 / std::tan(fovy_deg * std::numbers::pi / 360.0), n = 0.1, far = 1000.0;
  // view: x -> x, z -> y (up), y -> -z (forward)
  double v[16] = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, -ex, -ez, ey, 1};
  double p[16] = {f / aspect,
                  0,
                  0,
                  0,
                  0,
                  f,
                  0,
                  0,
                  0,
                  0,
                  (far + n) / (n - far),
                  -1,
                  0,
                  0,
                  2 * far * n / (n - far),
                  0};
  ClipMatrix m{};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += p[k * 4 + r] * v[c * 4 + k];
      m[static_cast<std::size_t>(c * 4 + r)] = float(s);
    }
  }
  return m;
}

/// Window pixel of a world point, or nothing if it is behind the near plane.
std::optional<std::array<double, 2>> window(const ClipMatrix& m, const double p[3], double vx,
                                            double vy, double vw, double vh) {
  double c[4];
  for (int r = 0; r < 4; ++r) {
    c[r] = m[static_cast<std::size_t>(r)] * p[0] + m[static_cast<std::size_t>(4 + r)] * p[1] +
           m[static_cast<std::size_t>(8 + r)] * p[2] + m[static_cast<std::size_t>(12 + r)];
  }
  if (c[2] + c[3] < 0 || c[3] <= 0) return std::nullopt;
  return std::array<double, 2>{vx + (c[0] / c[3] + 1) * 0.5 * vw,
                               vy + (c[1] / c[3] + 1) * 0.5 * vh};
}

MeshVertex vertex(double x, double y, double z) {
  return {{float(x), float(y), float(z)}, {0, 0, 1}, {1, 1, 1, 1}};
}

TEST(TileCover, EveryPixelATriangleReachesIsInACoveredTile) {
  // Random triangles around and behind a camera; points sampled densely in each triangle
  // that project into the frame must land in covered tiles. The cover must be conservative,
  // or the renderer would drop parts of objects.
  const int W = 320, H = 180, T = 32;
  const ClipMatrix m = camera_matrix(0, 0, 2, 60, double(W) / H);
  std::uint32_t seed = 12345;
  auto rnd = [&seed](double lo, double hi) {
    seed = seed * 1664525u + 1013904223u;
    return lo + (hi - lo) * (seed >> 8) / double(1u << 24);
  };
  std::size_t checked = 0;
  for (int t = 0; t < 300; ++t) {
    std::vector<MeshVertex> tri;
    const double cx = rnd(-30, 30), cy = rnd(-5, 60), cz = rnd(-5, 10), size = rnd(0.05, 8);
    for (int k = 0; k < 3; ++k) {
      tri.push_back(vertex(cx + rnd(-size, size), cy + rnd(-size, size), cz + rnd(-size, size)));
    }
    TileCover cover(W, H, T);
    cover.add_triangles(m, tri, 0, tri.size());
    for (int i = 0; i <= 40; ++i) {
      for (int j = 0; i + j <= 40; ++j) {
        const double a = i / 40.0, b = j / 40.0, c = 1 - a - b;
        double p[3];
        for (int k = 0; k < 3; ++k) p[k] = a * tri[0].p[k] + b * tri[1].p[k] + c * tri[2].p[k];
        const auto px = window(m, p, 0, 0, W, H);
        if (!px || (*px)[0] < 0 || (*px)[1] < 0 || (*px)[0] >= W || (*px)[1] >= H) continue;
        ++checked;
        ASSERT_TRUE(cover.covered(int((*px)[0]) / T, int((*px)[1]) / T))
            << "triangle " << t << " point " << (*px)[0] << ", " << (*px)[1];
      }
    }
  }
  EXPECT_GT(checked, 10000u);  // the test saw a good part of the frame
}

TEST(TileCover, EveryPixelAWideSegmentReachesIsInACoveredTile) {
  const int W = 320, H = 180, T = 32;
  const ClipMatrix m = camera_matrix(0, 0, 2, 60, double(W) / H);
  std::uint32_t seed = 777;
  auto rnd = [&seed](double lo, double hi) {
    seed = seed * 1664525u + 1013904223u;
    return lo + (hi - lo) * (seed >> 8) / double(1u << 24);
  };
  const double reach = 4.0;  // px from the segment in x and y
  std::size_t checked = 0;
  for (int t = 0; t < 200; ++t) {
    // Long segments, many crossing the near plane (one end behind the camera).
    std::vector<LineVertex> seg(2);
    for (LineVertex& v : seg) {
      v.p[0] = float(rnd(-100, 100));
      v.p[1] = float(rnd(-30, 200));
      v.p[2] = float(rnd(-10, 30));
    }
    TileCover cover(W, H, T);
    cover.add_segments(m, seg, 0, 2, reach);
    for (int i = 0; i <= 400; ++i) {
      double p[3];
      for (int k = 0; k < 3; ++k) p[k] = seg[0].p[k] + (seg[1].p[k] - seg[0].p[k]) * i / 400.0;
      const auto px = window(m, p, 0, 0, W, H);
      if (!px) continue;
      for (double dx : {-reach, 0.0, reach}) {
        for (double dy : {-reach, 0.0, reach}) {
          const double x = (*px)[0] + dx, y = (*px)[1] + dy;
          if (x < 0 || y < 0 || x >= W || y >= H) continue;
          ++checked;
          ASSERT_TRUE(cover.covered(int(x) / T, int(y) / T)) << "segment " << t;
        }
      }
    }
  }
  EXPECT_GT(checked, 5000u);
}

TEST(TileCover, CoversLittleMoreThanTheGeometryAndFollowsTheViewport) {
  const int W = 640, H = 360, T = 32;
  ClipMatrix identity{};
  for (std::size_t i = 0; i < 4; ++i) identity[i * 5] = 1.0f;  // clip = world
  // A small triangle around the middle of the viewport: one or two tiles, not the frame.
  const std::vector<MeshVertex> tri = {vertex(-0.01, -0.01, 0), vertex(0.01, -0.01, 0),
                                       vertex(0, 0.01, 0)};
  TileCover whole(W, H, T);
  whole.add_triangles(identity, tri, 0, 3);
  EXPECT_GE(whole.covered_count(), 1u);
  EXPECT_LE(whole.covered_count(), 4u);
  EXPECT_TRUE(whole.covered(W / 2 / T, H / 2 / T));
  // The same in a viewport in the right half of the frame: the tile under its middle.
  TileCover right(W, H, T);
  right.set_viewport(W / 2, 0, W / 2, H);
  right.add_triangles(identity, tri, 0, 3);
  EXPECT_TRUE(right.covered(3 * W / 4 / T, H / 2 / T));
  EXPECT_FALSE(right.covered(W / 2 / T, H / 2 / T));
  // A long diagonal segment covers a band of tiles, not its bounding box.
  const std::vector<LineVertex> diag = {{{-1, -1, 0}, {1, 1, 1, 1}, 0},
                                        {{1, 1, 0}, {1, 1, 1, 1}, 0}};
  TileCover band(W, H, T);
  band.add_segments(identity, diag, 0, 2, 2.0);
  const std::size_t all = std::size_t(band.cols()) * std::size_t(band.rows());
  EXPECT_LT(band.covered_count(), all / 3);
  EXPECT_TRUE(band.covered(0, 0));
  EXPECT_TRUE(band.covered(band.cols() - 1, band.rows() - 1));
  EXPECT_FALSE(band.covered(band.cols() - 1, 0));
  // Geometry wholly behind the near plane covers nothing.
  const std::vector<MeshVertex> behind = {vertex(0, 0, -2), vertex(0.5, 0, -2), vertex(0, 0.5, -2)};
  TileCover none(W, H, T);
  none.add_triangles(identity, behind, 0, 3);
  EXPECT_EQ(none.covered_count(), 0u);
  // Rectangles: runs of covered tiles in a row, exactly the covered tiles.
  std::size_t tiles = 0;
  for (const TileCover::Rect& r : band.rects()) {
    EXPECT_EQ(r.y1 - r.y0 <= T, true);
    tiles += std::size_t((r.x1 - r.x0 + T - 1) / T);
  }
  EXPECT_EQ(tiles, band.covered_count());
}

}  // namespace
}  // namespace skyrelay::render
