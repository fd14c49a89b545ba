#include "skyrelay/planner/sca.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "planner_fixture.hpp"
#include "sca_model.hpp"
#include "skyrelay/common/rng.hpp"
#include "skyrelay/planner/trajectory.hpp"

namespace skyrelay::planner {
namespace {

void check_gradients(const Problem& pr, const ScaOptions& opt) {
  const Plan init = benchmark_plan(pr, Shape::rhombus, 24, ScheduleKind::optimal);
  const detail::ScaSubproblem sub(pr, init.position_m, init.served_gn, opt);
  const int n = sub.dimension(), m = sub.constraint_count();
  ASSERT_GT(n, 1);
  std::vector<double> lo, hi;
  sub.bounds(lo, hi);
  Rng rng(5);
  std::vector<double> x = sub.start();
  for (int i = 0; i + 1 < n; ++i)
    x[static_cast<std::size_t>(i)] =
        0.5 * rng.uniform(lo[static_cast<std::size_t>(i)], hi[static_cast<std::size_t>(i)]);
  std::vector<double> c(static_cast<std::size_t>(m)), jac(static_cast<std::size_t>(m * n));
  sub.constraints(x.data(), c.data(), jac.data());
  const double h = 1e-6;
  std::vector<double> cp(c.size()), cm(c.size());
  for (int j = 0; j < n; ++j) {
    std::vector<double> xp = x, xm = x;
    xp[static_cast<std::size_t>(j)] += h;
    xm[static_cast<std::size_t>(j)] -= h;
    sub.constraints(xp.data(), cp.data(), nullptr);
    sub.constraints(xm.data(), cm.data(), nullptr);
    for (int i = 0; i < m; ++i) {
      const double fd =
          (cp[static_cast<std::size_t>(i)] - cm[static_cast<std::size_t>(i)]) / (2 * h);
      const double an = jac[static_cast<std::size_t>(i * n + j)];
      EXPECT_NEAR(an, fd, 1e-5 * std::max(1.0, std::abs(fd))) << "row " << i << " var " << j;
    }
  }
  std::vector<double> g(static_cast<std::size_t>(n));
  sub.objective(x.data(), g.data());
  EXPECT_DOUBLE_EQ(g.back(), -1.0);
}

TEST(Sca, GradientsMatchFiniteDifferencesFdr) {
  for (RelayPowerBound rp : {RelayPowerBound::fixed, RelayPowerBound::tracking}) {
    ScaOptions opt;
    opt.control_points = 8;
    opt.relay_power = rp;
    check_gradients(testing::small_fdr_problem(), opt);
    opt.rate_bound = RateBound::high_snr;
    check_gradients(testing::small_fdr_problem(), opt);
  }
}

TEST(Sca, GradientsMatchFiniteDifferencesRis) {
  Problem pr = testing::small_fdr_problem();
  pr.link.payload = radio::Payload::ris;
  pr.link.params.noise_power_w = std::pow(10.0, -11.4) * 1e-3;  // -114 dBm
  pr.link.ris.elements = 1400;
  ScaOptions opt;
  opt.control_points = 8;
  check_gradients(pr, opt);
}

TEST(Sca, SurrogateIsTightAtTheCurrentPointAndBelowTheTruth) {
  const Problem pr = testing::small_fdr_problem();
  const Plan init = benchmark_plan(pr, Shape::circle, 24, ScheduleKind::optimal);
  for (RelayPowerBound rp : {RelayPowerBound::fixed, RelayPowerBound::tracking}) {
    ScaOptions opt;
    opt.softmin_sharpness = 1e4;
    opt.relay_power = rp;
    const detail::ScaSubproblem sub(pr, init.position_m, init.served_gn, opt);
    std::vector<double> x = sub.start();
    EXPECT_NEAR(sub.surrogate_bits(x.data()).minCoeff(), init.summary.r_min_bits,
                1e-3 * init.summary.r_min_bits);
    // Any move that keeps the validity rows (C7, P_u <= P_max): the surrogate stays below
    // the true bits (it is a global under-estimator there).
    Rng rng(11);
    std::vector<double> lo, hi;
    sub.bounds(lo, hi);
    int checked = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const double scale = trial % 2 == 0 ? 1.0 : 0.2;
      for (std::size_t i = 0; i + 1 < x.size(); ++i) x[i] = scale * rng.uniform(lo[i], hi[i]);
      const auto q = sub.positions(x.data());
      const Eigen::VectorXd sur = sub.surrogate_bits(x.data());
      Plan p = init;
      p.position_m = q;
      evaluate_plan(pr, p);
      std::vector<double> c(static_cast<std::size_t>(sub.constraint_count()));
      sub.constraints(x.data(), c.data(), nullptr);
      bool valid = true;
      for (int i = 0; i < sub.threshold_row_count(); ++i) {
        valid = valid && c[static_cast<std::size_t>(sub.threshold_row_begin() + i)] <= 0.0;
      }
      if (!valid) continue;
      ++checked;
      for (Eigen::Index k = 0; k < sur.size(); ++k) EXPECT_LE(sur[k], p.gn_bits[k] + 1e-6);
    }
    EXPECT_GT(checked, 20);
  }
}

TEST(Sca, GradientsMatchFiniteDifferencesKinematicEnergy) {
  // The kinematic energy row couples three slots (velocity and acceleration) and has a
  // drag term |v_rel| v_rel; a head wind keeps v_rel away from zero in some slots.
  Problem pr = testing::small_fdr_problem();
  pr.power.model = PowerModelKind::kinematic;
  pr.power.wind_speed_mps = 4.0;
  pr.power.wind_direction_rad = 0.7;
  ScaOptions opt;
  opt.control_points = 8;
  check_gradients(pr, opt);
}

TEST(Sca, GradientsMatchFiniteDifferencesZengEnergy) {
  // Zeng's P(V) falls and then rises; the rhombus flies through both parts.
  ScaOptions opt;
  opt.control_points = 8;
  check_gradients(testing::small_zeng_problem(), opt);
  Problem slow = testing::small_zeng_problem();
  slow.power.zeng.weight_n = 32.79;  // the FDR UAV's weight: every speed below hover power
  slow.power.max_speed_mps = 62.0 / 3.6;
  slow.power.battery_j = 30.0 * slot_power_w(slow.power, 0.0, 1e-3);
  check_gradients(slow, opt);
}

TEST(Sca, ZengEnergyRowIsTheZengEnergyOfTheMove) {
  const Problem pr = testing::small_zeng_problem();
  const Plan init = benchmark_plan(pr, Shape::spiral, 20, ScheduleKind::optimal);
  ScaOptions opt;
  opt.control_points = 8;
  const detail::ScaSubproblem sub(pr, init.position_m, init.served_gn, opt);
  std::vector<double> x = sub.start();
  for (std::size_t i = 0; i + 1 < x.size(); ++i) x[i] = (i % 3 == 0 ? 1e-2 : -5e-3);
  std::vector<double> c(static_cast<std::size_t>(sub.constraint_count()));
  sub.constraints(x.data(), c.data(), nullptr);
  const auto q = sub.positions(x.data());
  double e_j = 0.0;
  for (double v : slot_speeds_mps(q, pr.power.slot_s)) {
    e_j += slot_power_w(pr.power, v, 0.0) * pr.power.slot_s;
  }
  const double served = static_cast<double>(
      std::count_if(init.served_gn.begin(), init.served_gn.end(), [](int k) { return k >= 0; }));
  e_j += pr.power.relay_power_factor * pr.link.fdr.relay_max_power_w * pr.power.slot_s * served;
  // Row = E / B_c - 1 + margin; the speed smoothing sqrt(d^2 + eps^2) moves it slightly.
  const double row = c[static_cast<std::size_t>(pr.gn_world_m.size())];
  EXPECT_NEAR(row, e_j / pr.power.battery_j - 1.0, 1e-6);
}

TEST(Sca, ZengPowerModelStepsStayWithinTheZengBattery) {
  const Problem pr = testing::small_zeng_problem();
  const Plan init = benchmark_plan(pr, Shape::spiral, 20, ScheduleKind::optimal);
  ASSERT_EQ(trajectory_violation(pr, init.position_m, init.served_gn), "");
  // The spiral is battery-exact under Zeng's model: the energy row binds.
  ASSERT_GT(init.summary.energy_j, 0.99 * pr.power.battery_j);
  const ScaResult r = sca_trajectory(pr, init.position_m, init.served_gn, 10, ScaOptions{});
  EXPECT_GE(r.r_min_bits, init.summary.r_min_bits);
  EXPECT_GT(r.steps, 0);
  EXPECT_EQ(trajectory_violation(pr, r.position_m, init.served_gn), "");
  Plan p = init;
  p.position_m = r.position_m;
  evaluate_plan(pr, p);
  EXPECT_LE(p.summary.energy_j, pr.power.battery_j);
}

TEST(Sca, SpeedRowsLeftOutCannotBindInsideTheTrustRegion) {
  // A circle at its battery-exact size flies every slot at the same speed; with a small
  // trust region most C2 rows are provably slack and left out. No move inside the trust
  // region may break v_max in a slot whose row was left out.
  const Problem pr = testing::small_fdr_problem(60.0);
  const Plan init = benchmark_plan(pr, Shape::circle, 40, ScheduleKind::optimal);
  for (double rho_m : {2.0, 20.0, 200.0}) {
    ScaOptions opt;
    opt.control_points = 12;
    opt.trust_region_m = rho_m;
    const detail::ScaSubproblem sub(pr, init.position_m, init.served_gn, opt, 0.5);
    const std::vector<int>& kept = sub.speed_row_slots();
    std::vector<double> lo, hi;
    sub.bounds(lo, hi);
    Rng rng(21);
    int violations = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<double> x = sub.start();
      for (std::size_t i = 0; i + 1 < x.size(); ++i) x[i] = rng.uniform() < 0.5 ? lo[i] : hi[i];
      const auto v = slot_speeds_mps(sub.positions(x.data()), pr.power.slot_s);
      for (int n = 1; n < static_cast<int>(v.size()); ++n) {
        if (v[static_cast<std::size_t>(n)] <= pr.power.max_speed_mps) continue;
        ++violations;
        EXPECT_NE(std::find(kept.begin(), kept.end(), n), kept.end()) << rho_m << " slot " << n;
      }
    }
    if (rho_m == 2.0) {
      EXPECT_LT(kept.size(), 39u);
    }
    if (rho_m == 200.0) {
      EXPECT_GT(violations, 0);
    }
  }
}

