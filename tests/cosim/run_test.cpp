#include "skyrelay/cosim/run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "../common/temp_dir.hpp"
#include "skyrelay/cosim/flight.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/log_layout.hpp"
#include "skyrelay/planner/sca.hpp"
#include "skyrelay/radio/link.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
namespace L = run_log;

// Priced by the paper's model, whose slot counts the tests below know by hand.
scenarios::Scenario small_scenario() {
  // Coarse steps keep the test fast; they divide the slot as the loop requires.
  return scenarios::load_default_scenario({"planner.algorithm=hover", "physics.engine=kinematic",
                                           "physics.step_s=0.01", "physics.log_rate_hz=10",
                                           "planner.power_model=paper",
                                           "planner.energy_reserve_fraction=0.05"});
}

using skyrelay::testing::temp_dir;

// Long work reports how far it is where it polls for cancellation: the planner its slot
// counts and outer iterations, the flight its simulated seconds, in order, up to the end.
TEST(Run, ProgressIsReportedForPlanningAndFlightInOrder) {
  const scenarios::Scenario s = scenarios::load_default_scenario(
      {"physics.engine=kinematic", "physics.step_s=0.01", "physics.log_rate_hz=10",
       "planner.algorithm=alg1", "ground_nodes.count=3", "area.side_m=300",
       "planner.outer_iterations=2", "planner.n_search=exhaustive", "uav.battery_wh=10"});
  std::vector<std::pair<std::string, Progress>> seen;
  const RunRecord r = run(s, {}, [&](const Progress& p) { seen.emplace_back(p.stage, p); });
  ASSERT_FALSE(seen.empty());
  bool planned = false, outer = false;
  double flown_s = -1.0;
  for (const auto& [stage, p] : seen) {
    if (stage == "planning") {
      planned = true;
      EXPECT_GT(p.total, 0.0);     // exhaustive: every N in [N_min, N_max] is known in advance
      EXPECT_LE(p.done, p.total);  // with planner threads, the last report counts them all
    } else if (stage.rfind("planning: Algorithm 1", 0) == 0) {
      outer = true;
      EXPECT_EQ(p.total, 2.0);
    } else {
      ASSERT_EQ(stage, "flying");
      EXPECT_GT(p.done, flown_s);  // simulated time only moves forward
      flown_s = p.done;
      EXPECT_NEAR(p.total, r.plan.summary.slots * s.planner.slot_s, 1e-9);
      EXPECT_EQ(p.unit, "s");
    }
  }
  EXPECT_TRUE(planned && outer);
  EXPECT_GT(flown_s, r.plan.summary.slots * s.planner.slot_s - 1.5);  // polled every second
  EXPECT_EQ(seen.back().first, "flying");
}

TEST(Run, HoverFlightDeliversExactlyThePlannedBits) {
  const RunRecord r = run(small_scenario());
  ASSERT_EQ(r.flown_gn_bits.size(), r.plan.gn_bits.size());
  for (Eigen::Index k = 0; k < r.plan.gn_bits.size(); ++k) {
    EXPECT_NEAR(r.flown_gn_bits[k], r.plan.gn_bits[k], 1e-9 * (1.0 + r.plan.gn_bits[k])) << k;
  }
  EXPECT_NEAR(r.flown_energy_j, r.plan.summary.energy_j, 1e-6 * r.plan.summary.energy_j);
  EXPECT_NEAR(r.flight_time_s, r.plan.summary.slots * r.plan.slot_s, 1e-9);
  EXPECT_LE(r.flown_energy_j, r.battery_j);
}

TEST(Run, DefaultScenarioIsFig5SettingWith223SlotsOr212AfterTheReserveUnderThePapersModel) {
  scenarios::Scenario s = small_scenario();
  const RunRecord r = run(s);
  EXPECT_EQ(r.payload, "fdr");
  EXPECT_EQ(r.gn_world_m.size(), 10u);
  EXPECT_EQ(r.plan.summary.slots, 212);  // 0.95 x 162 kJ / 725.65 W
  s.planner.energy_reserve_fraction = 0.0;
  EXPECT_EQ(run(s).plan.summary.slots, 223);  // 162 kJ / 725.65 W, Table I
  // By default the plan is priced for the vehicle that flies: the AT4130 hovers on less than
  // the paper's Table I power, so the same pack holds more slots.
  const RunRecord own = run(scenarios::load_default_scenario(
      {"planner.algorithm=hover", "physics.engine=kinematic", "physics.step_s=0.01",
       "physics.log_rate_hz=10"}));
  EXPECT_GT(own.plan.summary.slots, 223);
  EXPECT_EQ(own.plan.summary.slots, own.plan.summary.max_slots);
}

