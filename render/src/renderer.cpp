// The OSMesa renderer. Geometry comes from geometry.cpp (CPU, no GL): the static world is
// uploaded once into its own vertex buffers and re-uploaded only when it changes; the dynamic
// part (a few thousand vertices) is re-specified every frame. Each frame draws the 3D pass
// into a 4x multisampled framebuffer, resolves it with a shader into the OSMesa buffer, draws
// the 2D overlay (panel, legend, labels) on top and hands the OSMesa buffer (row 0 at the
// top) out as the RGB image. Uniform locations are looked up once, at construction.

#include "skyrelay/render/renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <numbers>
#include <string>
#include <vector>

#include "colour.hpp"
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

using Eigen::Matrix4d;
using Eigen::Vector3d;
using Eigen::Vector4d;
constexpr double kPi = std::numbers::pi;

using detail::Rgba;
using detail::rgba;
using detail::v3;

// Light and fog of the 3D pass (world frame, unit vector to the sun; RGB).
const Vector3d kSun = Vector3d(0.35, -0.55, 0.76).normalized();
const Vector3d kFog(0.80, 0.86, 0.92);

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
// The sample count is a compile-time constant (prepended as `const int samples = N;`), so
// llvmpipe's JIT unrolls the loop instead of running a dynamic one for every pixel.
constexpr const char* kResolveFs = R"(
uniform sampler2DMS tex;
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

// ---------------------------------------------------------------- overlay and camera

struct OverlayVertex {
  float p[2], uv[2], c[4];
};

