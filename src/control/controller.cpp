#include "baton/control/controller.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "baton/control/joint_limits.hpp"
#include "baton/error.hpp"

namespace baton::control {

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::ok:
      return "ok";
    case Status::hard_conflict:
      return "hard constraints conflict";
    case Status::iteration_limit:
      return "QP iteration limit";
    case Status::invalid_input:
      return "invalid input";
    case Status::numerical_failure:
      return "numerical failure";
  }
  return "unknown";
}

namespace {

constexpr double kInf = qp::kUnbounded;
static_assert(task::kUnbounded == qp::kUnbounded, "one unbounded value across task and qp");
// A measured position within this relative distance of the commanded-position integral is the
// same position (round-off of the robot's own integration, FMA or not).
constexpr double kAnchorRoundOff = 1e-12;

}  // namespace

/// Where a row goes in the QP.
enum class Block : std::uint8_t {
  soft,        ///< soft target / measurement: a row of J (eq. 4b with its slack)
  equality,    ///< hard target / measurement: an equality row of A
  inequality,  ///< hard bounds: an inequality row of A
  elastic,     ///< soft bounds: an elastic row of E (a soft inequality, docs/qp.md)
};

/// A compiled row: where its Jacobian, value and measurement come from and where it goes.
struct CompiledRow {
  task::RowForm form = task::RowForm::target;
  Block block = Block::soft;
  int group = -1;
  double gain = 0.0;
  double weight = 0.0;
  double target = 0.0;
  double lower = 0.0, upper = 0.0;
  expr::Output<double> value;            // scalar model/error (if !angular)
  expr::Output<expr::Matrix3> rotation;  // angular model (if angular)
  int axis = 0;
  bool angular = false;
  expr::Output<double> measured;  // measurement rows
  bool guarded = false;           // the constraint has a pre-check
  expr::Output<double> guard;
  double guard_threshold = 0.0;
};

struct CompiledMonitor {
  expr::Output<double> value;
  double threshold = 0.0;
  task::Crossing crossing = task::Crossing::rising;
  int group = -1;
};

class Controller::Impl {
 public:
  Impl(const task::TaskSpec& spec, const ControllerSettings& settings);

  task::TaskSpec spec;  // the controller's own copy (it shares the robot model)
  ControllerSettings settings;
  int nq = 0, nf = 0, nx = 0;
  int time_column = 0;
  std::vector<CompiledRow> rows;  // declared before plan: compile_plan fills them
  std::vector<CompiledMonitor> monitors;
  expr::Plan plan;
  // The outputs this cycle needs (rows taking part without a guard, active monitors), the guards
  // to check and the outputs of the guarded rows whose guards let them take part.
  expr::OutputSet needed, guards, guarded_needed;
  // With guards, the instructions of each, kept with the selection: needed's (run with
  // derivatives), the guards' less needed's (values only) and the passing guarded rows' less
  // needed's (with derivatives), re-selected only when a guard's verdict changes.
  expr::InstructionSet needed_instructions, guard_instructions, guarded_instructions;
  std::vector<int> box_group;
  std::vector<std::uint8_t> group_active;
  // Per-row switches (TaskSpec::rows() order) and the list of rows switched on (any order;
  // on_pos[row] is the row's place in it, −1 when off): a cycle visits only these.
  std::vector<std::uint8_t> row_switch;
  std::vector<std::uint8_t> taking_part;  // this cycle (valid for the rows switched on)
  std::vector<int> on_list, on_pos;
  int num_on = 0;
  // The selection (taking_part, needed) is kept from cycle to cycle until a row or group switch
  // changes it. The guarded rows of the selection (switched on, group active) are checked every
  // cycle; the instructions of those that pass are kept until a verdict changes.
  bool selection_stale = true;
  bool selection_guarded = false;  // the selection has guarded rows
  std::vector<int> guarded_rows;   // the selection's guarded rows (num_guarded of them)
  int num_guarded = 0;
  bool verdicts_stale = true;  // guarded_needed/_instructions to be made from this cycle's guards
  // The rows taking part, in QP order (soft and hard targets and measurements first, then the
  // bounds rows from part_bounds on), rebuilt after any change of the selection or a verdict.
  std::vector<int> part_rows;
  int num_part = 0, part_bounds = 0;
  bool parts_stale = true;
  bool needed_all = false;  // needed holds every output: the plain sweep
  // While the selection is kept (not stale, no guarded row taking part), switching an unguarded
  // row on or off updates it in place: per output, how many rows taking part and active monitors
  // need it (needed holds the outputs with a count > 0, num_needed of them).
  std::vector<int> output_uses;
  int num_needed = 0;
  // The rows that took part in the last cycle (their diagnostics are cleared by the next).
  std::vector<int> cycle_rows;
  int num_cycle_rows = 0;
  JointLimitShaper shaper;
  qp::Solver solver;
  bool cold_start = true;
  int solves = 0;                                         // QP solves in this cycle
  int last_m = 0, last_ne = 0, last_ni = 0, last_me = 0;  // the last problem solved

  // QP buffers, sized for every row being active.
  std::vector<double> J, b, w, wq, lb, ub, A, lA, uA, E, lE, uE, wE;
  std::vector<int> soft_source, general_source, elastic_source;  // QP row → TaskSpec row
  // Warm start by identity: the working-set state of every TaskSpec row and every variable's
  // bound as the last successful solve left them, mapped onto this cycle's QP rows.
  std::vector<qp::Activity> row_state, bound_state;
  qp::WorkingSet initial;
  // State and diagnostics.
  Eigen::VectorXd box_lo, box_hi, command, features, feature_velocity, x_braking;
  // The commanded position q_c: the integral of the commands since the last anchoring to the
  // measured q (NaN: anchor at the next update), and the position the box bounds this cycle.
  Eigen::VectorXd q_commanded, q_box;
  int anchored = 0;
  std::vector<double> error, slack;
  std::vector<std::uint8_t> row_active, at_limit;
  std::vector<double> monitor_previous;
  std::vector<int> events;
  Diagnostics diagnostics;
  // Input validation: the accepted joint positions; per input channel (Plan::inputs() order)
  // whether its last value is out of range, and the channel of each value slot, per type.
  Eigen::VectorXd q_accept_lo, q_accept_hi, q_checked;
  std::vector<std::uint8_t> input_bad;
  int num_bad_inputs = 0;
  std::array<std::vector<int>, 4> input_of_slot;
  std::string_view fault_input;
  int fault_joint = -1;

