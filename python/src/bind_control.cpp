// baton.control: the controller — compile a spec, write inputs, update(q, t), read the command and
// the diagnostics that name the constraint at fault.

#include <memory>

#include "baton/control/controller.hpp"
#include "baton/error.hpp"
#include "common.hpp"

namespace baton::python {

namespace {

using control::Controller;

/// A copy of one cycle's Diagnostics, with the row, constraint and monitors named.
struct Diagnostics {
  control::Status status = control::Status::ok;
  qp::SolveStatus qp_status = qp::SolveStatus::optimal;
  int qp_iterations = 0, qp_solves = 0, fault_row = -1, fault_joint = -1;
  std::string fault_row_name, fault_constraint, fault_input;
  Eigen::VectorXd error, slack, box_lower, box_upper;
  std::vector<bool> row_active, at_limit;
  std::vector<int> events;
  std::vector<std::string> event_names;
  std::int64_t time_ns = 0;
};

Eigen::VectorXd copy_span(std::span<const double> s) {
  return Eigen::Map<const Eigen::VectorXd>(s.data(), static_cast<Eigen::Index>(s.size()));
}

Diagnostics diagnostics_of(const Controller& c) {
  const control::Diagnostics& d = c.diagnostics();
  const task::TaskSpec& spec = c.spec();
  Diagnostics out;
  out.status = d.status;
  out.qp_status = d.qp_status;
  out.qp_iterations = d.qp_iterations;
  out.qp_solves = d.qp_solves;
  out.fault_row = d.fault_row;
  out.fault_joint = d.fault_joint;
  if (d.fault_row >= 0 && d.fault_row < static_cast<int>(spec.rows().size())) {
    const task::Row& row = spec.rows()[static_cast<std::size_t>(d.fault_row)];
    out.fault_row_name = row.name;
    out.fault_constraint = spec.constraints()[static_cast<std::size_t>(row.constraint)].name;
  }
  out.fault_input = std::string(d.fault_input);
  out.error = copy_span(d.error);
  out.slack = copy_span(d.slack);
  out.box_lower = copy_span(d.box_lower);
  out.box_upper = copy_span(d.box_upper);
  out.row_active.assign(d.row_active.begin(), d.row_active.end());
  out.at_limit.assign(d.at_limit.begin(), d.at_limit.end());
  out.events.assign(d.events.begin(), d.events.end());
  for (const int e : d.events)
    out.event_names.push_back(spec.monitors()[static_cast<std::size_t>(e)].name);
  out.time_ns = d.time_ns;
  return out;
}

int group_of(const Controller& c, const py::object& group) {
  if (py::isinstance<py::str>(group)) return c.group(group.cast<std::string>());
  const int g = group.cast<int>();
  if (g < 0 || g >= static_cast<int>(c.spec().groups().size()))
    throw py::index_error("group " + std::to_string(g) + " out of range");
  return g;
}

/// Writes the input channel `name`, whatever its type (a setup-speed convenience: the typed
/// handles of input_scalar() etc. are the fast path).
void set_input_by_name(Controller& c, const std::string& name, const py::object& value) {
  // The types are tried in order; only the lookup of the right type succeeds.
  for (int type = 0; type < 4; ++type) {
    try {
      switch (type) {
        case 0: {
          const auto in = c.input_scalar(name);
          c.set_input(in, value.cast<double>());
          return;
        }
        case 1: {
          const auto in = c.input_vector(name);
          c.set_input(in, to_vector3(value, name.c_str()));
          return;
        }
        case 2: {
          const auto in = c.input_rotation(name);
          c.set_input(in, to_matrix3(value, name.c_str()));
          return;
        }
        default: {
          const auto in = c.input_frame(name);
          c.set_input(in, value.cast<expr::Frame>());
          return;
        }
      }
    } catch (const baton::Error&) {
      if (type == 3) throw;
    }
  }
}

}  // namespace

void bind_control(py::module_& m) {
  m.attr("kMaxInputMagnitude") = control::kMaxInputMagnitude;
  m.attr("kMinDt") = control::kMinDt;
  m.attr("kMaxDt") = control::kMaxDt;

  py::enum_<control::Status>(m, "Status")
      .value("ok", control::Status::ok)
      .value("hard_conflict", control::Status::hard_conflict)
      .value("iteration_limit", control::Status::iteration_limit)
      .value("invalid_input", control::Status::invalid_input)
      .value("numerical_failure", control::Status::numerical_failure);
  m.def("to_string", [](control::Status s) { return std::string(control::to_string(s)); });

  py::class_<control::ControllerSettings>(m, "ControllerSettings")
      .def(py::init([](double dt, double mu, const py::object& joint_weights,
                       double position_margin, const qp::Settings& qp) {
             control::ControllerSettings s;
             s.dt = dt;
             s.mu = mu;
             if (!joint_weights.is_none())
               s.joint_weights = to_vector(joint_weights, "joint_weights", -1);
             s.position_margin = position_margin;
             s.qp = qp;
             return s;
           }),
           py::kw_only(), py::arg("dt") = 1e-3, py::arg("mu") = 1e-3,
           py::arg("joint_weights") = py::none(), py::arg("position_margin") = 1e-3,
           py::arg("qp") = qp::Settings{})
      .def_readwrite("dt", &control::ControllerSettings::dt)
      .def_readwrite("mu", &control::ControllerSettings::mu)
      .def_readwrite("joint_weights", &control::ControllerSettings::joint_weights)
      .def_readwrite("position_margin", &control::ControllerSettings::position_margin)
      .def_readwrite("qp", &control::ControllerSettings::qp);

  py::class_<Diagnostics>(m, "Diagnostics", "A copy of one cycle's diagnostics.")
      .def_readonly("status", &Diagnostics::status)
      .def_readonly("qp_status", &Diagnostics::qp_status)
      .def_readonly("qp_iterations", &Diagnostics::qp_iterations)
      .def_readonly("qp_solves", &Diagnostics::qp_solves)
      .def_readonly("fault_row", &Diagnostics::fault_row)
      .def_readonly("fault_row_name", &Diagnostics::fault_row_name,
                    "The row at fault (\"<constraint>\" or \"<constraint>.<x|y|z>\"), or ''.")
      .def_readonly("fault_constraint", &Diagnostics::fault_constraint,
                    "The constraint at fault, or ''.")
      .def_readonly("fault_input", &Diagnostics::fault_input)
      .def_readonly("fault_joint", &Diagnostics::fault_joint)
      .def_readonly("error", &Diagnostics::error)
      .def_readonly("slack", &Diagnostics::slack)
      .def_readonly("row_active", &Diagnostics::row_active)
      .def_readonly("box_lower", &Diagnostics::box_lower)
      .def_readonly("box_upper", &Diagnostics::box_upper)
      .def_readonly("at_limit", &Diagnostics::at_limit)
      .def_readonly("events", &Diagnostics::events)
      .def_readonly("event_names", &Diagnostics::event_names)
      .def_readonly("time_ns", &Diagnostics::time_ns);

  py::class_<Controller>(m, "Controller", "Compiles a TaskSpec once; update() every cycle.")
      // The controller keeps its own copy of the spec, which shares the robot model.
      .def(py::init<const task::TaskSpec&, const control::ControllerSettings&>(), py::arg("spec"),
           py::arg("settings") = control::ControllerSettings{})
      .def("input_scalar", &Controller::input_scalar, py::arg("name"))
      .def("input_vector", &Controller::input_vector, py::arg("name"))
      .def("input_rotation", &Controller::input_rotation, py::arg("name"))
      .def("input_frame", &Controller::input_frame, py::arg("name"))
      .def("group", &Controller::group, py::arg("name"))
      .def("monitor", &Controller::monitor, py::arg("name"))
      .def("num_joints", &Controller::num_joints)
      .def("qp_iteration_bound", &Controller::qp_iteration_bound)
      .def("max_qp_solves", &Controller::max_qp_solves)
      .def("spec", &Controller::spec, py::return_value_policy::reference_internal)
      .def("reset", py::overload_cast<>(&Controller::reset))
      .def(
          "reset",
          [](Controller& c, const py::object& velocity, const py::object& acceleration) {
            DoubleArray kv, ka;
            c.reset(as_vector(velocity, "velocity", c.num_joints(), kv),
                    as_vector(acceleration, "acceleration", c.num_joints(), ka));
          },
          py::arg("velocity"), py::arg("acceleration"))
      .def(
          "set_input",
          [](Controller& c, expr::Input<double> in, double value) { c.set_input(in, value); },
          py::arg("input"), py::arg("value"))
      .def(
          "set_input",
          [](Controller& c, expr::Input<expr::Vector3> in, const py::object& value) {
            c.set_input(in, to_vector3(value, "value"));
          },
          py::arg("input"), py::arg("value"))
      .def(
          "set_input",
          [](Controller& c, expr::Input<expr::Matrix3> in, const py::object& value) {
            c.set_input(in, to_matrix3(value, "value"));
          },
          py::arg("input"), py::arg("value"))
      .def(
          "set_input",
          [](Controller& c, expr::Input<expr::Frame> in, const expr::Frame& value) {
            c.set_input(in, value);
          },
          py::arg("input"), py::arg("value"))
      .def("set_input", &set_input_by_name, py::arg("name"), py::arg("value"),
           "Writes an input channel by name (any type).")
      .def(
          "set_group_active",
          [](Controller& c, const py::object& group, bool active) {
            c.set_group_active(group_of(c, group), active);
          },
          py::arg("group"), py::arg("active"), "By name or index; effective at the next update().")
      .def(
          "group_active",
          [](const Controller& c, const py::object& group) {
            return c.group_active(group_of(c, group));
          },
          py::arg("group"))
      .def(
          "update",
          [](Controller& c, const py::object& q, double t) {
            DoubleArray keep;
            return c.update(as_vector(q, "q", c.num_joints(), keep), t);
          },
          py::arg("q"), py::arg("t"),
          "One control cycle at joint positions q [rad] and time t [s]; returns the Status.")
      .def(
          "command", [](const Controller& c) { return Eigen::VectorXd(c.command()); },
          "The joint velocity command of the last update [rad/s] (a copy).")
      .def("feature_values",
           [](const Controller& c) { return Eigen::VectorXd(c.feature_values()); })
      .def("feature_velocities",
           [](const Controller& c) { return Eigen::VectorXd(c.feature_velocities()); })
      .def("diagnostics", &diagnostics_of)
      .def(
          "status", [](const Controller& c) { return c.diagnostics().status; },
          "The Status of the last update.");
}

}  // namespace baton::python
