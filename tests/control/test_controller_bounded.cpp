// The control step's hard bound and its real dt: adversarial inputs end in a named
// status with a braking command inside the limits, in bounded time and iterations; magnitudes that
// cannot be meant are refused naming the input; the controller honours dt = 0.5, 1, 2 and 4 ms.

#include <gtest/gtest.h>

#include <cmath>
#include <ctime>
#include <limits>
#include <string>

#include "baton/control/controller.hpp"
#include "baton/error.hpp"
#include "control_adversarial.hpp"
#include "support/allocation_counter.hpp"
#include "support/panda_checker.hpp"

namespace baton::control {
namespace {

using baton::testing::PandaChecker;

using expr::Vector3;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

// CPU time of this thread [ms] (unlike wall time, not inflated when the machine preempts us).
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// Every adversarial case: each update() within the documented QP iteration and solve bounds (the
// deterministic guarantee), without allocating, with a command that a Panda accepts and the faults
// named, and none slower than 1 s of CPU time: that catches a hang or a runaway loop, not slowness
// (typical cycles take microseconds; on a shared VM a thread's clock also counts the hypervisor's
// steal, with spikes of 110 ms seen). bench_control_adversarial measures the worst case.
TEST(ControllerBounded, AdversarialInputsEndInANamedStatusInBoundedTime) {
  adversarial::Rig rig(kModels);
  Controller& controller = rig.controller();
  const int bound = controller.qp_iteration_bound();
  const int max_solves = controller.max_qp_solves();
  double worst_ms = 0.0;
  const char* worst_case = "";
  int numerical_failures = 0, out_of_range_rows = 0;
  for (int c = 0; c < adversarial::kNumCases; ++c) {
    const std::string name = adversarial::kCaseNames[c];
    rig.start(c);
    PandaChecker checker(rig.robot(), 1e-3);
    for (int cycle = 0; cycle < adversarial::Rig::kCycles; ++cycle) {
      rig.prepare();
      baton::testing::AllocationCounter counter;
      const double t0 = thread_cpu_ms();
      const Status s = controller.update(rig.q(), rig.t());
      const double ms = thread_cpu_ms() - t0;
      ASSERT_EQ(counter.count(), 0u) << name << " cycle " << cycle;
      if (ms > worst_ms) {
        worst_ms = ms;
        worst_case = adversarial::kCaseNames[c];
      }
      const Diagnostics& d = controller.diagnostics();
      ASSERT_LE(d.qp_iterations, bound) << name;
      ASSERT_LE(d.qp_solves, max_solves) << name;
      if (s == Status::invalid_input) {
        ASSERT_TRUE(!d.fault_input.empty() || d.fault_row >= 0) << name;
      }
      if (s == Status::numerical_failure) {
        ++numerical_failures;
        ASSERT_GE(d.fault_row, 0) << name << " cycle " << cycle << ": "
                                  << qp::to_string(controller.qp_result().fault.reason);
        EXPECT_EQ(rig.spec().rows()[static_cast<std::size_t>(d.fault_row)].name, "blowup");
      }
      if (s == Status::invalid_input && d.fault_row >= 0) {
        ++out_of_range_rows;
        EXPECT_EQ(rig.spec().rows()[static_cast<std::size_t>(d.fault_row)].name, "blowup") << name;
      }
      // The faults that come and go on odd cycles (see Rig::prepare) are named.
      if (cycle % 2 == 1) {
        const auto expect_input = [&](const char* input) {
          EXPECT_EQ(s, Status::invalid_input) << name << " cycle " << cycle;
          EXPECT_EQ(d.fault_input, input) << name << " cycle " << cycle;
        };
        if (name == "nan_input") expect_input("goal");
        if (name == "inf_input") expect_input("force");
        if (name == "absurd_input") expect_input("k");
        if (name == "huge_q") {
          expect_input("q");
          EXPECT_EQ(d.fault_joint, 3);
        }
        if (name == "nan_q") {
          expect_input("q");
          EXPECT_EQ(d.fault_joint, 1);
        }
        if (name == "huge_t") expect_input("t");
      }
      if (name == "nominal" || name == "tiny_inputs") {
        EXPECT_EQ(s, Status::ok) << name;
      }
      const Eigen::VectorXd v = controller.command();
      rig.advance();
      ASSERT_TRUE(checker.check(rig.state(), v).empty())
          << name << " cycle " << cycle << ": " << checker.check(rig.state(), v);
    }
  }
  EXPECT_LT(worst_ms, 1000.0) << worst_case;
  // The blow-up sweep goes through both QP faults, each naming the row.
  EXPECT_GT(numerical_failures, 0);
  EXPECT_GT(out_of_range_rows, 0);
}

// A gain or weight outside the documented ranges is refused at setup, naming the constraint.
TEST(ControllerBounded, SettingsOutsideTheirRangesAreRefused) {
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  task::TaskSpec spec(panda);
  spec.add_target("z", expr::z(expr::origin(panda.pose("panda_grasp_centre"))), {});
  for (const double dt : {0.0, 1e-6, 0.2, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROW(Controller(spec, {.dt = dt}), Error) << dt;
  }
  EXPECT_THROW(Controller(spec, {.mu = 1e300}), Error);
  ControllerSettings s;
  s.joint_weights = Eigen::VectorXd::Constant(7, 1e308);
  EXPECT_THROW(Controller(spec, s), Error);
  for (const double dt : {kMinDt, 5e-4, 4e-3, kMaxDt}) {
    EXPECT_NO_THROW(Controller(spec, {.dt = dt}));
  }
}

// dt is real: a reach that runs a joint into its position limit and the tool at full speed,
// controlled and integrated at 0.5, 1, 2 and 4 ms, never violates a velocity, acceleration, jerk
// or position limit at that period; the same controller told 1 ms but run at 0.5 ms does (so the
// check can fail).
TEST(ControllerBounded, DtIsTheRealControlPeriod) {
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  const expr::FrameExpr tool = panda.pose("panda_grasp_centre");
  task::TaskSpec spec(panda);
  spec.add_target("position", expr::origin(tool) - expr::input_vector("goal"), {.gain = 4.0});
  spec.add_target("elbow", panda.joint_variables()[3], {.gain = 6.0, .weight = 0.5}, 0.5);
  const auto run = [&](double dt_controller, double dt_robot) {
    Controller controller(spec, {.dt = dt_controller});
    const auto goal = controller.input_vector("goal");
    Eigen::VectorXd q = model::panda_ready_configuration();
    controller.reset();
    PandaChecker checker(panda, dt_robot);
    int violations = 0;
    const int steps = static_cast<int>(3.0 / dt_robot);
    for (int step = 0; step < steps; ++step) {
      const double t = step * dt_robot;
      // The goal jumps twice: full-speed reversals.
      controller.set_input(goal,
                           t < 1.0 ? Vector3(0.6, 0.4, 0.3)
                                   : (t < 2.0 ? Vector3(0.2, -0.5, 0.7) : Vector3(0.6, 0.4, 0.3)));
      const Status s = controller.update(q, t);
      EXPECT_NE(s, Status::invalid_input);
      const Eigen::VectorXd v = controller.command();
      q += v * dt_robot;
      if (!checker.check(q, v).empty()) ++violations;
    }
    return std::pair{violations, q};
  };
  for (const double dt : {5e-4, 1e-3, 2e-3, 4e-3}) {
    const auto [violations, q] = run(dt, dt);
    EXPECT_EQ(violations, 0) << "dt = " << dt;
    // The elbow target (0.5) lies beyond q4's upper limit: it rests within the margin there.
    EXPECT_NEAR(q[3], panda.position_upper()[3], 2e-3) << "dt = " << dt;
  }
  EXPECT_GT(run(1e-3, 5e-4).first, 0);
}

}  // namespace
}  // namespace baton::control
