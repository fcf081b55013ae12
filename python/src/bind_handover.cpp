// baton.handover: the skill's parameters (from YAML or a dict), the phases as specs, the skill.

#include <memory>
#include <numbers>

#include "baton/handover/parameters.hpp"
#include "baton/handover/phases.hpp"
#include "baton/handover/skill.hpp"
#include "common.hpp"

namespace baton::python {

namespace {

using handover::Parameters;

/// A dict of parameter sections (the YAML file's keys, docs/handover.md) as YAML text: JSON is
/// YAML, so the C++ reader checks every key and range and names the one at fault.
Parameters parameters_from_dict(const py::dict& d, const std::string& source) {
  const std::string text = py::module_::import("json").attr("dumps")(d).cast<std::string>();
  return handover::parse_parameters(text, source);
}

template <class T>
py::array_t<double> vec3(const T& v) {
  return copy_array(v.data(), 3);
}

}  // namespace

void bind_handover(py::module_& m) {
  py::enum_<handover::Profile>(m, "Profile")
      .value("linear", handover::Profile::linear)
      .value("minimum_jerk", handover::Profile::minimum_jerk);

  py::class_<handover::ReachingParameters>(m, "ReachingParameters", "Eq. 5–8 (Table 1 gains).")
      .def(py::init<>())
      .def_static("paper", &handover::ReachingParameters::paper)
      .def_readwrite("gain_translation", &handover::ReachingParameters::gain_translation)
      .def_readwrite("gain_rotation", &handover::ReachingParameters::gain_rotation)
      .def_readwrite("weight_translation", &handover::ReachingParameters::weight_translation)
      .def_readwrite("weight_rotation", &handover::ReachingParameters::weight_rotation)
      .def_readwrite("weight_axis_rotation", &handover::ReachingParameters::weight_axis_rotation)
      .def_readwrite("approach_cone", &handover::ReachingParameters::approach_cone)
      .def_readwrite("standoff", &handover::ReachingParameters::standoff)
      .def_readwrite("approach_share", &handover::ReachingParameters::approach_share)
      .def_readwrite("profile", &handover::ReachingParameters::profile);

  py::class_<handover::PassingParameters>(m, "PassingParameters", "Eq. 9–15 (Table 1).")
      .def(py::init<>())
      .def_readwrite("gain_translation", &handover::PassingParameters::gain_translation)
      .def_readwrite("gain_rotation", &handover::PassingParameters::gain_rotation)
      .def_readwrite("gain_force", &handover::PassingParameters::gain_force)
      .def_readwrite("gain_moment", &handover::PassingParameters::gain_moment)
      .def_readwrite("weight_translation", &handover::PassingParameters::weight_translation)
      .def_readwrite("weight_rotation", &handover::PassingParameters::weight_rotation)
      .def_readwrite("weight_force", &handover::PassingParameters::weight_force)
      .def_readwrite("weight_moment", &handover::PassingParameters::weight_moment)
      .def_property(
          "stiffness_force",
          [](const handover::PassingParameters& p) { return vec3(p.stiffness_force); },
          [](handover::PassingParameters& p, const py::object& v) {
            p.stiffness_force = to_vector3(v, "stiffness_force");
          })
      .def_property(
          "stiffness_moment",
          [](const handover::PassingParameters& p) { return vec3(p.stiffness_moment); },
          [](handover::PassingParameters& p, const py::object& v) {
            p.stiffness_moment = to_vector3(v, "stiffness_moment");
          })
      .def_property(
          "desired_force",
          [](const handover::PassingParameters& p) { return vec3(p.desired_force); },
          [](handover::PassingParameters& p, const py::object& v) {
            p.desired_force = to_vector3(v, "desired_force");
          })
      .def_property(
          "desired_moment",
          [](const handover::PassingParameters& p) { return vec3(p.desired_moment); },
          [](handover::PassingParameters& p, const py::object& v) {
            p.desired_moment = to_vector3(v, "desired_moment");
          })
      .def("equivalent_stiffness_force", &handover::PassingParameters::equivalent_stiffness_force)
      .def("equivalent_stiffness_moment",
           &handover::PassingParameters::equivalent_stiffness_moment);

  py::class_<handover::RetractingParameters>(m, "RetractingParameters")
      .def(py::init<>())
      .def_readwrite("gain", &handover::RetractingParameters::gain)
      .def_readwrite("weight", &handover::RetractingParameters::weight)
      .def_readwrite("profile", &handover::RetractingParameters::profile);

  py::class_<handover::Workspace>(m, "Workspace", "The intent region (a quarter sphere in {w}).")
      .def(py::init<>())
      .def_property(
          "center", [](const handover::Workspace& w) { return vec3(w.center); },
          [](handover::Workspace& w, const py::object& v) { w.center = to_vector3(v, "center"); })
      .def_readwrite("yaw", &handover::Workspace::yaw)
      .def_readwrite("radius", &handover::Workspace::radius)
      .def_readwrite("hysteresis", &handover::Workspace::hysteresis)
      .def(
          "contains",
          [](const handover::Workspace& w, const py::object& p, double margin) {
            return w.contains(to_vector3(p, "p"), margin);
          },
          py::arg("p"), py::arg("margin") = 0.0);

  py::class_<Parameters>(
      m, "Parameters", "The skill's parameters, the paper's values by default (docs/handover.md).")
      .def(py::init<>())
      .def_static("from_dict", &parameters_from_dict, py::arg("sections"),
                  py::arg("source") = "<dict>",
                  "Over the defaults, from a dict with the YAML file's sections and keys.")
      .def_static("from_yaml", &handover::parse_parameters, py::arg("yaml"),
                  py::arg("source") = "<string>")
      .def_static("load", &handover::load_parameters, py::arg("file"))
      .def("validate", &Parameters::validate, py::arg("source") = "parameters")
      .def_readwrite("reaching", &Parameters::reaching)
      .def_readwrite("passing", &Parameters::passing)
      .def_readwrite("retracting", &Parameters::retracting)
      .def_readwrite("workspace", &Parameters::workspace)
      .def_readwrite("reach_speed", &Parameters::reach_speed)
      .def_readwrite("reach_min_duration", &Parameters::reach_min_duration)
      .def_readwrite("reach_approach_speed", &Parameters::reach_approach_speed)
      .def_readwrite("reach_contact_depth", &Parameters::reach_contact_depth)
      .def_readwrite("retract_speed", &Parameters::retract_speed)
      .def_readwrite("retract_min_duration", &Parameters::retract_min_duration)
      .def_readwrite("object_lost_timeout", &Parameters::object_lost_timeout)
      .def_readwrite("contact_threshold", &Parameters::contact_threshold)
      .def_readwrite("release_threshold", &Parameters::release_threshold)
      .def_readwrite("give_release_threshold", &Parameters::give_release_threshold)
      .def_readwrite("filter_cutoff", &Parameters::filter_cutoff)
      .def_readwrite("passing_timeout", &Parameters::passing_timeout)
      .def_readwrite("load_time", &Parameters::load_time)
      .def_readwrite("hand_mass", &Parameters::hand_mass)
      .def_readwrite("object_mass", &Parameters::object_mass)
      .def_readwrite("contact_distance", &Parameters::contact_distance)
      .def_readwrite("tare_distance", &Parameters::tare_distance)
      .def_readwrite("tare_axis_distance", &Parameters::tare_axis_distance)
      .def_readwrite("withdraw_distance", &Parameters::withdraw_distance)
      .def_readwrite("withdraw_time", &Parameters::withdraw_time)
      .def_readwrite("robot_to_human", &Parameters::robot_to_human)
      .def_readwrite("retract_configuration", &Parameters::retract_configuration)
      .def_readwrite("rest_configuration", &Parameters::rest_configuration)
      .def_readwrite("present_pose", &Parameters::present_pose);
  m.def("load_parameters", &handover::load_parameters, py::arg("file"));
  m.def("parse_parameters", &handover::parse_parameters, py::arg("yaml"),
        py::arg("source") = "<string>");

  // The phases as specs, and the names of their input channels.
  m.def("add_reaching", &handover::add_reaching, py::arg("spec"), py::arg("tool"),
        py::arg("parameters"), py::arg("group"), "Reaching (eq. 5–8) under `group`.");
  m.def("add_passing", &handover::add_passing, py::arg("spec"), py::arg("tool"),
        py::arg("parameters"), py::arg("group"), "Passing (eq. 9–12) under `group`.");
  m.def("add_retracting", &handover::add_retracting, py::arg("spec"), py::arg("parameters"),
        py::arg("group"), "Retracting (§3.4) under `group`.");
  py::module_ reaching_inputs = m.def_submodule("ReachingInputs", "Reaching's input channels.");
  reaching_inputs.attr("start") = handover::ReachingInputs::start;
  reaching_inputs.attr("goal") = handover::ReachingInputs::goal;
  reaching_inputs.attr("object") = handover::ReachingInputs::object;
  reaching_inputs.attr("t0") = handover::ReachingInputs::t0;
  reaching_inputs.attr("duration") = handover::ReachingInputs::duration;
  py::module_ passing_inputs = m.def_submodule("PassingInputs", "Passing's input channels.");
  passing_inputs.attr("target_position") = handover::PassingInputs::target_position;
  passing_inputs.attr("target_rotation") = handover::PassingInputs::target_rotation;
  passing_inputs.attr("force") = handover::PassingInputs::force;
  passing_inputs.attr("moment") = handover::PassingInputs::moment;
  passing_inputs.attr("desired_share") = handover::PassingInputs::desired_share;
  py::module_ retracting_inputs =
      m.def_submodule("RetractingInputs", "Retracting's input channels.");
  retracting_inputs.def("q_start", &handover::RetractingInputs::q_start, py::arg("joint"));
  retracting_inputs.def("q_goal", &handover::RetractingInputs::q_goal, py::arg("joint"));
  retracting_inputs.attr("t0") = handover::RetractingInputs::t0;
  retracting_inputs.attr("duration") = handover::RetractingInputs::duration;
  m.def(
      "closest_symmetric_rotation",
      [](const py::object& R_obj, const py::object& R_tf, const py::object& approach, double cone) {
        if (approach.is_none())
          return handover::closest_symmetric_rotation(to_rotation(R_obj, "R_obj"),
                                                      to_rotation(R_tf, "R_tf"));
        return handover::closest_symmetric_rotation(to_rotation(R_obj, "R_obj"),
                                                    to_rotation(R_tf, "R_tf"),
                                                    to_vector3(approach, "approach"), cone);
      },
      py::arg("R_obj"), py::arg("R_tf"), py::arg("approach") = py::none(),
      py::arg("cone") = std::numbers::pi,
      "The member of {R_obj · Rz(θ)} closest to R_tf (within `cone` of `approach` if given).");

  // The skill.
  py::enum_<handover::State>(m, "State")
      .value("idle", handover::State::idle)
      .value("reaching", handover::State::reaching)
      .value("passing_receive", handover::State::passing_receive)
      .value("retracting_full", handover::State::retracting_full)
      .value("presenting", handover::State::presenting)
      .value("passing_give", handover::State::passing_give)
      .value("retracting_empty", handover::State::retracting_empty);
  py::enum_<handover::Reason>(m, "Reason")
      .value("object_entered_workspace", handover::Reason::object_entered_workspace)
      .value("object_left_workspace", handover::Reason::object_left_workspace)
      .value("object_lost", handover::Reason::object_lost)
      .value("contact", handover::Reason::contact)
      .value("released", handover::Reason::released)
      .value("retracted", handover::Reason::retracted)
      .value("taken", handover::Reason::taken)
      .value("timeout", handover::Reason::timeout)
      .value("resisted", handover::Reason::resisted)
      .value("object_withdrawn", handover::Reason::object_withdrawn)
      .value("object_dropped", handover::Reason::object_dropped)
      .value("missed_grasp", handover::Reason::missed_grasp)
      .value("grasped", handover::Reason::grasped);
  m.def("to_string", [](handover::State s) { return std::string(handover::to_string(s)); });
  m.def("to_string", [](handover::Reason r) { return std::string(handover::to_string(r)); });
  py::enum_<handover::HandState>(m, "HandState")
      .value("open", handover::HandState::open)
      .value("closing", handover::HandState::closing)
      .value("closed", handover::HandState::closed)
      .value("opening", handover::HandState::opening)
      .value("stopped", handover::HandState::stopped);
  py::enum_<handover::HandCommand>(m, "HandCommand")
      .value("open", handover::HandCommand::open)
      .value("close", handover::HandCommand::close)
      .value("hold", handover::HandCommand::hold);
  py::class_<handover::Transition>(m, "Transition")
      .def_readonly("t", &handover::Transition::t)
      .def_readonly("from_state", &handover::Transition::from)
      .def_readonly("to_state", &handover::Transition::to)
      .def_readonly("reason", &handover::Transition::reason);
  py::class_<handover::SkillOutput>(m, "SkillOutput")
      .def_readonly("joint_velocity", &handover::SkillOutput::joint_velocity)
      .def_readonly("hand", &handover::SkillOutput::hand)
      .def_readonly("state", &handover::SkillOutput::state)
      .def_readonly("control_status", &handover::SkillOutput::control_status)
      .def_property_readonly("contact_force",
                             [](const handover::SkillOutput& o) { return vec3(o.contact_force); })
      .def_property_readonly("contact_moment",
                             [](const handover::SkillOutput& o) { return vec3(o.contact_moment); });

  py::class_<handover::HandoverSkill>(m, "HandoverSkill",
                                      "The handover state machine over one compiled controller.")
      // The skill points into the robot model: keep it alive.
      .def(py::init<const model::RobotModel&, const Parameters&, std::string_view, double>(),
           py::arg("robot"), py::arg("parameters") = Parameters{}, py::arg("tool_link") = "",
           py::arg("dt") = 1e-3, py::keep_alive<1, 2>())
      .def(
          "reset",
          [](handover::HandoverSkill& s, const py::object& q, double t) {
            DoubleArray keep;
            s.reset(as_vector(q, "q", s.controller().num_joints(), keep), t);
          },
          py::arg("q"), py::arg("t"))
      .def(
          "step",
          [](handover::HandoverSkill& s, double t, const py::object& q, const expr::Frame& object,
             bool object_valid, const py::object& force, const py::object& moment,
             handover::HandState hand) {
            handover::RobotState in;
            in.time = t;
            in.q = to_vector(q, "q", s.controller().num_joints());
            in.object.pose = object;
            in.object.valid = object_valid;
            in.wrench.force = to_vector3(force, "force");
            in.wrench.moment = to_vector3(moment, "moment");
            in.hand = hand;
            return s.step(in);
          },
          py::arg("t"), py::arg("q"), py::arg("object") = expr::Frame{},
          py::arg("object_valid") = false, py::arg("force") = std::array<double, 3>{},
          py::arg("moment") = std::array<double, 3>{}, py::arg("hand") = handover::HandState::open,
          py::return_value_policy::copy,
          "One cycle from a driver's measurements; returns a copy of the SkillOutput.")
      .def("state", &handover::HandoverSkill::state)
      .def("transitions",
           [](const handover::HandoverSkill& s) {
             return std::vector<handover::Transition>(s.transitions().begin(),
                                                      s.transitions().end());
           })
      .def("holding", &handover::HandoverSkill::holding)
      .def("object_mass", &handover::HandoverSkill::object_mass)
      .def("object_dropped", &handover::HandoverSkill::object_dropped)
      .def("parameters", &handover::HandoverSkill::parameters, py::return_value_policy::copy);
}

}  // namespace baton::python
