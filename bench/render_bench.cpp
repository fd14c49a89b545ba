// Frames per second of the offscreen renderer at 1280x720 on a real run's scenes: rendering
// only, with PNG writing, and with H.264 encoding through ffmpeg; and the CPU geometry build
// alone. items_per_second = frames per second (real time: llvmpipe renders on its own
// threads). Figures and machine load: docs/PERFORMANCE.md, Rendering.
//
// BM_Render/0/4 (chase camera, 4x MSAA, rendering alone), 2-core VM (AMD EPYC, llvmpipe on
// 2 threads), Release; the previous renderer and this one run alternately, 1-minute load
// average given (1.2-1.7 is the benchmark itself):
//   before (ground and sky multisampled, full resolve): 20.4-21.3 ms, 47-49 frames/s, load
//          1.2-1.5; 21-32 ms at load 2.5 (another build running)
//   after  (objects alone multisampled, cleared and resolved in the tiles they reach; panel
//          beside the view): 8.6-9.4 ms, 106-117 frames/s, load 1.2-1.5; 12.5-14.8 ms,
//          68-80 frames/s at load 2.5. With the panel hidden (3D view over the whole frame)
//          about 10 ms, 100 frames/s.
//   CPU per frame with llvmpipe on the calling thread (LP_NUM_THREADS=0): 30-41 -> 12-16 ms.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <vector>

#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/replay.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/render/geometry.hpp"
#include "skyrelay/render/renderer.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace {

namespace fs = std::filesystem;
using namespace skyrelay;

const cosim::Replay& replay() {
  static const std::unique_ptr<cosim::Replay> r = [] {
    const fs::path dir =
        fs::temp_directory_path() / ("skyrelay_render_bench_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const auto sc = scenarios::load_default_scenario(
        {"physics.engine=kinematic", "physics.step_s=0.01", "physics.log_rate_hz=20"});
    cosim::write_run_log(dir / "run.h5", cosim::run(sc));
    auto out = std::make_unique<cosim::Replay>(dir / "run.h5");
    fs::remove_all(dir);
    return out;
  }();
  return *r;
}

render::RenderOptions options(const benchmark::State& state) {
  render::RenderOptions o;
  o.width_px = 1280;
  o.height_px = 720;
  o.camera = static_cast<render::CameraKind>(state.range(0));
  o.msaa_samples = static_cast<int>(state.range(1));
  return o;
}

void set_label(benchmark::State& state) {
  state.SetLabel(std::string(render::camera_name(static_cast<render::CameraKind>(state.range(0)))) +
                 ", msaa " + std::to_string(state.range(1)));
}

void BM_Render(benchmark::State& state) {
  const auto& rp = replay();
  render::Renderer r(options(state));
  double t = rp.start_s();
  for (auto _ : state) {
    benchmark::DoNotOptimize(r.render(rp.scene_at(t)).rgb.data());
    t = t + 0.33 > rp.end_s() ? rp.start_s() : t + 0.33;
  }
  state.SetItemsProcessed(state.iterations());
  set_label(state);
}

void BM_RenderPng(benchmark::State& state) {
  const auto& rp = replay();
  render::Renderer r(options(state));
  const std::string png = (fs::temp_directory_path() / "skyrelay_render_bench.png").string();
  double t = rp.start_s();
  for (auto _ : state) {
    render::write_png(png, r.render(rp.scene_at(t)));
    t = t + 0.33 > rp.end_s() ? rp.start_s() : t + 0.33;
  }
  fs::remove(png);
  state.SetItemsProcessed(state.iterations());
  set_label(state);
}

void BM_RenderEncode(benchmark::State& state) {
  const std::string ffmpeg = render::VideoEncoder::find_ffmpeg();
  if (ffmpeg.empty()) {
    state.SkipWithError("ffmpeg not on PATH");
    return;
  }
  const auto& rp = replay();
  render::Renderer r(options(state));
  const std::string mp4 = (fs::temp_directory_path() / "skyrelay_render_bench.mp4").string();
  render::VideoEncoder video(ffmpeg, mp4, 1280, 720, 30.0);
  double t = rp.start_s();
  for (auto _ : state) {
    video.add(r.render(rp.scene_at(t)));
    t = t + 0.33 > rp.end_s() ? rp.start_s() : t + 0.33;
  }
  video.finish();  // after the timed loop: flushing the encoder's tail is not counted
  fs::remove(mp4);
  state.SetItemsProcessed(state.iterations());
  set_label(state);
}

// The per-frame CPU part of a frame's 3D geometry (the static world is built once per run).
void BM_DynamicGeometry(benchmark::State& state) {
  const auto& rp = replay();
  std::vector<render::Scene> scenes;
  for (double t = rp.start_s(); t <= rp.end_s(); t += 0.33 * 50) scenes.push_back(rp.scene_at(t));
  const render::GeometryView view =
      render::geometry_view(scenes.front(), render::CameraKind::chase);
  std::size_t i = 0, vertices = 0;
  for (auto _ : state) {
    const render::DynamicGeometry g = render::build_dynamic_geometry(scenes[i], view);
    vertices = g.gn_discs.size() + g.opaque.size() + g.translucent.size();
    benchmark::DoNotOptimize(g.opaque.data());
    i = (i + 1) % scenes.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["mesh_vertices"] = static_cast<double>(vertices);
}

// Args: camera (0 chase, 1 top, 2 orbit), MSAA samples. Time is wall time per frame; CPU is
// the CPU time of the whole process per frame (llvmpipe's threads included), the figure that
// other work on the machine changes least.
BENCHMARK(BM_Render)
    ->Args({0, 4})
    ->Args({0, 1})
    ->Args({1, 4})
    ->Args({2, 4})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK(BM_DynamicGeometry)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RenderPng)->Args({0, 4})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_RenderEncode)
    ->Args({0, 4})
    ->Args({0, 1})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
