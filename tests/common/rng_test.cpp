#include "skyrelay/common/rng.hpp"

#include <gtest/gtest.h>

namespace skyrelay {
namespace {

TEST(Rng, SameSeedSameSequence) {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(Rng, DifferentSeedsDiffer) {
  Rng a(1), b(2);
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += a.next_u64() == b.next_u64();
  EXPECT_EQ(equal, 0);
}

TEST(Rng, UniformStaysInRangeWithMeanOneHalf) {
  Rng r(7);
  double sum = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  // Standard error of the mean is 1/sqrt(12 n) ~ 6.5e-4; allow 5 sigma.
  EXPECT_NEAR(sum / n, 0.5, 3.3e-3);
}

TEST(Rng, FirstOutputIsPinned) {
  // Pins the bits so that a change of generator (which would silently change every
  // placed GN layout and Monte Carlo result) fails here.
  // Reference values computed independently (Python) from the published algorithms.
  EXPECT_EQ(Rng(1).next_u64(), 0xB3F2AF6D0FC710C5ull);
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
}

TEST(Rng, DerivedSeedsAreDistinctAndStable) {
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
  EXPECT_NE(derive_seed(1, 0), derive_seed(2, 0));
  EXPECT_EQ(derive_seed(5, 9), derive_seed(5, 9));
}

}  // namespace
}  // namespace skyrelay
