#pragma once
// Rendering a run log to a video, frames or a still: what `skyrelay render` and
// `skyrelay run` (scenario `render.enabled: true`) both call. Layout of OUT_DIR:
//   flight.mp4                   H.264, when video == "mp4" and ffmpeg is on PATH (frames are
//                                piped to it raw: no PNG is encoded unless frames are kept)
//   frames/frame_000000.png ...  one PNG per video frame, with keep_frames or without a video
//                                (old frame_*.png in frames/ are removed)
//   still_<camera>_<T>s.png      with still_s set (T printed with one decimal), nothing else
// Every output is written under a temporary name in a fresh private folder inside OUT_DIR
// and renamed into place when complete: a planted symlink is replaced, never followed.

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

#include "skyrelay/render/geometry.hpp"
#include "skyrelay/render/output.hpp"

namespace skyrelay::app {

struct RenderJob {
  std::filesystem::path log;  ///< run.h5
  std::filesystem::path out_dir;
  render::CameraKind camera = render::CameraKind::chase;
  int width_px = 1280, height_px = 720;
  double fps = 30.0;                   ///< video frames per second
  double speed = 10.0;                 ///< flight seconds per video second
  std::optional<double> from_s, to_s;  ///< flight time window (default: the whole flight)
  render::VideoFormat video = render::VideoFormat::mp4;
  std::optional<double> still_s;  ///< one PNG at this flight time instead of frames + video
  int msaa_samples = 4;           ///< 4 (anti-aliased) or 1 (faster)
  bool quiet = false;             ///< no progress on `log`
  bool keep_frames = false;       ///< also keep the PNG frames beside the video
  render::TopExtent extent = render::TopExtent::flight;  ///< what the top camera shows
};

/// False when skyrelay was built without OSMesa/FreeType/libpng.
bool render_available();

/// Renders; progress, notes and a summary naming every path written go to `log`. Returns the
/// exit code: 0 done, 2 bad input (message on `log`, nothing written). Throws on failure
/// (RenderError, H5Error, filesystem_error); then no partial output is left behind (the
/// output folder itself may have been created).
int run_render_job(const RenderJob& job, std::ostream& log);

}  // namespace skyrelay::app
