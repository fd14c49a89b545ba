// The frame's 3D geometry on the CPU: meshes in world coordinates, ready to upload. No GL
// here (see geometry.hpp); renderer.cpp draws what this builds. The order of triangles is the
// drawing order, which decides ties of the depth test, so it is kept stable.

#include "skyrelay/render/geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "colour.hpp"

namespace skyrelay::render {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

using detail::Rgba;
using detail::rgba;
using detail::v3;
Rgba shade(Rgba c, float k) {
  return {c.r * k, c.g * k, c.b * k, c.a};
}

/// Triangles with normals; everything built in world coordinates through `xf`.
struct Mesh {
  std::vector<MeshVertex>& v;
  Eigen::Affine3d xf = Eigen::Affine3d::Identity();

  void vert(const Vector3d& p, const Vector3d& n, Rgba c) {
    const Vector3d wp = xf * p;
    Vector3d wn = xf.linear() * n;
    if (wn.squaredNorm() > 0) wn.normalize();
    v.push_back({{float(wp.x()), float(wp.y()), float(wp.z())},
                 {float(wn.x()), float(wn.y()), float(wn.z())},
                 {c.r, c.g, c.b, c.a}});
  }
  void tri(const Vector3d& a, const Vector3d& b, const Vector3d& c, Rgba col) {
    const Vector3d n = (b - a).cross(c - a);
    vert(a, n, col);
    vert(b, n, col);
    vert(c, n, col);
  }
  void quad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d, Rgba col) {
    tri(a, b, c, col);
    tri(a, c, d, col);
  }
  /// Box centred at c with half extents h, rotated by r (body axes).
  void box(const Vector3d& c, const Vector3d& h, Rgba col,
           const Matrix3d& r = Matrix3d::Identity()) {
    Vector3d corner[8];
    for (int i = 0; i < 8; ++i) {
      corner[i] = c + r * Vector3d((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(),
                                   (i & 4 ? 1 : -1) * h.z());
    }
    quad(corner[0], corner[2], corner[3], corner[1], shade(col, 0.9f));  // -z
    quad(corner[4], corner[5], corner[7], corner[6], col);               // +z
    quad(corner[0], corner[1], corner[5], corner[4], col);               // -y
    quad(corner[2], corner[6], corner[7], corner[3], col);               // +y
    quad(corner[0], corner[4], corner[6], corner[2], col);               // -x
    quad(corner[1], corner[3], corner[7], corner[5], col);               // +x
  }
  /// Frustum of a cylinder from base (radius r0) to base + axis (radius r1), with caps.
  void cylinder(const Vector3d& base, const Vector3d& axis, double r0, double r1, int segments,
                Rgba col, bool caps = true) {
    const Vector3d a = axis.normalized();
    const Vector3d u =
        (std::abs(a.z()) < 0.9 ? a.cross(Vector3d::UnitZ()) : a.cross(Vector3d::UnitX()))
            .normalized();
    const Vector3d w = a.cross(u);
    const Vector3d top = base + axis;
    for (int i = 0; i < segments; ++i) {
      const double t0 = 2 * kPi * i / segments, t1 = 2 * kPi * (i + 1) / segments;
      const Vector3d d0 = std::cos(t0) * u + std::sin(t0) * w;
      const Vector3d d1 = std::cos(t1) * u + std::sin(t1) * w;
      const Vector3d n0 = d0 * axis.norm() + a * (r0 - r1), n1 = d1 * axis.norm() + a * (r0 - r1);
      vert(base + r0 * d0, n0, col);
      vert(base + r0 * d1, n1, col);
      vert(top + r1 * d1, n1, col);
      vert(base + r0 * d0, n0, col);
      vert(top + r1 * d1, n1, col);
      vert(top + r1 * d0, n0, col);
      if (caps) {
        if (r1 > 0) {
          vert(top, a, col);
          vert(top + r1 * d0, a, col);
          vert(top + r1 * d1, a, col);
        }
        if (r0 > 0) {
          vert(base, -a, col);
          vert(base + r0 * d1, -a, col);
          vert(base + r0 * d0, -a, col);
        }
      }
    }
  }
  void sphere(const Vector3d& c, double r, Rgba col, int rings = 8, int segments = 14) {
    auto at = [&](int i, int j) {
      const double th = kPi * i / rings, ph = 2 * kPi * j / segments;
      return Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    };
    for (int i = 0; i < rings; ++i) {
      for (int j = 0; j < segments; ++j) {
        const Vector3d a = at(i, j), b = at(i + 1, j), d = at(i, j + 1), e = at(i + 1, j + 1);
        vert(c + r * a, a, col);
        vert(c + r * b, b, col);
        vert(c + r * e, e, col);
        vert(c + r * a, a, col);
        vert(c + r * e, e, col);
        vert(c + r * d, d, col);
      }
    }
  }
  /// Flat annulus sector in the plane z = c.z, facing up, angles from +x counter-clockwise.
  void ring(const Vector3d& c, double r0, double r1, double a0, double a1, Rgba col,
            bool lit = true) {
    const int segments = std::max(3, static_cast<int>(std::ceil(48 * (a1 - a0) / (2 * kPi))));
    const Vector3d n = lit ? Vector3d(Vector3d::UnitZ()) : Vector3d(Vector3d::Zero());
    for (int i = 0; i < segments; ++i) {
      const double t0 = a0 + (a1 - a0) * i / segments, t1 = a0 + (a1 - a0) * (i + 1) / segments;
      const Vector3d d0(std::cos(t0), std::sin(t0), 0), d1(std::cos(t1), std::sin(t1), 0);
      vert(c + r0 * d0, n, col);
      vert(c + r1 * d0, n, col);
      vert(c + r1 * d1, n, col);
      vert(c + r0 * d0, n, col);
      vert(c + r1 * d1, n, col);
      vert(c + r0 * d1, n, col);
    }
  }
};

struct Lines {
  std::vector<LineVertex>& v;
  void segment(const Vector3d& a, const Vector3d& b, Rgba ca, Rgba cb, double along_a,
               double along_b) {
    v.push_back(
        {{float(a.x()), float(a.y()), float(a.z())}, {ca.r, ca.g, ca.b, ca.a}, float(along_a)});
    v.push_back(
        {{float(b.x()), float(b.y()), float(b.z())}, {cb.r, cb.g, cb.b, cb.a}, float(along_b)});
  }
  /// A polyline; `along` runs in metres from its start (dashes).
  void polyline(const std::vector<Vector3d>& pts, Rgba c, double start_along = 0.0) {
    double s = start_along;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const double len = (pts[i] - pts[i - 1]).norm();
      if (len <= 0) continue;
      segment(pts[i - 1], pts[i], c, c, s, s + len);
      s += len;
    }
  }
};

