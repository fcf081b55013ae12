#include "baton/handover/parameters.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>

#include "baton/error.hpp"
#include "baton/model/robot_model.hpp"
#include "common/yaml_check.hpp"

namespace baton::handover {

bool Workspace::contains(const expr::Vector3& p, double margin) const noexcept {
  const expr::Vector3 d = p - center;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double forward = c * d.x() + s * d.y();  // x of the workspace frame
  return d.norm() <= radius + margin && forward >= -margin && p.z() >= min_height - margin;
}

double ApproachParameters::limit(double d) const noexcept {
  if (!(d > 0.0)) return contact_speed;
  if (d < contact_distance)
    return contact_speed + (near_speed - contact_speed) * d / contact_distance;
  return std::min(far_speed, near_speed + rise * std::max(d - near_distance, 0.0));
}

double ApproachParameters::limit_near_hand(double d) const noexcept {
  if (!(d > hand_distance)) return hand_speed;
  return std::min(far_speed, hand_speed + rise * (d - hand_distance));
}

double GraspParameters::entry_closure(double rod_radius, double offset) const noexcept {
  const double reach = rod_radius + std::abs(offset) + entry_clearance + finger_radius;
  return std::clamp(1.0 - reach / finger_travel, 0.0, 1.0);
}

Parameters::Parameters() {
  constexpr double pi = std::numbers::pi;
  // Holding the rod upright close to the body, the palm facing forward ({tf} ≈ {w}, at
  // (0.41, 0, 0.62) m): the presenting pose is a short move from here.
  retract_configuration.resize(7);
  retract_configuration << 0.0, -0.9, 0.0, -2.8, 0.0, 3.4, -3 * pi / 4;
  rest_configuration = model::panda_ready_configuration();
  // Present the rod upright, 0.55 m in front at chest height, rotated towards the person.
  present_pose.p = {0.55, 0.0, 0.45};
  present_pose.R = expr::Matrix3::Identity();
}

namespace {

std::string fmt_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void require(bool ok, std::string_view source, const std::string& key, const std::string& rule,
             double value) {
  if (!ok) {
    throw Error(std::string(source) + ": '" + key + "' " + rule + " (got " + fmt_number(value) +
                ")");
  }
}

// lo < v ≤ hi (lo ≤ v ≤ hi with `closed`), with the unit in the message.
void in_range(std::string_view source, const std::string& key, double v, double lo, bool closed,
              double hi, std::string_view unit) {
  if (std::isfinite(v) && (closed ? v >= lo : v > lo) && v <= hi) return;
  std::ostringstream rule;
  rule << "must be in " << (closed ? '[' : '(') << lo << ", " << hi << ']';
  if (!unit.empty()) rule << ' ' << unit;
  require(false, source, key, rule.str(), v);
}

}  // namespace

// The ranges (docs/handover.md, "Parameter ranges"): wide enough for any robot and object a
// handover is meant for, narrow enough that a typo (1e308, a gain of 1e6, a timeout of a year)
// is refused here instead of overflowing the QP or stalling a phase.
void Parameters::validate(std::string_view source) const {
  constexpr double pi = std::numbers::pi;
  const auto gain = [&](const std::string& key, double v) {
    in_range(source, key, v, 0.0, false, 100.0, "1/s");
  };
  const auto weight = [&](const std::string& key, double v, bool zero_ok) {
    in_range(source, key, v, 0.0, zero_ok, 1e6, "");
  };
  gain("reaching.gain_translation", reaching.gain_translation);
  gain("reaching.gain_rotation", reaching.gain_rotation);
  weight("reaching.weight_translation", reaching.weight_translation, false);
  weight("reaching.weight_rotation", reaching.weight_rotation, false);
  weight("reaching.weight_axis_rotation", reaching.weight_axis_rotation, true);
  in_range(source, "reaching.approach_cone", reaching.approach_cone, 0.0, true, pi, "rad");
  in_range(source, "reaching.standoff", reaching.standoff, 0.0, true, 0.3, "m");
  require(reaching.approach_share > 0.0 && reaching.approach_share < 1.0, source,
          "reaching.approach_share", "must be in (0, 1)", reaching.approach_share);
  in_range(source, "reaching.speed", reach_speed, 0.0, false, 2.0, "m/s");
  in_range(source, "reaching.min_duration", reach_min_duration, 0.0, false, 60.0, "s");
  in_range(source, "reaching.approach_speed", reach_approach_speed, 0.0, false, 1.0, "m/s");
  in_range(source, "reaching.contact_depth", reach_contact_depth, 0.0, true, 0.05, "m");
  in_range(source, "reaching.search_time", reach_search.time, 0.0, true, 60.0, "s");
  in_range(source, "reaching.search_speed", reach_search.speed, 0.0, true, 0.1, "m/s");
  in_range(source, "reaching.search_depth", reach_search.depth, 0.0, true, 0.1, "m");
  in_range(source, "reaching.slide_speed", reach_search.slide_speed, 0.0, true, 0.1, "m/s");
  in_range(source, "reaching.slide_length", reach_search.slide_length, 0.0, true, 0.2, "m");
  in_range(source, "approach.far_speed", approach.far_speed, 0.0, false, 2.0, "m/s");
  in_range(source, "approach.near_speed", approach.near_speed, 0.0, false, approach.far_speed,
           "m/s (and at most approach.far_speed)");
  in_range(source, "approach.contact_speed", approach.contact_speed, 0.0, false,
           approach.near_speed, "m/s (and at most approach.near_speed)");
  in_range(source, "approach.near_distance", approach.near_distance, 0.0, true, 1.0, "m");
  in_range(source, "approach.contact_distance", approach.contact_distance, 0.0, false,
           std::max(approach.near_distance, 1e-3), "m (and at most approach.near_distance)");
  in_range(source, "approach.rise", approach.rise, 0.0, false, 100.0, "(m/s)/m");
  in_range(source, "approach.hand_distance", approach.hand_distance, 0.0, true, 1.0, "m");
  in_range(source, "approach.hand_speed", approach.hand_speed, 0.0, false, approach.far_speed,
           "m/s (and at most approach.far_speed)");
  in_range(source, "approach.mean_speed", approach.mean_speed, 0.0, false, 2.0, "m/s");
  in_range(source, "approach.min_duration", approach.min_duration, 0.0, false, 60.0, "s");
  in_range(source, "grasp.closing_time", grasp.closing_time, 0.0, false, 10.0, "s");
  in_range(source, "grasp.after_contact", grasp.after_contact, 0.0, true, grasp.closing_time,
           "s (and at most grasp.closing_time)");
  in_range(source, "grasp.capture_distance", grasp.capture_distance, 0.0, false, 0.2, "m");
  in_range(source, "grasp.axial_tolerance", grasp.axial_tolerance, 0.0, true, 0.2, "m");
  in_range(source, "grasp.finger_travel", grasp.finger_travel, 0.0, false, 0.5, "m");
  in_range(source, "grasp.finger_radius", grasp.finger_radius, 0.0, true, 0.1, "m");
  in_range(source, "grasp.finger_half_length", grasp.finger_half_length, 0.0, true, 0.2, "m");
  in_range(source, "grasp.finger_ahead", grasp.finger_ahead, -0.2, true, 0.2, "m");
  in_range(source, "grasp.entry_clearance", grasp.entry_clearance, 0.0, true, 0.1, "m");
  in_range(source, "grasp.hold_band", grasp.hold_band, 0.0, true, 1.0, "(closure 0 … 1)");
  in_range(source, "reaching.lost_timeout", object_lost_timeout, 0.0, false, 60.0, "s");
  in_range(source, "reaching.lost_near_distance", object_lost_near_distance, 0.0, true, 2.0, "m");
  in_range(source, "reaching.lost_near_timeout", object_lost_near_timeout, 0.0, false, 60.0, "s");
  in_range(source, "reaching.lost_near_speed", object_lost_near_speed, 0.0, true, 10.0, "m/s");
  gain("passing.gain_translation", passing.gain_translation);
  gain("passing.gain_rotation", passing.gain_rotation);
  gain("passing.gain_force", passing.gain_force);
  gain("passing.gain_moment", passing.gain_moment);
  weight("passing.weight_translation", passing.weight_translation, false);
  weight("passing.weight_rotation", passing.weight_rotation, false);
  weight("passing.weight_force", passing.weight_force, false);
  weight("passing.weight_moment", passing.weight_moment, false);
  for (int i = 0; i < 3; ++i) {
    std::ostringstream index_text;
    index_text << '[' << i << ']';
    const std::string index = index_text.str();
    in_range(source, "passing.stiffness_force" + index, passing.stiffness_force[i], 0.0, false, 1e5,
             "N/m");
    in_range(source, "passing.stiffness_moment" + index, passing.stiffness_moment[i], 0.0, false,
             1e4, "N·m/rad");
    in_range(source, "passing.desired_force" + index, passing.desired_force[i], -100.0, true, 100.0,
             "N");
    in_range(source, "passing.desired_moment" + index, passing.desired_moment[i], -10.0, true, 10.0,
             "N·m");
  }
  in_range(source, "passing.timeout", passing_timeout, 0.0, false, 600.0, "s");
  in_range(source, "passing.load_time", load_time, 0.0, true, 10.0, "s");
  require(load_time < passing_timeout, source, "passing.load_time",
          "must be shorter than passing.timeout", load_time);
  in_range(source, "release.window", release.window, 0.01, true, 2.0, "s");
  in_range(source, "release.min_motion", release.min_motion, 0.0, false, 0.05, "m");
  in_range(source, "release.max_stiffness", release.max_stiffness, 0.0, false, 1e4, "N/m");
  in_range(source, "release.max_side_force", release.max_side_force, 0.0, false, 50.0, "N");
  in_range(source, "release.min_mass", release.min_mass, 0.0, true, 10.0, "kg");
  in_range(source, "release.max_mass", release.max_mass, release.min_mass, false, 10.0, "kg");
  in_range(source, "release.let_go_load", release.let_go_load, 0.0, true, 50.0, "N");
  in_range(source, "release.let_go_sag", release.let_go_sag, 0.0, true, 0.05, "m");
  in_range(source, "release.let_go_steady", release.let_go_steady, 0.0, true, 50.0, "N");
  in_range(source, "release.let_go_settle", release.let_go_settle, 0.0, true, 5.0, "s");
  in_range(source, "release.confirm_time", release.confirm_time, 0.0, true, 2.0, "s");
  in_range(source, "release.pivot_lever", release.pivot_lever, 0.0, true, 1.0, "m");
  in_range(source, "release.probe_time", release.probe_time, 0.0, true, 10.0, "s");
  in_range(source, "release.probe_lift", release.probe_lift, 0.0, true, 0.02, "m");
  in_range(source, "release.probe_duration", release.probe_duration, 0.0, false, 10.0, "s");
  in_range(source, "release.probe_load", release.probe_load, 0.0, true, 50.0, "N");
  in_range(source, "release.check_push", release.check_push, 0.0, true, 20.0, "N");
  in_range(source, "release.check_rise_push", release.check_rise_push, 0.0, true, 20.0, "N");
  in_range(source, "release.check_sink", release.check_sink, 0.0, false, 0.02, "m");
  in_range(source, "release.check_timeout", release.check_timeout, 0.0, false, 10.0, "s");
  in_range(source, "release.lift_rate", release.lift_rate, 0.0, true, 10.0, "kg/s");
  in_range(source, "release.lift_lead", release.lift_lead, 0.0, true, 5.0, "s");
  in_range(source, "release.lift_rise", release.lift_rise, 0.0, true, 0.1, "m");
  in_range(source, "release.closing_spread_cap", release.closing_spread_cap, 0.0, true, 0.1, "m");
  in_range(source, "release.closing_watch_distance", release.closing_watch_distance, 0.0, true, 0.5,
           "m");
  in_range(source, "release.lift_turn", release.lift_turn, 0.0, true, 1.0, "");
  in_range(source, "release.watch_distance", release.watch_distance, 0.0, true, 0.5, "m");
  in_range(source, "release.resist_force", release.resist_force, 0.0, false, 50.0, "N");
  in_range(source, "release.resist_time", release.resist_time, 0.0, true, 1.0, "s");
  in_range(source, "drop.fall", drop.fall, 0.0, false, 1.0, "m");
  in_range(source, "drop.window", drop.window, 0.01, true, 2.0, "s");
  in_range(source, "drop.filter_cutoff", drop.filter_cutoff, 0.0, false, 250.0, "Hz");
  in_range(source, "drop.max_side_share", drop.max_side_share, 0.0, true, 10.0, "");
  const TransferPredictionParameters& tp = prediction;
  in_range(source, "prediction.position_cutoff", tp.position_cutoff, 0.0, false, 250.0, "Hz");
  in_range(source, "prediction.velocity_cutoff", tp.velocity_cutoff, 0.0, false, 250.0, "Hz");
  in_range(source, "prediction.onset_speed", tp.onset_speed, 0.0, false, 1.0, "m/s");
  in_range(source, "prediction.min_peak_speed", tp.min_peak_speed, 0.0, true, 5.0, "m/s");
  in_range(source, "prediction.min_distance", tp.min_distance, 0.0, false, 1.0, "m");
  in_range(source, "prediction.peak_drop", tp.peak_drop, 0.0, false, 1.0, "");
  in_range(source, "prediction.tolerance", tp.tolerance, 0.0, false, 1.0, "");
  in_range(source, "prediction.max_lead", tp.max_lead, 0.0, true, 1.0, "m");
  in_range(source, "prediction.full_weight_share", tp.full_weight_share, 0.0, false, 1.0, "");
  in_range(source, "prediction.lead_cutoff", tp.lead_cutoff, 0.0, false, 250.0, "Hz");
  gain("retracting.gain", retracting.gain);
  weight("retracting.weight", retracting.weight, false);
  in_range(source, "retracting.speed", retract_speed, 0.0, false, 2.5, "rad/s");
  in_range(source, "retracting.wrist_speed", retract_wrist_speed, 0.0, false, 2.5, "rad/s");
  in_range(source, "retracting.min_duration", retract_min_duration, 0.0, false, 60.0, "s");
  in_range(source, "workspace.radius", workspace.radius, 0.0, false, 2.0, "m");
  in_range(source, "workspace.min_height", workspace.min_height, -10.0, true, 10.0, "m");
  in_range(source, "workspace.hysteresis", workspace.hysteresis, 0.0, true, 0.5, "m");
  in_range(source, "workspace.yaw", workspace.yaw, -2.0 * pi, true, 2.0 * pi, "rad");
  in_range(source, "intent.filter_cutoff", intent_filter_cutoff, 0.0, false, 250.0, "Hz");
  in_range(source, "intent.enter_time", intent_enter_time, 0.0, true, 5.0, "s");
  in_range(source, "intent.leave_time", intent_leave_time, 0.0, true, 5.0, "s");
  in_range(source, "intent.motion", intent_motion, 0.0, true, 1.0, "m");
  in_range(source, "intent.settle_time", intent_settle_time, 0.0, true, 5.0, "s");
  in_range(source, "intent.tracker_filter_cutoff", tracker_filter_cutoff, 0.0, false, 250.0, "Hz");
  in_range(source, "intent.withdraw_distance", withdraw_distance, 0.0, false, 1.0, "m");
  in_range(source, "intent.withdraw_time", withdraw_time, 0.0, true, 5.0, "s");
  in_range(source, "thresholds.contact", contact_threshold, 0.0, false, 50.0, "N");
  in_range(source, "thresholds.release", release_threshold, 0.0, false, 50.0, "N");
  in_range(source, "thresholds.give_release", give_release_threshold, 0.0, false, 100.0, "N");
  require(std::isfinite(filter_cutoff) && filter_cutoff > 0.0 && filter_cutoff < 250.0, source,
          "wrench.filter_cutoff", "must be in (0, 250) Hz (below a quarter of the 1 kHz rate)",
          filter_cutoff);
  in_range(source, "wrench.hand_mass", hand_mass, 0.0, true, 10.0, "kg");
  in_range(source, "wrench.object_mass", object_mass, 0.0, true, 10.0, "kg");
  in_range(source, "wrench.gravity", gravity, 0.0, false, 20.0, "m/s²");
  in_range(source, "wrench.tare_distance", tare_distance, 0.0, true, 1.0, "m");
  in_range(source, "wrench.tare_axis_distance", tare_axis_distance, 0.0, true, 1.0, "m");
  in_range(source, "thresholds.contact_distance", contact_distance, 0.0, false, 0.5, "m");
  in_range(source, "thresholds.grasp_check_distance", grasp_check_distance, 0.0, false, 0.5, "m");
  in_range(source, "thresholds.push", push_force, contact_threshold, false, 100.0, "N");
  in_range(source, "thresholds.finger_push", finger_push_force, contact_threshold, false,
           push_force, "N (and at most thresholds.push)");
  in_range(source, "thresholds.push_time", push_time, 0.0, true, 5.0, "s");
  in_range(source, "thresholds.press_time", press_time, 0.0, true, 5.0, "s");
  in_range(source, "thresholds.press_beside_time", press_beside_time, 0.0, true, 5.0, "s");
  for (int i = 0; i < 3; ++i) {
    in_range(source, "workspace.center", workspace.center[i], -10.0, true, 10.0, "m");
    in_range(source, "wrench.hand_com", hand_com[i], -1.0, true, 1.0, "m");
    in_range(source, "presenting.position", present_pose.p[i], -10.0, true, 10.0, "m");
  }
  const auto check_q = [&](const Eigen::VectorXd& q, const char* key) {
    require(q.size() == 7, source, key, "needs 7 joint values", static_cast<double>(q.size()));
    for (int i = 0; i < q.size(); ++i)
      in_range(source, key, q[i], -2.0 * pi, true, 2.0 * pi, "rad");
  };
  avoidance.validate(std::string(source));
  grasp_choice.validate(source);
  check_q(retract_configuration, "retracting.configuration");
  check_q(rest_configuration, "idle.rest_configuration");
}

namespace {

using Setter = std::function<void(const YAML::Node&, const std::string& key)>;

double number(const YAML::Node& node, const std::string& key, std::string_view source) {
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    throw Error(std::string(source) + ": '" + key + "' is not a number");
  }
}

std::vector<double> numbers(const YAML::Node& node, const std::string& key, std::string_view source,
                            std::size_t count) {
  if (!node.IsSequence() || node.size() != count) {
    throw Error(std::string(source) + ": '" + key + "' needs a list of " + std::to_string(count) +
                " numbers");
  }
  std::vector<double> out;
  for (const auto& item : node)
    out.push_back(number(item, key, source));
  return out;
}

expr::Vector3 vector3(const YAML::Node& node, const std::string& key, std::string_view source) {
  const auto v = numbers(node, key, source, 3);
  return {v[0], v[1], v[2]};
}

Profile profile(const YAML::Node& node, const std::string& key, std::string_view source) {
  const auto text = node.as<std::string>();
  if (text == "linear") return Profile::linear;
  if (text == "minimum_jerk") return Profile::minimum_jerk;
  throw Error(std::string(source) + ": '" + key + "' must be 'linear' or 'minimum_jerk' (got '" +
              text + "')");
}

void apply(const YAML::Node& root, Parameters& p, std::string_view source) {
  const auto d = [&](double& field) {
    return Setter(
        [&, source](const YAML::Node& n, const std::string& k) { field = number(n, k, source); });
  };
  const auto whole = [&](int& field) {
    return Setter([&, source](const YAML::Node& n, const std::string& k) {
      const double v = number(n, k, source);
      if (!(std::abs(v) < 1e6) || v != std::round(v)) {
        throw Error(std::string(source) + ": '" + k + "' must be a whole number");
      }
      field = static_cast<int>(v);
    });
  };
  const auto flag = [&](bool& field) {
    return Setter([&, source](const YAML::Node& n, const std::string& k) {
      try {
        field = n.as<bool>();
      } catch (const YAML::Exception&) {
        throw Error(std::string(source) + ": '" + k + "' must be true or false");
      }
    });
  };
  const auto v3 = [&](expr::Vector3& field) {
    return Setter(
        [&, source](const YAML::Node& n, const std::string& k) { field = vector3(n, k, source); });
  };
  const auto q7 = [&](Eigen::VectorXd& field) {
    return Setter([&, source](const YAML::Node& n, const std::string& k) {
      const auto v = numbers(n, k, source, 7);
      field = Eigen::Map<const Eigen::VectorXd>(v.data(), 7);
    });
  };
  const auto prof = [&](Profile& field) {
    return Setter(
        [&, source](const YAML::Node& n, const std::string& k) { field = profile(n, k, source); });
  };
  const std::map<std::string, std::map<std::string, Setter>> sections = {
      {"reaching",
       {{"gain_translation", d(p.reaching.gain_translation)},
        {"gain_rotation", d(p.reaching.gain_rotation)},
        {"weight_translation", d(p.reaching.weight_translation)},
        {"weight_rotation", d(p.reaching.weight_rotation)},
        {"weight_axis_rotation", d(p.reaching.weight_axis_rotation)},
        {"approach_cone", d(p.reaching.approach_cone)},
        {"standoff", d(p.reaching.standoff)},
        {"approach_share", d(p.reaching.approach_share)},
        {"profile", prof(p.reaching.profile)},
        {"speed", d(p.reach_speed)},
        {"min_duration", d(p.reach_min_duration)},
        {"approach_speed", d(p.reach_approach_speed)},
        {"contact_depth", d(p.reach_contact_depth)},
        {"search_time", d(p.reach_search.time)},
        {"search_speed", d(p.reach_search.speed)},
        {"search_depth", d(p.reach_search.depth)},
        {"slide_speed", d(p.reach_search.slide_speed)},
        {"slide_length", d(p.reach_search.slide_length)},
        {"lost_timeout", d(p.object_lost_timeout)},
        {"lost_near_distance", d(p.object_lost_near_distance)},
        {"lost_near_timeout", d(p.object_lost_near_timeout)},
        {"lost_near_speed", d(p.object_lost_near_speed)}}},
      {"approach",
       {{"shaped", flag(p.approach.shaped)},
        {"far_speed", d(p.approach.far_speed)},
        {"near_speed", d(p.approach.near_speed)},
        {"contact_speed", d(p.approach.contact_speed)},
        {"near_distance", d(p.approach.near_distance)},
        {"contact_distance", d(p.approach.contact_distance)},
        {"rise", d(p.approach.rise)},
        {"hand_distance", d(p.approach.hand_distance)},
        {"hand_speed", d(p.approach.hand_speed)},
        {"hand_limit", flag(p.approach.hand_limit)},
        {"mean_speed", d(p.approach.mean_speed)},
        {"min_duration", d(p.approach.min_duration)}}},
      {"grasp",
       {{"anticipate", flag(p.grasp.anticipate)},
        {"closing_time", d(p.grasp.closing_time)},
        {"after_contact", d(p.grasp.after_contact)},
        {"capture_distance", d(p.grasp.capture_distance)},
        {"axial_tolerance", d(p.grasp.axial_tolerance)},
        {"finger_travel", d(p.grasp.finger_travel)},
        {"finger_radius", d(p.grasp.finger_radius)},
        {"finger_half_length", d(p.grasp.finger_half_length)},
        {"finger_ahead", d(p.grasp.finger_ahead)},
        {"entry_clearance", d(p.grasp.entry_clearance)},
        {"hold_band", d(p.grasp.hold_band)}}},
      {"passing",
       {{"gain_translation", d(p.passing.gain_translation)},
        {"gain_rotation", d(p.passing.gain_rotation)},
        {"gain_force", d(p.passing.gain_force)},
        {"gain_moment", d(p.passing.gain_moment)},
        {"weight_translation", d(p.passing.weight_translation)},
        {"weight_rotation", d(p.passing.weight_rotation)},
        {"weight_force", d(p.passing.weight_force)},
        {"weight_moment", d(p.passing.weight_moment)},
        {"stiffness_force", v3(p.passing.stiffness_force)},
        {"stiffness_moment", v3(p.passing.stiffness_moment)},
        {"desired_force", v3(p.passing.desired_force)},
        {"desired_moment", v3(p.passing.desired_moment)},
        {"timeout", d(p.passing_timeout)},
        {"load_time", d(p.load_time)}}},
      {"release",
       {{"window", d(p.release.window)},
        {"min_motion", d(p.release.min_motion)},
        {"max_stiffness", d(p.release.max_stiffness)},
        {"pivot_lever", d(p.release.pivot_lever)},
        {"max_side_force", d(p.release.max_side_force)},
        {"min_mass", d(p.release.min_mass)},
        {"max_mass", d(p.release.max_mass)},
        {"let_go_load", d(p.release.let_go_load)},
        {"let_go_sag", d(p.release.let_go_sag)},
        {"let_go_steady", d(p.release.let_go_steady)},
        {"let_go_settle", d(p.release.let_go_settle)},
        {"confirm_time", d(p.release.confirm_time)},
        {"probe_time", d(p.release.probe_time)},
        {"probe_lift", d(p.release.probe_lift)},
        {"probe_duration", d(p.release.probe_duration)},
        {"probe_load", d(p.release.probe_load)},
        {"check_push", d(p.release.check_push)},
        {"check_rise_push", d(p.release.check_rise_push)},
        {"check_sink", d(p.release.check_sink)},
        {"check_timeout", d(p.release.check_timeout)},
        {"lift_rate", d(p.release.lift_rate)},
        {"lift_lead", d(p.release.lift_lead)},
        {"lift_rise", d(p.release.lift_rise)},
        {"closing_spread_cap", d(p.release.closing_spread_cap)},
        {"closing_watch_distance", d(p.release.closing_watch_distance)},
        {"lift_turn", d(p.release.lift_turn)},
        {"watch_distance", d(p.release.watch_distance)},
        {"resist_force", d(p.release.resist_force)},
        {"resist_time", d(p.release.resist_time)}}},
      {"drop",
       {{"fall", d(p.drop.fall)},
        {"window", d(p.drop.window)},
        {"filter_cutoff", d(p.drop.filter_cutoff)},
        {"max_side_share", d(p.drop.max_side_share)}}},
      {"prediction",
       {{"enabled", flag(p.prediction.enabled)},
        {"position_cutoff", d(p.prediction.position_cutoff)},
        {"velocity_cutoff", d(p.prediction.velocity_cutoff)},
        {"onset_speed", d(p.prediction.onset_speed)},
        {"min_peak_speed", d(p.prediction.min_peak_speed)},
        {"min_distance", d(p.prediction.min_distance)},
        {"peak_drop", d(p.prediction.peak_drop)},
        {"tolerance", d(p.prediction.tolerance)},
        {"max_lead", d(p.prediction.max_lead)},
        {"full_weight_share", d(p.prediction.full_weight_share)},
        {"lead_cutoff", d(p.prediction.lead_cutoff)}}},
      {"intent",
       {{"filter_cutoff", d(p.intent_filter_cutoff)},
        {"enter_time", d(p.intent_enter_time)},
        {"leave_time", d(p.intent_leave_time)},
        {"motion", d(p.intent_motion)},
        {"settle_time", d(p.intent_settle_time)},
        {"tracker_filter_cutoff", d(p.tracker_filter_cutoff)},
        {"withdraw_distance", d(p.withdraw_distance)},
        {"withdraw_time", d(p.withdraw_time)}}},
      {"retracting",
       {{"gain", d(p.retracting.gain)},
        {"weight", d(p.retracting.weight)},
        {"profile", prof(p.retracting.profile)},
        {"speed", d(p.retract_speed)},
        {"wrist_speed", d(p.retract_wrist_speed)},
        {"upright", flag(p.retract_upright)},
        {"min_duration", d(p.retract_min_duration)},
        {"configuration", q7(p.retract_configuration)}}},
      {"presenting",
       {{"position", v3(p.present_pose.p)},
        {"rpy", Setter([&, source](const YAML::Node& n, const std::string& k) {
           const expr::Vector3 rpy = vector3(n, k, source);
           p.present_pose.R = (Eigen::AngleAxisd(rpy.z(), expr::Vector3::UnitZ()) *
                               Eigen::AngleAxisd(rpy.y(), expr::Vector3::UnitY()) *
                               Eigen::AngleAxisd(rpy.x(), expr::Vector3::UnitX()))
                                  .toRotationMatrix();
         })}}},
      {"idle", {{"rest_configuration", q7(p.rest_configuration)}}},
      {"workspace",
       {{"center", v3(p.workspace.center)},
        {"yaw", d(p.workspace.yaw)},
        {"radius", d(p.workspace.radius)},
        {"min_height", d(p.workspace.min_height)},
        {"hysteresis", d(p.workspace.hysteresis)}}},
      {"thresholds",
       {{"contact", d(p.contact_threshold)},
        {"release", d(p.release_threshold)},
        {"give_release", d(p.give_release_threshold)},
        {"contact_distance", d(p.contact_distance)},
        {"grasp_check_distance", d(p.grasp_check_distance)},
        {"push", d(p.push_force)},
        {"push_time", d(p.push_time)},
        {"finger_push", d(p.finger_push_force)},
        {"press_time", d(p.press_time)},
        {"press_beside_time", d(p.press_beside_time)}}},
      {"avoidance",
       {{"enabled", flag(p.avoidance.enabled)},
        {"safe_distance", d(p.avoidance.safe_distance)},
        {"influence_distance", d(p.avoidance.influence_distance)},
        {"approach_speed", d(p.avoidance.approach_speed)},
        {"self_safe_distance", d(p.avoidance.self_safe_distance)},
        {"self_influence_distance", d(p.avoidance.self_influence_distance)},
        {"weight", d(p.avoidance.weight)},
        {"person_hand_radius", d(p.avoidance.person_hand_radius)},
        {"person_forearm_radius", d(p.avoidance.person_forearm_radius)},
        {"person_upper_arm_radius", d(p.avoidance.person_upper_arm_radius)},
        {"person_torso_radius", d(p.avoidance.person_torso_radius)},
        {"grip_near", d(p.avoidance.grip_near)},
        {"grip_far", d(p.avoidance.grip_far)},
        {"rod_top", d(p.avoidance.rod_top)},
        {"held_below", d(p.avoidance.held_below)},
        {"held_above", d(p.avoidance.held_above)},
        {"rod_radius", d(p.avoidance.rod_radius)},
        {"table", flag(p.avoidance.table)},
        {"upper_arm", flag(p.avoidance.upper_arm)},
        {"table_height", d(p.avoidance.table_height)},
        {"table_safe_distance", d(p.avoidance.table_safe_distance)}}},
      {"grasp_choice",
       {{"enabled", flag(p.grasp_choice.enabled)},
        {"members", whole(p.grasp_choice.members)},
        {"spread", d(p.grasp_choice.spread)},
        {"ik_iterations", whole(p.grasp_choice.ik_iterations)},
        {"ik_damping", d(p.grasp_choice.ik_damping)},
        {"limit_margin", d(p.grasp_choice.limit_margin)},
        {"clearance", d(p.grasp_choice.clearance)},
        {"path_clearance", d(p.grasp_choice.path_clearance)},
        {"weight_reach", d(p.grasp_choice.weight_reach)},
        {"weight_limit", d(p.grasp_choice.weight_limit)},
        {"weight_person", d(p.grasp_choice.weight_person)},
        {"weight_rod", d(p.grasp_choice.weight_rod)},
        {"weight_path", d(p.grasp_choice.weight_path)},
        {"weight_side", d(p.grasp_choice.weight_side)},
        {"weight_rotation", d(p.grasp_choice.weight_rotation)},
        {"hysteresis", d(p.grasp_choice.hysteresis)},
        {"replan_distance", d(p.grasp_choice.replan_distance)},
        {"replan_angle", d(p.grasp_choice.replan_angle)}}},
      {"wrench",
       {{"filter_cutoff", d(p.filter_cutoff)},
        {"hand_mass", d(p.hand_mass)},
        {"hand_com", v3(p.hand_com)},
        {"object_mass", d(p.object_mass)},
        {"gravity", d(p.gravity)},
        {"tare_distance", d(p.tare_distance)},
        {"tare_axis_distance", d(p.tare_axis_distance)}}},
  };
  if (!root || root.IsNull()) return;
  if (!root.IsMap()) throw Error(std::string(source) + ": expected a mapping of sections");
  for (const auto& entry : root) {
    const auto section = entry.first.as<std::string>();
    if (section == "robot_to_human") {
      try {
        p.robot_to_human = entry.second.as<bool>();
      } catch (const YAML::Exception&) {
        throw Error(std::string(source) + ": 'robot_to_human' must be true or false");
      }
      continue;
    }
    const auto it = sections.find(section);
    if (it == sections.end()) throw Error(std::string(source) + ": unknown key '" + section + "'");
    if (!entry.second.IsMap()) {
      throw Error(std::string(source) + ": '" + section + "' must be a mapping");
    }
    for (const auto& field : entry.second) {
      const auto name = field.first.as<std::string>();
      const std::string key = section + "." + name;
      const auto setter = it->second.find(name);
      if (setter == it->second.end())
        throw Error(std::string(source) + ": unknown key '" + key + "'");
      setter->second(field.second, key);
    }
  }
}

}  // namespace

Parameters parse_parameters(std::string_view yaml, std::string_view source) {
  const YAML::Node root = common::load_yaml(yaml, source);
  Parameters p;
  apply(root, p, source);
  p.validate(source);
  return p;
}

Parameters load_parameters(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error("cannot read parameter file '" + file.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_parameters(text.str(), file.string());
}

}  // namespace baton::handover
