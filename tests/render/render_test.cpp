// The renderer on a synthetic scene and on a small real run: frames are not blank, things
// appear where the camera projection puts them, output is deterministic, and the command
// line writes a video whose frame count and size ffprobe confirms.

#include <gtest/gtest.h>
#include <pthread.h>

#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/replay.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/render/renderer.hpp"
#include "skyrelay/scenarios/scenario.hpp"
#include "synthetic_scene.hpp"

namespace skyrelay::render {
namespace {

namespace fs = std::filesystem;
constexpr int kW = 320, kH = 180;

RenderOptions small(CameraKind camera) {
  RenderOptions o;
  o.width_px = kW;
  o.height_px = kH;
  o.camera = camera;
  return o;
}

std::array<int, 3> pixel(const Image& img, double x, double y) {
  const int xi = static_cast<int>(std::floor(x)), yi = static_cast<int>(std::floor(y));
  const std::size_t i = 3 * (static_cast<std::size_t>(yi) * img.width + xi);
  return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}

double distance(const std::array<int, 3>& a, const std::array<float, 3>& c) {
  double d = 0;
  for (int k = 0; k < 3; ++k) d += std::pow(a[k] - 255.0 * c[k], 2);
  return std::sqrt(d);
}

double distance(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  double d = 0;
  for (int k = 0; k < 3; ++k) d += std::pow(a[k] - b[k], 2);
  return std::sqrt(d);
}

/// Largest colour difference between two frames in the 3x3 pixels around (x, y).
double max_change(const Image& a, const Image& b, double x, double y) {
  double d = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx)
      d = std::max(d, distance(pixel(a, x + dx, y + dy), pixel(b, x + dx, y + dy)));
  }
  return d;
}

/// Distinct colours in the frame: a blank or flat frame has a handful.
std::size_t distinct_colours(const Image& img) {
  std::vector<std::uint32_t> c;
  for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    c.push_back(img.rgb[i] << 16 | img.rgb[i + 1] << 8 | img.rgb[i + 2]);
  }
  std::sort(c.begin(), c.end());
  return static_cast<std::size_t>(std::unique(c.begin(), c.end()) - c.begin());
}

