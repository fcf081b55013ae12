#include "baton/handover/perception.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace baton::handover {

const expr::Vector3& ToolAcceleration::update(double t, const expr::Vector3& p) noexcept {
  if (!p.allFinite() || (count_ > 0 && !(t > t_[0]))) return value_;
  if (count_ >= 2) {
    const double h1 = t - t_[0], h0 = t_[0] - t_[1];
    value_ = 2.0 * ((p - p_[0]) / h1 - (p_[0] - p_[1]) / h0) / (h1 + h0);
  }
  p_[1] = p_[0];
  t_[1] = t_[0];
  p_[0] = p;
  t_[0] = t;
  count_ = std::min(count_ + 1, 2);
  if (count_ < 2) value_.setZero();
  return value_;
}

const expr::Vector3& LowPass::update(const expr::Vector3& x, double dt) noexcept {
  if (!x.allFinite()) return value_;
  if (!primed_) {
    reset(x);
    return value_;
  }
  if (!(dt > 0.0)) return value_;
  const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * cutoff_ * dt);
  value_ += alpha * (x - value_);
  return value_;
}

void LoadMonitor::start(double t, const std::array<expr::Vector3, 2>& grips) noexcept {
  grips_ = grips;
  count_ = 0;
  head_ = 0;
  next_sample_ = t;
  mass_ = 0.0;
  stiffness_ = 0.0;
  transferred_ = steady_ = held_ = still_ = let_go_ = false;
  let_go_at_ = -1.0;
  let_go_force_ = 0.0;
  sustained_.reset();
}

bool LoadMonitor::update(double t, const expr::Vector3& load, const expr::Frame& tool) noexcept {
  if (!load.allFinite() || !tool.p.allFinite() || !tool.R.allFinite()) return transferred_;
  mass_ = load.z() / gravity_;
  // The window's samples, one every window/kSlots: the oldest is the load and height a window ago.
  if (t >= next_sample_) {
    ring_[head_] = {t, load.z(), tool.p, tool.R};
    head_ = (head_ + 1) % kSlots;
    count_ = std::min(count_ + 1, kSlots);
    next_sample_ = t + p_.window / static_cast<double>(kSlots);
  }
  bool condition = false;
  stiffness_ = 0.0;
  steady_ = held_ = still_ = false;
  if (count_ == kSlots) {
    const Sample& old = ring_[head_];  // the next to be overwritten: the oldest
    // The vertical motion of the grip segment's ends, and the least of its points'.
    const auto rise = [&](const expr::Vector3& g) {
      return (tool.p + tool.R * g - old.p - old.R * g).z();
    };
    const double dz0 = rise(grips_[0]), dz1 = rise(grips_[1]);
    const double dz = dz0 * dz1 <= 0.0 ? 0.0 : (std::abs(dz0) < std::abs(dz1) ? dz0 : dz1);
    const double df = load.z() - old.force;
    const bool moved = std::abs(dz) >= p_.min_motion;
    if (moved) stiffness_ = df / dz;
    // The turn over the window: acos((tr(R_oldᵀ R) − 1)/2).
    const double c = std::clamp(((old.R.transpose() * tool.R).trace() - 1.0) / 2.0, -1.0, 1.0);
    const bool swung = std::abs(dz) < p_.min_motion + p_.pivot_lever * std::acos(c);
    const bool soft = moved && !swung && std::abs(df) <= p_.max_stiffness * std::abs(dz);
    still_ = !moved;
    steady_ = still_ && std::abs(df) <= p_.max_stiffness * p_.min_motion;
    held_ = moved && !soft;
    const bool side = std::hypot(load.x(), load.y()) <= p_.max_side_force;
    const bool carried = mass_ >= p_.min_mass && mass_ <= p_.max_mass;
    condition = soft && side && carried;
    // The person let go: their force changed (the load one way, the hand the other), then the
    // load stayed put while it settled.
    if (p_.let_go_load > 0.0 && std::abs(df) >= p_.let_go_load && std::abs(dz) >= p_.let_go_sag &&
        df * dz < 0.0) {
      let_go_at_ = t;
      let_go_force_ = load.z();
    } else if (let_go_at_ >= 0.0 && std::abs(load.z() - let_go_force_) > p_.let_go_steady) {
      let_go_at_ = -1.0;
    }
    let_go_ = let_go_at_ >= 0.0 && t - let_go_at_ >= p_.let_go_settle - 1e-12 && side && carried;
  }
  transferred_ = sustained_.update(condition, t, p_.confirm_time) || let_go_;
  return transferred_;
}

void DropDetector::reset() noexcept {
  filter_.reset();
  count_ = 0;
  head_ = 0;
  next_sample_ = 0.0;
  dropped_ = false;
}

bool DropDetector::update(double t, const expr::Vector3& position, bool valid) noexcept {
  if (!valid || !position.allFinite()) return dropped_;
  const expr::Vector3& p = filter_.update(position, t - t_last_);
  t_last_ = t;
  if (t >= next_sample_ || count_ == 0) {
    ring_[head_] = {t, p};
    head_ = (head_ + 1) % kSlots;
    count_ = std::min(count_ + 1, kSlots);
    next_sample_ = t + p_.window / static_cast<double>(kSlots);
  }
  // The highest sample of the window, and how far the object is below it now.
  for (std::size_t i = 0; i < count_ && !dropped_; ++i) {
    const Sample& s = ring_[i];
    if (t - s.t > p_.window) continue;
    const double fall = s.p.z() - p.z();
    if (fall < p_.fall) continue;
    const double side = std::hypot(p.x() - s.p.x(), p.y() - s.p.y());
    dropped_ = side <= p_.max_side_share * fall;
  }
  return dropped_;
}

