#pragma once
// The run log: OUT/run.h5, readable by h5py and MATLAB. Its layout (every dataset and
// attribute with type, shape, units, description and when it is present) is defined once,
// in log_layout.hpp; `skyrelay info --layout` prints it as JSON. Strings are variable-length
// UTF-8; series are chunked and compressed and share /sim/time_s as their time axis.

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

/// The same as one JSON object: {"file", "run_log": bool, "attributes": {layout key: value}
/// (run logs only; non-finite numbers are null), "datasets": [{path, shape, units,
/// description}]}. Throws H5Error.
std::string describe_log_json(const std::filesystem::path& file);

}  // namespace skyrelay::cosim