bool inside(const std::optional<Pixel>& p) {
  return p && p->x >= 1 && p->y >= 1 && p->x < kW - 1 && p->y < kH - 1;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("skyrelay_render_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Renderer, FramesAreNotBlank) {
  for (CameraKind cam : {CameraKind::chase, CameraKind::top, CameraKind::orbit}) {
    Renderer r(small(cam));
    const Image& img = r.render(testing::synthetic_scene());
    ASSERT_EQ(img.width, kW);
    ASSERT_EQ(img.height, kH);
    ASSERT_EQ(img.rgb.size(), static_cast<std::size_t>(3 * kW * kH));
    EXPECT_GT(distinct_colours(img), 200u) << camera_name(cam);
  }
}

TEST(Renderer, GroundNodesAppearWhereProjectedInTheirStateColour) {
  Renderer r(small(CameraKind::top));
  const Scene scene = testing::synthetic_scene();
  const Image img = r.render(scene);
  for (const GroundNode& g : scene.gns) {
    const auto p = r.project(scene, {g.position_m.x, g.position_m.y, 0.0});
    ASSERT_TRUE(inside(p));
    EXPECT_LT(distance(pixel(img, p->x, p->y), gn_state_colour(g.state)), 40.0)
        << "GN at " << g.position_m.x << ", " << g.position_m.y;
  }
}

TEST(Renderer, UavAppearsWhereProjected) {
  // Top and orbit cameras do not follow the UAV: moving it changes exactly the pixels at its
  // projected positions.
  for (CameraKind cam : {CameraKind::top, CameraKind::orbit}) {
    Renderer r(small(cam));
    Scene a = testing::synthetic_scene();
    a.link.active = false;  // the link would follow the UAV too
    a.flown_path_m.clear();
    Scene b = a;
    b.uav.position_m = {-60.0, -40.0, 100.0};
    const Image ia = r.render(a);
    const Image ib = r.render(b);
    const auto pa = r.project(a, a.uav.position_m), pb = r.project(b, b.uav.position_m);
    ASSERT_TRUE(inside(pa));
    ASSERT_TRUE(inside(pb));
    EXPECT_GT(max_change(ia, ib, pa->x, pa->y), 40.0) << camera_name(cam);
    EXPECT_GT(max_change(ia, ib, pb->x, pb->y), 40.0) << camera_name(cam);
  }
  // The chase camera keeps the UAV in the lower middle of the frame.
  Renderer r(small(CameraKind::chase));
  const Scene s = testing::synthetic_scene();
  const auto p = r.project(s, s.uav.position_m);
  ASSERT_TRUE(inside(p));
  EXPECT_NEAR(p->x, kW / 2.0, 2.0);
  EXPECT_GT(p->y, kH * 0.5);
  EXPECT_LT(p->y, kH * 0.85);
}

TEST(Renderer, LinkIsColouredBySnr) {
  // Top view: the midpoint of the GN -> UAV segment carries the scale's colour for the SNR.
  RenderOptions o = small(CameraKind::top);
  o.width_px = 640;  // room for the labels beside a thin line
  o.height_px = 360;
  Renderer r(o);
  Scene s = testing::synthetic_scene();
  s.planned_path_m.clear();
  s.flown_path_m.clear();
  for (double snr : {1.0, 30.0}) {  // above the threshold: solid (outage is dashed)
    s.link.snr_db = snr;
    const Image img = r.render(s);
    const Vec3& g = s.gns[0].position_m;
    const Vec3 mid{(g.x + s.uav.position_m.x) / 2, (g.y + s.uav.position_m.y) / 2, 50.0};
    const auto p = r.project(s, mid);
    ASSERT_TRUE(p);
    EXPECT_LT(distance(pixel(img, p->x, p->y), snr_colour(snr, -10.0, 30.0)), 60.0) << snr;
  }
}

TEST(Renderer, DeterministicFramesAndPngs) {
  const fs::path dir = temp_dir("det");
  const Scene s = testing::synthetic_scene();
  Renderer a(small(CameraKind::chase));
  const Image ia = a.render(s);
  Renderer b(small(CameraKind::chase));
  b.render(testing::synthetic_scene());  // a different history must not matter
  const Image ib = b.render(s);
  EXPECT_EQ(ia.rgb, ib.rgb);
  write_png((dir / "a.png").string(), ia);
  write_png((dir / "b.png").string(), ib);
  EXPECT_EQ(read_all(dir / "a.png"), read_all(dir / "b.png"));
  const Image back = read_png((dir / "a.png").string());
  EXPECT_EQ(back.rgb, ia.rgb);
  fs::remove_all(dir);
}

TEST(Renderer, ChangedStaticWorldIsRedrawn) {
  // One renderer keeps the static world in GPU buffers; after a scene with other GNs, area
  // and plan, its frames must be those of a fresh renderer.
  const Scene a = testing::synthetic_scene();
  Scene b = a;
  b.area_side_m = 500.0;
  b.gns[0].position_m = {-40.0, 160.0, 0.0};
  b.gns.pop_back();
  b.planned_path_m.resize(3);
  b.bs_position_m = {30.0, -20.0, 25.0};
  for (CameraKind cam : {CameraKind::chase, CameraKind::top}) {
    Renderer reused(small(cam));
    const Image first_a = reused.render(a);
    const Image then_b = reused.render(b);
    const Image back_to_a = reused.render(a);
    Renderer fresh(small(cam));
    EXPECT_EQ(then_b.rgb, fresh.render(b).rgb) << camera_name(cam);
    EXPECT_EQ(back_to_a.rgb, first_a.rgb) << camera_name(cam);
    EXPECT_NE(then_b.rgb, first_a.rgb) << camera_name(cam);
  }
}

TEST(Png, FailuresAreRenderErrors) {
  const fs::path dir = temp_dir("png");
  Image img;
  img.width = 4;
  img.height = 2;
  img.rgb.assign(3 * 4 * 2, 200);
  EXPECT_THROW(write_png((dir / "missing" / "a.png").string(), img), RenderError);
  Image wrong = img;
  wrong.rgb.pop_back();
  EXPECT_THROW(write_png((dir / "b.png").string(), wrong), RenderError);
  { std::ofstream((dir / "not.png").string()) << "not a png"; }
  try {
    read_png((dir / "not.png").string());
    FAIL() << "no RenderError";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("not.png"), std::string::npos);
  }
  EXPECT_THROW(read_png((dir / "none.png").string()), RenderError);
  write_png((dir / "c.png").string(), img);
  EXPECT_EQ(read_png((dir / "c.png").string()).rgb, img.rgb);
  fs::remove_all(dir);
}

