// JSON text is checked where it is written: no NaN or Inf, which JSON cannot hold.

#include "skyrelay/common/json_text.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <string>

namespace skyrelay {
namespace {

TEST(JsonText, FiniteNumbersAndUnknownsAsNullAreWritten) {
  nlohmann::json j{
      {"energy_j", 1.5},
      {"eta_s", number_or_null<nlohmann::json>(std::numeric_limits<double>::quiet_NaN())},
      {"path", "a\tb"}};
  EXPECT_EQ(json_text(j), R"({"energy_j":1.5,"eta_s":null,"path":"a\tb"})");
  EXPECT_EQ(nlohmann::json::parse(json_text(j, 2)), j);
}

TEST(JsonText, ANonFiniteNumberIsRefusedNamingItsKey) {
  nlohmann::json j;
  j["summary"]["shards"] = nlohmann::json::array({1.0, std::numeric_limits<double>::infinity()});
  try {
    (void)json_text(j);
    ADD_FAILURE() << "Inf written";
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("summary.shards[1]"), std::string::npos) << e.what();
  }
  nlohmann::ordered_json o{{"r_min_bits", std::numeric_limits<double>::quiet_NaN()}};
  EXPECT_THROW((void)json_text(o), std::domain_error);
}

}  // namespace
}  // namespace skyrelay
