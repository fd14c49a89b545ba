// cosim::Replay: a run log becomes render scenes; interpolation and bookkeeping.

#include "skyrelay/cosim/replay.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/log_layout.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
namespace L = run_log;

struct Fixture {
  fs::path dir;
  RunRecord record;
  Fixture() {
    dir = fs::temp_directory_path() / ("skyrelay_replay_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const auto sc = scenarios::load_default_scenario(
        {"planner.algorithm=hover", "physics.engine=kinematic", "physics.step_s=0.01",
         "physics.log_rate_hz=10", "uav.battery_wh=3", "planner.schedule=benchmark"});
    record = run(sc);
    write_run_log(dir / "run.h5", record);
  }
  ~Fixture() { fs::remove_all(dir); }
};

TEST(Replay, SceneFollowsTheLog) {
  const Fixture f;
  const Replay replay(f.dir / "run.h5");
  const Trace& tr = f.record.trace;
  EXPECT_DOUBLE_EQ(replay.start_s(), tr.time_s.front());
  EXPECT_DOUBLE_EQ(replay.end_s(), tr.time_s.back());
  EXPECT_FALSE(replay.rigid_body());
  const render::Scene s0 = replay.scene_at(-5.0);  // clamped
  EXPECT_DOUBLE_EQ(s0.overlay.time_s, replay.start_s());
  EXPECT_EQ(s0.gns.size(), f.record.gn_world_m.size());
  EXPECT_EQ(s0.uav.payload, render::PayloadKind::fdr);
  EXPECT_EQ(s0.uav.fdr_antennas, 12);
  EXPECT_DOUBLE_EQ(s0.area_side_m, 750.0);
  const std::size_t i = tr.time_s.size() / 2;
  const render::Scene s = replay.scene_at(tr.time_s[i]);
  EXPECT_NEAR(s.uav.position_m.x, tr.position_m[i].x(), 1e-9);
  EXPECT_NEAR(s.uav.position_m.z, tr.position_m[i].z(), 1e-9);
  EXPECT_EQ(s.overlay.served_gn, tr.served_gn[i]);
  EXPECT_EQ(s.link.active, tr.served_gn[i] >= 0);
  EXPECT_NEAR(s.overlay.energy_flown_j, tr.energy_j[i], 1e-6);
  EXPECT_NEAR(s.overlay.battery_fraction, 1.0 - tr.energy_j[i] / f.record.battery_j, 1e-9);
  EXPECT_FALSE(s.flown_path_m.empty());
}

TEST(Replay, DeliveredBitsGrowToTheLoggedTotals) {
  const Fixture f;
  const Replay replay(f.dir / "run.h5");
  std::vector<double> last(f.record.gn_world_m.size(), 0.0);
  for (double t = replay.start_s(); t <= replay.end_s(); t += 0.37) {
    const render::Scene s = replay.scene_at(t);
    for (std::size_t k = 0; k < last.size(); ++k) {
      EXPECT_GE(s.gns[k].delivered_bits, last[k] - 1e-6);
      last[k] = s.gns[k].delivered_bits;
    }
  }
  const render::Scene end = replay.scene_at(replay.end_s() + 1.0);
  for (std::size_t k = 0; k < last.size(); ++k) {
    EXPECT_NEAR(end.gns[k].delivered_bits, f.record.flown_gn_bits[static_cast<Eigen::Index>(k)],
                1e-6 * std::max(1.0, f.record.flown_gn_bits[static_cast<Eigen::Index>(k)]) + 1.0);
    EXPECT_DOUBLE_EQ(end.gns[k].target_bits, f.record.flown_gn_bits[static_cast<Eigen::Index>(k)]);
  }
}

TEST(Replay, ALogWhoseScenarioCannotBeReadIsRefusedNotGuessed) {
  const fs::path p = fs::temp_directory_path() / "skyrelay_replay_bad_scenario.h5";
  for (const bool with_attr : {false, true}) {
    {
      H5Writer w(p);
      const std::vector<double> t{0.0, 1.0}, pos(6, 1.0), gn{10.0, 20.0, 0.0}, bs{0.0, 0.0, 0.0};
      w.write(L::sim::time_s.path(), t, {{2}, "s", true, ""});
      w.write(L::sim::position_m.path(), pos, {{2, 3}, "m", true, ""});
      w.write(L::scenario::gn_position_m.path(), gn, {{1, 3}, "m", false, ""});
      w.write(L::scenario::bs_position_m.path(), bs, {{3}, "m", false, ""});
      w.write(L::radio::served_gn.path(), std::vector<std::int32_t>{0, 0}, {{2}, "1", true, ""});
      if (with_attr) w.attr("/", "scenario", std::string("uav: {mass_kg: heavy}\n"));
      w.commit();
    }
    try {
      const Replay r(p);
      FAIL() << "expected H5Error";
    } catch (const H5Error& e) {
      EXPECT_NE(std::string(e.what()).find("/@scenario"), std::string::npos) << e.what();
      if (with_attr) {
        EXPECT_NE(std::string(e.what()).find("uav.mass_kg"), std::string::npos) << e.what();
      }
    }
  }
  fs::remove(p);
}

TEST(Replay, NotARunLogIsAnError) {
  const fs::path p = fs::temp_directory_path() / "skyrelay_replay_missing.h5";
  EXPECT_THROW({ const Replay r(p); }, H5Error);
}

}  // namespace
}  // namespace skyrelay::cosim
