// baton.model: robot models from URDF + limits; link poses and Jacobians as numpy arrays.

#include <memory>

#include "baton/expr/plan.hpp"
#include "baton/model/robot_model.hpp"
#include "common.hpp"

namespace baton::python {

namespace {

using model::RobotModel;

/// The models folder: the argument, else the one this copy of baton was built or installed with.
std::filesystem::path models_dir(const py::object& dir) {
  if (!dir.is_none()) return dir.cast<std::filesystem::path>();
  return py::module_::import("baton._config").attr("MODELS_DIR").cast<std::filesystem::path>();
}

expr::Frame offset_frame(const py::object& offset) {
  return offset.is_none() ? expr::Frame{} : offset.cast<expr::Frame>();
}

}  // namespace

void bind_model(py::module_& m) {
  py::enum_<model::JointType>(m, "JointType")
      .value("revolute", model::JointType::revolute)
      .value("continuous", model::JointType::continuous)
      .value("prismatic", model::JointType::prismatic)
      .value("fixed", model::JointType::fixed);

  py::class_<model::JointLimits>(m, "JointLimits",
                                 "[rad], [rad/s], [rad/s²], [rad/s³] (prismatic: [m], ...)")
      .def_readonly("lower", &model::JointLimits::lower)
      .def_readonly("upper", &model::JointLimits::upper)
      .def_readonly("velocity", &model::JointLimits::velocity)
      .def_readonly("acceleration", &model::JointLimits::acceleration)
      .def_readonly("jerk", &model::JointLimits::jerk);

  py::class_<model::Joint>(m, "Joint", "An actuated joint.")
      .def_readonly("name", &model::Joint::name)
      .def_readonly("type", &model::Joint::type)
      .def_readonly("parent_link", &model::Joint::parent_link)
      .def_readonly("child_link", &model::Joint::child_link)
      .def_readonly("origin", &model::Joint::origin)
      .def_property_readonly("axis", [](const model::Joint& j) { return expr::Vector3(j.axis); })
      .def_readonly("index", &model::Joint::index)
      .def_readonly("limits", &model::Joint::limits)
      .def("__repr__", [](const model::Joint& j) { return "Joint('" + j.name + "')"; });

  py::class_<model::Capsule>(m, "Capsule", "Points within radius [m] of the segment a–b in {link}.")
      .def_readonly("link", &model::Capsule::link)
      .def_property_readonly("a", [](const model::Capsule& c) { return expr::Vector3(c.a); })
      .def_property_readonly("b", [](const model::Capsule& c) { return expr::Vector3(c.b); })
      .def_readonly("radius", &model::Capsule::radius);

  py::class_<model::RobotDescription>(
      m, "RobotDescription",
      "What the worlds and the skill need beyond the URDF (docs/model.md, 'Robot description').")
      .def_readonly("flange", &model::RobotDescription::flange)
      .def_readonly("hand", &model::RobotDescription::hand)
      .def_readonly("tool", &model::RobotDescription::tool)
      .def_readonly("on_table", &model::RobotDescription::on_table)
      .def_readonly("never_collide", &model::RobotDescription::never_collide)
      .def_readonly("avoid_self", &model::RobotDescription::avoid_self)
      .def_readonly("ready", &model::RobotDescription::ready)
      .def("never_collides", &model::RobotDescription::never_collides, py::arg("a"), py::arg("b"));

  py::class_<RobotModel, std::shared_ptr<RobotModel>>(m, "RobotModel",
                                                      "A robot's kinematic tree with its limits.")
      .def_static(
          "load",
          [](const std::filesystem::path& urdf, const std::filesystem::path& limits,
             std::string base, std::string tip, const std::filesystem::path& description) {
            return RobotModel::load(urdf, limits, {std::move(base), std::move(tip), description});
          },
          py::arg("urdf_file"), py::arg("limits_file"), py::arg("base") = "", py::arg("tip") = "",
          py::arg("description") = "",
          "Loads a URDF and its limits file (YAML), and the robot description (YAML) if given.")
      .def_static(
          "from_strings",
          [](std::string_view urdf, std::string_view limits, std::string base, std::string tip,
             std::string_view source, std::string_view description) {
            return RobotModel::from_strings(urdf, limits, {std::move(base), std::move(tip)}, source,
                                            description);
          },
          py::arg("urdf_xml"), py::arg("limits_yaml"), py::arg("base") = "", py::arg("tip") = "",
          py::arg("source") = "<string>", py::arg("description_yaml") = "")
      .def_static(
          "panda", [](const py::object& dir) { return RobotModel::panda(models_dir(dir)); },
          py::arg("models_dir") = py::none(),
          "The Panda of models/panda (default: the models folder baton was built with).")
      .def_property_readonly("name", &RobotModel::name)
      .def_property_readonly("base_link", &RobotModel::base_link)
      .def("num_joints", &RobotModel::num_joints)
      .def("joints", &RobotModel::joints, py::return_value_policy::copy)
      .def("joint", &RobotModel::joint, py::arg("name"), py::return_value_policy::copy)
      .def("num_links", &RobotModel::num_links)
      .def(
          "link_name",
          [](const RobotModel& r, int i) {
            if (i < 0 || i >= r.num_links())
              throw py::index_error("link index " + std::to_string(i) + " out of range");
            return r.link_name(i);
          },
          py::arg("index"))
      .def("has_link", &RobotModel::has_link, py::arg("name"))
      .def("link_index", &RobotModel::link_index, py::arg("name"))
      .def("collision_capsules", &RobotModel::collision_capsules, py::return_value_policy::copy)
      .def("has_description", &RobotModel::has_description)
      .def("description", &RobotModel::description, py::return_value_policy::copy,
           "The robot description (raises if the model has none).")
      .def("position_lower", &RobotModel::position_lower)
      .def("position_upper", &RobotModel::position_upper)
      .def("velocity_limits", &RobotModel::velocity_limits)
      .def("acceleration_limits", &RobotModel::acceleration_limits)
      .def("jerk_limits", &RobotModel::jerk_limits)
      .def(
          "forward_kinematics",
          [](const RobotModel& r, const py::object& q) {
            DoubleArray keep;
            const auto qv = as_vector(q, "q", r.num_joints(), keep);
            std::vector<expr::Frame> poses(static_cast<std::size_t>(r.num_links()));
            r.forward_kinematics(qv, poses);
            return poses;
          },
          py::arg("q"), "Poses of all links in {base} at q (indexed like link_index()).")
      .def(
          "link_pose",
          [](const RobotModel& r, std::string_view link, const py::object& q,
             const py::object& offset) {
            DoubleArray keep;
            const auto qv = as_vector(q, "q", r.num_joints(), keep);
            expr::Frame f = r.link_pose(link, qv);
            const expr::Frame o = offset_frame(offset);
            return expr::Frame{f.R * o.R, f.p + f.R * o.p};
          },
          py::arg("link"), py::arg("q"), py::arg("offset") = py::none(),
          "Pose in {base} of a link (times a tool offset in the link frame) at q.")
      .def(
          "jacobian",
          [](const RobotModel& r, std::string_view link, const py::object& q,
             const py::object& offset) {
            const Eigen::VectorXd qv = to_vector(q, "q", r.num_joints());
            expr::PlanBuilder builder(r.joint_variables());
            const auto out = builder.add(r.pose(link, offset_frame(offset)));
            expr::Plan plan = builder.compile();
            plan.set_variables(qv);
            plan.evaluate();
            return Eigen::MatrixXd(plan.jacobian(out));
          },
          py::arg("link"), py::arg("q"), py::arg("offset") = py::none(),
          "The 6×n geometric Jacobian in {base} (rows 0–2 linear [m/rad], 3–5 angular).")
      .def("joint_variables", &RobotModel::joint_variables, py::return_value_policy::copy)
      .def(
          "pose",
          [](const RobotModel& r, std::string_view link, const py::object& offset) {
            return offset.is_none() ? r.pose(link) : r.pose(link, offset.cast<expr::Frame>());
          },
          py::arg("link"), py::arg("offset") = py::none(),
          "The pose of a link (times a tool offset) in {base} as an expression of q.")
      .def("relative_pose", &RobotModel::relative_pose, py::arg("link"), py::arg("reference"))
      .def("__repr__", [](const RobotModel& r) {
        return "RobotModel('" + r.name() + "', " + std::to_string(r.num_joints()) + " joints)";
      });

  m.def("panda_ready_configuration", &model::panda_ready_configuration,
        "q = [0, −π/4, 0, −3π/4, 0, π/2, π/4] [rad].");
}

}  // namespace baton::python