TEST(VideoEncoder, AnMp4IsCompleteOnlyWhenItsBoxesTileTheFile) {
  const fs::path dir = temp_dir("mp4_boxes");
  const auto box = [](const std::string& type, std::uint32_t size) {
    std::string b(size, '\0');
    b[0] = static_cast<char>(size >> 24);
    b[1] = static_cast<char>(size >> 16);
    b[2] = static_cast<char>(size >> 8);
    b[3] = static_cast<char>(size);
    b.replace(4, 4, type);
    return b;
  };
  const auto file = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  };
  const std::string whole = box("ftyp", 24) + box("mdat", 4000) + box("moov", 300);
  EXPECT_TRUE(mp4_complete(file("whole.mp4", whole)));
  // Cut short where a full disk stops ffmpeg: inside mdat, or before the moov it writes last.
  EXPECT_FALSE(mp4_complete(file("cut.mp4", whole.substr(0, 4096))));
  EXPECT_FALSE(mp4_complete(file("no_moov.mp4", box("ftyp", 24) + box("mdat", 4000))));
  EXPECT_FALSE(mp4_complete(file("tail.mp4", whole + "abc")));
  EXPECT_FALSE(mp4_complete(file("empty.mp4", "")));
  // What a video of no frame looks like: its boxes tile the file, its mdat holds nothing.
  EXPECT_FALSE(
      mp4_complete(file("no_data.mp4", box("ftyp", 24) + box("mdat", 8) + box("moov", 300))));
  EXPECT_FALSE(mp4_complete((dir / "missing.mp4").string()));
  fs::remove_all(dir);
}

TEST(VideoEncoder, AnOutputPathThatLooksLikeAnOptionOrAProtocolIsAFile) {
  const std::string ffmpeg = VideoEncoder::find_ffmpeg();
  if (ffmpeg.empty()) GTEST_SKIP() << "ffmpeg not on PATH";
  const fs::path dir = temp_dir("ffmpeg_args");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);  // relative names, as a user's --out gives them
  Image frame;
  frame.width = 64;
  frame.height = 48;
  frame.rgb.assign(3 * 64 * 48, 128);
  for (const std::string name : {"-y.mp4", "rtmp:x.mp4"}) {
    VideoEncoder video(ffmpeg, name, 64, 48, 10.0);
    for (int i = 0; i < 5; ++i) video.add(frame);
    EXPECT_NO_THROW(video.finish()) << name;
    EXPECT_TRUE(mp4_complete((dir / name).string())) << name;
  }
  fs::current_path(cwd);
  fs::remove_all(dir);
}

