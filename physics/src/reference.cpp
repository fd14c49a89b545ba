#include "skyrelay/physics/reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skyrelay::physics {

namespace {

constexpr int kLocalRounds = 200;          // local-stretch rounds before the uniform fallback
constexpr double kMaxLocalStretch = 1.25;  // per round: small steps keep the neighbours stable

// Clamped cubic spline (end velocities v_start, 0 by default, and 0) on knot times t: second
// derivatives M_k from
//   2 h0 M0 + h0 M1 = 6 (d0 - v_start),
//   h_{k-1} M_{k-1} + 2 (h_{k-1} + h_k) M_k + h_k M_{k+1} = 6 (d_k - d_{k-1}),
//   h_{S-1} M_{S-1} + 2 h_{S-1} M_S = -6 d_{S-1},
// d_k the secant velocity of segment k. Tridiagonal, diagonally dominant: Thomas algorithm.
// Templated on the value type: Vector3d for positions, double for the unit responses.
template <class T>
std::vector<T> clamped_second_derivatives(const std::vector<double>& t, const std::vector<T>& y,
                                          const T* v_start = nullptr) {
  const std::size_t n = t.size();
  std::vector<double> h(n - 1), diag(n), upper(n, 0.0), lower(n, 0.0);
  std::vector<T> d(n - 1), rhs(n);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    h[k] = t[k + 1] - t[k];
    d[k] = (y[k + 1] - y[k]) / h[k];
  }
  diag[0] = 2.0 * h[0];
  upper[0] = h[0];
  rhs[0] = v_start ? T(6.0 * (d[0] - *v_start)) : T(6.0 * d[0]);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    lower[k] = h[k - 1];
    diag[k] = 2.0 * (h[k - 1] + h[k]);
    upper[k] = h[k];
    rhs[k] = 6.0 * (d[k] - d[k - 1]);
  }
  lower[n - 1] = h[n - 2];
  diag[n - 1] = 2.0 * h[n - 2];
  rhs[n - 1] = -6.0 * d[n - 2];
  for (std::size_t k = 1; k < n; ++k) {
    const double w = lower[k] / diag[k - 1];
    diag[k] -= w * upper[k - 1];
    rhs[k] = rhs[k] - w * rhs[k - 1];
  }
  std::vector<T> m(n);
  m[n - 1] = rhs[n - 1] / diag[n - 1];
  for (std::size_t k = n - 1; k-- > 0;) m[k] = (rhs[k] - upper[k] * m[k + 1]) / diag[k];
  return m;
}

// First guess of the waypoint segment durations, before the spline is checked (a heuristic: the
// guarantee comes from the check). Knot speeds w_k are capped by the plan's own speeds, the mean
// of |d_{k-1}| and |d_k| where the path turns by less than 90 degrees and |(d_{k-1} + d_k) / 2|
// where it doubles back (the vehicle must nearly stop there), with rest at both ends; they are
// limited forward and backward by w_{k+1}^2 <= w_k^2 + 2 a L_k at half the acceleration limit (a
// smooth ramp peaks above its mean). A segment then gets L_k / mean(w_k, w_{k+1}), never less
// than slot_s, and when neither end moves faster than the mean speed of a rest-to-rest move
// (sqrt(a L / 6)) at most that move's time sqrt(6 L / a). Without this the spline is asked to
// leave rest at cruise speed, and the local stretching that then fixes the acceleration leaves a
// speed overshoot and dip behind. The constructor paces the first and last segment (leaving and
// reaching rest) this way, and an inner segment only where the plan as timed exceeds the limit.
std::vector<double> initial_durations(const std::vector<Eigen::Vector3d>& q, double slot_s,
                                      double max_accel_mps2, double start_speed_mps = 0.0) {
  const std::size_t segments = q.size() - 1;
  const double a = 0.5 * max_accel_mps2;
  std::vector<double> length(segments);
  std::vector<Eigen::Vector3d> d(segments);
  for (std::size_t k = 0; k < segments; ++k) {
    d[k] = (q[k + 1] - q[k]) / slot_s;
    length[k] = (q[k + 1] - q[k]).norm();
  }
  std::vector<double> w(q.size(), 0.0);  // knot speeds; 0 at both ends (or the start's speed)
  w[0] = start_speed_mps;
  for (std::size_t k = 1; k < segments; ++k) {
    w[k] = d[k - 1].dot(d[k]) > 0.0 ? 0.5 * (d[k - 1].norm() + d[k].norm())
                                    : (0.5 * (d[k - 1] + d[k])).norm();
  }
  for (std::size_t k = 0; k < segments; ++k) {
    w[k + 1] = std::min(w[k + 1], std::sqrt(w[k] * w[k] + 2.0 * a * length[k]));
  }
  for (std::size_t k = segments; k-- > 0;) {
    w[k] = std::min(w[k], std::sqrt(w[k + 1] * w[k + 1] + 2.0 * a * length[k]));
  }
  std::vector<double> h(segments, slot_s);
  for (std::size_t k = 0; k < segments; ++k) {
    if (length[k] == 0.0) continue;
    const double mean = 0.5 * (w[k] + w[k + 1]);
    const double rest_to_rest = std::sqrt(6.0 * length[k] / a);
    double hk = mean > 0.0 ? length[k] / mean : rest_to_rest;
    if (std::max(w[k], w[k + 1]) < std::sqrt(a * length[k] / 6.0)) hk = std::min(hk, rest_to_rest);
    // Keep the plan's slot when it is flyable as timed (no stretch by rounding alone).
    if (hk > slot_s * (1.0 + 1e-9)) h[k] = hk;
  }
  return h;
}

}  // namespace

