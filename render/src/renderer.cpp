// The OSMesa renderer. Geometry comes from geometry.cpp (CPU, no GL): the static world is
// uploaded once into its own vertex buffers and re-uploaded only when it changes; the dynamic
// part (a few thousand vertices) is re-specified every frame. A frame is drawn into an RGBA
// framebuffer of our own and read back as RGB with glReadPixels; the overlay panel takes a
// column at the left, the 3D view the rest. Per frame:
//   1. the objects (markers, BS, UAV, paths, link) into a 4x multisampled layer over
//      transparent black, cleared and later resolved only in the screen tiles the CPU finds
//      them to reach (TileCover): most of a frame holds no object;
//   2. sky and ground, single-sampled (the ground's grid is anti-aliased in its shader);
//   3. the layer resolved over them (premultiplied alpha);
//   4. the overlay: panel, legend, labels placed so that none overlaps another (labels.hpp).
// Only the objects pay for multisampling; llvmpipe spends its time on fragments, so the big
// ground and sky quads cost one fragment per pixel instead of four depth tests and stores.
// Uniform locations are looked up once, at construction. docs/RENDER.md has the measurements.

#include "skyrelay/render/renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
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

const char* camera_name(CameraKind kind) {
  return name_of(kCameraNames, kind).data();  // the table's literals are NUL-terminated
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

// Lighting and fog per vertex: the meshes are small on screen and their normals are constant
// across a face (boxes) or smooth (spheres, cylinders), so the frame looks the same, and
// llvmpipe's fragment work per sample is a plain colour. Unlit when the normal is zero
// (emissive: lights, glows); fog fades distant things to the horizon so that depth reads in
// perspective views. Nothing is drawn below the ground (the ground no longer hides it: it
// is drawn on its own, see render()).
constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 p;
layout(location = 1) in vec3 n;
layout(location = 2) in vec4 c;
uniform mat4 vp;
uniform vec3 sun; uniform vec3 eye; uniform vec3 fog_colour; uniform float fog_per_m;
out vec4 vc;
void main() {
  gl_Position = vp * vec4(p, 1.0);
  gl_ClipDistance[0] = p.z;
  vec3 col = c.rgb;
  if (dot(n, n) > 0.01) {
    float d = max(dot(n, sun), 0.0);
    col *= 0.38 + 0.22 * (0.5 + 0.5 * n.z) + 0.55 * d;
  }
  float f = 1.0 - exp(-length(p - eye) * fog_per_m);
  vc = vec4(mix(col, fog_colour, f * 0.85), c.a);
}
)";
constexpr const char* kMeshFs = R"(#version 330 core
in vec4 vc;
out vec4 o;
void main() { o = vc; }
)";

// The ground's coordinates in grid steps and its offset from the eye are linear in the
// world position, so the vertex shader computes them and the rasterizer interpolates them
// exactly; the fragment shader is left with the per-pixel part.
constexpr const char* kGroundVs = R"(#version 330 core
layout(location = 0) in vec3 p;
uniform mat4 vp;
out vec2 w;
void main() { gl_Position = vp * vec4(p, 1.0); w = p.xy; }
)";
// Procedural metric grid: minor lines every grid_m, major every 5, the area boundary as a
// bright band; widths in pixels via fwidth so they stay crisp (and anti-aliased without
// multisampling) at any distance. One varying: llvmpipe pays per interpolated component and
// pixel, and the rest derives cheaply from w. FOG (prepended) is 0 in the top view.
constexpr const char* kGroundFs = R"(
in vec2 w;
uniform vec3 eye; uniform float half_side_m; uniform float grid_m;
uniform vec3 fog_colour; uniform float fog_per_m;
out vec4 o;
// x: position in grid steps, offset by half a step (lines where fract(x) = 0.5);
// px_per_step: pixels per grid step.
float grid_line(vec2 x, vec2 px_per_step, float width_px) {
  vec2 d = abs(fract(x) - 0.5) * px_per_step;
  return clamp(0.5 * width_px + 0.5 - min(d.x, d.y), 0.0, 1.0);
}
void main() {
  vec2 g = w * (1.0 / grid_m) - 0.5;
  vec2 px_per_step = 1.0 / max(fwidth(g), vec2(1e-6));
  float cheb = max(abs(w.x), abs(w.y));
  bool inside = cheb <= half_side_m;
  vec3 col = inside ? vec3(0.64, 0.70, 0.58) : vec3(0.50, 0.55, 0.47);
  float fade = inside ? 1.0 : 0.45;
  col = mix(col, vec3(0.30, 0.36, 0.30), grid_line(g, px_per_step, 1.0) * 0.35 * fade);
  col = mix(col, vec3(0.22, 0.27, 0.22),
            grid_line(g * 0.2 - 0.4, px_per_step * 5.0, 1.6) * 0.55 * fade);
  float bd = abs(cheb - half_side_m) * min(px_per_step.x, px_per_step.y) * (1.0 / grid_m);
  col = mix(col, vec3(0.98, 0.97, 0.90), clamp(2.5 - bd, 0.0, 1.0));
#if FOG
  float f = 1.0 - exp(-length(vec3(w - eye.xy, -eye.z)) * fog_per_m);
  col = mix(col, fog_colour, f);
#endif
  o = vec4(col, 1.0);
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
  o = vec4(fc.rgb, 1.0);  // opaque: lines are drawn without blending
}
)";

// The multisampled layer is cleared and resolved in rectangles given in normalised device
// coordinates (TileCover::rects). The clear writes transparent black at the far plane.
constexpr const char* kCompositeVs = R"(#version 330 core
layout(location = 0) in vec2 p;
void main() { gl_Position = vec4(p, 0.0, 1.0); }
)";
constexpr const char* kClearVs = R"(#version 330 core
layout(location = 0) in vec2 p;
void main() { gl_Position = vec4(p, 1.0, 1.0); }
)";
constexpr const char* kClearFs = R"(#version 330 core
out vec4 o;
void main() { o = vec4(0.0); }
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
// The multisampled layer holds the objects over transparent black with premultiplied alpha;
// the average of a pixel's samples is composited over the background (blend ONE,
// ONE_MINUS_SRC_ALPHA). The sample count is a compile-time constant (prepended as
// `const int samples = N;`), so llvmpipe's JIT unrolls the loop.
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
// Glyph coverage fetched texel-exact (glyphs sit on whole pixels); flat quads fetch the
// atlas's texel (0, 0), kept at full coverage: one path for all, no branch per pixel.
constexpr const char* kOverlayFs = R"(#version 330 core
in vec2 fuv; in vec4 fc;
uniform sampler2D atlas;
out vec4 o;
void main() { o = vec4(fc.rgb, fc.a * texelFetch(atlas, ivec2(fuv), 0).r); }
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
  double px_per_m = 0.0;   ///< top camera: map scale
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

/// The frame's regions in image pixels (y down): the overlay panel, a column at the left, and
/// the 3D view beside it, so that the panel never covers the scene. Worked out once per
/// renderer from the frame size and the fonts (Renderer::Impl::make_frame).
struct Frame {
  int w = 0, h = 0;
  double s = 1.0;  ///< 3D line widths: pixels per 720p pixel, min(h / 720, w / 1280)
  double u = 1.0;  ///< overlay sizes: h / 720 (the fonts follow the frame height)
  bool hud_shown = false;
  PixelRect hud, scene;
  double pad = 0.0;                                       ///< inside the panel
  double value_x = 0.0;                                   ///< the panel's value column
  double gap = 0.0;                                       ///< between labels and their markers
  int glx() const { return static_cast<int>(scene.x0); }  ///< the scene's GL viewport
  int gly() const { return h - static_cast<int>(scene.y1); }
  int glw() const { return static_cast<int>(scene.width()); }
  int glh() const { return static_cast<int>(scene.height()); }
};

