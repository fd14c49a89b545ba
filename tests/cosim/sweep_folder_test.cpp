// A sweep folder is input too: merge, resume and re-runs never make a sweep.h5 less complete;
// journals, progress files and shards/ are regular files (no links, no FIFOs), parsed strictly,
// with a CRC-32C per journal record.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/sweep.hpp"
#include "../common/temp_dir.hpp"
#include "sweep_contents.hpp"
#include "sweep_files.hpp"
#include "sweep_journal.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
using testing::contents;

using skyrelay::testing::TempDir;  // each test's folder, removed at its end

// Hover plans: 2 grid points x 2 layouts = 4 instances in milliseconds.
const char* kSweep = R"(
name: folder
base: default
scenario:
  planner.algorithm: hover
monte_carlo: 2
seed: 5
grid:
  payload.antennas: [2, 4]
record: [gn_bits, layout]
)";

SweepSpec spec_in(const fs::path& dir) {
  const fs::path file = dir / "folder.yaml";
  std::ofstream(file) << kSweep;
  return load_sweep_file(file);
}

SweepOptions quiet(int jobs) {
  SweepOptions o;
  o.jobs = jobs;
  o.progress_interval_s = 60.0;
  return o;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SweepError& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// Two shards run and merged: a complete sweep.h5.
fs::path merged_folder(const TempDir& dir, const SweepSpec& s) {
  const fs::path out = dir.path() / "out";
  for (int k = 0; k < 2; ++k) {
    SweepOptions o = quiet(1);
    o.shard = {k, 2};
    (void)run_sweep(s, out, o);
  }
  EXPECT_TRUE(merge_sweep(out).complete);
  return out;
}

TEST(SweepFolder, MergeNeverReplacesACompleteSweepWithALessCompleteOne) {
  TempDir dir("keep");
  const SweepSpec s = spec_in(dir.path());
  const fs::path out = merged_folder(dir, s);
  const auto good = contents(SweepDir{out}.h5());

  // The shards' journals removed: the merge refuses, says why, and keeps the file.
  fs::rename(out / "shards", dir.path() / "shards.moved");
  const std::string why = error_of([&] { (void)merge_sweep(out); });
  EXPECT_TRUE(has(why, "sweep.h5: kept: it holds 4 of 4 instances done")) << why;
  EXPECT_TRUE(has(why, "remove sweep.h5 to write the partial result")) << why;
  EXPECT_EQ(contents(SweepDir{out}.h5()), good);
  // So does a re-run on one machine, before running anything (its checkpoints would).
  const std::string rerun = error_of([&] { (void)run_sweep(s, out, quiet(1)); });
  EXPECT_TRUE(has(rerun, "kept")) << rerun;
  EXPECT_FALSE(fs::exists(out / "progress.txt")) << "refused before any work";
  EXPECT_EQ(contents(SweepDir{out}.h5()), good);

  // shards/ as a symbolic link to the real folder: refused, not followed, not ignored.
  fs::create_directory_symlink(dir.path() / "shards.moved", out / "shards");
  const std::string link = error_of([&] { (void)merge_sweep(out); });
  EXPECT_TRUE(has(link, "shards: a symbolic link")) << link;
  EXPECT_EQ(contents(SweepDir{out}.h5()), good);
  fs::remove(out / "shards");
  fs::rename(dir.path() / "shards.moved", out / "shards");

  // One corrupted byte in a journal record: the record is reported and skipped, and the
  // merge, which would lose it, keeps the complete file.
  const fs::path j = SweepDir{out}.journal({0, 2});
  std::string text = read(j);
  const std::size_t second_line = text.find('\n') + 1;
  text[second_line + 2] = text[second_line + 2] == '7' ? '8' : '7';
  write(j, text);
  const std::string corrupt = error_of([&] { (void)merge_sweep(out); });
  EXPECT_TRUE(has(corrupt, "kept")) << corrupt;
  EXPECT_EQ(contents(SweepDir{out}.h5()), good);
  const Collected c = collect_journals(s, out);
  ASSERT_EQ(c.skipped.size(), 1u);
  EXPECT_TRUE(has(c.skipped[0], j.string() + ":2: not a valid journal record")) << c.skipped[0];
  EXPECT_EQ(c.n_done, 3u);

  // Removing sweep.h5 is how a user asks for the partial result.
  fs::remove(SweepDir{out}.h5());
  const MergeOutcome m = merge_sweep(out);
  EXPECT_FALSE(m.complete);
  EXPECT_EQ(m.skipped.size(), 1u);
  EXPECT_EQ(H5Reader(m.h5_path).attr_int("/", "done"), 3);
}

TEST(SweepFolder, JournalRecordsCarryACrc32cAndAnyDamagedOrForgedLineIsSkipped) {
  EXPECT_EQ(detail::crc32c("123456789"), 0xE3069283u);  // the check value of CRC-32C
  EXPECT_EQ(detail::crc32c(""), 0u);
  InstanceResult r;
  r.grid_index = 1;
  r.mc_index = 0;
  r.seed = 42;
  r.r_min_bits = 1.5e6;
  r.slots = 12;
  r.energy_j = 2e4;
  r.wall_time_s = 0.25;
  r.gn_bits = {1.5e6, 2e6};
  r.gn_position_m = {1.0, 2.0, 3.0, 4.0};
  r.reason = "a reason with spaces";
  std::string line = detail::encode_record(r);
  line.pop_back();  // '\n'
  InstanceResult back;
  ASSERT_TRUE(detail::decode_record(line, back));
  EXPECT_EQ(back.gn_position_m, r.gn_position_m);
  EXPECT_EQ(back.reason, r.reason);
  EXPECT_TRUE(has(line, " #")) << line;

  // Every single-byte change of the record is caught.
  for (std::size_t i = 0; i < line.size(); ++i) {
    std::string bad = line;
    bad[i] = static_cast<char>(bad[i] ^ 0x01);
    EXPECT_FALSE(detail::decode_record(bad, back)) << "byte " << i << ": " << bad;
  }
  // Forged lines with a right checksum: too few fields (read past the end used to throw
  // basic_string_view::substr), an odd layout (x without y: the aggregation wrote past its
  // rows), a status no instance has, a non-finite result, an absurd GN count.
  const auto forged = [](const std::string& body) {
    char sum[16];
    std::snprintf(sum, sizeof sum, " #%08x", static_cast<unsigned>(detail::crc32c(body)));
    return body + sum;
  };
  for (const std::string& body :
       {std::string("1 0 42"), std::string("1 0 42 0 1 1 1 1 1 1 0 3 1 2 3 0 r:"),
        std::string("1 0 42 9 1 1 1 1 1 1 0 0 0 r:"),
        std::string("1 0 42 0 inf 1 1 1 1 1 0 0 0 r:"),
        std::string("1 0 42 0 1 1 1 1 1 1 99999999 0 0 r:"), std::string(""),
        std::string("1 0 42 0 1 1 1 1 1 1 0 0 0 r: extra")}) {
    EXPECT_NO_THROW(EXPECT_FALSE(detail::decode_record(forged(body), back)) << body) << body;
  }
  EXPECT_TRUE(detail::decode_record(forged("1 0 42 0 1 1 1 1 1 1 0 0 0 r:"), back));
}

TEST(SweepFolder, FifosAndLinksAmongTheFolderFilesAreRefusedWithoutBlocking) {
  TempDir dir("fifo");
  const SweepSpec s = spec_in(dir.path());
  const fs::path out = dir.path() / "out";
  SweepOptions o = quiet(1);
  o.shard = {0, 2};
  (void)run_sweep(s, out, o);
  const SweepDir d{out};
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(::mkfifo(d.journal({1, 2}).c_str(), 0600), 0);
  const std::string fifo = error_of([&] { (void)merge_sweep(out); });
  EXPECT_TRUE(has(fifo, "journal-1-of-2.txt: not a regular file")) << fifo;
  EXPECT_FALSE(error_of([&] { (void)sweep_status(out); }).empty());
  fs::remove(d.journal({1, 2}));
  // A FIFO as a progress file: status says so and goes on.
  ASSERT_EQ(::mkfifo(d.progress({1, 2}).c_str(), 0600), 0);
  const SweepStatus st = sweep_status(out, 2);
  ASSERT_FALSE(st.warnings.empty());
  EXPECT_TRUE(has(st.warnings[0], "progress-1-of-2.txt: not a regular file")) << st.warnings[0];
  EXPECT_FALSE(st.shards[1].running);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  fs::remove(d.progress({1, 2}));
  // A journal that is a link to another sweep's journal: refused by name.
  fs::create_symlink(d.journal({0, 2}), d.journal({1, 2}));
  const std::string link = error_of([&] { (void)merge_sweep(out); });
  EXPECT_TRUE(has(link, "journal-1-of-2.txt: cannot read")) << link;
  EXPECT_TRUE(has(link, "symbolic link")) << link;
}

TEST(SweepFolder, ProgressFilesAreParsedStrictlyWithTheirLine) {
  detail::ProgressRecord p;
  p.shard = {1, 4};
  p.started_unix_s = 100.0;
  p.updated_unix_s = 160.5;
  p.done = 3;
  p.total = 10;
  p.run = 2;
  p.resumed = 1;
  p.jobs = 2;
  p.host = "node7";
  p.pid = 1234;
  const std::string text = detail::encode_progress(p);
  std::string why;
  const auto back = detail::decode_progress(text, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(back->host, "node7");
  EXPECT_EQ(back->done, 3u);
  const auto error = [](const std::string& t) {
    std::string w;
    EXPECT_FALSE(detail::decode_progress(t, &w)) << t;
    return w;
  };
  const std::string head = "skyrelay-sweep-progress 1\n";
  EXPECT_TRUE(has(error(head + "shard 1/4\ndone 3x\n"), "3: done: invalid value '3x'"));
  EXPECT_TRUE(has(error(head + "shard 1/4\nshard 1/4\n"), "3: key 'shard' given twice"));
  EXPECT_TRUE(has(error(head + "bogus 1\n"), "2: unknown key 'bogus'"));
  EXPECT_TRUE(has(error(head + "shard 1/4"), "no newline"));
  EXPECT_TRUE(has(error("skyrelay-sweep-progress 2\n"), "1: expected"));
  EXPECT_TRUE(has(error(head + "shard 1/4\n"), "missing"));
  std::string lying = text;
  lying.replace(lying.find("done 3"), 6, "done 30");
  EXPECT_TRUE(has(error(lying), "inconsistent"));
}

TEST(SweepFolder, AShardWhoseProcessIsGoneIsNotShownRunning) {
  TempDir dir("dead");
  const SweepSpec s = spec_in(dir.path());
  const fs::path out = dir.path() / "out";
  SweepOptions o = quiet(1);
  o.shard = {0, 2};
  o.max_new_instances = 1;  // stopped early: the progress file says not finished
  (void)run_sweep(s, out, o);
  // A progress file of a live-looking shard on this host whose process has exited.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);
  const SweepDir d{out};
  std::string text = read(d.progress({0, 2}));
  const std::size_t at = text.find("\npid ");
  ASSERT_NE(at, std::string::npos);
  text = text.substr(0, at) + "\npid " + std::to_string(child) + "\n";
  write(d.progress({0, 2}), text);
  const SweepStatus st = sweep_status(out, 2);
  ASSERT_EQ(st.shards.size(), 2u);
  EXPECT_TRUE(st.shards[0].started);
  EXPECT_FALSE(st.shards[0].running) << "process " << child << " is gone";
  // The same file naming this (live) process is running.
  text = text.substr(0, text.find("\npid ")) + "\npid " + std::to_string(::getpid()) + "\n";
  write(d.progress({0, 2}), text);
  EXPECT_TRUE(sweep_status(out, 2).shards[0].running);
}

}  // namespace
}  // namespace skyrelay::cosim
