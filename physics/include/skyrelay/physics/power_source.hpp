#pragma once
// Where a rigid-body flight's motor power comes from (physics.power); see vehicle.hpp.

#include "skyrelay/common/names.hpp"

namespace skyrelay::physics {

/// bemt: blade-element rotors, brushless motors and the battery circuit of a vehicle file.
/// table_fit: the paper's Table I fit per motor with a first-order thrust lag.
enum class PowerSource { bemt, table_fit };

/// The one name table (scenario keys, logs, summaries).
inline constexpr NameTable<PowerSource, 2> kPowerSourceNames{
    {{"bemt", PowerSource::bemt}, {"table_fit", PowerSource::table_fit}}};

/// "bemt" or "table_fit".
constexpr const char* to_string(PowerSource p) {
  return name_of(kPowerSourceNames, p).data();  // the table's literals are NUL-terminated
}

}  // namespace skyrelay::physics
