// skyrelay render RUN.h5 --out DIR: video, frames or a still of a logged flight.

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "render_job.hpp"
#include "skyrelay/cosim/replay.hpp"
#include "skyrelay/render/geometry.hpp"
#include "skyrelay/render/output.hpp"

namespace skyrelay::app {

Command add_render_command(CLI::App& app) {
  struct Opts {
    RenderJob job;
    std::string size = "1280x720";
    std::string camera{render::name_of(render::kCameraNames, render::CameraKind::chase)};
    std::string extent{render::name_of(render::kTopExtentNames, render::TopExtent::flight)};
    std::string video{render::name_of(render::kVideoFormatNames, render::VideoFormat::mp4)};
    double from_s = 0, to_s = 0, still_s = 0;
  };
  auto o = std::make_shared<Opts>();
  // The choices from render's name tables.
  const auto names = [](const auto& table) {
    std::vector<std::string> out;
    for (const auto& entry : table) out.emplace_back(entry.first);
    return out;
  };
  CLI::App* sub = app.add_subcommand(
      "render",
      "Render a run log offscreen: DIR/flight.mp4 (--frames keeps DIR/frames/frame_NNNNNN.png "
      "too), or one still (DIR/still_<camera>_<T>s.png); see docs/RENDER.md");
  sub->add_option("RUN_H5", o->job.log, "Run log written by skyrelay run")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out", o->job.out_dir, "Output folder")->required()->check(non_empty_folder());
  sub->add_option("--camera", o->camera, "chase (behind the UAV), top (map) or orbit")
      ->check(CLI::IsMember(names(render::kCameraNames)))
      ->capture_default_str();
  sub->add_option("--extent", o->extent,
                  "What the top camera shows: flight (its path, the GNs it serves and the BS) "
                  "or full (the whole area)")
      ->check(CLI::IsMember(names(render::kTopExtentNames)))
      ->capture_default_str();
  sub->add_option("--size", o->size, "Frame size WxH in pixels")->capture_default_str();
  sub->add_option("--fps", o->job.fps, "Video frames per second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI::Option* from = sub->add_option("--from", o->from_s, "Start of the window, s of flight time");
  CLI::Option* to = sub->add_option("--to", o->to_s, "End of the window, s of flight time");
  sub->add_option("--speed", o->job.speed, "Flight seconds per video second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--video", o->video, "mp4 (H.264 via the ffmpeg program) or none")
      ->check(CLI::IsMember(names(render::kVideoFormatNames)))
      ->capture_default_str();
  CLI::Option* still = sub->add_option("--still", o->still_s,
                                       "Write one PNG at this flight time (s) instead of a video");
  sub->add_option("--msaa", o->job.msaa_samples, "Anti-aliasing samples: 4, or 1 for speed")
      ->check(CLI::IsMember({1, 4}))
      ->capture_default_str();
  sub->add_flag("--frames", o->job.keep_frames,
                "Keep the PNG frames (DIR/frames) beside the video (without a video they are "
                "always written)");
  sub->add_flag("-q,--quiet", o->job.quiet, "Print nothing on success");
  return {sub,
          [o, from, to, still] {
            if (!render_available()) return run_render_job(o->job, std::cerr);
            int w = 0, h = 0;
            char tail = 0;
            if (std::sscanf(o->size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 ||
                w > 8192 || h > 8192) {
              std::cerr << "skyrelay: error: --size: expected WxH with 16..8192 px per side, got "
                        << o->size << "\n";
              return 2;
            }
            RenderJob job = o->job;
            // Checked above by IsMember against the same tables.
            job.camera = *render::value_of(render::kCameraNames, o->camera);
            job.extent = *render::value_of(render::kTopExtentNames, o->extent);
            job.video = *render::value_of(render::kVideoFormatNames, o->video);
            job.width_px = w;
            job.height_px = h;
            if (*from) job.from_s = o->from_s;
            if (*to) job.to_s = o->to_s;
            if (*still) job.still_s = o->still_s;
            // A log from the user may be hostile; `run` renders only its own.
            refuse_log_that_faults_the_reader(job.log.string(),
                                              [&] { const cosim::Replay probe(job.log); });
            return run_render_job(job, std::cerr);
          },
          true};
}

}  // namespace skyrelay::app
