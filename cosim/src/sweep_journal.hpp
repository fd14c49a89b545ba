#pragma once
// The sweep journal: DIR/journal.txt, an append-only text file of finished instances.
//
//   line 1:  skyrelay-sweep-journal 1 <hash> <name>
//   then:    one record per instance, fields separated by single spaces, numbers as
//            shortest round-trip text (bit-exact), the reason percent-encoded, and a
//            trailing "#<crc32c>" (8 hex digits) of the rest of the line. Version 1
//            journals ended records in "*<fnv64>"; both are read.
// Each record is written with one fwrite and flushed, so a killed process leaves at
// most a torn last line, which the reader drops (and the writer truncates). A complete
// line that fails its checksum or does not parse is reported (file:line) and skipped.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "skyrelay/cosim/sweep.hpp"

namespace skyrelay::cosim::detail {

std::uint64_t fnv1a64(std::string_view text, std::uint64_t h = 0xcbf29ce484222325ull);
/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), as iSCSI and ext4 use it:
/// crc32c("123456789") = 0xE3069283.
std::uint32_t crc32c(std::string_view text);

std::string encode_record(const InstanceResult& r);
/// False if the line is torn or corrupt (bad checksum, a field missing, extra or out of
/// range); never reads past the line.
bool decode_record(const std::string& line, InstanceResult& r);

/// Reads the records of a journal without locking or changing it (another process may be
/// appending: a torn last line is dropped). Returns false if the file does not exist.
/// Each complete line that is not a valid record is skipped and described, as
/// "FILE:LINE: ...", in `skipped` (if given). Throws SweepError for a file that is not a
/// journal or one of another sweep, a link, or not a regular file.
bool read_journal(const std::filesystem::path& file, const std::string& hash,
                  std::vector<InstanceResult>& records,
                  std::vector<std::string>* skipped = nullptr);

class Journal {
 public:
  /// Opens (creating if missing) the journal for the sweep with `hash`, reads its records
  /// into `records`, truncates a torn tail and locks the file against a second sweep
  /// process. Throws SweepError for another sweep's journal or a locked one.
  Journal(const std::filesystem::path& file, const std::string& hash, const std::string& name,
          std::vector<InstanceResult>& records, std::vector<std::string>* skipped = nullptr);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Appends one record and flushes it to the OS. Not thread-safe: callers serialise.
  void append(const InstanceResult& r);

 private:
  std::filesystem::path file_;
  std::FILE* out_ = nullptr;
  int lock_fd_ = -1;
};

}  // namespace skyrelay::cosim::detail
