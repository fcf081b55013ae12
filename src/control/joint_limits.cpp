// The joint-limit box: kinematic interval of the robot's checks ∩ viability (docs/joint_limits.md).
#include "baton/control/joint_limits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "baton/error.hpp"

namespace baton::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// a_max and j_max of the kinematic interval: the robot's differences of our doubles carry
// round-off of ~1e-13 rad/s² and ~1e-10 rad/s³, far below this relative shrink.
constexpr double kShrink = 1.0 - 1e-9;
// a_max and j_max of the braking certificate: slightly below the kinematic interval's, so that the
// certificate's next command lies strictly inside the next interval despite round-off.
constexpr double kCertificate = 1.0 - 1e-6;
// Relative round-off allowed for one position update q + v·dt (any rounding, FMA or not).
constexpr double kRound = 8.0 * std::numeric_limits<double>::epsilon();
// Root finding for the position bound: stop when the admissible end is within kRootExcess of the
// boundary [rad] or the bracket is below kRootWidth [rad/s]; at most kMaxSecantSteps secant steps,
// then at most kMaxRootIterations bisections.
constexpr double kRootExcess = 1e-10;
constexpr double kRootWidth = 1e-9;
constexpr int kMaxSecantSteps = 8;
constexpr double kSnapToRest = 1e-6;  // [rad/s]
constexpr int kMaxRootIterations = 30;
// With missed_cycles > 0 the cruise velocity is v_max less this share of it (docs/joint_limits.md
// §5a): any ε > 0 ends the approach to the limit with zero acceleration in finite time.
constexpr double kCruiseGap = 1e-3;
// The largest JointLimitOptions::missed_cycles (the position test costs N + 1 excursions).
constexpr int kMaxMissedCycles = 1000;
// A command counts as outside the box in commit() beyond this (relative) round-off.
constexpr double kClampTolerance = 1e-12;

std::string number(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "+inf" : "-inf";
  std::string s = std::to_string(x);
  return s;
}

[[noreturn]] void fail(Eigen::Index i, const char* field, const std::string& what) {
  throw Error("joint limits: joint " + std::to_string(i) + ": field '" + field + "' " + what);
}

using Joint = detail::JointConstants;

// Velocity gained while the acceleration α > 0 is braked to zero with the certificate's jerk.
inline double rise(const Joint& jt, double alpha) noexcept {
  const double up = std::max(alpha, 0.0);
  return up * up * jt.inv_2jc;
}

// Shadow acceleration of the + side for command x: the lowest derivative at t_k that a
// jerk-limited continuous profile through v_{k−1} and x can have (a_k − j·dt/2), within ±a_c.
inline double shadow(const Joint& jt, double v_prev, double x) noexcept {
  return std::clamp((x - v_prev) * jt.inv_h - jt.half_jh, -jt.a_c, jt.a_c);
}

// The largest x with x + n·(x − v_prev)⁺ + r(x) ≤ v_top, where x + n·(x − v_prev) is the robot's
// velocity after n cycles at constant acceleration (x − v_prev)/h, and r = α⁺²/(2 j_c) is what the
// velocity still gains while the shadow acceleration α = (x − v_prev)/h − j h/2 is braked to zero
// with the certificate's jerk j_c. With y = x − v_prev, D = v_top − v_prev: y ≤ D/(n+1) while
// α ≤ 0, else z = y − j h²/2 solves z²/(2 j_c h²) + (n+1) z = D − (n+1) j h²/2.
double velocity_root(const Joint& jt, double v_prev, int n, double v_top) noexcept {
  const double d = v_top - v_prev;
  if (d <= 0.0) return v_top;  // x ≤ v_prev: no extrapolation gain, no rise
  const double m = n + 1.0;
  const double d_rise = d - m * jt.half_jh * jt.h;
  if (d_rise <= 0.0) return v_prev + d / m;  // the bound is reached with α ≤ 0
  return v_prev + jt.half_jh * jt.h +
         2.0 * d_rise / (m + std::sqrt(m * m + 2.0 * d_rise * jt.inv_c));
}