Reference::Reference(std::vector<Eigen::Vector3d> waypoints_world_m, double slot_s,
                     double max_accel_mps2)
    : Reference(std::move(waypoints_world_m), slot_s, max_accel_mps2, true) {}

Reference Reference::open(std::vector<Eigen::Vector3d> waypoints_world_m, double slot_s,
                          double max_accel_mps2) {
  return Reference(std::move(waypoints_world_m), slot_s, max_accel_mps2, false);
}

Reference Reference::from_state(const ReferenceSample& start,
                                std::vector<Eigen::Vector3d> waypoints_world_m, double slot_s,
                                double max_accel_mps2) {
  if (!start.p_world_m.allFinite() || !start.v_world_mps.allFinite() ||
      !start.a_world_mps2.allFinite()) {
    throw std::invalid_argument("Reference: non-finite start state");
  }
  waypoints_world_m.insert(waypoints_world_m.begin(), start.p_world_m);
  return Reference(std::move(waypoints_world_m), slot_s, max_accel_mps2, false, &start);
}

Reference::Reference(std::vector<Eigen::Vector3d> waypoints_world_m, double slot_s,
                     double max_accel_mps2, bool closed, const ReferenceSample* start)
    : slot_s_(slot_s), waypoint_p_(std::move(waypoints_world_m)) {
  if (start) {
    start_v_ = start->v_world_mps;
    start_a_ = start->a_world_mps2;
  }
  if (waypoint_p_.empty()) throw std::invalid_argument("Reference: no waypoints");
  if (!(slot_s > 0.0)) throw std::invalid_argument("Reference: slot_s must be > 0");
  if (!(max_accel_mps2 > 0.0)) throw std::invalid_argument("Reference: max_accel_mps2 must be > 0");
  if (closed && waypoint_p_.size() > 1 && waypoint_p_.back() != waypoint_p_.front()) {
    waypoint_p_.push_back(waypoint_p_.front());
  }
  if (waypoint_p_.size() == 1) waypoint_p_.push_back(waypoint_p_.front());  // one slot of hover

  // Spline segments: every waypoint segment, with the first and last split in two halves (in
  // time) by the free knots; a single waypoint segment is split in three.
  const std::vector<double> paced =
      initial_durations(waypoint_p_, slot_s, max_accel_mps2, start_v_.norm());
  const std::size_t w = paced.size();  // waypoint segments
  auto set_segments = [&](const std::vector<double>& h) {
    if (w == 1) {
      segment_s_.assign(3, h[0] / 3.0);
    } else {
      segment_s_.assign(h.begin(), h.end());
      segment_s_.insert(segment_s_.begin(), 0.5 * h.front());
      segment_s_[1] = 0.5 * h.front();
      segment_s_.push_back(0.5 * h.back());
      segment_s_[w] = 0.5 * h.back();
    }
  };
  // Inside the flight a waypoint segment keeps the plan's slot unless the spline as timed
  // exceeds twice the limit at one of its knots; only there is it paced by the heuristic
  // (initial_durations), and a smaller excess is left to the local stretching below (a stretch
  // by s lowers accelerations by about s^2, so under 1.41 here, too little to leave a speed
  // overshoot behind). Pacing every segment timed a short move between two hovering slots as
  // half a rest-to-rest move at each end, up to twice its slot, and so stretched plans that were
  // flyable as timed. The first and last segments, which leave and reach rest, are paced.
  std::vector<double> h(w, slot_s);
  h.front() = paced.front();
  h.back() = paced.back();
  std::vector<double> per_knot;
  set_segments(h);
  build();
  double peak = peak_knot_accel(per_knot);
  for (std::size_t round = 0; round < w && peak > 2.0 * max_accel_mps2; ++round) {
    bool changed = false;
    for (std::size_t i = 1; i + 1 < w; ++i) {
      // Waypoint segment i is spline segment i + 1 (the first is split in two), knots i + 1, i + 2.
      if (h[i] < paced[i] && std::max(per_knot[i + 1], per_knot[i + 2]) > 2.0 * max_accel_mps2) {
        h[i] = paced[i];
        changed = true;
      }
    }
    if (!changed) break;
    set_segments(h);
    build();
    peak = peak_knot_accel(per_knot);
  }
  for (int round = 0; round < kLocalRounds && peak > max_accel_mps2; ++round) {
    if (start) per_knot[0] = 0.0;  // given: stretching cannot change it
    // Stretch each segment by the larger excess of its two end knots.
    for (std::size_t i = 0; i < segment_s_.size(); ++i) {
      const double excess = std::max(per_knot[i], per_knot[i + 1]) / max_accel_mps2;
      if (excess > 1.0) segment_s_[i] *= std::min(std::sqrt(excess), kMaxLocalStretch);
    }
    build();
    peak = peak_knot_accel(per_knot);
  }
  // Uniform fallback: t -> s t scales accelerations by 1/s^2 (from rest; from a moving start
  // the given start velocity and acceleration do not scale, so it is repeated a few times).
  for (int round = 0; round < (start ? 8 : 1) && peak > max_accel_mps2; ++round) {
    if (start && std::max(start_a_.norm(), 0.0) >= peak) break;
    const double s = std::sqrt(peak / max_accel_mps2) * (1.0 + 1e-12);
    for (auto& seg : segment_s_) seg *= s;
    build();
    peak = peak_knot_accel(per_knot);
  }
  peak_accel_mps2_ = peak;
}

