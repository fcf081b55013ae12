// Stable rows, per-row activation, soft inequalities as elastic rows and the warm start by row
// identity, on the kinematic Panda.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "baton/control/controller.hpp"
#include "baton/error.hpp"
#include "support/allocation_counter.hpp"

namespace baton::control {
namespace {

using expr::Vector3;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
constexpr double kDt = 1e-3;

class ControllerRowsTest : public ::testing::Test {
 protected:
  model::RobotModel panda = model::RobotModel::panda(kModels);
  expr::FrameExpr tool = panda.pose("panda_grasp_centre");
  expr::VectorExpr p = expr::origin(tool);

  // A reach towards a goal below and in front of the start, plus `walls` planes the tool must stay
  // above / in front of (soft or hard bounds rows), `near` of them close to the path.
  void add_reach(task::TaskSpec& spec) const {
    spec.add_target("reach", p - expr::constant(Vector3(0.55, -0.15, 0.25)), {.gain = 3.0});
  }
  void add_walls(task::TaskSpec& spec, int walls, int hard_every = 0) const {
    for (int k = 0; k < walls; ++k) {
      const double angle = 0.7 * k;
      const Vector3 normal =
          Vector3(0.3 * std::cos(angle), 0.3 * std::sin(angle), 1.0).normalized();
      const double level = k % 3 == 0 ? 0.28 + 0.01 * (k % 7) : -0.5 - 0.01 * k;  // near or far
      const bool hard = hard_every > 0 && k % hard_every == 0;
      spec.add_bounds("wall" + std::to_string(k), expr::dot(expr::constant(normal), p), level,
                      task::kUnbounded, {.gain = 8.0, .weight = 50.0, .hard = hard});
    }
  }
};

// A row switched off takes no part: the cycle is the spec without it (same command to round-off —
// the spec without walls is evaluated by the plain sweep, the other by the subset evaluation — and
// the same QP iterations), and switching it back on restores it.
TEST_F(ControllerRowsTest, SwitchedOffRowsAreAbsentFromTheQp) {
  task::TaskSpec with(panda);
  add_reach(with);
  add_walls(with, 40);
  task::TaskSpec without(panda);
  add_reach(without);
  Controller a(with);
  Controller b(without);
  for (int k = 0; k < 40; ++k)
    a.set_row_active(a.row("wall" + std::to_string(k)), false);
  EXPECT_FALSE(a.row_switched_on(a.row("wall3")));
  EXPECT_TRUE(a.row_switched_on(a.row("reach.x")));
  Eigen::VectorXd q = model::panda_ready_configuration();
  a.reset();  // leaves the row switches as they are
  b.reset();
  for (int step = 0; step < 300; ++step) {
    ASSERT_EQ(a.update(q, step * kDt), Status::ok);
    ASSERT_EQ(b.update(q, step * kDt), Status::ok);
    for (int i = 0; i < 7; ++i)
      ASSERT_NEAR(a.command()[i], b.command()[i], 1e-12) << "step " << step;
    ASSERT_EQ(a.diagnostics().qp_iterations, b.diagnostics().qp_iterations);
    for (int k = 0; k < 40; ++k)
      ASSERT_EQ(
          a.diagnostics().row_active[static_cast<std::size_t>(a.row("wall" + std::to_string(k)))],
          0);
    q += a.command() * kDt;
  }
  // Switched back on, the near walls act: the tool is held above them.
  for (int k = 0; k < 40; ++k)
    a.set_row_active(a.row("wall" + std::to_string(k)), true);
  ASSERT_EQ(a.update(q, 0.3), Status::ok);
  int taking_part = 0;
  for (std::uint8_t on : a.diagnostics().row_active)
    taking_part += on;
  EXPECT_EQ(taking_part, 43);
}

// set_constraint_active switches every row of a vector constraint; a group switch still applies on
// top of the row switches.
TEST_F(ControllerRowsTest, ConstraintAndGroupSwitchesCombine) {
  task::TaskSpec spec(panda);
  spec.add_group("g");
  spec.add_target("reach", p - expr::constant(Vector3(0.5, 0.0, 0.3)), {.gain = 2.0});
  spec.add_bounds("floor", expr::z(p), 0.2, task::kUnbounded, {.gain = 5.0, .group = "g"});
  Controller c(spec);
  const Eigen::VectorXd q = model::panda_ready_configuration();
  c.reset();
  c.set_constraint_active(c.constraint("reach"), false);
  ASSERT_EQ(c.update(q, 0.0), Status::ok);
  const auto active = [&](const char* row) {
    return c.diagnostics().row_active[static_cast<std::size_t>(c.row(row))] != 0;
  };
  EXPECT_FALSE(active("reach.x"));
  EXPECT_FALSE(active("reach.z"));
  EXPECT_TRUE(active("floor"));
  c.set_group_active(c.group("g"), false);
  c.set_constraint_active(c.constraint("reach"), true);
  ASSERT_EQ(c.update(q, kDt), Status::ok);
  EXPECT_TRUE(active("reach.y"));
  EXPECT_FALSE(active("floor"));
  c.set_group_active(c.group("g"), true);
  c.set_row_active(c.row("floor"), false);
  ASSERT_EQ(c.update(q, 2 * kDt), Status::ok);
  EXPECT_FALSE(active("floor"));
  EXPECT_THROW((void)c.row("nope"), Error);
  c.set_row_active(-1, false);  // ignored
  c.set_row_active(1000, false);
}

// Toggling rows every cycle (a different subset each time, groups too): each cycle's warm-started
// QP (working set by row identity) gives the answer of a cold solve of the same QP, with fewer
// iterations in all, and the cycle allocates nothing. A controller with warm_start off solves
// exactly as cold.
TEST_F(ControllerRowsTest, TogglingRowsEveryCycleKeepsTheWarmStartCorrect) {
  task::TaskSpec spec(panda);
  spec.add_group("extra");
  add_reach(spec);
  add_walls(spec, 60, 10);
  spec.add_bounds("ceiling", expr::z(p), -1.0, 0.6, {.gain = 4.0, .group = "extra"});
  spec.add_bounds("side", expr::y(p), -0.12, 1.0, {.gain = 4.0, .weight = 20.0, .group = "extra"});
  for (const bool warm_start : {true, false}) {
    ControllerSettings settings;
    settings.warm_start = warm_start;
    Controller c(spec, settings);
    qp::Solver reference(c.qp_dimensions());
    std::mt19937 rng(42);
    Eigen::VectorXd q = model::panda_ready_configuration();
    c.reset();
    long iterations = 0, cold_iterations = 0;
    int violated_cycles = 0, compared = 0;
    std::uint64_t allocations = 0;
    for (int step = 0; step < 2000; ++step) {
      for (int k = 0; k < 60; ++k)
        c.set_row_active(c.row("wall" + std::to_string(k)), rng() % 3 != 0);
      if (step % 7 == 0) c.set_group_active(0, rng() % 2 == 0);
      const testing::AllocationCounter counter;
      const Status s = c.update(q, step * kDt);
      allocations += counter.count();
      ASSERT_TRUE(s == Status::ok || s == Status::hard_conflict) << to_string(s);
      const qp::Result& r = c.qp_result();
      if (s == Status::ok && c.diagnostics().qp_solves == 1) {
        const qp::Result& cold = reference.solve(c.qp_problem());
        ASSERT_EQ(cold.status, qp::SolveStatus::optimal);
        for (int i = 0; i < 7; ++i) {
          ASSERT_NEAR(r.x[static_cast<std::size_t>(i)], cold.x[static_cast<std::size_t>(i)], 1e-9)
              << "step " << step;
        }
        if (!warm_start) {
          ASSERT_EQ(r.iterations, cold.iterations);
        }
        iterations += r.iterations + r.elastic_passes;
        cold_iterations += cold.iterations + cold.elastic_passes;
        ++compared;
      }
      for (double v : c.diagnostics().slack) {
        if (v != 0.0) {
          ++violated_cycles;
          break;
        }
      }
      q += c.command() * kDt;
    }
    EXPECT_EQ(allocations, 0u);
    EXPECT_GT(compared, 1500);
    EXPECT_GT(violated_cycles, 100);  // rows do act (the comparison is not trivial)
    if (warm_start) {
      EXPECT_LT(iterations, cold_iterations) << iterations << " vs " << cold_iterations;
    }
  }
}

// A row that takes no part is not evaluated: with every wall switched off a cycle runs exactly the
// instructions of the spec without walls; a group switched off does the same; a row kept out by
// its guard (here an input the application writes, e.g. a bounding distance it computed) costs
// only its guard's value.
TEST_F(ControllerRowsTest, RowsThatTakeNoPartAreNotEvaluated) {
  task::TaskSpec with(panda);
  with.add_group("walls", true);
  add_reach(with);
  for (int k = 0; k < 100; ++k) {
    const Vector3 n = Vector3(0.1 * std::cos(k), 0.1 * std::sin(k), 1.0).normalized();
    const expr::ScalarExpr e = expr::dot(expr::constant(n), p);
    task::ConstraintOptions o{.gain = 8.0, .weight = 50.0, .group = "walls"};
    if (k >= 50) {  // guarded: a row only while the hint is within 5 cm
      o.guard = expr::input_scalar("hint");
      o.guard_threshold = 0.05;
    }
    with.add_bounds("wall" + std::to_string(k), e, k % 2 == 0 ? 0.28 : -0.5, task::kUnbounded, o);
  }
  task::TaskSpec without(panda);
  add_reach(without);
  Controller a(with);
  Controller b(without);
  const auto hint = a.input_scalar("hint");
  a.set_input(hint, 1.0);  // far: the guarded walls take no part
  const Eigen::VectorXd q = model::panda_ready_configuration();
  a.reset();
  b.reset();
  double t = 0.0;
  const auto cycle = [&](Controller& c) {
    const std::uint64_t before = c.instructions_evaluated();
    EXPECT_EQ(c.update(q, t), Status::ok);
    t += kDt;
    return c.instructions_evaluated() - before;
  };
  const auto taking_part = [&] {
    int n = 0;
    for (std::uint8_t on : a.diagnostics().row_active)
      n += on;
    return n;
  };
  const std::uint64_t plain = cycle(b);
  const std::uint64_t guarded_out = cycle(a);
  EXPECT_EQ(taking_part(), 53);
  a.set_input(hint, 0.0);
  const std::uint64_t all_on = cycle(a);
  EXPECT_EQ(taking_part(), 103);
  EXPECT_GE(guarded_out, plain + 50);  // at least one instruction per wall
  EXPECT_GE(all_on, guarded_out + 50);
  a.set_input(hint, 1.0);
  a.set_group_active(a.group("walls"), false);
  EXPECT_EQ(cycle(a), plain);
  EXPECT_EQ(taking_part(), 3);
  a.set_group_active(a.group("walls"), true);
  for (int k = 0; k < 100; ++k)
    a.set_row_active(a.row("wall" + std::to_string(k)), false);
  EXPECT_EQ(cycle(a), plain);
  a.set_row_active(a.row("wall0"), true);
  const std::uint64_t one = cycle(a);
  EXPECT_GT(one, plain);
  EXPECT_LT(one, all_on);
  // A guarded row costs its guard only while the guard keeps it out.
  a.set_row_active(a.row("wall0"), false);
  a.set_row_active(a.row("wall51"), true);  // guarded, the hint far
  const std::uint64_t guarded_far = cycle(a);
  EXPECT_EQ(taking_part(), 3);
  EXPECT_LT(guarded_far, one);
}

// The cycle's selection is kept while nothing is switched and follows every switch at the next
// cycle: a group switched off and on, a row switched off, each after cycles without switches.
TEST_F(ControllerRowsTest, TheSelectionFollowsSwitchesAfterSteadyCycles) {
  task::TaskSpec with(panda);
  with.add_group("walls", true);
  add_reach(with);
  for (int k = 0; k < 10; ++k) {
    const Vector3 n = Vector3(0.1 * std::cos(k), 0.1 * std::sin(k), 1.0).normalized();
    with.add_bounds("wall" + std::to_string(k), expr::dot(expr::constant(n), p), -0.5,
                    task::kUnbounded, {.gain = 8.0, .weight = 50.0, .group = "walls"});
  }
  task::TaskSpec without(panda);
  add_reach(without);
  Controller a(with);
  Controller b(without);
  const Eigen::VectorXd q = model::panda_ready_configuration();
  double t = 0.0;
  const auto cycle = [&](Controller& c) {
    const std::uint64_t before = c.instructions_evaluated();
    EXPECT_EQ(c.update(q, t), Status::ok);
    t += kDt;
    return c.instructions_evaluated() - before;
  };
  const auto taking_part = [&] {
    int n = 0;
    for (std::uint8_t on : a.diagnostics().row_active)
      n += on;
    return n;
  };
  const std::uint64_t plain = cycle(b);
  const std::uint64_t all_on = cycle(a);
  EXPECT_GT(all_on, plain);
  const int walls = a.group("walls");
  for (int round = 0; round < 2; ++round) {
    EXPECT_EQ(cycle(a), all_on);
    EXPECT_EQ(taking_part(), 13);
    a.set_group_active(walls, false);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(cycle(a), plain);
      EXPECT_EQ(taking_part(), 3);
    }
    a.set_group_active(walls, true);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(cycle(a), all_on);
      EXPECT_EQ(taking_part(), 13);
    }
  }
  a.set_row_active(a.row("wall0"), false);
  a.set_group_active(walls, true);  // no change
  for (int k = 0; k < 3; ++k) {
    const std::uint64_t n = cycle(a);
    EXPECT_LT(n, all_on);
    EXPECT_GT(n, plain);
    EXPECT_EQ(taking_part(), 12);
  }
  a.set_row_active(a.row("wall0"), true);
  EXPECT_EQ(cycle(a), all_on);
  EXPECT_EQ(taking_part(), 13);
}