// The velocity-viability bound of the + side, robust to `n` missed cycles (docs/joint_limits.md §4,
// §5a): x + r(x) ≤ v_c − ε (with n = 0: v_c) and x + n·(x − v_prev)⁺ + r(x) ≤ v_c. The first alone
// is the bound without missed cycles; ε = kCruiseGap·v_max makes the approach to the velocity limit
// end in finite time with zero acceleration (a cruise robust to any number of missed cycles)
// instead of approaching v_c geometrically under the second with a > 0 forever.
double velocity_bound(const Joint& jt, double v_prev, int n) noexcept {
  if (n == 0) return velocity_root(jt, v_prev, 0, jt.v_c);
  return std::min(velocity_root(jt, v_prev, 0, jt.v_c - jt.cruise_gap),
                  velocity_root(jt, v_prev, n, jt.v_cn));
}

// Whether x passes the + side's velocity viability for n missed cycles (the closed form only when
// needed).
inline bool velocity_ok(const Joint& jt, double v_prev, double x, int n) noexcept {
  const double xr = x + rise(jt, shadow(jt, v_prev, x));
  const bool ok =
      n == 0 ? xr <= jt.v_c
             : xr <= jt.v_c - jt.cruise_gap && xr + n * std::max(x - v_prev, 0.0) <= jt.v_cn;
  return ok || x <= velocity_bound(jt, v_prev, n);
}

// Bound on q + x·dt for the + side, whatever the rounding of the robot's integration (a command
// x ≤ 0 never moves up: fl(q + x·dt) ≤ q). Nondecreasing in x.
inline double next_position(double h, double q, double x) noexcept {
  const double p = std::fma(h, x, q) + kRound * (std::abs(q) + h * std::abs(x));
  return x > 0.0 ? p : std::min(p, q);
}

// braking_excursion with the joint's precomputed reciprocals.
inline double excursion(const Joint& jt, double v, double a) noexcept {
  const double j = jt.j_c, a_max = jt.a_c;
  const double v_release = v + a * std::abs(a) * jt.inv_2jc;
  if (v_release <= 0.0) {
    if (v <= 0.0) return 0.0;
    const double disc = std::max(a * a - 2.0 * j * v, 0.0);
    const double t0 = 2.0 * v / (-a + std::sqrt(disc));
    return std::max(0.0, t0 * (v + t0 * (0.5 * a + j * t0 * (1.0 / 6.0))));
  }
  const double ap2 = j * v + 0.5 * a * a;
  double ap = a_max;
  double t2 = 0.0;
  if (ap2 <= a_max * a_max) {
    ap = std::sqrt(ap2);
  } else {
    t2 = (v + a * a * jt.inv_2jc - a_max * a_max * jt.inv_jc) * jt.inv_ac;
  }
  const double t1 = std::max(0.0, (a + ap) * jt.inv_jc);
  const double d1 = t1 * (v + t1 * (0.5 * a - j * t1 * (1.0 / 6.0)));
  const double v1 = v + t1 * (a - 0.5 * j * t1);
  const double d2 = t2 * (v1 - 0.5 * a_max * t2);
  const double d3 = ap * ap * ap * (1.0 / 6.0) * jt.inv_jc * jt.inv_jc;
  return std::max(0.0, d1 + d2 + d3);
}

