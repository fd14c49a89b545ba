#include "skyrelay/cosim/log_layout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../common/temp_dir.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/replay.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
namespace L = run_log;

using skyrelay::testing::temp_dir;

std::vector<std::uint64_t> dims_of(std::string_view shape, std::uint64_t t, std::uint64_t n,
                                   std::uint64_t k, std::uint64_t c, std::uint64_t i,
                                   std::uint64_t r) {
  std::vector<std::uint64_t> out;
  std::stringstream ss{std::string(shape)};
  for (std::string d; std::getline(ss, d, ',');) {
    out.push_back(d == "T"   ? t
                  : d == "N" ? n
                  : d == "K" ? k
                  : d == "C" ? c
                  : d == "I" ? i
                  : d == "R" ? r
                             : std::stoull(d));
  }
  return out;
}

// A record with every optional part of the log present: rigid body with BEMT power, radio v2,
// an N search, outer iterations, in-flight replans and a battery that emptied. Sizes T = 5,
// N = 4, K = 3, C = 2, I = 3, R = 2.
RunRecord full_record() {
  RunRecord r;
  r.scenario_yaml =
      scenarios::to_yaml(scenarios::load_default_scenario({"planner.algorithm=hover"}));
  r.seed = 7;
  r.gn_world_m = {{1, 2, 0}, {3, 4, 0}, {5, 6, 0}};
  r.bs_world_m = {0, 0, 15};
  r.area_side_m = 750;
  r.altitude_m = 100;
  r.payload_size = 12;
  r.payload = "fdr";
  planner::Plan& p = r.plan;
  p.slot_s = 1.0;
  p.position_m.assign(4, Eigen::Vector3d(0, 0, 100));
  p.served_gn = {0, 1, -1, 2};
  p.slot_speed_mps.assign(4, 1.0);
  p.slot_relay_power_w.assign(4, 0.5);
  p.slot_snr = {2.0, 3.0, 0.0, 4.0};
  p.slot_rate_bps = {1e6, 2e6, 0.0, 3e6};
  p.slot_power_w.assign(4, 700.0);
  p.gn_bits = Eigen::Vector3d(1e6, 2e6, 3e6);
  p.n_sweep_slots = {3, 4};
  p.n_sweep_r_min_bits = {0.5e6, 1e6};
  p.iterations_r_min_bits = {0.2e6, 0.8e6, 1e6};
  p.summary.slots = 4;
  p.summary.algorithm = "alg1";
  r.engine = "bullet";
  r.power_model = "paper";
  r.rigid_body = true;
  r.slot_energy_drawn_j = 2700.0;
  for (const auto& [name, kind] : planner::kPowerModelNames) r.model_energies.push_back({kind, 2800.0, -0.036});
  Trace& tr = r.trace;
  for (int s = 0; s < 5; ++s) {
    tr.time_s.push_back(s);
    tr.position_m.emplace_back(0, 0, 100);
    tr.velocity_mps.emplace_back(0, 0, 0);
    tr.reference_position_m.emplace_back(0, 0, 100);
    tr.power_w.push_back(700);
    tr.energy_j.push_back(700 * s);
    tr.attitude_wxyz.emplace_back(1, 0, 0, 0);
    tr.body_rate_radps.emplace_back(0, 0, 0);
    tr.motor_thrust_n.push_back({10, 10, 10, 10});
    tr.motor_power_w.push_back({175, 175, 175, 175});
    tr.served_gn.push_back(s % 3);
    tr.snr_db.push_back(3.0);
    tr.rate_bps.push_back(1e6);
    tr.relay_power_w.push_back(0.5);
    tr.rotor_speed_radps.push_back({500, 500, 500, 500});
    for (auto* v : {&tr.shaft_power_w, &tr.battery_voltage_v, &tr.battery_current_a,
                    &tr.state_of_charge, &tr.theta_in_rad, &tr.theta_out_rad, &tr.gain_in,
                    &tr.gain_out, &tr.array_factor, &tr.hop1_gain, &tr.hop2_gain}) {
      v->push_back(0.5);
    }
  }
  r.flown_gn_bits = Eigen::Vector3d(1e6, 2e6, 3e6);
  r.flown_r_min_bits = 1e6;
  r.slot_energy_flown_j.assign(4, 700.0);
  r.flown_energy_j = 2800;
  r.flight_time_s = 4;
  r.battery_j = 162000;
  r.battery_depleted_at_s = 3.5;
  r.outcome = physics::FlightOutcome::battery_depleted;
  r.power_source = "bemt";
  r.vehicle = "at4130";
  r.steps = 4000;
  r.radio_v2 = true;
  r.attitude_aware = true;
  r.channel = "air_to_ground";
  r.phase_tracking = "slot";
  r.channel_seed = 99;
  r.slot_snr_flown = {2.0, 3.0, 0.0, 4.0};
  r.slot_bits_flown = {1e6, 2e6, 0.0, 3e6};
  r.replan_every_slots = 1;
  r.initial_r_min_bits = 0.9e6;
  r.initial_energy_j = 2900;
  for (int j = 1; j <= 2; ++j) {
    ReplanRecord rp;
    rp.first_slot = j;
    rp.time_s = j;
    rp.delivered_bits = Eigen::Vector3d(0.5e6 * j, 0.0, 0.0);
    rp.energy_left_j = 162000 - 700 * j;
    rp.scale = 1.0;
    rp.r_min_bits = 1e6;
    rp.stale_r_min_bits = 0.9e6;
    rp.remaining_energy_j = 700 * (4 - j);
    rp.served_gn = {0, 1, -1, 2};
    r.replans.push_back(rp);
  }
  return r;
}

