// Physics vs the analytic power models: the claims docs/VALIDATION.md (section 2) makes, with the
// first-principles physics (physics.power: bemt) unless a test says otherwise.

#include "skyrelay/cosim/validation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/planner/power.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

const char* const kVehicles[] = {"at4130", "mn505s", "zeng2019"};

// Short holds keep the suite fast (also under ASan): 8 s of flight, the last 4 s averaged.
SpeedSweepOptions short_sweep(double drag_area_scale = 1.0) {
  SpeedSweepOptions o;
  o.hold_s = 8.0;
  o.average_s = 4.0;
  o.drag_area_scale = drag_area_scale;
  return o;
}

bool finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

class Validation : public ::testing::Test {
 protected:
  struct Cache {
    std::vector<ManoeuvreResult> manoeuvres;
    std::vector<SpeedSweep> sweeps;  // kVehicles order
  };
  static void SetUpTestSuite() {
    cache_ = new Cache;
    const scenarios::Scenario base = scenarios::load_default_scenario({"planner.algorithm=hover"});
    cache_->manoeuvres = validate(canonical_manoeuvres(base));
    std::cout << validation_table(cache_->manoeuvres);
    for (const char* v : kVehicles) {
      cache_->sweeps.push_back(speed_sweep(sweep_scenario(base, v), short_sweep()));
      std::cout << speed_sweep_table(cache_->sweeps.back());
    }
  }
  static void TearDownTestSuite() {
    delete cache_;
    cache_ = nullptr;
  }
  static const std::vector<ManoeuvreResult>& manoeuvres() { return cache_->manoeuvres; }
  static const std::vector<SpeedSweep>& sweeps() { return cache_->sweeps; }
  static const ManoeuvreResult& manoeuvre(const std::string& name) {
    for (const auto& r : manoeuvres()) {
      if (r.name == name) return r;
    }
    throw std::runtime_error("no manoeuvre " + name);
  }

 private:
  static Cache* cache_;
};
Validation::Cache* Validation::cache_ = nullptr;

TEST_F(Validation, ClimbCostsAtLeastHalfItsPotentialEnergyAboveHover) {
  // Momentum theory: climbing at V_c, P = T (V_c / 2 + sqrt(V_c^2 / 4 + v_h^2)) >= P_h + T V_c / 2
  // (the faster stream through the disc lowers the induced velocity), so the energy above
  // hovering is at least m g dh / 2 and reaches m g dh only for V_c >> v_h. The motors' losses
  // only add to it.
  const ManoeuvreResult& climb = manoeuvre("climb_descent");
  const ManoeuvreResult& hover = manoeuvre("hover_fdr_an12");  // same vehicle, payload, wind
  ASSERT_GT(climb.climb_window_s, 20.0);
  const double hover_w = hover.energy_physics_j / hover.flown_s;
  const double above_j = climb.climb_energy_physics_j - hover_w * climb.climb_window_s;
  const double shaft_above_j =
      climb.climb_shaft_energy_j - hover.mean_shaft_power_w * climb.climb_window_s;
  const double mgh_j = climb.mass_kg * 9.8 * climb.climb_height_m;
  std::cout << "climb 50 m at 2 m/s: electrical energy above hover " << above_j
            << " J = " << above_j / mgh_j << " m g dh; shaft " << shaft_above_j / mgh_j
            << " m g dh\n";
  EXPECT_GE(above_j, 0.5 * mgh_j);
  EXPECT_GE(shaft_above_j, 0.5 * mgh_j);
}