/// Body (x forward) to world for the drawn UAV, enlarged by `scale`.
Eigen::Affine3d uav_pose(const Uav& u, double scale) {
  const Eigen::Quaterniond q(u.attitude_wxyz[0], u.attitude_wxyz[1], u.attitude_wxyz[2],
                             u.attitude_wxyz[3]);
  const Eigen::Quaterniond qn = q.norm() > 1e-9 ? q.normalized() : Eigen::Quaterniond::Identity();
  // Kinematic logs have no attitude; yaw the level body to the heading.
  const bool level = std::abs(qn.w()) > 1.0 - 1e-12;
  const Eigen::Quaterniond body =
      level ? Eigen::Quaterniond(Eigen::AngleAxisd(u.heading_rad, Vector3d::UnitZ())) : qn;
  return Eigen::Translation3d(v3(u.position_m)) * body * Eigen::Scaling(scale);
}

void build_uav(Mesh& m, const Uav& u, double scale) {
  m.xf = uav_pose(u, scale);
  const double d = std::max(u.frame_diagonal_m, 0.1);
  const double arm = d / 2, rotor_r = 0.24 * d;
  const Rgba dark{0.16f, 0.17f, 0.20f, 1}, carbon{0.24f, 0.25f, 0.28f, 1};
  const Rgba shell{0.90f, 0.91f, 0.93f, 1}, nose{0.95f, 0.35f, 0.10f, 1};
  // Hull, canopy and a bright nose so the heading reads at a glance.
  m.box({0, 0, 0}, {0.16 * d, 0.12 * d, 0.045 * d}, dark);
  m.box({0.01 * d, 0, 0.06 * d}, {0.12 * d, 0.09 * d, 0.02 * d}, shell);
  m.box({0.17 * d, 0, 0.0}, {0.025 * d, 0.07 * d, 0.03 * d}, nose);
  m.sphere({-0.10 * d, 0, 0.09 * d}, 0.025 * d, {0.2f, 0.9f, 0.3f, 1}, 4, 8);  // GPS puck
  for (int i = 0; i < 4; ++i) {
    // X configuration: motor i at 45 deg + 90 deg i from the nose.
    const double a = kPi / 4 + kPi / 2 * i;
    const Vector3d dir(std::cos(a), std::sin(a), 0);
    const Matrix3d r = Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix();
    m.box(dir * arm * 0.5, {arm * 0.5, 0.018 * d, 0.014 * d}, carbon, r);
    const Vector3d motor = dir * arm;
    m.cylinder(motor - Vector3d(0, 0, 0.02 * d), {0, 0, 0.07 * d}, 0.045 * d, 0.04 * d, 12,
               i < 2 ? Rgba{0.85f, 0.20f, 0.15f, 1} : dark);  // front motors red
    // Two blades at the drawn angle (alternating spin direction is in the angle).
    const Vector3d hub = motor + Vector3d(0, 0, 0.06 * d);
    const Matrix3d br =
        Eigen::AngleAxisd(u.rotor_angle_rad[static_cast<std::size_t>(i)], Vector3d::UnitZ())
            .toRotationMatrix();
    m.box(hub, {rotor_r, 0.022 * d, 0.004 * d}, {0.10f, 0.10f, 0.12f, 1}, br);
    m.cylinder(hub - Vector3d(0, 0, 0.005 * d), {0, 0, 0.02 * d}, 0.02 * d, 0.012 * d, 8, shell);
  }
  // Landing skids.
  for (double side : {-1.0, 1.0}) {
    m.box({0, side * 0.10 * d, -0.10 * d}, {0.008 * d, 0.008 * d, 0.06 * d}, carbon);
    m.box({0, side * 0.10 * d, -0.16 * d}, {0.17 * d, 0.012 * d, 0.008 * d}, carbon);
  }
  // The payload, drawn as what it is, at its real size relative to the frame.
  if (u.payload == PayloadKind::ris && u.ris_elements > 0) {
    const int n = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(u.ris_elements))));
    const double panel = n * std::max(u.ris_element_side_m, 1e-4);
    const int tiles = std::min(n, 12);  // element tiles beyond ~12 per side are sub-pixel
    const double t = panel / tiles, z = -0.12 * d;
    m.box({0, 0, z + 0.03 * d}, {0.03 * d, 0.03 * d, 0.03 * d}, carbon);
    m.box({0, 0, z}, {panel / 2 + 0.01 * d, panel / 2 + 0.01 * d, 0.006 * d},
          {0.25f, 0.25f, 0.30f, 1});
    for (int i = 0; i < tiles; ++i) {
      for (int j = 0; j < tiles; ++j) {
        const bool odd = (i + j) % 2 != 0;
        const Rgba c = odd ? Rgba{0.20f, 0.70f, 0.75f, 1} : Rgba{0.75f, 0.80f, 0.85f, 1};
        const Vector3d cc(-panel / 2 + (i + 0.5) * t, -panel / 2 + (j + 0.5) * t, z - 0.0065 * d);
        // The face looks down at the ground, so it carries the colour.
        m.quad(cc + Vector3d(-0.45 * t, -0.45 * t, 0), cc + Vector3d(-0.45 * t, 0.45 * t, 0),
               cc + Vector3d(0.45 * t, 0.45 * t, 0), cc + Vector3d(0.45 * t, -0.45 * t, 0), c);
        m.quad(cc + Vector3d(-0.45 * t, -0.45 * t, 0.013 * d),
               cc + Vector3d(0.45 * t, -0.45 * t, 0.013 * d),
               cc + Vector3d(0.45 * t, 0.45 * t, 0.013 * d),
               cc + Vector3d(-0.45 * t, 0.45 * t, 0.013 * d), c);
      }
    }
  } else if (u.payload == PayloadKind::fdr && u.fdr_antennas > 0) {
    // Antennas at lambda/2 along the body diagonal: transmit half orange, receive half blue.
    const int n = u.fdr_antennas;
    const double spacing = std::max(u.fdr_antenna_spacing_m, 1e-3);
    const double len = spacing * (n - 1);
    const Vector3d axis = Vector3d(1, 1, 0).normalized();
    const Matrix3d r = Eigen::AngleAxisd(kPi / 4, Vector3d::UnitZ()).toRotationMatrix();
    const double z = -0.09 * d;
    m.box({0, 0, z}, {len / 2 + 0.02 * d, 0.015 * d, 0.01 * d}, carbon, r);
    for (int i = 0; i < n; ++i) {
      const Vector3d base = axis * (-len / 2 + spacing * i) + Vector3d(0, 0, z);
      const bool tx = i < n / 2;
      const Rgba c = tx ? Rgba{1.0f, 0.55f, 0.10f, 1} : Rgba{0.20f, 0.45f, 0.95f, 1};
      m.cylinder(base, {0, 0, -0.14 * d}, 0.010 * d, 0.010 * d, 6, {0.8f, 0.8f, 0.8f, 1});
      m.sphere(base + Vector3d(0, 0, -0.14 * d), 0.018 * d, c, 4, 8);
    }
  }
  m.xf = Eigen::Affine3d::Identity();
}

