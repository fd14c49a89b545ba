#pragma once
// The offscreen renderer (OSMesa, llvmpipe): Scene in, RGB image out. No GL or OSMesa type
// appears here; every handle lives behind the pimpl, RAII-owned. Built only when OSMesa and
// FreeType are found (target skyrelay::render_gl); see docs/RENDER.md for what is drawn.

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "skyrelay/render/geometry.hpp"
#include "skyrelay/render/labels.hpp"
#include "skyrelay/render/scene.hpp"

namespace skyrelay::render {

/// Context creation, shader, font or file failures. what() says what and where.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "chase" | "top" | "orbit" (kCameraNames).
const char* camera_name(CameraKind kind);

struct RenderOptions {
  int width_px = 1280;
  int height_px = 720;
  CameraKind camera = CameraKind::chase;
  TopExtent top_extent = TopExtent::flight;  ///< what the top camera shows
  int msaa_samples = 4;                      ///< 1 = no anti-aliasing (faster)
  /// Clear and resolve the multisampled layer of objects over the whole view instead of only
  /// the tiles the objects reach (TileCover): slower, the same frames (tests compare them).
  bool resolve_everywhere = false;
  double orbit_period_s = 120.0;  ///< orbit camera: one turn per this much overlay.time_s
  std::string font_path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  std::string bold_font_path = "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf";
};

/// 8-bit RGB, rows top to bottom, no padding: pixel (x, y) at data[3 * (y * width + x)].
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

/// Pixel position of a world point in a frame: x right, y down, in pixels from the
/// top-left corner (may lie outside the image). nullopt if behind the camera.
struct Pixel {
  double x = 0.0, y = 0.0;
};

/// Where a frame's parts are, in image pixels (x right, y down), and every string the overlay
/// writes with its box: what tests check (nothing overlaps) and what a caller may want to
/// know (the 3D view's viewport).
struct FrameLayout {
  PixelRect scene;  ///< the 3D view
  PixelRect hud;    ///< the overlay panel beside it (zero size: frame too small, no panel)
  enum class TextKind { hud, label, axis };
  struct Text {
    TextKind kind = TextKind::hud;
    std::string text;
    PixelRect box;  ///< advance width x line height
    int font_px = 0;
    int marker = -1;  ///< a label's marker (index into markers); its lines share it
  };
  std::vector<Text> texts;
  std::vector<PixelRect> markers;  ///< the labelled markers (GN, BS, UAV) on screen
};

class Renderer {
 public:
  /// Creates the OSMesa context, shaders and font atlas. Throws RenderError.
  explicit Renderer(const RenderOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderOptions& options() const;

  /// Draws one frame. The returned image stays valid until the next call.
  const Image& render(const Scene& scene);

  /// Where `world_m` lands in the frame render(scene) draws (same camera).
  std::optional<Pixel> project(const Scene& scene, const Vec3& world_m) const;

  /// The layout render(scene) draws: viewport, panel, texts and markers. No GL work.
  FrameLayout layout(const Scene& scene);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes an 8-bit RGB PNG (libpng's fast settings; no timestamps, so equal images give equal
/// files). Throws RenderError.
void write_png(const std::string& path, const Image& image);

/// Reads a PNG as 8-bit RGB (tests, tools); an alpha channel is dropped. Throws RenderError.
Image read_png(const std::string& path);

/// True if the file at `path` is a whole MP4 (ISO base media): top-level boxes (32-bit size,
/// or 64-bit largesize) that tile the file exactly, among them ftyp, moov and an mdat that
/// holds data. A file cut
/// short (a full disk: ffmpeg may still exit 0 after "Error writing trailer") is not.
bool mp4_complete(const std::string& path);

/// Encodes frames to H.264 MP4 with the `ffmpeg` program: raw RGB frames are piped to its
/// stdin. finish() waits for it and checks its exit status and that the file is complete.
class VideoEncoder {
 public:
  /// Full path of `ffmpeg` found on PATH, or empty.
  static std::string find_ffmpeg();

  /// Starts ffmpeg writing `path`. Throws RenderError if it cannot start.
  VideoEncoder(const std::string& ffmpeg, const std::string& path, int width_px, int height_px,
               double fps);
  /// Kills and reaps ffmpeg if finish() was not called.
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  /// Sends one frame (same size as constructed). Throws RenderError if ffmpeg died: the write
  /// fails with EPIPE (SIGPIPE is blocked in the calling thread meanwhile, so this needs no
  /// process-wide signal setting and changes none).
  void add(const Image& frame);
  /// Closes the pipe and waits; throws RenderError if ffmpeg failed, no frame was added or
  /// the file is not a complete MP4 (mp4_complete).
  void finish();
  long frames() const { return frames_; }

 private:
  /// Closes the pipe, waits for ffmpeg; throws RenderError if it failed.
  void reap();

  int pid_ = -1;
  int fd_ = -1;
  int width_px_, height_px_;
  long frames_ = 0;
  std::string path_;
};

}  // namespace skyrelay::render