TEST_F(Validation, MoreDragAreaNeverLowersLevelFlightPower) {
  // A larger parasite drag area is a purely dissipative force. (Wind is not: a rotor in
  // edgewise flow needs less induced power, so hovering in 5-10 m/s wind costs less than in
  // still air, see hover_wind_*.)
  const scenarios::Scenario base = scenarios::load_default_scenario({"planner.algorithm=hover"});
  for (std::size_t k = 0; k < std::size(kVehicles); ++k) {
    SpeedSweepOptions o = short_sweep(2.0);
    // Not 20 m/s: with twice the drag, the wind stepping from 0 to 20 m/s at t = 0 tips
    // zeng2019 over and drives the mn505s pack to its cut-off voltage.
    o.speeds_mps = {5.0, 10.0, 15.0};
    const SpeedSweep dragged = speed_sweep(sweep_scenario(base, kVehicles[k]), o);
    const SpeedSweep& ref = sweeps()[k];
    for (std::size_t i = 0; i < o.speeds_mps.size(); ++i) {
      const auto j = static_cast<std::size_t>(o.speeds_mps[i]);
      ASSERT_EQ(ref.speed_mps[j], o.speeds_mps[i]);
      EXPECT_GT(dragged.power_physics_w[i], ref.power_physics_w[j])
          << kVehicles[k] << " at " << o.speeds_mps[i] << " m/s";
    }
  }
}

TEST_F(Validation, LevelFlightPowerHasItsMinimumBetween5And15MetresPerSecond) {
  for (const SpeedSweep& s : sweeps()) {
    const auto it = std::min_element(s.power_physics_w.begin(), s.power_physics_w.end());
    const double v_min = s.speed_mps[static_cast<std::size_t>(it - s.power_physics_w.begin())];
    std::cout << s.vehicle << ": minimum " << *it << " W at " << v_min << " m/s (hover "
              << s.power_physics_w.front() << " W)\n";
    EXPECT_GE(v_min, 5.0) << s.vehicle;
    EXPECT_LE(v_min, 15.0) << s.vehicle;
  }
}

TEST_F(Validation, HoverShaftPowerAboveIdealMomentumPower) {
  for (const SpeedSweep& s : sweeps()) {
    ASSERT_EQ(s.speed_mps.front(), 0.0);
    const double shaft = s.shaft_power_physics_w.front();
    const double ideal = s.momentum_ideal_power_w.front();
    std::cout << s.vehicle << ": hover figure of merit " << ideal / shaft << "\n";
    EXPECT_GE(shaft, ideal) << s.vehicle;
    // And the ideal power is what momentum theory gives for the weight on four equal rotors.
    const double t_n = s.mass_kg * s.gravity_mps2 / 4.0;
    EXPECT_NEAR(
        ideal,
        4.0 * std::pow(t_n, 1.5) / std::sqrt(2.0 * s.air_density_kgpm3 * s.rotor_disc_area_m2),
        0.01 * ideal)
        << s.vehicle;
  }
}

TEST_F(Validation, Zeng2019ShaftPowerWithin15PercentOfZengAtTheFlownTipSpeed) {
  // Zeng's P(V) holds the tip speed at 120 m/s (a helicopter's governed rotor); a fixed-pitch
  // multirotor slows its rotors in forward flight (translational lift), and the profile power
  // falls as U_tip^3. Evaluated at the rotor speed flown, Zeng's model must hold at every speed;
  // at its stated constant U_tip it holds in hover (where the rotor flies 120 m/s by design).
  const SpeedSweep& z = sweeps()[2];
  ASSERT_EQ(z.vehicle, "zeng2019");
  ASSERT_EQ(z.speed_mps.size(), 21u);
  const planner::ZengParams stated;  // Zeng's Table I = the zeng2019 file's zeng block
  for (std::size_t i = 0; i < z.speed_mps.size(); ++i) {
    planner::ZengParams flown = stated;
    flown.tip_speed_mps = z.rotor_speed_radps[i] * std::sqrt(z.rotor_disc_area_m2 / kPi);
    const double p_flown = planner::zeng_power_w(flown, z.speed_mps[i]);
    const double p_stated = planner::zeng_power_w(stated, z.speed_mps[i]);
    std::cout << z.speed_mps[i] << " m/s: shaft " << z.shaft_power_physics_w[i] << " W, Zeng "
              << p_stated << " W at U_tip 120 m/s, " << p_flown << " W at the flown "
              << flown.tip_speed_mps << " m/s\n";
    EXPECT_NEAR(z.shaft_power_physics_w[i] / p_flown, 1.0, 0.15) << z.speed_mps[i] << " m/s";
    if (i == 0) {
      EXPECT_NEAR(z.shaft_power_physics_w[i] / p_stated, 1.0, 0.15);
    }
  }
}

