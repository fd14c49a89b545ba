#include "skyrelay/cosim/h5.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "skyrelay/cosim/log.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;

// An interpreter that can import h5py, or "" if none. pyenv shims may shadow the
// Debian python3 that has python3-h5py, so try that one explicitly too.
const std::string& python_with_h5py() {
  static const std::string found = [] {
    for (const char* py : {"python3", "/usr/bin/python3"}) {
      const std::string cmd = std::string(py) + " -c 'import h5py' >/dev/null 2>&1";
      if (std::system(cmd.c_str()) == 0) return std::string(py);
    }
    return std::string();
  }();
  return found;
}

std::string quoted(const fs::path& p) {
  std::string s = "'";  // appended, not "'" + ...: GCC 12 warns falsely (-Wrestrict) on that
  s += p.string();
  s += '\'';
  return s;
}

// A fresh folder per test (ctest runs each test in its own process, hence the pid).
class H5Layer : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("skyrelay_h5_" + std::string(info->name()) + "_" + std::to_string(::getpid()) + "_" +
            std::to_string(std::random_device{}()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  /// Runs `script` with sys.argv[1] = file; the script signals failure by raising.
  bool run_h5py(const std::string& script, const fs::path& file) const {
    const fs::path py = dir_ / "check.py";
    std::ofstream(py) << "import sys\nimport h5py\nimport numpy as np\n" << script << "\n";
    const std::string cmd = python_with_h5py() + " " + quoted(py) + " " + quoted(file);
    return std::system(cmd.c_str()) == 0;
  }

  std::vector<std::string> entries(const fs::path& folder) const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder)) {
      names.push_back(e.path().filename().string());
    }
    return names;
  }

  fs::path dir_;
};

DatasetSpec spec(std::vector<std::uint64_t> dims, std::string units, bool time_series = false) {
  DatasetSpec s;
  s.dims = std::move(dims);
  s.units = std::move(units);
  s.time_series = time_series;
  return s;
}

// A long, non-repetitive, partly non-ASCII text (like a resolved scenario YAML).
std::string long_text(std::size_t min_bytes) {
  std::string s;
  for (int i = 0; s.size() < min_bytes; ++i) {
    s += "node_" + std::to_string(i) + ": {x_m: " + std::to_string(i * 0.37) +
         ", name: \"relé ñ°\"}\n";
  }
  return s;
}

TEST_F(H5Layer, RoundTripDoublesAndIntsWithShape) {
  const fs::path file = dir_ / "run.h5";
  std::vector<double> matrix(12);
  for (std::size_t i = 0; i < matrix.size(); ++i) matrix[i] = 1.0 / 3.0 * double(i) - 1.5;
  const std::vector<std::int32_t> counts = {0, -7, 42, std::numeric_limits<std::int32_t>::min(),
                                            std::numeric_limits<std::int32_t>::max()};
  std::vector<double> track(3000 * 3);
  for (std::size_t i = 0; i < track.size(); ++i) track[i] = std::sin(0.01 * double(i));
  {
    H5Writer w(file);
    w.write("/plan/matrix", matrix, spec({3, 4}, "m"));
    w.write("/counts", counts, spec({5}, "1"));
    w.write("/plan/track", track, spec({3000, 3}, "m", true));
    w.commit();
  }
  H5Reader r(file);
  EXPECT_EQ(r.dims("/plan/matrix"), (std::vector<std::uint64_t>{3, 4}));
  EXPECT_EQ(r.dims("/counts"), (std::vector<std::uint64_t>{5}));
  EXPECT_EQ(r.dims("/plan/track"), (std::vector<std::uint64_t>{3000, 3}));
  EXPECT_EQ(r.read_double("/plan/matrix"), matrix);
  EXPECT_EQ(r.read_int("/counts"), counts);
  EXPECT_EQ(r.read_double("/plan/track"), track);
  // Reads convert between numeric types.
  EXPECT_EQ(r.read_double("/counts")[2], 42.0);
  EXPECT_EQ(r.read_int("/plan/matrix")[6], 0);  // 0.5 truncates toward zero

  if (python_with_h5py().empty()) GTEST_SKIP() << "no python3 with h5py; C++ checks passed";
  // Row-major: numpy's m[1, 2] is element 1 * 4 + 2 of what we wrote.
  EXPECT_TRUE(run_h5py(R"(
f = h5py.File(sys.argv[1], "r")
m = f["plan/matrix"]
assert m.shape == (3, 4) and m.dtype == np.dtype("<f8"), (m.shape, m.dtype)
assert m[1, 2] == 1.0 / 3.0 * 6 - 1.5, m[1, 2]
c = f["counts"]
assert c.dtype == np.dtype("<i4") and list(c[...]) == [0, -7, 42, -2**31, 2**31 - 1]
t = f["plan/track"]
assert t.shape == (3000, 3) and abs(t[2999, 2] - np.sin(0.01 * 8999)) < 1e-15
)",
                       file));
}