TEST(Run, StepThatDoesNotDivideTheSlotIsRejected) {
  EXPECT_THROW(
      run(scenarios::load_default_scenario({"planner.algorithm=hover", "physics.step_s=0.3"})),
      scenarios::ScenarioError);
  // The controller must update on whole steps too.
  EXPECT_THROW(
      run(scenarios::load_default_scenario({"planner.algorithm=hover", "physics.step_s=0.01"})),
      scenarios::ScenarioError);
}

TEST(Run, KinematicPlaybackMovesInStraightLinesBetweenWaypoints) {
  planner::Plan plan;
  plan.slot_s = 2.0;
  plan.position_m = {{0, 0, 100}, {10, 0, 100}, {10, 20, 100}, {0, 0, 100}};
  plan.slot_power_w = {100, 200, 300, 400};
  const FlightSample a = KinematicFlight::sample_at(plan, 1.0);  // slot 0: q[3] -> q[0], at rest
  EXPECT_TRUE(a.p_world_m.isApprox(Eigen::Vector3d(0, 0, 100)));
  const FlightSample b = KinematicFlight::sample_at(plan, 3.0);  // slot 1, halfway q[0] -> q[1]
  EXPECT_TRUE(b.p_world_m.isApprox(Eigen::Vector3d(5, 0, 100)));
  EXPECT_TRUE(b.v_world_mps.isApprox(Eigen::Vector3d(5, 0, 0)));
  EXPECT_DOUBLE_EQ(b.power_w, 200.0);
  KinematicFlight f(plan, 0.5);
  for (int i = 0; i < 16; ++i) f.step();
  EXPECT_NEAR(f.state().energy_j, (100 + 200 + 300 + 400) * 2.0, 1e-9);
}

TEST(Run, LogHoldsTheRequiredDatasetsWithUnits) {
  const fs::path dir = temp_dir("run_log");
  const RunRecord r = run(small_scenario());
  write_run_log(dir / "run.h5", r);
  const H5Reader rd(dir / "run.h5");
  for (const std::string& path : std::vector<std::string>{
           L::scenario::gn_position_m.path(), L::scenario::bs_position_m.path(),
           L::plan::position_m.path(), L::plan::served_gn.path(), L::plan::slot_power_w.path(),
           L::plan::slot_rate_bps.path(), L::plan::gn_bits.path(), L::sim::time_s.path(),
           L::sim::position_m.path(), L::sim::velocity_mps.path(), L::sim::power_w.path(),
           L::sim::energy_j.path(), L::radio::served_gn.path(), L::radio::snr_db.path(),
           L::radio::rate_bps.path(), L::radio::gn_bits.path()}) {
    ASSERT_TRUE(rd.exists(path)) << path;
    EXPECT_TRUE(rd.has_attr(path, "units")) << path;
  }
  EXPECT_EQ(rd.dims(L::scenario::gn_position_m.path()), (std::vector<std::uint64_t>{10, 3}));
  EXPECT_EQ(rd.dims(L::plan::position_m.path()), (std::vector<std::uint64_t>{212, 3}));
  EXPECT_EQ(rd.attr_int("/plan", "slots"), 212);
  EXPECT_EQ(rd.attr_string("/plan", "algorithm"), "hover");
  EXPECT_DOUBLE_EQ(rd.attr_double("/plan", "r_min_bits"), r.plan.summary.r_min_bits);
  EXPECT_DOUBLE_EQ(rd.attr_double("/radio", "r_min_bits"), r.flown_r_min_bits);
  EXPECT_EQ(rd.attr_int("/", "seed"), 1);
  EXPECT_NE(rd.attr_string("/", "scenario").find("payload:"), std::string::npos);
  // 212 s at 10 Hz plus the touch-down sample.
  EXPECT_EQ(rd.dims(L::sim::time_s.path()), (std::vector<std::uint64_t>{2121}));
  const std::vector<double> bits = rd.read_double(L::radio::gn_bits.path());
  EXPECT_NEAR(*std::min_element(bits.begin(), bits.end()), r.flown_r_min_bits, 1e-6);
  const std::string text = describe_log(dir / "run.h5");
  EXPECT_NE(text.find(L::sim::position_m.path()), std::string::npos) << text;
  EXPECT_NE(text.find("Mbit"), std::string::npos) << text;
  fs::remove_all(dir);
}