void build_rotor_discs(Mesh& m, const Uav& u, double scale) {
  m.xf = uav_pose(u, scale);
  const double d = std::max(u.frame_diagonal_m, 0.1);
  for (int i = 0; i < 4; ++i) {
    const double a = kPi / 4 + kPi / 2 * i;
    const Vector3d hub = Vector3d(std::cos(a), std::sin(a), 0) * d / 2 + Vector3d(0, 0, 0.06 * d);
    // Thrust colours the blur disc: pale at idle, saturated orange above hover thrust.
    const double ratio =
        u.hover_thrust_n > 0 ? u.thrust_n[static_cast<std::size_t>(i)] / u.hover_thrust_n : 1.0;
    const float k = static_cast<float>(std::clamp(ratio / 2.0, 0.0, 1.0));
    const Rgba c{0.55f + 0.45f * k, 0.75f - 0.3f * k, 0.95f - 0.8f * k, 0.18f + 0.22f * k};
    m.ring(hub, 0.0, 0.24 * d, 0, 2 * kPi, c, false);
  }
  m.xf = Eigen::Affine3d::Identity();
}

void build_tower(Mesh& m, const Vector3d& bs, double side) {
  const double hgt = std::max(bs.z(), 1.0);
  const double w0 = std::max(0.10 * hgt, side * 0.004), w1 = w0 * 0.35;
  const Vector3d base(bs.x(), bs.y(), 0.0);
  // Red/white banded mast, square taper: the classic radio tower silhouette.
  const int bands = 5;
  for (int i = 0; i < bands; ++i) {
    const double z0 = hgt * i / bands, z1 = hgt * (i + 1) / bands;
    const double r0 = w0 + (w1 - w0) * z0 / hgt, r1 = w0 + (w1 - w0) * z1 / hgt;
    const Rgba c = i % 2 == 0 ? Rgba{0.85f, 0.18f, 0.15f, 1} : Rgba{0.95f, 0.95f, 0.95f, 1};
    m.cylinder(base + Vector3d(0, 0, z0), {0, 0, z1 - z0}, r0, r1, 4, c);  // capped: closed
  }
  // Antenna sectors around the top.
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * kPi * k / 3;
    const Vector3d dir(std::cos(a), std::sin(a), 0);
    const Matrix3d r = Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix();
    m.box(base + dir * (w1 * 1.6) + Vector3d(0, 0, hgt * 0.9), {w1 * 0.3, w1 * 0.9, hgt * 0.09},
          {0.92f, 0.92f, 0.90f, 1}, r);
  }
  m.sphere(base + Vector3d(0, 0, hgt + w1 * 0.6), w1 * 0.6, {1.0f, 0.25f, 0.2f, 1}, 4, 8);
}