struct Camera {
  Matrix4d view = Matrix4d::Identity(), proj = Matrix4d::Identity();
  Vector3d eye = Vector3d::Zero();
  bool ortho = false;
  double uav_scale = 1.0;  ///< the UAV is drawn this many times its real size (geometry_view)
  double horizon_v = 0.5;  ///< where the horizon crosses the screen (0 bottom, 1 top)
  double far_m = 1.0;      ///< far clipping distance (perspective)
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
  cam.uav_scale = geometry_view(sc, o.camera).uav_scale;
  const double w = o.width_px, h = o.height_px, aspect = w / h;
  const double side = std::max(sc.area_side_m, 1.0);
  const Vector3d uav = v3(sc.uav.position_m);
  switch (o.camera) {
    case CameraKind::chase: {
      const double d = std::max(sc.uav.frame_diagonal_m, 0.1) * cam.uav_scale;
      const Vector3d f(std::cos(sc.uav.heading_rad), std::sin(sc.uav.heading_rad), 0.0);
      // Behind and above so the UAV sits in the lower middle with the ground ahead in view.
      cam.eye = uav - f * 3.8 * d + Vector3d::UnitZ() * 1.85 * d;
      const double pitch = 17.0 * kPi / 180.0, fovy = 52.0 * kPi / 180.0;
      const Vector3d dir = f * std::cos(pitch) - Vector3d::UnitZ() * std::sin(pitch);
      cam.view = look_at(cam.eye, cam.eye + dir, Vector3d::UnitZ());
      cam.far_m = 8.0 * side;
      cam.proj = perspective(fovy, aspect, 0.05, cam.far_m);
      cam.horizon_v = 0.5 + 0.5 * std::tan(pitch) / std::tan(fovy / 2);
      break;
    }
    case CameraKind::orbit: {
      const double az = 2 * kPi * sc.overlay.time_s / std::max(o.orbit_period_s, 1e-3) - 0.75 * kPi;
      cam.eye =
          Vector3d(std::cos(az), std::sin(az), 0.0) * 0.95 * side + Vector3d::UnitZ() * 0.50 * side;
      const Vector3d target(0.0, 0.0, 0.0);
      cam.view = look_at(cam.eye, target, Vector3d::UnitZ());
      const double fovy = 46.0 * kPi / 180.0;
      cam.far_m = 8.0 * side;
      cam.proj = perspective(fovy, aspect, 0.5, cam.far_m);
      const double pitch =
          std::atan2(cam.eye.z() - target.z(), (cam.eye - target).head<2>().norm());
      cam.horizon_v = 0.5 + 0.5 * std::tan(pitch) / std::tan(fovy / 2);
      break;
    }
    case CameraKind::top: {
      cam.ortho = true;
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

/// Window rows [0, result) (GL convention, row 0 at the bottom) in which every sample shows
/// the ground quad [-ground_half_m, ground_half_m]^2 at z = 0: h when the ground fills the frame
/// (top view), the rows a few below where the far plane cuts the ground in perspective (the
/// camera has no roll, so that cut is a horizontal line), 0 when that cannot be shown.
int ground_rows(const Camera& cam, int h, double ground_half_m) {
  // The ground inside the view volume is the convex polygon where the frustum's 12 edges
  // cross z = 0; it is all ground quad if those crossings are.
  const Matrix4d inv = cam.vp().inverse();
  Vector3d corner[8];  // index bits: x, y, z of the NDC cube (0: -1, 1: +1); z 0 = near
  for (int i = 0; i < 8; ++i) {
    const Vector4d c = inv * Vector4d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1, 1);
    corner[i] = c.head<3>() / c.w();
  }
  for (int i = 0; i < 8; ++i) {
    for (int bit : {1, 2, 4}) {
      if ((i & bit) != 0) continue;
      const Vector3d& a = corner[i];
      const Vector3d& b = corner[i | bit];
      if ((a.z() > 0) == (b.z() > 0)) continue;
      const Vector3d x = a + (b - a) * (a.z() / (a.z() - b.z()));
      if (std::max(std::abs(x.x()), std::abs(x.y())) > 0.999 * ground_half_m) return 0;
    }
  }
  if (cam.ortho) {
    const bool spans = corner[0].z() > 0 && corner[4].z() < 0;      // near above, far below
    return spans && std::abs(cam.view(2, 2)) > 1.0 - 1e-9 ? h : 0;  // looking straight down
  }
  // Perspective: the near plane must be clear of the ground (all four corners above it).
  for (int i = 0; i < 4; ++i) {
    if (corner[i].z() <= 0) return 0;
  }
  const Vector3d up = cam.view.block<1, 3>(1, 0).transpose();
  const Vector3d fwd = -cam.view.block<1, 3>(2, 0).transpose();
  if (up.z() <= 1e-6 || std::abs(cam.view(0, 2)) > 1e-9) return 0;  // rolled or upside down
  // The point straight ahead on the far plane at z = 0: eye + y up + far fwd.
  const double y_eye = -(cam.eye.z() + cam.far_m * fwd.z()) / up.z();
  const double ndc_y = cam.proj(1, 1) * y_eye / cam.far_m;
  // 4 rows of margin: ground samples whose depth rounds to the far plane's show the sky
  // (GL_LEQUAL), and those lie well within a row of the cut.
  const double row = std::floor((ndc_y + 1.0) * 0.5 * h) - 4.0;
  return static_cast<int>(std::clamp(row, 0.0, static_cast<double>(h)));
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

/// RGBA -> RGB for n pixels. Four pixels at a time as 32-bit words (about 0.4 ms instead of
/// 0.65 ms per 1280x720 frame byte by byte); byte order as in memory on little-endian hosts.
void strip_alpha(const std::uint8_t* src, std::uint8_t* dst, std::size_t n) {
  std::size_t i = 0;
  if constexpr (std::endian::native == std::endian::little) {
    for (; i + 4 <= n; i += 4, src += 16, dst += 12) {
      std::uint32_t p[4];
      std::memcpy(p, src, sizeof p);
      const std::uint32_t out[3] = {(p[0] & 0xFFFFFFu) | (p[1] << 24),
                                    ((p[1] >> 8) & 0xFFFFu) | (p[2] << 16),
                                    ((p[2] >> 16) & 0xFFu) | (p[3] << 8)};
      std::memcpy(dst, out, sizeof out);
    }
  }
  for (; i < n; ++i, src += 4, dst += 3) {
    dst[0] = src[0];
    dst[1] = src[1];
    dst[2] = src[2];
  }
}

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
  // Uniform locations, looked up once after linking.
  struct {
    GLint vp, sun, eye, fog_colour, fog_per_m;
  } mesh_u{};
  struct {
    GLint vp, eye, half_side_m, grid_m, fog_colour, fog_per_m;
  } ground_u{};
  struct {
    GLint vp, viewport_px, width_px, dash_m, dash_offset_m;
  } line_u{};
  struct {
    GLint top_colour, horizon_colour, horizon_v;
  } sky_u{};
  struct {
    GLint tex;
  } resolve_u{};
  struct {
    GLint viewport_px, atlas;
  } overlay_u{};
  // Vertex buffers: the static world (uploaded when it changes), the per-frame geometry
  // (re-specified every frame) and the overlay. One VAO per buffer and vertex layout.
  gl::Buffer ground_vbo, static_mesh_vbo, static_line_vbo, mesh_vbo, line_vbo, overlay_vbo;
  gl::VertexArray ground_vao, static_mesh_vao, static_line_vao, mesh_vao, line_vao, overlay_vao,
      empty_vao;
  std::optional<StaticWorld> static_world_drawn;  // what the static buffers hold
  GLsizei static_opaque_n = 0, static_planned_n = 0;
  double ground_half_m = 0.0;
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
    const std::string resolve_fs =
        "#version 330 core\nconst int samples = " + std::to_string(samples) + ";" + kResolveFs;
    resolve_prog = gl::make_program("resolve", kFullscreenVs, nullptr, resolve_fs.c_str());
    overlay_prog = gl::make_program("overlay", kOverlayVs, nullptr, kOverlayFs);

    mesh_u = {uniform(mesh_prog, "vp"), uniform(mesh_prog, "sun"), uniform(mesh_prog, "eye"),
              uniform(mesh_prog, "fog_colour"), uniform(mesh_prog, "fog_per_m")};
    ground_u = {uniform(ground_prog, "vp"),          uniform(ground_prog, "eye"),
                uniform(ground_prog, "half_side_m"), uniform(ground_prog, "grid_m"),
                uniform(ground_prog, "fog_colour"),  uniform(ground_prog, "fog_per_m")};
    line_u = {uniform(line_prog, "vp"), uniform(line_prog, "viewport_px"),
              uniform(line_prog, "width_px"), uniform(line_prog, "dash_m"),
              uniform(line_prog, "dash_offset_m")};
    sky_u = {uniform(sky_prog, "top_colour"), uniform(sky_prog, "horizon_colour"),
             uniform(sky_prog, "horizon_v")};
    resolve_u = {uniform(resolve_prog, "tex")};
    overlay_u = {uniform(overlay_prog, "viewport_px"), uniform(overlay_prog, "atlas")};
    // Uniforms that never change for this renderer are set here, once.
    glUseProgram(mesh_prog.get());
    glUniform3f(mesh_u.sun, float(kSun.x()), float(kSun.y()), float(kSun.z()));
    glUniform3f(mesh_u.fog_colour, float(kFog.x()), float(kFog.y()), float(kFog.z()));
    glUseProgram(ground_prog.get());
    glUniform3f(ground_u.fog_colour, float(kFog.x()), float(kFog.y()), float(kFog.z()));
    glUseProgram(line_prog.get());
    glUniform2f(line_u.viewport_px, float(o.width_px), float(o.height_px));
    glUseProgram(sky_prog.get());
    glUniform3f(sky_u.top_colour, 0.33f, 0.53f, 0.80f);
    glUniform3f(sky_u.horizon_colour, float(kFog.x()), float(kFog.y()), float(kFog.z()));
    glUseProgram(resolve_prog.get());
    glUniform1i(resolve_u.tex, 0);
    glUseProgram(overlay_prog.get());
    glUniform2f(overlay_u.viewport_px, float(o.width_px), float(o.height_px));
    glUniform1i(overlay_u.atlas, 0);
    glUseProgram(0);

    auto mesh_layout = [](gl::VertexArray& vao, gl::Buffer& vbo) {
      vao = gl::make_vertex_array();
      vbo = gl::make_buffer();
      glBindVertexArray(vao.get());
      glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
      attrib(0, 3, sizeof(MeshVertex), offsetof(MeshVertex, p));
      attrib(1, 3, sizeof(MeshVertex), offsetof(MeshVertex, n));
      attrib(2, 4, sizeof(MeshVertex), offsetof(MeshVertex, c));
    };
    auto line_layout = [](gl::VertexArray& vao, gl::Buffer& vbo) {
      vao = gl::make_vertex_array();
      vbo = gl::make_buffer();
      glBindVertexArray(vao.get());
      glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
      attrib(0, 3, sizeof(LineVertex), offsetof(LineVertex, p));
      attrib(1, 4, sizeof(LineVertex), offsetof(LineVertex, c));
      attrib(2, 1, sizeof(LineVertex), offsetof(LineVertex, along));
    };
    mesh_layout(static_mesh_vao, static_mesh_vbo);
    mesh_layout(mesh_vao, mesh_vbo);
    line_layout(static_line_vao, static_line_vbo);
    line_layout(line_vao, line_vbo);
    ground_vao = gl::make_vertex_array();
    ground_vbo = gl::make_buffer();
    glBindVertexArray(ground_vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, ground_vbo.get());
    attrib(0, 3, sizeof(MeshVertex), offsetof(MeshVertex, p));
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

  static GLint uniform(const gl::Program& p, const char* name) {
    const GLint loc = glGetUniformLocation(p.get(), name);
    if (loc < 0) throw RenderError(std::string("OpenGL: no uniform ") + name);
    return loc;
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

  /// Uploads the static world's geometry if it differs from what the buffers hold.
  void update_static(const Scene& sc) {
    StaticWorld world = static_world(sc);
    if (static_world_drawn && *static_world_drawn == world) return;
    const StaticGeometry g = build_static_geometry(world, geometry_view(sc, opt.camera));
    auto upload = [](const gl::Buffer& vbo, const auto& v) {
      glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(v[0])), v.data(),
                   GL_STATIC_DRAW);
    };
    upload(ground_vbo, g.ground);
    upload(static_mesh_vbo, g.opaque);
    upload(static_line_vbo, g.planned);
    ground_half_m = g.ground_half_m;
    static_opaque_n = static_cast<GLsizei>(g.opaque.size());
    static_planned_n = static_cast<GLsizei>(g.planned.size());
    const double side = std::max(world.area_side_m, 1.0);
    const bool ortho = opt.camera == CameraKind::top;
    glUseProgram(ground_prog.get());
    glUniform1f(ground_u.half_side_m, float(side / 2));
    glUniform1f(ground_u.grid_m, float(grid_step_m(side)));
    glUniform1f(ground_u.fog_per_m, float(ortho ? 0.0 : 0.35 / side));
    glUseProgram(mesh_prog.get());
    glUniform1f(mesh_u.fog_per_m, float(ortho ? 0.0 : 0.35 / side));
    static_world_drawn = std::move(world);
  }

  /// Re-specifies `vbo` with the concatenation of `parts` (orphaning last frame's storage).
  template <class V>
  static void upload_parts(const gl::Buffer& vbo,
                           std::initializer_list<const std::vector<V>*> parts) {
    std::size_t n = 0;
    for (const auto* p : parts) n += p->size();
    glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(n * sizeof(V)), nullptr, GL_STREAM_DRAW);
    std::size_t at = 0;
    for (const auto* p : parts) {
      if (!p->empty()) {
        glBufferSubData(GL_ARRAY_BUFFER, static_cast<GLintptr>(at * sizeof(V)),
                        static_cast<GLsizeiptr>(p->size() * sizeof(V)), p->data());
      }
      at += p->size();
    }
  }

