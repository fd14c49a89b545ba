// Malformed input, as a careless or hostile user gives it: every case must exit 2, name the
// file and the key (or dataset, or option) in its message, and write nothing.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "cli.hpp"
#include "skyrelay/cosim/log_layout.hpp"

namespace {

namespace fs = std::filesystem;
// Log entries by the layout; their names are literals, so data() ends in a NUL as Case needs.
namespace L = skyrelay::cosim::run_log;
using skyrelay::testing::Result;
using skyrelay::testing::shell;

struct Case {
  const char* name;
  const char* input;                ///< text written to DIR/in.yaml, or nullptr for none
  const char* command;              ///< skyrelay arguments; {in}, {out}, {dir}, {log} are replaced
  std::vector<const char*> expect;  ///< each must appear in the output ({in} replaced)
};

std::string replace_all(std::string s, const std::string& what, const std::string& with) {
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + with.size()))
    s.replace(at, what.size(), with);
  return s;
}

// A good run log every log case starts from, written once.
const fs::path& good_log() {
  static const fs::path log = [] {
    // One per test process: ctest runs the cases in parallel processes.
    const fs::path dir =
        fs::temp_directory_path() / ("skyrelay_malformed_good_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const Result r = skyrelay::testing::sh(
        "run -q --out " + dir.string() +
        " --set physics.engine=kinematic --set physics.step_s=0.01 --set physics.log_rate_hz=5"
        " --set render.enabled=false --set planner.algorithm=hover");
    EXPECT_EQ(r.code, 0) << r.out;
    return dir / "run.h5";
  }();
  return log;
}

// Python with h5py edits copies of the good log (Debian's python3-h5py; install-deps).
bool h5py_edit(const fs::path& out, const std::string& statements) {
  fs::copy_file(good_log(), out, fs::copy_options::overwrite_existing);
  const std::string script =
      "import h5py\nf = h5py.File('" + out.string() + "', 'a')\n" + statements + "\nf.close()\n";
  const fs::path py = out.parent_path() / "edit.py";
  std::ofstream(py) << script;
  const bool ok = std::system(("/usr/bin/python3 " + py.string() + " 2>&1").c_str()) == 0;
  fs::remove(py);
  return ok;
}

class Malformed : public ::testing::TestWithParam<Case> {};

