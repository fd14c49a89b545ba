#include "render_job.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "skyrelay/common/stale.hpp"
#include "skyrelay/cosim/h5.hpp"

#ifdef SKYRELAY_HAVE_RENDER
#include "skyrelay/cosim/replay.hpp"
#include "skyrelay/render/renderer.hpp"
#endif

namespace skyrelay::app {

#ifndef SKYRELAY_HAVE_RENDER

bool render_available() {
  return false;
}

int run_render_job(const RenderJob&, std::ostream& log) {
  log << "skyrelay: rendering is unavailable: this skyrelay was built without OSMesa, FreeType "
         "or libpng (install libosmesa6-dev libfreetype-dev libpng-dev and reconfigure)\n";
  return 1;
}

#else

namespace {

/// PNG writing and video encoding on a second thread, so they overlap the next frame's
/// rendering. One frame in flight keeps memory flat.
class FrameSink {
 public:
  FrameSink(std::filesystem::path frames_dir, render::VideoEncoder* video)
      : dir_(std::move(frames_dir)), video_(video), worker_([this] { loop(); }) {}
  ~FrameSink() { close(); }

  void push(long index, const render::Image& image) {
    std::unique_lock lock(m_);
    cv_.wait(lock, [&] { return queue_.size() < 2 || failed_; });
    rethrow_locked();
    queue_.push_back({index, image});
    cv_.notify_all();
  }
  /// Drains and joins; rethrows the worker's error.
  void close() {
    {
      std::lock_guard lock(m_);
      done_ = true;
      cv_.notify_all();
    }
    if (worker_.joinable()) worker_.join();
    std::lock_guard lock(m_);
    rethrow_locked();
  }

 private:
  struct Item {
    long index;
    render::Image image;
  };
  void rethrow_locked() {
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }
  void loop() {
    for (;;) {
      Item item;
      {
        std::unique_lock lock(m_);
        cv_.wait(lock, [&] { return !queue_.empty() || done_; });
        if (queue_.empty()) return;
        item = std::move(queue_.front());
        queue_.pop_front();
        cv_.notify_all();
      }
      try {
        if (!dir_.empty()) {
          char name[32];
          std::snprintf(name, sizeof name, "frame_%06ld.png", item.index);
          render::write_png((dir_ / name).string(), item.image);
        }
        if (video_ != nullptr) video_->add(item.image);
      } catch (...) {
        std::lock_guard lock(m_);
        error_ = std::current_exception();
        failed_ = true;
        queue_.clear();
        cv_.notify_all();
        return;
      }
    }
  }

  std::filesystem::path dir_;
  render::VideoEncoder* video_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Item> queue_;
  bool done_ = false, failed_ = false;
  std::exception_ptr error_;
  std::thread worker_;  // last: starts after everything it uses exists
};

std::string still_name(render::CameraKind camera, double t_s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "still_%s_%.1fs.png",
                render::name_of(render::kCameraNames, camera).data(), t_s);
  return buf;
}

namespace fs = std::filesystem;

// Bounds of the work one render may ask for, those of the scenario's render section (fps in
// (0, 1000], speed in (0, 1e5]) and a frame count; a render of the default 149 s flight is
// 447 frames.
constexpr double kMaxFps = 1e3;
constexpr double kMaxSpeed = 1e5;
constexpr long kMaxFrames = 200'000;  // about 30 min of rendering at 120 frames/s

/// A fresh private folder inside the output folder (mkdtemp: a new name, mode 0700), where
/// every output is written before it is renamed into place. Nothing else can be in it, so
/// no planted symlink is followed there; rename() replaces whatever has the final name (a
/// symlink included) without following it. Removed with what is left in it.
class Staging {
 public:
  explicit Staging(const fs::path& out_dir) {
    remove_stale(out_dir);
    std::string t = (out_dir / (kPrefix + std::to_string(::getpid()) + "-XXXXXX")).string();
    if (::mkdtemp(t.data()) == nullptr) {
      throw fs::filesystem_error("cannot create a temporary folder", fs::path(t),
                                 std::error_code(errno, std::generic_category()));
    }
    dir_ = t;
  }
  ~Staging() {
    std::error_code ec;
    fs::remove_all(dir_, ec);  // best effort: never throws from here
  }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;
  const fs::path& dir() const { return dir_; }