TEST(Sca, KinematicPowerModelStepsStayWithinTheKinematicBattery) {
  Problem pr = testing::small_fdr_problem();
  pr.power.model = PowerModelKind::kinematic;
  const Plan init = benchmark_plan(pr, Shape::spiral, 22, ScheduleKind::optimal);
  ASSERT_EQ(trajectory_violation(pr, init.position_m, init.served_gn), "");
  const ScaResult r = sca_trajectory(pr, init.position_m, init.served_gn, 10, ScaOptions{});
  EXPECT_GE(r.r_min_bits, init.summary.r_min_bits);
  EXPECT_EQ(trajectory_violation(pr, r.position_m, init.served_gn), "");
  EXPECT_GT(r.steps, 0);
}

TEST(Sca, StepsNeverLowerTheTrueRminAndStayFeasible) {
  const Problem pr = testing::small_fdr_problem();
  for (Shape s : {Shape::hover, Shape::circle, Shape::spiral}) {
    const Plan init = benchmark_plan(pr, s, 22, ScheduleKind::optimal);
    const ScaResult r = sca_trajectory(pr, init.position_m, init.served_gn, 10, ScaOptions{});
    EXPECT_GE(r.r_min_bits, init.summary.r_min_bits) << to_string(s);
    double last = init.summary.r_min_bits;
    for (const ScaStepReport& st : r.trace) {
      EXPECT_GE(st.r_min_after_bits, st.r_min_before_bits);
      EXPECT_GE(st.r_min_before_bits, last);
      last = st.r_min_after_bits;
    }
    EXPECT_EQ(trajectory_violation(pr, r.position_m, init.served_gn), "") << to_string(s);
    EXPECT_NEAR(r.r_min_bits, true_r_min_bits(pr, r.position_m, init.served_gn), 1e-9);
    EXPECT_FALSE(r.termination.empty());
  }
}

