// The OSMesa renderer. Every frame: build the scene's geometry on the CPU (a few thousand
// vertices), upload it, draw the 3D pass into a 4x multisampled framebuffer, resolve it with a
// shader into the OSMesa buffer, draw the 2D overlay (panel, legend, labels) on top and hand
// the OSMesa buffer (row 0 at the top) out as the RGB image.

#include "skyrelay/render/renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "gl.hpp"
#include "text.hpp"

namespace skyrelay::render {

std::optional<CameraKind> parse_camera(const std::string& name) {
  if (name == "chase") return CameraKind::chase;
  if (name == "top") return CameraKind::top;
  if (name == "orbit") return CameraKind::orbit;
  return std::nullopt;
}

const char* camera_name(CameraKind kind) {
  switch (kind) {
    case CameraKind::chase:
      return "chase";
    case CameraKind::top:
      return "top";
    case CameraKind::orbit:
      return "orbit";
  }
  return "?";
}

namespace gl {

Program make_program(const char* name, const char* vertex_src, const char* geometry_src,
                     const char* fragment_src) {
  auto compile = [name](GLenum type, const char* src) {
    Shader s(glCreateShader(type));
    glShaderSource(s.get(), 1, &src, nullptr);
    glCompileShader(s.get());
    GLint ok = 0;
    glGetShaderiv(s.get(), GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[4096] = {};
      glGetShaderInfoLog(s.get(), sizeof log, nullptr, log);
      throw RenderError(std::string("shader ") + name + ": " + log);
    }
    return s;
  };
  Program p(glCreateProgram());
  const Shader vs = compile(GL_VERTEX_SHADER, vertex_src);
  glAttachShader(p.get(), vs.get());
  Shader gs;
  if (geometry_src != nullptr) {
    gs = compile(GL_GEOMETRY_SHADER, geometry_src);
    glAttachShader(p.get(), gs.get());
  }
  const Shader fs = compile(GL_FRAGMENT_SHADER, fragment_src);
  glAttachShader(p.get(), fs.get());
  glLinkProgram(p.get());
  GLint ok = 0;
  glGetProgramiv(p.get(), GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetProgramInfoLog(p.get(), sizeof log, nullptr, log);
    throw RenderError(std::string("program ") + name + ": " + log);
  }
  return p;
}

}  // namespace gl

namespace {

using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;
using Eigen::Vector4d;
constexpr double kPi = std::numbers::pi;

Vector3d v3(const Vec3& v) {
  return {v.x, v.y, v.z};
}

struct Rgba {
  float r, g, b, a;
};
Rgba rgba(const std::array<float, 3>& c, float a = 1.0f) {
  return {c[0], c[1], c[2], a};
}
Rgba shade(Rgba c, float k) {
  return {c.r * k, c.g * k, c.b * k, c.a};
}

// ---------------------------------------------------------------- shaders

constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 p;
layout(location = 1) in vec3 n;
layout(location = 2) in vec4 c;
uniform mat4 vp;
out vec3 vn; out vec4 vc; out vec3 vw;
void main() { gl_Position = vp * vec4(p, 1.0); vn = n; vc = c; vw = p; }
)";
// Unlit when the normal is zero (emissive: lights, glows); fog fades distant things to the
// horizon so that depth reads in perspective views.
constexpr const char* kMeshFs = R"(#version 330 core
in vec3 vn; in vec4 vc; in vec3 vw;
uniform vec3 sun; uniform vec3 eye; uniform vec3 fog_colour; uniform float fog_per_m;
out vec4 o;
void main() {
  vec3 col = vc.rgb;
  if (dot(vn, vn) > 0.01) {
    vec3 nn = normalize(vn);
    float d = max(dot(nn, sun), 0.0);
    col *= 0.38 + 0.22 * (0.5 + 0.5 * nn.z) + 0.55 * d;
  }
  float f = 1.0 - exp(-length(vw - eye) * fog_per_m);
  o = vec4(mix(col, fog_colour, f * 0.85), vc.a);
}
)";

constexpr const char* kGroundVs = R"(#version 330 core
layout(location = 0) in vec3 p;
uniform mat4 vp;
out vec2 w;
void main() { gl_Position = vp * vec4(p, 1.0); w = p.xy; }
)";
// Procedural metric grid: minor lines every grid_m, major every 5, the area boundary as a
// bright band; widths in pixels via fwidth so they stay crisp at any distance.
constexpr const char* kGroundFs = R"(#version 330 core
in vec2 w;
uniform vec3 eye; uniform float half_side_m; uniform float grid_m;
uniform vec3 fog_colour; uniform float fog_per_m;
out vec4 o;
float grid_line(vec2 x, vec2 fw_m, float step_m, float width_px) {
  vec2 d = abs(fract(x / step_m - 0.5) - 0.5) * step_m / fw_m;
  return 1.0 - clamp(min(d.x, d.y) - 0.5 * width_px + 0.5, 0.0, 1.0);
}
void main() {
  vec2 fw_m = max(fwidth(w), vec2(1e-6));
  float cheb = max(abs(w.x), abs(w.y));
  bool inside = cheb <= half_side_m;
  vec3 col = inside ? vec3(0.64, 0.70, 0.58) : vec3(0.50, 0.55, 0.47);
  float fade = inside ? 1.0 : 0.45;
  col = mix(col, vec3(0.30, 0.36, 0.30), grid_line(w, fw_m, grid_m, 1.0) * 0.35 * fade);
  col = mix(col, vec3(0.22, 0.27, 0.22), grid_line(w, fw_m, grid_m * 5.0, 1.6) * 0.55 * fade);
  float bd = abs(cheb - half_side_m) / max(fw_m.x, fw_m.y);
  col = mix(col, vec3(0.98, 0.97, 0.90), 1.0 - clamp(bd - 1.5, 0.0, 1.0));
  float f = 1.0 - exp(-length(vec3(w, 0.0) - eye) * fog_per_m);
  o = vec4(mix(col, fog_colour, f), 1.0);
}
)";

constexpr const char* kLineVs = R"(#version 330 core
layout(location = 0) in vec3 p;
layout(location = 1) in vec4 c;
layout(location = 2) in float along;
uniform mat4 vp;
out vec4 gc; out float ga;
void main() { gl_Position = vp * vec4(p, 1.0); gc = c; ga = along; }
)";
// Segments become screen-space quads width_px wide, clipped against the near plane first so
// that segments passing behind a perspective camera stay correct.
constexpr const char* kLineGs = R"(#version 330 core
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
in vec4 gc[]; in float ga[];
uniform vec2 viewport_px; uniform float width_px;
out vec4 fc; out float fa;
void main() {
  vec4 a = gl_in[0].gl_Position, b = gl_in[1].gl_Position;
  vec4 ca = gc[0], cb = gc[1]; float aa = ga[0], ab = ga[1];
  float da = a.z + a.w, db = b.z + b.w;
  if (da < 0.0 && db < 0.0) return;
  if (da < 0.0) { float t = da / (da - db); a = mix(a, b, t); ca = mix(ca, cb, t); aa = mix(aa, ab, t); }
  else if (db < 0.0) { float t = db / (db - da); b = mix(b, a, t); cb = mix(cb, ca, t); ab = mix(ab, aa, t); }
  vec2 sa = a.xy / a.w * viewport_px * 0.5, sb = b.xy / b.w * viewport_px * 0.5;
  vec2 dir = sb - sa; float len = length(dir);
  dir = len > 1e-4 ? dir / len : vec2(1.0, 0.0);
  vec2 off = vec2(-dir.y, dir.x) * width_px / viewport_px;
  vec2 ext = dir * width_px * 0.5 / (viewport_px * 0.5);
  gl_Position = vec4(a.xy + (off - ext) * a.w, a.z, a.w); fc = ca; fa = aa; EmitVertex();
  gl_Position = vec4(a.xy + (-off - ext) * a.w, a.z, a.w); fc = ca; fa = aa; EmitVertex();
  gl_Position = vec4(b.xy + (off + ext) * b.w, b.z, b.w); fc = cb; fa = ab; EmitVertex();
  gl_Position = vec4(b.xy + (-off + ext) * b.w, b.z, b.w); fc = cb; fa = ab; EmitVertex();
  EndPrimitive();
}
)";
constexpr const char* kLineFs = R"(#version 330 core
in vec4 fc; in float fa;
uniform float dash_m; uniform float dash_offset_m;
out vec4 o;
void main() {
  if (dash_m > 0.0 && fract((fa - dash_offset_m) / dash_m) > 0.55) discard;
  o = fc;
}
)";

