#include "handover/phase_benchmark.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <utility>

#include "baton/handover/avoidance.hpp"

namespace baton::handover {
namespace {

constexpr double kDt = 1e-3;

// The wrist and the elbow of PhaseBenchmark::clearance_rows: the child links of the last and of
// the middle actuated joint.
std::string wrist_link(const model::RobotModel& robot) {
  return robot.joints().back().child_link;
}
std::string elbow_link(const model::RobotModel& robot) {
  return robot.joints()[robot.joints().size() / 2].child_link;
}

}  // namespace

struct PhaseBenchmark::Inputs {
  expr::Input<expr::Frame> start, goal;
  expr::Input<expr::Matrix3> object;
  expr::Input<double> t0, duration;
  expr::Input<expr::Vector3> p_target, force, moment;
  expr::Input<expr::Matrix3> R_target;
};

PhaseBenchmark::PhaseBenchmark(const std::filesystem::path& models_dir, Phase phase,
                               const Extend& extend)
    : PhaseBenchmark(model::RobotModel::panda(models_dir), phase, extend) {}

PhaseBenchmark::PhaseBenchmark(model::RobotModel robot, Phase phase, const Extend& extend)
    : phase_(phase), robot_(std::move(robot)) {
  const model::RobotDescription& description = robot_.description();
  ready_ = description.ready;
  spec_ = std::make_unique<task::TaskSpec>(robot_);
  const expr::FrameExpr tool = robot_.pose(description.tool);
  spec_->add_group("phase");
  if (phase == Phase::passing) {
    add_passing(*spec_, tool, PassingParameters{}, "phase");
  } else {
    add_reaching(*spec_, tool, ReachingParameters{}, "phase");
  }
  std::vector<std::string> avoidance;
  std::vector<std::string> held_rod;  // off while reaching, as the skill has them
  if (phase == Phase::reaching_avoid) {
    const AvoidanceConstraints added = add_avoidance(*spec_, AvoidanceParameters{});
    for (const auto* names :
         {&added.person_hand, &added.person_forearm, &added.person_torso, &added.rod, &added.self})
      avoidance.insert(avoidance.end(), names->begin(), names->end());
    held_rod = added.held_rod;
  }
  if (extend) extend(*spec_, tool);
  controller_ = std::make_unique<control::Controller>(*spec_);
  inputs_ = std::make_unique<Inputs>();
  if (phase == Phase::reaching_avoid) {
    // The person's hand 10–18 cm below the rod's centre of motion (0.55, 0.15, 0.45, prepare()),
    // the forearm going down and out towards where they stand, the torso upright 0.5 m beyond
    // the rod; the rod's axis grip_far below to rod_top above that centre.
    control::Controller& c = *controller_;
    c.set_input(c.input_vector(AvoidanceInputs::hand_a), expr::Vector3(0.55, 0.15, 0.35));
    c.set_input(c.input_vector(AvoidanceInputs::hand_b), expr::Vector3(0.60, 0.19, 0.29));
    c.set_input(c.input_vector(AvoidanceInputs::forearm_a), expr::Vector3(0.60, 0.19, 0.29));
    c.set_input(c.input_vector(AvoidanceInputs::forearm_b), expr::Vector3(0.78, 0.30, 0.16));
    c.set_input(c.input_vector(AvoidanceInputs::torso_a), expr::Vector3(1.05, 0.20, 0.18));
    c.set_input(c.input_vector(AvoidanceInputs::torso_b), expr::Vector3(1.05, 0.20, 0.88));
    c.set_input(c.input_vector(AvoidanceInputs::rod_a), expr::Vector3(0.55, 0.15, 0.26));
    c.set_input(c.input_vector(AvoidanceInputs::rod_b), expr::Vector3(0.55, 0.15, 0.65));
    for (const std::string& name : avoidance)
      avoidance_rows_.push_back(c.row(name));
    for (const std::string& name : held_rod)
      c.set_constraint_active(c.constraint(name), false);
  }
  if (phase != Phase::passing) {
    inputs_->start = controller_->input_frame(ReachingInputs::start);
    inputs_->goal = controller_->input_frame(ReachingInputs::goal);
    inputs_->object = controller_->input_rotation(ReachingInputs::object);
    inputs_->t0 = controller_->input_scalar(ReachingInputs::t0);
    inputs_->duration = controller_->input_scalar(ReachingInputs::duration);
  } else {
    inputs_->p_target = controller_->input_vector(PassingInputs::target_position);
    inputs_->R_target = controller_->input_rotation(PassingInputs::target_rotation);
    inputs_->force = controller_->input_vector(PassingInputs::force);
    inputs_->moment = controller_->input_vector(PassingInputs::moment);
    controller_->set_input(controller_->input_scalar(PassingInputs::desired_share), 1.0);
  }
  poses_.resize(static_cast<std::size_t>(robot_.num_links()));
  tool_link_ = robot_.link_index(description.tool);
  reset();
}

PhaseBenchmark::~PhaseBenchmark() = default;

void PhaseBenchmark::reset() noexcept {
  q_ = ready_;
  step_ = 0;
  controller_->reset();
  robot_.forward_kinematics(q_, poses_);
  const expr::Frame& tool = poses_[static_cast<std::size_t>(tool_link_)];
  if (phase_ == Phase::passing) {
    controller_->set_input(inputs_->p_target, tool.p);
    controller_->set_input(inputs_->R_target, tool.R);
  }
}

void PhaseBenchmark::prepare() noexcept {
  const double t = static_cast<double>(step_) * kDt;
  if (phase_ != Phase::passing) {
    // A rod offered 0.55 m in front at chest height, tilted, drifting on a 5 cm circle; the
    // trajectory is re-planned from the current tool pose at the tracker's 25 Hz; every 3 s the
    // motion starts over at the ready pose.
    if (step_ % 3000 == 0 && step_ > 0) {
      q_ = ready_;
      controller_->reset();
    }
    if (step_ % 40 == 0) {
      robot_.forward_kinematics(q_, poses_);
      const expr::Frame& tool = poses_[static_cast<std::size_t>(tool_link_)];
      const double phase = 2.0 * std::numbers::pi * 0.5 * t;
      expr::Frame object;
      object.p = expr::Vector3(0.55 + 0.05 * std::cos(phase), 0.15 + 0.05 * std::sin(phase), 0.45);
      object.R =
          Eigen::AngleAxisd(0.3 * std::sin(phase), expr::Vector3::UnitX()).toRotationMatrix();
      expr::Frame goal{closest_symmetric_rotation(object.R, tool.R), object.p};
      const double distance = (object.p - tool.p).norm();
      controller_->set_input(inputs_->start, tool);
      controller_->set_input(inputs_->goal, goal);
      controller_->set_input(inputs_->object, object.R);
      controller_->set_input(inputs_->t0, t);
      controller_->set_input(inputs_->duration, std::max(0.6, distance / 0.4));
    }
  } else {
    // A person pulling and shaking the rod: 5 N ± 4 N at 1.3 Hz along x, a lift along z, a
    // twisting moment.
    const double w = 2.0 * std::numbers::pi * 1.3 * t;
    controller_->set_input(inputs_->force,
                           expr::Vector3(5.0 + 4.0 * std::sin(w), 2.0 * std::cos(0.7 * w),
                                         10.0 + 3.0 * std::sin(0.5 * w)));
    controller_->set_input(inputs_->moment, expr::Vector3(0.2 * std::sin(w), -0.1 * std::cos(w),
                                                          0.15 * std::sin(0.3 * w)));
  }
}

control::Status PhaseBenchmark::update() noexcept {
  const control::Status status = controller_->update(q_, static_cast<double>(step_) * kDt);
  q_ += controller_->command() * kDt;
  ++step_;
  return status;
}

PhaseBenchmark::Extend PhaseBenchmark::clearance_rows(int registered) {
  return [registered](task::TaskSpec& spec, const expr::FrameExpr& tool) {
    const model::RobotModel& robot = spec.robot();
    const model::RobotDescription& description = robot.description();
    const std::string links[3] = {description.tool, wrist_link(robot), elbow_link(robot)};
    const expr::VectorExpr points[3] = {expr::origin(tool), expr::origin(robot.pose(links[1])),
                                        expr::origin(robot.pose(links[2]))};
    const expr::Vector3 at_ready[3] = {robot.link_pose(links[0], description.ready).p,
                                       robot.link_pose(links[1], description.ready).p,
                                       robot.link_pose(links[2], description.ready).p};
    std::mt19937 rng(7);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> unif(0.02, 0.08);
    for (int k = 0; k < registered; ++k) {
      const expr::Vector3 n = expr::Vector3(gauss(rng), gauss(rng), gauss(rng)).normalized();
      const int which = k % 3;
      const double level = n.dot(at_ready[which]) - unif(rng);
      spec.add_bounds("clearance" + std::to_string(k), expr::dot(expr::constant(n), points[which]),
                      level, task::kUnbounded, {.gain = 10.0, .weight = 100.0});
    }
  };
}

}  // namespace baton::handover