  void mark_input(int type, int slot, bool valid) noexcept;
  void set_row(int row, bool on) noexcept;
  void use_outputs(const CompiledRow& r, int delta) noexcept;
  void use_output(int slot, int delta) noexcept;
  qp::ProblemView problem_view(int m, int ne, int ni, int me) const noexcept;

  Status update(const Eigen::Ref<const Eigen::VectorXd>& q, double t) noexcept;
  void reset_state() noexcept;

 private:
  void select() noexcept;
  void evaluate() noexcept;
  void list_parts() noexcept;
  void assemble(int& m, int& ne, int& ni, int& me) noexcept;
  const qp::Result& solve(int m, int ne, int ni, int me) noexcept;
  void remember(const qp::Result& result, int ne, int ni, int me) noexcept;
  const qp::Result& resolve_conflict(const qp::Result& first, int m, int& ne, int& ni, int me,
                                     int& fault_row) noexcept;
  void remove_general_row(int k, int& ne, int& ni) noexcept;
  void assemble_box() noexcept;
  void update_monitors() noexcept;
  Status finish(Status status, int fault_row, const qp::Result* result,
                std::chrono::steady_clock::time_point start) noexcept;
  void brake() noexcept;
  void anchor(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  void advance_commanded() noexcept;
  int source_of(const qp::Fault& fault) const noexcept;
};

namespace {

Block block_of(const task::Row& row, bool hard) {
  if (row.form == task::RowForm::bounds) return hard ? Block::inequality : Block::elastic;
  return hard ? Block::equality : Block::soft;
}

expr::Plan compile_plan(const task::TaskSpec& spec, std::vector<CompiledRow>& rows,
                        std::vector<CompiledMonitor>& monitors) {
  std::vector<expr::ScalarExpr> columns = spec.joints();
  for (const auto& f : spec.features())
    columns.push_back(f.variable);
  columns.push_back(spec.time());
  expr::PlanBuilder builder(columns);
  for (const task::Row& row : spec.rows()) {
    const task::Constraint& c = spec.constraints()[static_cast<std::size_t>(row.constraint)];
    CompiledRow r;
    r.form = row.form;
    r.block = block_of(row, c.options.hard);
    r.group = c.group;
    r.gain = c.options.gain;
    r.weight = c.options.weight;
    r.target = row.target;
    r.lower = row.lower;
    r.upper = row.upper;
    if (const auto* s = std::get_if<expr::ScalarExpr>(&row.expression)) {
      r.value = builder.add(*s);
    } else {
      const auto& a = std::get<task::AngularComponent>(row.expression);
      r.angular = true;
      r.axis = a.axis;
      r.rotation = builder.add(a.rotation);
    }
    if (row.form == task::RowForm::measurement) r.measured = builder.add(row.measured);
    if (c.options.guard) {
      r.guarded = true;
      r.guard = builder.add(*c.options.guard);
      r.guard_threshold = c.options.guard_threshold;
    }
    rows.push_back(r);
  }
  for (const task::Monitor& m : spec.monitors()) {
    monitors.push_back({builder.add(m.expression), m.threshold, m.crossing, m.group});
  }
  return builder.compile();
}

JointLimitSet limit_set(const model::RobotModel& robot) {
  return {robot.position_lower(), robot.position_upper(), robot.velocity_limits(),
          robot.acceleration_limits(), robot.jerk_limits()};
}

qp::Dimensions dimensions(const task::TaskSpec& spec, int nx) {
  int soft = 0, general = 0, elastic = 0;
  for (const task::Row& row : spec.rows()) {
    switch (
        block_of(row, spec.constraints()[static_cast<std::size_t>(row.constraint)].options.hard)) {
      case Block::soft:
        ++soft;
        break;
      case Block::equality:
      case Block::inequality:
        ++general;
        break;
      case Block::elastic:
        ++elastic;
        break;
    }
  }
  return {nx, soft, general, elastic};
}

JointLimitShaper make_shaper(const task::TaskSpec& spec, const ControllerSettings& settings) {
  if (!(settings.dt >= kMinDt && settings.dt <= kMaxDt)) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "controller: dt must be in [%g, %g] s (got %g)", kMinDt, kMaxDt,
                  settings.dt);
    throw Error(buf);
  }
  return JointLimitShaper(limit_set(spec.robot()), settings.dt,
                          JointLimitOptions{settings.position_margin});
}

}  // namespace

