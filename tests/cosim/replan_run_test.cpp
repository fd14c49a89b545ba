// In-flight re-scheduling (planner.replan_every_slots) in the flight loop and the log.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "../common/temp_dir.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/log_layout.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/cosim/session.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
namespace L = run_log;

using skyrelay::testing::temp_dir;

// The case: the Bullet rigid body (BEMT power) flying the circle benchmark in 8 m/s of
// mean wind with Dryden turbulence, on a battery small enough to keep the test short.
std::vector<std::string> windy(int replan_every) {
  return {"planner.algorithm=circle",
          "ground_nodes.positions_m=[[150, 20], [-120, 140], [40, -230], [200, -100]]",
          "environment.wind_speed_mps=8",
          "environment.turbulence=true",
          "uav.battery_wh=15",
          "planner.power_model=paper",
          "physics.log_rate_hz=10",
          "render.enabled=false",
          "planner.replan_every_slots=" + std::to_string(replan_every)};
}

RunRecord windy_run(int replan_every) {
  return run(scenarios::load_default_scenario(windy(replan_every)));
}

TEST(ReplanRun, InWindAndTurbulenceReplanningDeliversAtLeastTheFairRateWithout) {
  const RunRecord without = windy_run(0);
  const RunRecord with = windy_run(10);
  ASSERT_EQ(without.engine, "bullet");
  ASSERT_GT(without.flown_r_min_bits, 0.0);
  EXPECT_GE(with.flown_r_min_bits, without.flown_r_min_bits);
  EXPECT_NE(with.outcome, physics::FlightOutcome::battery_depleted);
  EXPECT_NE(with.outcome, physics::FlightOutcome::crashed);
  EXPECT_LT(with.battery_depleted_at_s, 0.0);
  EXPECT_LT(with.flown_energy_j, with.battery_j);
  // One replan as each of slots 10, 20, ... < N begins.
  const int n_slots = static_cast<int>(with.plan.position_m.size());
  ASSERT_EQ(with.replans.size(), static_cast<std::size_t>((n_slots - 1) / 10));
  for (std::size_t j = 0; j < with.replans.size(); ++j) {
    EXPECT_EQ(with.replans[j].first_slot, static_cast<int>(10 * (j + 1)));
    EXPECT_GE(with.replans[j].r_min_bits, with.replans[j].stale_r_min_bits);
  }
  std::printf(
      "r_min flown: without %.4f Mbit, with %.4f Mbit (planned %.4f Mbit); energy %.1f / "
      "%.1f kJ of %.1f kJ; %zu replans\n",
      without.flown_r_min_bits / 1e6, with.flown_r_min_bits / 1e6, with.initial_r_min_bits / 1e6,
      without.flown_energy_j / 1e3, with.flown_energy_j / 1e3, with.battery_j / 1e3,
      with.replans.size());
}

TEST(ReplanRun, ABatteryAheadOfPlanPullsTheRestTowardTheBsAndTheBodyFliesItSmoothly) {
  // A plan priced by Zeng's aerodynamic P(V) underprices the paper's motor fit in the rigid
  // body (physics.power: table_fit), so its battery runs ahead of plan: the rest is pulled in
  // and the Bullet engine flies the new waypoints from its reference's state. (A plan priced
  // by the fit itself no longer runs ahead: it is flown on its timeline.)
  std::vector<std::string> keys = windy(10);
  keys.push_back("physics.power=table_fit");
  keys.push_back("planner.power_model=zeng");
  keys.push_back("physics.log_rate_hz=1000");
  // The failsafe would land a battery this far ahead of plan: here the replanner is tested.
  keys.push_back("physics.battery_failsafe=none");
  const RunRecord r = run(scenarios::load_default_scenario(keys));
  ASSERT_FALSE(r.replans.empty());
  const auto pulled = std::find_if(r.replans.begin(), r.replans.end(),
                                   [](const auto& rp) { return rp.scale < 1.0; });
  ASSERT_NE(pulled, r.replans.end());
  EXPECT_LT(pulled->energy_left_j, r.replans.front().energy_left_j);
  // The pack still runs out before the end (the replans only soften it): in the air that stops
  // the motors, a crash with cause battery; never one of control (tilt, impact under power).
  if (r.outcome == physics::FlightOutcome::crashed) {
    EXPECT_EQ(r.crash_cause, physics::CrashCause::battery);
  }
  // The commanded path has no jump where it was re-planned (at most v dt per logged step),
  // and the flight ends above the BS.
  double max_step_m = 0.0;
  for (std::size_t i = 1; i < r.trace.reference_position_m.size(); ++i) {
    max_step_m = std::max(
        max_step_m, (r.trace.reference_position_m[i] - r.trace.reference_position_m[i - 1]).norm());
  }
  EXPECT_LT(max_step_m, 40.0 * 1e-3);  // 40 m/s at 1 kHz
  const Eigen::Vector3d above_bs(r.bs_world_m.x(), r.bs_world_m.y(), r.altitude_m);
  EXPECT_LT((r.plan.position_m.back() - above_bs).norm(), 1e-9);
  // Deterministic with the rebuilt reference too.
  const RunRecord again = run(scenarios::load_default_scenario(keys));
  EXPECT_EQ(again.trace.position_m, r.trace.position_m);
  EXPECT_EQ(again.flown_gn_bits, r.flown_gn_bits);
}