  /// Moves `from` (in the staging folder) to `to`, replacing a file or symlink there.
  static void publish_file(const fs::path& from, const fs::path& to) { fs::rename(from, to); }

  /// Moves the folder of frames `from` to `to`. A real folder there keeps its other files:
  /// its old frame_*.png go and the new frames are renamed into it one by one. Anything
  /// else with that name (a symlink, a file) is moved into the staging folder, so it goes
  /// with it, and the new folder takes its place.
  void publish_frames(const fs::path& from, const fs::path& to) const {
    const fs::file_status st = fs::symlink_status(to);
    if (fs::is_directory(st)) {
      std::vector<fs::path> old;
      for (const auto& e : fs::directory_iterator(to)) {
        if (is_frame(e.path()) && !fs::is_directory(e.symlink_status())) old.push_back(e.path());
      }
      for (const fs::path& p : old) fs::remove(p);  // a symlink goes, not what it points to
      std::vector<fs::path> fresh;
      for (const auto& e : fs::directory_iterator(from)) fresh.push_back(e.path());
      for (const fs::path& p : fresh) fs::rename(p, to / p.filename());
      return;
    }
    if (fs::exists(st)) fs::rename(to, dir_ / "replaced");
    fs::rename(from, to);
  }

  static bool is_frame(const fs::path& p) {
    return p.filename().string().rfind("frame_", 0) == 0 && p.extension() == ".png";
  }

 private:
  static constexpr const char* kPrefix = ".skyrelay-render-";