Controller::Impl::Impl(const task::TaskSpec& s, const ControllerSettings& st)
    : spec(s),
      settings(st),
      nq(s.robot().num_joints()),
      nf(static_cast<int>(s.features().size())),
      nx(nq + nf),
      time_column(nq + nf),
      plan(compile_plan(s, rows, monitors)),
      shaper(make_shaper(s, st)),
      solver(dimensions(s, nx), st.qp) {
  if (!(settings.mu >= 0.0 && settings.mu <= task::kMaxWeight)) {
    throw Error("controller: mu must be in [0, 1e9]");
  }
  if (!(settings.anchor_tolerance >= 0.0 && std::isfinite(settings.anchor_tolerance))) {
    throw Error("controller: anchor_tolerance must be finite and >= 0");
  }
  if (settings.joint_weights.size() == 0) settings.joint_weights = Eigen::VectorXd::Ones(nq);
  if (settings.joint_weights.size() != nq) {
    throw Error("controller: joint_weights needs " + std::to_string(nq) + " entries (got " +
                std::to_string(settings.joint_weights.size()) + ")");
  }
  for (int i = 0; i < nq; ++i) {
    const double wi = settings.joint_weights[i];
    if (!(wi >= 0.0 && wi <= task::kMaxWeight)) {
      throw Error("controller: joint_weights[" + std::to_string(i) + "] must be in [0, 1e9]");
    }
  }
  needed = plan.output_set();
  guards = plan.output_set();
  guarded_needed = plan.output_set();
  needed_instructions = plan.instruction_set();
  guard_instructions = plan.instruction_set();
  guarded_instructions = plan.instruction_set();
  output_uses.assign(static_cast<std::size_t>(plan.num_outputs()), 0);
  const qp::Dimensions dims = solver.dimensions();
  const auto nxs = static_cast<std::size_t>(nx);
  const auto ms = static_cast<std::size_t>(dims.m_soft_max);
  const auto mg = static_cast<std::size_t>(dims.m_general_max);
  const auto me = static_cast<std::size_t>(dims.m_elastic_max);
  J.assign(ms * nxs, 0.0);
  b.assign(ms, 0.0);
  w.assign(ms, 0.0);
  soft_source.assign(ms, -1);
  A.assign(mg * nxs, 0.0);
  lA.assign(mg, 0.0);
  uA.assign(mg, 0.0);
  general_source.assign(mg, -1);
  E.assign(me * nxs, 0.0);
  lE.assign(me, 0.0);
  uE.assign(me, 0.0);
  wE.assign(me, 0.0);
  elastic_source.assign(me, -1);
  wq.assign(nxs, 1.0);
  for (int i = 0; i < nq; ++i)
    wq[static_cast<std::size_t>(i)] = settings.joint_weights[i];
  for (int i = 0; i < nf; ++i) {
    wq[static_cast<std::size_t>(nq + i)] = s.features()[static_cast<std::size_t>(i)].weight;
  }
  lb.assign(nxs, 0.0);
  ub.assign(nxs, 0.0);
  box_group.clear();
  for (const auto& box : s.joint_boxes())
    box_group.push_back(box.group);
  group_active.resize(s.groups().size());
  const std::size_t nr = rows.size();
  row_switch.assign(nr, 0);
  taking_part.assign(nr, 0);
  on_list.assign(nr, -1);
  on_pos.assign(nr, -1);
  guarded_rows.assign(nr, -1);
  part_rows.assign(nr, -1);
  for (std::size_t i = 0; i < nr; ++i)
    set_row(static_cast<int>(i), true);  // every row starts switched on
  cycle_rows.assign(nr, -1);
  row_state.assign(nr, qp::Activity::inactive);
  bound_state.assign(nxs, qp::Activity::inactive);
  initial = solver.make_working_set();
  box_lo = Eigen::VectorXd::Zero(nq);
  box_hi = Eigen::VectorXd::Zero(nq);
  command = Eigen::VectorXd::Zero(nq);
  x_braking = Eigen::VectorXd::Zero(nq);
  q_commanded = Eigen::VectorXd::Zero(nq);
  q_box = Eigen::VectorXd::Zero(nq);
  features = Eigen::VectorXd::Zero(nf);
  feature_velocity = Eigen::VectorXd::Zero(nf);
  error.assign(nr, 0.0);
  slack.assign(nr, 0.0);
  row_active.assign(nr, 0);
  at_limit.assign(static_cast<std::size_t>(nq), 0);
  monitor_previous.assign(monitors.size(), 0.0);
  events.reserve(monitors.size());
  q_accept_lo.resize(nq);
  q_accept_hi.resize(nq);
  q_checked = Eigen::VectorXd::Zero(nq);
  for (int i = 0; i < nq; ++i) {
    const double lo = s.robot().position_lower()[i], hi = s.robot().position_upper()[i];
    const double range_slack =
        std::isfinite(hi - lo) ? std::max(kMinJointRangeSlack, hi - lo) : 0.0;
    q_accept_lo[i] = std::isfinite(lo) ? lo - range_slack : -kMaxInputMagnitude;
    q_accept_hi[i] = std::isfinite(hi) ? hi + range_slack : kMaxInputMagnitude;
  }
  const auto inputs = plan.inputs();
  input_bad.assign(inputs.size(), 0);
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    auto& slots = input_of_slot[static_cast<std::size_t>(inputs[k].type)];
    const auto slot = static_cast<std::size_t>(inputs[k].value);
    if (slots.size() <= slot) slots.resize(slot + 1, -1);
    slots[slot] = static_cast<int>(k);
  }
  reset_state();
}

void Controller::Impl::mark_input(int type, int slot, bool valid) noexcept {
  const auto& slots = input_of_slot[static_cast<std::size_t>(type)];
  if (slot < 0 || static_cast<std::size_t>(slot) >= slots.size()) return;
  const int k = slots[static_cast<std::size_t>(slot)];
  if (k < 0) return;
  const auto bad = static_cast<std::uint8_t>(valid ? 0 : 1);
  std::uint8_t& flag = input_bad[static_cast<std::size_t>(k)];
  if (flag == bad) return;
  num_bad_inputs += valid ? -1 : 1;
  flag = bad;
}

// O(1): appends to the list of rows switched on, or swaps the row out of it.
void Controller::Impl::set_row(int row, bool on) noexcept {
  if (row < 0 || static_cast<std::size_t>(row) >= rows.size()) return;
  const auto r = static_cast<std::size_t>(row);
  if ((row_switch[r] != 0) == on) return;
  row_switch[r] = on ? 1 : 0;
  parts_stale = true;
  const CompiledRow& cr = rows[r];
  if (selection_stale || selection_guarded || cr.guarded) {
    selection_stale = true;  // selected anew by the next cycle
  } else if (cr.group < 0 || group_active[static_cast<std::size_t>(cr.group)] != 0) {
    // The kept selection, updated in place.
    taking_part[r] = on ? 1 : 0;
    use_outputs(cr, on ? 1 : -1);
    needed_all = num_needed == plan.num_outputs();
  } else {
    taking_part[r] = 0;  // its group is off: no part, nothing needed
  }
  auto& list_size = num_on;
  if (on) {
    on_pos[r] = list_size;
    on_list[static_cast<std::size_t>(list_size++)] = row;
  } else {
    const int pos = on_pos[r];
    const int last = on_list[static_cast<std::size_t>(--list_size)];
    on_list[static_cast<std::size_t>(pos)] = last;
    on_pos[static_cast<std::size_t>(last)] = pos;
    on_pos[r] = -1;
  }
}

void Controller::Impl::use_output(int slot, int delta) noexcept {
  int& uses = output_uses[static_cast<std::size_t>(slot)];
  const bool was = uses > 0;
  uses += delta;
  const bool is = uses > 0;
  if (was == is) return;
  needed.set(expr::Output<double>{slot}, is);
  num_needed += is ? 1 : -1;
}

// The outputs a row taking part needs: its value (or rotation) and its measurement.
void Controller::Impl::use_outputs(const CompiledRow& r, int delta) noexcept {
  use_output(r.angular ? r.rotation.slot : r.value.slot, delta);
  if (r.form == task::RowForm::measurement) use_output(r.measured.slot, delta);
}