constexpr const char* kFullscreenVs = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 v = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  uv = v; gl_Position = vec4(v * 2.0 - 1.0, 0.0, 1.0);
}
)";
constexpr const char* kSkyVs = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 v = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  uv = v; gl_Position = vec4(v * 2.0 - 1.0, 1.0, 1.0);
}
)";
constexpr const char* kSkyFs = R"(#version 330 core
in vec2 uv;
uniform vec3 top_colour; uniform vec3 horizon_colour; uniform float horizon_v;
out vec4 o;
void main() {
  float t = clamp((uv.y - horizon_v) / max(1.0 - horizon_v, 0.05), 0.0, 1.0);
  o = vec4(mix(horizon_colour, top_colour, sqrt(t)), 1.0);
}
)";
constexpr const char* kResolveFs = R"(#version 330 core
uniform sampler2DMS tex; uniform int samples;
out vec4 o;
void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  vec4 s = vec4(0.0);
  for (int i = 0; i < samples; ++i) s += texelFetch(tex, c, i);
  o = s / float(samples);
}
)";

constexpr const char* kOverlayVs = R"(#version 330 core
layout(location = 0) in vec2 p;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec4 c;
uniform vec2 viewport_px;
out vec2 fuv; out vec4 fc;
void main() {
  gl_Position = vec4(p.x / viewport_px.x * 2.0 - 1.0, 1.0 - p.y / viewport_px.y * 2.0, 0.0, 1.0);
  fuv = uv; fc = c;
}
)";
// uv < 0: a flat quad; else glyph coverage fetched texel-exact (glyphs sit on whole pixels).
constexpr const char* kOverlayFs = R"(#version 330 core
in vec2 fuv; in vec4 fc;
uniform sampler2D atlas;
out vec4 o;
void main() {
  if (fuv.x < 0.0) { o = fc; return; }
  float a = texelFetch(atlas, ivec2(fuv), 0).r;
  o = vec4(fc.rgb, fc.a * a);
}
)";

// ---------------------------------------------------------------- geometry on the CPU

struct MeshVertex {
  float p[3], n[3], c[4];
};
struct LineVertex {
  float p[3], c[4], along;
};
struct OverlayVertex {
  float p[2], uv[2], c[4];
};

