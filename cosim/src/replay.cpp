#include "skyrelay/cosim/replay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <utility>

#include "log_read.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log_layout.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

constexpr double kPi = std::numbers::pi;

namespace L = run_log;

/// Beyond any quantity a log holds (positions, energies, rates, bits, times): a value past
/// it would overflow what is derived from it (squares of distances, sums of bits).
constexpr double kMaxAbsLogValue = 1e18;

/// Every value finite and within +-kMaxAbsLogValue; NaN only where the layout marks the
/// entry missing when idle. The log's numbers are data to check before use.
void require_finite(const L::Entry& e, const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(v[i]) && e.missing_when_idle) continue;
    if (!(std::abs(v[i]) <= kMaxAbsLogValue)) {
      throw H5Error(e.where() + ": value " + std::to_string(i) + " is " + std::to_string(v[i]) +
                    ": expected a finite value within +-1e18");
    }
  }
}

/// A (rows, N) dataset; empty if the entry is absent and optional (not `always`).
template <std::size_t N>
std::vector<std::array<double, N>> rows(const H5Reader& rd, const L::Entry& e,
                                        std::size_t expect_rows) {
  std::vector<std::array<double, N>> out;
  if (!rd.exists(e.path())) {
    if (e.presence == L::Presence::always) throw H5Error(e.where() + ": missing");
    return out;
  }
  const auto d = rd.dims(e.path());
  if (d.size() != 2 || d[1] != N || d[0] != expect_rows) {
    throw H5Error(e.where() + ": expected shape (" + std::to_string(expect_rows) + ", " +
                  std::to_string(N) + ")");
  }
  const std::vector<double> flat = rd.read_double(e.path());
  require_finite(e, flat.data(), flat.size());
  out.resize(expect_rows);
  for (std::size_t i = 0; i < expect_rows; ++i) {
    for (std::size_t k = 0; k < N; ++k) out[i][k] = flat[i * N + k];
  }
  return out;
}

std::vector<double> column(const H5Reader& rd, const L::Entry& e, std::size_t n) {
  if (!rd.exists(e.path())) throw H5Error(e.where() + ": missing");
  std::vector<double> v = rd.read_double(e.path());
  if (v.size() != n) {
    throw H5Error(e.where() + ": expected " + std::to_string(n) + " values, got " +
                  std::to_string(v.size()));
  }
  require_finite(e, v.data(), v.size());
  return v;
}

using detail::attr_double;
using detail::attr_int;
using detail::attr_string;

render::Vec3 vec(const std::array<double, 3>& a) {
  return {a[0], a[1], a[2]};
}

}  // namespace

Replay::Replay(const std::filesystem::path& run_h5) {
  detail::naming_file(run_h5.string(), [&] { load(H5Reader(run_h5), run_h5.string()); });
}