void Controller::Impl::reset_state() noexcept {
  for (std::size_t g = 0; g < group_active.size(); ++g) {
    group_active[g] = spec.groups()[g].initially_active ? 1 : 0;
  }
  selection_stale = true;
  std::fill(row_state.begin(), row_state.end(), qp::Activity::inactive);
  std::fill(bound_state.begin(), bound_state.end(), qp::Activity::inactive);
  for (int i = 0; i < nf; ++i)
    features[i] = spec.features()[static_cast<std::size_t>(i)].initial;
  feature_velocity.setZero();
  command.setZero();
  q_commanded.setConstant(std::numeric_limits<double>::quiet_NaN());
  std::fill(monitor_previous.begin(), monitor_previous.end(),
            std::numeric_limits<double>::quiet_NaN());
  cold_start = true;
}

int Controller::Impl::source_of(const qp::Fault& fault) const noexcept {
  if (fault.row < 0) return -1;
  const auto r = static_cast<std::size_t>(fault.row);
  switch (fault.field) {
    case qp::Field::J:
    case qp::Field::b:
    case qp::Field::w:
      return r < soft_source.size() ? soft_source[r] : -1;
    case qp::Field::A:
    case qp::Field::lA:
    case qp::Field::uA:
      return r < general_source.size() ? general_source[r] : -1;
    case qp::Field::E:
    case qp::Field::lE:
    case qp::Field::uE:
    case qp::Field::wE:
      return r < elastic_source.size() ? elastic_source[r] : -1;
    default:
      return -1;
  }
}

void Controller::Impl::brake() noexcept {
  // The point of the box nearest to rest: decelerates as hard as the limits allow.
  for (int i = 0; i < nq; ++i)
    x_braking[i] = std::clamp(0.0, box_lo[i], box_hi[i]);
  shaper.commit(x_braking);
  command = shaper.previous_velocity();
  advance_commanded();
  feature_velocity.setZero();
  cold_start = true;
}

void Controller::Impl::anchor(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  // The box bounds the position the robot integrates the commands into (docs/control.md, "The
  // commanded position"): the controller's own integral, re-anchored to the measured q where they
  // differ by more than the tolerance (or after a reset: NaN). A measurement within round-off of
  // the integral is the integral (a robot that measures its commanded position, e.g. the
  // kinematic simulation): taken as it is, so that both agree bit for bit.
  const double tolerance = settings.anchor_tolerance;
  for (int i = 0; i < nq; ++i) {
    const double qi = q[i];
    if (!std::isfinite(qi)) {
      q_box[i] = qi;  // the box brakes the joint (an invalid measurement)
      continue;
    }
    const double gap = std::abs(q_commanded[i] - qi);
    if (!(gap <= tolerance)) ++anchored;  // (NaN after a reset)
    if (!(gap <= tolerance) || gap <= kAnchorRoundOff * (1.0 + std::abs(qi))) q_commanded[i] = qi;
    q_box[i] = q_commanded[i];
  }
}

void Controller::Impl::advance_commanded() noexcept {
  for (int i = 0; i < nq; ++i)
    q_commanded[i] += command[i] * settings.dt;
}

// Selects anew after a row or group switch: which rows take part (switched on, group active;
// a guarded row's part is decided each cycle by evaluate()), the outputs they and the active
// monitors need, and, with guarded rows, the instructions of those outputs and of the guards.
void Controller::Impl::select() noexcept {
  std::fill(output_uses.begin(), output_uses.end(), 0);
  num_needed = 0;
  selection_stale = false;
  parts_stale = true;
  guards.clear();
  needed.clear();
  num_guarded = 0;
  for (int k = 0; k < num_on; ++k) {
    const int row = on_list[static_cast<std::size_t>(k)];
    const auto i = static_cast<std::size_t>(row);
    const CompiledRow& r = rows[i];
    const bool group_on = r.group < 0 || group_active[static_cast<std::size_t>(r.group)] != 0;
    taking_part[i] = group_on && !r.guarded ? 1 : 0;
    if (!group_on) continue;
    if (r.guarded) {
      guards.insert(r.guard);
      guarded_rows[static_cast<std::size_t>(num_guarded++)] = row;
    } else {
      use_outputs(r, 1);
    }
  }
  for (const CompiledMonitor& mon : monitors) {
    if (mon.group < 0 || group_active[static_cast<std::size_t>(mon.group)] != 0) {
      use_output(mon.value.slot, 1);
    }
  }
  selection_guarded = num_guarded > 0;
  // Everything needed (a spec with nothing switched off): the plain sweep, without the subset's
  // selection (bitwise the same values and Jacobians).
  needed_all = !selection_guarded && num_needed == plan.num_outputs();
  if (selection_guarded) {
    plan.select(needed, needed_instructions);
    plan.select(guards, guard_instructions);
    guard_instructions.subtract(needed_instructions);
    verdicts_stale = true;
  }
}

// Evaluates what this cycle needs and nothing else (Plan::evaluate(OutputSet): only the
// instructions the outputs depend on). Without guards: the values and Jacobians of the rows taking
// part and of the active monitors, the selection kept from cycle to cycle (a row switch updates it
// in place, set_row). With guards, three passes that run no instruction twice with derivatives:
// (1) the unguarded rows and the monitors; (2) the guards' values, less what (1) ran; (3) the
// guarded rows whose guard is at or below its threshold, less what (1) ran. The instructions of
// each pass are kept with the selection, those of (3) until a guard's verdict changes: a guarded
// row kept out costs its guard's own instructions only, and no selection work.
void Controller::Impl::evaluate() noexcept {
  if (selection_stale) select();
  if (!selection_guarded) {
    if (needed_all) {
      plan.evaluate();
    } else {
      plan.evaluate(needed);
    }
    return;
  }
  plan.evaluate(needed_instructions, needed);
  plan.evaluate_values(guard_instructions);
  bool changed = verdicts_stale;
  verdicts_stale = false;
  for (int k = 0; k < num_guarded; ++k) {
    const auto i = static_cast<std::size_t>(guarded_rows[static_cast<std::size_t>(k)]);
    const CompiledRow& r = rows[i];
    const auto pass = static_cast<std::uint8_t>(plan.value(r.guard) <= r.guard_threshold ? 1 : 0);
    changed = changed || taking_part[i] != pass;
    taking_part[i] = pass;
  }
  if (changed) {
    parts_stale = true;
    guarded_needed.clear();
    for (int k = 0; k < num_guarded; ++k) {
      const auto i = static_cast<std::size_t>(guarded_rows[static_cast<std::size_t>(k)]);
      if (taking_part[i] == 0) continue;
      const CompiledRow& r = rows[i];
      if (r.angular) {
        guarded_needed.insert(r.rotation);
      } else {
        guarded_needed.insert(r.value);
      }
      if (r.form == task::RowForm::measurement) guarded_needed.insert(r.measured);
    }
    plan.select(guarded_needed, guarded_instructions);
    guarded_instructions.subtract(needed_instructions);
  }
  plan.evaluate(guarded_instructions, guarded_needed);
}

