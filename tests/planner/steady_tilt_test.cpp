// planner.attitude_aware: the steady-flight attitude and the links the plan prices with it.

#include <gtest/gtest.h>

#include <cmath>

#include "skyrelay/common/units.hpp"
#include "skyrelay/planner/plan.hpp"

namespace skyrelay::planner {
namespace {

SteadyTilt tilt_in_wind(double wind_mps) {
  SteadyTilt t;
  t.enabled = true;
  t.mass_kg = 6.68;
  t.drag_area_m2 = 0.06;
  t.wind_world_mps = {wind_mps, 0.0, 0.0};  // blowing towards +x
  return t;
}

TEST(SteadyTilt, HoverInWindTiltsByArctanDragOverWeightIntoTheWind) {
  for (double w : {3.0, 9.0, 15.0}) {
    const SteadyTilt t = tilt_in_wind(w);
    const Eigen::Matrix3d r = steady_R_world_body(t, Eigen::Vector3d::Zero());
    const double drag = 0.5 * 1.225 * 0.06 * w * w;
    const double expected = std::atan(drag / (6.68 * 9.8));
    const Eigen::Vector3d z = r.col(2);
    EXPECT_NEAR(std::acos(z.z()), expected, 1e-12) << w;
    EXPECT_LT(z.x(), 0.0);  // thrust leans upwind, against the drag
    EXPECT_NEAR(z.y(), 0.0, 1e-15);
    EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    EXPECT_NEAR(r(1, 0), 0.0, 1e-15);  // yaw 0: body x stays in the world x-z plane
  }
  // Flying with the wind at its speed: no relative air, no tilt.
  const Eigen::Matrix3d level = steady_R_world_body(tilt_in_wind(8.0), {8.0, 0.0, 0.0});
  EXPECT_NEAR((level - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

TEST(SteadyTilt, PlannedLinkIsTheIdealLinkWhenOffAndTheTiltedPanelWhenOn) {
  Problem p;
  p.link.payload = radio::Payload::ris;
  p.link.ris.elements = 1000;
  p.link.params.noise_power_w = dbm_to_w(-114.0);
  p.gn_world_m = {{120.0, 40.0, 0.0}};
  p.oriented.attitude_aware = true;
  p.oriented.ris.rows = 25;
  p.oriented.ris.columns = 40;
  const std::vector<Eigen::Vector3d> q(3, Eigen::Vector3d(0, 0, 100));
  const radio::LinkSample ideal = radio::evaluate(p.link, p.gn_world_m[0], q[1], p.bs_world_m);
  EXPECT_EQ(planned_link(p, 0, q, 1).snr, ideal.snr);  // tilt off: bit for bit the paper's
  EXPECT_TRUE(nominal_pose(p, q, 1).R_world_body.isIdentity());
  p.tilt = tilt_in_wind(15.0);
  const radio::Pose pose = nominal_pose(p, q, 1);
  EXPECT_GT(std::acos(pose.R_world_body(2, 2)), 0.1);  // about 7 degrees
  radio::OrientedDetail d;
  const radio::LinkSample tilted = radio::evaluate_oriented(p.link, p.oriented, p.gn_world_m[0],
                                                            pose, p.bs_world_m, pose, {}, &d);
  EXPECT_EQ(planned_link(p, 0, q, 1).snr, tilted.snr);
  EXPECT_EQ(d.array_factor, 1.0);  // phases aligned for the tilted panel
  EXPECT_NE(tilted.snr, ideal.snr);
}

TEST(SteadyTilt, LinkTablesPriceEverySlotAtItsOwnVelocity) {
  // Hovering slots copy the previous column only when the slot before hovered too: in
  // {P, P, Q, Q} slot 0 flies in from q[-1] = Q (tilted), slot 1 hovers (level).
  Problem p;
  p.link.payload = radio::Payload::ris;
  p.link.params.noise_power_w = dbm_to_w(-114.0);
  p.gn_world_m = {{60.0, 30.0, 0.0}, {-40.0, 80.0, 0.0}};
  p.oriented.attitude_aware = true;
  p.tilt = tilt_in_wind(0.0);
  p.power.slot_s = 1.0;
  const Eigen::Vector3d a(0, 0, 100), b(30, 0, 100);
  const std::vector<Eigen::Vector3d> q = {a, a, b, b};
  Eigen::MatrixXd rate, relay, snr;
  link_tables(p, q, rate, relay, &snr);
  for (std::size_t n = 0; n < q.size(); ++n) {
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(snr(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(n)),
                planned_link(p, k, q, n).snr)
          << "k " << k << " n " << n;
    }
  }
  EXPECT_NE(snr(0, 0), snr(0, 1));  // the 30 m/s slot is tilted, the hover is not
}

}  // namespace
}  // namespace skyrelay::planner
