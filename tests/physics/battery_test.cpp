// LiPo pack equivalent circuit: energy balance, voltage sag and relaxation, rate dependence,
// the power solve and robustness.

#include "skyrelay/physics/battery.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace sp = skyrelay::physics;

namespace {

// 6S 5 Ah pack, per-cell values of docs/vehicle_sources.md's order of magnitude.
sp::BatteryModel pack_6s5ah() {
  sp::BatteryModel m;
  m.cells_series = 6;
  m.capacity_ah = 5.0;
  m.r0_ohm_per_cell = 0.004;
  m.r1_ohm_per_cell = 0.003;
  m.c1_f_per_cell = 3000.0;  // tau = 9 s
  m.cutoff_v_per_cell = 3.3;
  return m;
}

// Composite Simpson of the per-cell open-circuit voltage over [a, b].
double ocv_integral(const sp::BatteryModel& m, double a, double b, int n = 20000) {
  const double h = (b - a) / n;
  double sum = m.ocv_per_cell_v(a) + m.ocv_per_cell_v(b);
  for (int j = 1; j < n; ++j) sum += (j % 2 ? 4.0 : 2.0) * m.ocv_per_cell_v(a + j * h);
  return sum * h / 3.0;
}

struct Discharge {
  double time_s = 0.0;
  double energy_j = 0.0;
  sp::BatteryState state;
};

Discharge discharge_to_cutoff(const sp::BatteryModel& m, double p_w, double dt) {
  Discharge d;
  d.state = sp::battery_initial_state(m, 1.0);
  while (!d.state.at_cutoff && d.time_s < 1e6) {
    sp::battery_step(m, d.state, p_w, dt);
    d.time_s += dt;
  }
  d.energy_j = d.state.energy_drawn_j;
  return d;
}

bool all_finite(const sp::BatteryState& s) {
  return std::isfinite(s.soc) && std::isfinite(s.v_rc_per_cell) && std::isfinite(s.current_a) &&
         std::isfinite(s.voltage_v) && std::isfinite(s.energy_drawn_j) && std::isfinite(s.heat_j);
}

}  // namespace

TEST(Battery, GenericCurveIsALiPoCellsFullAt4v2) {
  // A LiPo cell is charged to 4.20 V; rested at half charge it reads about 3.84 V, empty 3.27 V.
  EXPECT_NEAR(sp::generic_lipo_ocv_per_cell_v(1.0), 4.20, 1e-12);
  EXPECT_NEAR(sp::generic_lipo_ocv_per_cell_v(0.5), 3.84, 1e-12);
  EXPECT_NEAR(sp::generic_lipo_ocv_per_cell_v(0.0), 3.27, 1e-12);
  EXPECT_NEAR(sp::generic_lipo_ocv_per_cell_v(0.525), 0.5 * (3.84 + 3.85), 1e-12);
  double last = 0.0;
  for (int j = 0; j <= 100; ++j) {  // the open-circuit voltage rises monotonically with SoC
    const double v = sp::generic_lipo_ocv_per_cell_v(j / 100.0);
    EXPECT_GT(v, last);
    last = v;
  }
}

TEST(Battery, NominalEnergyEqualsIntegralOfTheCurve) {
  sp::BatteryModel m = pack_6s5ah();
  m.validate();
  const double expected = 6 * 5.0 * 3600.0 * ocv_integral(m, 0.0, 1.0);
  EXPECT_NEAR(m.nominal_energy_j(), expected, 1e-9 * expected);
  // A table that does not span [0, 1] is held flat beyond its ends.
  m.ocv_soc = {0.1, 0.5, 0.9};
  m.ocv_v = {3.4, 3.8, 4.1};
  m.validate();
  const double tabled = 6 * 5.0 * 3600.0 * (0.1 * 3.4 + 0.4 * 3.6 + 0.4 * 3.95 + 0.1 * 4.1);
  EXPECT_NEAR(m.nominal_energy_j(), tabled, 1e-9 * tabled);
  EXPECT_NEAR(m.nominal_energy_j(), 6 * 5.0 * 3600.0 * ocv_integral(m, 0.0, 1.0, 40000),
              1e-6 * tabled);
}