// The rows taking part in QP order: those that are not bounds rows first, then the bounds rows,
// each in the order of the list of rows switched on.
void Controller::Impl::list_parts() noexcept {
  parts_stale = false;
  num_part = 0;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) part_bounds = num_part;
    for (int k = 0; k < num_on; ++k) {
      const int row = on_list[static_cast<std::size_t>(k)];
      const auto i = static_cast<std::size_t>(row);
      if (taking_part[i] == 0) continue;
      if ((rows[i].form == task::RowForm::bounds) != (pass == 1)) continue;
      part_rows[static_cast<std::size_t>(num_part++)] = row;
    }
  }
}

// Evaluates the task functions of the rows taking part and assembles eq. 4 into the QP buffers:
// soft target and measurement rows into J, b, w; hard equalities first, then the hard
// inequalities (bounds rows), into A, lA, uA; soft bounds rows into the elastic rows E, lE, uE,
// wE. Only the rows taking part are visited (the list kept by list_parts()). Non-finite values
// are left for the QP's input check, which names the row.
void Controller::Impl::assemble(int& m, int& ne, int& ni, int& me) noexcept {
  const auto nxs = static_cast<std::size_t>(nx);
  // Writes the row's Jacobian w.r.t. joints and features into dst; returns ∂e/∂t.
  const auto jacobian_row = [&](double* dst, const CompiledRow& r) {
    if (r.angular) {
      const auto jac = plan.jacobian(r.rotation);
      for (int c = 0; c < nx; ++c)
        dst[c] = jac(r.axis, c);
      return jac(r.axis, time_column);
    }
    const auto jac = plan.jacobian(r.value);
    for (int c = 0; c < nx; ++c)
      dst[c] = jac(0, c);
    return jac(0, time_column);
  };

  if (parts_stale) list_parts();
  m = 0;
  me = 0;
  int general = 0;
  num_cycle_rows = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const int first = pass == 0 ? 0 : part_bounds, last = pass == 0 ? part_bounds : num_part;
    for (int k = first; k < last; ++k) {
      const int row = part_rows[static_cast<std::size_t>(k)];
      const auto i = static_cast<std::size_t>(row);
      const CompiledRow& r = rows[i];
      const bool bounds = pass == 1;
      row_active[i] = 1;
      cycle_rows[static_cast<std::size_t>(num_cycle_rows++)] = row;
      if (!bounds) {
        // e → target (eq. 3) or model/measurement (eq. 11–12).
        const bool measurement = r.form == task::RowForm::measurement;
        const double e = measurement ? plan.value(r.measured) : plan.value(r.value);
        const bool equality = r.block == Block::equality;
        double* dst = equality ? &A[static_cast<std::size_t>(general) * nxs]
                               : &J[static_cast<std::size_t>(m) * nxs];
        const double dedt = jacobian_row(dst, r);
        const double rhs = measurement ? -r.gain * e - dedt : -r.gain * (e - r.target) - dedt;
        error[i] = e;
        if (equality) {
          lA[static_cast<std::size_t>(general)] = rhs;
          uA[static_cast<std::size_t>(general)] = rhs;
          general_source[static_cast<std::size_t>(general++)] = row;
        } else {
          b[static_cast<std::size_t>(m)] = rhs;
          w[static_cast<std::size_t>(m)] = r.weight;
          soft_source[static_cast<std::size_t>(m++)] = row;
        }
        continue;
      }
      // lower ≤ e ≤ upper: −k (e − lower) ≤ J q̇ + ∂e/∂t ≤ −k (e − upper); hard as a general
      // row, soft as an elastic row (its slack in the objective with the row's weight).
      const double e = plan.value(r.value);
      error[i] = e;
      const bool elastic = r.block == Block::elastic;
      const auto at = static_cast<std::size_t>(elastic ? me : general);
      double* dst = elastic ? &E[at * nxs] : &A[at * nxs];
      const double dedt = jacobian_row(dst, r);
      const double lo = std::isinf(r.lower) ? -kInf : -r.gain * (e - r.lower) - dedt;
      const double hi = std::isinf(r.upper) ? kInf : -r.gain * (e - r.upper) - dedt;
      if (elastic) {
        lE[at] = lo;
        uE[at] = hi;
        wE[at] = r.weight;
        elastic_source[static_cast<std::size_t>(me++)] = row;
      } else {
        lA[at] = lo;
        uA[at] = hi;
        general_source[static_cast<std::size_t>(general++)] = row;
      }
    }
    if (pass == 0) ne = general;
  }
  ni = general - ne;
}

// The velocity box of the QP: the joint-limit box, narrowed by the active joint boxes (clipped
// into it, so that position safety and the robot's checks always win); the features' own bounds.
void Controller::Impl::assemble_box() noexcept {
  for (int i = 0; i < nq; ++i) {
    double lo = box_lo[i], hi = box_hi[i];
    for (std::size_t k = 0; k < box_group.size(); ++k) {
      const int g = box_group[k];
      if (g >= 0 && group_active[static_cast<std::size_t>(g)] == 0) continue;
      const auto& box = spec.joint_boxes()[k];
      lo = std::clamp(std::max(lo, box.lower[i]), box_lo[i], box_hi[i]);
      hi = std::clamp(std::min(hi, box.upper[i]), lo, box_hi[i]);
    }
    lb[static_cast<std::size_t>(i)] = lo;
    ub[static_cast<std::size_t>(i)] = hi;
  }
  for (int i = 0; i < nf; ++i) {
    const auto& f = spec.features()[static_cast<std::size_t>(i)];
    lb[static_cast<std::size_t>(nq + i)] = f.velocity_lower;
    ub[static_cast<std::size_t>(nq + i)] = f.velocity_upper;
  }
}

