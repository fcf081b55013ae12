#include "baton/handover/avoidance.hpp"

#include <algorithm>
#include <cmath>

#include "baton/error.hpp"

namespace baton::handover {
namespace {

struct CapsuleExpr {
  std::string link;  // the link's name
  std::string name;  // short link name, "b" for a link's second capsule, "c" its third, ...
  expr::VectorExpr a, b;
  expr::VectorExpr centre;  // (a + b) / 2, one transform of a point fixed in the link
  double radius = 0.0;
  double length = 0.0;  // |b − a| [m], fixed in the link
};

// Lower bound of the distance between the robot capsule c and the capsule a–b of radius r: the
// distance from c's centre to the segment a–b less c's half length and both radii (every point of
// c's segment is within its half length of its centre) [m]. One point–segment value, tighter
// than bounding spheres for a long a–b (the rod, the forearm).
expr::ScalarExpr lower_bound(const CapsuleExpr& c, const expr::VectorExpr& a,
                             const expr::VectorExpr& b, double r) {
  return expr::point_segment_distance(c.centre, a, b) - (0.5 * c.length + c.radius + r);
}

void in_range(const std::string& source, const char* key, double v, double lo, double hi,
              const char* unit, bool lower_included = false) {
  if (std::isfinite(v) && (v > lo || (lower_included && v == lo)) && v <= hi) return;
  throw Error(source + ": 'avoidance." + key + "' must be in " + (lower_included ? "[" : "(") +
              std::to_string(lo) + ", " + std::to_string(hi) + "] " + unit + " (got " +
              std::to_string(v) + ")");
}

void add_pair(task::TaskSpec& spec, const std::string& name, const CapsuleExpr& robot,
              const expr::VectorExpr& a, const expr::VectorExpr& b, double radius, double safe,
              double influence, const AvoidanceParameters& p) {
  const expr::ScalarExpr d =
      expr::segment_distance(robot.a, robot.b, a, b) - (robot.radius + radius);
  task::ConstraintOptions options;
  options.gain = p.approach_speed / (influence - safe);  // ξ / (d_i − d_s) [1/s]
  options.weight = p.weight;
  options.hard = false;
  options.guard = lower_bound(robot, a, b, radius);
  options.guard_threshold = influence;
  spec.add_bounds(name, d, safe, task::kUnbounded, options);
}

}  // namespace

std::string short_link_name(const std::string& link) {
  const auto underscore = link.find('_');
  if (underscore == std::string::npos || underscore + 1 >= link.size()) return link;
  return link.substr(underscore + 1);
}

void AvoidanceParameters::validate(const std::string& source) const {
  in_range(source, "safe_distance", safe_distance, 0.0, 0.5, "m");
  in_range(source, "influence_distance", influence_distance, safe_distance, 1.0, "m");
  in_range(source, "approach_speed", approach_speed, 0.0, 2.0, "m/s");
  in_range(source, "self_safe_distance", self_safe_distance, 0.0, 0.5, "m");
  in_range(source, "self_influence_distance", self_influence_distance, self_safe_distance, 1.0,
           "m");
  in_range(source, "weight", weight, 0.0, 1e6, "");
  in_range(source, "person_hand_radius", person_hand_radius, 0.0, 0.5, "m");
  in_range(source, "person_forearm_radius", person_forearm_radius, 0.0, 0.5, "m");
  in_range(source, "person_upper_arm_radius", person_upper_arm_radius, 0.0, 0.5, "m");
  in_range(source, "person_torso_radius", person_torso_radius, 0.0, 0.5, "m");
  in_range(source, "grip_near", grip_near, 0.0, 1.0, "m");
  in_range(source, "grip_far", grip_far, grip_near, 1.0, "m");
  in_range(source, "rod_top", rod_top, 0.0, 2.0, "m");
  in_range(source, "held_below", held_below, 0.0, 2.0, "m", true);
  in_range(source, "held_above", held_above, 0.0, 2.0, "m", true);
  in_range(source, "rod_radius", rod_radius, 0.0, 0.5, "m");
  if (!std::isfinite(table_height) || table_height < -2.0 || table_height > 2.0) {
    throw Error(source + ": 'avoidance.table_height' must be in [-2, 2] m (got " +
                std::to_string(table_height) + ")");
  }
  in_range(source, "table_safe_distance", table_safe_distance, 0.0, influence_distance, "m");
}

AvoidanceConstraints add_avoidance(task::TaskSpec& spec, const AvoidanceParameters& p) {
  return add_avoidance(spec, p, spec.robot().description().avoid_self);
}

AvoidanceConstraints add_avoidance(
    task::TaskSpec& spec, const AvoidanceParameters& p,
    const std::vector<std::pair<std::string, std::string>>& self_pairs) {
  p.validate("avoidance");
  const model::RobotModel& robot = spec.robot();
  // The robot's capsules as expressions of q, with each link's rank among the links that carry
  // capsules (in chain order: the base 0, the first link 1, ...).
  std::vector<CapsuleExpr> capsules;
  std::vector<std::string> links;  // capsule-carrying links, in model order
  std::vector<int> rank;
  for (const model::Capsule& c : robot.collision_capsules()) {
    if (std::find(links.begin(), links.end(), c.link) == links.end()) links.push_back(c.link);
    // The link's k-th capsule (k ≥ 1) gets the k-th letter after 'a': "link5b", "fingersc".
    const auto earlier = std::count_if(capsules.begin(), capsules.end(),
                                       [&](const CapsuleExpr& e) { return e.link == c.link; });
    const expr::FrameExpr pose = robot.pose(c.link);
    capsules.push_back({c.link,
                        short_link_name(c.link) +
                            (earlier > 0 ? std::string(1, static_cast<char>('a' + earlier)) : ""),
                        pose * expr::constant(c.a), pose * expr::constant(c.b),
                        pose * expr::constant(0.5 * (c.a + c.b)), c.radius, (c.b - c.a).norm()});
    rank.push_back(static_cast<int>(std::find(links.begin(), links.end(), c.link) - links.begin()));
  }

  AvoidanceConstraints out;
  // Robot–person: the capsules from the third link on (the base, the first link and the shoulder
  // stay where the person cannot reach them).
  const expr::ScalarExpr since = spec.time() - expr::input_scalar(AvoidanceInputs::t0);
  const auto moving = [&](const char* point) {
    return expr::input_vector(point) + since * expr::input_vector(AvoidanceInputs::velocity(point));
  };
  const expr::VectorExpr hand_a = moving(AvoidanceInputs::hand_a);
  const expr::VectorExpr hand_b = moving(AvoidanceInputs::hand_b);
  const expr::VectorExpr forearm_a = moving(AvoidanceInputs::forearm_a);
  const expr::VectorExpr forearm_b = moving(AvoidanceInputs::forearm_b);
  const expr::VectorExpr upper_arm_a = moving(AvoidanceInputs::upper_arm_a);
  const expr::VectorExpr upper_arm_b = moving(AvoidanceInputs::upper_arm_b);
  const expr::VectorExpr torso_a = moving(AvoidanceInputs::torso_a);
  const expr::VectorExpr torso_b = moving(AvoidanceInputs::torso_b);
  const expr::VectorExpr rod_a = moving(AvoidanceInputs::rod_a);
  const expr::VectorExpr rod_b = moving(AvoidanceInputs::rod_b);
  // The links holding the rod (no rod rows): the description's hand and fingers; without a
  // description, the last capsule-carrying link.
  const int last_rank = rank.empty() ? -1 : *std::max_element(rank.begin(), rank.end());
  const std::vector<model::Capsule>& model_capsules = robot.collision_capsules();
  const auto grasps = [&](std::size_t i) {
    return robot.has_description() ? robot.description().grasps(model_capsules[i].link)
                                   : rank[i] == last_rank;
  };
  // The fingers' envelope (the description's `fingers`) gets no rows: kept from the person like
  // the links, it stalls reaches the palm alone completes and makes the robot flee a receiver who
  // reaches past its closed fingers (docs/handover.md, "Collision avoidance": measured).
  const auto fingers = [&](std::size_t i) {
    return robot.has_description() && !robot.description().fingers.empty() &&
           model_capsules[i].link == robot.description().fingers;
  };
  for (std::size_t i = 0; i < capsules.size(); ++i) {
    if (rank[i] < 3 || fingers(i)) continue;
    const CapsuleExpr& c = capsules[i];
    if (!grasps(i)) {
      out.rod.push_back("avoid." + c.name + ".rod");
      add_pair(spec, out.rod.back(), c, rod_a, rod_b, p.rod_radius, p.safe_distance,
               p.influence_distance, p);
    }
    out.person_hand.push_back("avoid." + c.name + ".person_hand");
    add_pair(spec, out.person_hand.back(), c, hand_a, hand_b, p.person_hand_radius, p.safe_distance,
             p.influence_distance, p);
    out.person_forearm.push_back("avoid." + c.name + ".person_forearm");
    add_pair(spec, out.person_forearm.back(), c, forearm_a, forearm_b, p.person_forearm_radius,
             p.safe_distance, p.influence_distance, p);
    if (p.upper_arm) {
      out.person_upper_arm.push_back("avoid." + c.name + ".person_upper_arm");
      add_pair(spec, out.person_upper_arm.back(), c, upper_arm_a, upper_arm_b,
               p.person_upper_arm_radius, p.safe_distance, p.influence_distance, p);
    }
    out.person_torso.push_back("avoid." + c.name + ".person_torso");
    add_pair(spec, out.person_torso.back(), c, torso_a, torso_b, p.person_torso_radius,
             p.safe_distance, p.influence_distance, p);
  }
  // The table: each end of every capsule from link 3 on (the fingers' too) above its top plane,
  // guarded by the capsule's lowest possible point (its centre less half its length).
  const bool on_table_links = robot.has_description();
  for (std::size_t i = 0; p.table && i < capsules.size(); ++i) {
    if (rank[i] < 3) continue;
    if (on_table_links) {
      const auto& on = robot.description().on_table;
      if (std::find(on.begin(), on.end(), model_capsules[i].link) != on.end()) continue;
    }
    const CapsuleExpr& c = capsules[i];
    const double above = c.radius + p.table_height;
    task::ConstraintOptions options;
    options.gain = p.approach_speed / (p.influence_distance - p.table_safe_distance);
    options.weight = p.weight;
    options.hard = false;
    options.guard = expr::z(c.centre) - (0.5 * c.length + above);
    options.guard_threshold = p.influence_distance;
    for (const auto& [end, suffix] : {std::pair{c.a, ".a"}, std::pair{c.b, ".b"}}) {
      out.table.push_back("avoid." + c.name + ".table" + suffix);
      spec.add_bounds(out.table.back(), expr::z(end) - above, p.table_safe_distance,
                      task::kUnbounded, options);
    }
  }
  // The rod the robot holds alone: its ends above the table, as the links' (switched on by the
  // skill while it carries the rod; its axis in {tf} an input).
  if (p.table && robot.has_description()) {
    const expr::FrameExpr tool = robot.pose(robot.description().tool);
    const expr::VectorExpr axis =
        expr::rotation(tool) * expr::input_vector(AvoidanceInputs::held_axis);
    task::ConstraintOptions options;
    options.gain = p.approach_speed / (p.influence_distance - p.table_safe_distance);
    options.weight = p.weight;
    options.hard = false;
    for (const auto& [along, suffix] :
         {std::pair{-p.held_below, ".a"}, std::pair{p.held_above, ".b"}}) {
      out.held_rod.push_back("avoid.held_rod.table" + std::string(suffix));
      spec.add_bounds(out.held_rod.back(),
                      expr::z(expr::origin(tool) + along * axis) - (p.rod_radius + p.table_height),
                      p.table_safe_distance, task::kUnbounded, options);
    }
  }

  // Self-collision.
  for (const auto& [first, second] : self_pairs) {
    bool any = false;
    for (std::size_t i = 0; i < capsules.size(); ++i) {
      if (model_capsules[i].link != first) continue;
      for (std::size_t j = 0; j < capsules.size(); ++j) {
        if (model_capsules[j].link != second) continue;
        any = true;
        out.self.push_back("self." + capsules[i].name + "." + capsules[j].name);
        add_pair(spec, out.self.back(), capsules[i], capsules[j].a, capsules[j].b,
                 capsules[j].radius, p.self_safe_distance, p.self_influence_distance, p);
      }
    }
    if (!any) {
      throw Error("avoidance: self-collision pair (" + first + ", " + second +
                  "): a link without a collision capsule");
    }
  }
  return out;
}

}  // namespace baton::handover