// How far (> 0: not viable) commanding x leaves the + side's certificate beyond q_hi: the next
// position, the certificate's excursion from the shadow state (x, α) and the round-off term ρ of
// the rising part of the profile — the largest over the states after n = 0 … `missed` cycles of the
// robot's own extrapolation (velocity x + n·(x − v_prev), position q + x·h + h·Σ_{m≤n} (x + m·(x −
// v_prev)), the same α: the acceleration stays). Nondecreasing in x (each term is).
inline double position_excess(const Joint& jt, double q, double v_prev, double q_hi, double x,
                              int missed) noexcept {
  const double alpha = shadow(jt, v_prev, x);
  const double r = rise(jt, alpha);
  const double p0 = next_position(jt.h, q, x) - q_hi;
  const double dv = x - v_prev;
  // Round-off of one extrapolated step that moves up (one that does not move up never raises the
  // position: those are left out, which keeps the bound nondecreasing in x and exact at rest).
  const double round = kRound * (std::abs(q) + jt.span);
  auto excess = [&](double p, double v) {
    return p + excursion(jt, v, alpha) + jt.h * std::min(r, std::max(v + r, 0.0));
  };
  if (x >= 0.0 && dv >= 0.0) {
    // Moving towards q_hi and not decelerating: every term grows with n, the last is the worst.
    const double n = missed;
    const double moved =
        x > 0.0 || dv > 0.0 ? n * (jt.h * (x + 0.5 * (n + 1.0) * dv) + round) : 0.0;
    return excess(p0 + moved, x + n * dv);
  }
  double worst = excess(p0, x), p = p0;
  for (int n = 1; n <= missed; ++n) {
    const double v = x + n * dv;
    if (v > 0.0) p += jt.h * v + round;
    worst = std::max(worst, excess(p, v));
  }
  return worst;
}

// The largest x in [kl, ku] that the + side's position certificate admits, to within kRootWidth
// in x or kRootExcess in excess; `viable` false (and kl returned) if even kl does not. `guess`:
// where the bound is expected (constant-jerk extrapolation of the last commands): secant steps
// from there first, then bisection on the bracket [kl, ku].
double position_bound(const Joint& jt, double q, double v_prev, double q_hi, double kl, double ku,
                      double guess, int missed, bool& viable) noexcept {
  viable = true;
  if (q_hi == kInf) return ku;
  auto f = [&](double x) { return position_excess(jt, q, v_prev, q_hi, x, missed); };
  // Best admissible point (lo, f ≤ 0) and smallest inadmissible one (hi, f > 0) seen so far.
  double lo = kl, hi = ku, flo = 0.0;
  bool have_lo = false, have_hi = false;
  auto take = [&](double x, double fx) {
    if (fx <= 0.0) {
      if (!have_lo || x > lo) lo = x, flo = fx, have_lo = true;
    } else if (!have_hi || x < hi) {
      hi = x, have_hi = true;
    }
  };
  auto done = [&] {
    return have_lo && (flo >= -kRootExcess || (have_hi && hi - lo <= kRootWidth) || lo == ku);
  };
  // Secant steps from the guess (a guess near rest is tried as rest: on a limit, holding still is
  // within kRootExcess of the bound and ends the search at once, without chatter).
  double xa = std::clamp(std::abs(guess) < kSnapToRest ? 0.0 : guess, kl, ku), fa = f(xa);
  take(xa, fa);
  if (done()) return lo;
  double xb = fa <= 0.0 ? std::min(xa + kRootWidth, ku) : std::max(xa - kRootWidth, kl);
  double fb = f(xb);
  take(xb, fb);
  for (int it = 0; it < kMaxSecantSteps && !done() && fb != fa; ++it) {
    // Aim just inside the admissible side, so that landing near the root ends the search.
    const double xn = xb - (fb + 0.5 * kRootExcess) * (xb - xa) / (fb - fa);
    if (!(xn > (have_lo ? lo : kl) && xn < (have_hi ? hi : ku))) break;
    const double fn = f(xn);
    take(xn, fn);
    xa = xb, fa = fb, xb = xn, fb = fn;
  }
  if (done()) return lo;
  // Bracket [kl, ku] where still unknown.
  if (!have_hi) {
    if (f(ku) <= 0.0) return ku;
    hi = ku;
  }
  if (!have_lo) {
    flo = f(kl);
    if (flo > 0.0) {
      viable = false;
      return kl;
    }
    lo = kl;
  }
  // Bisection (rare: the secant steps left the bracket or did not converge).
  for (int it = 0; it < kMaxRootIterations && hi - lo > kRootWidth && flo < -kRootExcess; ++it) {
    const double x = 0.5 * (lo + hi);
    const double fx = f(x);
    if (fx <= 0.0) {
      lo = x;
      flo = fx;
    } else {
      hi = x;
    }
  }
  // Holding still is admissible on the limit itself: keep it in the box exactly.
  if (lo < 0.0 && hi > 0.0 && f(0.0) <= 0.0) return 0.0;
  return lo;
}

}  // namespace

