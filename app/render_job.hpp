#pragma once
// Rendering a run log to frames, a video or a still: what `skyrelay render` and
// `skyrelay run` (scenario `render.enabled: true`) both call. Layout of OUT_DIR:
//   frames/frame_000000.png ...  one PNG per video frame (old frame_*.png are removed first)
//   flight.mp4                   H.264, when video == "mp4" and ffmpeg is on PATH
//   still_<camera>_<T>s.png      with still_s set (T printed with one decimal), nothing else

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

namespace skyrelay::app {

struct RenderJob {
  std::filesystem::path log;  ///< run.h5
  std::filesystem::path out_dir;
  std::string camera = "chase";  ///< chase | top | orbit
  int width_px = 1280, height_px = 720;
  double fps = 30.0;                   ///< video frames per second
  double speed = 10.0;                 ///< flight seconds per video second
  std::optional<double> from_s, to_s;  ///< flight time window (default: the whole flight)
  std::string video = "mp4";           ///< mp4 | none
  std::optional<double> still_s;       ///< one PNG at this flight time instead of frames + video
  int msaa_samples = 4;                ///< 4 (anti-aliased) or 1 (faster)
  bool quiet = false;                  ///< no progress on `log`
};

/// False when skyrelay was built without OSMesa/FreeType/libpng.
bool render_available();

/// Renders; progress and notes go to `log`. Returns the exit code: 0 done, 2 bad input
/// (message on `log`). Throws on failure (RenderError, H5Error).
int run_render_job(const RenderJob& job, std::ostream& log);

}  // namespace skyrelay::app