Reference Reference::hover(const Eigen::Vector3d& p_world_m, double duration_s) {
  const auto slots = static_cast<std::size_t>(std::max(1.0, std::ceil(duration_s)));
  return Reference(std::vector<Eigen::Vector3d>(slots + 1, p_world_m), 1.0, 1.0);
}

double Reference::planned_duration_s() const {
  return static_cast<double>(waypoint_p_.size() - 1) * slot_s_;
}

void Reference::build() {
  const std::size_t n = segment_s_.size() + 1;  // knots
  const std::size_t ia = 1, ib = n - 2;         // the free knots
  knot_t_.assign(n, 0.0);
  for (std::size_t k = 0; k + 1 < n; ++k) knot_t_[k + 1] = knot_t_[k] + segment_s_[k];

  // Waypoint knots; free knots start on the straight line between their neighbours, so that a
  // hover plan needs no correction at all (and stays exact).
  knot_p_.assign(n, Eigen::Vector3d::Zero());
  waypoint_t_.assign(waypoint_p_.size(), 0.0);
  std::size_t k = 0;
  for (std::size_t i = 0; i < waypoint_p_.size(); ++i) {
    if (k == ia || k == ib) ++k;
    if (k == ia || k == ib) ++k;  // one waypoint segment: both free knots in a row
    knot_p_[k] = waypoint_p_[i];
    waypoint_t_[i] = knot_t_[k];
    ++k;
  }
  auto on_line = [&](std::size_t j, std::size_t lo, std::size_t hi) {
    const double f = (knot_t_[j] - knot_t_[lo]) / (knot_t_[hi] - knot_t_[lo]);
    return Eigen::Vector3d(knot_p_[lo] + f * (knot_p_[hi] - knot_p_[lo]));
  };
  if (ib == ia + 1) {
    knot_p_[ia] = on_line(ia, 0, n - 1);
    knot_p_[ib] = on_line(ib, 0, n - 1);
  } else {
    knot_p_[ia] = on_line(ia, 0, 2);
    knot_p_[ib] = on_line(ib, n - 3, n - 1);
  }

  // Zero end accelerations: M = M0 + da Sa + db Sb, with Sa, Sb the responses to a unit move
  // of each free knot, and [Sa_0 Sb_0; Sa_end Sb_end] [da; db] = -[M0_0; M0_end] per axis.
  const std::vector<Eigen::Vector3d> m0 = clamped_second_derivatives(knot_t_, knot_p_, &start_v_);
  std::vector<double> unit(n, 0.0);
  unit[ia] = 1.0;
  const std::vector<double> sa = clamped_second_derivatives(knot_t_, unit);
  unit[ia] = 0.0;
  unit[ib] = 1.0;
  const std::vector<double> sb = clamped_second_derivatives(knot_t_, unit);
  const double det = sa[0] * sb[n - 1] - sb[0] * sa[n - 1];
  // Target start acceleration start_a_ (zero from rest): residue r0 = start_a_ - M0_0.
  const Eigen::Vector3d r0 = start_a_ - m0[0];
  const Eigen::Vector3d da = (r0 * sb[n - 1] + m0[n - 1] * sb[0]) / det;
  const Eigen::Vector3d db = (-sa[0] * m0[n - 1] - sa[n - 1] * r0) / det;
  knot_p_[ia] += da;
  knot_p_[ib] += db;
  knot_a_ = clamped_second_derivatives(knot_t_, knot_p_, &start_v_);
  knot_a_.front() = start_a_;  // by construction; remove the rounding residue
  knot_a_.back().setZero();
}