double side_of(double area_side_m) {
  return std::max(area_side_m, 1.0);
}

}  // namespace

GroundRect top_view_extent(const Scene& sc, TopExtent extent) {
  const double side = side_of(sc.area_side_m);
  if (extent == TopExtent::full) {
    const double h = 0.54 * side;
    return {-h, -h, h, h};
  }
  GroundRect r{INFINITY, INFINITY, -INFINITY, -INFINITY};
  auto add = [&r](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    r.x0_m = std::min(r.x0_m, x);
    r.y0_m = std::min(r.y0_m, y);
    r.x1_m = std::max(r.x1_m, x);
    r.y1_m = std::max(r.y1_m, y);
  };
  auto grown = [side](GroundRect b) {
    // At least a fifth of the area across, so that a hover over one spot still shows its
    // neighbourhood; then the margin, which also keeps markers at the edge whole.
    const double min_span = 0.2 * side;
    for (auto [lo, hi] : {std::pair{&b.x0_m, &b.x1_m}, std::pair{&b.y0_m, &b.y1_m}}) {
      if (*hi - *lo < min_span) {
        const double c = 0.5 * (*lo + *hi);
        *lo = c - 0.5 * min_span;
        *hi = c + 0.5 * min_span;
      }
    }
    const double margin = 0.12 * std::max(b.width_m(), b.height_m());
    return GroundRect{b.x0_m - margin, b.y0_m - margin, b.x1_m + margin, b.y1_m + margin};
  };
  add(sc.bs_position_m.x, sc.bs_position_m.y);
  for (const Vec3& p : sc.planned_path_m) add(p.x, p.y);
  for (const GroundNode& g : sc.gns) {
    if (g.target_bits > 0) add(g.position_m.x, g.position_m.y);
  }
  if (!(r.x0_m <= r.x1_m && r.y0_m <= r.y1_m)) return top_view_extent(sc, TopExtent::full);
  GroundRect box = grown(r);
  bool inside = true;
  auto within = [&box](const Vec3& p) {
    return !(std::isfinite(p.x) && std::isfinite(p.y)) ||
           (p.x >= box.x0_m && p.x <= box.x1_m && p.y >= box.y0_m && p.y <= box.y1_m);
  };
  for (const Vec3& p : sc.flown_path_m) inside = inside && within(p);
  inside = inside && within(sc.uav.position_m);
  if (!inside) {
    for (const Vec3& p : sc.flown_path_m) add(p.x, p.y);
    add(sc.uav.position_m.x, sc.uav.position_m.y);
    box = grown(r);
  }
  return box;
}

