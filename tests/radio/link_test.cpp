#include "skyrelay/radio/link.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "skyrelay/common/units.hpp"

namespace skyrelay::radio {
namespace {

LinkParams paper_params(double noise_dbm) {
  LinkParams p;
  p.noise_power_w = dbm_to_w(noise_dbm);
  return p;
}

TEST(Radio, ReferenceGainIsLambdaOverFourPiSquared) {
  const LinkParams p;
  EXPECT_NEAR(p.reference_gain(), std::pow(0.125 / (4 * kPi), 2), 1e-18);
  EXPECT_NEAR(linear_to_db(p.reference_gain()), -40.04, 0.01);  // ~ -40 dB at 2.4 GHz, 1 m
}

TEST(Radio, RisSnrMatchesHandDerivedValue) {
  // eq. (6) by hand: M = 1400, d1 = 100 m, d2 = 85 m, sigma^2 = -114 dBm, P_t = 0 dBm.
  const LinkParams p = paper_params(-114.0);
  const double c0 = std::pow(0.125 / (4 * kPi), 2);
  const double gamma_t = 1e-3 / dbm_to_w(-114.0);
  const double expected = gamma_t * c0 * c0 * 1400.0 * 1400.0 / std::pow(100.0 * 85.0, 2);
  EXPECT_NEAR(ris_snr(p, {1400}, 100.0, 85.0) / expected, 1.0, 1e-12);
  // 2.5e11 * (9.9e-5)^2 * 1.96e6 / 7.2e7 ~ 67 (18.2 dB): high SNR, as the paper's
  // log2(1+z) ~ log2(z) step assumes.
  EXPECT_NEAR(linear_to_db(expected), 18.24, 0.01);
}

TEST(Radio, RisSnrScalesWithElementsSquaredAndInverseDistanceProduct) {
  const LinkParams p = paper_params(-114.0);
  EXPECT_NEAR(ris_snr(p, {1000}, 120, 90) / ris_snr(p, {500}, 120, 90), 4.0, 1e-12);
  EXPECT_NEAR(ris_snr(p, {1000}, 240, 90) / ris_snr(p, {1000}, 120, 90), 0.25, 1e-12);
}

TEST(Radio, RemarkOneEqualisesTheTwoHops) {
  const LinkParams p = paper_params(-84.0);
  FdrParams f;
  f.relay_max_power_w = 1.0;  // large cap so the optimum is interior
  for (double d1 : {100.0, 250.0, 500.0}) {
    for (double d2 : {85.0, 200.0, 400.0}) {
      const double pu = fdr_optimal_relay_power_w(p, f, d1, d2);
      ASSERT_GT(pu, 0.0);
      ASSERT_LT(pu, f.relay_max_power_w);
      EXPECT_NEAR(fdr_gamma1(p, f, d1, pu) / fdr_gamma2(p, f, d2, pu), 1.0, 1e-9);
    }
  }
}

TEST(Radio, RemarkOneMatchesPaperClosedForm) {
  // The paper's eq. (13), n_p = 2, G = 1, d_0 = 1.
  const LinkParams p = paper_params(-84.0);
  FdrParams f;
  f.relay_max_power_w = 1.0;
  const double d1 = 300.0, d2 = 150.0, s2 = p.noise_power_w, s = std::sqrt(s2);
  const double w = f.sic, pt = p.gn_tx_power_w;
  const double paper =
      (-d1 * s2 + s * std::sqrt(d1 * d1 * s2 + 4 * w * pt * d2 * d2 * f.antennas_rx)) /
      (2 * f.antennas_tx * w * d1);
  EXPECT_NEAR(fdr_optimal_relay_power_w(p, f, d1, d2) / paper, 1.0, 1e-6);
}

TEST(Radio, RelayPowerIsClippedToMax) {
  const LinkParams p = paper_params(-84.0);
  FdrParams f;  // P_max = 1 mW
  // Far from the BS, close to the GN: the equalising power would exceed P_max.
  EXPECT_DOUBLE_EQ(fdr_optimal_relay_power_w(p, f, 100.0, 5000.0), f.relay_max_power_w);
  // When clipped, the second hop limits the SNR.
  const LinkSample s = evaluate({Payload::fdr, p, {}, f}, {0, 0, 0}, {0, 0, 100}, {5000, 0, 100});
  EXPECT_DOUBLE_EQ(s.relay_power_w, f.relay_max_power_w);
  EXPECT_LT(s.gamma2, s.gamma1);
  EXPECT_DOUBLE_EQ(s.snr, s.gamma2);
}

TEST(Radio, RelayPowerStaysFiniteWithoutSelfInterference) {
  const LinkParams p = paper_params(-84.0);
  FdrParams f;
  f.sic = 0.0;
  f.relay_max_power_w = 1.0;
  // omega = 0: gamma_1 = gamma_2 gives P_u = P_t G_t A_r d2^2 / (A_t G_r d1^2).
  const double pu = fdr_optimal_relay_power_w(p, f, 200.0, 100.0);
  EXPECT_NEAR(pu, 1e-3 * 6 * 100.0 * 100.0 / (6 * 200.0 * 200.0), 1e-15);
}

TEST(Radio, RateIsZeroBelowThresholdAndShannonAbove) {
  LinkParams p;
  p.snr_threshold = db_to_linear(10.0);
  EXPECT_EQ(rate_bps(p, 9.0), 0.0);
  EXPECT_NEAR(rate_bps(p, 15.0), 1e6 * 4.0, 1e-6);
  EXPECT_EQ(rate_bps(p, std::nan("")), 0.0);
}

TEST(Radio, RisRateIsMonotoneInElements) {
  const LinkModel base{Payload::ris, paper_params(-114.0), {}, {}};
  double last = 0.0;
  for (int m = 800; m <= 1600; m += 100) {  // below ~650 this GN is in outage
    LinkModel lm = base;
    lm.ris.elements = m;
    const double r = evaluate(lm, {300, 200, 0}, {0, 0, 100}, {0, 0, 15}).rate_bps;
    EXPECT_GT(r, last) << "M = " << m;
    last = r;
  }
}

TEST(Radio, FdrRateIsMonotoneInAntennas) {
  const LinkModel base{Payload::fdr, paper_params(-114.0), {}, {}};
  double last = 0.0;
  for (int an = 2; an <= 12; an += 2) {
    LinkModel lm = base;
    lm.fdr.antennas_rx = lm.fdr.antennas_tx = an / 2;
    const double r = evaluate(lm, {300, 200, 0}, {0, 0, 100}, {0, 0, 15}).rate_bps;
    EXPECT_GT(r, last) << "A_n = " << an;
    last = r;
  }
}

TEST(Radio, FdrAtPaperHoverPointIsAboveRisAtSameNoise) {
  // The paper's headline: at -114 dBm the FDR's r_min (100-200 Mbit) beats the RIS (0-100).
  const LinkParams p = paper_params(-114.0);
  const LinkSample fdr =
      evaluate({Payload::fdr, p, {}, {}}, {300, 200, 0}, {0, 0, 100}, {0, 0, 15});
  const LinkSample ris =
      evaluate({Payload::ris, p, {1400}, {}}, {300, 200, 0}, {0, 0, 100}, {0, 0, 15});
  EXPECT_GT(fdr.rate_bps, ris.rate_bps);
}

}  // namespace
}  // namespace skyrelay::radio