  const Image& render(const Scene& sc) {
    make_current();
    const int w = opt.width_px, h = opt.height_px;
    const Camera cam = make_camera(sc, opt);
    const Layout lay(w, h);
    const double side = std::max(sc.area_side_m, 1.0);
    const Eigen::Matrix4f vpf = cam.vp().cast<float>();
    const Vector3d uav = v3(sc.uav.position_m);

    // The static world's buffers, only when it changed.
    update_static(sc);

    // ---- 3D pass
    if (samples > 1) {
      glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo.get());
    } else {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    glViewport(0, 0, w, h);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    // Ground and sky cover every pixel: only depth needs clearing. (Measured on llvmpipe:
    // the clear is cheaper than setting depth by drawing the ground with no depth test.)
    glClear(GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);

    // Ground: one big quad, shaded procedurally (grid lines anti-aliased in the shader).
    glUseProgram(ground_prog.get());
    glUniformMatrix4fv(ground_u.vp, 1, GL_FALSE, vpf.data());
    glUniform3f(ground_u.eye, float(cam.eye.x()), float(cam.eye.y()), float(cam.eye.z()));
    glBindVertexArray(ground_vao.get());
    glDrawArrays(GL_TRIANGLES, 0, 6);

    if (!cam.ortho) {
      // At the far plane after the ground: the depth test keeps the sky off the ground. The
      // scissor spares those tests (4 per pixel at 4x MSAA) in the rows that are all ground;
      // it cuts no sky, so the frame is the same.
      const int rows = ground_rows(cam, h, ground_half_m);
      glEnable(GL_SCISSOR_TEST);
      glScissor(0, rows, w, h - rows);
      glUseProgram(sky_prog.get());
      glUniform1f(sky_u.horizon_v, float(cam.horizon_v));
      glBindVertexArray(empty_vao.get());
      glDrawArrays(GL_TRIANGLES, 0, 3);
      glDisable(GL_SCISSOR_TEST);
    }

    // ---- the dynamic geometry, built every frame
    const DynamicGeometry dyn = build_dynamic_geometry(sc, geometry_view(sc, opt.camera));
    upload_parts(mesh_vbo, {&dyn.gn_discs, &dyn.opaque, &dyn.translucent});
    upload_parts(line_vbo, {&dyn.flown, &dyn.drop, &dyn.link});

    // Opaque meshes: GN discs, the static world, then the rest of the GN markers and the UAV.
    glUseProgram(mesh_prog.get());
    glUniformMatrix4fv(mesh_u.vp, 1, GL_FALSE, vpf.data());
    glUniform3f(mesh_u.eye, float(cam.eye.x()), float(cam.eye.y()), float(cam.eye.z()));
    const auto discs_n = static_cast<GLsizei>(dyn.gn_discs.size());
    const auto opaque_n = static_cast<GLsizei>(dyn.opaque.size());
    const auto translucent_n = static_cast<GLsizei>(dyn.translucent.size());
    glBindVertexArray(mesh_vao.get());
    if (discs_n > 0) glDrawArrays(GL_TRIANGLES, 0, discs_n);
    if (static_opaque_n > 0) {
      glBindVertexArray(static_mesh_vao.get());
      glDrawArrays(GL_TRIANGLES, 0, static_opaque_n);
      glBindVertexArray(mesh_vao.get());
    }
    if (opaque_n > 0) glDrawArrays(GL_TRIANGLES, discs_n, opaque_n);

    glUseProgram(line_prog.get());
    glUniformMatrix4fv(line_u.vp, 1, GL_FALSE, vpf.data());
    auto draw_lines = [&](const gl::VertexArray& vao, GLint first, GLsizei n, double width_px,
                          double dash_m) {
      if (n <= 0) return;
      glUniform1f(line_u.width_px, float(width_px));
      glUniform1f(line_u.dash_m, float(dash_m));
      glUniform1f(line_u.dash_offset_m, 0.0f);
      glBindVertexArray(vao.get());
      glDrawArrays(GL_LINES, first, n);
    };
    const double lw = std::max(0.3, lay.s);
    const bool outage = sc.link.active && sc.link.snr_db < sc.snr_threshold_db;
    const auto flown_n = static_cast<GLsizei>(dyn.flown.size());
    const auto drop_n = static_cast<GLsizei>(dyn.drop.size());
    const auto link_n = static_cast<GLsizei>(dyn.link.size());
    draw_lines(line_vao, 0, flown_n, std::max(1.5, 3.0 * lw), 0.0);
    draw_lines(static_line_vao, 0, static_planned_n, std::max(1.2, 2.0 * lw), side / 60.0);
    draw_lines(line_vao, flown_n, drop_n, std::max(1.0, 1.5 * lw), std::max(uav.z(), 1.0) / 25.0);
    // The link GN -> UAV -> BS: solid, or dashed and thinner in outage.
    draw_lines(line_vao, flown_n + drop_n, link_n, std::max(1.5, (outage ? 3.0 : 5.0) * lw),
               outage ? side / 80.0 : 0.0);
    if (translucent_n > 0) {
      glEnable(GL_BLEND);
      glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
      glUseProgram(mesh_prog.get());
      glBindVertexArray(mesh_vao.get());
      glDrawArrays(GL_TRIANGLES, discs_n + opaque_n, translucent_n);
      glDepthMask(GL_TRUE);
      glDisable(GL_BLEND);
    }

    // The overlay's vertices.
    ov.clear();
    build_labels(sc, cam, lay);
    build_panel(sc, lay);
    build_legend(sc, lay);

    // ---- resolve into the OSMesa buffer
    if (samples > 1) {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glDisable(GL_DEPTH_TEST);
      glUseProgram(resolve_prog.get());
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, msaa_colour.get());
      glBindVertexArray(empty_vao.get());
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }

    // ---- overlay
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glUseProgram(overlay_prog.get());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, atlas_tex.get());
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
    // OSMesa's RGB format is not reliable on gallium: render RGBA and strip the alpha here.
    strip_alpha(osmesa_rgba.data(), image.rgb.data(),
                static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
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
