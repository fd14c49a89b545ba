#pragma once
// A run log loaded for playback: the render scene at any time t, interpolated between the
// logged /sim samples. This is where the log meets render/: render knows nothing of HDF5 or
// cosim, cosim fills render::Scene. Units SI; world frame x, y ground, z up (metres).

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "skyrelay/render/scene.hpp"

namespace skyrelay::cosim {

class H5Reader;

/// How scene_at animates what the log does not hold.
struct SceneOptions {
  /// Rotor spin drawn, in revolutions per second of flight time at hover thrust (rotors
  /// spin in proportion to thrust). A video at speed X wants about 2 / X so that blades
  /// turn visibly instead of aliasing.
  double rotor_rev_per_s = 2.0;
};

class Replay {
 public:
  /// Reads a run log written by write_run_log. Works for kinematic and rigid-body logs
  /// (attitude and motor thrust are used when /sim/attitude_wxyz, /sim/motor_thrust_n exist;
  /// else level attitude, yawed along the direction of travel, and hover thrust).
  /// Throws H5Error if the file is unreadable, not a skyrelay run log, or lacks an entry
  /// that every run log has (log_layout.hpp): nothing is made up.
  explicit Replay(const std::filesystem::path& run_h5);

  double start_s() const { return time_s_.front(); }
  double end_s() const { return time_s_.back(); }
  bool rigid_body() const { return !attitude_wxyz_.empty(); }

  /// The scene at t_s (clamped to [start_s, end_s]).
  render::Scene scene_at(double t_s, const SceneOptions& options = {}) const;

 private:
  void load(const H5Reader& rd, const std::string& file);
  std::size_t sample_before(double t_s) const;
  double heading_at(double t_s) const;

  // Static.
  render::Scene base_;  // area, BS, GN positions and targets, payload, planned path
  double slot_s_ = 1.0;
  int slots_ = 0;
  double battery_j_ = 0.0;
  std::vector<double> slot_power_w_;
  // /sim and /radio, T samples.
  std::vector<double> time_s_;
  std::vector<std::array<double, 3>> position_m_;
  std::vector<std::array<double, 4>> attitude_wxyz_, thrust_n_;
  std::vector<double> energy_j_, snr_db_, rate_bps_;
  std::vector<int> served_gn_;
  std::vector<double> spin_s_;  // integral of thrust / hover thrust, per motor, flattened T x 4
  // Delivered bits: per GN, the samples at which it was served and the bits before them.
  struct Served {
    std::vector<std::size_t> sample;
    std::vector<double> bits_before;
  };
  std::vector<Served> served_;
  std::vector<double> bits_scale_;  // integrated rate -> logged /radio/gn_bits
  // Flown path, decimated: vertex and the time it was reached.
  std::vector<render::Vec3> path_m_;
  std::vector<double> path_t_s_;
};

}  // namespace skyrelay::cosim
