#pragma once
// The run log: OUT/run.h5, readable by h5py and MATLAB. Layout (every dataset has a
// `units` attribute; time series are chunked and compressed):
//   /            attrs skyrelay_version, scenario (resolved YAML), seed, engine
//   /scenario    gn_position_m (K,3), bs_position_m (3); attrs area_side_m, altitude_m,
//                payload ("ris" | "fdr"), payload_size (RIS elements or FDR antennas)
//   /plan        position_m (N,3), served_gn (N, -1 = idle), slot_power_w, slot_rate_bps,
//                slot_speed_mps, slot_relay_power_w, slot_snr_db (N), gn_bits (K);
//                attrs slots, slot_s, r_min_bits, energy_j, algorithm, schedule, ...
//   /sim         time_s (T), position_m, velocity_mps, reference_position_m (T,3),
//                power_w, energy_j (T); rigid body: attitude_wxyz (T,4),
//                body_rate_radps (T,3), motor_thrust_n, motor_power_w (T,4)
//   /validation  slot_energy_sim_j (N), slot_energy_model_j (N); attrs energy_sim_j,
//                energy_model_j, rel_error (sim vs model), power_model
//   /radio       served_gn (T), snr_db (T, NaN when idle), rate_bps, relay_power_w (T),
//                gn_bits (K); attr r_min_bits
//                radio v2 (radio.attitude_aware or radio.channel != free_space), per step:
//                theta_in_rad, theta_out_rad (incidence / reflection angle in the panel
//                frame; FDR: from the boresight), gain_in, gain_out (pattern gains),
//                array_factor, hop1_gain, hop2_gain (T); per slot: slot_snr_planned_db,
//                slot_snr_flown_db, slot_bits_planned, slot_bits_flown (N); attrs
//                attitude_aware, channel, phase_tracking, channel_seed (a uint64 stored as int64, like seed)

#include <filesystem>
#include <string>

#include "skyrelay/cosim/run.hpp"

namespace skyrelay::cosim {

/// skyrelay's version string, as written into every log.
const char* version();

/// Writes the run log atomically (temporary file, then rename). Throws H5Error.
void write_run_log(const std::filesystem::path& file, const RunRecord& record);

/// Human summary of any HDF5 log: the run's headline numbers when it is a skyrelay
/// run log, then every group and dataset with its shape and units. Throws H5Error.
std::string describe_log(const std::filesystem::path& file);

}  // namespace skyrelay::cosim
