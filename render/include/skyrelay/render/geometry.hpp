#pragma once
// The 3D geometry of a frame, built on the CPU with no GL around (target
// skyrelay::render_scene), so it can be tested on its own; render::Renderer uploads and draws
// it. World frame and units as in scene.hpp: metres, x, y on the ground, z up.
//
// The geometry comes in two parts. The static world depends only on what stays fixed during
// a run (area, base station, GN positions, planned path; StaticWorld) and the camera kind:
// the renderer builds it once and keeps it in GPU buffers until the StaticWorld changes. The
// dynamic part (GN states and shares, UAV, flown path, link) is rebuilt every frame.

#include <vector>

#include "skyrelay/render/scene.hpp"

namespace skyrelay::render {

enum class CameraKind {
  chase,  ///< perspective, behind and above the UAV along its heading
  top,    ///< orthographic map of the whole area, north (+y) up
  orbit,  ///< perspective, circling the area centre
};

/// A triangle corner: position (world, m), normal (unit; zero = unlit: glows, halos), RGBA
/// in [0, 1]. Triangles are consecutive triples.
struct MeshVertex {
  float p[3], n[3], c[4];
};

/// A line end: position (world, m), RGBA in [0, 1], and `along`, metres from the start of its
/// polyline (dash pattern). Segments are consecutive pairs.
struct LineVertex {
  float p[3], c[4], along;
};

/// What the geometry depends on besides the scene: the camera kind decides whether GN poles,
/// spheres, the UAV's shadow and drop line are drawn (perspective) or the map halo (top), and
/// how much the UAV is enlarged to stay visible.
struct GeometryView {
  bool perspective = true;
  double uav_scale = 1.0;  ///< the UAV is drawn this many times its real size
};

GeometryView geometry_view(const Scene& scene, CameraKind camera);

/// The parts of a Scene that do not change between frames of one run.
struct StaticWorld {
  double area_side_m = 0.0;
  Vec3 bs_position_m;
  std::vector<Vec3> gn_positions_m;
  std::vector<Vec3> planned_path_m;
};

StaticWorld static_world(const Scene& scene);
/// Exact comparison: equal worlds build identical static geometry.
bool operator==(const StaticWorld& a, const StaticWorld& b);

struct StaticGeometry {
  std::vector<MeshVertex> ground;   ///< one quad (2 triangles) at z = 0, 24 area sides across
  double ground_half_m = 0.0;       ///< the ground quad spans [-ground_half_m, ground_half_m]^2
  std::vector<MeshVertex> opaque;   ///< GN bit-share tracks and poles, BS disc and tower
  std::vector<LineVertex> planned;  ///< the planned path
};

struct DynamicGeometry {
  /// GN discs in their state colour. Drawn before the static world: the triangle order
  /// decides depth-test ties, and a GN's pole passes through its disc.
  std::vector<MeshVertex> gn_discs;
  std::vector<MeshVertex> opaque;       ///< GN share arcs and spheres (state colour), the UAV
  std::vector<MeshVertex> translucent;  ///< served-GN halos, rotor discs, UAV shadow / map halo
  std::vector<LineVertex> flown;        ///< the flown path
  std::vector<LineVertex> drop;         ///< UAV to the ground below it (perspective only)
  std::vector<LineVertex> link;         ///< GN -> UAV -> BS while a GN is served
};

StaticGeometry build_static_geometry(const StaticWorld& world, const GeometryView& view);
DynamicGeometry build_dynamic_geometry(const Scene& scene, const GeometryView& view);

}  // namespace skyrelay::render
