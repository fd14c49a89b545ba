// Fuzzes a sweep folder's files as input: the input is split at NUL bytes into the folder's
// journal.txt, progress.txt, shards/journal-0-of-2.txt and shards/progress-1-of-2.txt, written
// beside the frozen spec of a tiny sweep; then cosim::collect_journals, sweep_status and
// merge_sweep read them (as `sweep status`, `merge` and a resume do) and the aggregation
// runs over what they kept. A bug is anything but a result or a SweepError: another
// exception (an H5Error: a record the reader kept that sweep.h5 cannot hold), a crash, a
// hang or a sanitizer report.
//
// The first byte holds flags, so that the fuzzer reaches past what it cannot guess:
//   bit 0: the journals get this sweep's header line (its hash) before their bytes;
//   bit 1: each journal line's trailing checksum is replaced by the right CRC-32C of the
//          rest, so the record fields themselves are fuzzed.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/sweep.hpp"
#include "sweep_journal.hpp"

namespace {

namespace cosim = skyrelay::cosim;
namespace fs = std::filesystem;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "sweep_dir_fuzz: %s\n%s\n", what, detail.c_str());
  std::abort();
}

// Hover plans of two layouts at two grid points: 4 instances, every record extra.
constexpr const char* kSweep = R"(
name: fuzz
base: default
scenario:
  planner.algorithm: hover
monte_carlo: 2
seed: 3
grid:
  payload.antennas: [2, 4]
record: [gn_bits, layout, trajectory]
)";

/// The folder every input is written into, made once and removed at exit.
struct Folder {
  fs::path dir;
  cosim::SweepSpec spec;
  Folder()
      : dir(fs::temp_directory_path() / ("skyrelay-sweep-dir-fuzz-" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir / "shards");
    spec = cosim::parse_sweep(kSweep, (dir / "fuzz.yaml").string());
    cosim::write_sweep_dir_spec(spec, dir);
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  Folder(const Folder&) = delete;
  Folder& operator=(const Folder&) = delete;
};

const Folder& folder() {
  static const Folder f;
  return f;
}

std::string header(const cosim::SweepSpec& spec) {
  return "skyrelay-sweep-journal 2 " + spec.hash() + " fuzz\n";
}

/// Each complete line's last field replaced by "#" + the CRC-32C of the rest.
std::string with_checksums(const std::string& text) {
  std::string out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      out.append(text, pos, std::string::npos);
      break;
    }
    const std::string line = text.substr(pos, nl - pos);
    const std::size_t sp = line.rfind(' ');
    const std::string body = sp == std::string::npos ? line : line.substr(0, sp);
    char sum[16];
    std::snprintf(sum, sizeof sum, " #%08x", static_cast<unsigned>(cosim::detail::crc32c(body)));
    out += body + sum + "\n";
    pos = nl + 1;
  }
  return out;
}

void put(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Folder& f = folder();
  const unsigned flags = data[0];
  std::vector<std::string> parts(1);
  for (std::size_t i = 1; i < size; ++i) {
    if (data[i] == 0 && parts.size() < 4) {
      parts.emplace_back();
    } else {
      parts.back().push_back(static_cast<char>(data[i]));
    }
  }
  parts.resize(4);
  for (const int j : {0, 2}) {
    if (flags & 2u)
      parts[static_cast<std::size_t>(j)] = with_checksums(parts[static_cast<std::size_t>(j)]);
    if (flags & 1u)
      parts[static_cast<std::size_t>(j)] = header(f.spec) + parts[static_cast<std::size_t>(j)];
  }
  const cosim::SweepDir d{f.dir};
  std::error_code ec;
  fs::remove(d.h5(), ec);
  put(d.journal({}), parts[0]);
  put(d.progress({}), parts[1]);
  put(d.journal({0, 2}), parts[2]);
  put(d.progress({1, 2}), parts[3]);

  try {
    const cosim::Collected c = cosim::collect_journals(f.spec, f.dir);
    if (c.results.size() != f.spec.instances() || c.done.size() != f.spec.instances())
      fail("collect_journals: counts do not match the sweep", parts[0]);
    (void)cosim::aggregate_sweep(f.spec, c.results, c.done);
  } catch (const cosim::SweepError&) {
  } catch (const std::exception& e) {
    fail("collect_journals threw something other than SweepError:", e.what());
  }
  try {
    (void)cosim::sweep_status(f.dir);
  } catch (const cosim::SweepError&) {
  } catch (const std::exception& e) {
    fail("sweep_status threw something other than SweepError:", e.what());
  }
  try {
    const cosim::MergeOutcome m = cosim::merge_sweep(f.spec, f.dir);
    // What merge wrote opens again and says how much it holds.
    const cosim::H5Reader r(m.h5_path);
    if (r.attr_int("/", "done") != static_cast<std::int64_t>(m.done))
      fail("sweep.h5's done differs from the merge's", std::to_string(m.done));
    // A second merge of the same folder holds the same and so is allowed.
    (void)cosim::merge_sweep(f.spec, f.dir);
  } catch (const cosim::SweepError&) {
  } catch (const std::exception& e) {
    fail("merge_sweep threw something other than SweepError:", e.what());
  }
  return 0;
}