// Chemical energy released = delivered + R_0 heat + R_1 heat + energy left in C_1.
TEST(Battery, EnergyIsConservedAtConstantPower) {
  const sp::BatteryModel m = pack_6s5ah();
  const double n = m.cells_series;
  for (double p : {150.0, 600.0, 1500.0}) {
    SCOPED_TRACE(p);
    const double dt = 0.1;
    sp::BatteryState s = sp::battery_initial_state(m, 1.0);
    double r0_heat = 0.0, rc_exchange = 0.0;  // rc_exchange: n int v_1 i dt
    while (!s.at_cutoff) {
      const double v1_before = s.v_rc_per_cell;
      sp::battery_step(m, s, p, dt);
      r0_heat += n * s.current_a * s.current_a * m.r0_ohm_per_cell * dt;
      rc_exchange += n * s.current_a * 0.5 * (v1_before + s.v_rc_per_cell) * dt;
    }
    ASSERT_GT(s.soc, 0.0);
    const double chemical = n * m.capacity_ah * 3600.0 * ocv_integral(m, s.soc, 1.0);
    const double cap_j = 0.5 * n * m.c1_f_per_cell * s.v_rc_per_cell * s.v_rc_per_cell;
    EXPECT_NEAR(s.energy_drawn_j + s.heat_j + cap_j, chemical, 1e-3 * chemical);
    // The model's heat against the test's own bookkeeping: R_1 heat = n int v1 i dt - E_C1.
    EXPECT_NEAR(s.heat_j, r0_heat + rc_exchange - cap_j, 1e-3 * s.heat_j);
    EXPECT_GT(s.heat_j, r0_heat);  // R_1 dissipates too
  }
}

TEST(Battery, TerminalVoltageSagsUnderLoadAndRelaxesAtRest) {
  const sp::BatteryModel m = pack_6s5ah();
  const double n = m.cells_series;
  sp::BatteryState s = sp::battery_initial_state(m, 0.8);
  for (int j = 0; j < 600; ++j) {
    sp::battery_step(m, s, 800.0, 0.1);
    ASSERT_LT(s.voltage_v, n * m.ocv_per_cell_v(s.soc));
  }
  ASSERT_GT(s.v_rc_per_cell, 0.0);
  const double v_loaded = s.voltage_v;
  const double soc_rest = s.soc;
  const double tau = m.r1_ohm_per_cell * m.c1_f_per_cell;
  // At rest: the R_0 drop vanishes at once, then v_1 relaxes exponentially (exact for any dt).
  sp::BatteryState coarse = s, fine = s;
  const double v1_0 = s.v_rc_per_cell;
  sp::battery_step(m, coarse, 0.0, tau);
  for (int j = 0; j < 1000; ++j) sp::battery_step(m, fine, 0.0, tau / 1000.0);
  EXPECT_NEAR(coarse.v_rc_per_cell, v1_0 * std::exp(-1.0), 1e-12);
  EXPECT_NEAR(fine.v_rc_per_cell, v1_0 * std::exp(-1.0), 1e-12);
  EXPECT_DOUBLE_EQ(coarse.soc, soc_rest);
  EXPECT_GT(coarse.voltage_v, v_loaded);
  double last = coarse.voltage_v;
  for (int j = 0; j < 50; ++j) {
    sp::battery_step(m, coarse, 0.0, tau / 5.0);
    EXPECT_GT(coarse.voltage_v, last);
    last = coarse.voltage_v;
  }
  // Total rest 11 tau: v_1 = v_1,0 e^-11 left.
  EXPECT_NEAR(coarse.voltage_v, n * (m.ocv_per_cell_v(soc_rest) - v1_0 * std::exp(-11.0)), 1e-9);
}

TEST(Battery, HigherPowerReachesCutoffSoonerAndDeliversLessEnergy) {
  const sp::BatteryModel m = pack_6s5ah();
  double last_time = std::numeric_limits<double>::infinity();
  double last_energy = m.nominal_energy_j();
  for (double p : {100.0, 400.0, 1200.0, 2500.0}) {
    SCOPED_TRACE(p);
    const Discharge d = discharge_to_cutoff(m, p, 0.5);
    EXPECT_LT(d.time_s, last_time);
    EXPECT_LT(d.energy_j, last_energy);
    last_time = d.time_s;
    last_energy = d.energy_j;
  }
}

TEST(Battery, CurrentSolvesThePowerBalanceOnTheHighVoltageBranch) {
  const sp::BatteryModel m = pack_6s5ah();
  sp::BatteryState s = sp::battery_initial_state(m, 0.6);
  s.v_rc_per_cell = 0.02;
  const double n = m.cells_series;
  const double e = n * (m.ocv_per_cell_v(0.6) - 0.02);
  const double r = n * m.r0_ohm_per_cell;
  for (double p : {1.0, 500.0, 5000.0, 0.99 * sp::battery_max_power_w(m, s)}) {
    SCOPED_TRACE(p);
    const double v = sp::battery_loaded_voltage_v(m, s, p);
    const double i = (e - v) / r;
    EXPECT_NEAR(v * i, p, 1e-9 * p);
    EXPECT_GT(v, 0.5 * e);  // the other root lies below E / 2
  }
  EXPECT_NEAR(sp::battery_max_power_w(m, s), e * e / (4.0 * r), 1e-9 * e * e / r);
}