TEST_P(Malformed, ExitsTwoNamingFileAndKeyAndWritesNothing) {
  const Case& c = GetParam();
  const fs::path dir = skyrelay::testing::temp_dir(std::string("malformed_") + c.name);
  const fs::path in = dir / "in.yaml";
  if (c.input != nullptr) std::ofstream(in, std::ios::binary) << c.input;
  const std::string name = c.name;
  if (name == "deep_nesting") {
    // 100000 nested flow sequences: a recursive parser's stack runs out long before.
    std::ofstream(in) << "uav: " << std::string(100000, '[') << std::string(100000, ']') << "\n";
  }
  if (name == "alias_bomb") {
    // Nine levels of nine aliases each: 387 million strings if anything expands them.
    std::ofstream f(in);
    f << "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
    for (char k = 'b'; k <= 'i'; ++k) {
      const char p = static_cast<char>(k - 1);
      f << k << ": &" << k << " [";
      for (int i = 0; i < 9; ++i) f << (i ? ", *" : "*") << p;
      f << "]\n";
    }
    f << "ground_nodes:\n  positions_m: *i\n";
  }
  // Broken logs, made from the good one.
  const fs::path log = dir / "bad.h5";
  if (name.rfind("cli_render", 0) == 0) fs::copy_file(good_log(), log);
  if (name.rfind("log_", 0) == 0) {
    if (name == "log_garbage") std::ofstream(log) << "not an HDF5 file\n";
    if (name == "log_empty") std::ofstream(log).flush();
    if (name == "log_truncated") {
      fs::copy_file(good_log(), log);
      fs::resize_file(log, fs::file_size(log) / 2);
    }
    if (name == "log_no_energy") {
      ASSERT_TRUE(h5py_edit(log, "del f['" + L::sim::energy_j.path() + "']"));
    }
    if (name == "log_no_scenario") {
      ASSERT_TRUE(
          h5py_edit(log, "del f.attrs['" + std::string(L::root_attr::scenario.name) + "']"));
    }
    if (name == "log_bad_scenario") {
      ASSERT_TRUE(h5py_edit(log, "f.attrs['" + std::string(L::root_attr::scenario.name) +
                                     "'] = 'uav: {mass_kg: heavy}'"));
    }
    if (name == "log_empty_time") {
      const std::string t = L::sim::time_s.path();
      ASSERT_TRUE(h5py_edit(log, "del f['" + t + "']\nf.create_dataset('" + t + "', (0,))"));
    }
    if (name == "log_short_series") {
      const std::string d = L::radio::snr_db.path();
      ASSERT_TRUE(
          h5py_edit(log, "d = f['" + d + "'][:10]\ndel f['" + d + "']\nf['" + d + "'] = d"));
    }
    if (name == "log_huge_claim") {
      // A file of a few MB whose series claim 10^9 samples (32 GB): refused before allocating.
      ASSERT_TRUE(h5py_edit(log,
                            "for g in ('sim', 'radio'):\n"
                            "    for k in list(f[g].keys()):\n"
                            "        shape = (10**9,) + f[g][k].shape[1:]\n"
                            "        del f[g][k]\n"
                            "        f.create_dataset(g + '/' + k, shape, chunks=True)"));
    }
    if (name == "log_sweep_file") {
      ASSERT_TRUE(h5py_edit(log, "for k in list(f.keys()): del f[k]\nf.attrs['sweep_name'] = 'x'"));
    }
    // Logs read as data: a non-finite value, storage outside the file, a filter skyrelay
    // does not write.
    if (name == "log_infinite_time") {
      ASSERT_TRUE(h5py_edit(log, "f['" + L::sim::time_s.path() + "'][-1] = float('inf')"));
    }
    if (name == "log_nan_position") {
      ASSERT_TRUE(h5py_edit(log, "f['" + L::sim::position_m.path() + "'][3, 1] = float('nan')"));
    }
    if (name == "log_nan_flight_time") {
      ASSERT_TRUE(h5py_edit(log, "f['" + std::string(L::sim_attr::flight_time_s.object) +
                                     "'].attrs['" + std::string(L::sim_attr::flight_time_s.name) +
                                     "'] = float('nan')"));
    }
    const std::string gn = L::scenario::gn_position_m.path();
    const std::string take_gn =
        "import numpy as np\nd = f['" + gn + "'][...]\ndel f['" + gn + "']\n";
    if (name == "log_external_storage") {
      // The values in another file the log names: any local file could be read as GNs.
      const std::string raw = (dir / "elsewhere.bin").string();
      ASSERT_TRUE(h5py_edit(log, take_gn + "open('" + raw + "', 'wb').write(d.tobytes())\n" +
                                     "f.create_dataset('" + gn +
                                     "', shape=d.shape, dtype=d.dtype, external=[('" + raw +
                                     "', 0, d.nbytes)])"));
    }
    if (name == "log_virtual_dataset") {
      ASSERT_TRUE(h5py_edit(log, take_gn + "f['/scenario/source'] = d\n" +
                                     "lay = h5py.VirtualLayout(shape=d.shape, dtype=d.dtype)\n" +
                                     "lay[...] = h5py.VirtualSource('.', '/scenario/source', "
                                     "shape=d.shape)\n" +
                                     "f.create_virtual_dataset('" + gn + "', lay)"));
    }
    if (name == "log_unknown_filter") {
      ASSERT_TRUE(h5py_edit(
          log, take_gn + "f.create_dataset('" + gn + "', data=d, chunks=True, fletcher32=True)"));
    }
    if (name == "log_wrong_shape") {
      const std::string p = L::sim::position_m.path();
      ASSERT_TRUE(
          h5py_edit(log, "d = f['" + p + "'][:, :2]\ndel f['" + p + "']\nf['" + p + "'] = d"));
    }
  }
  if (name.rfind("log_is_fifo", 0) == 0) {
    ASSERT_EQ(::mkfifo(log.c_str(), 0600), 0);
  }
  if (name == "cli_propeller_fifo") {
    ASSERT_EQ(::mkfifo((dir / "geometry.csv").c_str(), 0600), 0);
  }
  std::set<std::string> before;
  for (const auto& e : fs::directory_iterator(dir)) before.insert(e.path().filename().string());

  std::string args = c.command;
  args = replace_all(args, "{in}", in.string());
  args = replace_all(args, "{out}", (dir / "out").string());
  args = replace_all(args, "{dir}", dir.string());
  args = replace_all(args, "{log}", log.string());
  // A hang is a failure too: every case gets 60 s.
  const Result r = shell("timeout 60 " + std::string(SKYRELAY_BIN) + " " + args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
  for (const char* e : c.expect) {
    std::string want = replace_all(e, "{in}", in.string());
    want = replace_all(want, "{log}", log.string());
    want = replace_all(want, "{dir}", dir.string());
    EXPECT_NE(r.out.find(want), std::string::npos) << "missing \"" << want << "\" in:\n" << r.out;
  }
  EXPECT_LT(r.out.size(), 4000u) << "a message, not a dump:\n" << r.out.substr(0, 400);
  // No computed NaN or infinity in a message ("got .nan" echoes the input, and is fine).
  EXPECT_EQ(r.out.find("-nan"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("inf Wh"), std::string::npos) << r.out;
  std::set<std::string> after;
  for (const auto& e : fs::directory_iterator(dir)) after.insert(e.path().filename().string());
  EXPECT_EQ(after, before) << "something was written";
  fs::remove_all(dir);
}

// Named in test output by its name, not its bytes.
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return info.param.name;
}

// Scenario files given to `run`: the message names the file (with its line) and the key.
const Case kScenario[] = {
    {"typo_key",
     "uav:\n  mas_kg: 3\n",
     "run {in} --out {out}",
     {"{in}:2", "uav.mas_kg", "mass_kg"}},
    {"misplaced_key", "mass_kg: 3\n", "run {in} --out {out}", {"{in}:1", "uav.mass_kg"}},
    {"text_for_number",
     "uav:\n  mass_kg: heavy\n",
     "run {in} --out {out}",
     {"{in}:2", "uav.mass_kg"}},
    {"negative_mass", "uav:\n  mass_kg: -1\n", "run {in} --out {out}", {"{in}:2", "uav.mass_kg"}},
    {"nan_mass", "uav:\n  mass_kg: .nan\n", "run {in} --out {out}", {"{in}:2", "uav.mass_kg"}},
    {"inf_battery",
     "uav:\n  battery_wh: .inf\n",
     "run {in} --out {out}",
     {"{in}:2", "uav.battery_wh"}},
    {"zero_battery",
     "uav:\n  battery_wh: 0\n",
     "run {in} --out {out}",
     {"{in}:2", "uav.battery_wh"}},
    {"huge_battery",
     "uav:\n  battery_wh: 1e300\n",
     "run {in} --out {out}",
     {"{in}:2", "uav.battery_wh"}},
    {"zero_speed",
     "uav:\n  max_speed_kmh: 0\n",
     "run {in} --out {out}",
     {"{in}:2", "uav.max_speed_kmh"}},
    {"negative_altitude",
     "uav:\n  altitude_m: -10\n",
     "run {in} --out {out}",
     {"{in}:2", "uav.altitude_m"}},
    {"unknown_vehicle",
     "uav:\n  vehicle: zeppelin\n",
     "run {in} --out {out}",
     {"{in}:2", "uav.vehicle"}},
    {"unknown_motor",
     "uav:\n  motor: warp_drive\n",
     "run {in} --out {out}",
     {"{in}:2", "uav.motor"}},
    {"negative_seed", "seed: -1\n", "run {in} --out {out}", {"{in}:1", "seed"}},
    {"zero_area", "area:\n  side_m: 0\n", "run {in} --out {out}", {"{in}:2", "area.side_m"}},
    {"zero_gns",
     "ground_nodes:\n  count: 0\n",
     "run {in} --out {out}",
     {"{in}:2", "ground_nodes.count"}},
    {"too_many_gns",
     "ground_nodes:\n  count: 100000000\n",
     "run {in} --out {out}",
     {"{in}:2", "ground_nodes.count"}},
    {"positions_not_list",
     "ground_nodes:\n  positions_m: 5\n",
     "run {in} --out {out}",
     {"{in}:2", "ground_nodes.positions_m"}},
    {"position_of_three",
     "ground_nodes:\n  positions_m:\n    - [1, 2, 3]\n",
     "run {in} --out {out}",
     {"{in}:3", "ground_nodes.positions_m"}},
    {"position_outside_area",
     "ground_nodes:\n  positions_m:\n    - [9000, 0]\n",
     "run {in} --out {out}",
     {"{in}:3", "ground_nodes.positions_m"}},
    {"count_disagrees_with_list",
     "ground_nodes:\n  count: 3\n  positions_m:\n    - [1, 2]\n",
     "run {in} --out {out}",
     {"{in}", "ground_nodes.positions_m", "ground_nodes.count"}},
    {"bs_of_two",
     "base_station:\n  position_m: [0, 0]\n",
     "run {in} --out {out}",
     {"{in}:2", "base_station.position_m"}},
    {"unknown_payload",
     "payload:\n  type: laser\n",
     "run {in} --out {out}",
     {"{in}:2", "payload.type"}},
    {"zero_elements",
     "payload:\n  type: ris\n  elements: 0\n",
     "run {in} --out {out}",
     {"{in}:3", "payload.elements"}},
    {"too_many_elements",
     "payload:\n  type: ris\n  elements: 100000\n",
     "run {in} --out {out}",
     {"{in}:3", "payload.elements"}},
    {"one_antenna",
     "payload:\n  antennas: 1\n",
     "run {in} --out {out}",
     {"{in}:2", "payload.antennas"}},
    {"ris_rows_not_divisor",
     "payload:\n  type: ris\n  elements: 1000\nradio:\n  ris:\n    rows: 7\n",
     "run {in} --out {out}",
     {"{in}:6", "radio.ris.rows"}},
    {"zero_bandwidth",
     "radio:\n  bandwidth_hz: 0\n",
     "run {in} --out {out}",
     {"{in}:2", "radio.bandwidth_hz"}},
    {"negative_wavelength",
     "radio:\n  wavelength_m: -1\n",
     "run {in} --out {out}",
     {"{in}:2", "radio.wavelength_m"}},
    {"text_exponent",
     "radio:\n  path_loss_exponent: two\n",
     "run {in} --out {out}",
     {"{in}:2", "radio.path_loss_exponent"}},
    {"unknown_channel",
     "radio:\n  channel: underwater\n",
     "run {in} --out {out}",
     {"{in}:2", "radio.channel"}},
    {"unknown_algorithm",
     "planner:\n  algorithm: teleport\n",
     "run {in} --out {out}",
     {"{in}:2", "planner.algorithm"}},
    {"unknown_schedule",
     "planner:\n  schedule: random\n",
     "run {in} --out {out}",
     {"{in}:2", "planner.schedule"}},
    {"unknown_power_model",
     "planner:\n  power_model: magic\n",
     "run {in} --out {out}",
     {"{in}:2", "planner.power_model"}},
    {"zero_slot", "planner:\n  slot_s: 0\n", "run {in} --out {out}", {"{in}:2", "planner.slot_s"}},
    {"negative_iterations",
     "planner:\n  outer_iterations: -3\n",
     "run {in} --out {out}",
     {"{in}:2", "planner.outer_iterations"}},
    {"unknown_engine",
     "physics:\n  engine: unity\n",
     "run {in} --out {out}",
     {"{in}:2", "physics.engine"}},
    {"zero_step", "physics:\n  step_s: 0\n", "run {in} --out {out}", {"{in}:2", "physics.step_s"}},
    {"step_not_dividing_slot",
     "physics:\n  step_s: 0.3\n",
     "run {in} --out {out}",
     {"physics.step_s"}},
    {"zero_log_rate",
     "physics:\n  log_rate_hz: 0\n",
     "run {in} --out {out}",
     {"{in}:2", "physics.log_rate_hz"}},
    {"zero_density",
     "environment:\n  air_density_kgpm3: 0\n",
     "run {in} --out {out}",
     {"{in}:2", "environment.air_density_kgpm3"}},
    {"negative_gravity",
     "environment:\n  gravity_mps2: -9.8\n",
     "run {in} --out {out}",
     {"{in}:2", "environment.gravity_mps2"}},
    {"zero_climb_speed",
     "mission:\n  climb_speed_mps: 0\n",
     "run {in} --out {out}",
     {"{in}:2", "mission.climb_speed_mps"}},
    {"tiny_frame",
     "render:\n  width_px: 10\n",
     "run {in} --out {out}",
     {"{in}:2", "render.width_px"}},
    {"unknown_camera",
     "render:\n  camera: fisheye\n",
     "run {in} --out {out}",
     {"{in}:2", "render.camera"}},
    {"zero_fps", "render:\n  fps: 0\n", "run {in} --out {out}", {"{in}:2", "render.fps"}},
    {"duplicate_key",
     "seed: 1\nseed: 2\n",
     "run {in} --out {out}",
     {"{in}:2", "seed", "duplicate"}},
    {"yaml_syntax", "uav: [1, 2\n", "run {in} --out {out}", {"{in}", "YAML"}},
    {"two_documents",
     "seed: 1\n---\nseed: 2\n",
     "run {in} --out {out}",
     {"{in}", "one YAML document"}},
    {"top_level_list", "- 1\n- 2\n", "run {in} --out {out}", {"{in}:1", "top level"}},
    {"section_is_scalar", "uav: 5\n", "run {in} --out {out}", {"{in}:1", "uav"}},
    {"binary_garbage", "\x01\x02\xff\xfe\x00garbage\x7f", "run {in} --out {out}", {"{in}"}},
    {"deep_nesting", nullptr, "run {in} --out {out}", {"{in}"}},
    {"alias_bomb", nullptr, "run {in} --out {out}", {"{in}"}},
    {"scenario_is_directory", nullptr, "run {dir} --out {out}", {"{dir}"}},
    {"scenario_is_device", nullptr, "run /dev/zero --out {out}", {"/dev/zero"}},
    {"scenario_missing", nullptr, "run {dir}/missing.yaml --out {out}", {"missing.yaml"}},
    {"show_typo", "uav:\n  mas_kg: 3\n", "scenario show {in}", {"{in}:2", "uav.mas_kg"}},
    // --set: the message names --set and the key.
    {"set_without_equals", nullptr, "run --set uav.mass_kg --out {out}", {"--set", "uav.mass_kg"}},
    {"set_unknown_key", nullptr, "run --set uav.mas_kg=3 --out {out}", {"--set", "uav.mas_kg"}},
    {"set_bad_yaml", nullptr, "run --set 'uav.mass_kg=[' --out {out}", {"--set", "uav.mass_kg"}},
    {"set_wrong_type", nullptr, "run --set uav.mass_kg=abc --out {out}", {"--set", "uav.mass_kg"}},
    {"set_out_of_range",
     nullptr,
     "run --set payload.antennas=99 --out {out}",
     {"--set", "payload.antennas"}},
    {"set_section", nullptr, "run --set uav=3 --out {out}", {"--set", "uav"}},
    {"set_two_documents",
     nullptr,
     "run --set 'seed=1\n---\n2' --out {out}",
     {"--set", "seed", "one YAML value"}},
    {"set_yes_for_boolean",
     nullptr,
     "run --set render.enabled=yes --out {out}",
     {"--set", "render.enabled", "true|false"}},
};
INSTANTIATE_TEST_SUITE_P(Scenario, Malformed, ::testing::ValuesIn(kScenario), case_name);

// Sweep files: the message names the sweep file and the key.
const Case kSweep[] = {
    {"sweep_unknown_key",
     "monte_carlo: 2\ngrids:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out}",
     {"{in}:2", "grids"}},
    {"sweep_zero_mc",
     "monte_carlo: 0\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out}",
     {"{in}:1", "monte_carlo"}},
    {"sweep_text_mc",
     "monte_carlo: many\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out}",
     {"{in}:1", "monte_carlo"}},
    {"sweep_grid_typo",
     "monte_carlo: 2\ngrid:\n  payload.antenas: [2, 4]\n",
     "sweep {in} --out {out}",
     {"{in}:3", "payload.antenas"}},
    {"sweep_grid_bad_value",
     "monte_carlo: 2\ngrid:\n  payload.antennas: [1]\n",
     "sweep {in} --out {out}",
     {"{in}:3", "payload.antennas"}},
    {"sweep_zero_step",
     "monte_carlo: 2\ngrid:\n  payload.antennas: {start: 2, stop: 12, step: 0}\n",
     "sweep {in} --out {out}",
     {"{in}:3", "payload.antennas"}},
    {"sweep_huge_range",
     "monte_carlo: 2\ngrid:\n  radio.noise_power_dbm: {start: -1e300, stop: 1e300, step: 1e-300}\n",
     "sweep {in} --out {out}",
     {"{in}:3", "radio.noise_power_dbm"}},
    {"sweep_empty_values",
     "monte_carlo: 2\ngrid:\n  payload.antennas: []\n",
     "sweep {in} --out {out}",
     {"{in}:3", "payload.antennas"}},
    {"sweep_duplicate_grid_key",
     "monte_carlo: 2\ngrid:\n  payload.antennas: [2]\n  payload.antennas: [4]\n",
     "sweep {in} --out {out}",
     {"{in}:4", "payload.antennas"}},
    {"sweep_missing_base",
     "base: missing.yaml\nmonte_carlo: 2\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out}",
     {"{in}:1", "base"}},
    {"sweep_bad_scenario_key",
     "monte_carlo: 2\nscenario: {uav.mas_kg: 3}\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out}",
     {"{in}:2", "uav.mas_kg"}},
    {"sweep_negative_seed",
     "monte_carlo: 2\nseed: -5\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out}",
     {"{in}:2", "seed"}},
    {"sweep_yaml_syntax", "monte_carlo: [2\n", "sweep {in} --out {out}", {"{in}", "YAML"}},
    {"sweep_is_directory", nullptr, "sweep {dir} --out {out}", {"{dir}"}},
    {"sweep_is_device", nullptr, "sweep /dev/zero --out {out}", {"/dev/zero"}},
    {"sweep_mc_zero_flag",
     "monte_carlo: 2\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out} --mc 0",
     {"--mc"}},
    {"sweep_jobs_zero",
     "monte_carlo: 2\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out} --jobs 0",
     {"--jobs"}},
    {"sweep_negative_threads",
     "monte_carlo: 2\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out} --threads -2",
     {"--threads"}},
    {"sweep_bad_shard",
     "monte_carlo: 2\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out} --shard 3/2",
     {"--shard"}},
    {"sweep_text_shard",
     "monte_carlo: 2\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out} --shard x",
     {"--shard"}},
    {"sweep_empty_shard",
     "monte_carlo: 2\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out} --shard ''",
     {"--shard", "got ''"}},
    {"sweep_fly_yes",
     "monte_carlo: 2\nfly: yes\ngrid:\n  payload.antennas: [2]\n",
     "sweep {in} --out {out}",
     {"{in}:2", "fly: expected true or false"}},
    {"sweep_merge_not_a_sweep", nullptr, "sweep merge {dir}", {"{dir}"}},
    {"sweep_status_not_a_sweep", nullptr, "sweep status {dir}", {"{dir}"}},
};
INSTANTIATE_TEST_SUITE_P(Sweep, Malformed, ::testing::ValuesIn(kSweep), case_name);

// Logs given to info and render: the message names the file and the dataset.
const Case kLog[] = {
    {"log_garbage", nullptr, "render {log} --out {out}", {"{log}"}},
    {"log_empty", nullptr, "info {log}", {"{log}"}},
    {"log_truncated", nullptr, "render {log} --out {out}", {"{log}"}},
    {"log_no_energy",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::sim::energy_j.object.data()}},
    {"log_no_scenario",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::root_attr::scenario.name.data()}},
    {"log_bad_scenario", nullptr, "render {log} --out {out}", {"{log}", "uav.mass_kg"}},
    {"log_empty_time",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::sim::time_s.object.data()}},
    {"log_short_series",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::radio::snr_db.object.data()}},
    {"log_huge_claim", nullptr, "render {log} --out {out}", {"{log}", "claims"}},
    {"log_sweep_file", nullptr, "render {log} --out {out}", {"{log}"}},
    {"log_wrong_shape",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::sim::position_m.object.data()}},
    {"log_missing", nullptr, "info {dir}/missing.h5", {"missing.h5"}},
    {"log_is_fifo", nullptr, "info {log}", {"{log}", "not a regular file"}},
    {"log_is_fifo_render", nullptr, "render {log} --out {out}", {"{log}", "not a regular file"}},
    {"log_infinite_time",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::sim::time_s.object.data(), "finite"}},
    {"log_nan_position",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::sim::position_m.object.data(), "finite"}},
    {"log_nan_flight_time",
     nullptr,
     "info {log}",
     {"{log}", L::sim_attr::flight_time_s.name.data(), "finite"}},
    {"log_external_storage",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::scenario::gn_position_m.object.data(), "external storage"}},
    {"log_virtual_dataset",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::scenario::gn_position_m.object.data(), "virtual dataset"}},
    {"log_unknown_filter",
     nullptr,
     "render {log} --out {out}",
     {"{log}", L::scenario::gn_position_m.object.data(), "filter"}},
};
INSTANTIATE_TEST_SUITE_P(Log, Malformed, ::testing::ValuesIn(kLog), case_name);