TEST(Sca, ImprovesTheSpiralBenchmark) {
  // With P_u fixed at the Remark 1 value of the previous iterate (the paper's PQ.4-FDR),
  // a hover above the BS is a fixed point (both hop bounds cannot rise together), so
  // the test starts from the spiral, whose waypoints are off the GN-BS segments.
  const Problem pr = testing::small_fdr_problem();
  const Plan init = benchmark_plan(pr, Shape::spiral, 22, ScheduleKind::optimal);
  ASSERT_GT(init.summary.r_min_bits, 0.0);
  const ScaResult r = sca_trajectory(pr, init.position_m, init.served_gn, 20, ScaOptions{});
  EXPECT_GT(r.r_min_bits, init.summary.r_min_bits);
  EXPECT_GT(r.steps, 0);
}

TEST(Sca, RejectsAnInfeasibleStart) {
  const Problem pr = testing::small_fdr_problem();
  const Plan init = benchmark_plan(pr, Shape::circle, 20, ScheduleKind::benchmark);
  auto q = init.position_m;
  q[5].x() += 500.0;  // a jump beyond v_max
  EXPECT_THROW(sca_trajectory(pr, q, init.served_gn, 3, ScaOptions{}), PlanError);
}

}  // namespace
}  // namespace skyrelay::planner