double Reference::peak_knot_accel(std::vector<double>& per_knot) const {
  per_knot.resize(knot_a_.size());
  double peak = 0.0;
  for (std::size_t k = 0; k < knot_a_.size(); ++k) {
    per_knot[k] = knot_a_[k].norm();
    peak = std::max(peak, per_knot[k]);
  }
  return peak;
}

ReferenceSample Reference::sample(double t_s) const {
  ReferenceSample out;
  if (!(t_s > 0.0) || t_s >= knot_t_.back()) {
    // At rest at q[0] before the start (in the start state, from_state), at the last waypoint
    // after the end (q[0] again for a loop).
    out.p_world_m = t_s > 0.0 ? waypoint_p_.back() : waypoint_p_.front();
    if (!(t_s > 0.0)) {
      out.v_world_mps = start_v_;
      out.a_world_mps2 = start_a_;
    }
    return out;
  }
  const auto it = std::upper_bound(knot_t_.begin(), knot_t_.end(), t_s);
  const auto k = static_cast<std::size_t>(it - knot_t_.begin()) - 1;
  const double h = knot_t_[k + 1] - knot_t_[k];
  const double s = t_s - knot_t_[k];
  const Eigen::Vector3d& m0 = knot_a_[k];
  const Eigen::Vector3d& m1 = knot_a_[k + 1];
  // Power form p = y_k + b s + c s^2 + e s^3: with equal knots and M = 0 every term but y_k is
  // exactly zero, which is what makes a hover plan exact.
  const Eigen::Vector3d b = (knot_p_[k + 1] - knot_p_[k]) / h - h * (2.0 * m0 + m1) / 6.0;
  const Eigen::Vector3d c = 0.5 * m0;
  const Eigen::Vector3d e = (m1 - m0) / (6.0 * h);
  out.p_world_m = knot_p_[k] + s * (b + s * (c + s * e));
  out.v_world_mps = b + s * (2.0 * c + 3.0 * s * e);
  out.a_world_mps2 = 2.0 * c + 6.0 * s * e;
  return out;
}

}  // namespace skyrelay::physics