// Command lines: the message names the option.
const Case kCli[] = {
    {"cli_unknown_command", nullptr, "fly", {"fly"}},
    {"cli_unknown_option", nullptr, "run --out {out} --turbo", {"--turbo"}},
    {"cli_run_negative_threads", nullptr, "run --out {out} --threads -1", {"--threads"}},
    {"cli_empty_out", nullptr, "run --out ''", {"--out"}},
    {"cli_two_files", "seed: 1\n", "run {in} {in} --out {out}", {"{in}"}},
    {"cli_render_bad_camera", nullptr, "render {log} --out {out} --camera fisheye", {"--camera"}},
    {"cli_render_bad_size", nullptr, "render {log} --out {out} --size 0x0", {"--size"}},
    {"cli_render_text_fps", nullptr, "render {log} --out {out} --fps fast", {"--fps"}},
    {"cli_render_huge_fps", nullptr, "render {log} --out {out} --fps 1e9", {"--fps"}},
    {"cli_render_tiny_speed", nullptr, "render {log} --out {out} --speed 1e-9", {"--speed"}},
    {"cli_render_infinite_to", nullptr, "render {log} --out {out} --to inf", {"--to"}},
    {"cli_render_nan_still", nullptr, "render {log} --out {out} --still nan", {"--still"}},
    {"cli_render_too_many_frames",
     nullptr,
     "render {log} --out {out} --speed 0.01 --fps 240",
     {"frames; at most"}},
    {"cli_propeller_fifo",
     nullptr,
     "propeller {dir}/geometry.csv --diameter-in 10 --rpm 5000",
     {"geometry.csv", "not a regular file"}},
    {"cli_propeller_device",
     nullptr,
     "propeller /dev/zero --diameter-in 10 --rpm 5000",
     {"/dev/zero", "not a regular file"}},
    {"cli_validate_empty_out", nullptr, "validate --out ''", {"--out"}},
    {"cli_info_nothing", nullptr, "info", {"RUN_H5"}},
    {"cli_propeller_no_geometry", nullptr, "propeller --diameter-in 10 --rpm 5000", {"GEOMETRY"}},
};
INSTANTIATE_TEST_SUITE_P(Cli, Malformed, ::testing::ValuesIn(kCli), case_name);

}  // namespace
