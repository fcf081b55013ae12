#include "baton/task/task_spec.hpp"

#include <cmath>
#include <cstdio>
#include <functional>

#include "baton/error.hpp"
#include "baton/expr/plan.hpp"

namespace baton::task {
namespace {

const char* kAxisNames[3] = {"x", "y", "z"};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void check_options(const std::string& name, const ConstraintOptions& options) {
  if (!(options.gain >= 0.0 && options.gain <= kMaxGain)) {
    throw Error("constraint '" + name + "': gain must be in [0, " + number(kMaxGain) +
                "] 1/s (got " + number(options.gain) + ")");
  }
  if (!options.hard && !(options.weight > 0.0 && options.weight <= kMaxWeight)) {
    throw Error("constraint '" + name + "': weight must be in (0, " + number(kMaxWeight) +
                "] (got " + number(options.weight) + ")");
  }
  if (options.guard && !(std::abs(options.guard_threshold) <= kMaxValue)) {
    throw Error("constraint '" + name + "': guard threshold must be finite with magnitude <= " +
                number(kMaxValue) + " (got " + number(options.guard_threshold) + ")");
  }
}

/// A value that must be finite with |v| ≤ kMaxValue (or, if `infinite_ok`, ±inf).
void check_value(const std::string& owner, const char* what, double v, bool infinite_ok = false) {
  if (infinite_ok && std::isinf(v)) return;
  if (!(std::abs(v) <= kMaxValue)) {
    throw Error(owner + ": " + what + " must be " + (infinite_ok ? "±inf or " : "") +
                "finite with magnitude <= " + number(kMaxValue) + " (got " + number(v) + ")");
  }
}

}  // namespace

namespace {
void check_columns(const TaskSpec& spec, const Row& row);
}  // namespace

TaskSpec::TaskSpec(std::shared_ptr<const model::RobotModel> robot)
    : robot_(std::move(robot)), time_(expr::variable("time", expr::VariableKind::time)) {
  if (!robot_) throw Error("a task specification needs a robot model (got none)");
}

TaskSpec::TaskSpec(const model::RobotModel& robot)
    : TaskSpec(std::make_shared<const model::RobotModel>(robot)) {}

void TaskSpec::check_new_name(const std::string& name) const {
  if (name.empty()) throw Error("a constraint, monitor or group needs a name");
  for (const auto& c : constraints_) {
    if (c.name == name) throw Error("constraint '" + name + "' is defined twice");
  }
  for (const auto& m : monitors_) {
    if (m.name == name) throw Error("monitor '" + name + "' is defined twice");
  }
  for (const auto& b : joint_boxes_) {
    if (b.name == name) throw Error("joint box '" + name + "' is defined twice");
  }
}

void TaskSpec::add_group(std::string name, bool initially_active) {
  if (name.empty()) throw Error("a group needs a name");
  for (const auto& g : groups_) {
    if (g.name == name) throw Error("group '" + name + "' is defined twice");
  }
  groups_.push_back({std::move(name), initially_active});
}

int TaskSpec::resolve_group(const std::string& owner, const std::string& group) const {
  if (group.empty()) return -1;
  for (std::size_t i = 0; i < groups_.size(); ++i) {
    if (groups_[i].name == group) return static_cast<int>(i);
  }
  throw Error("'" + owner + "': unknown group '" + group + "' (declare it with add_group first)");
}

expr::ScalarExpr TaskSpec::add_feature(std::string name, double weight, double velocity_lower,
                                       double velocity_upper, double initial) {
  if (name.empty()) throw Error("a feature variable needs a name");
  for (const auto& f : features_) {
    if (f.name == name) throw Error("feature '" + name + "' is defined twice");
  }
  if (!(weight > 0.0 && weight <= kMaxWeight)) {
    throw Error("feature '" + name + "': weight must be in (0, " + number(kMaxWeight) + "] (got " +
                number(weight) + ")");
  }
  if (std::isnan(velocity_lower) || std::isnan(velocity_upper) || velocity_lower > velocity_upper ||
      velocity_lower > 0.0 || velocity_upper < 0.0) {
    throw Error("feature '" + name +
                "': velocity bounds must satisfy lower <= 0 <= upper (a feature must be able to "
                "stand still)");
  }
  check_value("feature '" + name + "'", "lower velocity bound", velocity_lower, true);
  check_value("feature '" + name + "'", "upper velocity bound", velocity_upper, true);
  check_value("feature '" + name + "'", "initial value", initial);
  Feature f;
  f.name = name;
  f.variable = expr::variable(name, expr::VariableKind::feature);
  f.weight = weight;
  f.velocity_lower = velocity_lower;
  f.velocity_upper = velocity_upper;
  f.initial = initial;
  features_.push_back(f);
  return f.variable;
}

Constraint TaskSpec::make_constraint(std::string name, RowForm form,
                                     const ConstraintOptions& options) const {
  check_new_name(name);
  check_options(name, options);
  if (options.guard) {
    Row probe;
    probe.name = name + " (guard)";
    probe.expression = *options.guard;
    check_columns(*this, probe);
  }
  Constraint c;
  c.group = resolve_group(name, options.group);
  c.name = std::move(name);
  c.form = form;
  c.options = options;
  c.first_row = static_cast<int>(rows_.size());
  return c;
}

// Strong guarantee: everything that can throw (checks, allocation) happens before the spec
// changes; the pushes after the reservations cannot throw.
void TaskSpec::commit(Constraint c, std::vector<Row> rows) {
  constraints_.reserve(constraints_.size() + 1);
  rows_.reserve(rows_.size() + rows.size());
  const int index = static_cast<int>(constraints_.size());
  c.num_rows = static_cast<int>(rows.size());
  for (Row& row : rows) {
    row.constraint = index;
    rows_.push_back(std::move(row));
  }
  constraints_.push_back(std::move(c));
}

namespace {

// Compiles the row's expressions against the spec's columns, so that an expression that depends
// on a variable the controller will not solve for is reported with the constraint's name now.
void check_columns(const TaskSpec& spec, const Row& row) {
  std::vector<expr::ScalarExpr> columns = spec.joints();
  for (const auto& f : spec.features())
    columns.push_back(f.variable);
  columns.push_back(spec.time());
  expr::PlanBuilder builder(columns);
  if (const auto* s = std::get_if<expr::ScalarExpr>(&row.expression)) {
    builder.add(*s);
  } else {
    builder.add(std::get<AngularComponent>(row.expression).rotation);
  }
  if (row.form == RowForm::measurement) builder.add(row.measured);
  try {
    (void)builder.compile();
  } catch (const Error& e) {
    throw Error("constraint row '" + row.name + "': " + e.message());
  }
}

}  // namespace

void TaskSpec::add_target(std::string name, const expr::ScalarExpr& e,
                          const ConstraintOptions& options, double target) {
  check_value("constraint '" + name + "'", "target", target);
  Constraint c = make_constraint(std::move(name), RowForm::target, options);
  Row row;
  row.name = c.name;
  row.form = RowForm::target;
  row.expression = e;
  row.target = target;
  check_columns(*this, row);
  std::vector<Row> rows;
  rows.push_back(std::move(row));
  commit(std::move(c), std::move(rows));
}

void TaskSpec::add_target(std::string name, const expr::VectorExpr& e,
                          const ConstraintOptions& options, std::array<bool, 3> components) {
  if (!components[0] && !components[1] && !components[2]) {
    throw Error("constraint '" + name + "': no component selected");
  }
  Constraint c = make_constraint(std::move(name), RowForm::target, options);
  std::vector<Row> rows;
  for (int i = 0; i < 3; ++i) {
    if (!components[static_cast<std::size_t>(i)]) continue;
    Row row;
    row.name = c.name + "." + kAxisNames[i];
    row.form = RowForm::target;
    row.expression = expr::coord(e, i);
    if (rows.empty()) check_columns(*this, row);
    rows.push_back(std::move(row));
  }
  commit(std::move(c), std::move(rows));
}

void TaskSpec::add_bounds(std::string name, const expr::ScalarExpr& e, double lower, double upper,
                          const ConstraintOptions& options) {
  if (std::isnan(lower) || std::isnan(upper) || lower > upper ||
      (std::isinf(lower) && std::isinf(upper))) {
    throw Error("constraint '" + name +
                "': bounds must satisfy lower <= upper with at least one finite side");
  }
  check_value("constraint '" + name + "'", "lower bound", lower, true);
  check_value("constraint '" + name + "'", "upper bound", upper, true);
  Constraint c = make_constraint(std::move(name), RowForm::bounds, options);
  Row row;
  row.name = c.name;
  row.form = RowForm::bounds;
  row.expression = e;
  row.lower = lower;
  row.upper = upper;
  check_columns(*this, row);
  std::vector<Row> rows;
  rows.push_back(std::move(row));
  commit(std::move(c), std::move(rows));
}

void TaskSpec::add_measurement(std::string name, const expr::ScalarExpr& model,
                               const expr::ScalarExpr& measured, const ConstraintOptions& options) {
  Constraint c = make_constraint(std::move(name), RowForm::measurement, options);
  Row row;
  row.name = c.name;
  row.form = RowForm::measurement;
  row.expression = model;
  row.measured = measured;
  check_columns(*this, row);
  std::vector<Row> rows;
  rows.push_back(std::move(row));
  commit(std::move(c), std::move(rows));
}

void TaskSpec::add_measurement(std::string name, const expr::VectorExpr& model,
                               const expr::VectorExpr& measured, const ConstraintOptions& options) {
  add_measurement_rows(std::move(name), measured, options,
                       [&](int i) -> ModelSource { return expr::coord(model, i); });
}

void TaskSpec::add_measurement(std::string name, const expr::RotationExpr& model,
                               const expr::VectorExpr& measured, const ConstraintOptions& options) {
  add_measurement_rows(std::move(name), measured, options, [&](int i) -> ModelSource {
    return AngularComponent{model, i};
  });
}

void TaskSpec::add_measurement_rows(std::string name, const expr::VectorExpr& measured,
                                    const ConstraintOptions& options,
                                    const std::function<ModelSource(int)>& model_row) {
  Constraint c = make_constraint(std::move(name), RowForm::measurement, options);
  std::vector<Row> rows;
  for (int i = 0; i < 3; ++i) {
    Row row;
    row.name = c.name + "." + kAxisNames[i];
    row.form = RowForm::measurement;
    row.expression = model_row(i);
    row.measured = expr::coord(measured, i);
    if (i == 0) check_columns(*this, row);
    rows.push_back(std::move(row));
  }
  commit(std::move(c), std::move(rows));
}

void TaskSpec::add_joint_box(std::string name, const Eigen::VectorXd& lower,
                             const Eigen::VectorXd& upper, std::string group) {
  check_new_name(name);
  const auto n = static_cast<Eigen::Index>(robot_->num_joints());
  if (lower.size() != n || upper.size() != n) {
    throw Error("joint box '" + name + "': bounds need " + std::to_string(n) + " entries (got " +
                std::to_string(lower.size()) + " and " + std::to_string(upper.size()) + ")");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] > upper[i] || lower[i] > 0.0 ||
        upper[i] < 0.0) {
      throw Error("joint box '" + name + "': joint " + std::to_string(i) +
                  " needs lower <= 0 <= upper (the joint must be able to stand still)");
    }
    const std::string owner = "joint box '" + name + "', joint " + std::to_string(i);
    check_value(owner, "lower bound", lower[i], true);
    check_value(owner, "upper bound", upper[i], true);
  }
  JointBox box;
  box.group = resolve_group(name, group);
  box.name = std::move(name);
  box.lower = lower;
  box.upper = upper;
  joint_boxes_.push_back(std::move(box));
}