TEST_F(H5Layer, NonFiniteValuesAreRefusedAndMissingOnesWrittenAsTheFillValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const fs::path file = dir_ / "run.h5";
  {
    H5Writer w(file);
    // A NaN where nothing may be missing, and an Inf anywhere, is a bug: refused by name.
    try {
      w.write("/radio/power", std::vector<double>{1.0, nan}, spec({2}, "W"));
      ADD_FAILURE() << "NaN written";
    } catch (const H5Error& e) {
      EXPECT_NE(std::string(e.what()).find("/radio/power"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("index 1"), std::string::npos) << e.what();
    }
    DatasetSpec missing = spec({3}, "dB");
    missing.missing_allowed = true;
    EXPECT_THROW(w.write("/radio/inf", std::vector<double>{inf, 0.0, 0.0}, missing), H5Error);
    EXPECT_THROW(w.attr("/", "energy_j", nan), H5Error);
    EXPECT_THROW(w.attr("/", "energy_j", -inf), H5Error);
    w.write("/radio/snr_db", std::vector<double>{12.5, nan, -3.0}, missing);
    w.commit();
  }
  H5Reader r(file);
  ASSERT_TRUE(r.has_attr("/radio/snr_db", "_FillValue"));
  EXPECT_EQ(r.attr_double("/radio/snr_db", "_FillValue"), kMissingValue);
  const std::vector<double> back = r.read_double("/radio/snr_db");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0], 12.5);
  EXPECT_TRUE(std::isnan(back[1]));  // the reader gives back what the writer was given
  EXPECT_EQ(back[2], -3.0);

  if (python_with_h5py().empty()) GTEST_SKIP() << "no python3 with h5py; C++ checks passed";
  // In the file itself: the fill value, never a NaN.
  EXPECT_TRUE(run_h5py(R"(
f = h5py.File(sys.argv[1], "r")
d = f["radio/snr_db"]
assert np.all(np.isfinite(d[...])), d[...]
assert d[1] == d.attrs["_FillValue"] == -9999.0, (d[1], d.attrs["_FillValue"])
)",
                       file));
}

TEST_F(H5Layer, UnitsAttributeIsWritten) {
  const fs::path file = dir_ / "run.h5";
  const std::vector<double> x = {1.0, 2.0};
  {
    H5Writer w(file);
    DatasetSpec s = spec({2}, "m/s");
    s.description = "ground speed, °";
    w.write("/a/speed", x, s);
    w.write("/a/ratio", x, spec({2}, "1"));
    w.commit();
  }
  H5Reader r(file);
  EXPECT_EQ(r.attr_string("/a/speed", "units"), "m/s");
  EXPECT_EQ(r.attr_string("/a/speed", "description"), "ground speed, °");
  EXPECT_EQ(r.attr_string("/a/ratio", "units"), "1");
  EXPECT_FALSE(r.has_attr("/a/ratio", "description"));

  if (python_with_h5py().empty()) GTEST_SKIP() << "no python3 with h5py; C++ checks passed";
  EXPECT_TRUE(run_h5py(R"(
f = h5py.File(sys.argv[1], "r")
def text(v):
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)
assert text(f["a/speed"].attrs["units"]) == "m/s"
assert text(f["a/speed"].attrs["description"]) == "ground speed, \u00b0"
assert "description" not in f["a/ratio"].attrs
)",
                       file));
}