void Replay::load(const H5Reader& rd, const std::string& file) {
  for (const L::Entry* required :
       {&L::sim::time_s, &L::sim::position_m, &L::scenario::gn_position_m,
        &L::scenario::bs_position_m, &L::radio::served_gn}) {
    if (!rd.exists(required->path())) {
      throw H5Error("not a skyrelay run log (no " + required->path() + ")");
    }
  }
  // The resolved scenario gives the area, payload and vehicle. A log without one that this
  // skyrelay reads is refused: drawing it from made-up masses and sizes would mislead.
  std::optional<scenarios::Scenario> sc;
  const std::string yaml = attr_string(rd, L::root_attr::scenario);
  // An empty text would load as the embedded default and so draw a vehicle the log never had.
  if (yaml.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw H5Error(L::root_attr::scenario.where() +
                  ": expected the resolved scenario, got an empty text");
  }
  try {
    sc = scenarios::load_scenario(yaml, file);
  } catch (const scenarios::ScenarioError& e) {
    throw H5Error(L::root_attr::scenario.where() +
                  ": not a scenario this skyrelay reads (a log of another version?): " + e.what());
  }
  time_s_ = rd.read_double(L::sim::time_s.path());
  const std::size_t t = time_s_.size();
  if (t == 0) throw H5Error(L::sim::time_s.where() + " is empty");
  require_finite(L::sim::time_s, time_s_.data(), t);
  for (std::size_t i = 1; i < t; ++i) {
    if (!(time_s_[i] >= time_s_[i - 1])) {
      throw H5Error(L::sim::time_s.where() + ": decreases at sample " + std::to_string(i) + " (" +
                    std::to_string(time_s_[i - 1]) + " then " + std::to_string(time_s_[i]) + " s)");
    }
  }
  position_m_ = rows<3>(rd, L::sim::position_m, t);
  attitude_wxyz_ = rows<4>(rd, L::sim::attitude_wxyz, t);
  thrust_n_ = rows<4>(rd, L::sim::motor_thrust_n, t);
  energy_j_ = column(rd, L::sim::energy_j, t);
  snr_db_ = column(rd, L::radio::snr_db, t);
  rate_bps_ = column(rd, L::radio::rate_bps, t);
  const std::vector<std::int32_t> served = rd.read_int(L::radio::served_gn.path());
  if (served.size() != t)
    throw H5Error(L::radio::served_gn.where() + ": expected one value per sample");
  served_gn_.assign(served.begin(), served.end());

  render::Scene& b = base_;
  const std::vector<double> gn = rd.read_double(L::scenario::gn_position_m.path());
  const std::vector<double> bs = rd.read_double(L::scenario::bs_position_m.path());
  if (bs.size() != 3) {
    throw H5Error(L::scenario::bs_position_m.where() + ": expected 3 values, got " +
                  std::to_string(bs.size()));
  }
  if (gn.size() % 3 != 0) {
    throw H5Error(L::scenario::gn_position_m.where() + ": expected (K, 3) values, got " +
                  std::to_string(gn.size()));
  }
  require_finite(L::scenario::gn_position_m, gn.data(), gn.size());
  require_finite(L::scenario::bs_position_m, bs.data(), bs.size());
  for (std::size_t i = 0; i < t; ++i) {
    if (served_gn_[i] < -1 || served_gn_[i] >= static_cast<int>(gn.size() / 3)) {
      throw H5Error(L::radio::served_gn.where() + ": sample " + std::to_string(i) + " serves GN " +
                    std::to_string(served_gn_[i]) + ", expected -1 (idle) to " +
                    std::to_string(gn.size() / 3 - 1));
    }
  }
  b.bs_position_m = {bs[0], bs[1], bs[2]};
  const std::size_t k = gn.size() / 3;
  const std::vector<double> gn_bits = column(rd, L::radio::gn_bits, k);
  for (std::size_t i = 0; i < k; ++i) {
    render::GroundNode g;
    g.position_m = {gn[3 * i], gn[3 * i + 1], gn[3 * i + 2]};
    g.target_bits = gn_bits[i];
    b.gns.push_back(g);
  }
  b.area_side_m = sc->area.side_m;
  b.snr_threshold_db = sc->radio.snr_threshold_db;

  const std::string payload = attr_string(rd, L::root_attr::payload);
  render::Uav& u = b.uav;
  const double wavelength_m = sc->radio.wavelength_m;
  const double frame_area_m2 = sc->uav.frame_area_m2;
  u.frame_diagonal_m = std::sqrt(2.0 * frame_area_m2);  // A_UAV is a square frame
  double payload_kg = 0.0;
  if (payload == "ris") {
    u.payload = render::PayloadKind::ris;
    u.ris_elements = sc->payload.elements;
    u.ris_element_side_m = wavelength_m / 10.0;
    payload_kg = sc->payload.elements * sc->payload.element_weight_kg;
  } else if (payload == "fdr") {
    u.payload = render::PayloadKind::fdr;
    u.fdr_antennas = sc->payload.antennas;
    u.fdr_antenna_spacing_m = wavelength_m / 2.0;
    payload_kg = sc->payload.antennas * sc->payload.antenna_weight_kg;
  } else {
    throw H5Error(L::root_attr::payload.where() + ": expected ris or fdr, got '" + payload + "'");
  }
  const double mass_kg = sc->uav.mass_kg + payload_kg;
  u.hover_thrust_n = mass_kg * sc->environment.gravity_mps2 / 4.0;

  // Plan: waypoints and the model's energy.
  slots_ = static_cast<int>(attr_int(rd, L::plan_attr::slots));
  {
    const std::vector<double> q = rd.read_double(L::plan::position_m.path());
    require_finite(L::plan::position_m, q.data(), q.size());
    if (slots_ < 1 || q.size() != 3 * static_cast<std::size_t>(slots_)) {
      throw H5Error(L::plan::position_m.where() + ": expected (" + std::to_string(slots_) +
                    ", 3) values for " + L::plan_attr::slots.where() + " = " +
                    std::to_string(slots_) + ", got " + std::to_string(q.size()));
    }
    for (std::size_t i = 0; i + 2 < q.size(); i += 3) {
      const render::Vec3 p{q[i], q[i + 1], q[i + 2]};
      if (!b.planned_path_m.empty()) {
        const render::Vec3& l = b.planned_path_m.back();
        if (std::hypot(p.x - l.x, p.y - l.y, p.z - l.z) < 1e-6) continue;
      }
      b.planned_path_m.push_back(p);
    }
  }
  slot_power_w_ = column(rd, L::plan::slot_power_w, static_cast<std::size_t>(slots_));
  slot_s_ = attr_double(rd, L::plan_attr::slot_s);
  battery_j_ = attr_double(rd, L::sim_attr::battery_j);
  // Both divide what the overlay shows (the slot of a time, the battery's share left).
  for (const auto& [entry, value] : {std::pair{&L::plan_attr::slot_s, slot_s_},
                                     std::pair{&L::sim_attr::battery_j, battery_j_}}) {
    if (!(std::isfinite(value) && value > 0.0)) {
      throw H5Error(entry->where() + ": expected a finite value > 0, got " + std::to_string(value));
    }
  }

  // SNR colour scale: the logged range in 5 dB steps, threshold included, at least 10 dB.
  double lo = b.snr_threshold_db, hi = b.snr_threshold_db;
  for (double s : snr_db_) {
    if (std::isfinite(s)) {
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
  }
  lo = std::floor((lo - 2.0) / 5.0) * 5.0;
  hi = std::ceil((hi + 2.0) / 5.0) * 5.0;
  if (hi - lo < 10.0) hi = lo + 10.0;
  b.snr_scale_min_db = lo;
  b.snr_scale_max_db = hi;

  std::string title = payload == "ris"   ? "RIS, " + std::to_string(u.ris_elements) + " elements"
                      : payload == "fdr" ? "FDR, " + std::to_string(u.fdr_antennas) + " antennas"
                                         : "UAV";
  title += " \u00b7 " + attr_string(rd, L::plan_attr::algorithm);
  title += rigid_body() ? " \u00b7 rigid body" : " \u00b7 kinematic";
  b.overlay.title = title;
  b.overlay.slots = slots_;
  b.overlay.duration_s = time_s_.back();

  // Rotor spin integral (seconds at hover thrust), per motor.
  spin_s_.assign(4 * t, 0.0);
  for (std::size_t i = 1; i < t; ++i) {
    const double dt = time_s_[i] - time_s_[i - 1];
    for (std::size_t m = 0; m < 4; ++m) {
      const double ratio = thrust_n_.empty() || u.hover_thrust_n <= 0
                               ? 1.0
                               : std::max(0.0, thrust_n_[i - 1][m] / u.hover_thrust_n);
      spin_s_[4 * i + m] = spin_s_[4 * (i - 1) + m] + ratio * dt;
    }
  }

  // Delivered bits per GN: integrate the logged rate, then scale to the logged totals (the
  // run integrated every step; the log is decimated).
  served_.assign(k, {});
  std::vector<double> integrated(k, 0.0);
  for (std::size_t i = 0; i < t; ++i) {
    const int g = served_gn_[i];
    if (g < 0 || static_cast<std::size_t>(g) >= k) continue;
    const double dt = i + 1 < t ? time_s_[i + 1] - time_s_[i] : 0.0;
    Served& s = served_[static_cast<std::size_t>(g)];
    s.sample.push_back(i);
    s.bits_before.push_back(integrated[static_cast<std::size_t>(g)]);
    integrated[static_cast<std::size_t>(g)] += std::max(0.0, rate_bps_[i]) * dt;
  }
  bits_scale_.assign(k, 1.0);
  for (std::size_t i = 0; i < k; ++i) {
    if (integrated[i] > 0 && gn_bits[i] > 0) bits_scale_[i] = gn_bits[i] / integrated[i];
  }

  // Flown path decimated to about a pixel at the top view's scale.
  const double spacing_m = std::max(0.25, b.area_side_m / 1500.0);
  for (std::size_t i = 0; i < t; ++i) {
    const render::Vec3 p = vec(position_m_[i]);
    if (!path_m_.empty()) {
      const render::Vec3& l = path_m_.back();
      if (std::hypot(p.x - l.x, p.y - l.y, p.z - l.z) < spacing_m) continue;
    }
    path_m_.push_back(p);
    path_t_s_.push_back(time_s_[i]);
  }
}

std::size_t Replay::sample_before(double t_s) const {
  const auto it = std::upper_bound(time_s_.begin(), time_s_.end(), t_s);
  if (it == time_s_.begin()) return 0;
  return static_cast<std::size_t>(it - time_s_.begin()) - 1;
}

double Replay::heading_at(double t_s) const {
  // Travel over +-3 s, plus a 1 m bias towards the GNs and BS: a hovering UAV faces its
  // network, a flying one its direction, with no jump in between.
  auto pos = [&](double t) {
    const std::size_t i = sample_before(t);
    const std::size_t j = std::min(i + 1, time_s_.size() - 1);
    const double span = time_s_[j] - time_s_[i];
    const double f = span > 0 ? std::clamp((t - time_s_[i]) / span, 0.0, 1.0) : 0.0;
    return std::array<double, 2>{position_m_[i][0] + f * (position_m_[j][0] - position_m_[i][0]),
                                 position_m_[i][1] + f * (position_m_[j][1] - position_m_[i][1])};
  };
  const auto a = pos(t_s - 3.0), b = pos(t_s + 3.0), here = pos(t_s);
  double cx = base_.bs_position_m.x, cy = base_.bs_position_m.y;
  for (const auto& g : base_.gns) {
    cx += g.position_m.x;
    cy += g.position_m.y;
  }
  cx /= static_cast<double>(base_.gns.size() + 1);
  cy /= static_cast<double>(base_.gns.size() + 1);
  double bx = cx - here[0], by = cy - here[1];
  const double bn = std::hypot(bx, by);
  if (bn < 0.02 * base_.area_side_m) {
    bx = -base_.bs_position_m.x;  // centred on the network: look from the BS outwards
    by = -base_.bs_position_m.y;
    if (std::hypot(bx, by) < 1e-6) bx = 1.0, by = 0.0;
  }
  const double bnn = std::hypot(bx, by);
  const double dx = b[0] - a[0] + bx / bnn, dy = b[1] - a[1] + by / bnn;
  return std::atan2(dy, dx);
}

render::Scene Replay::scene_at(double t_s, const SceneOptions& options) const {
  render::Scene s = base_;
  const double t = std::clamp(t_s, start_s(), end_s());
  const std::size_t i = sample_before(t);
  const std::size_t j = std::min(i + 1, time_s_.size() - 1);
  const double span = time_s_[j] - time_s_[i];
  const double f = span > 0 ? std::clamp((t - time_s_[i]) / span, 0.0, 1.0) : 0.0;
  auto lerp = [f](double a, double b) { return a + f * (b - a); };

  render::Uav& u = s.uav;
  u.position_m = {lerp(position_m_[i][0], position_m_[j][0]),
                  lerp(position_m_[i][1], position_m_[j][1]),
                  lerp(position_m_[i][2], position_m_[j][2])};
  u.heading_rad = heading_at(t);
  if (!attitude_wxyz_.empty()) {
    // Normalised lerp of the shorter arc: samples are close, so this is slerp to 1e-4.
    const auto& qa = attitude_wxyz_[i];
    auto qb = attitude_wxyz_[j];
    const double dot = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3];
    if (dot < 0)
      for (double& c : qb) c = -c;
    double n = 0.0;
    for (std::size_t c = 0; c < 4; ++c) {
      u.attitude_wxyz[c] = lerp(qa[c], qb[c]);
      n += u.attitude_wxyz[c] * u.attitude_wxyz[c];
    }
    n = std::sqrt(n);
    if (n > 1e-12) {
      for (double& c : u.attitude_wxyz) c /= n;
    } else {
      u.attitude_wxyz = {1.0, 0.0, 0.0, 0.0};
    }
  }
  for (std::size_t m = 0; m < 4; ++m) {
    u.thrust_n[m] = thrust_n_.empty() ? u.hover_thrust_n : lerp(thrust_n_[i][m], thrust_n_[j][m]);
    const double spin = lerp(spin_s_[4 * i + m], spin_s_[4 * j + m]);
    const double dir = m % 2 == 0 ? 1.0 : -1.0;  // neighbours counter-rotate
    u.rotor_angle_rad[m] =
        std::fmod(dir * 2 * kPi * options.rotor_rev_per_s * spin + m * 0.7, 2 * kPi);
  }

  // Radio: the served GN switches at samples; no interpolation across a switch.
  const int g = served_gn_[i];
  const bool serving = g >= 0 && static_cast<std::size_t>(g) < s.gns.size();
  const double snr =
      serving ? (served_gn_[j] == g && std::isfinite(snr_db_[j]) ? lerp(snr_db_[i], snr_db_[j])
                                                                 : snr_db_[i])
              : std::nan("");
  const bool outage = serving && !(snr >= s.snr_threshold_db);
  double total = 0.0, worst = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < s.gns.size(); ++k) {
    render::GroundNode& gn = s.gns[k];
    const Served& sv = served_[k];
    double bits = 0.0;
    const auto it = std::upper_bound(sv.sample.begin(), sv.sample.end(), i);
    if (it != sv.sample.begin()) {
      const auto idx = static_cast<std::size_t>(it - sv.sample.begin()) - 1;
      const std::size_t si = sv.sample[idx];
      const double dt = si + 1 < time_s_.size() ? time_s_[si + 1] - time_s_[si] : 0.0;
      bits =
          sv.bits_before[idx] + std::max(0.0, rate_bps_[si]) * std::clamp(t - time_s_[si], 0.0, dt);
    }
    gn.delivered_bits = bits * bits_scale_[k];
    gn.state = static_cast<int>(k) == g
                   ? (outage ? render::GnState::outage : render::GnState::served)
                   : render::GnState::waiting;
    total += gn.delivered_bits;
    worst = std::min(worst, gn.delivered_bits);
  }
  s.link.active = serving;
  s.link.gn = serving ? g : -1;
  s.link.snr_db = serving ? snr : 0.0;

  // Flown path so far, ending exactly at the UAV.
  const auto end = std::upper_bound(path_t_s_.begin(), path_t_s_.end(), t);
  s.flown_path_m.assign(path_m_.begin(), path_m_.begin() + (end - path_t_s_.begin()));
  s.flown_path_m.push_back(u.position_m);

  render::Overlay& o = s.overlay;
  o.time_s = t;
  o.slot = std::clamp(static_cast<int>(std::floor(t / slot_s_)), 0, std::max(slots_ - 1, 0));
  o.served_gn = s.link.gn;
  o.snr_db = serving ? snr : std::nan("");
  o.rate_bps = serving ? rate_bps_[i] : 0.0;
  o.delivered_bits = total;
  o.min_delivered_bits = s.gns.empty() ? 0.0 : worst;
  o.energy_flown_j = lerp(energy_j_[i], energy_j_[j]);
  o.battery_fraction =
      battery_j_ > 0 ? std::clamp(1.0 - o.energy_flown_j / battery_j_, 0.0, 1.0) : 1.0;
  // The plan's model energy: whole slots before t, plus the running slot's share.
  double model = 0.0;
  for (std::size_t n = 0; n < slot_power_w_.size(); ++n) {
    const double t0 = static_cast<double>(n) * slot_s_;
    if (t0 >= t) break;
    model += slot_power_w_[n] * std::min(slot_s_, t - t0);
  }
  o.energy_model_j = model;
  return s;
}

}  // namespace skyrelay::cosim