std::string_view to_string(BoxStatus status) noexcept {
  switch (status) {
    case BoxStatus::ok:
      return "ok";
    case BoxStatus::relaxed:
      return "relaxed";
    case BoxStatus::invalid_measurement:
      return "invalid_measurement";
    case BoxStatus::size_mismatch:
      return "size_mismatch";
  }
  return "unknown";
}

std::string_view to_string(CommitStatus status) noexcept {
  switch (status) {
    case CommitStatus::ok:
      return "ok";
    case CommitStatus::clamped:
      return "clamped";
    case CommitStatus::invalid_command:
      return "invalid_command";
    case CommitStatus::size_mismatch:
      return "size_mismatch";
  }
  return "unknown";
}

double braking_excursion(double v, double a, double a_max, double j_max) noexcept {
  const double j = j_max;
  // Velocity once a is released to zero at full jerk.
  const double v_release = v + a * std::abs(a) / (2.0 * j);
  if (v_release <= 0.0) {
    if (v <= 0.0) return 0.0;
    // v > 0 > a: release with +j; the excursion ends where w(t) = v + a t + j t²/2 first is 0.
    const double disc = std::max(a * a - 2.0 * j * v, 0.0);
    const double t0 = 2.0 * v / (-a + std::sqrt(disc));
    return std::max(0.0, t0 * (v + t0 * (0.5 * a + j * t0 / 6.0)));
  }
  // Brake: jerk −j until −a_p, hold −a_max (if a_p saturates), jerk +j to rest.
  const double ap2 = j * v + 0.5 * a * a;
  double ap = a_max;
  double t2 = 0.0;
  if (ap2 <= a_max * a_max) {
    ap = std::sqrt(ap2);
  } else {
    t2 = (v + a * a / (2.0 * j) - a_max * a_max / j) / a_max;
  }
  const double t1 = std::max(0.0, (a + ap) / j);
  const double d1 = t1 * (v + t1 * (0.5 * a - j * t1 / 6.0));
  const double v1 = v + t1 * (a - 0.5 * j * t1);
  const double d2 = t2 * (v1 - 0.5 * a_max * t2);
  const double d3 = ap * ap * ap / (6.0 * j * j);
  return std::max(0.0, d1 + d2 + d3);
}

void JointLimitSet::validate() const {
  const Eigen::Index n = q_min.size();
  if (n == 0) throw Error("joint limits: no joints (field 'q_min' is empty)");
  const std::pair<const char*, const Eigen::VectorXd*> fields[] = {
      {"q_max", &q_max}, {"v_max", &v_max}, {"a_max", &a_max}, {"j_max", &j_max}};
  for (const auto& [name, vec] : fields) {
    if (vec->size() != n) {
      throw Error(std::string("joint limits: field '") + name + "' has " +
                  std::to_string(vec->size()) + " entries, 'q_min' has " + std::to_string(n));
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::isnan(q_min[i])) fail(i, "q_min", "is NaN");
    if (std::isnan(q_max[i])) fail(i, "q_max", "is NaN");
    if (q_min[i] == kInf) fail(i, "q_min", "is +inf");
    if (q_max[i] == -kInf) fail(i, "q_max", "is -inf");
    if (q_min[i] > q_max[i]) {
      fail(i, "q_min", "= " + number(q_min[i]) + " is above q_max = " + number(q_max[i]));
    }
    const std::pair<const char*, double> rates[] = {
        {"v_max", v_max[i]}, {"a_max", a_max[i]}, {"j_max", j_max[i]}};
    for (const auto& [name, value] : rates) {
      if (!(std::isfinite(value) && value > 0.0)) {
        fail(i, name, "must be finite and > 0 (got " + number(value) + ")");
      }
    }
  }
}