TEST(Battery, LoadBeyondMaximumPowerIsMetAtTheMaximumPowerPointAndCutsOffThroughTheFilter) {
  const sp::BatteryModel m = pack_6s5ah();
  sp::BatteryState s = sp::battery_initial_state(m, 0.9);
  const double p_max = sp::battery_max_power_w(m, s);
  const double e = m.cells_series * m.ocv_per_cell_v(0.9);
  EXPECT_NEAR(sp::battery_loaded_voltage_v(m, s, 2.0 * p_max), 0.5 * e, 1e-9 * e);
  sp::battery_step(m, s, 2.0 * p_max, 1e-3);
  EXPECT_FALSE(s.at_cutoff);  // one millisecond: the monitor has not seen it yet
  EXPECT_NEAR(s.energy_drawn_j, p_max * 1e-3, 1e-9 * p_max);  // what the load actually got
  EXPECT_NEAR(s.current_a, e / (2.0 * m.cells_series * m.r0_ohm_per_cell), 1e-9 * s.current_a);
  // The filtered voltage falls from E towards E / 2 with time constant cutoff_filter_s and
  // crosses the cut-off at tau ln((E - E / 2) / (V_cut - E / 2)) (E drifts little meanwhile).
  double t = 1e-3;
  while (!s.at_cutoff && t < 10.0) {
    sp::battery_step(m, s, 2.0 * p_max, 1e-3);
    t += 1e-3;
  }
  const double v_cut = m.cells_series * m.cutoff_v_per_cell;
  const double expected = m.cutoff_filter_s * std::log((0.5 * e) / (v_cut - 0.5 * e));
  EXPECT_NEAR(t / expected, 1.0, 0.1);
}

TEST(Battery, AGustsCurrentSpikeDoesNotCutOffASustainedOverloadDoes) {
  const sp::BatteryModel m = pack_6s5ah();
  sp::BatteryState s = sp::battery_initial_state(m, 0.5);
  const double v_cut = m.cells_series * m.cutoff_v_per_cell;
  // A load that sags the terminal below the cut-off, for 0.1 s: the monitor rides it out.
  double p_sag = 1000.0;
  while (sp::battery_loaded_voltage_v(m, s, p_sag) > v_cut - 0.5) p_sag *= 1.05;
  for (int j = 0; j < 100; ++j) sp::battery_step(m, s, p_sag, 1e-3);
  EXPECT_LT(s.voltage_v, v_cut);
  EXPECT_FALSE(s.at_cutoff);
  for (int j = 0; j < 5000; ++j) sp::battery_step(m, s, 300.0, 1e-3);
  EXPECT_FALSE(s.at_cutoff);
  // Held for several time constants it does cut off.
  for (int j = 0; j < 5000 && !s.at_cutoff; ++j) sp::battery_step(m, s, p_sag, 1e-3);
  EXPECT_TRUE(s.at_cutoff);
}

TEST(Battery, PackResistanceFollowsSeriesParallelArithmetic) {
  sp::BatteryModel m = pack_6s5ah();
  const double r_cell = m.r0_ohm_per_cell + m.r1_ohm_per_cell;
  EXPECT_EQ(m.cells_parallel(), 1);
  EXPECT_NEAR(m.pack_resistance_ohm(), 6 * r_cell, 1e-15);
  for (int np : {2, 3, 8}) {
    SCOPED_TRACE(np);
    m.capacity_ah = np * m.cell_capacity_ah;  // np strings of the reference cell
    EXPECT_EQ(m.cells_parallel(), np);
    EXPECT_NEAR(m.pack_resistance_ohm(), 6 * r_cell / np, 1e-15);
    EXPECT_NEAR(m.c1_group_f(), np * m.c1_f_per_cell, 1e-9);
    // The RC pair's time constant is the cell's: R / np times C np.
    EXPECT_NEAR(m.r1_group_ohm() * m.c1_group_f(), m.r1_ohm_per_cell * m.c1_f_per_cell, 1e-12);
  }
  // A pack ten times the energy sags a tenth as much at the same C-rate's tenth: the same
  // power draws the same current through a tenth of the resistance.
  m.capacity_ah = 5.0;
  const sp::BatteryState small = sp::battery_initial_state(m, 0.8);
  const double sag_small = small.voltage_v - sp::battery_loaded_voltage_v(m, small, 500.0);
  m.capacity_ah = 50.0;
  const sp::BatteryState big = sp::battery_initial_state(m, 0.8);
  const double sag_big = big.voltage_v - sp::battery_loaded_voltage_v(m, big, 500.0);
  EXPECT_NEAR(sag_big / sag_small, 0.1, 0.002);
}