bool operator==(const GeometryView& a, const GeometryView& b) {
  return a.perspective == b.perspective && a.uav_scale == b.uav_scale &&
         a.marker_span_m == b.marker_span_m;
}

GeometryView geometry_view(const Scene& sc, CameraKind camera, TopExtent extent) {
  const double side = side_of(sc.area_side_m);
  const double d = std::max(sc.uav.frame_diagonal_m, 0.1);
  GeometryView v;
  v.marker_span_m = side;
  switch (camera) {
    case CameraKind::chase:
      break;
    case CameraKind::orbit:
      v.uav_scale = std::max(1.0, side / 28.0 / d);
      break;
    case CameraKind::top: {
      const GroundRect r = top_view_extent(sc, extent);
      v.perspective = false;
      v.marker_span_m = std::max(r.width_m(), r.height_m()) / 1.08;
      v.uav_scale = std::max(1.0, v.marker_span_m / 13.0 / d);
      break;
    }
  }
  return v;
}

StaticWorld static_world(const Scene& sc) {
  StaticWorld w;
  w.area_side_m = sc.area_side_m;
  w.bs_position_m = sc.bs_position_m;
  w.gn_positions_m.reserve(sc.gns.size());
  for (const GroundNode& g : sc.gns) w.gn_positions_m.push_back(g.position_m);
  w.planned_path_m = sc.planned_path_m;
  return w;
}

namespace {
bool same(const Vec3& a, const Vec3& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}
bool same(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [](const Vec3& x, const Vec3& y) { return same(x, y); });
}
}  // namespace

bool operator==(const StaticWorld& a, const StaticWorld& b) {
  return a.area_side_m == b.area_side_m && same(a.bs_position_m, b.bs_position_m) &&
         same(a.gn_positions_m, b.gn_positions_m) && same(a.planned_path_m, b.planned_path_m);
}

StaticGeometry build_static_geometry(const StaticWorld& world, const GeometryView& view) {
  StaticGeometry out;
  const double side = side_of(world.area_side_m);
  {
    // One big quad, shaded procedurally by the ground shader (grid, boundary, fog).
    const float g = float(side * 12.0);
    out.ground_half_m = g;
    out.ground = {{{-g, -g, 0}, {}, {}}, {{g, -g, 0}, {}, {}}, {{g, g, 0}, {}, {}},
                  {{-g, -g, 0}, {}, {}}, {{g, g, 0}, {}, {}},  {{-g, g, 0}, {}, {}}};
  }
  Mesh opaque{out.opaque};
  const double mark = std::max(view.marker_span_m, 1.0);  // marker sizes and z offsets
  const double gn_r = mark * 0.011;
  const double pole_h = mark * 0.022;
  for (const Vec3& gp : world.gn_positions_m) {
    const Vector3d p(gp.x, gp.y, 0.0);
    // The dark track under each GN's share-of-bits arc.
    opaque.ring(p + Vector3d(0, 0, mark * 4e-4), gn_r * 1.25, gn_r * 1.75, 0, 2 * kPi,
                {0.18f, 0.20f, 0.24f, 1});
    if (view.perspective) {
      opaque.cylinder(p, {0, 0, pole_h}, gn_r * 0.12, gn_r * 0.12, 6, {0.35f, 0.36f, 0.40f, 1});
    }
  }
  const Vector3d bs = v3(world.bs_position_m);
  opaque.ring(Vector3d(bs.x(), bs.y(), mark * 3e-4), 0, mark * 0.016, 0, 2 * kPi,
              {0.45f, 0.30f, 0.70f, 1});
  build_tower(opaque, bs, mark);
  std::vector<Vector3d> pts;
  for (const Vec3& p : world.planned_path_m) pts.push_back(v3(p));
  Lines planned{out.planned};
  if (pts.size() > 1) planned.polyline(pts, {1.0f, 1.0f, 1.0f, 0.95f});
  return out;
}