namespace skyrelay::planner {
namespace {

// A smooth stand-in for the vehicle's steady-flight power (the planner knows nothing of
// physics): induced power falling with speed, parasite power rising, both with the load factor.
SteadyPowerTable synthetic_steady_table() {
  SteadyPowerTable t;
  t.speeds = 26;
  t.loads = 13;
  for (int i = 0; i < t.speeds; ++i) {
    for (int j = 0; j < t.loads; ++j) {
      const double v = i * t.speed_step_mps, n = t.load_min + j * t.load_step;
      t.power_w.push_back(300.0 * std::pow(n, 1.5) / std::sqrt(1.0 + 0.01 * v * v) +
                          0.05 * v * v * v + 20.0 * n);
    }
  }
  return t;
}

}  // namespace

TEST(Sca, GradientsMatchFiniteDifferencesPhysicsEnergyAndAccelerationRows) {
  Problem pr = testing::small_fdr_problem();
  pr.power.model = PowerModelKind::physics;
  pr.power.steady = synthetic_steady_table();
  pr.power.wind_speed_mps = 3.0;
  pr.power.wind_direction_rad = 0.4;
  pr.power.max_accel_mps2 = 2.0;
  ScaOptions opt;
  opt.control_points = 8;
  check_gradients(pr, opt);
}

TEST(Sca, ATrajectoryOutsideTheAccelerationLimitIsNotFeasible) {
  // The SCA accepts a step only where the true models hold it feasible; SLSQP can stop
  // outside the acceleration rows (evaluation limit, round-off), so the check includes them.
  Problem pr = testing::small_fdr_problem();
  pr.power.max_accel_mps2 = 2.0;
  std::vector<Eigen::Vector3d> q(12, Eigen::Vector3d(0.0, 0.0, pr.altitude_m));
  for (std::size_t n = 4; n < 8; ++n) q[n].x() = 1.5;  // a 1.5 m step in one slot: 1.5 m/s^2
  const std::vector<int> idle(q.size(), -1);
  EXPECT_EQ(trajectory_violation(pr, q, idle), "");
  for (std::size_t n = 4; n < 8; ++n) q[n].x() = 2.5;  // 2.5 m/s^2
  const std::string why = trajectory_violation(pr, q, idle);
  EXPECT_NE(why.find("acceleration"), std::string::npos) << why;
  pr.power.max_accel_mps2 = 1e300;  // no limit set: only C1-C6
  EXPECT_EQ(trajectory_violation(pr, q, idle), "");
}

TEST(Sca, PhysicsPowerModelStepsStayWithinItsBatteryAndTheAccelerationLimit) {
  Problem pr = testing::small_fdr_problem();
  pr.power.model = PowerModelKind::physics;
  pr.power.steady = synthetic_steady_table();
  pr.power.max_accel_mps2 = 2.0;
  pr.power.battery_j = 30.0 * slot_power_w(pr.power, 0.0, 1e-3);
  const Plan init = benchmark_plan(pr, Shape::spiral, 24, ScheduleKind::optimal);
  ASSERT_EQ(trajectory_violation(pr, init.position_m, init.served_gn), "");
  const ScaResult r = sca_trajectory(pr, init.position_m, init.served_gn, 10, ScaOptions{});
  EXPECT_GE(r.r_min_bits, init.summary.r_min_bits);
  EXPECT_EQ(trajectory_violation(pr, r.position_m, init.served_gn), "");
  Plan moved = init;
  moved.position_m = r.position_m;
  evaluate_plan(pr, moved);
  EXPECT_LE(moved.summary.energy_j, pr.power.battery_j * (1.0 + 1e-9));
  const std::size_t n = r.position_m.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d2 =
        r.position_m[(i + 1) % n] - 2.0 * r.position_m[i] + r.position_m[(i + n - 1) % n];
    EXPECT_LE(d2.norm(), 2.0 * (1.0 + 1e-5)) << "slot " << i;
  }
}

}  // namespace skyrelay::planner