void TaskSpec::add_monitor(std::string name, const expr::ScalarExpr& expression, double threshold,
                           Crossing crossing, std::string group) {
  check_new_name(name);
  check_value("monitor '" + name + "'", "threshold", threshold);
  Monitor m;
  m.group = resolve_group(name, group);
  m.name = std::move(name);
  m.expression = expression;
  m.threshold = threshold;
  m.crossing = crossing;
  Row probe;
  probe.name = m.name;
  probe.expression = expression;
  check_columns(*this, probe);
  monitors_.push_back(std::move(m));
}

int TaskSpec::group_index(std::string_view name) const {
  for (std::size_t i = 0; i < groups_.size(); ++i) {
    if (groups_[i].name == name) return static_cast<int>(i);
  }
  throw Error("no group '" + std::string(name) + "' in the specification");
}

int TaskSpec::constraint_index(std::string_view name) const {
  for (std::size_t i = 0; i < constraints_.size(); ++i) {
    if (constraints_[i].name == name) return static_cast<int>(i);
  }
  throw Error("no constraint '" + std::string(name) + "' in the specification");
}

int TaskSpec::monitor_index(std::string_view name) const {
  for (std::size_t i = 0; i < monitors_.size(); ++i) {
    if (monitors_[i].name == name) return static_cast<int>(i);
  }
  throw Error("no monitor '" + std::string(name) + "' in the specification");
}

}  // namespace baton::task