TEST_F(H5Layer, TimeSeriesIsChunkedAndCompressed) {
  // A smooth, quantised signal, as logged telemetry is: very compressible.
  const std::size_t n = 200000;
  std::vector<double> series(n);
  for (std::size_t i = 0; i < n; ++i) series[i] = std::round(std::sin(1e-4 * double(i)) * 1e3);
  const double raw_bytes = double(n * sizeof(double));

  const fs::path packed = dir_ / "packed.h5";
  const fs::path plain = dir_ / "plain.h5";
  {
    H5Writer w(packed);
    w.write("/s", series, spec({n}, "m", true));
    w.commit();
  }
  {
    H5Writer w(plain);
    w.write("/s", series, spec({n}, "m", false));
    w.commit();
  }
  EXPECT_EQ(H5Reader(packed).read_double("/s"), series);
  EXPECT_LT(double(fs::file_size(packed)), raw_bytes / 10);
  EXPECT_GE(double(fs::file_size(plain)), raw_bytes);

  if (python_with_h5py().empty()) GTEST_SKIP() << "no python3 with h5py; C++ checks passed";
  EXPECT_TRUE(run_h5py(R"(
s = h5py.File(sys.argv[1], "r")["s"]
assert s.chunks is not None and 0 < s.chunks[0] <= 4096, s.chunks
assert s.compression == "gzip" and s.compression_opts == 4, (s.compression, s.compression_opts)
assert s.shuffle
assert s.maxshape == (None,), s.maxshape
)",
                       packed));
  EXPECT_TRUE(run_h5py(R"(
s = h5py.File(sys.argv[1], "r")["s"]
assert s.chunks is None and s.compression is None
)",
                       plain));
}

TEST_F(H5Layer, UncommittedWriterLeavesNoFile) {
  const fs::path folder = dir_ / "out";  // missing: the writer creates it
  const fs::path file = folder / "run.h5";
  const std::vector<double> x = {1.0, 2.0, 3.0};
  {
    H5Writer w(file);
    w.write("/x", x, spec({3}, "m", true));
    w.attr("/", "seed", std::int64_t{7});
    // The file is built in memory: nothing is on the disk before commit().
    EXPECT_TRUE(entries(folder).empty());
  }
  EXPECT_TRUE(entries(folder).empty());

  // Also when the run fails half-way with an exception.
  try {
    H5Writer w(file);
    w.write("/x", x, spec({3}, "m"));
    w.write("/y", x, spec({4}, "m"));  // wrong size: throws
    FAIL() << "expected H5Error";
  } catch (const H5Error&) {
  }
  EXPECT_TRUE(entries(folder).empty());
}

TEST_F(H5Layer, TempFilesOfAKilledWriterAreRemovedByTheNext) {
  // A writer killed before commit leaves .run.h5.tmp.PID.N behind; the next writer of that
  // file removes it when its process is gone, and leaves live writers' files and links alone.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // now certainly not running
  const fs::path stale = dir_ / (".run.h5.tmp." + std::to_string(child) + ".0");
  const fs::path live = dir_ / (".run.h5.tmp." + std::to_string(::getppid()) + ".0");
  const fs::path other = dir_ / (".other.h5.tmp." + std::to_string(child) + ".0");
  const fs::path link = dir_ / (".run.h5.tmp." + std::to_string(child) + ".1");
  for (const fs::path& p : {stale, live, other}) std::ofstream(p) << "partial";
  fs::create_symlink(other, link);
  {
    H5Writer w(dir_ / "run.h5");
    w.write("/x", std::vector<double>{1.0}, spec({1}, "m"));
    w.commit();
  }
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live)) << "a running writer's file";
  EXPECT_TRUE(fs::exists(other)) << "another target's file";
  EXPECT_TRUE(fs::is_symlink(link)) << "a link is never followed or removed";
  EXPECT_TRUE(fs::exists(dir_ / "run.h5"));
}

TEST_F(H5Layer, CommitReplacesExistingFileAtomically) {
  const fs::path file = dir_ / "run.h5";
  {
    H5Writer w(file);
    w.attr("/", "version", std::int64_t{1});
    w.commit();
  }
  H5Reader old_reader(file);
  {
    H5Writer w(file);
    w.attr("/", "version", std::int64_t{2});
    w.write("/x", std::vector<double>{1.0}, spec({1}, "m"));
    // Until commit, readers still see the complete old file.
    EXPECT_EQ(H5Reader(file).attr_int("/", "version"), 1);
    w.commit();
  }
  // rename() swapped the directory entry: the open reader keeps the old file intact ...
  EXPECT_EQ(old_reader.attr_int("/", "version"), 1);
  EXPECT_FALSE(old_reader.exists("/x"));
  // ... and new readers see the new one; no temp file is left behind.
  H5Reader r(file);
  EXPECT_EQ(r.attr_int("/", "version"), 2);
  EXPECT_TRUE(r.exists("/x"));
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"run.h5"});
}

