#include "baton/sim/wrench_sensor.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace baton::sim {

namespace {

Vector3 random_direction(Random& rng) noexcept {
  Vector3 v(rng.gaussian(), rng.gaussian(), rng.gaussian());
  const double n = v.norm();
  return n > 1e-12 ? Vector3(v / n) : Vector3(Vector3::UnitX());
}
}  // namespace

void HandMotionEstimator::reset(const Frame& frame) noexcept {
  m_ = HandMotion{};
  m_.frame = frame;
}

const HandMotion& HandMotionEstimator::update(const Frame& frame, double dt) noexcept {
  const Vector3 v = (frame.p - m_.frame.p) / dt;
  const Eigen::AngleAxisd turn(Matrix3(frame.R * m_.frame.R.transpose()));
  const Vector3 w = turn.angle() / dt * turn.axis();
  m_.acceleration = (v - m_.velocity) / dt;
  m_.angular_acceleration = (w - m_.angular_velocity) / dt;
  m_.velocity = v;
  m_.angular_velocity = w;
  m_.frame = frame;
  return m_;
}

Wrench carried_load_wrench(double mass, const Vector3& com, const HandMotion& m) noexcept {
  const Vector3 r = com - m.frame.p;
  const Vector3 a = m.acceleration + m.angular_acceleration.cross(r) +
                    m.angular_velocity.cross(m.angular_velocity.cross(r));
  Wrench w;
  w.force = mass * (a + kGravity * Vector3::UnitZ());
  w.moment = r.cross(w.force);
  return w;
}

WrenchSensor::WrenchSensor(const WrenchParams& params, double dt, std::uint64_t seed) noexcept
    : params_(params),
      rng_(seed),
      a_(std::exp(-kDriftSteps * dt / params.drift_time_constant)),
      b_(std::sqrt(1.0 - a_ * a_)) {
  bias0_.force = params.bias_force * random_direction(rng_);
  bias0_.moment = params.bias_moment * random_direction(rng_);
  bias_ = bias0_;
}

Wrench WrenchSensor::noiseless(const Wrench& w, const HandMotion& motion) noexcept {
  const Matrix3 R = params_.bias_frame == BiasFrame::sensor ? motion.frame.R : Matrix3::Identity();
  bias_w_.force = R * bias_.force;
  bias_w_.moment = R * bias_.moment;
  // The dynamics model's error reflected at the wrist: an effective-mass error along the hand's
  // acceleration and unmodelled friction along its velocity (docs/sim.md, "Wrench sensor").
  error_.force = params_.model_error_mass * motion.acceleration +
                 params_.model_error_damping * motion.velocity;
  Wrench out;
  out.force = w.force + bias_w_.force + error_.force;
  out.moment = w.moment + bias_w_.moment + error_.moment;
  return out;
}

void WrenchSensor::step(const Wrench& w, const HandMotion& motion) noexcept {
  // Exact discretisation of an Ornstein–Uhlenbeck process around the initial bias, updated every
  // kDriftSteps steps (the drift's time constant is tens of seconds).
  if (++steps_ % kDriftSteps == 0) {
    for (int i = 0; i < 3; ++i) {
      bias_.force[i] = bias0_.force[i] + a_ * (bias_.force[i] - bias0_.force[i]) +
                       b_ * params_.drift_force * rng_.gaussian();
      bias_.moment[i] = bias0_.moment[i] + a_ * (bias_.moment[i] - bias0_.moment[i]) +
                        b_ * params_.drift_moment * rng_.gaussian();
    }
  }
  const Wrench clean = noiseless(w, motion);
  for (int i = 0; i < 3; ++i) {
    out_.force[i] = clean.force[i] + params_.force_noise * rng_.gaussian();
    out_.moment[i] = clean.moment[i] + params_.moment_noise * rng_.gaussian();
  }
}

}  // namespace baton::sim