// Row switches between cycles update the kept selection in place (no re-selection): the same
// commands, bitwise, and the same instructions as a controller that selects anew every cycle
// (a group switched off and on again), with rows of a group that is off switched too, a
// measurement row (two outputs) and an angular row whose rotation output another row shares.
TEST_F(ControllerRowsTest, RowSwitchesUpdateTheKeptSelectionInPlace) {
  task::TaskSpec spec(panda);
  spec.add_group("g", true);
  spec.add_group("other", true);
  add_reach(spec);
  add_walls(spec, 30);
  for (int k = 0; k < 6; ++k) {
    spec.add_bounds("grouped" + std::to_string(k), expr::x(p), -1.0, 0.4 + 0.02 * k,
                    {.gain = 5.0, .group = "other"});
  }
  spec.add_measurement("push", expr::z(p), expr::input_scalar("pushed"),
                       {.gain = 0.5, .weight = 0.1});
  spec.add_measurement("twist", expr::rotation(tool), expr::input_vector("omega"),
                       {.gain = 0.2, .weight = 0.01});
  spec.add_monitor("high", expr::z(p), 0.5, task::Crossing::either, "other");
  Controller kept(spec);
  Controller fresh(spec);
  const int n = kept.num_rows();
  const int group = kept.group("g");
  const int other = kept.group("other");
  std::mt19937 rng(3);
  Eigen::VectorXd q = model::panda_ready_configuration();
  std::uint64_t kept_total = 0;
  int switched = 0;
  for (int step = 0; step < 600; ++step) {
    for (int k = 0; k < 4; ++k) {
      const int row = static_cast<int>(rng() % static_cast<unsigned>(n));
      const bool on = rng() % 2 == 0;
      switched += kept.row_switched_on(row) != on ? 1 : 0;
      kept.set_row_active(row, on);
      fresh.set_row_active(row, on);
    }
    if (step % 50 == 25) {
      const bool on = !kept.group_active(other);
      kept.set_group_active(other, on);
      fresh.set_group_active(other, on);
    }
    fresh.set_group_active(group, false);  // forces a re-selection
    fresh.set_group_active(group, true);
    const double pushed = 0.1 * std::sin(0.01 * step);
    kept.set_input(kept.input_scalar("pushed"), pushed);
    fresh.set_input(fresh.input_scalar("pushed"), pushed);
    const Vector3 omega(0.0, 0.05 * pushed, -pushed);
    kept.set_input(kept.input_vector("omega"), omega);
    fresh.set_input(fresh.input_vector("omega"), omega);
    const std::uint64_t a0 = kept.instructions_evaluated(), b0 = fresh.instructions_evaluated();
    ASSERT_EQ(kept.update(q, step * kDt), fresh.update(q, step * kDt));
    ASSERT_EQ(kept.instructions_evaluated() - a0, fresh.instructions_evaluated() - b0)
        << "step " << step;
    kept_total += kept.instructions_evaluated() - a0;
    for (int i = 0; i < 7; ++i)
      ASSERT_EQ(kept.command()[i], fresh.command()[i]) << "step " << step;
    for (int r = 0; r < n; ++r) {
      ASSERT_EQ(kept.diagnostics().row_active[static_cast<std::size_t>(r)],
                fresh.diagnostics().row_active[static_cast<std::size_t>(r)])
          << "step " << step << ", row " << r;
    }
    q += kept.command() * kDt;
  }
  EXPECT_GT(switched, 800);
  EXPECT_GT(kept_total, 0u);
}

