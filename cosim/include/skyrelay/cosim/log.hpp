#pragma once
// The run log: OUT/run.h5, readable by h5py and MATLAB. Its layout (every dataset and
// attribute with type, shape, units, description and when it is present) is defined once,
// in log_layout.hpp; `skyrelay info --layout` prints it as JSON. Strings are variable-length
// UTF-8; series are chunked and compressed and share /sim/time_s as their time axis.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "skyrelay/cosim/log_layout.hpp"
#include "skyrelay/cosim/run.hpp"

namespace skyrelay::cosim {

/// skyrelay's version string, as written into every log.
const char* version();

/// Receives the entries of a run log with their values, in the layout's order. Numbers are
/// row-major in `dims` (the entry's shape at this record's sizes). `in_record`: the data
/// lives in the RunRecord or Plan visited (a reader may keep a view of it while that lives);
/// otherwise it is computed for the call and gone after it.
class RunLogVisitor {
 public:
  virtual ~RunLogVisitor() = default;
  virtual void dataset(const run_log::Entry& e, std::span<const double> data,
                       const std::vector<std::uint64_t>& dims, bool in_record) = 0;
  virtual void dataset(const run_log::Entry& e, std::span<const std::int32_t> data,
                       const std::vector<std::uint64_t>& dims, bool in_record) = 0;
  virtual void attribute(const run_log::Entry& e, double value) = 0;
  virtual void attribute(const run_log::Entry& e, std::int64_t value) = 0;
  virtual void attribute(const run_log::Entry& e, const std::string& value) = 0;
};

/// Every entry of the run log of `record`, with its value: the one definition of what a run
/// log holds. write_run_log is this with an HDF5 visitor; the Python module builds its
/// arrays from it.
void visit_run_log(const RunRecord& record, RunLogVisitor& visitor);

/// The /plan entries (datasets, attributes and the attributes of /plan/served_gn) of a plan.
void visit_plan_log(const planner::Plan& plan, RunLogVisitor& visitor);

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
