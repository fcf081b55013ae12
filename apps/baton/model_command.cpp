// `baton model`.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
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
  std::size_t width = 5;
  for (const auto& j : robot.joints())
    width = std::max(width, j.name.size());
  // Units: [rad], [rad/s], ... for revolute and continuous joints, [m], [m/s], ... for prismatic.
  fmt::print("  {:<{}} {:>10} {:>9} {:>9} {:>8} {:>8} {:>8} {:>9}\n", "joint", width, "type",
             "lower", "upper", "vel/s", "acc/s²", "jerk/s³", "q");
  for (const auto& j : robot.joints()) {
    const bool prismatic = j.type == model::JointType::prismatic;
    const bool continuous = j.type == model::JointType::continuous;
    fmt::print("  {:<{}} {:>10} {:>9} {:>9} {:>8.3f} {:>8.1f} {:>8.0f} {:>9.4f}\n", j.name, width,
               prismatic ? "prism. [m]" : "rev. [rad]",
               continuous ? std::string("-") : fmt::format("{:.4f}", j.limits.lower),
               continuous ? std::string("-") : fmt::format("{:.4f}", j.limits.upper),
               j.limits.velocity, j.limits.acceleration, j.limits.jerk, q[j.index]);
  }
  fmt::print("  (vel/s, acc/s², jerk/s³: the joint's unit per s, s², s³)\n");
  if (robot.has_description()) {
    const model::RobotDescription& d = robot.description();
    const auto pairs = [](const std::vector<model::LinkPair>& list) {
      std::vector<std::string> out;
      for (const auto& [a, b] : list)
        out.push_back(a + "–" + b);
      return list.empty() ? std::string("-") : fmt::format("{}", fmt::join(out, ", "));
    };
    fmt::print("\ndescription: flange '{}', hand '{}', tool '{}'\n", d.flange, d.hand, d.tool);
    fmt::print("  on the table    {}\n", d.on_table.empty()
                                             ? std::string("-")
                                             : fmt::format("{}", fmt::join(d.on_table, ", ")));
    fmt::print("  never collide   {}\n", pairs(d.never_collide));
    fmt::print("  avoided (skill) {}\n", pairs(d.avoid_self));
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

nlohmann::json report_json(const model::RobotModel& robot, const std::string& link,
                           const Eigen::VectorXd& q, const LinkReport& report) {
  nlohmann::json out;
  out["robot"] = robot.name();
  out["link"] = link;
  out["q"] = std::vector<double>(q.data(), q.data() + q.size());
  out["position"] = {report.pose.p.x(), report.pose.p.y(), report.pose.p.z()};
  nlohmann::json rotation = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    rotation.push_back({report.pose.R(r, 0), report.pose.R(r, 1), report.pose.R(r, 2)});
  }
  out["rotation"] = rotation;
  nlohmann::json jacobian = nlohmann::json::array();
  for (int r = 0; r < 6; ++r) {
    std::vector<double> row(static_cast<std::size_t>(report.jacobian.cols()));
    for (int c = 0; c < report.jacobian.cols(); ++c) {
      row[static_cast<std::size_t>(c)] = report.jacobian(r, c);
    }
    jacobian.push_back(row);
  }
  out["jacobian"] = jacobian;
  if (robot.has_description()) {
    const model::RobotDescription& d = robot.description();
    const auto pairs = [](const std::vector<model::LinkPair>& list) {
      nlohmann::json array = nlohmann::json::array();
      for (const auto& [a, b] : list)
        array.push_back({a, b});
      return array;
    };
    out["description"] = {{"flange", d.flange},
                          {"hand", d.hand},
                          {"tool", d.tool},
                          {"on_table", d.on_table},
                          {"never_collide", pairs(d.never_collide)},
                          {"avoid_self", pairs(d.avoid_self)},
                          {"ready_configuration",
                           std::vector<double>(d.ready.data(), d.ready.data() + d.ready.size())}};
  }
  return out;
}

// Loads the robot of the options and evaluates the link's pose and Jacobian at q.
struct Evaluated {
  model::RobotModel robot;
  std::string link;
  Eigen::VectorXd q;
  LinkReport report;
};

// The limits file of a URDF given without --limits: <stem>_limits.yaml beside it (as the shipped
// panda.urdf and panda_limits.yaml), else limits.yaml there.
std::filesystem::path limits_beside(const std::filesystem::path& urdf) {
  const std::filesystem::path named =
      urdf.parent_path() / (urdf.stem().string() + std::string("_limits.yaml"));
  const std::filesystem::path plain = urdf.parent_path() / "limits.yaml";
  std::error_code ec;
  if (std::filesystem::exists(named, ec)) return named;
  if (std::filesystem::exists(plain, ec)) return plain;
  throw Error(fmt::format(
      "{}: no limits file beside it (looked for {} and {}); give the acceleration and jerk limits "
      "with --limits FILE (docs/model.md)",
      urdf.string(), named.string(), plain.string()));
}

// The robot description of a URDF given without --description: <stem>_description.yaml beside
// it (as the shipped panda.urdf and panda_description.yaml) if there is one, else none.
std::filesystem::path description_beside(const std::filesystem::path& urdf) {
  const std::filesystem::path named =
      urdf.parent_path() / (urdf.stem().string() + std::string("_description.yaml"));
  std::error_code ec;
  return std::filesystem::exists(named, ec) ? named : std::filesystem::path();
}

Evaluated evaluate(const ModelOptions& options) {
  model::LoadOptions load;
  if (!options.urdf.empty()) {
    load.description =
        options.description.empty() ? description_beside(options.urdf) : options.description;
  }
  model::RobotModel robot =
      options.urdf.empty()
          ? model::RobotModel::panda(models_dir())
          : model::RobotModel::load(
                options.urdf, options.limits.empty() ? limits_beside(options.urdf) : options.limits,
                load);
  std::string link = options.link.empty() ? robot.link_name(robot.num_links() - 1) : options.link;
  robot.link_index(link);  // throws with the link's name if there is none
  Eigen::VectorXd q = Eigen::VectorXd::Zero(robot.num_joints());
  if (!options.q.empty()) {
    if (static_cast<int>(options.q.size()) != robot.num_joints()) {
      throw Error(fmt::format("--q has {} values; robot '{}' has {} joints", options.q.size(),
                              robot.name(), robot.num_joints()));
    }
    for (int i = 0; i < robot.num_joints(); ++i)
      q[i] = options.q[static_cast<std::size_t>(i)];
  } else if (robot.has_description()) {
    q = robot.description().ready;
  } else {
    for (const auto& j : robot.joints()) {  // zero, moved inside the joint's limits
      if (j.type != model::JointType::continuous) {
        q[j.index] = std::clamp(0.0, j.limits.lower, j.limits.upper);
      }
    }
  }
  for (int i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) throw Error(fmt::format("--q: value {} is not finite", i + 1));
  }
  LinkReport report = evaluate_link(robot, link, q);
  return {std::move(robot), std::move(link), std::move(q), std::move(report)};
}

}  // namespace

int model(const ModelOptions& options) {
  const Evaluated e = evaluate(options);
  if (options.json) {
    std::cout << report_json(e.robot, e.link, e.q, e.report).dump(2) << '\n';
  } else {
    print_text(e.robot, e.link, e.q, e.report);
  }
  return 0;
}

}  // namespace baton::app
