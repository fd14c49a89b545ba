// Motor curves (the paper's Table I fit), the rotor lag and the mixer.

#include "skyrelay/physics/motor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/physics/mixer.hpp"
#include "skyrelay/physics/vehicle_file.hpp"

namespace sp = skyrelay::physics;

namespace {

// Motor folder in the source tree (ctest sets SKYRELAY_SOURCE_DIR).
std::filesystem::path motor_dir() {
  const char* src = std::getenv("SKYRELAY_SOURCE_DIR");
  return std::filesystem::path(src ? src : ".") / "physics" / "motors";
}

struct PaperRow {
  const char* name;
  double c1, c2, c3;
};
// Table I of the paper, typed in here independently of the motor files.
constexpr PaperRow kTableI[] = {{"MN505S_KV320", 4.0, 86.0, -21.2},
                                {"AT4130_KV230", 10.5, -46.0, 744.0}};

}  // namespace

TEST(Motor, MotorFileMatchesPaperFit) {
  for (const auto& row : kTableI) {
    SCOPED_TRACE(row.name);
    const sp::MotorCurve curve = sp::load_motor_curve_by_name(row.name, motor_dir());
    EXPECT_EQ(curve.name, row.name);
    EXPECT_NE(curve.source.find("Table I"), std::string::npos);
    ASSERT_TRUE(curve.fit.has_value());
    EXPECT_EQ(curve.fit->c1_w_per_kg2, row.c1);
    EXPECT_EQ(curve.fit->c2_w_per_kg, row.c2);
    EXPECT_EQ(curve.fit->c3_w, row.c3);
    // Table spans 0 .. T_max / 4 = 17 kg-force / 4.
    EXPECT_DOUBLE_EQ(curve.table_thrust_n.front(), 0.0);
    EXPECT_NEAR(curve.max_table_thrust_n(), 17.0 * 9.8 / 4.0, 1e-9);
    // The interpolated curve equals the per-motor share of the fit, between nodes too.
    const double g = 9.8;
    for (double t = 0.0; t <= 17.0 * g / 4.0; t += 0.0917) {
      const double w = 4.0 * t / g;
      const double fit = (row.c1 * w * w + row.c2 * w + row.c3) / 4.0;
      EXPECT_NEAR(curve.power_w(t), std::max(fit, 0.0), 1e-9) << "T = " << t << " N";
    }
  }
}

TEST(Motor, AT4130KeepsThePapersLargeConstant) {
  const auto curve = sp::load_motor_curve_by_name("AT4130_KV230", motor_dir());
  EXPECT_NEAR(curve.power_w(0.0), 744.0 / 4.0, 1e-12);
}

TEST(Motor, UnknownMotorNameListsAvailableOnes) {
  try {
    (void)sp::load_motor_curve_by_name("NO_SUCH_MOTOR", motor_dir());
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("NO_SUCH_MOTOR"), std::string::npos) << what;
    EXPECT_NE(what.find("AT4130_KV230"), std::string::npos) << what;
    EXPECT_NE(what.find("MN505S_KV320"), std::string::npos) << what;
  }
}

TEST(Motor, CompiledInFilesEqualTheSourceFolders) {
  // The binary needs no source tree: the files are compiled in, and equal the folder's.
  EXPECT_EQ(sp::available_motor_names(), sp::available_motor_names(motor_dir()));
  for (const auto& name : sp::available_motor_names()) {
    SCOPED_TRACE(name);
    const sp::MotorCurve a = sp::load_motor_curve_by_name(name);
    const sp::MotorCurve b = sp::load_motor_curve_by_name(name, motor_dir());
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.table_thrust_n, b.table_thrust_n);
    EXPECT_EQ(a.table_power_w, b.table_power_w);
  }
  const std::filesystem::path vehicles = motor_dir().parent_path() / "vehicles";
  EXPECT_EQ(sp::available_vehicle_names(), sp::available_vehicle_names(vehicles));
  for (const auto& name : sp::available_vehicle_names()) {
    SCOPED_TRACE(name);
    EXPECT_EQ(sp::load_vehicle_by_name(name).rotorcraft.rotor.blade.radius_m,
              sp::load_vehicle_by_name(name, vehicles).rotorcraft.rotor.blade.radius_m);
  }
}