TEST(ReplanRun, OffIsTheRunOfBeforeAndOnIsDeterministic) {
  // replan_every_slots = 0 leaves no trace: the same log as a scenario without the key.
  const std::vector<std::string> base = {"planner.algorithm=circle",
                                         "ground_nodes.positions_m=[[150, 20], [-120, 140], "
                                         "[40, -230], [200, -100]]",
                                         "uav.battery_wh=10",
                                         "physics.log_rate_hz=10",
                                         "render.enabled=false",
                                         "environment.turbulence=true"};
  std::vector<std::string> off = base;
  off.push_back("planner.replan_every_slots=0");
  const RunRecord a = run(scenarios::load_default_scenario(base));
  const RunRecord b = run(scenarios::load_default_scenario(off));
  EXPECT_EQ(a.trace.position_m, b.trace.position_m);
  EXPECT_EQ(a.trace.energy_j, b.trace.energy_j);
  EXPECT_EQ(a.flown_gn_bits, b.flown_gn_bits);
  EXPECT_EQ(a.plan.served_gn, b.plan.served_gn);
  EXPECT_TRUE(b.replans.empty());

  std::vector<std::string> on = base;
  on.push_back("planner.replan_every_slots=7");
  const RunRecord c = run(scenarios::load_default_scenario(on));
  const RunRecord d = run(scenarios::load_default_scenario(on));
  ASSERT_FALSE(c.replans.empty());
  EXPECT_EQ(c.trace.position_m, d.trace.position_m);
  EXPECT_EQ(c.flown_gn_bits, d.flown_gn_bits);
  EXPECT_EQ(c.plan.served_gn, d.plan.served_gn);
  ASSERT_EQ(c.replans.size(), d.replans.size());
  for (std::size_t j = 0; j < c.replans.size(); ++j) {
    EXPECT_EQ(c.replans[j].served_gn, d.replans[j].served_gn);
    EXPECT_EQ(c.replans[j].energy_left_j, d.replans[j].energy_left_j);
  }
  // The flown slots of each replan are those flown: its schedule agrees with the final one
  // before the next replan.
  for (std::size_t j = 0; j + 1 < c.replans.size(); ++j) {
    for (int n = 0; n < c.replans[j + 1].first_slot; ++n) {
      EXPECT_EQ(c.replans[j].served_gn[static_cast<std::size_t>(n)],
                c.plan.served_gn[static_cast<std::size_t>(n)]);
    }
  }
}

TEST(ReplanRun, LogHasOneRowPerReplanUnderPlanReplans) {
  const fs::path dir = temp_dir("replan_log");
  const RunRecord r = run(scenarios::load_default_scenario(
      {"planner.algorithm=circle",
       "ground_nodes.positions_m=[[150, 20], [-120, 140], [40, -230], [200, -100]]",
       "uav.battery_wh=10", "physics.engine=kinematic", "physics.step_s=0.01",
       "physics.log_rate_hz=10", "render.enabled=false", "planner.replan_every_slots=12"}));
  const std::size_t n = r.plan.position_m.size();
  const std::size_t k = r.gn_world_m.size();
  ASSERT_EQ(r.replans.size(), (n - 1) / 12);
  write_run_log(dir / "run.h5", r);
  const H5Reader rd(dir / "run.h5");
  const std::size_t count = r.replans.size();
  EXPECT_EQ(rd.dims(L::replans::first_slot.path()), std::vector<std::uint64_t>{count});
  EXPECT_EQ(rd.dims(L::replans::delivered_bits.path()), (std::vector<std::uint64_t>{count, k}));
  EXPECT_EQ(rd.dims(L::replans::served_gn.path()), (std::vector<std::uint64_t>{count, n}));
  const std::vector<std::int32_t> first = rd.read_int(L::replans::first_slot.path());
  for (std::size_t j = 0; j < count; ++j) EXPECT_EQ(first[j], static_cast<int>(12 * (j + 1)));
  EXPECT_EQ(rd.attr_int(L::replans_attr::every_slots.path(),
                        std::string(L::replans_attr::every_slots.name)),
            12);
  EXPECT_EQ(rd.attr_string(L::replans::scale.path(), "units"), "1");
  EXPECT_EQ(rd.read_int(L::plan::served_gn.path()),
            std::vector<std::int32_t>(r.plan.served_gn.begin(), r.plan.served_gn.end()));
  // Every entry of the layout that is in the log, and nothing the layout lacks.
  for (const L::Entry* e : L::entries()) {
    if (e->presence != L::Presence::replans) continue;
    const std::string object(e->object);
    EXPECT_TRUE(e->is_attribute() ? rd.has_attr(object, std::string(e->name)) : rd.exists(object))
        << e->key;
  }
  EXPECT_NE(describe_log(dir / "run.h5").find(L::replans::scale.path()), std::string::npos);
  EXPECT_NE(summary_text(r).find("replans"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ReplanRun, ASessionFlownSlotBySlotRefusesReplanning) {
  EXPECT_THROW(FlightSession(scenarios::load_default_scenario({"planner.replan_every_slots=5"})),
               scenarios::ScenarioError);
}

}  // namespace
}  // namespace skyrelay::cosim