TEST_F(H5Layer, LongStringAttributeRoundTrips) {
  const fs::path file = dir_ / "run.h5";
  const std::string yaml = long_text(200 * 1024);
  ASSERT_GE(yaml.size(), 200u * 1024);
  {
    H5Writer w(file);
    w.write("/plan/x", std::vector<double>{1.0}, spec({1}, "m", true));
    w.attr("/", "scenario_yaml", std::string("short, replaced below"));
    w.attr("/", "scenario_yaml", yaml);  // replaces a compact attribute with a dense one
    w.attr("/meta", "scenario_yaml", yaml);
    w.attr("/plan/x", "scenario_yaml", yaml);
    w.attr("/meta", "empty", std::string());
    w.commit();
  }
  H5Reader r(file);
  EXPECT_EQ(r.attr_string("/", "scenario_yaml"), yaml);
  EXPECT_EQ(r.attr_string("/meta", "scenario_yaml"), yaml);
  EXPECT_EQ(r.attr_string("/plan/x", "scenario_yaml"), yaml);
  EXPECT_EQ(r.attr_string("/plan/x", "units"), "m");
  EXPECT_EQ(r.attr_string("/meta", "empty"), "");

  if (python_with_h5py().empty()) GTEST_SKIP() << "no python3 with h5py; C++ checks passed";
  const fs::path expected = dir_ / "expected.yaml";
  std::ofstream(expected, std::ios::binary) << yaml;
  EXPECT_TRUE(run_h5py(R"(
f = h5py.File(sys.argv[1], "r")
want = open(sys.argv[1].replace("run.h5", "expected.yaml"), "rb").read().decode("utf-8")
def text(v):
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)
for obj in ("/", "/meta", "/plan/x"):
    assert text(f[obj].attrs["scenario_yaml"]) == want, obj
assert text(f["meta"].attrs["empty"]) == ""
)",
                       file));
}

TEST_F(H5Layer, ZeroLengthDatasetRoundTrips) {
  const fs::path file = dir_ / "run.h5";
  const std::vector<double> none;
  const std::vector<std::int32_t> no_ints;
  {
    H5Writer w(file);
    w.write("/ts/a", none, spec({0}, "s", true));
    w.write("/ts/b", none, spec({0, 3}, "m", true));
    w.write("/ts/c", none, spec({4, 0}, "m", true));
    w.write("/plain/a", no_ints, spec({0}, "1"));
    w.write("/plain/b", none, spec({0, 3}, "m"));
    w.commit();
  }
  H5Reader r(file);
  EXPECT_EQ(r.dims("/ts/a"), (std::vector<std::uint64_t>{0}));
  EXPECT_EQ(r.dims("/ts/b"), (std::vector<std::uint64_t>{0, 3}));
  EXPECT_EQ(r.dims("/ts/c"), (std::vector<std::uint64_t>{4, 0}));
  EXPECT_EQ(r.dims("/plain/a"), (std::vector<std::uint64_t>{0}));
  EXPECT_EQ(r.dims("/plain/b"), (std::vector<std::uint64_t>{0, 3}));
  for (const char* p : {"/ts/a", "/ts/b", "/ts/c", "/plain/b"}) {
    EXPECT_TRUE(r.read_double(p).empty()) << p;
  }
  EXPECT_TRUE(r.read_int("/plain/a").empty());
  EXPECT_EQ(r.attr_string("/ts/b", "units"), "m");

  if (python_with_h5py().empty()) GTEST_SKIP() << "no python3 with h5py; C++ checks passed";
  EXPECT_TRUE(run_h5py(R"(
f = h5py.File(sys.argv[1], "r")
assert f["ts/a"].shape == (0,) and f["ts/a"][...].size == 0
assert f["ts/b"].shape == (0, 3) and f["ts/b"][...].shape == (0, 3)
assert f["ts/c"].shape == (4, 0)
assert f["plain/a"].shape == (0,) and f["plain/a"].dtype == np.dtype("<i4")
assert f["plain/b"].shape == (0, 3)
)",
                       file));
}