JointLimitShaper::JointLimitShaper(JointLimitSet limits, double dt, JointLimitOptions options)
    : limits_(std::move(limits)), options_(options), h_(dt), n_(limits_.size()) {
  limits_.validate();
  if (!(std::isfinite(dt) && dt > 0.0)) {
    throw Error("joint limits: dt must be finite and > 0 (got " + number(dt) + ")");
  }
  const double m = options_.position_margin;
  if (!(std::isfinite(m) && m >= 0.0)) {
    throw Error("joint limits: position_margin must be finite and >= 0 (got " + number(m) + ")");
  }
  if (options_.missed_cycles < 0 || options_.missed_cycles > kMaxMissedCycles) {
    throw Error("joint limits: missed_cycles must be in [0, " + std::to_string(kMaxMissedCycles) +
                "] (got " + std::to_string(options_.missed_cycles) + ")");
  }
  joints_.resize(static_cast<std::size_t>(n_));
  for (Eigen::Index i = 0; i < n_; ++i) {
    const double lo = limits_.q_min[i], hi = limits_.q_max[i];
    if (std::isfinite(lo) && std::isfinite(hi) && 2.0 * m > hi - lo) {
      fail(i, "q_min",
           "to q_max range " + number(hi - lo) + " is below twice position_margin " + number(m));
    }
    detail::JointConstants& jt = joints_[static_cast<std::size_t>(i)];
    jt.q_lo = lo + m;
    jt.q_hi = hi - m;
    jt.v = limits_.v_max[i];
    jt.a = limits_.a_max[i] * kShrink;
    jt.j = limits_.j_max[i] * kShrink;
    jt.a_c = limits_.a_max[i] * kCertificate;
    jt.j_c = limits_.j_max[i] * kCertificate;
    jt.v_c = jt.v * (1.0 - kRound);
    jt.reach =
        braking_excursion(jt.v, jt.a_c, jt.a_c, jt.j_c) + dt * jt.a_c * jt.a_c / (2.0 * jt.j_c);
    // After N extrapolated cycles from any command in the kinematic interval: |x| ≤ v_max,
    // |x − v_prev| ≤ a·dt, so the velocity is at most v_max + N·a·dt and the position moved at most
    // dt·N·(v_max + (N + 1)/2·a·dt).
    const int n_missed = options_.missed_cycles;
    jt.missed = n_missed;
    jt.span = dt * n_missed * (jt.v + 0.5 * (n_missed + 1) * jt.a * dt);
    jt.reach_missed = braking_excursion(jt.v + n_missed * jt.a * dt, jt.a_c, jt.a_c, jt.j_c) +
                      dt * jt.a_c * jt.a_c / (2.0 * jt.j_c) + jt.span * (1.0 + n_missed * kRound);
    jt.inv_c = 1.0 / (jt.j_c * dt * dt);
    // The robot's N extrapolated velocities carry N more roundings.
    jt.v_cn = jt.v * (1.0 - kRound * (1.0 + n_missed));
    jt.cruise_gap = n_missed > 0 ? kCruiseGap * jt.v : 0.0;
    jt.h = dt;
    jt.inv_h = 1.0 / dt;
    jt.half_jh = 0.5 * jt.j * dt;
    jt.inv_jc = 1.0 / jt.j_c;
    jt.inv_2jc = 0.5 / jt.j_c;
    jt.inv_ac = 1.0 / jt.a_c;
  }
  v_prev_ = Eigen::VectorXd::Zero(n_);
  a_prev_ = Eigen::VectorXd::Zero(n_);
  j_prev_ = Eigen::VectorXd::Zero(n_);
  lower_ = Eigen::VectorXd::Zero(n_);
  upper_ = Eigen::VectorXd::Zero(n_);
  flags_.assign(static_cast<std::size_t>(n_), JointBoxFlags{});
  pending_state_flags_.assign(static_cast<std::size_t>(n_), 0);
}

