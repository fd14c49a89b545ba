// Radio v2 in the co-simulation: links evaluated from the flown pose (Bullet attitude), the
// per-step and per-slot logs, the seeded air-to-ground channel, and bit-identity when off.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numeric>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/log_layout.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/cosim/sweep.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
namespace L = run_log;

std::vector<std::string> with(std::vector<std::string> base, const std::vector<std::string>& more) {
  base.insert(base.end(), more.begin(), more.end());
  return base;
}

// A short kinematic FDR flight (about 20 slots) on the default layout.
const std::vector<std::string> kShortKinematic = {
    "planner.algorithm=hover", "physics.engine=kinematic", "physics.step_s=0.01",
    "physics.log_rate_hz=10",  "uav.battery_wh=4",         "render.enabled=false"};

// A short Bullet hover of a 1000-element RIS on a small area, drag of the vehicle frame.
const std::vector<std::string> kShortRisHover = {
    "planner.algorithm=hover",   "payload.type=ris",           "payload.elements=1000",
    "area.side_m=250",           "radio.noise_power_dbm=-114", "physics.power=table_fit",
    "uav.drag_coefficient=0.24", "uav.battery_wh=3",           "render.enabled=false",
    "physics.log_rate_hz=50",    "radio.attitude_aware=true"};

TEST(OrientedRun, FlownPosePathWithIdealAntennasReproducesTheIdealLinkBitForBit) {
  // attitude_aware with isotropic FDR antennas and free space goes through the pose-aware
  // evaluation, which must then deliver exactly the bits of the paper's link.
  const RunRecord ideal = run(scenarios::load_default_scenario(kShortKinematic));
  const RunRecord aware =
      run(scenarios::load_default_scenario(with(kShortKinematic, {"radio.attitude_aware=true"})));
  ASSERT_FALSE(ideal.radio_v2);
  ASSERT_TRUE(aware.radio_v2);
  ASSERT_GT(ideal.flown_gn_bits.maxCoeff(), 0.0);
  for (Eigen::Index k = 0; k < ideal.flown_gn_bits.size(); ++k) {
    EXPECT_EQ(ideal.flown_gn_bits[k], aware.flown_gn_bits[k]) << k;
  }
  ASSERT_EQ(ideal.trace.snr_db.size(), aware.trace.snr_db.size());
  for (std::size_t i = 0; i < ideal.trace.snr_db.size(); ++i) {
    if (std::isnan(ideal.trace.snr_db[i])) {
      EXPECT_TRUE(std::isnan(aware.trace.snr_db[i])) << i;  // idle in both
    } else {
      EXPECT_EQ(ideal.trace.snr_db[i], aware.trace.snr_db[i]) << i;
    }
  }
  EXPECT_EQ(ideal.trace.relay_power_w, aware.trace.relay_power_w);
}