TEST(Motor, AnExplicitFolderThatIsWrongFailsLoudly) {
  const std::filesystem::path missing = motor_dir() / "no_such_folder";
  EXPECT_THROW((void)sp::available_motor_names(missing), std::runtime_error);
  try {
    (void)sp::load_motor_curve_by_name("AT4130_KV230", missing);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no such motor folder"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)sp::load_vehicle_by_name("at4130", missing), std::runtime_error);
}

TEST(Motor, TabulatedFitIsExactBetweenNodes) {
  const sp::PaperPowerFit fit{10.5, -46.0, 744.0, 9.8, 4};
  const auto curve = sp::MotorCurve::tabulate_fit("x", "test", fit, 41.65, 3.0);
  for (double t = 0.0; t < 41.65; t += 0.37)
    EXPECT_NEAR(curve.power_w(t), fit.per_motor_power_w(t), 1e-9);
}

TEST(Motor, MotorLagIsFirstOrder) {
  const double tau = 0.05, dt = 1e-3, command = 10.0;
  sp::MotorLag lag(tau, 40.0, 0.0);
  const int steps_per_tau = static_cast<int>(std::lround(tau / dt));
  for (int i = 0; i < steps_per_tau; ++i) lag.step(command, dt);
  EXPECT_NEAR(lag.thrust_n() / command, 1.0 - std::exp(-1.0), 1e-9);  // 63.2 % at t = tau
  for (int i = 0; i < steps_per_tau; ++i) lag.step(command, dt);
  EXPECT_NEAR(lag.thrust_n() / command, 1.0 - std::exp(-2.0), 1e-9);
  // The mean over a step lies between the thrusts at its ends.
  const double before = lag.thrust_n();
  lag.step(command, dt);
  EXPECT_GT(lag.mean_thrust_n(), before);
  EXPECT_LT(lag.mean_thrust_n(), lag.thrust_n());
}

TEST(Motor, ThrustSaturatesAtMaxPerMotor) {
  const double max_n = 17.0 * 9.8 / 4.0;
  sp::MotorLag lag(0.05, max_n, 0.0);
  for (int i = 0; i < 2000; ++i) {
    lag.step(1e4, 1e-3);
    ASSERT_LE(lag.thrust_n(), max_n);
  }
  EXPECT_NEAR(lag.thrust_n(), max_n, 1e-9);  // approaches the clamped command, never beyond
  for (int i = 0; i < 2000; ++i) lag.step(-50.0, 1e-3);
  EXPECT_NEAR(lag.thrust_n(), 0.0, 1e-12);

  const sp::Mixer mixer(0.5 / std::sqrt(2.0), 0.016, max_n);
  for (double t : mixer.mix(1e4, Eigen::Vector3d::Zero())) EXPECT_DOUBLE_EQ(t, max_n);
  // Collective beyond the motors with a roll demand: roll is kept exactly, thrust gives way.
  const Eigen::Vector3d roll(2.0, 0.0, 0.0);
  const auto thrusts = mixer.mix(4.0 * max_n, roll);
  double collective;
  Eigen::Vector3d torque;
  mixer.wrench(thrusts, collective, torque);
  for (double t : thrusts) {
    EXPECT_LE(t, max_n);
    EXPECT_GE(t, 0.0);
  }
  EXPECT_NEAR(torque.x(), roll.x(), 1e-9);
  EXPECT_LT(collective, 4.0 * max_n);
}

TEST(Mixer, ReproducesDemandedWrenchWithinRange) {
  const sp::Mixer mixer(0.354, 0.016, 40.0);
  skyrelay::Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const double f = rng.uniform(40.0, 120.0);
    const Eigen::Vector3d tau(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-0.2, 0.2));
    double collective;
    Eigen::Vector3d torque;
    mixer.wrench(mixer.mix(f, tau), collective, torque);
    EXPECT_NEAR(collective, f, 1e-9);
    EXPECT_NEAR((torque - tau).norm(), 0.0, 1e-9);
  }
}

TEST(Mixer, YawGivesWayBeforeRollAndPitch) {
  const sp::Mixer mixer(0.354, 0.016, 40.0);
  const Eigen::Vector3d tau(1.0, -1.0, 5.0);  // yaw far beyond what 4 x 40 N x 0.016 m allows
  double collective;
  Eigen::Vector3d torque;
  mixer.wrench(mixer.mix(80.0, tau), collective, torque);
  EXPECT_NEAR(torque.x(), 1.0, 1e-9);
  EXPECT_NEAR(torque.y(), -1.0, 1e-9);
  EXPECT_NEAR(collective, 80.0, 1e-9);
  EXPECT_GT(torque.z(), 0.0);
  EXPECT_LT(torque.z(), 5.0);
}