void JointLimitShaper::reset() noexcept {
  v_prev_.setZero();
  a_prev_.setZero();
  j_prev_.setZero();
  std::fill(pending_state_flags_.begin(), pending_state_flags_.end(), std::uint8_t{0});
  box_pending_ = false;
}

void JointLimitShaper::reset(const Eigen::Ref<const Eigen::VectorXd>& v_prev,
                             const Eigen::Ref<const Eigen::VectorXd>& a_prev) noexcept {
  reset();
  if (v_prev.size() != n_ || a_prev.size() != n_) return;
  for (Eigen::Index i = 0; i < n_; ++i) {
    const bool ok = std::isfinite(v_prev[i]) && std::isfinite(a_prev[i]);
    v_prev_[i] = ok ? v_prev[i] : 0.0;
    a_prev_[i] = ok ? a_prev[i] : 0.0;
    pending_state_flags_[static_cast<std::size_t>(i)] = ok ? 0 : limit::state;
  }
}

namespace {

// The interval of commands that pass the robot's velocity, acceleration and jerk checks; relaxes
// jerk, then acceleration, if the previous state leaves none.
struct Kinematic {
  double lo, hi;
  std::uint8_t lo_src, hi_src, relaxed;
};

inline Kinematic kinematic_interval(double v_max, double a_max, double j_max, double h, double vp,
                                    double ap) noexcept {
  Kinematic k{-v_max, v_max, limit::velocity, limit::velocity, 0};
  const double acc_lo = vp - a_max * h, acc_hi = vp + a_max * h;
  const double jerk_lo = vp + (ap - j_max * h) * h, jerk_hi = vp + (ap + j_max * h) * h;
  // (Selects rather than branches: which bound is active changes from cycle to cycle.)
  k.lo_src = acc_lo > k.lo ? limit::acceleration : k.lo_src;
  k.hi_src = acc_hi < k.hi ? limit::acceleration : k.hi_src;
  k.lo = std::max(k.lo, acc_lo);
  k.hi = std::min(k.hi, acc_hi);
  if (k.lo > k.hi) {
    // The previous velocity is more than a_max·h outside ±v_max: the nearest velocity limit.
    k.lo = k.hi = vp > 0.0 ? v_max : -v_max;
    k.lo_src = k.hi_src = limit::velocity;
    k.relaxed = limit::acceleration | limit::jerk;
    return k;
  }
  const Kinematic without_jerk = k;
  k.lo_src = jerk_lo > k.lo ? limit::jerk : k.lo_src;
  k.hi_src = jerk_hi < k.hi ? limit::jerk : k.hi_src;
  k.lo = std::max(k.lo, jerk_lo);
  k.hi = std::min(k.hi, jerk_hi);
  if (k.lo > k.hi) {
    k = without_jerk;
    k.relaxed = limit::jerk;
  }
  return k;
}

// The viability bounds of both sides for `missed` cycles of extrapolation.
struct Viability {
  double u_vel, l_vel, u_pos, l_pos;
  bool up_ok, low_ok;
};

inline Viability viability(const Joint& jt, double q, double vp, double k_lo, double k_hi,
                           double guess, int missed, bool k_relaxed) noexcept {
  Viability b{k_hi, k_lo, k_hi, k_lo, true, true};
  // The closed form only when the kinematic interval's end does not pass.
  if (!velocity_ok(jt, vp, k_hi, missed)) b.u_vel = velocity_bound(jt, vp, missed);
  if (!velocity_ok(jt, -vp, -k_lo, missed)) b.l_vel = -velocity_bound(jt, -vp, missed);
  // Position viability, bracketed first around the constant-jerk extrapolation. (Far from a limit,
  // which is the usual case, the test is one comparison; reach_missed assumes |x − v_prev| ≤ a·h,
  // which a relaxed kinematic interval does not keep.)
  const double reach = missed > 0 ? jt.reach_missed + missed * kRound * std::abs(q) : jt.reach;
  const bool exact = k_relaxed && missed > 0;
  if (exact || next_position(jt.h, q, k_hi) + reach > jt.q_hi) {
    b.u_pos = position_bound(jt, q, vp, jt.q_hi, k_lo, k_hi, guess, missed, b.up_ok);
  }
  if (exact || next_position(jt.h, -q, -k_lo) + reach > -jt.q_lo) {
    b.l_pos = -position_bound(jt, -q, -vp, -jt.q_lo, -k_hi, -k_lo, -guess, missed, b.low_ok);
  }
  return b;
}

}  // namespace

