#pragma once
// Internals shared by the sweep engine's files: text files written atomically, the frozen
// sweep of a folder, progress files.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "skyrelay/cosim/sweep.hpp"

namespace skyrelay::cosim::detail {

inline std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& x : v) {
    if (!out.empty()) out += sep;
    out += x;
  }
  return out;
}

/// Sorted integers as ranges, "0-3,7,9-10" (sep ",") or "0-3, 7, 9-10" (sep ", "); at most
/// max_items ranges, then ", ...".
template <typename Int>
std::string ranges_text(const std::vector<Int>& ids, const char* sep,
                        std::size_t max_items = static_cast<std::size_t>(-1)) {
  std::string out;
  std::size_t k = 0, items = 0;
  while (k < ids.size() && items < max_items) {
    std::size_t e = k;
    while (e + 1 < ids.size() && ids[e + 1] == ids[e] + 1) ++e;
    if (!out.empty()) out += sep;
    out += std::to_string(ids[k]);
    if (e > k) {
      out += '-';
      out += std::to_string(ids[e]);
    }
    ++items;
    k = e + 1;
  }
  if (k < ids.size()) out += ", ...";
  return out;
}

/// Writes `text` to `file` through an exclusively created temporary file in the same
/// folder, then renames it into place: a reader sees the old or the new file, never a
/// half one, and a planted link at `file` is replaced, never followed. Throws SweepError.
void write_text_atomic(const std::filesystem::path& file, const std::string& text);

/// The whole file, or nullopt if it does not exist. Refuses a symbolic link and files above
/// `max_bytes`. Throws SweepError.
std::optional<std::string> read_text_nofollow(const std::filesystem::path& file,
                                              std::uintmax_t max_bytes = 64u << 20);

/// parse_sweep with the base scenario's text given (as frozen in a folder's spec).
SweepSpec parse_sweep_with_base(const std::string& text, const std::string& file,
                                const std::vector<std::string>& sets, const std::string& base_yaml);

/// A run's progress as its folder records it (DIR/progress.txt, shards/progress-I-of-N.txt).
struct ProgressRecord {
  Shard shard;
  double started_unix_s = 0.0, updated_unix_s = 0.0;
  std::size_t done = 0, total = 0, resumed = 0, run = 0;
  int jobs = 0;
  bool finished = false;
  std::string host;
  long pid = 0;
};
std::string encode_progress(const ProgressRecord& p);
/// Strict: nullopt, and "LINE: why" in `error` if given, for anything encode_progress
/// does not write.
std::optional<ProgressRecord> decode_progress(const std::string& text,
                                              std::string* error = nullptr);
/// True only if `host` is this machine and no process `pid` exists: a shard that died
/// without marking its progress finished.
bool process_gone_on_this_host(const std::string& host, long pid);

/// collect_journals, with the caller's own journal records (already read, moved from) in
/// place of reading `own` again.
void collect_other_journals(const SweepSpec& spec, const std::filesystem::path& dir,
                            const std::filesystem::path& own,
                            std::vector<InstanceResult>& own_records, Collected& c);

/// Throws SweepError if `file` is this sweep's sweep.h5 with an instance done that `done`
/// (g * M + m, nonzero = done) lacks: writing it would lose results.
void refuse_losing_instances(const std::filesystem::path& file, const SweepSpec& spec,
                             const std::vector<std::int32_t>& done);

/// Wall-clock time (Unix seconds): progress files are read by other processes and hosts.
double unix_now_s();

}  // namespace skyrelay::cosim::detail
