#include "skyrelay/common/units.hpp"

#include <gtest/gtest.h>

namespace skyrelay {
namespace {

TEST(Units, DbmRoundTripsThroughWatts) {
  EXPECT_DOUBLE_EQ(dbm_to_w(0.0), 1e-3);
  EXPECT_NEAR(dbm_to_w(-84.0), 3.981071705534973e-12, 1e-24);
  EXPECT_NEAR(w_to_dbm(dbm_to_w(-114.0)), -114.0, 1e-12);
}

TEST(Units, DbRatios) {
  EXPECT_NEAR(db_to_linear(-90.0), 1e-9, 1e-24);
  EXPECT_NEAR(linear_to_db(100.0), 20.0, 1e-12);
}

TEST(Units, SpeedAndEnergy) {
  EXPECT_NEAR(kmh_to_mps(62.0), 17.2222222222, 1e-9);
  EXPECT_DOUBLE_EQ(wh_to_j(45.0), 162000.0);
}

}  // namespace
}  // namespace skyrelay