TEST_F(H5Layer, MissingFileGivesErrorNamingPath) {
  const fs::path missing = dir_ / "nope.h5";
  try {
    H5Reader r(missing);
    FAIL() << "expected H5Error";
  } catch (const H5Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }

  const fs::path not_hdf5 = dir_ / "notes.txt";
  std::ofstream(not_hdf5) << "not an HDF5 file\n";
  try {
    H5Reader r(not_hdf5);
    FAIL() << "expected H5Error";
  } catch (const H5Error& e) {
    EXPECT_NE(std::string(e.what()).find(not_hdf5.string()), std::string::npos) << e.what();
  }

  // A writer whose folder cannot be created (a regular file is in the way).
  const fs::path blocked = not_hdf5 / "run.h5";
  try {
    H5Writer w(blocked);
    FAIL() << "expected H5Error";
  } catch (const H5Error& e) {
    EXPECT_NE(std::string(e.what()).find(blocked.string()), std::string::npos) << e.what();
  }
}

TEST_F(H5Layer, ErrorsNameFileAndObject) {
  const fs::path file = dir_ / "run.h5";
  const std::string prefix = file.string() + ": /plan/position_m: ";
  const std::vector<double> x = {1.0, 2.0};
  H5Writer w(file);
  w.write("/plan/position_m", x, spec({2}, "m"));
  for (const auto& bad : {spec({2}, "m"), spec({3}, "m"), spec({}, "m"), spec({1, 1, 2}, "m")}) {
    try {
      w.write("/plan/position_m", x, bad);
      ADD_FAILURE() << "expected H5Error";
    } catch (const H5Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
    }
  }
  // A dataset cannot be a parent group.
  try {
    w.write("/plan/position_m/x", x, spec({2}, "m"));
    ADD_FAILURE() << "expected H5Error";
  } catch (const H5Error& e) {
    EXPECT_EQ(std::string(e.what()),
              file.string() + ": /plan/position_m/x: parent /plan/position_m is not a group");
  }
  EXPECT_THROW(w.attr("/plan/position_m/x", "n", std::int64_t{1}), H5Error);
  w.commit();
  EXPECT_THROW(w.commit(), H5Error);
  EXPECT_THROW(w.write("/later", x, spec({2}, "m")), H5Error);

  H5Reader r(file);
  const auto expect_error = [&](const std::string& object, auto&& call) {
    try {
      call();
      ADD_FAILURE() << "expected H5Error for " << object;
    } catch (const H5Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(file.string() + ": " + object + ": ", 0), 0u)
          << e.what();
    }
  };
  expect_error("/plan/missing", [&] { r.read_double("/plan/missing"); });
  expect_error("/nope/deeper", [&] { r.dims("/nope/deeper"); });
  expect_error("/plan/position_m", [&] { r.attr_string("/plan/position_m", "absent"); });
  expect_error("/plan/position_m", [&] { r.attr_double("/plan/position_m", "units"); });
  expect_error("/plan/position_m", [&] { r.list("/plan/position_m"); });
}

TEST_F(H5Layer, ReaderListsGroupMembers) {
  const fs::path file = dir_ / "run.h5";
  const std::vector<double> x = {1.0};
  {
    H5Writer w(file);
    w.write("/a/zeta", x, spec({1}, "m"));
    w.write("/a/alpha", x, spec({1}, "m"));
    w.write("/a/sub/deep", x, spec({1}, "m"));
    w.attr("/a", "note", std::string("attributes are not members"));
    w.attr("/empty", "n", std::int64_t{0});
    w.commit();
  }
  H5Reader r(file);
  EXPECT_EQ(r.list("/a"), (std::vector<std::string>{"alpha", "sub", "zeta"}));
  EXPECT_EQ(r.list("/"), (std::vector<std::string>{"a", "empty"}));
  EXPECT_EQ(r.list("/a/sub"), std::vector<std::string>{"deep"});
  EXPECT_TRUE(r.list("/empty").empty());
  EXPECT_TRUE(r.is_group("/"));
  EXPECT_TRUE(r.is_group("/a/sub"));
  EXPECT_FALSE(r.is_group("/a/zeta"));
  EXPECT_FALSE(r.is_group("/missing/deeper"));
  EXPECT_THROW(r.list("/missing"), H5Error);
}