// Attributes HDF5 itself or the dataset layer add: not entries of the layout.
bool layer_attribute(const std::string& name) {
  static const std::set<std::string> names{"units",          "description",    "CLASS",     "NAME",
                                           "DIMENSION_LIST", "REFERENCE_LIST", "_FillValue"};
  return names.count(name) > 0;
}

TEST(LogLayout, KeysAndPlacesAreUniqueAndEveryEntryIsDescribed) {
  std::set<std::string> keys, places;
  for (const L::Entry* e : L::entries()) {
    EXPECT_TRUE(keys.insert(std::string(e->key)).second) << "duplicate key " << e->key;
    EXPECT_TRUE(places.insert(e->where()).second) << "duplicate place " << e->where();
    EXPECT_FALSE(e->description.empty()) << e->key;
    EXPECT_EQ(&L::entry(e->key), e);
    if (e->is_attribute()) {
      EXPECT_TRUE(e->shape.empty()) << e->key << ": attributes are scalars";
    } else {
      EXPECT_FALSE(e->shape.empty()) << e->key;
      EXPECT_NE(e->type, L::Type::str) << e->key;
      EXPECT_FALSE(e->units.empty()) << e->key << ": every dataset has units";
    }
    // Units only on numbers, and the SI suffix of a name agrees with its units.
    if (e->type == L::Type::str) {
      EXPECT_TRUE(e->units.empty()) << e->key;
    }
    const std::string_view leaf = e->is_attribute() ? e->name : e->object;
    for (const auto& [suffix, units] :
         std::vector<std::pair<std::string, std::string>>{{"_m", "m"},
                                                          {"_s", "s"},
                                                          {"_w", "W"},
                                                          {"_j", "J"},
                                                          {"_bits", "bit"},
                                                          {"_bps", "bit/s"},
                                                          {"_mps", "m/s"},
                                                          {"_db", "dB"},
                                                          {"_rad", "rad"}}) {
      if (leaf.size() > suffix.size() && leaf.ends_with(suffix)) {
        EXPECT_EQ(e->units, units) << e->key;
      }
    }
  }
  EXPECT_THROW(L::entry("plan.no_such_entry"), std::out_of_range);
}

