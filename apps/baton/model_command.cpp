// `baton model` and `baton demo`.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "baton/error.hpp"
#include "baton/expr/plan.hpp"
#include "baton/model/robot_model.hpp"
#include "commands.hpp"

namespace baton::app {
namespace {

struct LinkReport {
  expr::Frame pose;
  Eigen::MatrixXd jacobian;  // 6 × n, linear rows first, in {base}
};

LinkReport evaluate_link(const model::RobotModel& robot, const std::string& link,
                         const Eigen::VectorXd& q) {
  expr::PlanBuilder builder(robot.joint_variables());
  const auto output = builder.add(robot.pose(link));
  expr::Plan plan = builder.compile();
  plan.set_variables(q);
  plan.evaluate();
  return {plan.value(output), plan.jacobian(output)};
}

void print_text(const model::RobotModel& robot, const std::string& link, const Eigen::VectorXd& q,
                const LinkReport& report) {
  fmt::print("robot '{}': {} actuated joints, {} links, base '{}'\n", robot.name(),
             robot.num_joints(), robot.num_links(), robot.base_link());
  fmt::print("  {:<14} {:>9} {:>9} {:>8} {:>8} {:>8}   q\n", "joint", "lower", "upper", "vel",
             "acc", "jerk");
  for (const auto& j : robot.joints()) {
    fmt::print("  {:<14} {:>9.4f} {:>9.4f} {:>8.3f} {:>8.1f} {:>8.0f}   {:.4f}\n", j.name,
               j.limits.lower, j.limits.upper, j.limits.velocity, j.limits.acceleration,
               j.limits.jerk, q[j.index]);
  }
  fmt::print("\npose of '{}' in {{{}}}:\n", link, robot.base_link());
  fmt::print("  position [m]      {: .4f} {: .4f} {: .4f}\n", report.pose.p.x(), report.pose.p.y(),
             report.pose.p.z());
  for (int r = 0; r < 3; ++r) {
    fmt::print("  {}{: .4f} {: .4f} {: .4f}\n",
               r == 0 ? "rotation          " : "                  ", report.pose.R(r, 0),
               report.pose.R(r, 1), report.pose.R(r, 2));
  }
  fmt::print(
      "\ngeometric Jacobian (rows: vx vy vz [m/rad], wx wy wz [rad/rad]; columns: joints):\n");
  const char* rows[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  for (int r = 0; r < 6; ++r) {
    fmt::print("  {}", rows[r]);
    for (int c = 0; c < report.jacobian.cols(); ++c)
      fmt::print(" {: .4f}", report.jacobian(r, c));
    fmt::print("\n");
  }
}

}  // namespace

int model(const ModelOptions& options) {
  const auto dir = models_dir();
  const model::RobotModel robot =
      options.urdf.empty()
          ? model::RobotModel::panda(dir)
          : model::RobotModel::load(options.urdf, options.limits.empty()
                                                      ? options.urdf.parent_path() / "limits.yaml"
                                                      : options.limits);
  const std::string link =
      options.link.empty() ? robot.link_name(robot.num_links() - 1) : options.link;
  robot.link_index(link);  // throws with the link's name if there is none
  Eigen::VectorXd q = Eigen::VectorXd::Zero(robot.num_joints());
  if (!options.q.empty()) {
    if (static_cast<int>(options.q.size()) != robot.num_joints()) {
      throw Error(fmt::format("--q has {} values; robot '{}' has {} joints", options.q.size(),
                              robot.name(), robot.num_joints()));
    }
    for (int i = 0; i < robot.num_joints(); ++i)
      q[i] = options.q[static_cast<std::size_t>(i)];
  } else if (options.urdf.empty()) {
    q = model::panda_ready_configuration();
  }
  for (int i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) throw Error(fmt::format("--q: value {} is not finite", i + 1));
  }
  const LinkReport report = evaluate_link(robot, link, q);
  if (options.json) {
    nlohmann::json out;
    out["robot"] = robot.name();
    out["link"] = link;
    out["q"] = std::vector<double>(q.data(), q.data() + q.size());
    out["position"] = {report.pose.p.x(), report.pose.p.y(), report.pose.p.z()};
    nlohmann::json rotation = nlohmann::json::array();
    for (int r = 0; r < 3; ++r)
      rotation.push_back({report.pose.R(r, 0), report.pose.R(r, 1), report.pose.R(r, 2)});
    out["rotation"] = rotation;
    nlohmann::json jac = nlohmann::json::array();
    for (int r = 0; r < 6; ++r) {
      std::vector<double> row(static_cast<std::size_t>(report.jacobian.cols()));
      for (int c = 0; c < report.jacobian.cols(); ++c)
        row[static_cast<std::size_t>(c)] = report.jacobian(r, c);
      jac.push_back(row);
    }
    out["jacobian"] = jac;
    std::cout << out.dump(2) << '\n';
  } else {
    print_text(robot, link, q, report);
  }
  return 0;
}

int demo(const std::filesystem::path& out_dir) {
  (void)out_dir;
  fmt::print(
      "baton demo: the simulated handover comes with the handover and sim layers; until then the\n"
      "demo shows the robot model they stand on: the Panda's grasp centre at the ready pose.\n\n");
  ModelOptions options;
  options.link = "panda_grasp_centre";
  return model(options);
}

}  // namespace baton::app