TEST_F(Validation, NoFlightCrashesOrWritesNonFiniteResults) {
  ASSERT_EQ(manoeuvres().size(), 15u);
  for (const auto& r : manoeuvres()) {
    EXPECT_NE(r.outcome, physics::FlightOutcome::crashed) << r.name;
    EXPECT_EQ(r.power_source, "bemt") << r.name;
    for (double x : {r.energy_physics_j, r.energy_paper_j, r.energy_kinematic_j, r.energy_zeng_j,
                     r.tracking_rms_m, r.flown_s, r.climb_energy_physics_j}) {
      EXPECT_TRUE(std::isfinite(x)) << r.name;
    }
    EXPECT_TRUE(finite(r.slot_energy_physics_j)) << r.name;
    EXPECT_TRUE(finite(r.slot_energy_zeng_j)) << r.name;
    EXPECT_TRUE(finite(r.shaft_power_w)) << r.name;
    for (const auto& p : r.position_m) EXPECT_TRUE(p.allFinite()) << r.name;
  }
  for (const SpeedSweep& s : sweeps()) {
    for (int c : s.crashed) EXPECT_EQ(c, 0) << s.vehicle;
    EXPECT_TRUE(finite(s.power_physics_w) && finite(s.shaft_power_physics_w) &&
                finite(s.power_zeng_w) && finite(s.power_paper_w))
        << s.vehicle;
  }
}

TEST(ValidationTableFit, HoverMatchesThePaperModelWithinOnePercent) {
  // Like for like: with physics.power = table_fit the motors are the paper's Table I fit, so
  // hovering must draw what eq. (17) predicts (the paper adds the wind-drag weight D_w, the
  // physics balances the same drag sideways: a 1e-5 difference).
  const auto set = canonical_manoeuvres(
      scenarios::load_default_scenario({"planner.algorithm=hover", "physics.power=table_fit"}));
  int hovers = 0;
  for (Manoeuvre m : set) {
    if (m.name != "hover_ris_m1000" && m.name != "hover_fdr_an12") continue;
    m.q_world_m.resize(20, m.q_world_m.front());
    const ManoeuvreResult r = fly_manoeuvre(m);
    EXPECT_EQ(r.power_source, "table_fit");
    EXPECT_LT(std::abs(r.rel_error_paper), 0.01) << r.name << ": " << r.rel_error_paper;
    ++hovers;
  }
  EXPECT_EQ(hovers, 2);
}

TEST(ValidationStaticPower, PaperVehiclesAgainstTheirTableIFit) {
  // Not a match: the first-principles rotor, motor and ESC against the paper's measured fit,
  // reported. Bounded only against nonsense: finite, positive, not above the fit by more than
  // half where the motor is within its limits.
  const scenarios::Scenario base = scenarios::load_default_scenario({"planner.algorithm=hover"});
  for (const char* v : {"at4130", "mn505s"}) {
    const StaticPowerComparison c =
        static_power_comparison(sweep_scenario(base, v), {2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0});
    std::cout << static_power_table(c);
    for (std::size_t i = 0; i < c.weight_kg.size(); ++i) {
      EXPECT_TRUE(std::isfinite(c.power_physics_w[i])) << v;
      EXPECT_GT(c.power_physics_w[i], 0.0) << v;
      if (!c.saturated[i]) {
        EXPECT_LT(c.power_physics_w[i], 1.5 * c.power_fit_w[i]) << v;
      }
    }
  }
}

TEST(ValidationPaths, WaypointsStopAtVerticesAndCloseTheLoop) {
  const auto q = waypoints_along({{0, 0}, {100, 0}, {0, 0}}, {1}, 10.0, 2.0, 100.0, 1.0);
  ASSERT_GE(q.size(), 20u);
  EXPECT_EQ(q.front(), q.back());
  double max_x = 0.0, max_step = 0.0;
  for (std::size_t i = 1; i < q.size(); ++i) {
    max_x = std::max(max_x, q[i].x());
    max_step = std::max(max_step, (q[i] - q[i - 1]).norm());
  }
  EXPECT_NEAR(max_x, 100.0, 1e-3);   // reaches the far vertex (to the 1 ms march)
  EXPECT_LE(max_step, 10.0 + 1e-9);  // never faster than the cruise speed
  // Accelerating at 2 m/s^2 from rest: 1 m after the first second, 4 m after two.
  EXPECT_NEAR(q[1].x(), 1.0, 0.01);
  EXPECT_NEAR(q[2].x(), 4.0, 0.01);
}