TEST(LogLayout, FullLogHoldsExactlyTheLayoutsEntriesWithTheirShapesAndUnits) {
  const fs::path dir = temp_dir("layout_full");
  const RunRecord r = full_record();
  write_run_log(dir / "run.h5", r);
  const H5Reader rd(dir / "run.h5");

  std::set<std::string> expected;
  for (const L::Entry* e : L::entries()) expected.insert(e->where());
  std::set<std::string> found;
  std::function<void(const std::string&)> walk = [&](const std::string& group) {
    for (const std::string& a : rd.attr_names(group)) found.insert(group + "@" + a);
    for (const std::string& name : rd.list(group)) {
      const std::string path = (group == "/" ? "/" : group + "/") + name;
      if (rd.is_group(path)) {
        walk(path);
        continue;
      }
      found.insert(path);
      for (const std::string& a : rd.attr_names(path)) {
        if (!layer_attribute(a)) found.insert(path + "@" + a);
      }
    }
  };
  walk("/");
  EXPECT_EQ(found, expected);
  // Missing values are marked, never NaN in the file (h5.hpp kMissingValue).
  for (const L::Entry* e : L::entries()) {
    if (e->is_attribute()) continue;
    EXPECT_EQ(rd.has_attr(e->path(), "_FillValue"), e->missing_when_idle) << e->key;
  }

  for (const L::Entry* e : L::entries()) {
    const std::string object(e->object), name(e->name);
    if (e->is_attribute()) {
      switch (e->type) {
        case L::Type::str:
          EXPECT_NO_THROW(rd.attr_string(object, name)) << e->key;
          break;
        case L::Type::f64:
          EXPECT_TRUE(std::isfinite(rd.attr_double(object, name)) ||
                      e == &L::validation_attr::rel_error)
              << e->key;
          break;
        default:
          EXPECT_NO_THROW(rd.attr_int(object, name)) << e->key;
      }
      continue;
    }
    EXPECT_EQ(rd.dims(object), dims_of(e->shape, 5, 4, 3, 2, 3, 2)) << e->key;
    EXPECT_EQ(rd.attr_string(object, "units"), e->units) << e->key;
    EXPECT_EQ(rd.attr_string(object, "description"), e->description) << e->key;
    if (e->type == L::Type::i32) {
      EXPECT_NO_THROW(rd.read_int(object)) << e->key;
    }
  }
  EXPECT_EQ(rd.attr_int("/", "layout_version"), L::kLayoutVersion);
  EXPECT_EQ(rd.attr_string("/", "conventions"), L::conventions_text());
  fs::remove_all(dir);
}

TEST(LogLayout, EveryRunLogHoldsTheAlwaysEntriesAndOnlyLayoutEntries) {
  const fs::path dir = temp_dir("layout_run");
  const RunRecord r =
      run(scenarios::load_default_scenario({"planner.algorithm=hover", "physics.engine=kinematic",
                                            "physics.step_s=0.01", "physics.log_rate_hz=10"}));
  write_run_log(dir / "run.h5", r);
  const H5Reader rd(dir / "run.h5");
  for (const L::Entry* e : L::entries()) {
    const std::string object(e->object);
    const bool present =
        e->is_attribute() ? rd.has_attr(object, std::string(e->name)) : rd.exists(object);
    if (e->presence == L::Presence::always) {
      EXPECT_TRUE(present) << e->key;
    }
    // A kinematic hover has no rigid body, no N search, no radio v2 and no replans.
    if (e->presence == L::Presence::rigid_body || e->presence == L::Presence::bemt ||
        e->presence == L::Presence::radio_v2 || e->presence == L::Presence::replans) {
      EXPECT_FALSE(present) << e->key;
    }
  }
  fs::remove_all(dir);
}

TEST(LogLayout, CommittedJsonExportMatchesTheTable) {
  // tools/run_log_layout.json is what the Python tools read; regenerate it with
  // `skyrelay info --layout > tools/run_log_layout.json` when the layout changes.
  const char* src = std::getenv("SKYRELAY_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  std::ifstream in(fs::path(src) / "tools" / "run_log_layout.json");
  ASSERT_TRUE(in) << "tools/run_log_layout.json missing";
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), L::layout_json());
}

// How rewritten() changes one entry of a log.
enum class Edit {
  drop,         ///< leave it out
  blank,        ///< a text attribute as "", a number attribute as 0
  negative,     ///< a number attribute as -1
  one_row_less  ///< a dataset without its last row
};

// The log at `from` rewritten to `to` through the reader and writer of this layer, with one
// entry changed; every other entry, attribute and dataset type comes from the layout.
fs::path rewritten(const fs::path& from, const fs::path& to, const L::Entry& target, Edit edit) {
  const H5Reader rd(from);
  H5Writer w(to);
  const auto entry_at = [](const std::string& object, const std::string& name) {
    for (const L::Entry* x : L::entries()) {
      if (x->object == object && x->name == name) return x;
    }
    return static_cast<const L::Entry*>(nullptr);
  };
  const bool target_attr = target.is_attribute();
  std::function<void(const std::string&)> copy = [&](const std::string& group) {
    for (const std::string& a : rd.attr_names(group)) {
      const L::Entry* e = entry_at(group, a);
      if (e == nullptr) continue;
      const bool hit = target_attr && e == &target;
      if (hit && edit == Edit::drop) continue;
      if (e->type == L::Type::str) {
        w.attr(group, a, hit ? std::string() : rd.attr_string(group, a));
      } else if (e->type == L::Type::f64) {
        w.attr(group, a, hit ? (edit == Edit::negative ? -1.0 : 0.0) : rd.attr_double(group, a));
      } else {
        w.attr(group, a,
               hit ? std::int64_t{edit == Edit::negative ? -1 : 0} : rd.attr_int(group, a));
      }
    }
    for (const std::string& m : rd.list(group)) {
      const std::string path = (group == "/" ? "/" : group + "/") + m;
      if (rd.is_group(path)) {
        copy(path);
        continue;
      }
      const bool hit = !target_attr && path == target.path();
      if (hit && edit == Edit::drop) continue;
      const L::Entry* e = entry_at(path, "");
      DatasetSpec spec;
      spec.dims = rd.dims(path);
      spec.units = rd.attr_string(path, "units");
      spec.missing_allowed = rd.has_attr(path, "_FillValue");
      const auto cut = [&](auto values) {
        if (hit && edit == Edit::one_row_less && !spec.dims.empty() && spec.dims[0] > 0) {
          const std::size_t row = values.size() / spec.dims[0];
          values.resize(values.size() - row);
          --spec.dims[0];
        }
        return values;
      };
      if (e != nullptr && (e->type == L::Type::i32 || e->type == L::Type::i64)) {
        w.write(path, cut(rd.read_int(path)), spec);
      } else {
        w.write(path, cut(rd.read_double(path)), spec);
      }
    }
  };
  copy("/");
  w.commit();
  return to;
}