void Controller::Impl::update_monitors() noexcept {
  for (std::size_t k = 0; k < monitors.size(); ++k) {
    const CompiledMonitor& mon = monitors[k];
    if (mon.group >= 0 && group_active[static_cast<std::size_t>(mon.group)] == 0) {
      monitor_previous[k] = std::numeric_limits<double>::quiet_NaN();  // disarmed
      continue;
    }
    const double value = plan.value(mon.value);
    const double previous = monitor_previous[k];
    monitor_previous[k] = value;
    if (std::isnan(previous) || !std::isfinite(value)) continue;  // (re-)arming
    const bool was_above = previous >= mon.threshold;
    const bool is_above = value >= mon.threshold;
    const bool rising = !was_above && is_above;
    const bool falling = was_above && !is_above;
    if ((mon.crossing == task::Crossing::rising && rising) ||
        (mon.crossing == task::Crossing::falling && falling) ||
        (mon.crossing == task::Crossing::either && (rising || falling))) {
      events.push_back(static_cast<int>(k));
    }
  }
}

// The assembled QP with m soft rows, ne equalities, ni inequalities and me elastic rows.
qp::ProblemView Controller::Impl::problem_view(int m, int ne, int ni, int me) const noexcept {
  const auto nxs = static_cast<std::size_t>(nx);
  const auto ms = static_cast<std::size_t>(m), mg = static_cast<std::size_t>(ne + ni);
  const auto mes = static_cast<std::size_t>(me);
  return {nx,
          m,
          ne,
          ni,
          {J.data(), ms * nxs},
          {b.data(), ms},
          {w.data(), ms},
          {wq.data(), nxs},
          settings.mu,
          {lb.data(), nxs},
          {ub.data(), nxs},
          {A.data(), mg * nxs},
          {lA.data(), mg},
          {uA.data(), mg},
          me,
          {E.data(), mes * nxs},
          {lE.data(), mes},
          {uE.data(), mes},
          {wE.data(), mes}};
}

// One solve of this cycle's QP: cold after a reset or a failure, else warm from the working set
// of the rows taking part, by identity (a row switched off keeps its state for when it returns).
const qp::Result& Controller::Impl::solve(int m, int ne, int ni, int me) noexcept {
  const qp::ProblemView problem = problem_view(m, ne, ni, me);
  ++solves;
  last_m = m;
  last_ne = ne;
  last_ni = ni;
  last_me = me;
  if (cold_start || !settings.warm_start) return solver.solve(problem);
  for (int i = 0; i < nx; ++i)
    initial.bounds[static_cast<std::size_t>(i)] = bound_state[static_cast<std::size_t>(i)];
  for (int k = 0; k < ne + ni; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    initial.rows[ks] = row_state[static_cast<std::size_t>(general_source[ks])];
  }
  for (int k = 0; k < me; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    initial.elastic[ks] = row_state[static_cast<std::size_t>(elastic_source[ks])];
  }
  return solver.solve(problem, initial);
}

// Keeps the working set of a successful solve by row identity.
void Controller::Impl::remember(const qp::Result& result, int ne, int ni, int me) noexcept {
  for (int i = 0; i < nx; ++i)
    bound_state[static_cast<std::size_t>(i)] =
        result.working_set.bounds[static_cast<std::size_t>(i)];
  for (int k = 0; k < ne + ni; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    row_state[static_cast<std::size_t>(general_source[ks])] = result.working_set.rows[ks];
  }
  for (int k = 0; k < me; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    row_state[static_cast<std::size_t>(elastic_source[ks])] = result.working_set.elastic[ks];
  }
}

// Removes general row k from A, lA, uA, keeping the equalities first.
void Controller::Impl::remove_general_row(int k, int& ne, int& ni) noexcept {
  const auto nxs = static_cast<std::size_t>(nx);
  const int last = ne + ni - 1;
  for (int r = k; r < last; ++r) {
    const auto dst = static_cast<std::size_t>(r), src = dst + 1;
    std::copy_n(&A[src * nxs], nxs, &A[dst * nxs]);
    lA[dst] = lA[src];
    uA[dst] = uA[src];
    general_source[dst] = general_source[src];
  }
  if (k < ne) {
    --ne;
  } else {
    --ni;
  }
}

// Hard rows that conflict with the joint-limit box or with each other are relaxed, in this order,
// re-solving after each step: (1) a row that no velocity inside the box can satisfy on its own
// (an interval test, exact for one row) is moved to the nearest side of what the box allows, so
// the robot still does its utmost for it (e.g. decelerates as hard as the limits allow towards a
// bound it approaches too fast); (2) the row the QP names as conflicting is given up, at most
// kMaxConflictDrops times; (3) if the QP then still finds a conflict (or blames the box), all hard
// rows are given up (the QP's own answer). At most kMaxQpSolves solves in all. The box itself —
// position, velocity, acceleration and jerk safety — is never relaxed. Soft rows (elastic ones
// included) never conflict.
const qp::Result& Controller::Impl::resolve_conflict(const qp::Result& first, int m, int& ne,
                                                     int& ni, int me, int& fault_row) noexcept {
  const auto nxs = static_cast<std::size_t>(nx);
  const auto blame = [&](int row) {
    if (fault_row < 0) fault_row = row;
  };
  cold_start = true;  // the relaxed problems are solved cold
  for (int k = 0; k < ne + ni; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const double* a = &A[kk * nxs];
    double lo = 0.0, hi = 0.0;
    for (std::size_t c = 0; c < nxs; ++c) {
      if (a[c] == 0.0) continue;
      lo += a[c] * (a[c] > 0.0 ? lb[c] : ub[c]);
      hi += a[c] * (a[c] > 0.0 ? ub[c] : lb[c]);
    }
    const double tol = 1e-9 * (1.0 + std::abs(lo) + std::abs(hi));
    const bool equality = k < ne;
    if (hi < lA[kk] - tol) {
      blame(general_source[kk]);
      lA[kk] = hi - tol;
      if (equality) uA[kk] = lA[kk];
    } else if (lo > uA[kk] + tol) {
      blame(general_source[kk]);
      uA[kk] = lo + tol;
      if (equality) lA[kk] = uA[kk];
    }
  }
  const qp::Result* result = &first;
  if (fault_row >= 0) {
    result = &solve(m, ne, ni, me);
    if (result->status != qp::SolveStatus::infeasible) return *result;
  }
  for (int drop = 0; drop < kMaxConflictDrops; ++drop) {
    const int named = source_of(result->fault);
    if (named < 0) break;  // the QP blames the box: its answer drops all hard rows
    blame(named);
    for (int k = 0; k < ne + ni; ++k) {
      if (general_source[static_cast<std::size_t>(k)] == named) {
        remove_general_row(k, ne, ni);
        break;
      }
    }
    result = &solve(m, ne, ni, me);
    if (result->status != qp::SolveStatus::infeasible) return *result;
  }
  blame(source_of(result->fault));
  return *result;
}