void JointLimitShaper::compute_joint(Eigen::Index i, double q, double& lo, double& hi,
                                     JointBoxFlags& flags) const noexcept {
  const Joint& jt = joints_[static_cast<std::size_t>(i)];
  const double vp = v_prev_[i], ap = a_prev_[i], h = h_;
  const Kinematic k = kinematic_interval(jt.v, jt.a, jt.j, h, vp, ap);
  flags.active = 0;
  flags.relaxed = static_cast<std::uint8_t>(k.relaxed | pending_state_flags_[std::size_t(i)]);

  if (!std::isfinite(q)) {
    // Position unknown: brake as hard as the kinematic interval allows.
    lo = hi = std::clamp(0.0, k.lo, k.hi);
    flags.relaxed |= limit::measurement;
    flags.active |= static_cast<std::uint8_t>(k.lo_src | k.hi_src);
    return;
  }

  // Velocity and position viability (both sides: the − side is the + side of the mirrored joint),
  // robust to `missed` cycles of the robot's extrapolation.
  const double extrapolated = vp + h * (ap + h * j_prev_[i]);
  const double guess = std::isfinite(extrapolated) ? extrapolated : vp;
  Viability b = viability(jt, q, vp, k.lo, k.hi, guess, jt.missed, k.relaxed != 0);
  if (jt.missed > 0 && (!b.up_ok || !b.low_ok ||
                        std::max({k.lo, b.l_vel, b.l_pos}) > std::min({k.hi, b.u_vel, b.u_pos}))) {
    // Not robust to missed cycles (e.g. the robot's state right after a gap): given up first.
    flags.relaxed |= limit::missed_cycles;
    b = viability(jt, q, vp, k.lo, k.hi, guess, 0, k.relaxed != 0);
  }
  const double u_vel = b.u_vel, l_vel = b.l_vel, u_pos = b.u_pos, l_pos = b.l_pos;
  if (!b.up_ok) flags.relaxed |= limit::position_upper;
  if (!b.low_ok) flags.relaxed |= limit::position_lower;

  double u = std::min({k.hi, u_vel, u_pos});
  double l = std::max({k.lo, l_vel, l_pos});
  if (l > u) {
    // Velocity viability gives way to position viability.
    flags.relaxed |= limit::velocity;
    u = std::min(k.hi, u_pos);
    l = std::max(k.lo, l_pos);
    if (l > u) {
      // Both position sides cannot hold: keep braking the motion's own direction.
      flags.relaxed |= limit::position_lower | limit::position_upper;
      l = u = vp >= 0.0 ? u : l;
    }
  }
  // Which limits set the ends.
  const int upper_src = u == k.hi    ? k.hi_src
                        : u == u_pos ? limit::position_upper
                        : u == u_vel ? limit::velocity
                                     : 0;
  const int lower_src = l == k.lo    ? k.lo_src
                        : l == l_pos ? limit::position_lower
                        : l == l_vel ? limit::velocity
                                     : 0;
  flags.active = static_cast<std::uint8_t>(flags.active | upper_src | lower_src);
  lo = l;
  hi = u;
}