TEST(Run, Alg1PlanReadBackFromTheLogMeetsEveryConstraint) {
  // Algorithm 1 on the default layout with a smaller battery (a short test): the logged
  // trajectory and schedule, re-checked with the true models, satisfy C1 (closure), C2
  // (v <= v_max), C4 (energy <= battery by the analytic model), C6 (inside the area) and C7
  // (SNR >= threshold in every served slot), and give back the logged r_min.
  const fs::path dir = temp_dir("run_alg1");
  const scenarios::Scenario sc = scenarios::load_default_scenario(
      {"physics.engine=kinematic", "physics.step_s=0.01", "physics.log_rate_hz=10",
       "planner.algorithm=alg1", "uav.battery_wh=40", "planner.outer_iterations=4",
       "planner.inner_iterations=8"});
  const RunRecord r = run(sc);
  write_run_log(dir / "run.h5", r);
  const H5Reader rd(dir / "run.h5");
  const std::vector<double> flat = rd.read_double(L::plan::position_m.path());
  const std::vector<std::int32_t> served32 = rd.read_int(L::plan::served_gn.path());
  std::vector<Eigen::Vector3d> q;
  for (std::size_t i = 0; i + 2 < flat.size(); i += 3)
    q.emplace_back(flat[i], flat[i + 1], flat[i + 2]);
  const std::vector<int> served(served32.begin(), served32.end());
  ASSERT_EQ(q.size(), served.size());
  ASSERT_GT(q.size(), 2u);
  const planner::Problem pr = scenarios::planner_problem(sc);
  EXPECT_EQ(planner::trajectory_violation(pr, q, served), "");
  int served_slots = 0;
  for (std::size_t n = 0; n < q.size(); ++n) {
    if (served[n] < 0) continue;
    ++served_slots;
    const radio::LinkSample s = radio::evaluate(
        pr.link, pr.gn_world_m[static_cast<std::size_t>(served[n])], q[n], pr.bs_world_m);
    EXPECT_GE(s.snr, pr.link.params.snr_threshold) << "slot " << n;
  }
  EXPECT_GT(served_slots, 0);
  const double r_min = planner::true_r_min_bits(pr, q, served);
  EXPECT_GT(r_min, 0.0);
  EXPECT_NEAR(r_min, rd.attr_double("/plan", "r_min_bits"), 1e-6 * r_min);
  EXPECT_EQ(rd.attr_string("/plan", "algorithm"), "alg1");
  const std::vector<double> iters = rd.read_double(L::plan::iterations_r_min_bits.path());
  ASSERT_FALSE(iters.empty());
  for (std::size_t i = 1; i < iters.size(); ++i) EXPECT_GE(iters[i], iters[i - 1]);
  EXPECT_EQ(rd.dims(L::plan::n_sweep_slots.path()), rd.dims(L::plan::n_sweep_r_min_bits.path()));
  fs::remove_all(dir);
}

TEST(Run, SameScenarioSameBits) {
  const RunRecord a = run(small_scenario());
  const RunRecord b = run(small_scenario());
  EXPECT_EQ(a.trace.position_m, b.trace.position_m);
  EXPECT_EQ(a.trace.rate_bps, b.trace.rate_bps);
  EXPECT_EQ(a.flown_r_min_bits, b.flown_r_min_bits);
}

TEST(Run, RisScenarioOfTheIssueRuns) {
  const RunRecord r = run(scenarios::load_default_scenario(
      {"planner.algorithm=hover", "payload.type=ris", "payload.elements=1400",
       "radio.noise_power_dbm=-114", "physics.engine=kinematic", "physics.step_s=0.01",
       "physics.log_rate_hz=10", "planner.energy_reserve_fraction=0",
       "planner.power_model=paper"}));
  EXPECT_EQ(r.payload, "ris");
  EXPECT_EQ(r.plan.summary.slots, 174);  // 162 kJ / 930.74 W, Table I
  EXPECT_GT(r.flown_r_min_bits, 0.0);
  // The README's example as written (the defaults: the vehicle's own power, a Bullet flight)
  // runs and flies its plan within the pack.
  const RunRecord own = run(scenarios::load_default_scenario(
      {"payload.type=ris", "payload.elements=1400", "radio.noise_power_dbm=-114",
       "physics.log_rate_hz=10", "render.enabled=false"}));
  EXPECT_GT(own.flown_r_min_bits, 0.0);
  EXPECT_EQ(own.outcome, physics::FlightOutcome::completed);
}