Status Controller::Impl::update(const Eigen::Ref<const Eigen::VectorXd>& q, double t) noexcept {
  const auto start = std::chrono::steady_clock::now();
  events.clear();
  for (int k = 0; k < num_cycle_rows; ++k) {
    const auto i = static_cast<std::size_t>(cycle_rows[static_cast<std::size_t>(k)]);
    row_active[i] = 0;
    slack[i] = 0.0;
  }
  num_cycle_rows = 0;
  anchored = 0;
  fault_input = {};
  fault_joint = -1;
  solves = 0;
  if (q.size() != nq) {
    fault_input = "q";
    return finish(Status::invalid_input, -1, nullptr, start);
  }

  // Positions that cannot be meant are treated as missing (NaN): the box brakes those joints.
  for (int i = 0; i < nq; ++i) {
    const bool valid = q[i] >= q_accept_lo[i] && q[i] <= q_accept_hi[i];
    q_checked[i] = valid ? q[i] : std::numeric_limits<double>::quiet_NaN();
    if (!valid && fault_joint < 0) fault_joint = i;
  }
  // The joint-limit box first: it also gives the braking command if anything below fails.
  anchor(q_checked);
  const BoxStatus box_status = shaper.compute_box(q_box, box_lo, box_hi);
  if (box_status == BoxStatus::invalid_measurement) fault_input = "q";
  if (fault_input.empty() && !(std::abs(t) <= kMaxInputMagnitude)) fault_input = "t";
  if (fault_input.empty() && num_bad_inputs > 0) {
    const auto inputs = plan.inputs();
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      if (input_bad[k] != 0) {
        fault_input = inputs[k].name;
        break;
      }
    }
  }
  if (!fault_input.empty()) {
    brake();
    return finish(Status::invalid_input, -1, nullptr, start);
  }

  for (int i = 0; i < nq; ++i)
    plan.set_variable(i, q[i]);
  for (int i = 0; i < nf; ++i)
    plan.set_variable(nq + i, features[i]);
  plan.set_variable(time_column, t);
  evaluate();

  int m = 0, ne = 0, ni = 0, me = 0;
  assemble(m, ne, ni, me);
  assemble_box();

  const qp::Result* result = &solve(m, ne, ni, me);
  cold_start = false;

  Status status = Status::ok;
  int fault_row = -1;
  if (result->status == qp::SolveStatus::infeasible) {
    // Hard constraints conflict: relax hard rows, never the joint-limit box, and name the first
    // row relaxed (docs/control.md, "Hard conflicts").
    status = Status::hard_conflict;
    result = &resolve_conflict(*result, m, ne, ni, me, fault_row);
  } else if (result->status == qp::SolveStatus::optimal) {
    remember(*result, ne, ni, me);
  }
  switch (result->status) {
    case qp::SolveStatus::optimal:
    case qp::SolveStatus::infeasible:
      break;
    case qp::SolveStatus::iteration_limit:
      if (status == Status::ok) status = Status::iteration_limit;
      cold_start = true;
      break;
    case qp::SolveStatus::invalid_input:
      brake();
      return finish(Status::invalid_input, source_of(result->fault), result, start);
    case qp::SolveStatus::numerical_failure:
      brake();
      return finish(Status::numerical_failure, source_of(result->fault), result, start);
  }
  const auto ms = static_cast<std::size_t>(m), mg = static_cast<std::size_t>(ne + ni);
  // Slacks of the rows that took part (for bounds rows: how far the velocity bound is missed).
  for (std::size_t k = 0; k < ms; ++k) {
    slack[static_cast<std::size_t>(soft_source[k])] = result->soft_residual[k];
  }
  for (std::size_t k = 0; k < mg; ++k) {
    const double value = result->row_value[k];
    slack[static_cast<std::size_t>(general_source[k])] =
        std::max(lA[k] - value, 0.0) - std::max(value - uA[k], 0.0);
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(me); ++k) {
    slack[static_cast<std::size_t>(elastic_source[k])] = result->elastic_slack[k];
  }

  for (int i = 0; i < nq; ++i)
    x_braking[i] = result->x[static_cast<std::size_t>(i)];
  shaper.commit(x_braking);
  command = shaper.previous_velocity();
  advance_commanded();
  for (int i = 0; i < nf; ++i) {
    feature_velocity[i] = result->x[static_cast<std::size_t>(nq + i)];
    features[i] += feature_velocity[i] * settings.dt;
  }
  update_monitors();
  return finish(status, fault_row, result, start);
}

Status Controller::Impl::finish(Status status, int fault_row, const qp::Result* result,
                                std::chrono::steady_clock::time_point start) noexcept {
  for (int i = 0; i < nq; ++i) {
    const double v = command[i];
    at_limit[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(
        (v <= box_lo[i] + 1e-12 ? 1 : 0) | (v >= box_hi[i] - 1e-12 ? 2 : 0));
  }
  Diagnostics& d = diagnostics;
  d.status = status;
  d.qp_status = result ? result->status : qp::SolveStatus::optimal;
  d.qp_iterations = result ? result->iterations : 0;
  d.qp_solves = solves;
  d.fault_row = fault_row;
  d.fault_input = fault_input;
  d.fault_joint = fault_joint;
  d.error = error;
  d.slack = slack;
  d.row_active = row_active;
  d.box_lower = {box_lo.data(), static_cast<std::size_t>(nq)};
  d.box_upper = {box_hi.data(), static_cast<std::size_t>(nq)};
  d.at_limit = at_limit;
  d.commanded_position = {q_box.data(), static_cast<std::size_t>(nq)};
  d.anchored_joints = anchored;
  d.events = {events.data(), events.size()};
  d.time_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start)
          .count();
  return status;
}

