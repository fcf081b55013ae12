// baton.task: task specifications with every constraint form, features, monitors and groups.

#include <memory>

#include "baton/task/task_spec.hpp"
#include "common.hpp"

namespace baton::python {

namespace {

using task::ConstraintOptions;
using task::TaskSpec;

ConstraintOptions options_from_dict(const py::dict& d) {
  ConstraintOptions o;
  for (const auto& [key, value] : d) {
    const std::string k = py::str(key);
    if (k == "gain")
      o.gain = value.cast<double>();
    else if (k == "weight")
      o.weight = value.cast<double>();
    else if (k == "hard")
      o.hard = value.cast<bool>();
    else if (k == "group")
      o.group = value.cast<std::string>();
    else
      throw py::value_error("options: unknown key '" + k +
                            "' (the keys are gain, weight, hard, group)");
  }
  return o;
}

}  // namespace

void bind_task(py::module_& m) {
  m.attr("kUnbounded") = task::kUnbounded;
  m.attr("kMaxGain") = task::kMaxGain;
  m.attr("kMaxWeight") = task::kMaxWeight;
  m.attr("kMaxValue") = task::kMaxValue;

  py::class_<ConstraintOptions>(m, "ConstraintOptions",
                                "gain k [1/s], slack weight, hard (no slack), group.")
      .def(py::init([](double gain, double weight, bool hard, std::string group) {
             return ConstraintOptions{gain, weight, hard, std::move(group)};
           }),
           py::kw_only(), py::arg("gain") = 1.0, py::arg("weight") = 1.0, py::arg("hard") = false,
           py::arg("group") = "")
      .def(py::init(&options_from_dict), py::arg("options"))
      .def_readwrite("gain", &ConstraintOptions::gain)
      .def_readwrite("weight", &ConstraintOptions::weight)
      .def_readwrite("hard", &ConstraintOptions::hard)
      .def_readwrite("group", &ConstraintOptions::group);
  py::implicitly_convertible<py::dict, ConstraintOptions>();

  py::enum_<task::RowForm>(m, "RowForm")
      .value("target", task::RowForm::target)
      .value("bounds", task::RowForm::bounds)
      .value("measurement", task::RowForm::measurement);
  py::enum_<task::Crossing>(m, "Crossing")
      .value("rising", task::Crossing::rising)
      .value("falling", task::Crossing::falling)
      .value("either", task::Crossing::either);

  py::class_<task::Row>(m, "Row", "One scalar row of a constraint.")
      .def_readonly("name", &task::Row::name)
      .def_readonly("constraint", &task::Row::constraint)
      .def_readonly("form", &task::Row::form)
      .def_readonly("target", &task::Row::target)
      .def_readonly("lower", &task::Row::lower)
      .def_readonly("upper", &task::Row::upper);
  py::class_<task::Constraint>(m, "Constraint")
      .def_readonly("name", &task::Constraint::name)
      .def_readonly("form", &task::Constraint::form)
      .def_readonly("options", &task::Constraint::options)
      .def_readonly("group", &task::Constraint::group)
      .def_readonly("first_row", &task::Constraint::first_row)
      .def_readonly("num_rows", &task::Constraint::num_rows);
  py::class_<task::Feature>(m, "Feature")
      .def_readonly("name", &task::Feature::name)
      .def_readonly("variable", &task::Feature::variable)
      .def_readonly("weight", &task::Feature::weight)
      .def_readonly("velocity_lower", &task::Feature::velocity_lower)
      .def_readonly("velocity_upper", &task::Feature::velocity_upper)
      .def_readonly("initial", &task::Feature::initial);
  py::class_<task::Monitor>(m, "Monitor")
      .def_readonly("name", &task::Monitor::name)
      .def_readonly("expression", &task::Monitor::expression)
      .def_readonly("threshold", &task::Monitor::threshold)
      .def_readonly("crossing", &task::Monitor::crossing)
      .def_readonly("group", &task::Monitor::group);
  py::class_<task::Group>(m, "Group")
      .def_readonly("name", &task::Group::name)
      .def_readonly("initially_active", &task::Group::initially_active);
  py::class_<task::JointBox>(m, "JointBox")
      .def_readonly("name", &task::JointBox::name)
      .def_readonly("lower", &task::JointBox::lower)
      .def_readonly("upper", &task::JointBox::upper)
      .def_readonly("group", &task::JointBox::group);

  using S = const expr::ScalarExpr&;
  using V = const expr::VectorExpr&;
  const ConstraintOptions defaults{};
  py::class_<TaskSpec, std::shared_ptr<TaskSpec>>(
      m, "TaskSpec", "Named constraints on expressions of the joints, features and time.")
      // The spec points into the robot: the robot lives at least as long as the spec.
      .def(py::init<const model::RobotModel&>(), py::arg("robot"), py::keep_alive<1, 2>())
      .def("robot", &TaskSpec::robot, py::return_value_policy::reference_internal)
      .def("time", &TaskSpec::time, "The time variable t [s].")
      .def("joints", &TaskSpec::joints, py::return_value_policy::copy)
      .def("add_group", &TaskSpec::add_group, py::arg("name"), py::arg("initially_active") = true)
      .def("add_feature", &TaskSpec::add_feature, py::arg("name"), py::arg("weight") = 1.0,
           py::arg("velocity_lower") = -task::kUnbounded,
           py::arg("velocity_upper") = task::kUnbounded, py::arg("initial") = 0.0)
      .def(
          "add_target",
          [](TaskSpec& s, std::string name, S e, const ConstraintOptions& o, double target) {
            s.add_target(std::move(name), e, o, target);
          },
          py::arg("name"), py::arg("e"), py::arg("options") = defaults, py::arg("target") = 0.0,
          "e → target with first-order dynamics (eq. 1–3).")
      .def(
          "add_target",
          [](TaskSpec& s, std::string name, V e, const ConstraintOptions& o,
             std::array<bool, 3> components) { s.add_target(std::move(name), e, o, components); },
          py::arg("name"), py::arg("e"), py::arg("options") = defaults,
          py::arg("components") = std::array<bool, 3>{true, true, true},
          "A vector e → 0, one row per selected component.")
      .def("add_bounds", &TaskSpec::add_bounds, py::arg("name"), py::arg("e"), py::arg("lower"),
           py::arg("upper"), py::arg("options") = defaults, "lower ≤ e ≤ upper.")
      .def(
          "add_measurement",
          [](TaskSpec& s, std::string name, S model, S measured, const ConstraintOptions& o) {
            s.add_measurement(std::move(name), model, measured, o);
          },
          py::arg("name"), py::arg("model"), py::arg("measured"), py::arg("options") = defaults,
          "Model/measurement (eq. 11): J_model q̇ = −k · measured.")
      .def(
          "add_measurement",
          [](TaskSpec& s, std::string name, V model, V measured, const ConstraintOptions& o) {
            s.add_measurement(std::move(name), model, measured, o);
          },
          py::arg("name"), py::arg("model"), py::arg("measured"), py::arg("options") = defaults)
      .def(
          "add_measurement",
          [](TaskSpec& s, std::string name, const expr::RotationExpr& model, V measured,
             const ConstraintOptions& o) {
            s.add_measurement(std::move(name), model, measured, o);
          },
          py::arg("name"), py::arg("model"), py::arg("measured"), py::arg("options") = defaults,
          "With the angular velocity of a rotation model (eq. 12).")
      .def(
          "add_joint_box",
          [](TaskSpec& s, std::string name, const py::object& lower, const py::object& upper,
             std::string group) {
            const int n = s.robot().num_joints();
            s.add_joint_box(std::move(name), to_vector(lower, "lower", n),
                            to_vector(upper, "upper", n), std::move(group));
          },
          py::arg("name"), py::arg("lower"), py::arg("upper"), py::arg("group") = "",
          "Extra joint velocity bounds [rad/s] while `group` is active.")
      .def("add_monitor", &TaskSpec::add_monitor, py::arg("name"), py::arg("expression"),
           py::arg("threshold"), py::arg("crossing") = task::Crossing::rising,
           py::arg("group") = "")
      .def("constraints", &TaskSpec::constraints, py::return_value_policy::copy)
      .def("rows", &TaskSpec::rows, py::return_value_policy::copy)
      .def("features", &TaskSpec::features, py::return_value_policy::copy)
      .def("monitors", &TaskSpec::monitors, py::return_value_policy::copy)
      .def("groups", &TaskSpec::groups, py::return_value_policy::copy)
      .def("joint_boxes", &TaskSpec::joint_boxes, py::return_value_policy::copy)
      .def("group_index", &TaskSpec::group_index, py::arg("name"))
      .def("constraint_index", &TaskSpec::constraint_index, py::arg("name"))
      .def("monitor_index", &TaskSpec::monitor_index, py::arg("name"));
}

}  // namespace baton::python