Camera make_camera(const Scene& sc, const RenderOptions& o, const Frame& fr) {
  Camera cam;
  const GeometryView gv = geometry_view(sc, o.camera, o.top_extent);
  cam.uav_scale = gv.uav_scale;
  const double w = fr.scene.width(), h = fr.scene.height(), aspect = w / h;
  const double side = std::max(sc.area_side_m, 1.0);
  const Vector3d uav = v3(sc.uav.position_m);
  // Fields of view are set for 16:9; a narrower view (beside the panel) keeps the width of
  // the field and gains height, so that it shows as much to the sides.
  const auto fov_y = [aspect](double fovy_16_9_deg) {
    const double t = std::tan(fovy_16_9_deg * kPi / 360.0) * std::max(1.0, (16.0 / 9.0) / aspect);
    return 2.0 * std::atan(t);
  };
  switch (o.camera) {
    case CameraKind::chase: {
      const double d = std::max(sc.uav.frame_diagonal_m, 0.1) * cam.uav_scale;
      const Vector3d f(std::cos(sc.uav.heading_rad), std::sin(sc.uav.heading_rad), 0.0);
      // Behind and above so the UAV sits in the lower middle with the ground ahead in view.
      cam.eye = uav - f * 3.8 * d + Vector3d::UnitZ() * 1.85 * d;
      const double pitch = 17.0 * kPi / 180.0, fovy = fov_y(52.0);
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
      const double fovy = fov_y(46.0);
      cam.far_m = 8.0 * side;
      cam.proj = perspective(fovy, aspect, 0.5, cam.far_m);
      const double pitch =
          std::atan2(cam.eye.z() - target.z(), (cam.eye - target).head<2>().norm());
      cam.horizon_v = 0.5 + 0.5 * std::tan(pitch) / std::tan(fovy / 2);
      break;
    }
    case CameraKind::top: {
      cam.ortho = true;
      // The extent, centred and as large as the view allows, metres square.
      const GroundRect r = top_view_extent(sc, o.top_extent);
      cam.px_per_m = std::min(w / r.width_m(), h / r.height_m());
      const double cx = 0.5 * (r.x0_m + r.x1_m), cy = 0.5 * (r.y0_m + r.y1_m);
      const double hw = 0.5 * w / cam.px_per_m, hh = 0.5 * h / cam.px_per_m;
      // Straight down from above the origin: view x, y are world x, y.
      cam.eye = Vector3d(0.0, 0.0, 20.0 * side);
      cam.view = look_at(cam.eye, Vector3d::Zero(), Vector3d::UnitY());
      cam.proj = orthographic(cx - hw, cx + hw, cy - hh, cy + hh, 1.0, 40.0 * side);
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

/// Image pixel of a world point: the scene's viewport within the frame.
std::optional<Pixel> project_with(const Camera& cam, const Vector3d& p, const Frame& fr) {
  const Vector4d c = cam.vp() * Vector4d(p.x(), p.y(), p.z(), 1.0);
  if (c.w() <= 1e-9) return std::nullopt;
  return Pixel{fr.scene.x0 + (c.x() / c.w() + 1.0) * 0.5 * fr.scene.width(),
               fr.scene.y0 + (1.0 - c.y() / c.w()) * 0.5 * fr.scene.height()};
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

/// Widths of the 3D lines in pixels, and the link's dash length (outage) in metres.
struct LineWidths {
  double flown_px, planned_px, drop_px, link_px, link_dash_m;
};
LineWidths line_widths(const Scene& sc, const Frame& fr) {
  const double lw = std::max(0.3, fr.s);
  const bool outage = sc.link.active && sc.link.snr_db < sc.snr_threshold_db;
  const double side = std::max(sc.area_side_m, 1.0);
  return {std::max(1.5, 3.0 * lw), std::max(1.2, 2.0 * lw), std::max(1.0, 1.5 * lw),
          std::max(1.5, (outage ? 3.0 : 5.0) * lw), outage ? side / 80.0 : 0.0};
}

/// The overlay panel's background.
constexpr Rgba kHudBackground{0.07f, 0.08f, 0.11f, 1.0f};

/// Tile size of the multisampled layer's cover (TileCover). Smaller tiles fit the objects
/// closer (measured: 64 px tiles cover 16 % of a chase frame, 32 px 11 %), at a few more
/// rectangles to draw.
constexpr int kTilePx = 32;

}  // namespace

/// GL rows run bottom to top, Image rows top to bottom.
void flip_rows(Image& img) {
  const auto row = static_cast<std::ptrdiff_t>(3 * img.width);
  for (int y = 0; y < img.height / 2; ++y) {
    std::swap_ranges(img.rgb.begin() + y * row, img.rgb.begin() + (y + 1) * row,
                     img.rgb.end() - (y + 1) * row);
  }
}

/// Side of the (unused) OSMesa window-system buffer.
constexpr int kOsmesaSidePx = 16;

// ---------------------------------------------------------------- the renderer

struct Renderer::Impl {
  gl::Context ctx;  // first: destroyed last, after every GL object below
  RenderOptions opt;
  // OSMesa wants a buffer for its window-system framebuffer, but nothing is drawn there: each
  // frame is drawn into frame_fbo and read back with glReadPixels as RGB, top row first (no
  // copy of OSMesa's buffer at every glFinish, no conversion of our own).
  std::vector<std::uint8_t> osmesa_rgba;
  Image image;
  bool pack_invert = false;  // GL_MESA_pack_invert: glReadPixels gives the top row first
  gl::Renderbuffer frame_colour, frame_depth;
  gl::Framebuffer frame_fbo;
  int samples = 1;
  gl::Texture msaa_colour;
  gl::Renderbuffer msaa_depth;
  gl::Framebuffer msaa_fbo;
  gl::Program mesh_prog, ground_prog, line_prog, sky_prog, clear_prog, resolve_prog, overlay_prog;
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
  gl::Buffer ground_vbo, static_mesh_vbo, static_line_vbo, mesh_vbo, line_vbo, overlay_vbo,
      composite_vbo;
  gl::VertexArray ground_vao, static_mesh_vao, static_line_vao, mesh_vao, line_vao, overlay_vao,
      composite_vao, empty_vao;
  std::optional<StaticWorld> static_world_drawn;  // what the static buffers hold
  GeometryView static_view_drawn;
  StaticGeometry static_geometry;   // their CPU copy: where the static world is on screen
  std::vector<float> composite_xy;  // the resolve's rectangles, 2 triangles each, NDC
  gl::Texture atlas_tex;
  text::Atlas atlas;
  Frame frame;  // after the atlas: the panel is measured in its fonts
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
    osmesa_rgba.assign(4 * kOsmesaSidePx * kOsmesaSidePx, 0);
    make_current();
    GLint extensions = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &extensions);
    for (GLint i = 0; i < extensions; ++i) {
      const auto* e = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, GLuint(i)));
      if (e != nullptr && std::strcmp(e, "GL_MESA_pack_invert") == 0) pack_invert = true;
    }
    frame_colour = gl::make_renderbuffer();
    glBindRenderbuffer(GL_RENDERBUFFER, frame_colour.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, o.width_px, o.height_px);
    frame_depth = gl::make_renderbuffer();  // the objects' depth test without multisampling
    glBindRenderbuffer(GL_RENDERBUFFER, frame_depth.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, o.width_px, o.height_px);
    frame_fbo = gl::make_framebuffer();
    glBindFramebuffer(GL_FRAMEBUFFER, frame_fbo.get());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                              frame_colour.get());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                              frame_depth.get());
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw RenderError("OpenGL: frame framebuffer incomplete");
    }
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
    const bool fog = o.camera != CameraKind::top;
    const std::string ground_fs =
        std::string("#version 330 core\n#define FOG ") + (fog ? "1" : "0") + "\n" + kGroundFs;
    ground_prog = gl::make_program("ground", kGroundVs, nullptr, ground_fs.c_str());
    line_prog = gl::make_program("line", kLineVs, kLineGs, kLineFs);
    sky_prog = gl::make_program("sky", kSkyVs, nullptr, kSkyFs);
    const std::string resolve_fs =
        "#version 330 core\nconst int samples = " + std::to_string(samples) + ";" + kResolveFs;
    resolve_prog = gl::make_program("resolve", kCompositeVs, nullptr, resolve_fs.c_str());
    clear_prog = gl::make_program("clear", kClearVs, nullptr, kClearFs);
    overlay_prog = gl::make_program("overlay", kOverlayVs, nullptr, kOverlayFs);

    mesh_u = {uniform(mesh_prog, "vp"), uniform(mesh_prog, "sun"), uniform(mesh_prog, "eye"),
              uniform(mesh_prog, "fog_colour"), uniform(mesh_prog, "fog_per_m")};
    // Without fog the compiler drops its uniforms: -1, which glUniform* ignores.
    const auto fog_uniform = [&](const char* name) {
      return fog ? uniform(ground_prog, name) : glGetUniformLocation(ground_prog.get(), name);
    };
    ground_u = {uniform(ground_prog, "vp"),          fog_uniform("eye"),
                uniform(ground_prog, "half_side_m"), uniform(ground_prog, "grid_m"),
                fog_uniform("fog_colour"),           fog_uniform("fog_per_m")};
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
    composite_vao = gl::make_vertex_array();
    composite_vbo = gl::make_buffer();
    glBindVertexArray(composite_vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, composite_vbo.get());
    attrib(0, 2, 2 * sizeof(float), 0);
    empty_vao = gl::make_vertex_array();
    glBindVertexArray(0);

    // Font sizes in proportion to the frame height (16 px regular at 720 rows), with a floor
    // that keeps them legible on small frames (11 px regular, 10 px small at 480 rows).
    const double u = o.height_px / 720.0;
    const auto px = [&](double at_720p, double floor_rows, double floor_max) {
      const double floor_px = std::clamp(o.height_px / floor_rows, 6.0, floor_max);
      return static_cast<int>(std::lround(std::max(at_720p * u, floor_px)));
    };
    const std::string bold = o.bold_font_path.empty() ? o.font_path : o.bold_font_path;
    atlas = text::build_atlas({{o.font_path, px(16, 44, 11)},
                               {bold, px(16, 44, 11)},
                               {o.font_path, px(13, 48, 10)},
                               {bold, px(19, 40, 12)}});
    frame = make_frame();
    atlas_tex = gl::make_texture();
    glBindTexture(GL_TEXTURE_2D, atlas_tex.get());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    atlas.coverage[0] = 255;  // texel (0, 0) is outside every glyph (text.cpp packs from 1, 1)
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
    if (!OSMesaMakeCurrent(ctx.get(), osmesa_rgba.data(), GL_UNSIGNED_BYTE, kOsmesaSidePx,
                           kOsmesaSidePx)) {
      throw RenderError("OSMesa: cannot make the context current");
    }
  }

  // ------------------------------------------------------------ overlay helpers

  std::vector<OverlayVertex> ov;
  void rect(double x, double y, double w, double h, Rgba c) {
    const float x0 = float(x), y0 = float(y), x1 = float(x + w), y1 = float(y + h);
    const OverlayVertex a{{x0, y0}, {0, 0}, {c.r, c.g, c.b, c.a}};
    const OverlayVertex b{{x1, y0}, {0, 0}, {c.r, c.g, c.b, c.a}};
    const OverlayVertex cc{{x1, y1}, {0, 0}, {c.r, c.g, c.b, c.a}};
    const OverlayVertex d{{x0, y1}, {0, 0}, {c.r, c.g, c.b, c.a}};
    ov.insert(ov.end(), {a, b, cc, a, cc, d});
  }
  /// Vertical gradient rectangle (top colour -> bottom colour).
  void vgrad(double x, double y, double w, double h, Rgba top, Rgba bottom) {
    const float x0 = float(x), y0 = float(y), x1 = float(x + w), y1 = float(y + h);
    const OverlayVertex a{{x0, y0}, {0, 0}, {top.r, top.g, top.b, top.a}};
    const OverlayVertex b{{x1, y0}, {0, 0}, {top.r, top.g, top.b, top.a}};
    const OverlayVertex cc{{x1, y1}, {0, 0}, {bottom.r, bottom.g, bottom.b, bottom.a}};
    const OverlayVertex d{{x0, y1}, {0, 0}, {bottom.r, bottom.g, bottom.b, bottom.a}};
    ov.insert(ov.end(), {a, b, cc, a, cc, d});
  }
  void disc2d(double cx, double cy, double r, Rgba c) {
    const int n = 20;
    for (int i = 0; i < n; ++i) {
      const double a0 = 2 * kPi * i / n, a1 = 2 * kPi * (i + 1) / n;
      ov.push_back({{float(cx), float(cy)}, {0, 0}, {c.r, c.g, c.b, c.a}});
      ov.push_back({{float(cx + r * std::cos(a0)), float(cy + r * std::sin(a0))},
                    {0, 0},
                    {c.r, c.g, c.b, c.a}});
      ov.push_back({{float(cx + r * std::cos(a1)), float(cy + r * std::sin(a1))},
                    {0, 0},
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
  /// Text with its top-left at (x, y) (align: 0 left, 0.5 centre, 1 right of x); its box goes
  /// to `texts` (not the shadow's).
  void text(double x, double y, const std::string& s, int font, Rgba c, double align = 0.0,
            bool shadow = false, bool record = true) {
    const text::Font& f = atlas.fonts[static_cast<std::size_t>(font)];
    if (shadow) text(x + 1, y + 1, s, font, {0, 0, 0, c.a * 0.8f}, align, false, false);
    double pen = std::round(x - align * text_width(s, font));
    if (record) {
      texts.push_back(
          {text_kind,
           s,
           {pen, std::round(y), pen + text_width(s, font), std::round(y) + f.line_height},
           f.size_px,
           text_marker});
    }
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
  void update_static(const Scene& sc, const GeometryView& view) {
    StaticWorld world = static_world(sc);
    if (static_world_drawn && *static_world_drawn == world && static_view_drawn == view) return;
    static_geometry = build_static_geometry(world, view);
    static_view_drawn = view;
    const StaticGeometry& g = static_geometry;
    auto upload = [](const gl::Buffer& vbo, const auto& v) {
      glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(v[0])), v.data(),
                   GL_STATIC_DRAW);
    };
    upload(ground_vbo, g.ground);
    upload(static_mesh_vbo, g.opaque);
    upload(static_line_vbo, g.planned);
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

  /// The objects (everything but ground and sky) with the depth test, into the bound
  /// framebuffer. Translucent parts blend with premultiplied alpha, so that over the
  /// transparent multisampled layer they composite onto the background as they would blend
  /// onto it directly.
  void draw_objects(const Scene& sc, const DynamicGeometry& dyn, const Eigen::Matrix4f& vpf,
                    const Camera& cam) {
    const double side = std::max(sc.area_side_m, 1.0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glEnable(GL_CLIP_DISTANCE0);
    // Opaque meshes: GN discs, the static world, then the rest of the GN markers and the UAV.
    // (The order decides depth-test ties: a GN's pole passes through its disc.)
    glUseProgram(mesh_prog.get());
    glUniformMatrix4fv(mesh_u.vp, 1, GL_FALSE, vpf.data());
    glUniform3f(mesh_u.eye, float(cam.eye.x()), float(cam.eye.y()), float(cam.eye.z()));
    const auto discs_n = static_cast<GLsizei>(dyn.gn_discs.size());
    const auto opaque_n = static_cast<GLsizei>(dyn.opaque.size());
    const auto translucent_n = static_cast<GLsizei>(dyn.translucent.size());
    const auto static_opaque_n = static_cast<GLsizei>(static_geometry.opaque.size());
    glBindVertexArray(mesh_vao.get());
    if (discs_n > 0) glDrawArrays(GL_TRIANGLES, 0, discs_n);
    // The opaque meshes are closed (boxes, capped cylinders, spheres) or flat on the ground
    // facing up, seen from above: their back faces are hidden, culling them halves the UAV's
    // rasterization. (Discs and the translucent rings are drawn from both sides.)
    glEnable(GL_CULL_FACE);
    if (static_opaque_n > 0) {
      glBindVertexArray(static_mesh_vao.get());
      glDrawArrays(GL_TRIANGLES, 0, static_opaque_n);
      glBindVertexArray(mesh_vao.get());
    }
    if (opaque_n > 0) glDrawArrays(GL_TRIANGLES, discs_n, opaque_n);
    glDisable(GL_CULL_FACE);
    glDisable(GL_CLIP_DISTANCE0);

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
    const LineWidths lw = line_widths(sc, frame);
    const auto flown_n = static_cast<GLsizei>(dyn.flown.size());
    const auto drop_n = static_cast<GLsizei>(dyn.drop.size());
    const auto link_n = static_cast<GLsizei>(dyn.link.size());
    draw_lines(line_vao, 0, flown_n, lw.flown_px, 0.0);
    draw_lines(static_line_vao, 0, static_cast<GLsizei>(static_geometry.planned.size()),
               lw.planned_px, side / 60.0);
    draw_lines(line_vao, flown_n, drop_n, lw.drop_px, std::max(sc.uav.position_m.z, 1.0) / 25.0);
    // The link GN -> UAV -> BS: solid, or dashed and thinner in outage.
    draw_lines(line_vao, flown_n + drop_n, link_n, lw.link_px, lw.link_dash_m);
    if (translucent_n > 0) {
      glEnable(GL_BLEND);
      glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
      glUseProgram(mesh_prog.get());
      glBindVertexArray(mesh_vao.get());
      glDrawArrays(GL_TRIANGLES, discs_n + opaque_n, translucent_n);
      glDepthMask(GL_TRUE);
      glDisable(GL_BLEND);
    }
    glDisable(GL_DEPTH_TEST);
  }

  /// Sky and ground: no depth test, single-sampled (the ground's lines are anti-aliased in
  /// its shader, and the far edge of the ground fades into the sky's horizon colour).
  void draw_background(const Camera& cam, const Eigen::Matrix4f& vpf) {
    const int w = frame.glw(), h = frame.glh();
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    if (!cam.ortho) {
      // The sky only in the rows above those that are all ground (the ground is drawn over
      // it, so the overlap is a few rows).
      const int rows = ground_rows(cam, h, static_geometry.ground_half_m);
      if (rows < h) {
        glEnable(GL_SCISSOR_TEST);
        glScissor(frame.glx(), frame.gly() + rows, w, h - rows);
        glUseProgram(sky_prog.get());
        glUniform1f(sky_u.horizon_v, float(cam.horizon_v));
        glBindVertexArray(empty_vao.get());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glDisable(GL_SCISSOR_TEST);
      }
    }
    glUseProgram(ground_prog.get());
    glUniformMatrix4fv(ground_u.vp, 1, GL_FALSE, vpf.data());
    glUniform3f(ground_u.eye, float(cam.eye.x()), float(cam.eye.y()), float(cam.eye.z()));
    glBindVertexArray(ground_vao.get());
    glDrawArrays(GL_TRIANGLES, 0, 6);
  }

  /// The tiles the objects reach: where the multisampled layer is resolved.
  TileCover object_cover(const Scene& sc, const DynamicGeometry& dyn, const Eigen::Matrix4f& vpf,
                         const Frame& fr) const {
    ClipMatrix m;
    std::copy(vpf.data(), vpf.data() + 16, m.begin());
    TileCover cover(opt.width_px, opt.height_px, kTilePx);
    cover.set_viewport(fr.glx(), fr.gly(), fr.glw(), fr.glh());
    cover.add_triangles(m, dyn.gn_discs, 0, dyn.gn_discs.size());
    cover.add_triangles(m, dyn.opaque, 0, dyn.opaque.size());
    cover.add_triangles(m, dyn.translucent, 0, dyn.translucent.size());
    cover.add_triangles(m, static_geometry.opaque, 0, static_geometry.opaque.size());
    // The line shader widens a segment by half its width on every side: in x or y a drawn
    // pixel is at most width / sqrt(2) from the segment.
    const LineWidths lw = line_widths(sc, fr);
    const auto reach = [](double width_px) { return width_px * 0.7072; };
    cover.add_segments(m, dyn.flown, 0, dyn.flown.size(), reach(lw.flown_px));
    cover.add_segments(m, dyn.drop, 0, dyn.drop.size(), reach(lw.drop_px));
    cover.add_segments(m, dyn.link, 0, dyn.link.size(), reach(lw.link_px));
    cover.add_segments(m, static_geometry.planned, 0, static_geometry.planned.size(),
                       reach(lw.planned_px));
    return cover;
  }

  const Image& render(const Scene& sc) {
    make_current();
    const int w = opt.width_px, h = opt.height_px;
    const Camera cam = make_camera(sc, opt, frame);
    const Eigen::Matrix4f vpf = cam.vp().cast<float>();

    // The static world's buffers, only when it changed; the dynamic geometry, every frame.
    const GeometryView view = geometry_view(sc, opt.camera, opt.top_extent);
    update_static(sc, view);
    const DynamicGeometry dyn = build_dynamic_geometry(sc, view);
    upload_parts(mesh_vbo, {&dyn.gn_discs, &dyn.opaque, &dyn.translucent});
    upload_parts(line_vbo, {&dyn.flown, &dyn.drop, &dyn.link});
    // 3D passes draw into the scene's viewport (beside the panel); the layer's rectangles
    // and the overlay use the whole frame.
    const auto scene_viewport = [&] {
      glViewport(frame.glx(), frame.gly(), frame.glw(), frame.glh());
    };
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);

    if (samples > 1) {
      // The objects into the multisampled layer, over transparent black. Only this layer
      // is multisampled: ground and sky (most of the frame) cost one fragment per pixel
      // instead of a depth test and a store per sample. And only the tiles the objects can
      // reach (found on the CPU) are cleared and resolved: no object fragment falls outside
      // them, so what the layer holds elsewhere is never read.
      TileCover cover = object_cover(sc, dyn, vpf, frame);
      if (opt.resolve_everywhere) cover.add_all();
      composite_xy.clear();
      for (const TileCover::Rect& r : cover.rects()) {
        const float x0 = float(2.0 * r.x0 / w - 1), x1 = float(2.0 * r.x1 / w - 1);
        const float y0 = float(2.0 * r.y0 / h - 1), y1 = float(2.0 * r.y1 / h - 1);
        composite_xy.insert(composite_xy.end(), {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1});
      }
      const auto rect_vertices = static_cast<GLsizei>(composite_xy.size() / 2);
      if (rect_vertices > 0) {
        glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo.get());
        glViewport(0, 0, w, h);
        glBindVertexArray(composite_vao.get());
        glBindBuffer(GL_ARRAY_BUFFER, composite_vbo.get());
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(composite_xy.size() * sizeof(float)),
                     composite_xy.data(), GL_STREAM_DRAW);
        // Clearing by drawing the rectangles costs in proportion to their area; glClear
        // (scissored or not) clears all of the layer's 32 bytes per pixel.
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_ALWAYS);
        glUseProgram(clear_prog.get());
        glDrawArrays(GL_TRIANGLES, 0, rect_vertices);
        scene_viewport();
        draw_objects(sc, dyn, vpf, cam);
        glFlush();  // llvmpipe rasterizes the layer while the background is set up
      }
      glBindFramebuffer(GL_FRAMEBUFFER, frame_fbo.get());
      scene_viewport();
      draw_background(cam, vpf);
      if (rect_vertices > 0) {
        glViewport(0, 0, w, h);
        glEnable(GL_BLEND);
        glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        glUseProgram(resolve_prog.get());
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, msaa_colour.get());
        glBindVertexArray(composite_vao.get());
        glDrawArrays(GL_TRIANGLES, 0, rect_vertices);
        glDisable(GL_BLEND);
      }
    } else {
      glBindFramebuffer(GL_FRAMEBUFFER, frame_fbo.get());
      scene_viewport();
      draw_background(cam, vpf);
      glClear(GL_DEPTH_BUFFER_BIT);
      draw_objects(sc, dyn, vpf, cam);
    }

    // ---- overlay: the panel's background opaque, the rest blended
    glViewport(0, 0, w, h);
    build_overlay(sc, cam);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(overlay_prog.get());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, atlas_tex.get());
    glBindVertexArray(overlay_vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, overlay_vbo.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(ov.size() * sizeof(OverlayVertex)),
                 ov.data(), GL_STREAM_DRAW);
    if (frame.hud_shown) {
      // The panel's background: a scissored clear is cheaper than a blended quad (measured).
      glEnable(GL_SCISSOR_TEST);
      glScissor(0, 0, static_cast<GLsizei>(frame.hud.width()), h);
      glClearColor(kHudBackground.r, kHudBackground.g, kHudBackground.b, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      glDisable(GL_SCISSOR_TEST);
    }
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(ov.size()));
    glDisable(GL_BLEND);
    // Read back as RGB (waits for the frame): Mesa converts while it copies.
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (pack_invert) glPixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, image.rgb.data());
    if (pack_invert) {
      glPixelStorei(GL_PACK_INVERT_MESA, GL_FALSE);
    } else {
      flip_rows(image);
    }
    if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
      throw RenderError("OpenGL error " + std::to_string(e) + " while drawing a frame");
    }
    return image;
  }

  // ------------------------------------------------------------ overlay: panel, labels, axes

  /// The frame's regions: the panel column fits its widest row at these fonts; the panel is
  /// left out (the scene gets the whole frame) when it would take more than 42 % of the width,
  /// does not fit the height or its small font would be under 8 px (below about 360 rows).
  Frame make_frame() const {
    Frame fr;
    fr.w = opt.width_px;
    fr.h = opt.height_px;
    fr.s = std::min(fr.h / 720.0, fr.w / 1280.0);
    fr.u = fr.h / 720.0;
    const double u = fr.u;
    fr.pad = std::max(6.0, std::round(12 * u));
    fr.gap = std::max(2.0, std::round(3 * u));
    double label_w = 0, value_w = 0;
    for (const char* l : kHudLabels) label_w = std::max(label_w, text_width(l, kRegular));
    for (const char* v : {"8888.8 s of 8888 s", "88888 of 88888", "GN888  (outage)",
                          "nobody (idle)", "888.88 Mbit/s", "8888.88 Mbit", "8888.8 kJ flown"}) {
      value_w = std::max(value_w, text_width(v, kBold));
    }
    value_w = std::max(value_w, text_width("8888.8 kJ  (+888.8 %)", kRegular));
    value_w = std::max(value_w, line_h(kRegular) * 0.9 + text_width("-88.8 dB", kBold));
    value_w = std::max(value_w, gauge_w(u) + 8 * u + text_width("100 %", kBold));
    const double col_gap = std::max(6.0, 10 * u);
    fr.value_x = fr.pad + label_w + col_gap;
    const double legend_w = std::max({text_width("link SNR (dB)", kBold),
                                      18 * u + text_width("ring: share of bits", kSmall),
                                      legend_bar_x_end(fr) + text_width("threshold", kSmall)});
    const double hud_w = std::ceil(2 * fr.pad + std::max(label_w + col_gap + value_w, legend_w));
    fr.hud_shown = hud_w <= 0.42 * fr.w && hud_min_height(fr) <= fr.h &&
                   atlas.fonts[kSmall].size_px >= 8;  // smaller would not be read
    if (fr.hud_shown) {
      fr.hud = {0, 0, hud_w, double(fr.h)};
      fr.scene = {hud_w, 0, double(fr.w), double(fr.h)};
    } else {
      fr.scene = {0, 0, double(fr.w), double(fr.h)};
    }
    return fr;
  }

  static constexpr const char* kHudLabels[] = {"time",   "slot",      "serving",  "SNR",
                                               "rate",   "delivered", "worst GN", "battery",
                                               "energy", "model"};
  static double gauge_w(double u) { return std::round(110 * u); }
  /// Right end of the colour bar's tick labels, from the panel's left edge.
  double legend_bar_x_end(const Frame& fr) const {
    return 10 * fr.u + 16 * fr.u + 8 * fr.u + text_width("-88", kSmall) + 8 * fr.u;
  }
  int small_row_h() const { return static_cast<int>(std::lround(line_h(kSmall) * 1.05)); }
  static constexpr int kLegendItems = 8;
  double legend_min_bar_h(double u) const { return std::max(40.0 * u, 2.5 * line_h(kSmall)); }
  /// Height of the panel's content with the colour bar at its shortest.
  double hud_min_height(const Frame& fr) const {
    const double u = fr.u;
    return fr.pad + 2 * line_h(kTitle) + 4 * u + 10 * line_h(kRegular) + 5 * u + fr.pad +
           line_h(kBold) + 0.6 * line_h(kSmall) + legend_min_bar_h(u) + 0.6 * line_h(kSmall) +
           kLegendItems * small_row_h() + fr.pad;
  }

  // Every string the overlay writes, with its box (FrameLayout), and the labelled markers.
  std::vector<FrameLayout::Text> texts;
  std::vector<PixelRect> markers;
  FrameLayout::TextKind text_kind = FrameLayout::TextKind::hud;
  int text_marker = -1;

  void build_overlay(const Scene& sc, const Camera& cam) {
    ov.clear();
    texts.clear();
    markers.clear();
    if (frame.hud_shown) {
      // The panel's background is cleared (render()); a thin line parts it from the scene.
      rect(frame.hud.x1 - std::max(1.0, frame.u), 0, std::max(1.0, frame.u), frame.h,
           {0.30f, 0.33f, 0.40f, 1});
    }
    std::vector<PixelRect> obstacles;
    text_kind = FrameLayout::TextKind::axis;
    if (cam.ortho) build_axes(sc, cam, obstacles);
    text_kind = FrameLayout::TextKind::label;
    build_labels(sc, cam, obstacles);
    text_kind = FrameLayout::TextKind::hud;
    if (frame.hud_shown) {
      const double y = build_panel(sc);
      build_legend(sc, y);
    }
  }

  /// The title in at most two lines of `width` px: broken between its " · " parts where
  /// they fit, else between words; what does not fit is cut with "...".
  std::vector<std::string> wrap_title(const std::string& title, double width) const {
    const std::string dot = " \u00b7 ";
    auto fits = [&](const std::string& t) { return text_width(t, kTitle) <= width; };
    auto split = [](const std::string& t, const std::string& sep) {
      std::vector<std::string> out;
      std::size_t at = 0;
      for (std::size_t k; (k = t.find(sep, at)) != std::string::npos; at = k + sep.size()) {
        out.push_back(t.substr(at, k - at));
      }
      out.push_back(t.substr(at));
      return out;
    };
    std::vector<std::string> lines;
    std::string line;
    auto add = [&](const std::string& piece, const std::string& sep) {
      std::string joined = line;
      if (!joined.empty()) joined += sep;
      joined += piece;
      if (line.empty() || fits(joined)) {
        line = joined;
      } else {
        lines.push_back(line);
        line = piece;
      }
    };
    for (const std::string& part : split(title, dot)) {
      std::string joined = line;
      if (!joined.empty()) joined += dot;
      joined += part;
      if (fits(joined) || (line.empty() && fits(part))) {
        line = joined;
        continue;
      }
      if (!line.empty() && fits(part)) {
        lines.push_back(line);
        line = part;
        continue;
      }
      // A part wider than a line: word by word.
      for (const std::string& w : split(part, " ")) add(w, line.empty() ? "" : " ");
    }
    if (!line.empty()) lines.push_back(line);
    if (lines.size() > 2) {
      for (std::size_t i = 2; i < lines.size(); ++i) lines[1] += " " + lines[i];
      lines.resize(2);
    }
    for (std::string& l : lines) {
      if (fits(l)) continue;
      while (!l.empty() && !fits(l + "...")) {
        // Drop whole UTF-8 characters: continuation bytes, then the lead byte.
        while (!l.empty() && (static_cast<unsigned char>(l.back()) & 0xC0) == 0x80) l.pop_back();
        if (!l.empty()) l.pop_back();
      }
      l += "...";
    }
    return lines;
  }

  /// The numbers: returns the y below the panel's part (where the legend starts).
  double build_panel(const Scene& sc) {
    const Overlay& o = sc.overlay;
    const double u = frame.u, x = frame.pad, cw = frame.hud.width() - 2 * frame.pad;
    const int lh = line_h(kRegular);
    const Rgba white{1, 1, 1, 1}, dim{0.72f, 0.76f, 0.82f, 1};
    double cy = frame.pad;
    const auto title = wrap_title(o.title.empty() ? "skyrelay" : o.title, cw);
    for (std::size_t i = 0; i < 2; ++i) {
      if (i < title.size()) text(x, cy, title[i], kTitle, white);
      cy += line_h(kTitle);  // two lines' room whatever the title, so nothing below moves
    }
    cy += 4 * u;
    const double col2 = frame.value_x;
    auto row = [&](const char* label, const std::string& value, Rgba vc, int font = kBold) {
      text(x, cy, label, kRegular, dim);
      text(col2, cy, value, font, vc);
      cy += lh;
    };
    row("time", fmt("%.1f s", o.time_s) + fmt(" of %.0f s", o.duration_s), white);
    row("slot", std::to_string(o.slot + 1) + " of " + std::to_string(o.slots), white);
    if (o.served_gn >= 0) {
      const bool out = o.snr_db < sc.snr_threshold_db;
      const Rgba sc_col = rgba(gn_state_colour(out ? GnState::outage : GnState::served));
      std::string serving = "GN" + std::to_string(o.served_gn);
      if (out) serving += "  (outage)";
      row("serving", serving, sc_col);
      const Rgba snr_c = rgba(snr_colour(o.snr_db, sc.snr_scale_min_db, sc.snr_scale_max_db));
      // A swatch of the link colour next to the number ties the panel to the 3D link.
      rect(col2, cy + lh * 0.2, lh * 0.6, lh * 0.6, snr_c);
      text(x, cy, "SNR", kRegular, dim);
      text(col2 + lh * 0.9, cy, fmt("%.1f dB", o.snr_db), kBold, white);
      cy += lh;
      row("rate", rate_text(o.rate_bps), white);
    } else {
      row("serving", "nobody (idle)", dim);
      row("SNR", "-", dim);
      row("rate", "-", dim);
    }
    row("delivered", bits_text(o.delivered_bits), white);
    row("worst GN", bits_text(o.min_delivered_bits), white);
    // Battery gauge: colour by charge left.
    const double frac = std::clamp(o.battery_fraction, 0.0, 1.0);
    const Rgba bc = frac > 0.5   ? Rgba{0.25f, 0.80f, 0.35f, 1}
                    : frac > 0.2 ? Rgba{0.98f, 0.75f, 0.15f, 1}
                                 : Rgba{0.92f, 0.22f, 0.18f, 1};
    text(x, cy, "battery", kRegular, dim);
    const double bw = gauge_w(u), bh = lh * 0.7, by = cy + lh * 0.15, b = std::max(1.0, 1.5 * u);
    rect(col2, by, bw, bh, {0.85f, 0.87f, 0.9f, 1});
    rect(col2 + b, by + b, bw - 2 * b, bh - 2 * b, {0.10f, 0.11f, 0.14f, 1});
    rect(col2 + b, by + b, (bw - 2 * b) * frac, bh - 2 * b, bc);
    rect(col2 + bw, by + bh * 0.25, 3 * u, bh * 0.5, {0.85f, 0.87f, 0.9f, 1});
    text(col2 + bw + 8 * u, cy, fmt("%.0f %%", 100 * frac), kBold, bc);
    cy += lh;
    row("energy", fmt("%.1f kJ flown", o.energy_flown_j / 1e3), white);
    const double diff =
        o.energy_model_j > 0 ? 100 * (o.energy_flown_j / o.energy_model_j - 1) : 0.0;
    row("model", fmt("%.1f kJ", o.energy_model_j / 1e3) + fmt("  (%+.1f %%)", diff), dim, kRegular);
    // Timeline.
    const double th = std::max(2.0, 5 * u);
    rect(x, cy, cw, th, {0.2f, 0.22f, 0.28f, 1});
    const double tf = o.duration_s > 0 ? std::clamp(o.time_s / o.duration_s, 0.0, 1.0) : 0.0;
    rect(x, cy, cw * tf, th, {0.55f, 0.65f, 1.0f, 1});
    return cy + th + frame.pad;
  }

  /// The SNR colour scale and the markers' key, from `y0` down; the bar takes the height
  /// left (up to 150 px at 720p).
  void build_legend(const Scene& sc, double y0) {
    const double u = frame.u, x = frame.pad;
    const int lh = line_h(kSmall), row_h = small_row_h();
    const Rgba white{1, 1, 1, 1};
    double cy = y0;
    text(x, cy, "link SNR (dB)", kBold, white);
    cy += line_h(kBold) + 0.6 * lh;
    const double below = 0.6 * lh + kLegendItems * row_h + frame.pad;
    const double bar_h = std::clamp(frame.h - cy - below, legend_min_bar_h(u),
                                    std::max(legend_min_bar_h(u), 150 * u));
    // Colour bar: high at the top.
    const double bx = x + 10 * u, bwid = 16 * u;  // room at the left for the value marker
    const double lo = sc.snr_scale_min_db, hi = sc.snr_scale_max_db;
    const int steps = 24;
    for (int i = 0; i < steps; ++i) {
      const double v0 = hi - (hi - lo) * i / steps, v1 = hi - (hi - lo) * (i + 1) / steps;
      vgrad(bx, cy + bar_h * i / steps, bwid, bar_h / steps + 0.5, rgba(snr_colour(v0, lo, hi)),
            rgba(snr_colour(v1, lo, hi)));
    }
    // Ticks no closer than a line of text, so their numbers never overlap.
    const double span = std::max(hi - lo, 1e-9);
    double tick = 100;
    for (double t : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) {
      if (bar_h * t / span >= 1.15 * lh) {
        tick = t;
        break;
      }
    }
    const double tx = bx + bwid + 8 * u;
    double tick_w = 0;
    for (double v = std::ceil(lo / tick) * tick; v <= hi + 1e-9; v += tick) {
      const double ty = cy + bar_h * (hi - v) / span;
      rect(bx + bwid, ty - 0.5 * u, 5 * u, 1.0 * u + 0.5, white);
      const std::string label = fmt("%.0f", v);
      text(tx, ty - lh * 0.5, label, kSmall, white);
      tick_w = std::max(tick_w, text_width(label, kSmall));
    }
    if (sc.snr_threshold_db >= lo && sc.snr_threshold_db <= hi) {
      const double ty = cy + bar_h * (hi - sc.snr_threshold_db) / span;
      rect(bx - 3 * u, ty - 1 * u, bwid + 6 * u, 2 * u, {0, 0, 0, 1});
      text(tx + tick_w + 8 * u, std::clamp(ty - lh * 0.5, cy - 0.5 * lh, cy + bar_h - 0.5 * lh),
           "threshold", kSmall, {1.0f, 0.6f, 0.6f, 1});
    }
    if (sc.link.active) {
      // Where the current link sits on the scale.
      const double v = std::clamp(sc.link.snr_db, lo, hi);
      disc2d(bx - 6 * u, cy + bar_h * (hi - v) / span, 4 * u, white);
    }
    cy += bar_h + 0.6 * lh;
    // GN states, the bits ring, path styles.
    auto item_dot = [&](Rgba c, const char* label) {
      disc2d(x + 6 * u, cy + lh * 0.5, 5.5 * u, c);
      text(x + 18 * u, cy, label, kSmall, white);
      cy += row_h;
    };
    item_dot(rgba(gn_state_colour(GnState::served)), "GN served now");
    item_dot(rgba(gn_state_colour(GnState::outage)), "GN in outage");
    item_dot(rgba(gn_state_colour(GnState::waiting)), "GN waiting");
    item_dot({1.0f, 0.78f, 0.10f, 1}, "ring: share of bits");
    auto item_line = [&](Rgba c, bool dashed, const char* label) {
      const double ly = cy + lh * 0.5 - 1.5 * u;
      if (dashed) {
        for (int i = 0; i < 3; ++i) rect(x + i * 5 * u, ly, 3 * u, 2.5 * u, c);
      } else {
        rect(x, ly, 13 * u, 3 * u, c);
      }
      text(x + 18 * u, cy, label, kSmall, white);
      cy += row_h;
    };
    item_line({1, 1, 1, 1}, true, "planned path");
    item_line({0.45f, 0.35f, 1.0f, 1}, false, "flown path");
    item_line(rgba(snr_colour(hi, lo, hi)), false, "link GN-UAV-BS");
    item_dot({0.45f, 0.30f, 0.70f, 1}, "base station");
  }

  /// Top view: metres along the view's lower and left edges, and the grid step. Their boxes
  /// join `obstacles`, so labels keep off them.
  void build_axes(const Scene& sc, const Camera& cam, std::vector<PixelRect>& obstacles) {
    const double side = std::max(sc.area_side_m, 1.0), u = frame.u;
    const PixelRect& v = frame.scene;
    const Rgba ink{0.1f, 0.12f, 0.1f, 1};
    const int lh = line_h(kSmall);
    const double grid = grid_step_m(side);
    // Ticks at grid lines, every k-th so that the widest number fits twice between them.
    const double px = cam.px_per_m;
    const double room = 2.0 * text_width("-8888", kSmall);
    double step = grid;
    for (double k : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0}) {
      step = grid * k;
      if (step * px >= room) break;
    }
    auto world_x = [&](double x_px) { return (x_px - 0.5 * (v.x0 + v.x1)) / px + cam_cx(cam); };
    auto world_y = [&](double y_px) { return (0.5 * (v.y0 + v.y1) - y_px) / px + cam_cy(cam); };
    const double m = 4 * u;
    std::vector<PixelRect> bottom;
    for (double t = std::ceil(world_x(v.x0) / step) * step; t <= world_x(v.x1); t += step) {
      const auto p = project_with(cam, {t, 0, 0}, frame);
      if (!p) continue;
      const std::string s = fmt("%.0f", std::abs(t) < 1e-9 ? 0.0 : t);
      const double tw = text_width(s, kSmall);
      const PixelRect b{p->x - tw / 2, v.y1 - m - lh, p->x + tw / 2, v.y1 - m};
      if (!v.contains(b)) continue;
      text(b.x0, b.y0, s, kSmall, ink);
      bottom.push_back(b);
    }
    for (double t = std::ceil(world_y(v.y1) / step) * step; t <= world_y(v.y0); t += step) {
      const auto p = project_with(cam, {0, t, 0}, frame);
      if (!p) continue;
      const std::string s = fmt("%.0f", std::abs(t) < 1e-9 ? 0.0 : t);
      const PixelRect b{v.x0 + m, p->y - lh / 2.0, v.x0 + m + text_width(s, kSmall),
                        p->y + lh / 2.0};
      bool clear = v.contains(b);
      for (const PixelRect& o : bottom) clear = clear && !b.intersects(o);
      if (!clear) continue;
      text(b.x0, b.y0, s, kSmall, ink);
      obstacles.push_back(b);
    }
    obstacles.insert(obstacles.end(), bottom.begin(), bottom.end());
    const std::string note = "x, y in m; grid " + fmt("%.0f", grid) + " m";
    const double nw = text_width(note, kSmall);
    const PixelRect nb{v.x1 - m - nw, v.y0 + m, v.x1 - m, v.y0 + m + lh};
    text(nb.x0, nb.y0, note, kSmall, ink);
    obstacles.push_back(nb);
  }
  static double cam_cx(const Camera& cam) {
    return -cam.proj(0, 3) / cam.proj(0, 0);  // the orthographic view's centre, world x
  }
  static double cam_cy(const Camera& cam) { return -cam.proj(1, 3) / cam.proj(1, 1); }

  /// Screen box of a sphere of radius r_m at p: its projected centre +- the projected radius
  /// (at least min_px).
  std::optional<PixelRect> sphere_box(const Camera& cam, const Vector3d& p, double r_m,
                                      double min_px) const {
    const auto c = project_with(cam, p, frame);
    if (!c) return std::nullopt;
    const Vector3d right = cam.view.block<1, 3>(0, 0).transpose();
    const auto e = project_with(cam, p + right * r_m, frame);
    const double r = std::max(min_px, e ? std::hypot(e->x - c->x, e->y - c->y) : min_px);
    return PixelRect{c->x - r, c->y - r, c->x + r, c->y + r};
  }

  /// Screen box of a horizontal ring of radius r_m around p (8 points on it; those behind the
  /// camera are left out).
  std::optional<PixelRect> ring_box(const Camera& cam, const Vector3d& p, double r_m) const {
    std::optional<PixelRect> b;
    for (int i = 0; i < 8; ++i) {
      const double a = kPi / 4 * i;
      const auto q = project_with(cam, p + r_m * Vector3d(std::cos(a), std::sin(a), 0), frame);
      if (!q) continue;
      if (!b) b = PixelRect{q->x, q->y, q->x, q->y};
      b = PixelRect{std::min(b->x0, q->x), std::min(b->y0, q->y), std::max(b->x1, q->x),
                    std::max(b->y1, q->y)};
    }
    return b;
  }
  static PixelRect join(const PixelRect& a, const std::optional<PixelRect>& b) {
    if (!b) return a;
    return {std::min(a.x0, b->x0), std::min(a.y0, b->y0), std::max(a.x1, b->x1),
            std::max(a.y1, b->y1)};
  }

  /// GN, BS and UAV names beside their markers, placed so that none overlaps another label,
  /// another marker or an axis number (place_labels); a label moved away gets a leader line.
  void build_labels(const Scene& sc, const Camera& cam, const std::vector<PixelRect>& obstacles) {
    const GeometryView gv = geometry_view(sc, opt.camera, opt.top_extent);
    const double mark = std::max(gv.marker_span_m, 1.0);
    const double gn_r = mark * 0.011, pole_h = mark * 0.022;
    const Vector3d uav = v3(sc.uav.position_m);
    const double uav_r = std::max(sc.uav.frame_diagonal_m, 0.1) * cam.uav_scale * 0.55;
    const PixelRect& view = frame.scene;
    auto on_screen = [&](const PixelRect& r) {
      const double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
      return cx >= view.x0 && cx <= view.x1 && cy >= view.y0 && cy <= view.y1;
    };
    struct Label {
      std::string name, detail;  // detail: a second, smaller line (top view: bits)
      Rgba colour;
    };
    std::vector<Label> what;
    std::vector<LabelRequest> req;
    const int lh_name = line_h(kBold), lh_detail = line_h(kSmall);
    // anchor: where the label points (a GN's pole top in perspective); marker: all of what it
    // names on screen (with the ring on the ground), kept clear of other labels.
    auto request = [&](const PixelRect& anchor, const PixelRect& marker, Label l, int priority) {
      if (!on_screen(anchor)) return;
      const double w = std::max(text_width(l.name, kBold),
                                l.detail.empty() ? 0.0 : text_width(l.detail, kSmall));
      const double h = lh_name + (l.detail.empty() ? 0.0 : lh_detail * 0.9);
      req.push_back({marker, w, h, priority, !cam.ortho});
      markers.push_back(marker);
      what.push_back(std::move(l));
    };
    const Rgba white{1, 1, 1, 1};
    if (opt.camera != CameraKind::chase) {
      if (const auto b = sphere_box(cam, uav, uav_r, 4.0)) {
        request(*b, *b, {"UAV", "", {1.0f, 0.85f, 0.3f, 1}}, 0);
      }
    }
    for (std::size_t k = 0; k < sc.gns.size(); ++k) {
      const GroundNode& g = sc.gns[k];
      const Rgba c = g.state == GnState::waiting ? white : rgba(gn_state_colour(g.state));
      const int priority = g.state == GnState::waiting ? 3 : 1;
      Label l{"GN" + std::to_string(k), "", c};
      const Vector3d ground(g.position_m.x, g.position_m.y, 0);
      const double ring_r = gn_r * (g.state == GnState::waiting ? 1.75 : 2.6);  // halo
      if (cam.ortho) {
        l.detail = bits_text(g.delivered_bits);
        if (const auto b = sphere_box(cam, ground, ring_r, 3.0)) request(*b, *b, l, priority);
      } else if (const auto b =
                     sphere_box(cam, ground + Vector3d(0, 0, pole_h), gn_r * 0.45, 3.0)) {
        request(*b, join(*b, ring_box(cam, ground, ring_r)), l, priority);
      }
    }
    {
      const Vector3d bs = v3(sc.bs_position_m);
      const Label l{"BS", "", {0.85f, 0.75f, 1.0f, 1}};
      const Vector3d foot(bs.x(), bs.y(), 0);
      if (cam.ortho) {
        if (const auto b = sphere_box(cam, foot, mark * 0.016, 3.0)) request(*b, *b, l, 2);
      } else if (const auto b = sphere_box(cam, bs, std::max(bs.z(), 1.0) * 0.05, 3.0)) {
        request(*b, join(*b, ring_box(cam, foot, mark * 0.016)), l, 2);
      }
    }
    std::vector<PixelRect> blocked = obstacles;
    if (opt.camera == CameraKind::chase) {
      // The UAV fills the lower middle of the chase view: names keep off it.
      if (const auto b = sphere_box(cam, uav, uav_r * 1.4, 4.0)) blocked.push_back(*b);
    }
    const PixelRect bounds{view.x0 + 2, view.y0 + 2, view.x1 - 2, view.y1 - 2};
    const auto placed = place_labels(req, blocked, bounds, frame.gap);
    for (std::size_t i = 0; i < placed.size(); ++i) {
      if (!placed[i].placed) continue;
      const PixelRect& b = placed[i].box;
      if (placed[i].leader) leader(req[i].marker, b, what[i].colour);
      text_marker = static_cast<int>(i);
      text(b.x0, b.y0, what[i].name, kBold, what[i].colour, 0.0, true);
      if (!what[i].detail.empty()) {
        text(b.x0, b.y0 + lh_name * 0.9, what[i].detail, kSmall, white, 0.0, true);
      }
      text_marker = -1;
    }
  }

  /// A thin line from the edge of `marker` to the nearest point of `label`.
  void leader(const PixelRect& marker, const PixelRect& label, Rgba c) {
    const double mx = 0.5 * (marker.x0 + marker.x1), my = 0.5 * (marker.y0 + marker.y1);
    const double lx = std::clamp(mx, label.x0, label.x1), ly = std::clamp(my, label.y0, label.y1);
    const double dx = lx - mx, dy = ly - my, len = std::hypot(dx, dy);
    if (len < 1e-6) return;
    const double r = 0.5 * std::min(marker.width(), marker.height());
    const double sx = mx + dx / len * r, sy = my + dy / len * r;
    const double w = std::max(1.0, 1.2 * frame.u);
    line2d(sx + 1, sy + 1, lx + 1, ly + 1, w, {0, 0, 0, 0.6f});
    line2d(sx, sy, lx, ly, w, {c.r, c.g, c.b, 0.9f});
  }
  void line2d(double x0, double y0, double x1, double y1, double width, Rgba c) {
    const double dx = x1 - x0, dy = y1 - y0, len = std::max(std::hypot(dx, dy), 1e-9);
    const double nx = -dy / len * width / 2, ny = dx / len * width / 2;
    const OverlayVertex a{{float(x0 + nx), float(y0 + ny)}, {0, 0}, {c.r, c.g, c.b, c.a}};
    const OverlayVertex b{{float(x1 + nx), float(y1 + ny)}, {0, 0}, {c.r, c.g, c.b, c.a}};
    const OverlayVertex cc{{float(x1 - nx), float(y1 - ny)}, {0, 0}, {c.r, c.g, c.b, c.a}};
    const OverlayVertex d{{float(x0 - nx), float(y0 - ny)}, {0, 0}, {c.r, c.g, c.b, c.a}};
    ov.insert(ov.end(), {a, b, cc, a, cc, d});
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
  const Camera cam = make_camera(scene, impl_->opt, impl_->frame);
  return project_with(cam, v3(world_m), impl_->frame);
}
FrameLayout Renderer::layout(const Scene& scene) {
  const Camera cam = make_camera(scene, impl_->opt, impl_->frame);
  impl_->build_overlay(scene, cam);
  FrameLayout out;
  out.scene = impl_->frame.scene;
  out.hud = impl_->frame.hud;
  out.texts = impl_->texts;
  out.markers = impl_->markers;
  return out;
}

}  // namespace skyrelay::render