TEST(LogLayout, ReplayRefusesALogMissingAnEntryEveryLogHasOrHoldingOneItCannotDraw) {
  // The replay reads what every log has and invents nothing: a log without /sim/energy_j or
  // the plan's slot length, or with a value it could only draw by making something up (an
  // empty scenario would load as the default, an unknown payload would drop its mass, a slot
  // length or battery of 0 divides the overlay), is refused, naming the entry.
  const fs::path dir = temp_dir("layout_replay");
  RunRecord r = full_record();
  write_run_log(dir / "run.h5", r);
  EXPECT_NO_THROW(Replay{dir / "run.h5"});
  const std::vector<std::pair<const L::Entry*, Edit>> cases = {
      {&L::sim::energy_j, Edit::drop},
      {&L::radio::snr_db, Edit::drop},
      {&L::plan_attr::slot_s, Edit::drop},
      {&L::sim_attr::battery_j, Edit::drop},
      {&L::root_attr::scenario, Edit::drop},
      {&L::root_attr::scenario, Edit::blank},
      {&L::root_attr::payload, Edit::blank},
      {&L::plan_attr::slot_s, Edit::blank},
      {&L::plan_attr::slot_s, Edit::negative},
      {&L::sim_attr::battery_j, Edit::blank},
      {&L::plan::position_m, Edit::one_row_less},
      {&L::scenario::bs_position_m, Edit::one_row_less},
  };
  for (const auto& [e, edit] : cases) {
    const fs::path cut = rewritten(dir / "run.h5", dir / "cut.h5", *e, edit);
    try {
      Replay replay(cut);
      ADD_FAILURE() << "a log with " << e->where() << " edited (" << static_cast<int>(edit)
                    << ") was read";
    } catch (const H5Error& err) {
      EXPECT_NE(std::string(err.what()).find(e->where()), std::string::npos) << err.what();
    }
    fs::remove(cut);
  }
  fs::remove_all(dir);
}

TEST(LogLayout, H5pyReadsStringsAsStrAndEverySeriesOnTheTimeAxis) {
  const fs::path dir = temp_dir("layout_h5py");
  write_run_log(dir / "run.h5", full_record());
  std::string py;
  for (const char* cand : {"python3", "/usr/bin/python3"}) {
    const std::string cmd = std::string(cand) + " -c 'import h5py' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) {
      py = cand;
      break;
    }
  }
  if (py.empty()) GTEST_SKIP() << "no python3 with h5py";
  std::ofstream(dir / "check.py") << R"(import sys, h5py
f = h5py.File(sys.argv[1], "r")
assert isinstance(f.attrs["payload"], str), type(f.attrs["payload"])
assert isinstance(f["/plan"].attrs["algorithm"], str)
assert isinstance(f["/sim/position_m"].attrs["units"], str)
n = 0
for g in ("sim", "radio"):
    for name, d in f[g].items():
        if d.shape and d.shape[0] == f["/sim/time_s"].shape[0] and name != "time_s":
            assert d.dims[0][0].name == "/sim/time_s", (g, name)
            n += 1
assert n >= 20, n
assert f["/radio/served_gn"].attrs["index_base"] == 0
assert f["/radio/served_gn"].attrs["idle"] == -1
)";
  const std::string cmd = py + " " + (dir / "check.py").string() + " " + (dir / "run.h5").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace skyrelay::cosim