TEST(VideoEncoder, EncoderThatExitsEarlyIsAnErrorNotASignal) {
  // A "ffmpeg" that exits at once: writing frames to it fails with EPIPE. With SIGPIPE at its
  // default action (as in any program that did not change it) the process must survive and
  // get a RenderError; the thread's signal mask must be as before.
  struct Restore {
    void (*old)(int) = std::signal(SIGPIPE, SIG_DFL);
    ~Restore() { std::signal(SIGPIPE, old); }
  } restore;
  sigset_t before, after;
  pthread_sigmask(SIG_SETMASK, nullptr, &before);
  const fs::path dir = temp_dir("epipe");
  VideoEncoder video("/bin/true", (dir / "x.mp4").string(), 320, 180, 30.0);
  Image frame;
  frame.width = 320;
  frame.height = 180;
  frame.rgb.assign(3 * 320 * 180, 0);  // more than a pipe holds: the write waits for a reader
  bool failed = false;
  for (int i = 0; i < 200 && !failed; ++i) {
    try {
      video.add(frame);
    } catch (const RenderError& e) {
      failed = true;
      EXPECT_NE(std::string(e.what()).find("stopped reading"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(failed);
  pthread_sigmask(SIG_SETMASK, nullptr, &after);
  EXPECT_EQ(sigismember(&before, SIGPIPE), sigismember(&after, SIGPIPE));
  sigset_t pending;
  sigpending(&pending);
  EXPECT_EQ(sigismember(&pending, SIGPIPE), 0);
  fs::remove_all(dir);
}

TEST(Renderer, NoAntiAliasingStillRenders) {
  RenderOptions o = small(CameraKind::top);
  o.msaa_samples = 1;
  Renderer r(o);
  EXPECT_GT(distinct_colours(r.render(testing::synthetic_scene())), 100u);
}

TEST(Renderer, BadFontIsAClearError) {
  RenderOptions o = small(CameraKind::top);
  o.font_path = "/nonexistent/font.ttf";
  try {
    Renderer r(o);
    FAIL() << "no RenderError";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/font.ttf"), std::string::npos);
  }
}

/// A small real run: kinematic hover, coarse steps, a short battery.
fs::path small_run(const fs::path& dir) {
  const scenarios::Scenario sc = scenarios::load_default_scenario(
      {"planner.algorithm=hover", "physics.engine=kinematic", "physics.step_s=0.01",
       "physics.log_rate_hz=10", "uav.battery_wh=3", "planner.power_model=paper"});
  const fs::path log = dir / "run.h5";
  cosim::write_run_log(log, cosim::run(sc));
  return log;
}

TEST(RealRun, FramesShowTheGroundNodesAndTheUav) {
  // The top view of the flight shows every GN it serves (and the UAV); that of the whole
  // area every GN. Each GN is where the camera projects it, in its state colour.
  const fs::path dir = temp_dir("real");
  const cosim::Replay replay(small_run(dir));
  for (TopExtent extent : {TopExtent::flight, TopExtent::full}) {
    RenderOptions o = small(CameraKind::top);
    o.top_extent = extent;
    Renderer r(o);
    for (double t : {replay.start_s(), 0.5 * (replay.start_s() + replay.end_s()), replay.end_s()}) {
      const Scene s = replay.scene_at(t);
      const Image img = r.render(s);
      EXPECT_GT(distinct_colours(img), 200u);
      std::size_t shown = 0;
      for (const GroundNode& g : s.gns) {
        if (extent == TopExtent::flight && !(g.target_bits > 0)) continue;
        const auto p = r.project(s, {g.position_m.x, g.position_m.y, 0.0});
        ASSERT_TRUE(inside(p));
        EXPECT_LT(distance(pixel(img, p->x, p->y), gn_state_colour(g.state)), 40.0) << t;
        ++shown;
      }
      EXPECT_GT(shown, 0u);
      EXPECT_TRUE(inside(r.project(s, s.uav.position_m)));
    }
  }
  fs::remove_all(dir);
}

/// The synthetic scene with anchors that collide: two GNs almost on top of each other, one
/// right beside the BS (under the UAV's map halo), as GN5/GN7 and GN9 in the default flight.
Scene crowded_scene() {
  Scene s = testing::synthetic_scene();
  GroundNode g = s.gns[3];
  g.position_m = {150, -96, 0};  // next to GN3 at (140, -100)
  s.gns.push_back(g);
  g.position_m = {12, 8, 0};  // beside the BS at the origin
  s.gns.push_back(g);
  s.uav.position_m = {0, 0, 100};  // hovering over the BS
  return s;
}

/// No two labels overlap (a label's two lines belong together), none covers a marker but its
/// own, all inside the 3D view.
void expect_labels_clear(const FrameLayout& l, const std::string& what, std::size_t at_least) {
  std::vector<const FrameLayout::Text*> labels;
  for (const auto& t : l.texts) {
    if (t.kind == FrameLayout::TextKind::label) labels.push_back(&t);
  }
  EXPECT_GE(labels.size(), at_least) << what;
  for (const auto* a : labels) {
    EXPECT_TRUE(l.scene.contains(a->box)) << what << " " << a->text;
    EXPECT_FALSE(a->box.intersects(l.hud)) << what << " " << a->text;
    for (std::size_t m = 0; m < l.markers.size(); ++m) {
      if (static_cast<int>(m) == a->marker) continue;
      EXPECT_FALSE(a->box.intersects(l.markers[m])) << what << " " << a->text << " on marker " << m;
    }
    for (const auto* b : labels) {
      if (a == b || a->marker == b->marker) continue;
      EXPECT_FALSE(a->box.intersects(b->box)) << what << " " << a->text << " / " << b->text;
    }
    for (const auto& t : l.texts) {  // axis numbers, the panel
      if (t.kind != FrameLayout::TextKind::label) {
        EXPECT_FALSE(a->box.intersects(t.box)) << what << " " << a->text << " / " << t.text;
      }
    }
  }
}

TEST(Renderer, LabelsNeverOverlapWhereAnchorsCollide) {
  const Scene s = crowded_scene();
  for (CameraKind cam : {CameraKind::top, CameraKind::orbit, CameraKind::chase}) {
    for (const auto& [w, h] : {std::pair{1280, 720}, std::pair{854, 480}}) {
      RenderOptions o = small(cam);
      o.width_px = w;
      o.height_px = h;
      Renderer r(o);
      const FrameLayout l = r.layout(s);
      // The chase camera looks past the BS at a few GNs; the others see them all.
      expect_labels_clear(l, std::string(camera_name(cam)) + " " + std::to_string(w),
                          cam == CameraKind::chase ? 1 : s.gns.size() + 2);
    }
  }
  // The top view names all of them, the two close GNs and the one by the BS included.
  RenderOptions o = small(CameraKind::top);
  o.width_px = 1280;
  o.height_px = 720;
  Renderer r(o);
  const FrameLayout l = r.layout(s);
  for (std::size_t k = 0; k < s.gns.size(); ++k) {
    const std::string name = "GN" + std::to_string(k);
    EXPECT_TRUE(std::any_of(l.texts.begin(), l.texts.end(), [&](const FrameLayout::Text& t) {
      return t.text == name;
    })) << name;
  }
  for (const char* name : {"BS", "UAV"}) {
    EXPECT_TRUE(std::any_of(l.texts.begin(), l.texts.end(), [&](const FrameLayout::Text& t) {
      return t.text == name;
    })) << name;
  }
}

TEST(Renderer, OverlayScalesWithTheFrameAndKeepsClearOfTheScene) {
  const Scene s = testing::synthetic_scene();
  std::map<int, int> regular_px;  // frame height -> the panel's body font
  for (const auto& [w, h] : {std::pair{854, 480}, std::pair{1280, 720}, std::pair{1920, 1080}}) {
    RenderOptions o = small(CameraKind::orbit);
    o.width_px = w;
    o.height_px = h;
    Renderer r(o);
    const FrameLayout l = r.layout(s);
    const std::string at = std::to_string(w) + "x" + std::to_string(h);
    // A panel beside the 3D view, not over it; together they fill the frame.
    ASSERT_GT(l.hud.width(), 0.0) << at;
    EXPECT_FALSE(l.hud.intersects(l.scene)) << at;
    EXPECT_DOUBLE_EQ(l.hud.width() + l.scene.width(), w) << at;
    EXPECT_LT(l.hud.width(), 0.3 * w) << at;
    std::vector<const FrameLayout::Text*> hud;
    for (const auto& t : l.texts) {
      if (t.kind == FrameLayout::TextKind::hud) hud.push_back(&t);
    }
    ASSERT_GT(hud.size(), 20u) << at;
    for (const auto* a : hud) {
      EXPECT_TRUE(l.hud.contains(a->box)) << at << " " << a->text;
      for (const auto* b : hud) {
        if (a != b) {
          EXPECT_FALSE(a->box.intersects(b->box)) << at << " " << a->text << " / " << b->text;
        }
      }
      EXPECT_GE(a->font_px, 10) << at << " " << a->text;  // legible at 854x480 too
    }
    for (const auto* a : hud) {
      if (a->text == "time") regular_px[h] = a->font_px;
    }
    // The orbit view shows every GN in the 3D view, none under the panel.
    for (const GroundNode& g : s.gns) {
      const auto p = r.project(s, g.position_m);
      ASSERT_TRUE(p) << at;
      EXPECT_GT(p->x, l.scene.x0 + 5) << at;
      EXPECT_LT(p->x, l.scene.x1 - 5) << at;
    }
  }
  // Fonts in proportion to the frame height (16 px at 720 rows), rounded.
  EXPECT_EQ(regular_px[720], 16);
  EXPECT_EQ(regular_px[1080], 24);
  EXPECT_EQ(regular_px[480], 11);
}

TEST(Renderer, TopViewShowsTheFlightOrTheWholeArea) {
  Scene s = testing::synthetic_scene();
  GroundNode idle = s.gns[1];  // served nothing in this flight, far out in a corner
  idle.position_m = {-190, 190, 0};
  idle.target_bits = 0;
  idle.delivered_bits = 0;
  s.gns.push_back(idle);
  RenderOptions o = small(CameraKind::top);
  o.width_px = 640;
  o.height_px = 360;
  Renderer flight(o);
  o.top_extent = TopExtent::full;
  Renderer full(o);
  const FrameLayout lf = flight.layout(s), la = full.layout(s);
  auto in_view = [](const FrameLayout& l, const std::optional<Pixel>& p) {
    return p && p->x >= l.scene.x0 && p->x < l.scene.x1 && p->y >= l.scene.y0 && p->y < l.scene.y1;
  };
  const Vec3 corner = idle.position_m;
  EXPECT_FALSE(in_view(lf, flight.project(s, corner)));
  EXPECT_TRUE(in_view(la, full.project(s, corner)));
  for (std::size_t k = 0; k + 1 < s.gns.size(); ++k) {
    EXPECT_TRUE(in_view(lf, flight.project(s, s.gns[k].position_m))) << k;
  }
  // Zoomed in: the served GNs lie further apart on screen than in the view of the area.
  const auto a0 = flight.project(s, s.gns[0].position_m),
             a1 = flight.project(s, s.gns[2].position_m);
  const auto b0 = full.project(s, s.gns[0].position_m), b1 = full.project(s, s.gns[2].position_m);
  EXPECT_GT(std::hypot(a0->x - a1->x, a0->y - a1->y),
            1.15 * std::hypot(b0->x - b1->x, b0->y - b1->y));
}

TEST(Renderer, ResolvingOnlyWhereObjectsAreChangesNoPixel) {
  // The objects are drawn into a multisampled layer that is cleared and resolved only in the
  // tiles found (on the CPU) to hold them. Resolved everywhere instead, the frame must be the
  // same to the byte: elsewhere the layer is transparent. A tile the cover missed would lose
  // what is drawn there.
  for (CameraKind cam : {CameraKind::chase, CameraKind::top, CameraKind::orbit}) {
    for (const auto& [w, h] : {std::pair{320, 180}, std::pair{854, 480}}) {
      RenderOptions o = small(cam);
      o.width_px = w;
      o.height_px = h;
      Renderer tiles(o);
      o.resolve_everywhere = true;
      Renderer everywhere(o);
      for (const Scene& s : {crowded_scene(), testing::synthetic_scene()}) {
        EXPECT_EQ(tiles.render(s).rgb, everywhere.render(s).rgb) << camera_name(cam) << " " << w;
      }
    }
  }
}

int run(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string capture(const std::string& cmd) {
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    ::pclose(p);
  }
  return out;
}

TEST(RenderCommand, WritesFramesAndAVideoFfprobeAgreesWith) {
  const fs::path dir = temp_dir("cli");
  const fs::path log = small_run(dir);
  const cosim::Replay replay(log);
  // 14 s of flight at speed 7 and 5 frames/s: frames at t = 0, 1.4, ... -> floor(14/1.4)+1.
  const std::string bin = SKYRELAY_BIN;
  ASSERT_EQ(run(bin + " render " + log.string() + " --out " + dir.string() +
                " --size 320x180 --fps 5 --speed 7 --camera chase --frames -q"),
            0);
  const long expected =
      static_cast<long>(std::floor((replay.end_s() - replay.start_s()) / 1.4 + 1e-9)) + 1;
  long pngs = 0;
  for (const auto& e : fs::directory_iterator(dir / "frames"))
    pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, expected);
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_000000.png"));
  const Image first = read_png((dir / "frames" / "frame_000000.png").string());
  EXPECT_EQ(first.width, 320);
  EXPECT_EQ(first.height, 180);
  if (run("command -v ffprobe > /dev/null 2>&1") != 0) GTEST_SKIP() << "ffprobe not on PATH";
  ASSERT_TRUE(fs::exists(dir / "flight.mp4"));
  const std::string probe = capture(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=width,height,nb_read_frames,codec_name -of default=noprint_wrappers=1 " +
      (dir / "flight.mp4").string());
  EXPECT_NE(probe.find("codec_name=h264"), std::string::npos) << probe;
  EXPECT_NE(probe.find("width=320"), std::string::npos) << probe;
  EXPECT_NE(probe.find("height=180"), std::string::npos) << probe;
  EXPECT_NE(probe.find("nb_read_frames=" + std::to_string(expected)), std::string::npos) << probe;
  fs::remove_all(dir);
}

TEST(RenderCommand, StillAndBadInput) {
  const fs::path dir = temp_dir("still");
  const fs::path log = small_run(dir);
  const std::string bin = SKYRELAY_BIN;
  ASSERT_EQ(run(bin + " render " + log.string() + " --out " + dir.string() +
                " --size 320x180 --camera top --still 5 -q"),
            0);
  EXPECT_TRUE(fs::exists(dir / "still_top_5.0s.png"));
  EXPECT_FALSE(fs::exists(dir / "frames"));
  EXPECT_EQ(run(bin + " render " + log.string() + " --out " + dir.string() +
                " --size 320 --still 5 -q 2>/dev/null"),
            2);
  EXPECT_EQ(run(bin + " render " + log.string() + " --out " + dir.string() +
                " --camera side 2>/dev/null"),
            2);
  EXPECT_EQ(
      run(bin + " render " + log.string() + " --out " + dir.string() + " --still 1e6 2>/dev/null"),
      2);
  fs::remove_all(dir);
}

TEST(RenderCommand, ALogWithAnInfiniteTimeNeverReplacesAGoodVideo) {
  const fs::path dir = temp_dir("keep_video");
  const fs::path log = small_run(dir);
  const std::string bin = SKYRELAY_BIN;
  const std::string args = " --out " + dir.string() + " --size 64x48 --speed 200 -q";
  ASSERT_EQ(run(bin + " render " + log.string() + args), 0);
  if (!fs::exists(dir / "flight.mp4")) GTEST_SKIP() << "no ffmpeg on PATH";
  const auto size = fs::file_size(dir / "flight.mp4");
  // /sim/time_s[-1] = inf in a copy: "rendering -9223372036854775807 frames" and an empty
  // flight.mp4 once; now exit 2 naming the dataset, the video as it was.
  const fs::path bad = dir / "bad.h5";
  fs::copy_file(log, bad);
  ASSERT_EQ(run("/usr/bin/python3 -c \"import h5py; f = h5py.File('" + bad.string() +
                "', 'a'); f['/sim/time_s'][-1] = float('inf'); f.close()\""),
            0);
  EXPECT_EQ(run(bin + " render " + bad.string() + args + " 2>/dev/null"), 2);
  EXPECT_EQ(fs::file_size(dir / "flight.mp4"), size);
  fs::remove_all(dir);
}

TEST(RenderCommand, StagingFoldersOfAKilledRenderAreRemovedByTheNext) {
  const fs::path dir = temp_dir("stale_staging");
  const fs::path log = small_run(dir);
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // a pid that no longer runs: a killed render
  const fs::path stale = dir / (".skyrelay-render-" + std::to_string(child) + "-a1b2c3");
  const fs::path live = dir / (".skyrelay-render-" + std::to_string(::getppid()) + "-d4e5f6");
  const fs::path link = dir / (".skyrelay-render-" + std::to_string(child) + "-linked");
  const fs::path elsewhere = dir / "elsewhere";
  fs::create_directories(stale / "frames");
  std::ofstream(stale / "frames" / "frame_000000.png") << "partial";
  fs::create_directories(live);
  fs::create_directories(elsewhere);
  std::ofstream(elsewhere / "keep.txt") << "not ours";
  fs::create_directory_symlink(elsewhere, link);
  const std::string bin = SKYRELAY_BIN;
  ASSERT_EQ(run(bin + " render " + log.string() + " --out " + dir.string() +
                " --size 320x180 --still 5 -q"),
            0);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live)) << "a running render's folder";
  EXPECT_TRUE(fs::is_symlink(link)) << "a link is never followed or removed";
  EXPECT_TRUE(fs::exists(elsewhere / "keep.txt"));
  fs::remove_all(dir);
}

TEST(RenderCommand, WithoutFfmpegWritesFramesOnly) {
  const fs::path dir = temp_dir("noffmpeg");
  const fs::path log = small_run(dir);
  const std::string bin = SKYRELAY_BIN;
  const std::string out =
      capture("PATH=/nonexistent " + bin + " render " + log.string() + " --out " + dir.string() +
              " --size 320x180 --fps 2 --speed 14 2>&1");
  EXPECT_NE(out.find("ffmpeg not found"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "flight.mp4"));
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_000001.png"));
  fs::remove_all(dir);
}

TEST(RunCommand, RenderSectionRendersAtTheEnd) {
  const fs::path dir = temp_dir("run");
  const std::string bin = SKYRELAY_BIN;
  ASSERT_EQ(run(bin + " run --out " + dir.string() +
                " --set physics.engine=kinematic --set physics.step_s=0.01"
                " --set physics.log_rate_hz=10 --set uav.battery_wh=3"
                " --set planner.power_model=paper"
                " --set render.enabled=true --set render.width_px=320 --set render.height_px=180"
                " --set render.fps=2 --set render.speed=14 --set render.video=none -q"),
            0);
  EXPECT_TRUE(fs::exists(dir / "run.h5"));
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_000000.png"));
  EXPECT_FALSE(fs::exists(dir / "flight.mp4"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace skyrelay::render