TEST(ValidationPaths, ClimbClimbsAtTheGivenSpeed) {
  const auto q =
      waypoints_along(std::vector<Eigen::Vector3d>{{0, 0, 100}, {0, 0, 150}}, {}, 2.0, 1.0, 1.0);
  double top = 0.0, max_rate = 0.0;
  for (std::size_t i = 1; i < q.size(); ++i) {
    top = std::max(top, q[i].z());
    max_rate = std::max(max_rate, q[i].z() - q[i - 1].z());
  }
  EXPECT_NEAR(top, 150.0, 1e-3);
  EXPECT_NEAR(max_rate, 2.0, 1e-6);
  EXPECT_EQ(q.front(), q.back());
}

TEST(BulletRun, TableFitPlannedHoverDrawsWhatThePaperModelPlanned) {
  // Like for like (Table I motors): the planned hover flown draws the planned energy within
  // 1 %. Short battery so the flight is short; the plan spends it to its 5 % reserve, below the
  // failsafe's critical level, so the failsafe is off (it would land from 100 m).
  for (const char* payload : {"payload.type=fdr", "payload.type=ris"}) {
    const RunRecord r = run(scenarios::load_default_scenario(
        {"planner.algorithm=hover", payload, "physics.power=table_fit", "uav.battery_wh=3",
         "physics.log_rate_hz=10", "physics.battery_failsafe=none"}));
    EXPECT_EQ(r.engine, "bullet");
    EXPECT_TRUE(r.rigid_body);
    EXPECT_LT(r.battery_depleted_at_s, 0.0) << payload;
    EXPECT_NEAR(r.flown_energy_j / r.plan.summary.energy_j, 1.0, 0.01) << payload;
    EXPECT_EQ(r.trace.attitude_wxyz.size(), r.trace.time_s.size());
    double sum_thrust = 0.0;
    for (double t : r.trace.motor_thrust_n[r.trace.time_s.size() / 2]) sum_thrust += t;
    EXPECT_GT(sum_thrust, 30.0);  // ~ m g at hover
  }
}

TEST(BulletRun, BemtPlannedFdrHoverCompletesWithinItsBattery) {
  // The FDR hover plan (priced with the paper's fit, which over-estimates the AT4130 rig) is
  // flown to the end by the bemt physics. 10 Wh: a 12S pack of 0.2 Ah (35C at hover); at 5 Wh
  // the pack sags close to its cut-off and delivers too little for the paper-priced plan.
  const RunRecord r =
      run(scenarios::load_default_scenario({"planner.algorithm=hover", "payload.type=fdr",
                                            "uav.battery_wh=10", "physics.log_rate_hz=10"}));
  EXPECT_EQ(r.power_source, "bemt");
  EXPECT_EQ(r.outcome, physics::FlightOutcome::completed);
  EXPECT_LE(r.flown_energy_j, r.battery_j);
  EXPECT_GT(r.flown_energy_j, 0.0);
}

TEST(BulletRun, SameScenarioSameBits) {
  const auto s =
      scenarios::load_default_scenario({"planner.algorithm=hover", "environment.turbulence=true",
                                        "physics.log_rate_hz=10", "uav.battery_wh=10"});
  const RunRecord a = run(s), b = run(s);
  EXPECT_EQ(a.trace.position_m, b.trace.position_m);
  EXPECT_EQ(a.trace.motor_power_w, b.trace.motor_power_w);
  EXPECT_EQ(a.trace.shaft_power_w, b.trace.shaft_power_w);
  EXPECT_EQ(a.flown_energy_j, b.flown_energy_j);
}

}  // namespace
}  // namespace skyrelay::cosim
