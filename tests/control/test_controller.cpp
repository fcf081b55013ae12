// The controller on the kinematic Panda (q += q̇·dt at 1 kHz).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

#include "baton/control/controller.hpp"
#include "baton/error.hpp"
#include "support/allocation_counter.hpp"
#include "support/panda_checker.hpp"

namespace baton::control {
namespace {

using baton::testing::PandaChecker;

using expr::Frame;
using expr::Matrix3;
using expr::Vector3;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
constexpr double kDt = 1e-3;

class ControllerTest : public ::testing::Test {
 protected:
  model::RobotModel panda = model::RobotModel::panda(kModels);
  expr::FrameExpr tool = panda.pose("panda_grasp_centre");
};

// A single target constraint with nothing in conflict decays as exp(−k t) (eq. 2): once the
// acceleration-limited start is over, e(t) / e(t_ref) = exp(−k (t − t_ref)) within 1%.
TEST_F(ControllerTest, TargetDecaysExponentially) {
  for (const double k : {1.0, 2.0, 5.0}) {
    task::TaskSpec spec(panda);
    spec.add_target("height", expr::z(expr::origin(tool)), {.gain = k}, 0.45);
    // μ slows the decay by μ/(|J|² + μ); keep it out of this check of eq. 2.
    Controller controller(spec, {.mu = 1e-7});
    Eigen::VectorXd q = model::panda_ready_configuration();
    controller.reset();
    const auto error = [&] { return panda.link_pose("panda_grasp_centre", q).p.z() - 0.45; };
    ASSERT_GT(std::abs(error()), 0.02);
    const int ref_step = 300;
    double e_ref = 0.0;
    for (int step = 0; step <= ref_step + 3000; ++step) {
      if (step == ref_step) e_ref = error();
      if (step > ref_step && step % 50 == 0 && k * (step - ref_step) * kDt <= 3.0) {
        const double predicted = e_ref * std::exp(-k * (step - ref_step) * kDt);
        EXPECT_NEAR(error() / predicted, 1.0, 0.01) << "k = " << k << ", t = " << step * kDt;
      }
      ASSERT_EQ(controller.update(q, step * kDt), Status::ok);
      q += controller.command() * kDt;
    }
  }
}

// Two conflicting soft constraints settle at the weighted compromise of the QP.
TEST_F(ControllerTest, ConflictingSoftConstraintsSettleAtTheWeightedCompromise) {
  for (const double w2 : {1.0, 3.0, 0.25}) {
    task::TaskSpec spec(panda);
    const expr::ScalarExpr z = expr::z(expr::origin(tool));
    spec.add_target("low", z, {.gain = 2.0, .weight = 1.0}, 0.40);
    spec.add_target("high", z, {.gain = 2.0, .weight = w2}, 0.60);
    Controller controller(spec);
    Eigen::VectorXd q = model::panda_ready_configuration();
    controller.reset();
    for (int step = 0; step < 6000; ++step) {
      controller.update(q, step * kDt);
      q += controller.command() * kDt;
    }
    // Stationary when w1 k (z − 0.40) + w2 k (z − 0.60) = 0.
    const double expected = (1.0 * 0.40 + w2 * 0.60) / (1.0 + w2);
    EXPECT_NEAR(panda.link_pose("panda_grasp_centre", q).p.z(), expected, 1e-4) << "w2 = " << w2;
  }
}

// The passing phase (eq. 9–12) under a constant measured wrench settles at the deflection of
// eq. 13–15: F_meas − F_des = K_eq,f (p_target − p_tf), M_meas − M_des = K_eq,m R_tf log(R_tfᵀR_t).
TEST_F(ControllerTest, PassingImpedanceMatchesTheEquivalentStiffness) {
  struct Case {
    double kt, kr, kf, km, wt, wr, wf, wm;
    Vector3 cf_inv, cm_inv;
  };
  const Case cases[] = {
      {1.5, 1.0, 1.5, 1.0, 1, 1, 1, 1, {200, 70, 170}, {3, 3, 3}},  // the paper's Table 1
      {3.0, 2.0, 1.0, 1.0, 1, 1, 2, 1, {300, 150, 100}, {5, 4, 3}},
      {2.0, 2.0, 4.0, 2.0, 2, 1, 1, 3, {120, 90, 250}, {2, 6, 4}},
  };
  for (const Case& c : cases) {
    task::TaskSpec spec(panda);
    const expr::VectorExpr p = expr::origin(tool);
    const expr::RotationExpr R = expr::rotation(tool);
    const expr::VectorExpr p_target = expr::input_vector("p_target");
    const expr::RotationExpr R_target = expr::input_rotation("R_target");
    const expr::VectorExpr f_error =
        expr::input_vector("F_meas") - expr::constant(Vector3(0, 0, 10));
    const expr::VectorExpr m_error = expr::input_vector("M_meas");
    const Vector3 cf = c.cf_inv.cwiseInverse(), cm = c.cm_inv.cwiseInverse();
    spec.add_target("translation", p - p_target, {.gain = c.kt, .weight = c.wt});  // eq. 9
    spec.add_target("rotation", R * expr::log(expr::inverse(R) * R_target),        // eq. 10
                    {.gain = c.kr, .weight = c.wr});
    spec.add_measurement("force", p,  // eq. 11
                         expr::vector(cf.x() * expr::x(f_error), cf.y() * expr::y(f_error),
                                      cf.z() * expr::z(f_error)),
                         {.gain = c.kf, .weight = c.wf});
    spec.add_measurement("moment", R,  // eq. 12
                         expr::vector(cm.x() * expr::x(m_error), cm.y() * expr::y(m_error),
                                      cm.z() * expr::z(m_error)),
                         {.gain = c.km, .weight = c.wm});
    Controller controller(spec, {.mu = 1e-6});
    Eigen::VectorXd q = model::panda_ready_configuration();
    const Frame start = panda.link_pose("panda_grasp_centre", q);
    const Vector3 force(4.0, -3.0, 6.0), moment(0.05, -0.08, 0.04);
    controller.set_input(controller.input_vector("p_target"), start.p);
    controller.set_input(controller.input_rotation("R_target"), start.R);
    controller.set_input(controller.input_vector("F_meas"), force);
    controller.set_input(controller.input_vector("M_meas"), moment);
    controller.reset();
    for (int step = 0; step < 30000; ++step) {
      ASSERT_EQ(controller.update(q, step * kDt), Status::ok);
      q += controller.command() * kDt;
    }
    EXPECT_LT(controller.command().norm(), 1e-6);
    const Frame end = panda.link_pose("panda_grasp_centre", q);
    const Vector3 k_eq_f = c.cf_inv * (c.wt * c.kt) / (c.wf * c.kf);
    const Vector3 k_eq_m = c.cm_inv * (c.wr * c.kr) / (c.wm * c.km);
    const Vector3 expected_dp = -(force - Vector3(0, 0, 10)).cwiseQuotient(k_eq_f);
    const Vector3 dp = end.p - start.p;
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(dp[i], expected_dp[i], 0.01 * std::abs(expected_dp[i]));
    // R_tf log(R_tfᵀ R_target) = K_eq,m⁻¹ (M_meas − M_des).
    const Eigen::AngleAxisd aa(end.R.transpose() * start.R);
    const Vector3 rot = end.R * (aa.angle() * aa.axis());
    const Vector3 expected_rot = moment.cwiseQuotient(k_eq_m);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(rot[i], expected_rot[i], 0.01 * std::abs(expected_rot[i]));
    // The signs of docs/conventions.md §3: with nothing resisting (F_meas = 0), F_des raises the
    // hand.
  }
}

// With nothing resisting, F_des = (0, 0, 10) N raises the hand; a push yields.
TEST_F(ControllerTest, AdmittanceYieldsToAPushAndLiftsWithFDes) {
  task::TaskSpec spec(panda);
  const expr::VectorExpr p = expr::origin(tool);
  spec.add_measurement("force", p,
                       0.01 * (expr::input_vector("F_meas") - expr::constant(Vector3(0, 0, 10))),
                       {.gain = 1.5});
  Controller controller(spec);
  const auto f_meas = controller.input_vector("F_meas");
  Eigen::VectorXd q = model::panda_ready_configuration();
  const Vector3 p0 = panda.link_pose("panda_grasp_centre", q).p;
  controller.set_input(f_meas, Vector3::Zero());
  controller.reset();
  for (int step = 0; step < 300; ++step) {
    controller.update(q, step * kDt);
    q += controller.command() * kDt;
  }
  EXPECT_GT(panda.link_pose("panda_grasp_centre", q).p.z() - p0.z(), 0.02);
  // The robot pushes on its environment along +x (F_meas = wrench it exerts): it yields along −x.
  const Vector3 p1 = panda.link_pose("panda_grasp_centre", q).p;
  controller.set_input(f_meas, Vector3(20, 0, 10));
  for (int step = 300; step < 600; ++step) {
    controller.update(q, step * kDt);
    q += controller.command() * kDt;
  }
  EXPECT_LT(panda.link_pose("panda_grasp_centre", q).p.x() - p1.x(), -0.05);
}

// A hard constraint holds while soft ones conflict with it. The dive approaches the floor faster
// than its bound's first-order approach allows, and the jerk limits cannot decelerate within one
// cycle: for those few cycles the controller reports hard_conflict naming "floor" and decelerates
// as hard as the limits allow — the floor itself is never crossed.
TEST_F(ControllerTest, HardConstraintHoldsAgainstSoftOnes) {
  task::TaskSpec spec(panda);
  const expr::VectorExpr p = expr::origin(tool);
  spec.add_bounds("floor", expr::z(p), 0.35, task::kUnbounded, {.gain = 5.0, .hard = true});
  spec.add_target("dive", p - expr::constant(Vector3(0.45, 0.1, 0.10)), {.gain = 3.0});
  // A hard equality the start satisfies (a hard target far from the current state would demand a
  // velocity jump that the acceleration and jerk limits forbid).
  spec.add_target("keep_y", expr::y(p), {.gain = 1.0, .hard = true}, 0.0);
  Controller controller(spec);
  Eigen::VectorXd q = model::panda_ready_configuration();
  controller.reset();
  double lowest = 1.0;
  int conflicts = 0;
  for (int step = 0; step < 8000; ++step) {
    const Status s = controller.update(q, step * kDt);
    if (s == Status::hard_conflict) {
      ++conflicts;
      ASSERT_EQ(spec.rows()[static_cast<std::size_t>(controller.diagnostics().fault_row)].name,
                "floor");
    } else {
      ASSERT_EQ(s, Status::ok) << "step " << step;
    }
    q += controller.command() * kDt;
    lowest = std::min(lowest, panda.link_pose("panda_grasp_centre", q).p.z());
  }
  EXPECT_LE(conflicts, 10);
  const Vector3 end = panda.link_pose("panda_grasp_centre", q).p;
  EXPECT_GE(lowest, 0.35 - 1e-6);
  EXPECT_NEAR(end.z(), 0.35, 1e-3);
  EXPECT_NEAR(end.y(), 0.0, 1e-6);   // the hard equality wins over dive's y
  EXPECT_NEAR(end.x(), 0.45, 1e-3);  // the free direction follows the soft target
}

// Randomised targets, target jumps and group switches: the command stream always passes the
// Panda's checks and the positions stay within the limits.
TEST_F(ControllerTest, RandomisedTargetsNeverViolateTheLimits) {
  task::TaskSpec spec(panda);
  spec.add_group("position");
  spec.add_group("orientation");
  spec.add_group("posture", false);
  const expr::VectorExpr goal = expr::input_vector("goal");
  const expr::RotationExpr goal_R = expr::input_rotation("goal_R");
  spec.add_target("position", expr::origin(tool) - goal, {.gain = 8.0, .group = "position"});
  spec.add_target("orientation", expr::log(expr::inverse(goal_R) * expr::rotation(tool)),
                  {.gain = 8.0, .group = "orientation"});
  for (int i = 0; i < 7; ++i) {
    spec.add_target("posture" + std::to_string(i),
                    panda.joint_variables()[static_cast<std::size_t>(i)],
                    {.gain = 20.0, .weight = 0.1, .group = "posture"}, (i % 2 ? 2.5 : -2.5));
  }
  Controller controller(spec);
  const auto goal_in = controller.input_vector("goal");
  const auto goal_R_in = controller.input_rotation("goal_R");
  for (unsigned seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd q(7);
    const Eigen::VectorXd lo = panda.position_lower(), hi = panda.position_upper();
    for (int i = 0; i < 7; ++i)
      q[i] = lo[i] + (hi[i] - lo[i]) * (0.5 + 0.5 * u(rng));
    PandaChecker checker(panda, kDt);
    controller.reset();
    for (int g = 0; g < 3; ++g)
      controller.set_group_active(g, g < 2);
    for (int step = 0; step < 3000; ++step) {
      if (step % 400 == 0) {  // abrupt target jumps, far outside the workspace too
        controller.set_input(goal_in, Vector3(1.2 * u(rng), 1.2 * u(rng), 0.6 + 0.8 * u(rng)));
        controller.set_input(
            goal_R_in, Eigen::AngleAxisd(3.0 * u(rng), Vector3(u(rng), u(rng), u(rng)).normalized())
                           .toRotationMatrix());
      }
      if (step % 250 == 0) controller.set_group_active(static_cast<int>(rng() % 3), rng() % 2 == 0);
      const Status s = controller.update(q, step * kDt);
      ASSERT_NE(s, Status::invalid_input);
      const Eigen::VectorXd v = controller.command();
      q += v * kDt;
      const std::string violation = checker.check(q, v);
      ASSERT_TRUE(violation.empty()) << "seed " << seed << " step " << step << ":" << violation;
    }
  }
}

TEST_F(ControllerTest, UpdateDoesNotAllocate) {
  task::TaskSpec spec(panda);
  spec.add_group("g");
  spec.add_target("position", expr::origin(tool) - expr::input_vector("goal"), {.gain = 2});
  spec.add_bounds("height", expr::z(expr::origin(tool)), 0.2, 0.9, {.gain = 2, .group = "g"});
  spec.add_monitor("low", expr::z(expr::origin(tool)), 0.5, task::Crossing::falling);
  Controller controller(spec);
  controller.set_input(controller.input_vector("goal"), Vector3(0.5, 0.2, 0.3));
  Eigen::VectorXd q = model::panda_ready_configuration();
  controller.reset();
  controller.update(q, 0.0);
  std::uint64_t allocations = 0;
  for (int step = 1; step < 500; ++step) {
    if (step == 250) controller.set_group_active(0, false);
    testing::AllocationCounter counter;
    controller.update(q, step * kDt);
    allocations += counter.count();
    q += controller.command() * kDt;
  }
  EXPECT_EQ(allocations, 0u);
}

// Conflicting hard constraints: the status names the constraint and the command stays safe.
TEST_F(ControllerTest, InfeasibleSpecNamesTheConstraint) {
  task::TaskSpec spec(panda);
  const expr::ScalarExpr z = expr::z(expr::origin(tool));
  spec.add_target("up", z, {.gain = 1.0, .hard = true}, 0.9);
  spec.add_bounds("ceiling", z, -1.0, 0.5, {.gain = 100.0, .hard = true});
  Controller controller(spec);
  Eigen::VectorXd q = model::panda_ready_configuration();
  PandaChecker checker(panda, kDt);
  controller.reset();
  bool named = false;
  for (int step = 0; step < 300; ++step) {
    const Status s = controller.update(q, step * kDt);
    if (s == Status::hard_conflict) {
      const int row = controller.diagnostics().fault_row;
      ASSERT_GE(row, 0);
      const std::string name = spec.rows()[static_cast<std::size_t>(row)].name;
      EXPECT_TRUE(name == "up" || name == "ceiling") << name;
      named = true;
    }
    const Eigen::VectorXd v = controller.command();
    q += v * kDt;
    ASSERT_TRUE(checker.check(q, v).empty());
  }
  EXPECT_TRUE(named);
}

// A NaN input channel: invalid_input naming the input, and a braking command.
TEST_F(ControllerTest, NanInputBrakesAndNamesTheInput) {
  task::TaskSpec spec(panda);
  spec.add_target("position", expr::origin(tool) - expr::input_vector("goal"), {.gain = 2});
  Controller controller(spec);
  const auto goal = controller.input_vector("goal");
  controller.set_input(goal, Vector3(0.5, 0.3, 0.3));
  Eigen::VectorXd q = model::panda_ready_configuration();
  PandaChecker checker(panda, kDt);
  controller.reset();
  for (int step = 0; step < 400; ++step) {
    if (step == 200) controller.set_input(goal, Vector3(std::nan(""), 0, 0));
    const Status s = controller.update(q, step * kDt);
    if (step >= 200) {
      ASSERT_EQ(s, Status::invalid_input);
      EXPECT_EQ(controller.diagnostics().fault_input, "goal");
      EXPECT_EQ(controller.diagnostics().fault_row, -1);
    }
    const Eigen::VectorXd v = controller.command();
    q += v * kDt;
    ASSERT_TRUE(checker.check(q, v).empty()) << step;
  }
  EXPECT_LT(controller.command().norm(), 1e-9);  // braked to rest
}

// A task function that becomes NaN with valid inputs (0·∞ inside the expression): invalid_input
// naming the row, and a braking command.
TEST_F(ControllerTest, NanTaskFunctionBrakesAndNamesTheRow) {
  task::TaskSpec spec(panda);
  const expr::ScalarExpr s = expr::input_scalar("s");
  spec.add_target("height", expr::z(expr::origin(tool)) - 0.5, {.gain = 2});
  spec.add_target("ratio", expr::x(expr::origin(tool)) * (s / s), {.gain = 2});
  Controller controller(spec);
  const auto input = controller.input_scalar("s");
  controller.set_input(input, 1.0);
  Eigen::VectorXd q = model::panda_ready_configuration();
  PandaChecker checker(panda, kDt);
  controller.reset();
  for (int step = 0; step < 400; ++step) {
    if (step == 200) controller.set_input(input, 0.0);  // 0/0
    const Status st = controller.update(q, step * kDt);
    if (step >= 200) {
      ASSERT_EQ(st, Status::invalid_input);
      EXPECT_TRUE(controller.diagnostics().fault_input.empty());
      EXPECT_EQ(spec.rows()[static_cast<std::size_t>(controller.diagnostics().fault_row)].name,
                "ratio");
    }
    const Eigen::VectorXd v = controller.command();
    q += v * kDt;
    ASSERT_TRUE(checker.check(q, v).empty()) << step;
  }
  EXPECT_LT(controller.command().norm(), 1e-9);
}

// Monitors fire once per crossing; switching groups needs no recompilation.
TEST_F(ControllerTest, MonitorsFireOncePerCrossing) {
  task::TaskSpec spec(panda);
  spec.add_group("up");
  spec.add_group("down", false);
  const expr::ScalarExpr z = expr::z(expr::origin(tool));
  spec.add_target("go_up", z, {.gain = 3.0, .group = "up"}, 0.60);
  spec.add_target("go_down", z, {.gain = 3.0, .group = "down"}, 0.40);
  spec.add_monitor("above", z, 0.55, task::Crossing::rising);
  spec.add_monitor("below", z, 0.45, task::Crossing::falling);
  Controller controller(spec);
  const int up = controller.group("up"), down = controller.group("down");
  const int above = controller.monitor("above"), below = controller.monitor("below");
  Eigen::VectorXd q = model::panda_ready_configuration();
  controller.reset();
  int above_count = 0, below_count = 0;
  for (int step = 0; step < 8000; ++step) {
    controller.update(q, step * kDt);
    q += controller.command() * kDt;
    for (const int e : controller.diagnostics().events) {
      if (e == above) {
        ++above_count;
        controller.set_group_active(up, false);
        controller.set_group_active(down, true);
      }
      if (e == below) {
        ++below_count;
        controller.set_group_active(up, true);
        controller.set_group_active(down, false);
      }
    }
  }
  // Up and down twice or more within 8 s (each leg ≈ 1 s), each crossing counted once.
  EXPECT_GE(above_count, 2);
  EXPECT_GE(below_count, 2);
  EXPECT_LE(std::abs(above_count - below_count), 1);
}

TEST_F(ControllerTest, SettingsAreValidated) {
  task::TaskSpec spec(panda);
  spec.add_target("z", expr::z(expr::origin(tool)), {});
  EXPECT_THROW(Controller(spec, {.dt = 0.0}), Error);
  EXPECT_THROW(Controller(spec, {.mu = -1.0}), Error);
  ControllerSettings s;
  s.joint_weights = Eigen::VectorXd::Ones(3);
  EXPECT_THROW(Controller(spec, s), Error);
  EXPECT_THROW(Controller(spec, {.anchor_tolerance = -1e-3}), Error);
}

// A servoed robot (the physics world, a Panda): the robot integrates the commands into q_d, which
// the position limits are checked on, while the measured q lags or leads q_d through the servo.
// Here the measured q is q_d plus a servo error of ±1.5 mrad (more than the 1 mrad margin) at 11–17
// Hz, zero at the start, as the physics world showed at a joint limit; every joint is driven
// against a position limit. The box bounds the controller's own integral of its commands, so q_d
// never leaves [q_min + margin, q_max − margin]; a box on the measured q (anchor_tolerance 0, the
// controller before the commanded position) lets q_d run past the limits by up to 0.5 mrad.
TEST_F(ControllerTest, ServoErrorNearTheLimitsNeverTakesTheCommandBeyondThem) {
  task::TaskSpec spec(panda);
  const Eigen::VectorXd lo = panda.position_lower(), hi = panda.position_upper();
  for (int i = 0; i < 7; ++i) {
    spec.add_target("joint" + std::to_string(i),
                    panda.joint_variables()[static_cast<std::size_t>(i)], {.gain = 20.0},
                    i % 2 == 0 ? lo[i] - 0.2 : hi[i] + 0.2);
  }
  const double margin = ControllerSettings{}.position_margin;
  const auto run = [&](double anchor_tolerance, int& violations, double& worst) {
    Controller controller(spec, {.anchor_tolerance = anchor_tolerance});
    controller.reset();
    PandaChecker checker(panda, kDt);
    Eigen::VectorXd q_d(7), q(7);
    for (int i = 0; i < 7; ++i)
      q_d[i] = i % 2 == 0 ? lo[i] + 0.05 : hi[i] - 0.05;
    violations = 0;
    worst = 0.0;  // the deepest q_d below q_min + margin or above q_max − margin [rad]
    for (int step = 0; step < 2000; ++step) {
      const double t = step * kDt;
      for (int i = 0; i < 7; ++i)
        q[i] = q_d[i] + 1.5e-3 * std::sin(2.0 * M_PI * (11.0 + i) * t);
      ASSERT_EQ(controller.update(q, t), Status::ok) << "step " << step;
      if (anchor_tolerance > 0.0) {
        ASSERT_EQ(controller.diagnostics().anchored_joints, step == 0 ? 7 : 0) << "step " << step;
      }
      const Eigen::VectorXd v = controller.command();
      q_d += v * kDt;
      const std::string violation = checker.check(q_d, v);
      if (!violation.empty()) ++violations;
      for (int i = 0; i < 7; ++i)
        worst = std::max({worst, lo[i] + margin - q_d[i], q_d[i] - (hi[i] - margin)});
    }
  };
  int violations = 0;
  double worst = 0.0;
  run(ControllerSettings{}.anchor_tolerance, violations, worst);
  EXPECT_EQ(violations, 0);
  EXPECT_LE(worst, 1e-9);
  run(0.0, violations, worst);
  EXPECT_GT(violations, 0);
  EXPECT_GT(worst, margin + 2e-4);
}

// The commanded position follows a robot that integrates the commands (to round-off), keeps its
// integral through an offset of the measurement below the tolerance, and re-anchors the joints
// whose measurement moved beyond it (the robot was moved by other means).
TEST_F(ControllerTest, CommandedPositionReanchorsBeyondTheTolerance) {
  task::TaskSpec spec(panda);
  spec.add_target("position", expr::origin(tool) - expr::input_vector("goal"), {.gain = 2.0});
  Controller controller(spec);
  controller.set_input(controller.input_vector("goal"), Vector3(0.5, 0.2, 0.4));
  const double tolerance = ControllerSettings{}.anchor_tolerance;
  Eigen::VectorXd q = model::panda_ready_configuration();
  controller.reset();
  Eigen::VectorXd integral = q;
  for (int step = 0; step < 300; ++step) {
    Eigen::VectorXd measured = q;
    if (step >= 100) measured[2] += 0.5 * tolerance;  // a steady servo error: not re-anchored
    if (step == 200) q[4] += 2.0 * tolerance;         // the robot moved by other means
    if (step >= 200) measured[4] = q[4];
    ASSERT_EQ(controller.update(measured, step * kDt), Status::ok);
    const Diagnostics& d = controller.diagnostics();
    const int expected = step == 0 ? 7 : step == 200 ? 1 : 0;
    ASSERT_EQ(d.anchored_joints, expected) << "step " << step;
    if (step == 200) integral[4] = q[4];
    for (int i = 0; i < 7; ++i) {
      ASSERT_NEAR(d.commanded_position[static_cast<std::size_t>(i)], integral[i], 1e-12)
          << "step " << step << " joint " << i;
    }
    q += controller.command() * kDt;
    integral = q;
  }
}

}  // namespace
}  // namespace baton::control
