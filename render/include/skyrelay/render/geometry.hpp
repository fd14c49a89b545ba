#pragma once
// The 3D geometry of a frame, built on the CPU with no GL around (target
// skyrelay::render_scene), so it can be tested on its own; render::Renderer uploads and draws
// it. World frame and units as in scene.hpp: metres, x, y on the ground, z up.
//
// The geometry comes in two parts. The static world depends only on what stays fixed during
// a run (area, base station, GN positions, planned path; StaticWorld) and the camera kind:
// the renderer builds it once and keeps it in GPU buffers until the StaticWorld changes. The
// dynamic part (GN states and shares, UAV, flown path, link) is rebuilt every frame.

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include "skyrelay/common/names.hpp"
#include "skyrelay/render/scene.hpp"

namespace skyrelay::render {

enum class CameraKind {
  chase,  ///< perspective, behind and above the UAV along its heading
  top,    ///< orthographic map, north (+y) up, of the flight or the whole area (TopExtent)
  orbit,  ///< perspective, circling the area centre
};

/// What the top view shows: the flight (its path, the GNs it serves and the BS) or the whole
/// area.
enum class TopExtent { flight, full };

/// The one name table of each choice (command line, messages).
inline constexpr NameTable<CameraKind, 3> kCameraNames{
    {{"chase", CameraKind::chase}, {"top", CameraKind::top}, {"orbit", CameraKind::orbit}}};
inline constexpr NameTable<TopExtent, 2> kTopExtentNames{
    {{"flight", TopExtent::flight}, {"full", TopExtent::full}}};

using skyrelay::name_of;  // the tables' look-ups (common/names.hpp)
using skyrelay::value_of;

/// A rectangle on the ground, metres, x0 < x1 and y0 < y1.
struct GroundRect {
  double x0_m = 0.0, y0_m = 0.0, x1_m = 0.0, y1_m = 0.0;
  double width_m() const { return x1_m - x0_m; }
  double height_m() const { return y1_m - y0_m; }
};

/// The ground the top view shows. full: the area and a 4 % margin. flight: the bounding box
/// of the planned path, the GNs that receive bits during the flight (target_bits > 0) and the
/// BS, grown by a margin (12 % of its larger side, which is at least a fifth of the area's
/// side); it depends only on what is fixed for a run, so the view holds still, unless the
/// flown path or the UAV leaves it: then they are included too.
GroundRect top_view_extent(const Scene& scene, TopExtent extent);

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
/// spheres, the UAV's shadow and drop line are drawn (perspective) or the map halo (top), how
/// much the UAV is enlarged to stay visible, and the size of the markers.
struct GeometryView {
  bool perspective = true;
  double uav_scale = 1.0;  ///< the UAV is drawn this many times its real size
  /// GN and BS markers are sized in proportion to this span (GN disc radius 1.1 % of it): the
  /// area's side, or in the top view the side of the ground it shows (over 1.08).
  double marker_span_m = 1.0;
};
bool operator==(const GeometryView& a, const GeometryView& b);

GeometryView geometry_view(const Scene& scene, CameraKind camera,
                           TopExtent extent = TopExtent::flight);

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

/// A view-projection matrix, column-major (as glUniformMatrix4fv takes it): world (m) to clip
/// coordinates.
using ClipMatrix = std::array<float, 16>;

/// The screen tiles that triangles and line segments may touch, found on the CPU. The cover
/// is conservative: a pixel any of them reaches lies in a covered tile (a covered tile may
/// stay empty). The renderer resolves its multisampled layer of objects only there: in most
/// frames the objects reach a small part of the screen. Pixels in window coordinates as in
/// GL: x right, y up from the bottom-left corner. Geometry is clipped at the near plane
/// (z_clip >= -w_clip) as GL clips it.
class TileCover {
 public:
  TileCover(int width_px, int height_px, int tile_px);
  /// Where clip space lands: the GL viewport (pixels, from the bottom-left corner); the whole
  /// frame unless set.
  void set_viewport(int x_px, int y_px, int width_px, int height_px);

  /// Triangles v[first .. first + count) (consecutive triples).
  void add_triangles(const ClipMatrix& vp, const std::vector<MeshVertex>& v, std::size_t first,
                     std::size_t count);
  /// Segments v[first .. first + count) (consecutive pairs); a drawn pixel lies at most
  /// reach_px from the projected segment in x and in y.
  void add_segments(const ClipMatrix& vp, const std::vector<LineVertex>& v, std::size_t first,
                    std::size_t count, double reach_px);
  /// Every tile touching the pixel rectangle [x0, x1] x [y0, y1].
  void add_rect(double x0_px, double y0_px, double x1_px, double y1_px);
  void add_all();

  int cols() const { return cols_; }
  int rows() const { return rows_; }
  int tile_px() const { return tile_px_; }
  bool covered(int col, int row) const {
    return covered_[static_cast<std::size_t>(row) * static_cast<std::size_t>(cols_) +
                    static_cast<std::size_t>(col)] != 0;
  }
  std::size_t covered_count() const;

  /// Pixels [x0, x1) x [y0, y1), window coordinates, within the frame.
  struct Rect {
    int x0, y0, x1, y1;
  };
  /// The covered tiles as rectangles: runs of covered tiles along each row of tiles.
  std::vector<Rect> rects() const;

 private:
  int width_px_, height_px_, tile_px_, cols_, rows_;
  double vx_ = 0.0, vy_ = 0.0, vw_, vh_;  // viewport
  std::vector<unsigned char> covered_;
};

}  // namespace skyrelay::render
