// The frame geometry built on the CPU (no GL): what is static stays put and independent of
// the frame's state, what is dynamic follows the UAV and the GN states, sizes and bounds are
// those of the scene.

#include "skyrelay/render/geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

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
  const GeometryView top = geometry_view(s, CameraKind::top);
  EXPECT_FALSE(top.perspective);
  EXPECT_NEAR(top.uav_scale * s.uav.frame_diagonal_m, s.area_side_m / 13.0, 1e-9);
  EXPECT_TRUE(geometry_view(s, CameraKind::orbit).perspective);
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

}  // namespace
}  // namespace skyrelay::render