TEST(OrientedRun, WindTiltMisalignsSlotPhasesAndPerStepTrackingRecoversTheArrayGain) {
  // 12 m/s of wind tilts the hovering RIS by about atan(D / W); the per-slot phases were set
  // for a level panel, so the reflected beam misses the BS; per-step phases do not.
  const auto wind = std::vector<std::string>{"environment.wind_speed_mps=12"};
  const RunRecord slot = run(scenarios::load_default_scenario(with(kShortRisHover, wind)));
  const RunRecord step = run(scenarios::load_default_scenario(
      with(kShortRisHover, {"environment.wind_speed_mps=12", "radio.ris.phase_tracking=step"})));
  ASSERT_EQ(slot.outcome, physics::FlightOutcome::completed);
  // Expected steady tilt: drag 1/2 rho C_d A v^2 against the weight (frame + M E_w).
  const double drag_n = 0.5 * 1.225 * 0.24 * 0.25 * 12.0 * 12.0;
  const double weight_n = (3.25 + 1000 * 3.43e-3) * 9.8;
  const double tilt_expected = std::atan(drag_n / weight_n);
  // Mean tilt over the second half of the flight (after the wind transient).
  const auto& q = slot.trace.attitude_wxyz;
  double tilt_sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = q.size() / 2; i + 1 < q.size(); ++i, ++n) {
    tilt_sum += 2.0 * std::asin(std::hypot(q[i].y(), q[i].z()));
  }
  EXPECT_NEAR(tilt_sum / n / tilt_expected, 1.0, 0.15);
  // The logs carry the angles: the BS is below, seen at about the tilt from the normal.
  double af_sum = 0.0, theta_out_sum = 0.0;
  std::size_t m = 0;
  for (std::size_t i = slot.trace.array_factor.size() / 2; i + 1 < slot.trace.array_factor.size();
       ++i) {
    if (std::isnan(slot.trace.array_factor[i])) continue;
    af_sum += slot.trace.array_factor[i];
    theta_out_sum += slot.trace.theta_out_rad[i];
    ++m;
  }
  ASSERT_GT(m, 0u);
  EXPECT_LT(af_sum / m, 0.9);
  EXPECT_NEAR(theta_out_sum / m, tilt_expected, 0.35 * tilt_expected);
  for (double af : step.trace.array_factor) {
    if (!std::isnan(af)) {
      ASSERT_EQ(af, 1.0);
    }
  }
  EXPECT_GT(step.flown_gn_bits.sum(), slot.flown_gn_bits.sum());
  // Per slot, planned against flown, every slot of the plan.
  EXPECT_EQ(slot.slot_snr_flown.size(), slot.plan.position_m.size());
  EXPECT_EQ(slot.slot_bits_flown.size(), slot.plan.position_m.size());
  EXPECT_NEAR(std::accumulate(slot.slot_bits_flown.begin(), slot.slot_bits_flown.end(), 0.0),
              slot.flown_gn_bits.sum(), 1e-6 * slot.flown_gn_bits.sum());
}

TEST(OrientedRun, AirToGroundChannelIsSeededAndRepeatable) {
  const auto opts = with(kShortKinematic, {"radio.channel=air_to_ground"});
  const RunRecord a = run(scenarios::load_default_scenario(opts));
  const RunRecord b = run(scenarios::load_default_scenario(opts));
  EXPECT_EQ(a.channel_seed, derive_seed(1, 2));
  for (Eigen::Index k = 0; k < a.flown_gn_bits.size(); ++k) {
    EXPECT_EQ(a.flown_gn_bits[k], b.flown_gn_bits[k]);
  }
  // Block fading: one draw per slot, so the gains change between slots, not within one.
  std::vector<double> distinct;
  for (double g : a.trace.hop1_gain) {
    if (!std::isnan(g) && (distinct.empty() || distinct.back() != g)) distinct.push_back(g);
  }
  EXPECT_GT(distinct.size(), a.plan.position_m.size() / 2);
  EXPECT_LE(distinct.size(), a.plan.position_m.size());
  // Another seed, the same layout (positions pinned): other draws.
  std::vector<std::string> pinned = opts;
  std::string positions = "ground_nodes.positions_m=[";
  for (std::size_t k = 0; k < a.gn_world_m.size(); ++k) {
    positions += (k ? ",[" : "[") + std::to_string(a.gn_world_m[k].x()) + "," +
                 std::to_string(a.gn_world_m[k].y()) + "]";
  }
  pinned.push_back(positions + "]");
  pinned.push_back("seed=2");
  const RunRecord c = run(scenarios::load_default_scenario(pinned));
  EXPECT_NE(c.flown_gn_bits, a.flown_gn_bits);
}