TEST_F(H5Layer, ALargeGroupIsListedOnceSortedAndAsksOfItsMembersAnswerConsistently) {
  // Over 8 members, the 1.8 format keeps a group's links in "dense" storage (a B-tree and a
  // heap), listed in its own order: the reader sorts them, and one reader answers many
  // questions about many objects (its objects stay open a while) without mixing them up.
  const fs::path file = dir_ / "run.h5";
  std::vector<std::string> names;
  {
    H5Writer w(file);
    for (int i = 39; i >= 0; --i) {
      const std::string name = "d" + std::to_string(i * 7 % 40);
      const std::vector<double> x(static_cast<std::size_t>(i + 1), 1.0);
      w.write("/many/" + name, x, spec({static_cast<std::uint64_t>(i + 1)}, "u" + name));
      names.push_back(name);
    }
    w.commit();
  }
  std::sort(names.begin(), names.end());
  H5Reader r(file);
  EXPECT_EQ(r.list("/many"), names);
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < 40; ++i) {
      const std::string name = "d" + std::to_string(i * 7 % 40);
      const std::string path = "/many/" + name;
      EXPECT_FALSE(r.is_group(path));
      EXPECT_EQ(r.dims(path), std::vector<std::uint64_t>{static_cast<std::uint64_t>(i + 1)});
      EXPECT_EQ(r.attr_string(path, "units"), "u" + name);
      EXPECT_EQ(r.read_double(path).size(), static_cast<std::size_t>(i + 1));
    }
  }
  EXPECT_THROW(r.dims("/many"), H5Error) << "a group is not a dataset";
}

