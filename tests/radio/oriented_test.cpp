// Links from the flown pose: element pattern, array factor, FDR patterns, air-to-ground.

#include "skyrelay/radio/oriented.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/common/units.hpp"

namespace skyrelay::radio {
namespace {

LinkModel model(Payload payload, double noise_dbm = -114.0) {
  LinkModel m;
  m.payload = payload;
  m.params.noise_power_w = dbm_to_w(noise_dbm);
  return m;
}

OrientedModel aware() {
  OrientedModel om;
  om.attitude_aware = true;
  om.ris.rows = 35;
  om.ris.columns = 40;  // M = 1400, LinkModel's default
  return om;
}

Pose pose_at(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  return {p, R};
}

const Eigen::Vector3d kUav{0.0, 0.0, 100.0};

TEST(OrientedRis, LevelPanelWithGnAndBsAtBoresightIsEquationSixTimesElementGain) {
  const LinkModel lm = model(Payload::ris);
  const OrientedModel om = aware();
  const Eigen::Vector3d gn{0, 0, 0}, bs{0, 0, 15};  // both straight below the panel
  const LinkSample s =
      evaluate_oriented(lm, om, gn, pose_at(kUav), bs, pose_at(kUav), HopGains{});
  const double eq6 = ris_snr(lm.params, lm.ris, 100.0, 85.0);
  EXPECT_NEAR(s.snr / (eq6 * om.ris.element_gain), 1.0, 1e-12);
  EXPECT_NEAR(om.ris.element_gain, element_pattern_gain(3.0), 1e-12);  // 8 = 9.03 dB
}

TEST(OrientedRis, PanelTurnedEdgeOnReflectsNothing) {
  const LinkModel lm = model(Payload::ris);
  OrientedModel om = aware();
  const Eigen::Vector3d gn{0, 0, 0}, bs{0, 0, 15};
  // Mounted edge-on (normal along body y) on a level body ...
  om.ris.R_body_panel = rotation_rpy(0.5 * kPi, 0.0, 0.0);
  EXPECT_EQ(evaluate_oriented(lm, om, gn, pose_at(kUav), bs, pose_at(kUav), {}).snr, 0.0);
  // ... or the default downward panel on a body rolled by 90 degrees.
  om.ris.R_body_panel = aware().ris.R_body_panel;
  const Pose rolled = pose_at(kUav, rotation_rpy(0.5 * kPi, 0.0, 0.0));
  OrientedDetail d;
  EXPECT_EQ(evaluate_oriented(lm, om, gn, rolled, bs, pose_at(kUav), {}, &d).rate_bps, 0.0);
  EXPECT_NEAR(d.theta_in_rad, 0.5 * kPi, 1e-12);
  EXPECT_NEAR(d.theta_out_rad, 0.5 * kPi, 1e-12);
  // A panel facing up (the body flipped) does not see the ground either.
  const Pose flipped = pose_at(kUav, rotation_rpy(kPi, 0.0, 0.0));
  EXPECT_EQ(evaluate_oriented(lm, om, gn, flipped, bs, pose_at(kUav), {}).snr, 0.0);
}

TEST(OrientedRis, LinkIsReciprocal) {
  const LinkModel lm = model(Payload::ris);
  const OrientedModel om = aware();
  const Eigen::Vector3d gn{120, -40, 0}, bs{-30, 10, 15};
  const Pose flown = pose_at({5, -3, 98}, rotation_rpy(0.05, -0.08, 0.3));
  const Pose aligned = pose_at(kUav);
  OrientedDetail fwd, back;
  const double up = evaluate_oriented(lm, om, gn, flown, bs, aligned, {}, &fwd).snr;
  const double down = evaluate_oriented(lm, om, bs, flown, gn, aligned, {}, &back).snr;
  ASSERT_GT(up, 0.0);
  EXPECT_NEAR(down / up, 1.0, 1e-12);
  EXPECT_NEAR(fwd.theta_in_rad, back.theta_out_rad, 1e-12);
  EXPECT_NEAR(fwd.array_factor, back.array_factor, 1e-12);
}

TEST(OrientedRis, CosQPatternWithItsGainIntegratesToFourPi) {
  // integral over the sphere of G_e cos^q(theta) (front hemisphere) = 4 pi for G_e = 2 (q + 1),
  // by the midpoint rule in theta and phi (the pattern has no phi dependence, but the
  // integral is done in full so the test does not assume it).
  for (double q : {0.0, 1.0, 3.0, 5.7}) {
    const int n_theta = 4000, n_phi = 64;
    double sum = 0.0;
    for (int i = 0; i < n_theta; ++i) {
      const double theta = (i + 0.5) * kPi / n_theta;  // the whole sphere: the back gives 0
      for (int j = 0; j < n_phi; ++j) {
        sum += element_pattern_gain(q) * cos_q_pattern(std::cos(theta), q) * std::sin(theta);
      }
    }
    const double integral = sum * (kPi / n_theta) * (2.0 * kPi / n_phi);
    EXPECT_NEAR(integral / (4.0 * kPi), 1.0, 1e-5) << "q = " << q;
  }
  EXPECT_EQ(cos_q_pattern(-0.2, 3.0), 0.0);
  EXPECT_DOUBLE_EQ(cos_q_pattern(0.5, 3.0), 0.125);
}

TEST(OrientedRis, TiltWithPerStepPhasesCostsCosToTheTwoQ) {
  // GN and BS straight below; body pitched by alpha: both angles are alpha, and re-aligned
  // phases leave only the element pattern, cos^q(alpha)^2.
  const LinkModel lm = model(Payload::ris);
  OrientedModel om = aware();
  om.ris.phase_tracking = PhaseTracking::step;
  const Eigen::Vector3d gn{0, 0, 0}, bs{0, 0, 15};
  const double level = evaluate_oriented(lm, om, gn, pose_at(kUav), bs, pose_at(kUav), {}).snr;
  for (double alpha_deg : {2.0, 5.0, 10.0, 20.0}) {
    const double a = alpha_deg * kPi / 180.0;
    const Pose tilted = pose_at(kUav, rotation_rpy(0.0, a, 0.0));
    const double s = evaluate_oriented(lm, om, gn, tilted, bs, pose_at(kUav), {}).snr;
    EXPECT_NEAR(s / level, std::pow(std::cos(a), 6.0), 1e-12) << alpha_deg;
  }
}

TEST(OrientedRis, ArrayFactorMatchesElementByElementSum) {
  // Phases set for one geometry, the panel then tilted and moved: the Dirichlet closed form
  // against the sum of M phasors with exact (spherical) path lengths.
  const double lambda = 0.125, k = 2.0 * kPi / lambda;
  OrientedModel om = aware();
  const RisArray& ris = om.ris;
  const Eigen::Vector3d gn{150, 60, 0}, bs{0, 0, 15};
  const Pose aligned = pose_at(kUav);
  const Pose flown = pose_at({2.0, -1.0, 100.5}, rotation_rpy(0.03, 0.06, 0.0));
  const auto element_offsets = [&](const Pose& p, int c, int r) {
    const Eigen::Vector3d local((c - 0.5 * (ris.columns - 1)) * ris.spacing_m,
                                (r - 0.5 * (ris.rows - 1)) * ris.spacing_m, 0.0);
    return Eigen::Vector3d(p.p_world_m + p.R_world_body * ris.R_body_panel * local);
  };
  std::complex<double> sum = 0.0;
  for (int c = 0; c < ris.columns; ++c) {
    for (int r = 0; r < ris.rows; ++r) {
      const Eigen::Vector3d e0 = element_offsets(aligned, c, r);
      const Eigen::Vector3d e1 = element_offsets(flown, c, r);
      const double phase0 = k * ((gn - e0).norm() + (bs - e0).norm());
      const double phase1 = k * ((gn - e1).norm() + (bs - e1).norm());
      sum += std::polar(1.0, phase1 - phase0);
    }
  }
  const double m = static_cast<double>(ris.rows * ris.columns);
  const double brute = std::norm(sum) / (m * m);
  OrientedDetail d;
  evaluate_oriented(model(Payload::ris), om, gn, flown, bs, aligned, {}, &d);
  EXPECT_GT(brute, 0.05);  // a real loss, not a null
  EXPECT_LT(brute, 0.9);
  EXPECT_NEAR(d.array_factor, brute, 0.01);
  // Re-aligned at the flown pose there is no loss.
  om.ris.phase_tracking = PhaseTracking::step;
  evaluate_oriented(model(Payload::ris), om, gn, flown, bs, aligned, {}, &d);
  EXPECT_EQ(d.array_factor, 1.0);
}

TEST(OrientedLink, AttitudeUnawareFreeSpaceIsTheIdealLinkBitForBit) {
  OrientedModel om;  // attitude_aware false, free space
  Rng rng(7);
  for (Payload payload : {Payload::ris, Payload::fdr}) {
    const LinkModel lm = model(payload, -84.0);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d gn(rng.uniform(-375, 375), rng.uniform(-375, 375), 0.0);
      const Eigen::Vector3d uav(rng.uniform(-375, 375), rng.uniform(-375, 375), 100.0);
      const Pose tilted = pose_at(uav, rotation_rpy(rng.uniform(-1, 1), rng.uniform(-1, 1), 0));
      const LinkSample a = evaluate(lm, gn, uav, {0, 0, 15});
      const LinkSample b = evaluate_oriented(lm, om, gn, tilted, {0, 0, 15}, pose_at(kUav), {});
      EXPECT_EQ(a.snr, b.snr);
      EXPECT_EQ(a.rate_bps, b.rate_bps);
      EXPECT_EQ(a.relay_power_w, b.relay_power_w);
      EXPECT_EQ(a.gamma1, b.gamma1);
      EXPECT_EQ(a.gamma2, b.gamma2);
    }
  }
}

TEST(OrientedFdr, IsotropicAntennasIgnoreAttitude) {
  const LinkModel lm = model(Payload::fdr, -84.0);
  const OrientedModel om = aware();  // fdr.pattern isotropic
  const Eigen::Vector3d gn{200, 100, 0}, bs{0, 0, 15};
  const LinkSample ideal = evaluate(lm, gn, kUav, bs);
  const Pose tilted = pose_at(kUav, rotation_rpy(0.3, -0.2, 1.0));
  EXPECT_EQ(evaluate_oriented(lm, om, gn, tilted, bs, tilted, {}).snr, ideal.snr);
}

TEST(OrientedFdr, PatchAntennasAtBoresightGainTwoQPlusOneOnEachHop) {
  LinkModel lm = model(Payload::fdr, -84.0);
  lm.fdr.sic = 0.0;              // gamma_1 linear in the receive gain
  lm.fdr.relay_max_power_w = 1e-3;
  OrientedModel om = aware();
  om.fdr.pattern = AntennaPattern::cos_q;
  om.fdr.pattern_q = 2.0;
  const Eigen::Vector3d gn{0, 0, 0}, bs{0, 0, 15};  // straight below the downward boresight
  OrientedDetail d;
  const LinkSample s = evaluate_oriented(lm, om, gn, pose_at(kUav), bs, pose_at(kUav), {}, &d);
  EXPECT_DOUBLE_EQ(d.gain_in, 6.0);
  EXPECT_DOUBLE_EQ(d.gain_out, 6.0);
  const double pu = fdr_optimal_relay_power_w(lm.params, lm.fdr, 100.0, 85.0, 6.0, 6.0);
  EXPECT_EQ(s.relay_power_w, pu);
  EXPECT_NEAR(s.gamma1 / fdr_gamma1(lm.params, lm.fdr, 100.0, pu), 6.0, 1e-12);
  EXPECT_NEAR(s.gamma2 / fdr_gamma2(lm.params, lm.fdr, 85.0, pu), 6.0, 1e-12);
  // Pitched by 30 degrees: cos^2(30 deg) = 0.75 of the boresight gain on both hops.
  const Pose tilted = pose_at(kUav, rotation_rpy(0.0, kPi / 6.0, 0.0));
  evaluate_oriented(lm, om, gn, tilted, bs, tilted, {}, &d);
  EXPECT_NEAR(d.gain_in, 4.5, 1e-12);
  EXPECT_NEAR(d.theta_out_rad, kPi / 6.0, 1e-12);
}

TEST(AirToGround, LineOfSightProbabilityFollowsAlHouraniSigmoid) {
  // Urban (a = 9.61, b = 0.16): P_LoS(45 deg) by hand.
  const double p45 = 1.0 / (1.0 + 9.61 * std::exp(-0.16 * (45.0 - 9.61)));
  EXPECT_NEAR(los_probability(A2gEnvironment::urban, kPi / 4.0), p45, 1e-12);
  for (A2gEnvironment e : {A2gEnvironment::suburban, A2gEnvironment::urban,
                           A2gEnvironment::dense_urban, A2gEnvironment::highrise_urban}) {
    double last = 0.0;
    for (int deg = 0; deg <= 90; deg += 5) {
      const double p = los_probability(e, deg * kPi / 180.0);
      EXPECT_GT(p, last);
      last = p;
    }
    EXPECT_GT(last, 0.8);  // highrise urban: 0.85 overhead
  }
  // Higher buildings block more at the same elevation.
  EXPECT_GT(los_probability(A2gEnvironment::suburban, 0.3),
            los_probability(A2gEnvironment::highrise_urban, 0.3));
}

TEST(AirToGround, HopGainsHaveTheMixtureMeanAndAreDeterministicPerSeed) {
  OrientedModel om;
  om.channel = Channel::air_to_ground;
  om.a2g.environment = A2gEnvironment::urban;
  om.a2g.rician_k = 10.0;
  const Eigen::Vector3d gn{200, 0, 0}, uav{0, 0, 100}, bs{0, 0, 15};
  const double elevation = std::atan2(100.0, 200.0);
  const double p = los_probability(om.a2g.environment, elevation);
  const double expected = p * db_to_linear(-1.0) + (1.0 - p) * db_to_linear(-20.0);
  Rng rng(42), again(42), other(43);
  double sum = 0.0;
  const int n = 40000;
  bool differs = false;
  for (int i = 0; i < n; ++i) {
    const HopGains g = draw_hop_gains(om, gn, uav, bs, rng);
    const HopGains h = draw_hop_gains(om, gn, uav, bs, again);
    const HopGains o = draw_hop_gains(om, gn, uav, bs, other);
    ASSERT_EQ(g.hop1, h.hop1);
    ASSERT_EQ(g.hop2, h.hop2);
    differs = differs || o.hop1 != g.hop1;
    sum += g.hop1;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / n / expected, 1.0, 0.03);
  // Free space draws nothing and leaves both hops at 1.
  Rng untouched(42);
  const HopGains fs = draw_hop_gains(OrientedModel{}, gn, uav, bs, untouched);
  EXPECT_EQ(fs.hop1, 1.0);
  EXPECT_EQ(fs.hop2, 1.0);
  EXPECT_EQ(untouched.next_u64(), Rng(42).next_u64());
}

TEST(AirToGround, RicianFadingSpreadShrinksWithK) {
  // Var |h|^2 = (1 + 2K) / (1 + K)^2 for unit-mean Rician power; check at K = 0 and K = 10
  // with an overhead hop (P_LoS ~ 1 in suburban) so the excess loss is the LoS one.
  const Eigen::Vector3d gn{0, 0, 0}, uav{0, 0, 100}, bs{0, 0, 15};
  for (double k : {0.0, 10.0}) {
    OrientedModel om;
    om.channel = Channel::air_to_ground;
    om.a2g.environment = A2gEnvironment::suburban;
    om.a2g.rician_k = k;
    Rng rng(5);
    const double scale = db_to_linear(-0.1);
    double s1 = 0.0, s2 = 0.0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
      const double x = draw_hop_gains(om, gn, uav, bs, rng).hop1 / scale;
      s1 += x;
      s2 += x * x;
    }
    const double mean = s1 / n, var = s2 / n - mean * mean;
    EXPECT_NEAR(mean, 1.0, 0.03) << k;
    EXPECT_NEAR(var, (1.0 + 2.0 * k) / ((1.0 + k) * (1.0 + k)), 0.06) << k;
  }
}

TEST(OrientedNames, EveryChoiceHasOneName) {
  EXPECT_EQ(name_of(kPhaseTrackingNames, PhaseTracking::step), "step");
  EXPECT_EQ(name_of(kChannelNames, Channel::air_to_ground), "air_to_ground");
  EXPECT_EQ(name_of(kAntennaPatternNames, AntennaPattern::cos_q), "cos_q");
  EXPECT_EQ(name_of(kA2gEnvironmentNames, A2gEnvironment::highrise_urban), "highrise_urban");
}

}  // namespace
}  // namespace skyrelay::radio