TEST(OrientedRun, LogHoldsPerStepAnglesAndPerSlotPlannedAgainstFlown) {
  const fs::path dir = fs::temp_directory_path() / "skyrelay_oriented_run_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const RunRecord r =
      run(scenarios::load_default_scenario(with(kShortKinematic, {"radio.attitude_aware=true"})));
  write_run_log(dir / "aware.h5", r);
  const RunRecord off = run(scenarios::load_default_scenario(kShortKinematic));
  write_run_log(dir / "off.h5", off);
  const H5Reader rd(dir / "aware.h5");
  const auto t = static_cast<std::uint64_t>(r.trace.time_s.size());
  const auto n = static_cast<std::uint64_t>(r.plan.position_m.size());
  for (const char* name : {"theta_in_rad", "theta_out_rad", "gain_in", "gain_out", "array_factor",
                           "hop1_gain", "hop2_gain"}) {
    EXPECT_EQ(rd.dims(std::string("/radio/") + name), (std::vector<std::uint64_t>{t})) << name;
  }
  for (const char* name :
       {"slot_snr_planned_db", "slot_snr_flown_db", "slot_bits_planned", "slot_bits_flown"}) {
    EXPECT_EQ(rd.dims(std::string("/radio/") + name), (std::vector<std::uint64_t>{n})) << name;
  }
  EXPECT_EQ(rd.attr_string("/radio", "phase_tracking"), "slot");
  EXPECT_EQ(rd.attr_int("/radio", "attitude_aware"), 1);
  // Kinematic hover, isotropic FDR: flown equals planned slot by slot.
  const auto planned = rd.read_double(L::radio::slot_snr_planned_db.path());
  const auto flown = rd.read_double(L::radio::slot_snr_flown_db.path());
  for (std::size_t i = 0; i < planned.size(); ++i) {
    if (!std::isnan(planned[i])) {
      EXPECT_NEAR(flown[i], planned[i], 1e-9) << i;
    }
  }
  // Off: the log has no radio v2 datasets.
  const H5Reader plain(dir / "off.h5");
  EXPECT_FALSE(plain.exists(L::radio::theta_in_rad.path()));
  fs::remove_all(dir);
}

double mean_second_half(const std::vector<double>& v) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = v.size() / 2; i < v.size(); ++i) {
    if (std::isnan(v[i])) continue;
    sum += v[i];
    ++n;
  }
  return n ? sum / n : std::nan("");
}

TEST(OrientedRun, TiltAwarePlannerAlignsPhasesForTheSteadyTiltAndDeliversWhatItPlans) {
  const auto wind = std::vector<std::string>{"environment.wind_speed_mps=12"};
  const RunRecord ideal = run(scenarios::load_default_scenario(with(kShortRisHover, wind)));
  const RunRecord aware = run(scenarios::load_default_scenario(
      with(kShortRisHover, {"environment.wind_speed_mps=12", "planner.attitude_aware=true"})));
  EXPECT_LT(mean_second_half(ideal.trace.array_factor), 0.9);
  EXPECT_GT(mean_second_half(aware.trace.array_factor), 0.95);
  EXPECT_GT(aware.flown_r_min_bits, ideal.flown_r_min_bits);
  // The tilt-aware plan prices what the flight delivers (steady wind, no gusts).
  EXPECT_NEAR(aware.flown_r_min_bits / aware.plan.summary.r_min_bits, 1.0, 0.05);
}

TEST(OrientedStudy, StudyFilesValidateAndWindCostsTheSlotAlignedRisMost) {
  // The small CI version of scenarios/studies/attitude_wind.yaml: three of its instances on
  // a 3 Wh battery (about 20 slots).
  const char* root = std::getenv("SKYRELAY_SOURCE_DIR");
  if (root == nullptr) GTEST_SKIP() << "SKYRELAY_SOURCE_DIR not set (set by ctest)";
  const fs::path studies = fs::path(root) / "scenarios" / "studies";
  EXPECT_NO_THROW(load_sweep_file(studies / "attitude_planner.yaml"));
  SweepSpec spec = load_sweep_file(studies / "attitude_wind.yaml");
  add_overrides(spec, {"uav.battery_wh=3"});
  ASSERT_EQ(spec.shape(), (std::vector<std::size_t>{4, 2, 6}));
  // Grid index ((payload * 2) + tracking) * 6 + wind: RIS M=1000, slot/step, 0 or 15 m/s.
  const InstanceResult calm = run_instance(spec, 0 * 6 + 0, 0);
  const InstanceResult windy_slot = run_instance(spec, 0 * 6 + 5, 0);
  const InstanceResult windy_step = run_instance(spec, 1 * 6 + 5, 0);
  for (const InstanceResult* r : {&calm, &windy_slot, &windy_step}) {
    ASSERT_EQ(r->status, InstanceStatus::ok) << r->reason;
  }
  EXPECT_LT(windy_slot.flown_r_min_bits, 0.5 * calm.flown_r_min_bits);
  EXPECT_GT(windy_step.flown_r_min_bits, windy_slot.flown_r_min_bits);
}

}  // namespace
}  // namespace skyrelay::cosim