TEST(Battery, UsableEnergyIsTheDischargeToTheFilteredCutoff) {
  const sp::BatteryModel m = pack_6s5ah();
  for (double p : {100.0, 800.0, 2500.0}) {
    SCOPED_TRACE(p);
    const Discharge d = discharge_to_cutoff(m, p, 1.0);
    EXPECT_DOUBLE_EQ(sp::battery_usable_energy_j(m, p, 1.0), d.energy_j);
    EXPECT_LT(sp::battery_usable_energy_j(m, p), m.nominal_energy_j());
  }
  const double p_max = sp::battery_max_power_w(m, sp::battery_initial_state(m, 1.0));
  EXPECT_EQ(sp::battery_usable_energy_j(m, 1.01 * p_max), 0.0);
  EXPECT_EQ(sp::battery_usable_energy_j(m, 0.0), 0.0);
  EXPECT_EQ(sp::battery_usable_energy_j(m, -5.0), 0.0);
  EXPECT_EQ(sp::battery_usable_energy_j(m, 100.0, 0.0), 0.0);
}

TEST(Battery, CutoffIsReachedAtTheCutoffVoltageAndLatches) {
  const sp::BatteryModel m = pack_6s5ah();
  sp::BatteryState s = sp::battery_initial_state(m, 1.0);
  double v_prev = s.filtered_voltage_v;
  while (!s.at_cutoff) {
    v_prev = s.filtered_voltage_v;
    sp::battery_step(m, s, 300.0, 0.1);
  }
  const double cutoff = m.cells_series * m.cutoff_v_per_cell;
  EXPECT_GT(v_prev, cutoff);
  EXPECT_LE(s.filtered_voltage_v, cutoff);
  // The monitor lags the terminal by about cutoff_filter_s times its slope: 0.03 V here.
  EXPECT_NEAR(s.voltage_v, cutoff, 0.1);
  EXPECT_LT(s.voltage_v, s.filtered_voltage_v);
  for (int j = 0; j < 100; ++j) sp::battery_step(m, s, 0.0, 1.0);
  EXPECT_GT(s.voltage_v, cutoff);  // recovered at rest ...
  EXPECT_TRUE(s.at_cutoff);        // ... but the flight has ended
}

TEST(Battery, Deterministic) {
  const sp::BatteryModel m = pack_6s5ah();
  const Discharge a = discharge_to_cutoff(m, 700.0, 0.01);
  const Discharge b = discharge_to_cutoff(m, 700.0, 0.01);
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.energy_j, b.energy_j);
  EXPECT_EQ(a.state.soc, b.state.soc);
  EXPECT_EQ(a.state.voltage_v, b.state.voltage_v);
}

TEST(Battery, FiniteForZeroHugeAndNonFiniteLoadsAndEmptyPack) {
  const sp::BatteryModel m = pack_6s5ah();
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double soc0 : {1.0, 0.5, 1e-6, 0.0}) {
    for (double p : {0.0, 1.0, 1e12, -500.0, inf, nan}) {
      for (double dt : {1e-3, 10.0, 1e6, 0.0, nan}) {
        sp::BatteryState s = sp::battery_initial_state(m, soc0);
        for (int j = 0; j < 10; ++j) sp::battery_step(m, s, p, dt);
        ASSERT_TRUE(all_finite(s)) << soc0 << " " << p << " " << dt;
        ASSERT_GE(s.soc, 0.0);
        ASSERT_LE(s.soc, 1.0);
      }
    }
  }
  sp::BatteryState rest = sp::battery_initial_state(m, 0.7);
  sp::battery_step(m, rest, 0.0, 100.0);
  EXPECT_EQ(rest.soc, 0.7);
  EXPECT_EQ(rest.current_a, 0.0);
  EXPECT_EQ(rest.energy_drawn_j, 0.0);
  EXPECT_DOUBLE_EQ(rest.voltage_v, m.cells_series * m.ocv_per_cell_v(0.7));
}

TEST(Battery, ValidateNamesBadParameters) {
  sp::BatteryModel m = pack_6s5ah();
  EXPECT_NO_THROW(m.validate());
  m.cells_series = 0;
  EXPECT_THROW(m.validate(), std::invalid_argument);
  m = pack_6s5ah();
  m.ocv_soc = {0.0, 0.5, 0.4};
  m.ocv_v = {3.0, 3.7, 3.9};
  EXPECT_THROW(m.validate(), std::invalid_argument);
  m.ocv_soc = {0.0, 1.0};
  EXPECT_THROW(m.validate(), std::invalid_argument);  // lengths differ
  m = pack_6s5ah();
  m.c1_f_per_cell = 0.0;
  EXPECT_THROW(m.validate(), std::invalid_argument);
}