// The guarded rows' instructions are kept while no guard changes its verdict, re-selected when
// one does: with guards that move with q and the time (a tool clearance) and guards the test flips
// at random every few cycles, the same commands, row activity and instructions, bitwise, as a
// controller that selects anew every cycle (a group switched off and on), and no allocation.
TEST_F(ControllerRowsTest, GuardVerdictsKeptUntilOneChanges) {
  task::TaskSpec spec(panda);
  spec.add_group("g", true);
  add_reach(spec);
  spec.add_bounds("grouped", expr::x(p), -1.0, 1.0, {.gain = 5.0, .group = "g"});
  for (int k = 0; k < 30; ++k) {
    const double angle = 0.7 * k;
    const Vector3 n = Vector3(0.3 * std::cos(angle), 0.3 * std::sin(angle), 1.0).normalized();
    const expr::ScalarExpr e = expr::dot(expr::constant(n), p);
    const double level = 0.28 + 0.01 * (k % 7);
    task::ConstraintOptions o{.gain = 8.0, .weight = 50.0};
    if (k < 15) {  // within 3 cm of the wall, the wall moving up and down with the time
      o.guard = e - level - 0.1 * expr::sin(4.0 * spec.time());
      o.guard_threshold = 0.03;
    } else {  // the application's verdict
      o.guard = expr::input_scalar("far" + std::to_string(k));
      o.guard_threshold = 0.5;
    }
    spec.add_bounds("wall" + std::to_string(k), e, level, task::kUnbounded, o);
  }
  Controller kept(spec);
  Controller fresh(spec);
  const int group = kept.group("g");
  const int n = kept.num_rows();
  std::mt19937 rng(5);
  Eigen::VectorXd q = model::panda_ready_configuration();
  int changes = 0, guarded_part = 0;
  std::uint64_t allocations = 0;
  std::vector<std::uint8_t> last(static_cast<std::size_t>(n), 0);
  for (int step = 0; step < 1500; ++step) {
    if (step % 3 == 0) {
      for (int k = 15; k < 30; ++k) {
        const double far = rng() % 4 == 0 ? 0.0 : 1.0;
        const std::string name = "far" + std::to_string(k);
        kept.set_input(kept.input_scalar(name), far);
        fresh.set_input(fresh.input_scalar(name), far);
      }
    }
    fresh.set_group_active(group, false);  // forces a re-selection
    fresh.set_group_active(group, true);
    const std::uint64_t a0 = kept.instructions_evaluated(), b0 = fresh.instructions_evaluated();
    const testing::AllocationCounter counter;
    const Status s = kept.update(q, step * kDt);
    allocations += counter.count();
    ASSERT_EQ(s, fresh.update(q, step * kDt));
    ASSERT_EQ(kept.instructions_evaluated() - a0, fresh.instructions_evaluated() - b0)
        << "step " << step;
    for (int i = 0; i < 7; ++i)
      ASSERT_EQ(kept.command()[i], fresh.command()[i]) << "step " << step;
    const auto active = kept.diagnostics().row_active;
    for (int r = 0; r < n; ++r) {
      const auto ri = static_cast<std::size_t>(r);
      ASSERT_EQ(active[ri], fresh.diagnostics().row_active[ri]) << "step " << step << ", row " << r;
      changes += active[ri] != last[ri] ? 1 : 0;
      last[ri] = active[ri];
    }
    for (int k = 0; k < 15; ++k)
      guarded_part += active[static_cast<std::size_t>(kept.row("wall" + std::to_string(k)))];
    q += kept.command() * kDt;
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(changes, 1000);      // the verdicts do change, both kinds
  EXPECT_GT(guarded_part, 500);  // the moving guards let their walls in
}

// A row kept out by its guard gives the answer of the same row switched off, and a row let in the
// answer of the row switched on: guards the test sets at random every cycle against a spec
// without guards whose rows the test switches to the same verdicts, bit for bit. The switched
// controller switches its walls off and on again in index order every time, so that its QP lists
// them in the guarded one's order (another order is another round-off, which the joint limit
// shaper carries over cycles: 1e-8 rad/s by the end in the sanitizer build, docs/control.md).
TEST_F(ControllerRowsTest, GuardedRowsMatchSwitchedRows) {
  task::TaskSpec guarded(panda);
  task::TaskSpec switched(panda);
  add_reach(guarded);
  add_reach(switched);
  for (int k = 0; k < 20; ++k) {
    const double angle = 0.7 * k;
    const Vector3 n = Vector3(0.3 * std::cos(angle), 0.3 * std::sin(angle), 1.0).normalized();
    const expr::ScalarExpr e = expr::dot(expr::constant(n), p);
    const double level = 0.28 + 0.01 * (k % 7);
    const std::string name = "wall" + std::to_string(k);
    task::ConstraintOptions o{.gain = 8.0, .weight = 50.0};
    switched.add_bounds(name, e, level, task::kUnbounded, o);
    o.guard = expr::input_scalar("far" + std::to_string(k));
    o.guard_threshold = 0.5;
    guarded.add_bounds(name, e, level, task::kUnbounded, o);
  }
  Controller a(guarded);
  Controller b(switched);
  std::mt19937 rng(11);
  Eigen::VectorXd q = model::panda_ready_configuration();
  int in = 0;
  for (int step = 0; step < 1500; ++step) {
    if (step % 2 == 0) {
      for (int k = 0; k < 20; ++k)
        b.set_row_active(b.row("wall" + std::to_string(k)), false);
      for (int k = 0; k < 20; ++k) {
        const bool near = rng() % 3 == 0;
        a.set_input(a.input_scalar("far" + std::to_string(k)), near ? 0.0 : 1.0);
        b.set_row_active(b.row("wall" + std::to_string(k)), near);
      }
    }
    ASSERT_EQ(a.update(q, step * kDt), b.update(q, step * kDt));
    for (int i = 0; i < 7; ++i)
      ASSERT_EQ(a.command()[i], b.command()[i]) << "step " << step;
    for (int k = 0; k < 20; ++k) {
      const auto r = static_cast<std::size_t>(a.row("wall" + std::to_string(k)));
      ASSERT_EQ(a.diagnostics().row_active[r], b.diagnostics().row_active[r]) << "step " << step;
      in += a.diagnostics().row_active[r];
    }
    q += a.command() * kDt;
  }
  EXPECT_GT(in, 5000);
}

// A soft bounds row is an elastic row of the QP: the problem keeps the 7 joint variables whatever
// the number of soft inequalities, and the reported slack is the amount by which the velocity
// bound is missed.
TEST_F(ControllerRowsTest, SoftBoundsDoNotGrowTheProblem) {
  task::TaskSpec spec(panda);
  add_reach(spec);
  add_walls(spec, 30);
  Controller c(spec);
  Eigen::VectorXd q = model::panda_ready_configuration();
  c.reset();
  bool violated = false;
  for (int step = 0; step < 1500; ++step) {
    ASSERT_EQ(c.update(q, step * kDt), Status::ok);
    const qp::Result& r = c.qp_result();
    ASSERT_EQ(r.x.size(), 7u);
    for (int k = 0; k < 30; ++k) {
      const auto row = static_cast<std::size_t>(c.row("wall" + std::to_string(k)));
      violated = violated || c.diagnostics().slack[row] != 0.0;
    }
    q += c.command() * kDt;
  }
  EXPECT_TRUE(violated);
}

// The controller owns what it needs: its spec (and the spec's robot model) may go out of scope
// while it runs, with the same commands as a controller whose spec is alive.
TEST(ControllerOwnership, OutlivesItsSpecAndModel) {
  const auto build = [](task::TaskSpec& spec, const model::RobotModel& robot) {
    const expr::VectorExpr p = expr::origin(robot.pose("panda_grasp_centre"));
    spec.add_target("reach", p - expr::input_vector("goal"), {.gain = 2.0});
    spec.add_bounds("floor", expr::z(p), 0.3, task::kUnbounded, {.gain = 5.0, .weight = 10.0});
  };
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  task::TaskSpec alive_spec(panda);
  build(alive_spec, panda);
  Controller alive(alive_spec);
  std::unique_ptr<Controller> orphan;
  {
    auto robot = std::make_shared<const model::RobotModel>(model::RobotModel::panda(kModels));
    auto spec = std::make_unique<task::TaskSpec>(robot);
    build(*spec, *robot);
    orphan = std::make_unique<Controller>(*spec);
    EXPECT_GE(robot.use_count(), 3);  // this scope, the spec, the controller's copy
  }
  EXPECT_EQ(orphan->spec().robot().num_joints(), 7);
  EXPECT_EQ(orphan->spec().rows().size(), 4u);
  orphan->set_input(orphan->input_vector("goal"), Vector3(0.5, 0.1, 0.2));
  alive.set_input(alive.input_vector("goal"), Vector3(0.5, 0.1, 0.2));
  Eigen::VectorXd q = model::panda_ready_configuration();
  orphan->reset();
  alive.reset();
  for (int step = 0; step < 500; ++step) {
    ASSERT_EQ(orphan->update(q, step * kDt), Status::ok);
    ASSERT_EQ(alive.update(q, step * kDt), Status::ok);
    for (int i = 0; i < 7; ++i)
      ASSERT_EQ(orphan->command()[i], alive.command()[i]);
    q += orphan->command() * kDt;
  }
  EXPECT_GT(orphan->command().norm(), 0.0);
  // A moved-from controller's successor keeps working too.
  Controller moved(std::move(*orphan));
  orphan.reset();
  EXPECT_EQ(moved.update(q, 0.5), Status::ok);
}

}  // namespace
}  // namespace baton::control