/// Triangles with normals; everything built in world coordinates through `xf`.
struct Mesh {
  std::vector<MeshVertex> v;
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
  std::vector<LineVertex> v;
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

struct Camera {
  Matrix4d view = Matrix4d::Identity(), proj = Matrix4d::Identity();
  Vector3d eye = Vector3d::Zero();
  bool ortho = false;
  double uav_scale = 1.0;  ///< the UAV is drawn this many times its real size
  double horizon_v = 0.5;  ///< where the horizon crosses the screen (0 bottom, 1 top)
  double map_left_px = 0, map_right_px = 0;  // top camera: the map's free band
  Matrix4d vp() const { return proj * view; }
};

Matrix4d look_at(const Vector3d& eye, const Vector3d& target, const Vector3d& up) {
  const Vector3d f = (target - eye).normalized();
  const Vector3d s = f.cross(up).normalized();
  const Vector3d u = s.cross(f);
  Matrix4d m = Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Matrix4d perspective(double fovy_rad, double aspect, double near_m, double far_m) {
  const double f = 1.0 / std::tan(fovy_rad / 2);
  Matrix4d m = Matrix4d::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (far_m + near_m) / (near_m - far_m);
  m(2, 3) = 2 * far_m * near_m / (near_m - far_m);
  m(3, 2) = -1;
  return m;
}

Matrix4d orthographic(double l, double r, double b, double t, double n, double f) {
  Matrix4d m = Matrix4d::Identity();
  m(0, 0) = 2 / (r - l);
  m(1, 1) = 2 / (t - b);
  m(2, 2) = -2 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  return m;
}

/// Overlay layout shared by the camera (the top map avoids the panels) and the 2D pass.
struct Layout {
  double s = 1.0;  ///< pixels per "720p pixel"
  double margin = 14, panel_w = 430, legend_w = 168;
  explicit Layout(int w, int h) {
    s = std::min(h / 720.0, w / 1280.0);
    margin *= s;
    panel_w *= s;
    legend_w *= s;
  }
};

Camera make_camera(const Scene& sc, const RenderOptions& o) {
  Camera cam;
  const double w = o.width_px, h = o.height_px, aspect = w / h;
  const double side = std::max(sc.area_side_m, 1.0);
  const Vector3d uav = v3(sc.uav.position_m);
  switch (o.camera) {
    case CameraKind::chase: {
      cam.uav_scale = 1.0;
      const double d = std::max(sc.uav.frame_diagonal_m, 0.1) * cam.uav_scale;
      const Vector3d f(std::cos(sc.uav.heading_rad), std::sin(sc.uav.heading_rad), 0.0);
      // Behind and above so the UAV sits in the lower middle with the ground ahead in view.
      cam.eye = uav - f * 3.8 * d + Vector3d::UnitZ() * 1.85 * d;
      const double pitch = 17.0 * kPi / 180.0, fovy = 52.0 * kPi / 180.0;
      const Vector3d dir = f * std::cos(pitch) - Vector3d::UnitZ() * std::sin(pitch);
      cam.view = look_at(cam.eye, cam.eye + dir, Vector3d::UnitZ());
      cam.proj = perspective(fovy, aspect, 0.05, 8.0 * side);
      cam.horizon_v = 0.5 + 0.5 * std::tan(pitch) / std::tan(fovy / 2);
      break;
    }
    case CameraKind::orbit: {
      cam.uav_scale = std::max(1.0, side / 28.0 / std::max(sc.uav.frame_diagonal_m, 0.1));
      const double az = 2 * kPi * sc.overlay.time_s / std::max(o.orbit_period_s, 1e-3) - 0.75 * kPi;
      cam.eye =
          Vector3d(std::cos(az), std::sin(az), 0.0) * 0.95 * side + Vector3d::UnitZ() * 0.50 * side;
      const Vector3d target(0.0, 0.0, 0.0);
      cam.view = look_at(cam.eye, target, Vector3d::UnitZ());
      const double fovy = 46.0 * kPi / 180.0;
      cam.proj = perspective(fovy, aspect, 0.5, 8.0 * side);
      const double pitch =
          std::atan2(cam.eye.z() - target.z(), (cam.eye - target).head<2>().norm());
      cam.horizon_v = 0.5 + 0.5 * std::tan(pitch) / std::tan(fovy / 2);
      break;
    }
    case CameraKind::top: {
      cam.ortho = true;
      cam.uav_scale = std::max(1.0, side / 13.0 / std::max(sc.uav.frame_diagonal_m, 0.1));
      const Layout lay(o.width_px, o.height_px);
      // The map fills the band between the panel (left) and the legend (right).
      double x0 = lay.margin * 2 + lay.panel_w, x1 = w - lay.margin * 2 - lay.legend_w;
      if (x1 - x0 < 0.5 * h) {
        x0 = 0;
        x1 = w;
      }
      const double px_per_m = std::min(x1 - x0, h) / (side * 1.08);
      const double cx = 0.5 * (x0 + x1), cy = 0.5 * h;
      cam.map_left_px = x0;
      cam.map_right_px = x1;
      cam.eye = Vector3d(0.0, 0.0, 20.0 * side);
      cam.view = look_at(cam.eye, Vector3d::Zero(), Vector3d::UnitY());
      cam.proj = orthographic(-cx / px_per_m, (w - cx) / px_per_m, -(h - cy) / px_per_m,
                              cy / px_per_m, 1.0, 40.0 * side);
      cam.horizon_v = -1;
      break;
    }
  }
  return cam;
}

std::optional<Pixel> project_with(const Camera& cam, const Vector3d& p, int w, int h) {
  const Vector4d c = cam.vp() * Vector4d(p.x(), p.y(), p.z(), 1.0);
  if (c.w() <= 1e-9) return std::nullopt;
  return Pixel{(c.x() / c.w() + 1.0) * 0.5 * w, (1.0 - c.y() / c.w()) * 0.5 * h};
}

/// Metres between grid lines: a 1-2-5 step giving 10-20 lines across the area.
double grid_step_m(double side_m) {
  const double raw = side_m / 15.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// 1234567 -> "1.23 Mbit" (bits with an SI prefix).
std::string bits_text(double bits) {
  if (!std::isfinite(bits)) return "-";
  const double a = std::abs(bits);
  if (a >= 1e9) return fmt("%.2f Gbit", bits / 1e9);
  if (a >= 1e6) return fmt("%.2f Mbit", bits / 1e6);
  if (a >= 1e3) return fmt("%.1f kbit", bits / 1e3);
  return fmt("%.0f bit", bits);
}

std::string rate_text(double bps) {
  if (!std::isfinite(bps)) return "-";
  if (bps >= 1e6) return fmt("%.2f Mbit/s", bps / 1e6);
  if (bps >= 1e3) return fmt("%.1f kbit/s", bps / 1e3);
  return fmt("%.0f bit/s", bps);
}

}  // namespace

// ---------------------------------------------------------------- the renderer

struct Renderer::Impl {
  gl::Context ctx;  // first: destroyed last, after every GL object below
  RenderOptions opt;
  std::vector<std::uint8_t> osmesa_rgba;  // the OSMesa colour buffer, row 0 at the top
  Image image;
  int samples = 1;
  gl::Texture msaa_colour;
  gl::Renderbuffer msaa_depth;
  gl::Framebuffer msaa_fbo;
  gl::Program mesh_prog, ground_prog, line_prog, sky_prog, resolve_prog, overlay_prog;
  gl::VertexArray mesh_vao, ground_vao, line_vao, empty_vao, overlay_vao;
  gl::Buffer mesh_vbo, ground_vbo, line_vbo, overlay_vbo;
  gl::Texture atlas_tex;
  text::Atlas atlas;
  enum FontId { kRegular = 0, kBold = 1, kSmall = 2, kTitle = 3 };

  explicit Impl(const RenderOptions& o) : opt(o) {
    if (o.width_px < 16 || o.height_px < 16 || o.width_px > 8192 || o.height_px > 8192) {
      throw RenderError("frame size must be 16..8192 px per side, got " +
                        std::to_string(o.width_px) + "x" + std::to_string(o.height_px));
    }
    // A 3.3 core context: shaders, geometry shaders, multisampled textures. Mesa 22's llvmpipe
    // gives 4.5 core; no legacy fallback is needed (the brief's Debian 12 Mesa has it).
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    ctx.reset(OSMesaCreateContextAttribs(attribs, nullptr));
    if (ctx.get() == nullptr) {
      throw RenderError("OSMesa: cannot create an OpenGL 3.3 core context (Mesa >= 12 needed)");
    }
    image.width = o.width_px;
    image.height = o.height_px;
    image.rgb.assign(static_cast<std::size_t>(3 * o.width_px * o.height_px), 0);
    osmesa_rgba.assign(static_cast<std::size_t>(4 * o.width_px * o.height_px), 0);
    make_current();
    OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 at the top: the buffer is the image
    samples = std::clamp(o.msaa_samples, 1, 16);
    if (samples > 1) {
      GLint max_samples = 1;
      glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
      samples = std::min(samples, static_cast<int>(max_samples));
    }
    if (samples > 1) {
      msaa_colour = gl::make_texture();
      glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, msaa_colour.get());
      glTexImage2DMultisample(GL_TEXTURE_2D_MULTISAMPLE, samples, GL_RGBA8, o.width_px, o.height_px,
                              GL_TRUE);
      msaa_depth = gl::make_renderbuffer();
      glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth.get());
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, o.width_px,
                                       o.height_px);
      msaa_fbo = gl::make_framebuffer();
      glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo.get());
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D_MULTISAMPLE,
                             msaa_colour.get(), 0);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                msaa_depth.get());
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw RenderError("OpenGL: multisampled framebuffer incomplete");
      }
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    mesh_prog = gl::make_program("mesh", kMeshVs, nullptr, kMeshFs);
    ground_prog = gl::make_program("ground", kGroundVs, nullptr, kGroundFs);
    line_prog = gl::make_program("line", kLineVs, kLineGs, kLineFs);
    sky_prog = gl::make_program("sky", kSkyVs, nullptr, kSkyFs);
    resolve_prog = gl::make_program("resolve", kFullscreenVs, nullptr, kResolveFs);
    overlay_prog = gl::make_program("overlay", kOverlayVs, nullptr, kOverlayFs);

    mesh_vao = gl::make_vertex_array();
    mesh_vbo = gl::make_buffer();
    glBindVertexArray(mesh_vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo.get());
    attrib(0, 3, sizeof(MeshVertex), offsetof(MeshVertex, p));
    attrib(1, 3, sizeof(MeshVertex), offsetof(MeshVertex, n));
    attrib(2, 4, sizeof(MeshVertex), offsetof(MeshVertex, c));
    ground_vao = gl::make_vertex_array();
    ground_vbo = gl::make_buffer();
    glBindVertexArray(ground_vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, ground_vbo.get());
    attrib(0, 3, sizeof(MeshVertex), offsetof(MeshVertex, p));
    line_vao = gl::make_vertex_array();
    line_vbo = gl::make_buffer();
    glBindVertexArray(line_vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, line_vbo.get());
    attrib(0, 3, sizeof(LineVertex), offsetof(LineVertex, p));
    attrib(1, 4, sizeof(LineVertex), offsetof(LineVertex, c));
    attrib(2, 1, sizeof(LineVertex), offsetof(LineVertex, along));
    overlay_vao = gl::make_vertex_array();
    overlay_vbo = gl::make_buffer();
    glBindVertexArray(overlay_vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, overlay_vbo.get());
    attrib(0, 2, sizeof(OverlayVertex), offsetof(OverlayVertex, p));
    attrib(1, 2, sizeof(OverlayVertex), offsetof(OverlayVertex, uv));
    attrib(2, 4, sizeof(OverlayVertex), offsetof(OverlayVertex, c));
    empty_vao = gl::make_vertex_array();
    glBindVertexArray(0);

    const Layout lay(o.width_px, o.height_px);
    const auto px = [&](double v) { return std::max(6, static_cast<int>(std::lround(v * lay.s))); };
    const std::string bold = o.bold_font_path.empty() ? o.font_path : o.bold_font_path;
    atlas = text::build_atlas(
        {{o.font_path, px(16)}, {bold, px(16)}, {o.font_path, px(13)}, {bold, px(19)}});
    atlas_tex = gl::make_texture();
    glBindTexture(GL_TEXTURE_2D, atlas_tex.get());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, atlas.width, atlas.height, 0, GL_RED, GL_UNSIGNED_BYTE,
                 atlas.coverage.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
      throw RenderError("OpenGL error " + std::to_string(e) + " while setting up the renderer");
    }
  }

  static void attrib(GLuint index, GLint n, std::size_t stride, std::size_t offset) {
    glEnableVertexAttribArray(index);
    glVertexAttribPointer(index, n, GL_FLOAT, GL_FALSE, static_cast<GLsizei>(stride),
                          reinterpret_cast<const void*>(offset));
  }

  void make_current() {
    if (OSMesaGetCurrentContext() == ctx.get()) return;
    if (!OSMesaMakeCurrent(ctx.get(), osmesa_rgba.data(), GL_UNSIGNED_BYTE, image.width,
                           image.height)) {
      throw RenderError("OSMesa: cannot make the context current");
    }
  }

  // ------------------------------------------------------------ scene geometry

  void build_uav(Mesh& m, const Uav& u, double scale) {
    const Eigen::Quaterniond q(u.attitude_wxyz[0], u.attitude_wxyz[1], u.attitude_wxyz[2],
                               u.attitude_wxyz[3]);
    const Eigen::Quaterniond qn = q.norm() > 1e-9 ? q.normalized() : Eigen::Quaterniond::Identity();
    // Body frame: x forward. Kinematic logs have no attitude; yaw the level body to the heading.
    const bool level = std::abs(qn.w()) > 1.0 - 1e-12;
    const Eigen::Quaterniond body =
        level ? Eigen::Quaterniond(Eigen::AngleAxisd(u.heading_rad, Vector3d::UnitZ())) : qn;
    m.xf = Eigen::Translation3d(v3(u.position_m)) * body * Eigen::Scaling(scale);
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
    const Eigen::Quaterniond q(u.attitude_wxyz[0], u.attitude_wxyz[1], u.attitude_wxyz[2],
                               u.attitude_wxyz[3]);
    const Eigen::Quaterniond qn = q.norm() > 1e-9 ? q.normalized() : Eigen::Quaterniond::Identity();
    const bool level = std::abs(qn.w()) > 1.0 - 1e-12;
    const Eigen::Quaterniond body =
        level ? Eigen::Quaterniond(Eigen::AngleAxisd(u.heading_rad, Vector3d::UnitZ())) : qn;
    m.xf = Eigen::Translation3d(v3(u.position_m)) * body * Eigen::Scaling(scale);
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
      m.cylinder(base + Vector3d(0, 0, z0), {0, 0, z1 - z0}, r0, r1, 4, c, false);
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

  // ------------------------------------------------------------ overlay helpers

  std::vector<OverlayVertex> ov;
  void rect(double x, double y, double w, double h, Rgba c) {
    const float x0 = float(x), y0 = float(y), x1 = float(x + w), y1 = float(y + h);
    const OverlayVertex a{{x0, y0}, {-1, -1}, {c.r, c.g, c.b, c.a}};
    const OverlayVertex b{{x1, y0}, {-1, -1}, {c.r, c.g, c.b, c.a}};
    const OverlayVertex cc{{x1, y1}, {-1, -1}, {c.r, c.g, c.b, c.a}};
    const OverlayVertex d{{x0, y1}, {-1, -1}, {c.r, c.g, c.b, c.a}};
    ov.insert(ov.end(), {a, b, cc, a, cc, d});
  }
  /// Vertical gradient rectangle (top colour -> bottom colour).
  void vgrad(double x, double y, double w, double h, Rgba top, Rgba bottom) {
    const float x0 = float(x), y0 = float(y), x1 = float(x + w), y1 = float(y + h);
    const OverlayVertex a{{x0, y0}, {-1, -1}, {top.r, top.g, top.b, top.a}};
    const OverlayVertex b{{x1, y0}, {-1, -1}, {top.r, top.g, top.b, top.a}};
    const OverlayVertex cc{{x1, y1}, {-1, -1}, {bottom.r, bottom.g, bottom.b, bottom.a}};
    const OverlayVertex d{{x0, y1}, {-1, -1}, {bottom.r, bottom.g, bottom.b, bottom.a}};
    ov.insert(ov.end(), {a, b, cc, a, cc, d});
  }
  void disc2d(double cx, double cy, double r, Rgba c) {
    const int n = 20;
    for (int i = 0; i < n; ++i) {
      const double a0 = 2 * kPi * i / n, a1 = 2 * kPi * (i + 1) / n;
      ov.push_back({{float(cx), float(cy)}, {-1, -1}, {c.r, c.g, c.b, c.a}});
      ov.push_back({{float(cx + r * std::cos(a0)), float(cy + r * std::sin(a0))},
                    {-1, -1},
                    {c.r, c.g, c.b, c.a}});
      ov.push_back({{float(cx + r * std::cos(a1)), float(cy + r * std::sin(a1))},
                    {-1, -1},
                    {c.r, c.g, c.b, c.a}});
    }
  }
  double text_width(const std::string& s, int font) const {
    const text::Font& f = atlas.fonts[static_cast<std::size_t>(font)];
    double w = 0;
    for (char32_t c : text::decode_utf8(s)) {
      auto it = f.glyphs.find(c);
      if (it == f.glyphs.end()) it = f.glyphs.find(U'?');
      if (it != f.glyphs.end()) w += it->second.advance;
    }
    return w;
  }
  /// Text with its top-left at (x, y) (align: 0 left, 0.5 centre, 1 right of x).
  void text(double x, double y, const std::string& s, int font, Rgba c, double align = 0.0,
            bool shadow = false) {
    const text::Font& f = atlas.fonts[static_cast<std::size_t>(font)];
    if (shadow) text(x + 1, y + 1, s, font, {0, 0, 0, c.a * 0.8f}, align, false);
    double pen = std::round(x - align * text_width(s, font));
    const double baseline = std::round(y) + f.ascender;
    for (char32_t ch : text::decode_utf8(s)) {
      auto it = f.glyphs.find(ch);
      if (it == f.glyphs.end()) it = f.glyphs.find(U'?');
      if (it == f.glyphs.end()) continue;
      const text::Glyph& g = it->second;
      if (g.width > 0 && g.height > 0) {
        const float x0 = float(pen + g.bearing_x), y0 = float(baseline - g.bearing_y);
        const float x1 = x0 + float(g.width), y1 = y0 + float(g.height);
        const float u0 = float(g.atlas_x), v0 = float(g.atlas_y);
        const float u1 = u0 + float(g.width), v1 = v0 + float(g.height);
        const OverlayVertex a{{x0, y0}, {u0, v0}, {c.r, c.g, c.b, c.a}};
        const OverlayVertex b{{x1, y0}, {u1, v0}, {c.r, c.g, c.b, c.a}};
        const OverlayVertex cc{{x1, y1}, {u1, v1}, {c.r, c.g, c.b, c.a}};
        const OverlayVertex d{{x0, y1}, {u0, v1}, {c.r, c.g, c.b, c.a}};
        ov.insert(ov.end(), {a, b, cc, a, cc, d});
      }
      pen += g.advance;
    }
  }
  int line_h(int font) const { return atlas.fonts[static_cast<std::size_t>(font)].line_height; }

  // ------------------------------------------------------------ frame

  const Image& render(const Scene& sc) {
    make_current();
    const int w = opt.width_px, h = opt.height_px;
    const Camera cam = make_camera(sc, opt);
    const Layout lay(w, h);
    const double side = std::max(sc.area_side_m, 1.0);
    const Vector3d sun = Vector3d(0.35, -0.55, 0.76).normalized();
    const Vector3d fog_col(0.80, 0.86, 0.92);
    const double fog_per_m = cam.ortho ? 0.0 : 0.35 / side;
    const Eigen::Matrix4f vpf = cam.vp().cast<float>();

    // ---- geometry
    Mesh opaque, translucent;
    Lines planned, flown, link, drop;
    const Vector3d uav = v3(sc.uav.position_m);
    const double gn_r = side * 0.011;
    const double pole_h = side * 0.022;
    for (std::size_t k = 0; k < sc.gns.size(); ++k) {
      const GroundNode& g = sc.gns[k];
      const Vector3d p(g.position_m.x, g.position_m.y, 0.0);
      const Rgba c = rgba(gn_state_colour(g.state));
      opaque.ring(p + Vector3d(0, 0, side * 7e-4), 0.0, gn_r, 0, 2 * kPi, c);  // above any ring
      // Share of its bits delivered: a gold arc clockwise from north, on a dark track.
      const double share =
          g.target_bits > 0 ? std::clamp(g.delivered_bits / g.target_bits, 0.0, 1.0) : 0.0;
      const Vector3d rc = p + Vector3d(0, 0, side * 4e-4);
      opaque.ring(rc, gn_r * 1.25, gn_r * 1.75, 0, 2 * kPi, {0.18f, 0.20f, 0.24f, 1});
      if (share > 0) {
        opaque.ring(rc + Vector3d(0, 0, side * 1e-4), gn_r * 1.25, gn_r * 1.75,
                    kPi / 2 - 2 * kPi * share, kPi / 2, {1.0f, 0.78f, 0.10f, 1});
      }
      if (!cam.ortho) {
        opaque.cylinder(p, {0, 0, pole_h}, gn_r * 0.12, gn_r * 0.12, 6, {0.35f, 0.36f, 0.40f, 1});
        opaque.sphere(p + Vector3d(0, 0, pole_h), gn_r * 0.45, c);
      }
      if (g.state != GnState::waiting) {
        // Halo so the served GN pops out from the rest.
        translucent.ring(p + Vector3d(0, 0, side * 6e-4), gn_r * 1.9, gn_r * 2.6, 0, 2 * kPi,
                         {c.r, c.g, c.b, 0.55f}, false);
      }
    }
    const Vector3d bs = v3(sc.bs_position_m);
    opaque.ring(Vector3d(bs.x(), bs.y(), side * 3e-4), 0, side * 0.016, 0, 2 * kPi,
                {0.45f, 0.30f, 0.70f, 1});
    build_tower(opaque, bs, side);
    build_uav(opaque, sc.uav, cam.uav_scale);
    build_rotor_discs(translucent, sc.uav, cam.uav_scale);
    // Shadow under the UAV and a dashed drop line: where it is over the ground.
    if (cam.ortho) {
      // Top view: a yellow halo under the (enlarged) UAV so it is found at a glance.
      const double r = sc.uav.frame_diagonal_m * cam.uav_scale * 0.55;
      translucent.ring(uav - Vector3d(0, 0, 0.3 * r), r * 0.82, r, 0, 2 * kPi,
                       {1.0f, 0.85f, 0.3f, 0.9f}, false);
      translucent.ring(uav - Vector3d(0, 0, 0.3 * r), 0, r * 0.82, 0, 2 * kPi,
                       {1.0f, 0.95f, 0.7f, 0.35f}, false);
    }
    if (!cam.ortho) {
      translucent.ring(Vector3d(uav.x(), uav.y(), side * 5e-4), 0,
                       std::max(sc.uav.frame_diagonal_m * cam.uav_scale * 0.6, side * 0.006), 0,
                       2 * kPi, {0.05f, 0.05f, 0.08f, 0.45f}, false);
      drop.segment(Vector3d(uav.x(), uav.y(), 0.0), uav, {0.15f, 0.15f, 0.2f, 0.9f},
                   {0.15f, 0.15f, 0.2f, 0.9f}, 0.0, uav.z());
    }

    std::vector<Vector3d> pts;
    for (const Vec3& p : sc.planned_path_m) pts.push_back(v3(p));
    if (pts.size() > 1) planned.polyline(pts, {1.0f, 1.0f, 1.0f, 0.95f});
    pts.clear();
    for (const Vec3& p : sc.flown_path_m) pts.push_back(v3(p));
    if (pts.size() > 1) flown.polyline(pts, {0.30f, 0.15f, 0.85f, 1.0f});
    if (sc.link.active && sc.link.gn >= 0 && static_cast<std::size_t>(sc.link.gn) < sc.gns.size()) {
      const Vec3& gp = sc.gns[static_cast<std::size_t>(sc.link.gn)].position_m;
      Vector3d g(gp.x, gp.y, cam.ortho ? side * 1e-3 : pole_h);
      if (cam.ortho) {
        // Start at the ring's edge so the GN's own colour stays visible.
        const Vector3d d = Vector3d(uav.x() - gp.x, uav.y() - gp.y, 0.0);
        if (d.norm() > gn_r * 2) g += d.normalized() * gn_r * 1.75;
      }
      const Rgba c = rgba(snr_colour(sc.link.snr_db, sc.snr_scale_min_db, sc.snr_scale_max_db));
      const double l1 = (uav - g).norm();
      link.segment(g, uav, c, c, 0.0, l1);
      link.segment(uav, bs, c, c, l1, l1 + (bs - uav).norm());
    }

    // ---- 3D pass
    if (samples > 1) {
      glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo.get());
    } else {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    glViewport(0, 0, w, h);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    // Ground and sky cover every pixel: only depth needs clearing (bandwidth at 4x MSAA).
    glClear(GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);

    // Ground: one big quad, shaded procedurally (grid lines anti-aliased in the shader).
    {
      const float g = float(side * 12.0);
      const MeshVertex quad[6] = {{{-g, -g, 0}, {}, {}}, {{g, -g, 0}, {}, {}},
                                  {{g, g, 0}, {}, {}},   {{-g, -g, 0}, {}, {}},
                                  {{g, g, 0}, {}, {}},   {{-g, g, 0}, {}, {}}};
      glUseProgram(ground_prog.get());
      glUniformMatrix4fv(glGetUniformLocation(ground_prog.get(), "vp"), 1, GL_FALSE, vpf.data());
      glUniform3f(glGetUniformLocation(ground_prog.get(), "eye"), float(cam.eye.x()),
                  float(cam.eye.y()), float(cam.eye.z()));
      glUniform1f(glGetUniformLocation(ground_prog.get(), "half_side_m"), float(side / 2));
      glUniform1f(glGetUniformLocation(ground_prog.get(), "grid_m"), float(grid_step_m(side)));
      glUniform3f(glGetUniformLocation(ground_prog.get(), "fog_colour"), float(fog_col.x()),
                  float(fog_col.y()), float(fog_col.z()));
      glUniform1f(glGetUniformLocation(ground_prog.get(), "fog_per_m"), float(fog_per_m));
      glBindVertexArray(ground_vao.get());
      glBindBuffer(GL_ARRAY_BUFFER, ground_vbo.get());
      glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STREAM_DRAW);
      glDrawArrays(GL_TRIANGLES, 0, 6);
    }

    if (!cam.ortho) {
      // At the far plane after the ground: early depth rejection skips covered pixels.
      glUseProgram(sky_prog.get());
      glUniform3f(glGetUniformLocation(sky_prog.get(), "top_colour"), 0.33f, 0.53f, 0.80f);
      glUniform3f(glGetUniformLocation(sky_prog.get(), "horizon_colour"), float(fog_col.x()),
                  float(fog_col.y()), float(fog_col.z()));
      glUniform1f(glGetUniformLocation(sky_prog.get(), "horizon_v"), float(cam.horizon_v));
      glBindVertexArray(empty_vao.get());
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }

    auto draw_mesh = [&](const Mesh& m) {
      if (m.v.empty()) return;
      glUseProgram(mesh_prog.get());
      glUniformMatrix4fv(glGetUniformLocation(mesh_prog.get(), "vp"), 1, GL_FALSE, vpf.data());
      glUniform3f(glGetUniformLocation(mesh_prog.get(), "eye"), float(cam.eye.x()),
                  float(cam.eye.y()), float(cam.eye.z()));
      glUniform3f(glGetUniformLocation(mesh_prog.get(), "sun"), float(sun.x()), float(sun.y()),
                  float(sun.z()));
      glUniform3f(glGetUniformLocation(mesh_prog.get(), "fog_colour"), float(fog_col.x()),
                  float(fog_col.y()), float(fog_col.z()));
      glUniform1f(glGetUniformLocation(mesh_prog.get(), "fog_per_m"), float(fog_per_m));
      glBindVertexArray(mesh_vao.get());
      glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo.get());
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.v.size() * sizeof(MeshVertex)),
                   m.v.data(), GL_STREAM_DRAW);
      glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(m.v.size()));
    };
    auto draw_lines = [&](const Lines& l, double width_px, double dash_m, double dash_offset_m) {
      if (l.v.empty()) return;
      glUseProgram(line_prog.get());
      glUniformMatrix4fv(glGetUniformLocation(line_prog.get(), "vp"), 1, GL_FALSE, vpf.data());
      glUniform2f(glGetUniformLocation(line_prog.get(), "viewport_px"), float(w), float(h));
      glUniform1f(glGetUniformLocation(line_prog.get(), "width_px"), float(width_px));
      glUniform1f(glGetUniformLocation(line_prog.get(), "dash_m"), float(dash_m));
      glUniform1f(glGetUniformLocation(line_prog.get(), "dash_offset_m"), float(dash_offset_m));
      glBindVertexArray(line_vao.get());
      glBindBuffer(GL_ARRAY_BUFFER, line_vbo.get());
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(l.v.size() * sizeof(LineVertex)),
                   l.v.data(), GL_STREAM_DRAW);
      glDrawArrays(GL_LINES, 0, static_cast<GLsizei>(l.v.size()));
    };
    draw_mesh(opaque);
    const double lw = std::max(0.3, lay.s);
    const bool outage = sc.link.active && sc.link.snr_db < sc.snr_threshold_db;
    draw_lines(flown, std::max(1.5, 3.0 * lw), 0.0, 0.0);
    draw_lines(planned, std::max(1.2, 2.0 * lw), side / 60.0, 0.0);
    draw_lines(drop, std::max(1.0, 1.5 * lw), std::max(uav.z(), 1.0) / 25.0, 0.0);
    // The link flows GN -> UAV -> BS: dashes march along with time; dashed thin in outage.
    draw_lines(link, std::max(1.5, (outage ? 3.0 : 5.0) * lw), outage ? side / 80.0 : 0.0, 0.0);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    draw_mesh(translucent);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);

    // ---- resolve into the OSMesa buffer
    if (samples > 1) {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glDisable(GL_DEPTH_TEST);
      glUseProgram(resolve_prog.get());
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, msaa_colour.get());
      glUniform1i(glGetUniformLocation(resolve_prog.get(), "tex"), 0);
      glUniform1i(glGetUniformLocation(resolve_prog.get(), "samples"), samples);
      glBindVertexArray(empty_vao.get());
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }

    // ---- overlay
    ov.clear();
    build_labels(sc, cam, lay);
    build_panel(sc, lay);
    build_legend(sc, lay);
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glUseProgram(overlay_prog.get());
    glUniform2f(glGetUniformLocation(overlay_prog.get(), "viewport_px"), float(w), float(h));
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, atlas_tex.get());
    glUniform1i(glGetUniformLocation(overlay_prog.get(), "atlas"), 0);
    glBindVertexArray(overlay_vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, overlay_vbo.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(ov.size() * sizeof(OverlayVertex)),
                 ov.data(), GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(ov.size()));
    glDisable(GL_BLEND);
    glFinish();
    if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
      throw RenderError("OpenGL error " + std::to_string(e) + " while drawing a frame");
    }
    // OSMesa's RGB format is not reliable on gallium; RGBA and a strip here is ~1 ms.
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    const std::uint8_t* src = osmesa_rgba.data();
    std::uint8_t* dst = image.rgb.data();
    for (std::size_t i = 0; i < n; ++i, src += 4, dst += 3) {
      dst[0] = src[0];
      dst[1] = src[1];
      dst[2] = src[2];
    }
    return image;
  }

  void build_labels(const Scene& sc, const Camera& cam, const Layout& lay) {
    const double side = std::max(sc.area_side_m, 1.0);
    const int w = opt.width_px, h = opt.height_px;
    const Rgba white{1, 1, 1, 1};
    const double px_per_m = cam.ortho ? cam.proj(0, 0) * 0.5 * w : 0.0;
    // Greedy placement: each label takes the first candidate spot that overlaps no label
    // or marker placed before it, so close GNs stay readable.
    struct Box {
      double x0, y0, x1, y1;
    };
    std::vector<Box> taken;
    auto free_at = [&](const Box& b) {
      for (const Box& t : taken) {
        if (b.x0 < t.x1 && t.x0 < b.x1 && b.y0 < t.y1 && t.y0 < b.y1) return false;
      }
      return true;
    };
    auto place = [&](const std::vector<Box>& candidates) {
      for (const Box& c : candidates) {
        if (free_at(c)) {
          taken.push_back(c);
          return c;
        }
      }
      taken.push_back(candidates.front());
      return candidates.front();
    };
    const Vector3d uav = v3(sc.uav.position_m);
    const Vector3d bs = v3(sc.bs_position_m);
    if (cam.ortho) {
      // Markers first: labels avoid covering the UAV, the BS and the GN rings.
      const double ru = sc.uav.frame_diagonal_m * cam.uav_scale * 0.55 * px_per_m;
      if (const auto p = project_with(cam, uav, w, h))
        taken.push_back({p->x - ru, p->y - ru, p->x + ru, p->y + ru});
      for (const GroundNode& g : sc.gns) {
        const double r = side * 0.011 * 1.75 * px_per_m;
        if (const auto p = project_with(cam, {g.position_m.x, g.position_m.y, 0}, w, h)) {
          taken.push_back({p->x - r, p->y - r, p->x + r, p->y + r});
        }
      }
    }
    const double gap = 3 * lay.s;
    for (std::size_t k = 0; k < sc.gns.size(); ++k) {
      const GroundNode& g = sc.gns[k];
      const double z = cam.ortho ? 0.0 : side * 0.022 + side * 0.011 * 0.5;
      const auto p = project_with(cam, {g.position_m.x, g.position_m.y, z}, w, h);
      if (!p || p->x < -50 || p->x > w + 50 || p->y < -50 || p->y > h + 50) continue;
      const std::string name = "GN" + std::to_string(k);
      const Rgba c = g.state == GnState::waiting ? white : rgba(gn_state_colour(g.state));
      if (cam.ortho) {
        // Name and delivered bits beside the ring: right, left, above or below.
        const std::string bits = bits_text(g.delivered_bits);
        const double bw = std::max(text_width(name, kBold), text_width(bits, kSmall));
        const double bh = line_h(kBold) + line_h(kSmall) * 0.9;
        const double r = side * 0.011 * 1.8 * px_per_m + gap;
        const Box b = place({{p->x + r, p->y - bh * 0.55, p->x + r + bw, p->y + bh * 0.45},
                             {p->x - r - bw, p->y - bh * 0.55, p->x - r, p->y + bh * 0.45},
                             {p->x - bw / 2, p->y - r - bh, p->x + bw / 2, p->y - r},
                             {p->x - bw / 2, p->y + r, p->x + bw / 2, p->y + r + bh}});
        text(b.x0, b.y0, name, kBold, c, 0.0, true);
        text(b.x0, b.y0 + line_h(kBold) * 0.85, bits, kSmall, white, 0.0, true);
      } else {
        const double bw = text_width(name, kBold), bh = line_h(kBold);
        std::vector<Box> cands;
        for (int i = 0; i < 4; ++i) {
          const double y1 = p->y - bh * (0.5 + 1.05 * i);
          cands.push_back({p->x - bw / 2, y1 - bh, p->x + bw / 2, y1});
        }
        const Box b = place(cands);
        text(b.x0, b.y0, name, kBold, c, 0.0, true);
      }
    }
    if (const auto p = project_with(cam, cam.ortho ? Vector3d(bs.x(), bs.y(), 0) : bs, w, h)) {
      const double bw = text_width("BS", kBold), bh = line_h(kBold);
      const double r = cam.ortho ? side * 0.016 * px_per_m + gap : 0.0;
      const Box b = cam.ortho
                        ? place({{p->x + r, p->y - bh / 2, p->x + r + bw, p->y + bh / 2},
                                 {p->x - r - bw, p->y - bh / 2, p->x - r, p->y + bh / 2},
                                 {p->x - bw / 2, p->y + r, p->x + bw / 2, p->y + r + bh}})
                        : place({{p->x - bw / 2, p->y - 1.8 * bh, p->x + bw / 2, p->y - 0.8 * bh}});
      text(b.x0, b.y0, "BS", kBold, {0.85f, 0.75f, 1.0f, 1}, 0.0, true);
    }
    if (opt.camera != CameraKind::chase) {
      if (const auto p = project_with(cam, uav, w, h)) {
        const double bw = text_width("UAV", kBold), bh = line_h(kBold);
        const double r =
            cam.ortho ? sc.uav.frame_diagonal_m * cam.uav_scale * 0.55 * px_per_m + gap : 1.2 * bh;
        const Box b = place({{p->x - bw / 2, p->y - r - bh, p->x + bw / 2, p->y - r},
                             {p->x + r, p->y - bh / 2, p->x + r + bw, p->y + bh / 2},
                             {p->x - r - bw, p->y - bh / 2, p->x - r, p->y + bh / 2},
                             {p->x - bw / 2, p->y + r, p->x + bw / 2, p->y + r + bh}});
        text(b.x0, b.y0, "UAV", kBold, {1.0f, 0.85f, 0.3f, 1}, 0.0, true);
      }
    }
    if (cam.ortho) {
      // Metres along the area's lower and left edges.
      const double step =
          grid_step_m(side) * 5 >= side / 2 ? grid_step_m(side) * 2 : grid_step_m(side) * 5;
      for (double v = -std::floor(side / 2 / step) * step; v <= side / 2 + 1e-9; v += step) {
        if (const auto p = project_with(cam, {v, -side / 2, 0}, w, h)) {
          text(p->x, p->y + 3 * lay.s, fmt("%.0f", v), kSmall, {0.1f, 0.12f, 0.1f, 1}, 0.5);
        }
        if (const auto p = project_with(cam, {-side / 2, v, 0}, w, h)) {
          text(p->x - 4 * lay.s, p->y - line_h(kSmall) * 0.5, fmt("%.0f", v), kSmall,
               {0.1f, 0.12f, 0.1f, 1}, 1.0);
        }
      }
      if (const auto p = project_with(cam, {side / 2, -side / 2, 0}, w, h)) {
        text(p->x, p->y + 3 * lay.s + line_h(kSmall),
             "x, y in m; grid " + fmt("%.0f", grid_step_m(side)) + " m", kSmall,
             {0.1f, 0.12f, 0.1f, 1}, 1.0);
      }
    }
  }

  void build_panel(const Scene& sc, const Layout& lay) {
    const Overlay& o = sc.overlay;
    const double s = lay.s, x = lay.margin, y = lay.margin;
    const double pad = 12 * s;
    const double pw = std::max(lay.panel_w, text_width(o.title, kTitle) + 2 * pad);
    const int lh = line_h(kRegular);
    const Rgba white{1, 1, 1, 1}, dim{0.72f, 0.76f, 0.82f, 1};
    const double ph = pad * 2 + line_h(kTitle) + 2 * s + lh * 10.2 + 6 * s;
    rect(x, y, pw, ph, {0.06f, 0.08f, 0.12f, 0.78f});
    double cy = y + pad;
    text(x + pad, cy, o.title.empty() ? "skyrelay" : o.title, kTitle, white);
    cy += line_h(kTitle) + 2 * s;
    double label_w = 0;
    for (const char* l :
         {"time", "slot", "serving", "SNR", "rate", "delivered", "battery", "energy"}) {
      label_w = std::max(label_w, text_width(l, kRegular));
    }
    const double col2 = x + pad + label_w + 10 * s;
    auto row = [&](const std::string& label, const std::string& value, Rgba vc, int font = kBold) {
      text(x + pad, cy, label, kRegular, dim);
      text(col2, cy, value, font, vc);
      cy += lh;
    };
    row("time", fmt("%.1f s", o.time_s) + fmt(" of %.0f s", o.duration_s), white);
    row("slot", std::to_string(o.slot + 1) + " of " + std::to_string(o.slots), white);
    if (o.served_gn >= 0) {
      const bool out = o.snr_db < sc.snr_threshold_db;
      const Rgba sc_col = rgba(gn_state_colour(out ? GnState::outage : GnState::served));
      row("serving", "GN" + std::to_string(o.served_gn) + (out ? "  (outage)" : ""), sc_col);
      const Rgba snr_c = rgba(snr_colour(o.snr_db, sc.snr_scale_min_db, sc.snr_scale_max_db));
      // A swatch of the link colour next to the number ties the panel to the 3D link.
      rect(col2, cy + lh * 0.2, lh * 0.6, lh * 0.6, snr_c);
      text(col2 + lh * 0.9, cy, fmt("%.1f dB", o.snr_db), kBold, white);
      text(x + pad, cy, "SNR", kRegular, dim);
      cy += lh;
      row("rate", rate_text(o.rate_bps), white);
    } else {
      row("serving", "nobody (idle)", dim);
      row("SNR", "-", dim);
      row("rate", "-", dim);
    }
    row("delivered",
        bits_text(o.delivered_bits) + "  (worst GN " + bits_text(o.min_delivered_bits) + ")",
        white);
    // Battery gauge: colour by charge left.
    const double frac = std::clamp(o.battery_fraction, 0.0, 1.0);
    const Rgba bc = frac > 0.5   ? Rgba{0.25f, 0.80f, 0.35f, 1}
                    : frac > 0.2 ? Rgba{0.98f, 0.75f, 0.15f, 1}
                                 : Rgba{0.92f, 0.22f, 0.18f, 1};
    text(x + pad, cy, "battery", kRegular, dim);
    const double bw = 150 * s, bh = lh * 0.7, by = cy + lh * 0.15;
    rect(col2, by, bw, bh, {0.85f, 0.87f, 0.9f, 1});
    rect(col2 + 1.5 * s, by + 1.5 * s, bw - 3 * s, bh - 3 * s, {0.10f, 0.11f, 0.14f, 1});
    rect(col2 + 1.5 * s, by + 1.5 * s, (bw - 3 * s) * frac, bh - 3 * s, bc);
    rect(col2 + bw, by + bh * 0.25, 4 * s, bh * 0.5, {0.85f, 0.87f, 0.9f, 1});
    text(col2 + bw + 12 * s, cy, fmt("%.0f %%", 100 * frac), kBold, bc);
    cy += lh * 1.1;
    row("energy", fmt("%.1f kJ flown", o.energy_flown_j / 1e3), white);
    const double diff =
        o.energy_model_j > 0 ? 100 * (o.energy_flown_j / o.energy_model_j - 1) : 0.0;
    text(col2, cy, fmt("%.1f kJ model", o.energy_model_j / 1e3) + fmt("  (%+.1f %%)", diff),
         kRegular, dim);
    // Timeline along the panel's bottom edge.
    const double ty = y + ph - 5 * s;
    rect(x, ty, pw, 5 * s, {0.2f, 0.22f, 0.28f, 1});
    const double tf = o.duration_s > 0 ? std::clamp(o.time_s / o.duration_s, 0.0, 1.0) : 0.0;
    rect(x, ty, pw * tf, 5 * s, {0.55f, 0.65f, 1.0f, 1});
  }

  void build_legend(const Scene& sc, const Layout& lay) {
    const double s = lay.s, pad = 10 * s;
    const double lw =
        std::max(lay.legend_w, pad * 2 + 18 * s + text_width("ring: share of bits", kSmall));
    const double x = opt.width_px - lay.margin - lw, y = lay.margin;
    const int lh = line_h(kSmall);
    const Rgba white{1, 1, 1, 1}, dim{0.78f, 0.8f, 0.86f, 1};
    const double bar_h = 150 * s,
                 ph = pad * 2 + line_h(kBold) + 4 * s + bar_h + 10 * s + lh * 1.05 * 8;
    rect(x, y, lw, ph, {0.06f, 0.08f, 0.12f, 0.78f});
    double cy = y + pad;
    text(x + pad, cy, "link SNR (dB)", kBold, white);
    cy += line_h(kBold) + 4 * s;
    // Colour bar: high at the top.
    const double bx = x + pad, bwid = 16 * s;
    const double lo = sc.snr_scale_min_db, hi = sc.snr_scale_max_db;
    const int steps = 24;
    for (int i = 0; i < steps; ++i) {
      const double v0 = hi - (hi - lo) * i / steps, v1 = hi - (hi - lo) * (i + 1) / steps;
      vgrad(bx, cy + bar_h * i / steps, bwid, bar_h / steps + 0.5, rgba(snr_colour(v0, lo, hi)),
            rgba(snr_colour(v1, lo, hi)));
    }
    const double span = hi - lo;
    const double tick = span > 60 ? 20 : span > 30 ? 10 : span > 12 ? 5 : 2;
    for (double v = std::ceil(lo / tick) * tick; v <= hi + 1e-9; v += tick) {
      const double ty = cy + bar_h * (hi - v) / std::max(span, 1e-9);
      rect(bx + bwid, ty - 0.5 * s, 5 * s, 1.0 * s + 0.5, white);
      text(bx + bwid + 8 * s, ty - lh * 0.5, fmt("%.0f", v), kSmall, white);
    }
    if (sc.snr_threshold_db >= lo && sc.snr_threshold_db <= hi) {
      const double ty = cy + bar_h * (hi - sc.snr_threshold_db) / std::max(span, 1e-9);
      rect(bx - 3 * s, ty - 1 * s, bwid + 6 * s, 2 * s, {0, 0, 0, 1});
      text(bx + bwid + 40 * s, ty - lh * 0.5, "threshold", kSmall, {1.0f, 0.6f, 0.6f, 1});
    }
    if (sc.link.active) {
      // Where the current link sits on the scale.
      const double v = std::clamp(sc.link.snr_db, lo, hi);
      const double ty = cy + bar_h * (hi - v) / std::max(span, 1e-9);
      disc2d(bx - 7 * s, ty, 4.5 * s, white);
    }
    cy += bar_h + 10 * s;
    // GN states, the bits ring, path styles.
    auto item_dot = [&](Rgba c, const std::string& label) {
      disc2d(x + pad + 6 * s, cy + lh * 0.5, 5.5 * s, c);
      text(x + pad + 18 * s, cy, label, kSmall, white);
      cy += lh * 1.05;
    };
    item_dot(rgba(gn_state_colour(GnState::served)), "GN served now");
    item_dot(rgba(gn_state_colour(GnState::outage)), "GN in outage");
    item_dot(rgba(gn_state_colour(GnState::waiting)), "GN waiting");
    item_dot({1.0f, 0.78f, 0.10f, 1}, "ring: share of bits");
    auto item_line = [&](Rgba c, bool dashed, const std::string& label) {
      const double ly = cy + lh * 0.5 - 1.5 * s;
      if (dashed) {
        for (int i = 0; i < 3; ++i) rect(x + pad + i * 5 * s, ly, 3 * s, 2.5 * s, c);
      } else {
        rect(x + pad, ly, 13 * s, 3 * s, c);
      }
      text(x + pad + 18 * s, cy, label, kSmall, white);
      cy += lh * 1.05;
    };
    item_line({1, 1, 1, 1}, true, "planned path");
    item_line({0.45f, 0.35f, 1.0f, 1}, false, "flown path");
    item_line(rgba(snr_colour(hi, lo, hi)), false, "link GN-UAV-BS");
    item_dot({0.45f, 0.30f, 0.70f, 1}, "base station");
    (void)dim;
  }
};

Renderer::Renderer(const RenderOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Renderer::~Renderer() = default;
const RenderOptions& Renderer::options() const {
  return impl_->opt;
}
const Image& Renderer::render(const Scene& scene) {
  return impl_->render(scene);
}
std::optional<Pixel> Renderer::project(const Scene& scene, const Vec3& world_m) const {
  const Camera cam = make_camera(scene, impl_->opt);
  return project_with(cam, v3(world_m), impl_->opt.width_px, impl_->opt.height_px);
}

}  // namespace skyrelay::render