DynamicGeometry build_dynamic_geometry(const Scene& sc, const GeometryView& view) {
  DynamicGeometry out;
  Mesh discs{out.gn_discs}, opaque{out.opaque}, translucent{out.translucent};
  Lines flown{out.flown}, link{out.link}, drop{out.drop};
  const double mark = std::max(view.marker_span_m, 1.0);  // marker sizes and z offsets
  const Vector3d uav = v3(sc.uav.position_m);
  const double gn_r = mark * 0.011;
  const double pole_h = mark * 0.022;
  for (const GroundNode& g : sc.gns) {
    const Vector3d p(g.position_m.x, g.position_m.y, 0.0);
    const Rgba c = rgba(gn_state_colour(g.state));
    discs.ring(p + Vector3d(0, 0, mark * 7e-4), 0.0, gn_r, 0, 2 * kPi, c);  // above any ring
    // Share of its bits delivered: a gold arc clockwise from north, over the static track.
    const double share =
        g.target_bits > 0 ? std::clamp(g.delivered_bits / g.target_bits, 0.0, 1.0) : 0.0;
    const Vector3d rc = p + Vector3d(0, 0, mark * 4e-4);
    if (share > 0) {
      opaque.ring(rc + Vector3d(0, 0, mark * 1e-4), gn_r * 1.25, gn_r * 1.75,
                  kPi / 2 - 2 * kPi * share, kPi / 2, {1.0f, 0.78f, 0.10f, 1});
    }
    if (view.perspective) opaque.sphere(p + Vector3d(0, 0, pole_h), gn_r * 0.45, c);
    if (g.state != GnState::waiting) {
      // Halo so the served GN pops out from the rest.
      translucent.ring(p + Vector3d(0, 0, mark * 6e-4), gn_r * 1.9, gn_r * 2.6, 0, 2 * kPi,
                       {c.r, c.g, c.b, 0.55f}, false);
    }
  }
  build_uav(opaque, sc.uav, view.uav_scale);
  build_rotor_discs(translucent, sc.uav, view.uav_scale);
  if (!view.perspective) {
    // Top view: a yellow halo under the (enlarged) UAV so it is found at a glance.
    const double r = sc.uav.frame_diagonal_m * view.uav_scale * 0.55;
    translucent.ring(uav - Vector3d(0, 0, 0.3 * r), r * 0.82, r, 0, 2 * kPi,
                     {1.0f, 0.85f, 0.3f, 0.9f}, false);
    translucent.ring(uav - Vector3d(0, 0, 0.3 * r), 0, r * 0.82, 0, 2 * kPi,
                     {1.0f, 0.95f, 0.7f, 0.35f}, false);
  } else {
    // Shadow under the UAV and a dashed drop line: where it is over the ground.
    translucent.ring(Vector3d(uav.x(), uav.y(), mark * 5e-4), 0,
                     std::max(sc.uav.frame_diagonal_m * view.uav_scale * 0.6, mark * 0.006), 0,
                     2 * kPi, {0.05f, 0.05f, 0.08f, 0.45f}, false);
    drop.segment(Vector3d(uav.x(), uav.y(), 0.0), uav, {0.15f, 0.15f, 0.2f, 0.9f},
                 {0.15f, 0.15f, 0.2f, 0.9f}, 0.0, uav.z());
  }
  std::vector<Vector3d> pts;
  for (const Vec3& p : sc.flown_path_m) pts.push_back(v3(p));
  if (pts.size() > 1) flown.polyline(pts, {0.30f, 0.15f, 0.85f, 1.0f});
  if (sc.link.active && sc.link.gn >= 0 && static_cast<std::size_t>(sc.link.gn) < sc.gns.size()) {
    const Vec3& gp = sc.gns[static_cast<std::size_t>(sc.link.gn)].position_m;
    Vector3d g(gp.x, gp.y, view.perspective ? pole_h : mark * 1e-3);
    if (!view.perspective) {
      // Start at the ring's edge so the GN's own colour stays visible.
      const Vector3d d = Vector3d(uav.x() - gp.x, uav.y() - gp.y, 0.0);
      if (d.norm() > gn_r * 2) g += d.normalized() * gn_r * 1.75;
    }
    const Vector3d bs = v3(sc.bs_position_m);
    const Rgba c = rgba(snr_colour(sc.link.snr_db, sc.snr_scale_min_db, sc.snr_scale_max_db));
    const double l1 = (uav - g).norm();
    link.segment(g, uav, c, c, 0.0, l1);
    link.segment(uav, bs, c, c, l1, l1 + (bs - uav).norm());
  }
  return out;
}

