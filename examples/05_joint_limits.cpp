// Tutorial step 5: joint limits and what the limit box guarantees. Every cycle the controller
// bounds q̇ by a box (docs/joint_limits.md) that keeps velocity, acceleration and jerk within the
// robot's limits AND leaves a state from which braking stops inside the position limits — so a
// task that asks for the impossible (here: joint 4 beyond its upper limit at a high gain) is
// followed as far as the robot can go, and the command stream is one a Panda accepts.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "baton/control/controller.hpp"

using namespace baton;

int main() {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const model::JointLimits& limits = panda.joints()[3].limits;  // panda_joint4

  task::TaskSpec spec(panda);
  spec.add_target("joint4_beyond_its_limit", spec.joints()[3], {.gain = 20.0}, limits.upper + 0.5);
  const control::ControllerSettings settings;  // dt = 1 ms, position margin 1 mm
  control::Controller controller(spec, settings);
  Eigen::VectorXd q = model::panda_ready_configuration();
  controller.reset();

  const double dt = settings.dt;
  double v_prev = 0.0, a_prev = 0.0, q_max = -1e9;
  double v_ratio = 0.0, a_ratio = 0.0, j_ratio = 0.0;
  for (int step = 0; step <= 3000; ++step) {
    controller.update(q, step * dt);
    const double v = controller.command()[3];
    const double a = (v - v_prev) / dt, j = (a - a_prev) / dt;  // as the Panda differentiates
    v_ratio = std::max(v_ratio, std::abs(v) / limits.velocity);
    a_ratio = std::max(a_ratio, std::abs(a) / limits.acceleration);
    j_ratio = std::max(j_ratio, std::abs(j) / limits.jerk);
    v_prev = v;
    a_prev = a;
    q += controller.command() * dt;
    q_max = std::max(q_max, q[3]);
  }
  std::printf("panda_joint4: upper limit %.4f rad, asked for %.4f rad\n", limits.upper,
              limits.upper + 0.5);
  std::printf("highest position reached %.4f rad (margin %.1f mm kept)\n", q_max,
              1e3 * (limits.upper - q_max));
  std::printf("peak |v|, |a|, |jerk| as a share of the limits: %.3f, %.3f, %.3f\n", v_ratio,
              a_ratio, j_ratio);
  const bool ok = q_max <= limits.upper && v_ratio <= 1.0 + 1e-9 && a_ratio <= 1.0 + 1e-6 &&
                  j_ratio <= 1.0 + 1e-6;
  return ok ? 0 : 1;
}