// ---------------------------------------------------------------------------------------------

Controller::Controller(const task::TaskSpec& spec, const ControllerSettings& settings)
    : impl_(std::make_unique<Impl>(spec, settings)) {}
Controller::~Controller() = default;
Controller::Controller(Controller&&) noexcept = default;
Controller& Controller::operator=(Controller&&) noexcept = default;

expr::Input<double> Controller::input_scalar(std::string_view name) const {
  return impl_->plan.input_scalar(name);
}
expr::Input<expr::Vector3> Controller::input_vector(std::string_view name) const {
  return impl_->plan.input_vector(name);
}
expr::Input<expr::Matrix3> Controller::input_rotation(std::string_view name) const {
  return impl_->plan.input_rotation(name);
}
expr::Input<expr::Frame> Controller::input_frame(std::string_view name) const {
  return impl_->plan.input_frame(name);
}
int Controller::group(std::string_view name) const {
  return impl_->spec.group_index(name);
}
int Controller::monitor(std::string_view name) const {
  return impl_->spec.monitor_index(name);
}
int Controller::num_joints() const noexcept {
  return impl_->nq;
}
int Controller::qp_iteration_bound() const noexcept {
  return impl_->solver.iteration_bound();
}
int Controller::row(std::string_view name) const {
  const auto& rows = impl_->spec.rows();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].name == name) return static_cast<int>(i);
  }
  throw Error("no row '" + std::string(name) + "' in the specification");
}
int Controller::constraint(std::string_view name) const {
  return impl_->spec.constraint_index(name);
}
int Controller::num_rows() const noexcept {
  return static_cast<int>(impl_->rows.size());
}
int Controller::max_qp_solves() const noexcept {
  return kMaxQpSolves;
}
const task::TaskSpec& Controller::spec() const noexcept {
  return impl_->spec;
}

void Controller::reset() noexcept {
  impl_->shaper.reset();
  impl_->reset_state();
}
void Controller::reset(const Eigen::Ref<const Eigen::VectorXd>& velocity,
                       const Eigen::Ref<const Eigen::VectorXd>& acceleration) noexcept {
  impl_->shaper.reset(velocity, acceleration);
  impl_->reset_state();
  if (velocity.size() == impl_->nq) impl_->command = impl_->shaper.previous_velocity();
}

namespace {
bool within(double v, double limit) noexcept {
  return std::abs(v) <= limit;  // false for NaN and ±inf
}
bool valid_vector(const expr::Vector3& v) noexcept {
  return within(v.x(), kMaxInputMagnitude) && within(v.y(), kMaxInputMagnitude) &&
         within(v.z(), kMaxInputMagnitude);
}
bool valid_rotation(const expr::Matrix3& R) noexcept {
  bool ok = true;
  for (int k = 0; k < 9; ++k)
    ok = ok && within(R.data()[k], kMaxRotationEntry);
  return ok;
}
}  // namespace

void Controller::set_input(expr::Input<double> input, double value) noexcept {
  impl_->mark_input(0, input.slot, within(value, kMaxInputMagnitude));
  impl_->plan.set_input(input, value);
}
void Controller::set_input(expr::Input<expr::Vector3> input, const expr::Vector3& value) noexcept {
  impl_->mark_input(1, input.slot, valid_vector(value));
  impl_->plan.set_input(input, value);
}
void Controller::set_input(expr::Input<expr::Matrix3> input, const expr::Matrix3& value) noexcept {
  impl_->mark_input(2, input.slot, valid_rotation(value));
  impl_->plan.set_input(input, value);
}
void Controller::set_input(expr::Input<expr::Frame> input, const expr::Frame& value) noexcept {
  impl_->mark_input(3, input.slot, valid_vector(value.p) && valid_rotation(value.R));
  impl_->plan.set_input(input, value);
}

void Controller::set_group_active(int group, bool active) noexcept {
  if (group < 0 || static_cast<std::size_t>(group) >= impl_->group_active.size()) return;
  auto& flag = impl_->group_active[static_cast<std::size_t>(group)];
  if ((flag != 0) == active) return;
  flag = active ? 1 : 0;
  impl_->selection_stale = true;
}
bool Controller::group_active(int group) const noexcept {
  if (group < 0 || static_cast<std::size_t>(group) >= impl_->group_active.size()) return false;
  return impl_->group_active[static_cast<std::size_t>(group)] != 0;
}
void Controller::set_row_active(int row, bool active) noexcept {
  impl_->set_row(row, active);
}
bool Controller::row_switched_on(int row) const noexcept {
  if (row < 0 || static_cast<std::size_t>(row) >= impl_->row_switch.size()) return false;
  return impl_->row_switch[static_cast<std::size_t>(row)] != 0;
}
void Controller::set_constraint_active(int constraint, bool active) noexcept {
  const auto& constraints = impl_->spec.constraints();
  if (constraint < 0 || static_cast<std::size_t>(constraint) >= constraints.size()) return;
  const task::Constraint& c = constraints[static_cast<std::size_t>(constraint)];
  for (int r = c.first_row; r < c.first_row + c.num_rows; ++r)
    impl_->set_row(r, active);
}

Status Controller::update(const Eigen::Ref<const Eigen::VectorXd>& q, double t) noexcept {
  return impl_->update(q, t);
}
const Eigen::VectorXd& Controller::command() const noexcept {
  return impl_->command;
}
const Eigen::VectorXd& Controller::feature_values() const noexcept {
  return impl_->features;
}
const Eigen::VectorXd& Controller::feature_velocities() const noexcept {
  return impl_->feature_velocity;
}
const Diagnostics& Controller::diagnostics() const noexcept {
  return impl_->diagnostics;
}
const qp::Result& Controller::qp_result() const noexcept {
  return impl_->solver.result();
}
qp::ProblemView Controller::qp_problem() const noexcept {
  const Impl& i = *impl_;
  return i.problem_view(i.last_m, i.last_ne, i.last_ni, i.last_me);
}
const qp::Dimensions& Controller::qp_dimensions() const noexcept {
  return impl_->solver.dimensions();
}
std::uint64_t Controller::instructions_evaluated() const noexcept {
  return impl_->plan.instructions_executed();
}

}  // namespace baton::control