// ---------------------------------------------------------------- screen tiles

namespace {

/// Clip coordinates (x, y, z, w) of a world point.
struct Clip {
  double x, y, z, w;
};
Clip to_clip(const ClipMatrix& m, const float p[3]) {
  auto row = [&](int r) {
    const auto i = static_cast<std::size_t>(r);
    return double(m[i]) * p[0] + double(m[4 + i]) * p[1] + double(m[8 + i]) * p[2] +
           double(m[12 + i]);
  };
  return {row(0), row(1), row(2), row(3)};
}
/// Signed distance to the near plane in clip space (GL keeps z >= -w).
double near_side(const Clip& c) {
  return c.z + c.w;
}
Clip mix(const Clip& a, const Clip& b, double t) {
  return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t,
          a.w + (b.w - a.w) * t};
}

}  // namespace

TileCover::TileCover(int width_px, int height_px, int tile_px)
    : width_px_(width_px),
      height_px_(height_px),
      tile_px_(tile_px),
      vw_(double(width_px)),
      vh_(double(height_px)) {
  if (width_px <= 0 || height_px <= 0 || tile_px <= 0) {
    throw std::invalid_argument("TileCover: sizes must be positive");
  }
  cols_ = (width_px + tile_px - 1) / tile_px;
  rows_ = (height_px + tile_px - 1) / tile_px;
  covered_.assign(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_), 0);
}

void TileCover::set_viewport(int x_px, int y_px, int width_px, int height_px) {
  vx_ = x_px;
  vy_ = y_px;
  vw_ = width_px;
  vh_ = height_px;
}

void TileCover::add_all() {
  std::fill(covered_.begin(), covered_.end(), 1);
}

void TileCover::add_rect(double x0, double y0, double x1, double y1) {
  if (!(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(x1) && std::isfinite(y1))) {
    add_all();  // cannot tell where: cover everything
    return;
  }
  if (x1 < 0 || y1 < 0 || x0 >= width_px_ || y0 >= height_px_ || x1 < x0 || y1 < y0) return;
  const auto tile = [this](double v, int n) {
    return std::clamp(static_cast<int>(std::floor(v / tile_px_)), 0, n - 1);
  };
  const int c0 = tile(x0, cols_), c1 = tile(x1, cols_);
  const int r0 = tile(y0, rows_), r1 = tile(y1, rows_);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      covered_[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_) +
               static_cast<std::size_t>(c)] = 1;
    }
  }
}

void TileCover::add_triangles(const ClipMatrix& vp, const std::vector<MeshVertex>& v,
                              std::size_t first, std::size_t count) {
  const double hw = 0.5 * vw_, hh = 0.5 * vh_;
  const std::size_t end = std::min(v.size(), first + count);
  for (std::size_t i = first; i + 3 <= end; i += 3) {
    // Clip the triangle to the near plane (Sutherland-Hodgman, one plane: at most 4 corners).
    const Clip in[3] = {to_clip(vp, v[i].p), to_clip(vp, v[i + 1].p), to_clip(vp, v[i + 2].p)};
    Clip out[4];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const Clip& a = in[k];
      const Clip& b = in[(k + 1) % 3];
      const double da = near_side(a), db = near_side(b);
      if (da >= 0) out[n++] = a;
      if ((da >= 0) != (db >= 0)) out[n++] = mix(a, b, da / (da - db));
    }
    if (n == 0) continue;
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (int k = 0; k < n; ++k) {
      // On the near plane w is the near distance (perspective) or 1 (orthographic): > 0.
      const double w = out[k].w;
      if (!(w > 0)) {  // NaN, or a degenerate matrix
        add_all();
        return;
      }
      const double x = vx_ + (out[k].x / w + 1.0) * hw, y = vy_ + (out[k].y / w + 1.0) * hh;
      if (!std::isfinite(x) || !std::isfinite(y)) {
        add_all();
        return;
      }
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
    // A pixel is drawn when one of its samples is inside: the samples lie in the pixel.
    add_rect(x0 - 1.0, y0 - 1.0, x1 + 1.0, y1 + 1.0);
  }
}