// The issue's heavy case: 16 kg in 15 m/s of wind with a high drag coefficient. Holding altitude
// is possible (the AT4130 vehicle has thrust / weight 2 at cut-off), so the flight must hold it
// until it ends, and end as a battery cut-off or completed, never below the altitude it was
// given or as a crash. A vehicle that cannot hover is refused at load instead (scenario tests).
// Planned with the paper's model it is refused before planning: at ~2.4 kW the pack sags to its
// cut-off after about 13 kJ, far less than the model's budget. The physics model plans for that.
TEST(Run, HeavyVehicleInStrongWindHoldsAltitudeUntilItsBatteryEnds) {
  const std::vector<std::string> heavy = {"uav.mass_kg=16", "planner.algorithm=circle",
                                          "environment.wind_speed_mps=15",
                                          "uav.drag_coefficient=0.4", "render.enabled=false"};
  try {
    std::vector<std::string> paper_planned = heavy;
    paper_planned.push_back("planner.power_model=paper");
    (void)run(scenarios::load_default_scenario(paper_planned));
    ADD_FAILURE() << "the paper's model was not refused";
  } catch (const scenarios::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("planner.power_model: paper"), std::string::npos)
        << e.what();
  }
  std::vector<std::string> physics_planned = heavy;
  physics_planned.push_back("planner.power_model=physics");
  const RunRecord r = run(scenarios::load_default_scenario(physics_planned));
  EXPECT_NE(r.outcome, physics::FlightOutcome::crashed);
  EXPECT_NE(r.outcome, physics::FlightOutcome::flying);
  double z_min = 1e300;
  for (const Eigen::Vector3d& p : r.trace.position_m) z_min = std::min(z_min, p.z());
  EXPECT_GT(z_min, r.altitude_m - 1.0);
}

// A given plan is checked like the planner's before anything flies: one that needs 90 m/s in a
// slot is bad input naming the slot, not a flight that ends early.
TEST(Run, AGivenPlanOutsideTheVehiclesLimitsIsRefusedBeforeItFliesNamingTheSlot) {
  const scenarios::Scenario s = small_scenario();
  planner::Plan p = run(s).plan;
  p.position_m[10].x() += 90.0;
  try {
    (void)fly_plan(s, p);
    ADD_FAILURE() << "flown";
  } catch (const scenarios::ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("slot 10: speed"), std::string::npos) << what;
    EXPECT_NE(what.find("by "), std::string::npos) << what;
  }
}

// With mission.takeoff_landing the climb and the descent come out of the plan's budget, so the
// rigid body lands with the reserve left (it once ran out at 100 m against a 5 % reserve).
TEST(Run, TakeOffAndLandingAreInTheBudgetAndTheFlightLandsWithTheReserveLeft) {
#if defined(__SANITIZE_ADDRESS__)
  const int layouts = 1;
#else
  const int layouts = 3;
#endif
  for (int seed = 1; seed <= layouts; ++seed) {
    const scenarios::Scenario s = scenarios::load_default_scenario(
        {"seed=" + std::to_string(seed), "uav.battery_wh=20", "mission.takeoff_landing=true",
         "physics.log_rate_hz=5", "render.enabled=false"});
    const RunRecord r = run(s);
    EXPECT_EQ(r.outcome, physics::FlightOutcome::completed) << seed;
    EXPECT_GT(r.takeoff_landing_budget_j, 0.0);
    EXPECT_NEAR(r.takeoff_landing_energy_j, r.takeoff_landing_budget_j,
                0.1 * r.takeoff_landing_budget_j)
        << seed;
    const double reserve_j = s.planner.energy_reserve_fraction * r.usable_j;
    // What is left is the reserve, less what the analytic pricing misses (within 2 % of the pack).
    EXPECT_GE(r.usable_j - r.flown_energy_j, reserve_j - 0.02 * r.usable_j)
        << seed << ": flown " << r.flown_energy_j << " J of " << r.usable_j << " J usable";
  }
}

}  // namespace
}  // namespace skyrelay::cosim