BoxStatus JointLimitShaper::compute_box(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        Eigen::Ref<Eigen::VectorXd> lower,
                                        Eigen::Ref<Eigen::VectorXd> upper) noexcept {
  if (q.size() != n_ || lower.size() != n_ || upper.size() != n_) return BoxStatus::size_mismatch;
  bool relaxed = false, invalid = false;
  for (Eigen::Index i = 0; i < n_; ++i) {
    JointBoxFlags& f = flags_[static_cast<std::size_t>(i)];
    double lo = 0.0, hi = 0.0;
    compute_joint(i, q[i], lo, hi, f);
    lower_[i] = lo;
    upper_[i] = hi;
    if (f.relaxed & limit::measurement) {
      invalid = true;
    } else if (f.relaxed != 0) {
      relaxed = true;
    }
  }
  lower = lower_;
  upper = upper_;
  std::fill(pending_state_flags_.begin(), pending_state_flags_.end(), std::uint8_t{0});
  box_pending_ = true;
  if (invalid) return BoxStatus::invalid_measurement;
  return relaxed ? BoxStatus::relaxed : BoxStatus::ok;
}

CommitStatus JointLimitShaper::commit(const Eigen::Ref<const Eigen::VectorXd>& v_command) noexcept {
  if (v_command.size() != n_) return CommitStatus::size_mismatch;
  bool invalid = false, clamped = false;
  for (Eigen::Index i = 0; i < n_; ++i) {
    double lo = 0.0, hi = 0.0;
    if (box_pending_) {
      lo = lower_[i];
      hi = upper_[i];
    } else {
      const Joint& jt = joints_[static_cast<std::size_t>(i)];
      const Kinematic k = kinematic_interval(jt.v, jt.a, jt.j, h_, v_prev_[i], a_prev_[i]);
      lo = k.lo;
      hi = k.hi;
    }
    double x = v_command[i];
    if (!std::isfinite(x)) {
      x = std::clamp(0.0, lo, hi);
      invalid = true;
    } else {
      const double tol = kClampTolerance * (1.0 + std::abs(x));
      clamped |= (x < lo - tol) | (x > hi + tol);
      x = std::clamp(x, lo, hi);
    }
    const double inv_h = joints_[static_cast<std::size_t>(i)].inv_h;
    // (Finite even after absurd reset() values: the next interval then relaxes, never NaN.)
    double a = (x - v_prev_[i]) * inv_h;
    if (!std::isfinite(a)) a = 0.0;
    const double j = (a - a_prev_[i]) * inv_h;
    j_prev_[i] = std::isfinite(j) ? j : 0.0;
    a_prev_[i] = a;
    v_prev_[i] = x;
  }
  box_pending_ = false;
  if (invalid) return CommitStatus::invalid_command;
  return clamped ? CommitStatus::clamped : CommitStatus::ok;
}

bool JointLimitShaper::is_viable(Eigen::Index i, double q, double v_prev, double v) const noexcept {
  if (i < 0 || i >= n_ || !std::isfinite(q) || !std::isfinite(v_prev) || !std::isfinite(v)) {
    return false;
  }
  const Joint& jt = joints_[static_cast<std::size_t>(i)];
  if (std::abs(v) > jt.v) return false;
  const int n = jt.missed;
  if (!velocity_ok(jt, v_prev, v, n) || !velocity_ok(jt, -v_prev, -v, n)) return false;
  if (jt.q_hi != kInf && position_excess(jt, q, v_prev, jt.q_hi, v, n) > 0.0) return false;
  if (jt.q_lo != -kInf && position_excess(jt, -q, -v_prev, -jt.q_lo, -v, n) > 0.0) return false;
  return true;
}

}  // namespace baton::control