void TileCover::add_segments(const ClipMatrix& vp, const std::vector<LineVertex>& v,
                             std::size_t first, std::size_t count, double reach_px) {
  const double hw = 0.5 * vw_, hh = 0.5 * vh_;
  const double pad = std::max(reach_px, 0.0) + 1.0;
  const std::size_t end = std::min(v.size(), first + count);
  for (std::size_t i = first; i + 2 <= end; i += 2) {
    Clip a = to_clip(vp, v[i].p), b = to_clip(vp, v[i + 1].p);
    const double da = near_side(a), db = near_side(b);
    if (da < 0 && db < 0) continue;
    if (da < 0) a = mix(a, b, da / (da - db));
    if (db < 0) b = mix(b, a, db / (db - da));
    if (!(a.w > 0) || !(b.w > 0)) {
      add_all();
      return;
    }
    const double ax = vx_ + (a.x / a.w + 1.0) * hw, ay = vy_ + (a.y / a.w + 1.0) * hh;
    const double bx = vx_ + (b.x / b.w + 1.0) * hw, by = vy_ + (b.y / b.w + 1.0) * hh;
    if (!(std::isfinite(ax) && std::isfinite(ay) && std::isfinite(bx) && std::isfinite(by))) {
      add_all();
      return;
    }
    // Cut the projected segment to the frame grown by the pad (Liang-Barsky), then mark it
    // piece by piece, each no longer than a tile: a long diagonal covers a band of tiles, not
    // its whole bounding box.
    double t0 = 0.0, t1 = 1.0;
    const double dx = bx - ax, dy = by - ay;
    const double lo_x = -pad, hi_x = width_px_ + pad, lo_y = -pad, hi_y = height_px_ + pad;
    bool visible = true;
    for (const auto& [p, q] : {std::pair{-dx, ax - lo_x}, std::pair{dx, hi_x - ax},
                               std::pair{-dy, ay - lo_y}, std::pair{dy, hi_y - ay}}) {
      if (p == 0) {
        if (q < 0) visible = false;
        continue;
      }
      const double r = q / p;
      if (p < 0) {
        t0 = std::max(t0, r);
      } else {
        t1 = std::min(t1, r);
      }
    }
    if (!visible || t0 > t1) continue;
    const double cx0 = ax + dx * t0, cy0 = ay + dy * t0;
    const double cx1 = ax + dx * t1, cy1 = ay + dy * t1;
    const double len = std::hypot(cx1 - cx0, cy1 - cy0);
    const int pieces = std::max(1, static_cast<int>(std::ceil(len / tile_px_)));
    for (int k = 0; k < pieces; ++k) {
      const double s0 = static_cast<double>(k) / pieces, s1 = static_cast<double>(k + 1) / pieces;
      const double px0 = cx0 + (cx1 - cx0) * s0, py0 = cy0 + (cy1 - cy0) * s0;
      const double px1 = cx0 + (cx1 - cx0) * s1, py1 = cy0 + (cy1 - cy0) * s1;
      add_rect(std::min(px0, px1) - pad, std::min(py0, py1) - pad, std::max(px0, px1) + pad,
               std::max(py0, py1) + pad);
    }
  }
}

std::size_t TileCover::covered_count() const {
  return static_cast<std::size_t>(std::count(covered_.begin(), covered_.end(), 1));
}

std::vector<TileCover::Rect> TileCover::rects() const {
  std::vector<Rect> out;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_;) {
      if (!covered(c, r)) {
        ++c;
        continue;
      }
      int e = c;
      while (e < cols_ && covered(e, r)) ++e;
      out.push_back({c * tile_px_, r * tile_px_, std::min(e * tile_px_, width_px_),
                     std::min((r + 1) * tile_px_, height_px_)});
      c = e;
    }
  }
  return out;
}

}  // namespace skyrelay::render