TEST_F(H5Layer, ExistsHandlesMissingParentsSilently) {
  const fs::path file = dir_ / "run.h5";
  {
    H5Writer w(file);
    w.write("/plan/x", std::vector<double>{1.0}, spec({1}, "m"));
    w.commit();
  }
  H5Reader r(file);
  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(r.exists("/"));
  EXPECT_TRUE(r.exists("/plan"));
  EXPECT_TRUE(r.exists("/plan/x"));
  EXPECT_TRUE(r.exists("plan/x"));
  EXPECT_FALSE(r.exists("/plan/y"));
  EXPECT_FALSE(r.exists("/no/such/parents"));
  EXPECT_FALSE(r.exists("/plan/x/child"));  // parent is a dataset
  EXPECT_THROW(r.read_double("/no/such/parents"), H5Error);
  // HDF5's automatic error printing stays off for our calls.
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST_F(H5Layer, AttributesOverwriteAndConvert) {
  const fs::path file = dir_ / "run.h5";
  {
    H5Writer w(file);
    w.write("/x", std::vector<std::int32_t>{1, 2}, spec({2}, "1"));
    w.attr("/", "seed", std::int64_t{1});
    w.attr("/", "seed", std::int64_t{-9'000'000'000});
    w.attr("/x", "dt_s", 0.5);
    w.attr("/x", "dt_s", 0.25);
    w.attr("/x", "units", std::string("count"));  // replaces the one write() set
    w.attr("/g/h", "n", std::int64_t{3});         // groups are created on demand
    w.commit();
  }
  H5Reader r(file);
  EXPECT_EQ(r.attr_int("/", "seed"), -9'000'000'000);
  EXPECT_EQ(r.attr_double("/x", "dt_s"), 0.25);
  EXPECT_EQ(r.attr_string("/x", "units"), "count");
  EXPECT_EQ(r.attr_int("/g/h", "n"), 3);
  EXPECT_EQ(r.attr_double("/g/h", "n"), 3.0);  // any numeric type converts
  EXPECT_EQ(r.attr_int("/x", "dt_s"), 0);
  EXPECT_THROW(r.attr_string("/g/h", "n"), H5Error);
  EXPECT_THROW(r.attr_int("/x", "units"), H5Error);
}

TEST_F(H5Layer, ReadsFilesWrittenByH5py) {
  if (python_with_h5py().empty()) GTEST_SKIP() << "no python3 with h5py";
  const fs::path file = dir_ / "foreign.h5";
  ASSERT_TRUE(run_h5py(R"(
f = h5py.File(sys.argv[1], "w")
d = f.create_dataset("grp/m", data=np.arange(6, dtype="<i2").reshape(2, 3))
d.attrs["vlen"] = "variable ünïcode"
d.attrs["fixed"] = np.bytes_(b"fixed-exact")
d.attrs["scale"] = np.float32(0.5)
d.attrs["count"] = np.uint8(200)
d.attrs["one"] = np.array([7], dtype="<i8")
f.create_dataset("f32", data=np.array([1.5, -2.25], dtype=">f4"))
f.create_dataset("i64", data=np.array([-3, 5], dtype="<i8"), chunks=(1,), compression="gzip")
)",
                       file));
  H5Reader r(file);
  EXPECT_EQ(r.list("/"), (std::vector<std::string>{"f32", "grp", "i64"}));
  EXPECT_EQ(r.dims("/grp/m"), (std::vector<std::uint64_t>{2, 3}));
  EXPECT_EQ(r.read_int("/grp/m"), (std::vector<std::int32_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(r.read_double("/grp/m")[5], 5.0);
  EXPECT_EQ(r.read_double("/f32"), (std::vector<double>{1.5, -2.25}));
  EXPECT_EQ(r.read_int("/i64"), (std::vector<std::int32_t>{-3, 5}));
  EXPECT_EQ(r.attr_string("/grp/m", "vlen"), "variable ünïcode");
  EXPECT_EQ(r.attr_string("/grp/m", "fixed"), "fixed-exact");
  EXPECT_EQ(r.attr_double("/grp/m", "scale"), 0.5);
  EXPECT_EQ(r.attr_int("/grp/m", "count"), 200);
  EXPECT_EQ(r.attr_int("/grp/m", "one"), 7);
}

// Found by fuzzing the log readers (fuzz/regressions/log/): a group hard-linked into itself
// made `skyrelay info` recurse for ever, and a name or string that is not UTF-8 made
// `info --json` fail with a JSON library error instead of printing.
TEST_F(H5Layer, DescribeLogListsEachGroupOnceAndAnyStringAsJson) {
  if (python_with_h5py().empty()) GTEST_SKIP() << "no python3 with h5py";
  const fs::path file = dir_ / "foreign.h5";
  ASSERT_TRUE(run_h5py(R"(
f = h5py.File(sys.argv[1], "w")
f.create_group("a")
f["a/up"] = f["/"]
f["a/b/x"] = np.arange(3.0)
f["a/b/x"].attrs["units"] = np.bytes_(b"\xff\xfe m")
)",
                       file));
  H5Reader r(file);
  EXPECT_EQ(r.object_id("/a/up"), r.object_id("/"));
  EXPECT_NE(r.object_id("/a"), r.object_id("/"));
  const std::string text = describe_log(file);
  EXPECT_NE(text.find("/a/b/x"), std::string::npos) << text;
  EXPECT_EQ(text.find("/a/up/"), std::string::npos) << text;
  const std::string json = describe_log_json(file);
  ASSERT_TRUE(nlohmann::json::accept(json)) << json;
  EXPECT_EQ(nlohmann::json::parse(json)["datasets"][0]["units"], "\ufffd\ufffd m") << json;
}

// A run log has no external links, and following one opens whatever file it names: a FIFO
// blocked `skyrelay info` for ever. The reader refuses them, naming the link.
TEST_F(H5Layer, ExternalLinksAreNotFollowed) {
  if (python_with_h5py().empty()) GTEST_SKIP() << "no python3 with h5py";
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const fs::path file = dir_ / "external.h5";
  ASSERT_TRUE(
      run_h5py("f = h5py.File(sys.argv[1], 'w')\n"
               "f['ext'] = h5py.ExternalLink('" +
                   fifo.string() +
                   "', '/x')\n"
                   "f['soft'] = h5py.SoftLink('/ext/y')\n"
                   "f['data'] = np.arange(3.0)\n",
               file));
  H5Reader r(file);
  EXPECT_FALSE(r.exists("/ext"));
  EXPECT_FALSE(r.exists("/soft"));
  EXPECT_TRUE(r.exists("/data"));
  try {
    (void)describe_log(file);
    ADD_FAILURE() << "no H5Error";
  } catch (const H5Error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ": /ext"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skyrelay::cosim
