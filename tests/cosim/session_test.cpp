// FlightSession: a flight decided slot by slot flies as run() flies a whole plan.

#include "skyrelay/cosim/session.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "skyrelay/cosim/run.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

// A 10 Wh battery keeps the hover flight to about 50 slots; -100 dBm puts every GN in reach.
// Priced by the paper's model: a kinematic session that decides slot by slot cannot price the
// physics model's acceleration at a waypoint before it knows the next one.
scenarios::Scenario scenario(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets{"planner.algorithm=hover", "uav.battery_wh=10",
                                "radio.noise_power_dbm=-100", "planner.power_model=paper"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return scenarios::load_default_scenario(sets);
}

RunRecord fly_slot_by_slot(const scenarios::Scenario& s, const planner::Plan& plan) {
  FlightSession session(s);
  for (std::size_t n = 0; n < plan.position_m.size(); ++n) {
    EXPECT_TRUE(session.fly_slot(plan.position_m[n], plan.served_gn[n])) << n;
  }
  return session.finish();
}

void expect_same_flight(const RunRecord& a, const RunRecord& b) {
  EXPECT_EQ(a.flown_gn_bits, b.flown_gn_bits);
  EXPECT_EQ(a.flown_energy_j, b.flown_energy_j);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.trace.time_s, b.trace.time_s);
  EXPECT_EQ(a.trace.position_m, b.trace.position_m);
  EXPECT_EQ(a.trace.energy_j, b.trace.energy_j);
  EXPECT_EQ(a.trace.snr_db.size(), b.trace.snr_db.size());
  EXPECT_EQ(a.slot_energy_flown_j, b.slot_energy_flown_j);
  EXPECT_EQ(a.outcome, b.outcome);
}

TEST(FlightSession, HoverPlanSlotBySlotIsTheRigidBodyRunBitForBit) {
  const scenarios::Scenario s = scenario();
  const RunRecord whole = run(s);
  ASSERT_GT(whole.flown_r_min_bits, 0.0);
  ASSERT_TRUE(whole.rigid_body);
  const RunRecord slots = fly_slot_by_slot(s, whole.plan);
  expect_same_flight(slots, whole);
  EXPECT_EQ(slots.plan.slot_power_w, whole.plan.slot_power_w);
  EXPECT_EQ(slots.plan.gn_bits, whole.plan.gn_bits);
  EXPECT_EQ(slots.outcome, physics::FlightOutcome::completed);
}

TEST(FlightSession, MovingPlanPlayedBackSlotBySlotIsTheKinematicRunBitForBit) {
  const scenarios::Scenario s = scenario(
      {"physics.engine=kinematic", "planner.algorithm=spiral", "planner.schedule=benchmark"});
  const RunRecord whole = run(s);
  ASSERT_GT(whole.plan.slot_speed_mps[5], 0.0);  // it moves
  const RunRecord slots = fly_slot_by_slot(s, whole.plan);
  expect_same_flight(slots, whole);
  EXPECT_EQ(slots.plan.slot_speed_mps, whole.plan.slot_speed_mps);
}

TEST(FlightSession, RigidBodyStopsAtEachWaypointAndTakesLongerForLongMoves) {
  const scenarios::Scenario s = scenario();
  FlightSession session(s);
  const Eigen::Vector3d target = session.start_world_m() + Eigen::Vector3d(15.0, 0.0, 0.0);
  ASSERT_TRUE(session.fly_slot(target, 0));
  const FlightSample& f = session.state();
  // A rest-to-rest move of 15 m within the 4 m/s^2 reference limit takes several slots' time.
  EXPECT_GT(f.t_s, 2.0 * s.planner.slot_s);
  EXPECT_LT((f.p_world_m - target).norm(), 0.5);
  EXPECT_LT(f.v_world_mps.norm(), 0.5);
  EXPECT_GT(session.gn_bits()[0], 0.0);
  EXPECT_EQ(session.gn_bits()[1], 0.0);
}

TEST(FlightSession, PlaybackEndsWhenTheEnergyReachesTheBattery) {
  FlightSession session(scenario({"physics.engine=kinematic"}));
  const Eigen::Vector3d q = session.start_world_m();
  int slots = 0;
  while (session.fly_slot(q, -1)) ++slots;
  EXPECT_TRUE(session.ended());
  EXPECT_EQ(session.outcome(), physics::FlightOutcome::battery_depleted);
  EXPECT_GE(session.state().energy_j, session.record().battery_j);
  EXPECT_LT(session.state().energy_j, session.record().battery_j + session.state().power_w * 0.01);
  EXPECT_GT(slots, 10);
  const RunRecord r = session.finish();
  EXPECT_EQ(r.outcome, physics::FlightOutcome::battery_depleted);
  EXPECT_GT(r.battery_depleted_at_s, 0.0);
}

TEST(FlightSession, RefusesUnknownGroundNodesAndTakeOff) {
  FlightSession session(scenario({"physics.engine=kinematic"}));
  EXPECT_THROW(session.fly_slot(session.start_world_m(), 10), std::invalid_argument);
  EXPECT_THROW(session.fly_slot(session.start_world_m(), -2), std::invalid_argument);
  EXPECT_THROW(FlightSession(scenario({"mission.takeoff_landing=true"})), scenarios::ScenarioError);
}

TEST(FlightSession, CancelStopsAFlight) {
  FlightSession session(scenario());
  int polls = 0;
  EXPECT_THROW(session.fly_slot(session.start_world_m(), 0, [&] { return ++polls > 0; }),
               Cancelled);
  EXPECT_GT(polls, 0);
}

}  // namespace
}  // namespace skyrelay::cosim