void TransferPointPredictor::reset() noexcept {
  grip_.reset();
  object_.reset();
  velocity_.reset();
  lead_.reset(expr::Vector3::Zero());
  count_ = head_ = 0;
  t_last_ = next_slot_ = 0.0;
  primed_ = false;
  phase_ = Phase::rest;
}

const TransferPointPredictor::Sample& TransferPointPredictor::sample_at(double at) const noexcept {
  std::size_t i = (head_ + kSlots - 1) % kSlots;  // newest first
  for (std::size_t k = 1; k < count_ && ring_[i].t > at; ++k)
    i = (i + kSlots - 1) % kSlots;
  return ring_[i];
}

const expr::Vector3& TransferPointPredictor::update(double t, const expr::Frame& object,
                                                    const expr::Vector3& grip,
                                                    bool valid) noexcept {
  const double dt = primed_ ? t - t_last_ : 0.0;
  if (!valid || !object.p.allFinite() || !object.R.allFinite() || !grip.allFinite() ||
      (primed_ && !(dt > 0.0))) {
    return lead_.value();  // unseen: the motion and the lead as they were
  }
  const bool had = grip_.primed();
  const expr::Vector3 before = grip_.value();
  const expr::Vector3& g = grip_.update(grip, dt);
  const expr::Vector3& at = object_.update(object.p, dt);
  if (had) {
    velocity_.update((g - before) / dt, dt);
  } else {
    velocity_.reset(expr::Vector3::Zero());
  }
  t_last_ = t;
  primed_ = true;
  if (count_ == 0 || t >= next_slot_) {
    ring_[head_] = {t, g, object.R};
    head_ = (head_ + 1) % kSlots;
    count_ = std::min(count_ + 1, kSlots);
    next_slot_ = t + kSlotTime;
  }
  const double speed = velocity_.value().norm();
  // The rate's lag behind the grip it differences (a first-order filter's, 1/(2π f_c)) [s].
  const double lag = 1.0 / (2.0 * std::numbers::pi * p_.velocity_cutoff);
  // The prediction from the grip's speed now as a share r of its peak: past the peak, the
  // model's 16 τ²(1 − τ)² = r gives the share τ of the motion's time, its path share s(τ) the
  // share of the way (and of the turn) come: the end lies 1/s(τ) of the way from the start.
  // Near the end s(τ) → 1 and the prediction converges onto where the grip is.
  const auto predict = [&] {
    const double r = std::clamp(speed / peak_speed_, 0.0, 1.0);
    const double tau = 0.5 * (1.0 + std::sqrt(std::max(0.0, 1.0 - std::sqrt(r))));
    const double share = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    const Sample& now = sample_at(t - lag);
    grip_end_ = start_.grip + (now.grip - start_.grip) / share;
    const Eigen::AngleAxisd turn(expr::Matrix3(start_.R.transpose() * now.R));
    R_end_ = start_.R * Eigen::AngleAxisd(turn.angle() / share, turn.axis()).toRotationMatrix();
    arrival_ = start_.t + (now.t - start_.t) / tau;
  };
  switch (phase_) {
    case Phase::ended:
      if (speed < p_.onset_speed) phase_ = Phase::rest;
      break;
    case Phase::rest:
      if (speed > p_.onset_speed) {
        phase_ = Phase::moving;
        start_ = peak_ = sample_at(t - lag);
        peak_speed_ = speed;
      }
      break;
    case Phase::moving:
      if (speed > peak_speed_) {
        peak_speed_ = speed;
        peak_ = sample_at(t - lag);
      } else if (speed < p_.onset_speed) {
        phase_ = Phase::rest;  // a small motion, over
      } else if (speed < p_.peak_drop * peak_speed_ && peak_speed_ >= p_.min_peak_speed &&
                 (peak_.grip - start_.grip).norm() >= p_.min_distance) {
        predict();
        phase_ = Phase::predicted;
      }
      break;
    case Phase::predicted: {
      predict();
      // The grip's distance from the line it keeps to, and how far along it.
      const expr::Vector3 path = grip_end_ - start_.grip;
      const double length = path.norm();
      const expr::Vector3 r = g - start_.grip;
      const double along = r.dot(path) / length;
      const double off_line = (r - along * path / length).norm();
      if (off_line > p_.tolerance * 0.5 * length || along > (1.0 + p_.tolerance) * length ||
          speed < p_.onset_speed) {
        phase_ = Phase::ended;
      }
      break;
    }
  }
  expr::Vector3 target = expr::Vector3::Zero();
  if (phase_ == Phase::predicted) {
    // The grasp point where it is now relative to the grip, carried to the predicted grip.
    predicted_ = grip_end_ + R_end_ * (object.R.transpose() * (object.p - grip));
    const double weight = std::min(speed / (p_.full_weight_share * peak_speed_), 1.0);
    target = weight * (predicted_ - at);
    const double ahead = target.norm();
    if (ahead > p_.max_lead) target *= p_.max_lead / ahead;
  }
  return lead_.update(target, dt);
}

bool away_from_rod(const expr::Vector3& tool, const expr::Vector3& grasp, const expr::Vector3& axis,
                   double grasp_distance, double axis_distance, double below,
                   double above) noexcept {
  const expr::Vector3 d = tool - grasp;
  const double along = std::clamp(d.dot(axis), -below, above);
  return d.norm() > grasp_distance && (d - along * axis).norm() > axis_distance;
}

}  // namespace baton::handover