  /// Removes the staging folders of killed renders into `out_dir` (.skyrelay-render-PID-*
  /// real folders whose process is gone); links and live renders' folders are left alone.
  static void remove_stale(const fs::path& out_dir) {
    std::error_code ec;
    for (fs::directory_iterator it(out_dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::optional<long> pid =
          pid_after_prefix(it->path().filename().string(), kPrefix, '-');
      if (!pid || *pid == ::getpid() || !process_gone(*pid)) continue;
      std::error_code type_ec;
      if (!fs::is_directory(fs::symlink_status(it->path(), type_ec))) continue;
      fs::remove_all(it->path(), type_ec);  // best effort, as the rest of a run is
    }
  }

  fs::path dir_;
};

}  // namespace

bool render_available() {
  return true;
}

int run_render_job(const RenderJob& job, std::ostream& log) {
  // Everything is checked before anything is written.
  if (!(job.fps > 0 && job.fps <= kMaxFps)) {
    log << "skyrelay: error: --fps: expected a number in (0, " << kMaxFps << "], got " << job.fps
        << "\n";
    return 2;
  }
  if (!(job.speed > 0 && job.speed <= kMaxSpeed)) {
    log << "skyrelay: error: --speed: expected flight seconds per video second in (0, " << kMaxSpeed
        << "], got " << job.speed << "\n";
    return 2;
  }
  for (const auto& [name, value] :
       {std::pair{"--from", job.from_s}, {"--to", job.to_s}, {"--still", job.still_s}}) {
    if (value && !std::isfinite(*value)) {
      log << "skyrelay: error: " << name << ": expected a finite time in s, got " << *value << "\n";
      return 2;
    }
  }
  std::optional<cosim::Replay> loaded;
  try {
    loaded.emplace(job.log);
  } catch (const cosim::H5Error& e) {
    throw BadInput(e.what());  // the file named is not a log this skyrelay can draw
  }
  const cosim::Replay& replay = *loaded;
  if (job.still_s && (*job.still_s < replay.start_s() || *job.still_s > replay.end_s())) {
    log << "skyrelay: error: --still " << *job.still_s << " is outside the flight ["
        << replay.start_s() << ", " << replay.end_s() << "] s\n";
    return 2;
  }
  const double from = std::max(job.from_s.value_or(replay.start_s()), replay.start_s());
  const double to = std::min(job.to_s.value_or(replay.end_s()), replay.end_s());
  if (!job.still_s && !(to >= from)) {
    log << "skyrelay: error: empty time window [" << from << ", " << to << "] s (flight "
        << replay.start_s() << " to " << replay.end_s() << " s)\n";
    return 2;
  }
  const double step_s = job.speed / job.fps;  // flight time per frame
  // In double first: a long window at a high rate must be refused, not overflow a long.
  const double frame_count = std::floor((to - from) / step_s + 1e-9) + 1.0;
  if (!job.still_s && !(frame_count >= 1.0 && frame_count <= static_cast<double>(kMaxFrames))) {
    log << "skyrelay: error: " << (to - from) << " s of flight at --speed " << job.speed
        << " and --fps " << job.fps << " is " << frame_count << " frames; at most " << kMaxFrames
        << " (raise --speed, lower --fps, or narrow --from/--to)\n";
    return 2;
  }
  const long frames = job.still_s ? 0L : static_cast<long>(frame_count);
  render::RenderOptions ro;
  ro.width_px = job.width_px;
  ro.height_px = job.height_px;
  ro.camera = job.camera;
  ro.top_extent = job.extent;
  ro.msaa_samples = job.msaa_samples;
  ro.orbit_period_s = 20.0 * job.speed;  // one turn per 20 s of video
  cosim::SceneOptions so;
  so.rotor_rev_per_s = 2.2 / job.speed;  // about 2 turns per video second: visible, no aliasing
  render::Renderer renderer(ro);         // font or context trouble shows before any file

  fs::create_directories(job.out_dir);
  const Staging staging(job.out_dir);

  if (job.still_s) {
    const auto tmp = staging.dir() / "still.png";
    render::write_png(tmp.string(), renderer.render(replay.scene_at(*job.still_s, so)));
    const auto path = job.out_dir / still_name(job.camera, *job.still_s);
    Staging::publish_file(tmp, path);
    if (!job.quiet) log << "skyrelay: wrote " << path.string() << "\n";
    return 0;
  }

  std::unique_ptr<render::VideoEncoder> video;
  const auto video_path = job.out_dir / "flight.mp4";
  const auto video_tmp = staging.dir() / "flight.mp4";
  if (job.video == render::VideoFormat::mp4) {
    const std::string ffmpeg = render::VideoEncoder::find_ffmpeg();
    if (ffmpeg.empty()) {
      log << "skyrelay: note: ffmpeg not found on PATH: writing PNG frames only, no "
          << video_path.filename().string() << "\n";
    } else {
      video = std::make_unique<render::VideoEncoder>(ffmpeg, video_tmp.string(), job.width_px,
                                                     job.height_px, job.fps);
    }
  }
  // Without a video the frames are the output, so they are kept.
  const bool keep_frames = job.keep_frames || !video;
  const auto frames_dir = job.out_dir / "frames";
  const auto frames_tmp = staging.dir() / "frames";
  if (keep_frames) fs::create_directory(frames_tmp);
  if (!job.quiet) {
    log << "skyrelay: rendering " << frames << " frames ("
        << render::name_of(render::kCameraNames, job.camera) << ", " << job.width_px << "x"
        << job.height_px << ", t " << from << " to " << to << " s at " << job.speed << "x) -> "
        << job.out_dir.string() << "\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  {
    FrameSink sink(keep_frames ? frames_tmp : fs::path(), video.get());
    long next_report = frames / 10;
    for (long i = 0; i < frames; ++i) {
      const double t = std::min(from + static_cast<double>(i) * step_s, to);
      sink.push(i, renderer.render(replay.scene_at(t, so)));
      if (!job.quiet && frames >= 50 && i + 1 >= next_report && i + 1 < frames) {
        log << "skyrelay:   " << (100 * (i + 1)) / frames << " %\n";
        next_report += frames / 10;
      }
    }
    sink.close();
  }
  if (video) video->finish();  // checks the MP4 is whole (its boxes tile the file)
  // Verified before anything replaces an older output: every frame went out.
  if (video && video->frames() != frames) {
    throw render::RenderError(video_tmp.string() + ": " + std::to_string(video->frames()) + " of " +
                              std::to_string(frames) +
                              " frames encoded; the previous video is kept");
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Complete: into place.
  if (video) Staging::publish_file(video_tmp, video_path);
  if (keep_frames) staging.publish_frames(frames_tmp, frames_dir);
  if (!job.quiet) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "skyrelay: rendered %ld frames in %.1f s (%.1f frames/s)\n",
                  frames, wall_s, static_cast<double>(frames) / std::max(wall_s, 1e-9));
    log << buf;
    if (video) log << "skyrelay: wrote " << video_path.string() << "\n";
    if (keep_frames) {
      log << "skyrelay: wrote " << frames_dir.string() << "/ (" << frames
          << " PNG frames, frame_000000.png ...)\n";
    }
  }
  return 0;
}

#endif

}  // namespace skyrelay::app
