#include "baton/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include "baton/error.hpp"
#include "baton/sim/geometry.hpp"
#include "common/yaml_check.hpp"

namespace baton::sim {

namespace {

// Ranges of the evaluation world's sensor keys (docs/sim.md, "Sensors").
constexpr double kMaxLatencyJitter = 0.05;       // [s]
constexpr double kMaxTrackerDistance = 20.0;     // [m]
constexpr double kMaxCalibrationShift = 0.05;    // [m]
constexpr double kMaxCalibrationAngle = 0.175;   // [rad] (10°)
constexpr double kMaxModelErrorMass = 5.0;       // [kg]
constexpr double kMaxModelErrorDamping = 100.0;  // [N·s/m]
// Positions the person's and the hand's keys can mean (an offer at 1e300 m would run a trial to a
// timeout).
constexpr double kMaxPersonDistance =
    10.0;                                  // [m] from the robot's base, for the person's positions
constexpr double kMaxHandComOffset = 0.5;  // [m] the hand's centre of mass from {tf}

using Field = std::pair<const char*, std::function<void(const YAML::Node&, const std::string&)>>;

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error(source_ + ": key '" + key + "': " + what);
  }
  /// The same with the node's line.
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& what) const {
    if (node.Mark().is_null()) fail(key, what);
    throw Error(source_ + ":" + std::to_string(node.Mark().line + 1) + ": key '" + key +
                "': " + what);
  }

  // Reads a map: each key must be one of `fields`.
  void map(const YAML::Node& node, const std::string& path, const std::vector<Field>& fields) {
    if (!node.IsMap()) fail(node, path.empty() ? "<root>" : path, "expected a map");
    for (const auto& entry : node) {
      const std::string key = entry.first.as<std::string>();
      const std::string full = path.empty() ? key : path + "." + key;
      bool known = false;
      for (const auto& [name, handler] : fields) {
        if (key == name) {
          try {
            handler(entry.second, full);
          } catch (const YAML::Exception& e) {
            // e.g. a list where a name is expected
            fail(entry.second, full, std::string("wrong type (").append(e.msg).append(")"));
          }
          known = true;
          break;
        }
      }
      if (!known) fail(entry.first, full, "unknown key");
    }
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected a number");
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, key, "expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(node, key, "not a finite number");
    return v;
  }

  bool boolean(const YAML::Node& node, const std::string& key) const {
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(node, key, "expected true or false");
    }
  }

  Eigen::VectorXd vector(const YAML::Node& node, const std::string& key, int size) const {
    if (!node.IsSequence() || (size >= 0 && static_cast<int>(node.size()) != size)) {
      fail(node, key,
           size >= 0 ? "expected a list of " + std::to_string(size) + " numbers"
                     : "expected a list of numbers");
    }
    Eigen::VectorXd v(static_cast<Eigen::Index>(node.size()));
    for (std::size_t i = 0; i < node.size(); ++i) {
      v[static_cast<Eigen::Index>(i)] = number(node[i], key + "[" + std::to_string(i) + "]");
    }
    return v;
  }

  expr::Vector3 vec3(const YAML::Node& node, const std::string& key) const {
    return vector(node, key, 3);
  }

  // A setter for a double field.
  Field num(const char* name, double& target) {
    return {name,
            [this, &target](const YAML::Node& n, const std::string& k) { target = number(n, k); }};
  }
  // A double field checked against [lo, hi] where it is read (the message has the line).
  Field num_in(const char* name, double& target, double lo, double hi) {
    return {name, [this, &target, lo, hi](const YAML::Node& n, const std::string& k) {
              const double v = number(n, k);
              if (!(v >= lo && v <= hi)) {
                std::ostringstream os;
                os << v << " is out of range [" << lo << ", " << hi << "]";
                fail(n, k, os.str());
              }
              target = v;
            }};
  }
  Field v3(const char* name, expr::Vector3& target) {
    return {name,
            [this, &target](const YAML::Node& n, const std::string& k) { target = vec3(n, k); }};
  }
  Field flag(const char* name, bool& target) {
    return {name,
            [this, &target](const YAML::Node& n, const std::string& k) { target = boolean(n, k); }};
  }

  const std::string& source() const { return source_; }

  // Sensor keys (tracker:, wrench:): type and range checked as they are read, the message naming
  // the file, the line and the key.
  [[noreturn]] void fail_at(const YAML::Node& node, const std::string& key,
                            const std::string& what) const {
    fail(node, key, what);
  }
  double number_at(const YAML::Node& node, const std::string& key, double lo, double hi) const {
    double v = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v)) {
      fail_at(node, key,
              "expected a number" +
                  (node.IsScalar() ? ", got '" + node.Scalar() + "'" : std::string()));
    }
    if (!std::isfinite(v)) fail_at(node, key, "not a finite number");
    if (!(v >= lo && v <= hi)) fail_at(node, key, out_of_range(v, lo, hi));
    return v;
  }
  // A 3-vector whose norm is at most `max_norm`.
  expr::Vector3 vec3_at(const YAML::Node& node, const std::string& key, double max_norm) const {
    if (!node.IsSequence() || node.size() != 3) fail_at(node, key, "expected a list of 3 numbers");
    const double inf = std::numeric_limits<double>::infinity();
    expr::Vector3 v;
    for (std::size_t i = 0; i < 3; ++i) {
      v[static_cast<Eigen::Index>(i)] =
          number_at(node[i], key + "[" + std::to_string(i) + "]", -inf, inf);
    }
    if (!(v.norm() <= max_norm)) {
      std::ostringstream os;
      os << "norm " << v.norm() << " is out of range [0, " << max_norm << "]";
      fail_at(node, key, os.str());
    }
    return v;
  }
  Field num_at(const char* name, double& target, double lo, double hi) {
    return {name, [this, &target, lo, hi](const YAML::Node& n, const std::string& k) {
              target = number_at(n, k, lo, hi);
            }};
  }
  Field v3_at(const char* name, expr::Vector3& target, double max_norm) {
    return {name, [this, &target, max_norm](const YAML::Node& n, const std::string& k) {
              target = vec3_at(n, k, max_norm);
            }};
  }
  Field flag_at(const char* name, bool& target) {
    return {name, [this, &target](const YAML::Node& n, const std::string& k) {
              if (!n.IsScalar() || !YAML::convert<bool>::decode(n, target)) {
                fail_at(n, k, "expected true or false");
              }
            }};
  }
  static std::string out_of_range(double v, double lo, double hi) {
    std::ostringstream os;
    os << v << " is out of range [" << lo << ", " << hi << "]";
    return os.str();
  }

 private:
  std::string source_;
};

// Orientation keys of a pose: rod_axis (z of {obj}) or rpy (full orientation).
Field orientation_axis(Reader& r, const char* name, expr::Matrix3& R) {
  return {name, [&r, &R](const YAML::Node& n, const std::string& k) {
            const expr::Vector3 axis = r.vec3(n, k);
            if (axis.norm() < 1e-9) r.fail(k, "the rod axis must not be zero");
            R = rotation_with_z(axis, expr::Vector3::UnitX());
          }};
}
Field orientation_rpy(Reader& r, const char* name, expr::Matrix3& R) {
  return {name, [&r, &R](const YAML::Node& n, const std::string& k) {
            const expr::Vector3 rpy = r.vec3(n, k);
            R = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
          }};
}

void parse(const YAML::Node& root, Reader& r, Scenario& s) {
  if (!root || root.IsNull()) return;
  RodParams& rod = s.rod;
  HandParams& hand = s.hand;
  ContactParams& c = s.contact;
  HumanParams& h = s.human;
  TrackerParams& tr = s.tracker;
  WrenchParams& w = s.wrench;
  WorldParams& world = s.world;
  r.map(
      root, "",
      {
          {"name", [&](const YAML::Node& n, const std::string&) { s.name = n.as<std::string>(); }},
          {"seed",
           [&](const YAML::Node& n, const std::string& k) {
             const double v = r.number(n, k);
             if (v < 0 || v != std::floor(v) || v > 9.0e15) r.fail(k, "expected an integer >= 0");
             s.seed = static_cast<std::uint64_t>(v);
           }},
          r.num("duration", s.duration),
          r.num("dt", s.dt),
          {"q0", [&](const YAML::Node& n, const std::string& k) { s.q0 = r.vector(n, k, -1); }},
          {"world",
           [&](const YAML::Node& n, const std::string& k) {
             const auto kind = [&](const YAML::Node& v, const std::string& kk) {
               const auto parsed = world_kind_from_string(v.IsScalar() ? v.Scalar() : "");
               if (!parsed) r.fail_at(v, kk, "expected kinematic or mujoco");
               world.kind = *parsed;
             };
             if (n.IsScalar()) {
               kind(n, k);
             } else {
               r.map(n, k,
                     {{"kind", kind}, r.num_in("table_height", world.table_height, -2.0, 1.0)});
             }
           }},
          {"rod",
           [&](const YAML::Node& n, const std::string& k) {
             r.map(
                 n, k,
                 {r.num("radius", rod.radius), r.num("length", rod.length), r.num("mass", rod.mass),
                  r.num("grasp_height", rod.grasp_height), r.num("grip_height", rod.grip_height),
                  r.num_in("com_height", rod.com_height, 0.0, 1.0)});
           }},
          {"hand",
           [&](const YAML::Node& n, const std::string& k) {
             r.map(n, k,
                   {r.num("closing_time", hand.closing_time),
                    r.num("opening_time", hand.opening_time),
                    r.num("release_progress", hand.release_progress), r.num("mass", hand.mass),
                    r.v3("com", hand.com), r.num("capture_radius", hand.capture_radius),
                    r.num("capture_angle", hand.capture_angle)});
           }},
          {"contact",
           [&](const YAML::Node& n, const std::string& k) {
             r.map(n, k,
                   {r.num("stiffness", c.stiffness), r.num("palm_half_width", c.palm_half_width),
                    r.num("palm_half_length", c.palm_half_length),
                    r.num("palm_depth", c.palm_depth)});
           }},
          {"human",
           [&](const YAML::Node& n, const std::string& k) {
             r.map(n, k,
                   {{"role",
                     [&](const YAML::Node& v, const std::string& kk) {
                       const std::string role = v.IsScalar() ? v.Scalar() : std::string();
                       if (role == "giver") {
                         h.role = HumanRole::giver;
                       } else if (role == "receiver") {
                         h.role = HumanRole::receiver;
                       } else {
                         r.fail(kk, "expected giver or receiver");
                       }
                     }},
                    r.num("start_time", h.start_time),
                    r.v3("start_position", h.start_position),
                    r.v3("offer_position", h.offer_position),
                    orientation_axis(r, "offer_axis", h.offer_orientation),
                    orientation_rpy(r, "offer_rpy", h.offer_orientation),
                    r.num("reach_duration", h.reach_duration),
                    r.num("withdraw_duration", h.withdraw_duration),
                    r.num("stiffness", h.stiffness),
                    r.num("reaction_delay", h.reaction_delay),
                    r.num("release_load_fraction", h.release_load_fraction),
                    r.num("release_confirm_time", h.release_confirm_time),
                    r.flag("hold_forever", h.hold_forever),
                    r.num_in("support_yield_time", h.support_yield_time, 0.0, 60.0),
                    r.num_in("release_duration", h.release_duration, 0.0, 2.0),
                    r.num_in("let_go_time", h.let_go_time, -1.0, 3600.0),
                    r.num_in("hold_time", h.hold_time, 0.0, 60.0),
                    r.num_in("hesitation_time", h.hesitation_time, -1.0, 3600.0),
                    r.num_in("hesitation_duration", h.hesitation_duration, 0.0, 10.0),
                    r.num_in("withdraw_if_closer_than", h.withdraw_if_closer_than, 0.0, 1.0),
                    r.num_in("withdraw_if_faster_than", h.withdraw_if_faster_than, 0.0, 10.0),
                    {"stand_position",
                     [&](const YAML::Node& v, const std::string& kk) {
                       const Eigen::VectorXd xy = r.vector(v, kk, 2);
                       h.stand_position = expr::Vector3(xy[0], xy[1], 0.0);
                       h.has_stand_position = true;
                     }},
                    r.num_in("stand_distance", h.stand_distance, 0.1, 2.0),
                    {"handedness",
                     [&](const YAML::Node& v, const std::string& kk) {
                       const std::string side = v.IsScalar() ? v.Scalar() : std::string();
                       if (side == "right") {
                         h.handedness = Handedness::right;
                       } else if (side == "left") {
                         h.handedness = Handedness::left;
                       } else {
                         r.fail(v, kk, "expected right or left");
                       }
                     }},
                    r.num("tremor_frequency", h.tremor_frequency),
                    r.num("tremor_amplitude", h.tremor_amplitude),
                    r.num("drift_amplitude", h.drift_amplitude),
                    r.num("drift_period", h.drift_period),
                    r.num("intent_break_time", h.intent_break_time),
                    r.num("reoffer_time", h.reoffer_time),
                    r.v3("reoffer_position", h.reoffer_position),
                    orientation_axis(r, "reoffer_axis", h.reoffer_orientation),
                    orientation_rpy(r, "reoffer_rpy", h.reoffer_orientation),
                    r.num_in("upper_arm_length", h.upper_arm_length, 0.1, 0.6),
                    r.num("forearm_length", h.forearm_length),
                    r.num("hand_radius", h.hand_radius),
                    r.num("grasp_time", h.grasp_time),
                    r.num("grasp_tolerance", h.grasp_tolerance),
                    r.num("pull_rate", h.pull_rate),
                    r.num("pull_max", h.pull_max),
                    r.num("still_speed", h.still_speed),
                    r.num("still_time", h.still_time)});
           }},
          {"tracker",
           [&](const YAML::Node& n, const std::string& k) {
             r.map(n, k,
                   {r.num("rate", tr.rate),
                    r.num("latency", tr.latency),
                    r.num("position_noise", tr.position_noise),
                    r.num("angle_noise", tr.angle_noise),
                    r.num("dropout_rate", tr.dropout_rate),
                    r.num("dropout_duration", tr.dropout_duration),
                    r.num("jump_position", tr.jump_position),
                    r.num("jump_angle", tr.jump_angle),
                    r.num_at("latency_jitter", tr.latency_jitter, 0.0, kMaxLatencyJitter),
                    r.v3_at("position", tr.position, kMaxTrackerDistance),
                    r.flag_at("occlusion", tr.occlusion),
                    r.v3_at("calibration_position", tr.calibration_position, kMaxCalibrationShift),
                    r.v3_at("calibration_rotation", tr.calibration_rotation, kMaxCalibrationAngle),
                    r.v3_at("calibration_centre", tr.calibration_centre, kMaxTrackerDistance),
                    {"dropouts", [&](const YAML::Node& v, const std::string& kk) {
                       if (!v.IsSequence()) r.fail(kk, "expected a list of [start, duration]");
                       tr.dropouts.clear();
                       for (std::size_t i = 0; i < v.size(); ++i) {
                         const Eigen::VectorXd d =
                             r.vector(v[i], kk + "[" + std::to_string(i) + "]", 2);
                         tr.dropouts.push_back({d[0], d[1]});
                       }
                     }}});
           }},
          {"wrench",
           [&](const YAML::Node& n, const std::string& k) {
             r.map(n, k,
                   {r.num("bias_force", w.bias_force),
                    r.num("bias_moment", w.bias_moment),
                    r.num("drift_force", w.drift_force),
                    r.num("drift_moment", w.drift_moment),
                    r.num("drift_time_constant", w.drift_time_constant),
                    r.num("force_noise", w.force_noise),
                    r.num("moment_noise", w.moment_noise),
                    r.num_at("model_error_mass", w.model_error_mass, -kMaxModelErrorMass,
                             kMaxModelErrorMass),
                    r.num_at("model_error_damping", w.model_error_damping, 0.0,
                             kMaxModelErrorDamping),
                    {"bias_frame",
                     [&](const YAML::Node& v, const std::string& kk) {
                       const std::string frame = v.IsScalar() ? v.Scalar() : std::string();
                       if (frame == "sensor") {
                         w.bias_frame = BiasFrame::sensor;
                       } else if (frame == "world") {
                         w.bias_frame = BiasFrame::world;
                       } else {
                         r.fail_at(v, kk, "expected sensor or world");
                       }
                     }},
                    r.flag_at("inertia", w.inertia)});
           }},
      });
}

struct Checker {
  std::string_view source;
  void range(const char* key, double v, double lo, double hi) const {
    if (!(v >= lo && v <= hi)) {
      std::ostringstream os;
      os << source << ": key '" << key << "': " << v << " is out of range [" << lo << ", " << hi
         << "]";
      throw Error(os.str());
    }
  }
  // A position [m] whose norm must be at most `max_norm`.
  void norm(const char* key, const expr::Vector3& v, double max_norm) const {
    if (!(v.stableNorm() <= max_norm)) {  // stableNorm: no overflow to inf at 1e300
      std::ostringstream os;
      os << source << ": key '" << key << "': norm " << v.stableNorm() << " m is out of range [0, "
         << max_norm << "]";
      throw Error(os.str());
    }
  }
};

}  // namespace

std::string_view to_string(WorldKind kind) noexcept {
  return kind == WorldKind::mujoco ? "mujoco" : "kinematic";
}

std::optional<WorldKind> world_kind_from_string(std::string_view name) noexcept {
  if (name == "kinematic") return WorldKind::kinematic;
  if (name == "mujoco") return WorldKind::mujoco;
  return std::nullopt;
}

void validate(const Scenario& s, std::string_view source) {
  const Checker c{source};
  const double inf = 1e9;
  c.range("duration", s.duration, 1e-3, 3600.0);
  c.range("dt", s.dt, 1e-4, 0.01);
  c.range("rod.radius", s.rod.radius, 0.002, 0.1);
  c.range("rod.length", s.rod.length, 0.02, 1.0);
  c.range("rod.mass", s.rod.mass, 0.0, 5.0);
  c.range("rod.grasp_height", s.rod.grasp_height, 0.0, s.rod.length);
  c.range("rod.grip_height", s.rod.grip_height, 0.0, s.rod.length);
  c.range("hand.closing_time", s.hand.closing_time, 0.01, 10.0);
  c.range("hand.opening_time", s.hand.opening_time, 0.01, 10.0);
  c.range("hand.release_progress", s.hand.release_progress, 0.0, 1.0);
  c.range("hand.mass", s.hand.mass, 0.0, 10.0);
  c.range("hand.capture_radius", s.hand.capture_radius, 0.0, 0.2);
  c.norm("hand.com", s.hand.com, kMaxHandComOffset);
  c.range("hand.capture_angle", s.hand.capture_angle, 0.0, std::numbers::pi / 2);
  c.range("contact.stiffness", s.contact.stiffness, 1.0, 1e6);
  c.range("contact.palm_half_width", s.contact.palm_half_width, 0.0, 0.3);
  c.range("contact.palm_half_length", s.contact.palm_half_length, 0.0, 0.3);
  c.range("contact.palm_depth", s.contact.palm_depth, 0.0, 0.3);
  const HumanParams& h = s.human;
  c.range("human.start_time", h.start_time, 0.0, inf);
  c.norm("human.offer_position", h.offer_position, kMaxPersonDistance);
  c.norm("human.start_position", h.start_position, kMaxPersonDistance);
  c.norm("human.reoffer_position", h.reoffer_position, kMaxPersonDistance);
  c.norm("human.stand_position", h.stand_position, kMaxPersonDistance);
  c.range("human.reach_duration", h.reach_duration, 0.05, 10.0);
  c.range("human.withdraw_duration", h.withdraw_duration, 0.05, 10.0);
  c.range("human.stiffness", h.stiffness, 10.0, 1e5);
  c.range("human.reaction_delay", h.reaction_delay, 0.0, 5.0);
  c.range("human.release_load_fraction", h.release_load_fraction, 0.0, 1.0);
  c.range("human.release_confirm_time", h.release_confirm_time, 0.0, 5.0);
  c.range("human.tremor_frequency", h.tremor_frequency, 0.0, 50.0);
  c.range("human.tremor_amplitude", h.tremor_amplitude, 0.0, 0.01);
  c.range("human.drift_amplitude", h.drift_amplitude, 0.0, 0.05);
  c.range("human.drift_period", h.drift_period, 0.1, 1000.0);
  c.range("human.intent_break_time", h.intent_break_time, -1.0, inf);
  c.range("human.reoffer_time", h.reoffer_time, -1.0, inf);
  c.range("human.forearm_length", h.forearm_length, 0.1, 0.6);
  c.range("human.upper_arm_length", h.upper_arm_length, 0.1, 0.6);
  c.range("human.release_duration", h.release_duration, 0.0, 2.0);
  c.range("human.let_go_time", h.let_go_time, -1.0, inf);
  c.range("human.hold_time", h.hold_time, 0.0, 60.0);
  c.range("human.support_yield_time", h.support_yield_time, 0.0, 60.0);
  c.range("human.hesitation_time", h.hesitation_time, -1.0, inf);
  c.range("human.hesitation_duration", h.hesitation_duration, 0.0, 10.0);
  c.range("human.withdraw_if_closer_than", h.withdraw_if_closer_than, 0.0, 1.0);
  c.range("human.withdraw_if_faster_than", h.withdraw_if_faster_than, 0.0, 10.0);
  c.range("human.stand_distance", h.stand_distance, 0.1, 2.0);
  c.range("world.table_height", s.world.table_height, -2.0, 1.0);
  if (s.rod.com_height >= 0.0) c.range("rod.com_height", s.rod.com_height, 0.0, s.rod.length);
  c.range("human.hand_radius", h.hand_radius, 0.0, 0.2);
  c.range("human.grasp_time", h.grasp_time, 0.0, 5.0);
  c.range("human.grasp_tolerance", h.grasp_tolerance, 1e-4, 0.2);
  c.range("human.pull_rate", h.pull_rate, 0.0, 1000.0);
  c.range("human.pull_max", h.pull_max, 0.0, 200.0);
  c.range("human.still_speed", h.still_speed, 0.0, 10.0);
  c.range("human.still_time", h.still_time, 0.0, 10.0);
  if (h.intent_break_time >= 0 && h.reoffer_time >= 0 && h.reoffer_time <= h.intent_break_time) {
    throw Error(std::string(source) +
                ": key 'human.reoffer_time': must be after intent_break_time");
  }
  const TrackerParams& t = s.tracker;
  c.range("tracker.rate", t.rate, 1.0, 1.0 / s.dt);
  c.range("tracker.latency", t.latency, 0.0, 0.5);
  c.range("tracker.position_noise", t.position_noise, 0.0, 0.05);
  c.range("tracker.angle_noise", t.angle_noise, 0.0, 0.5);
  c.range("tracker.dropout_rate", t.dropout_rate, 0.0, 100.0);
  c.range("tracker.dropout_duration", t.dropout_duration, 0.0, 60.0);
  c.range("tracker.jump_position", t.jump_position, 0.0, 0.1);
  c.range("tracker.jump_angle", t.jump_angle, 0.0, 0.5);
  for (const Dropout& d : t.dropouts) {
    c.range("tracker.dropouts.start", d.start, 0.0, inf);
    c.range("tracker.dropouts.duration", d.duration, 0.0, 3600.0);
  }
  const WrenchParams& w = s.wrench;
  c.range("wrench.bias_force", w.bias_force, 0.0, 50.0);
  c.range("wrench.bias_moment", w.bias_moment, 0.0, 10.0);
  c.range("wrench.drift_force", w.drift_force, 0.0, 20.0);
  c.range("wrench.drift_moment", w.drift_moment, 0.0, 5.0);
  c.range("wrench.drift_time_constant", w.drift_time_constant, 0.01, 1e5);
  c.range("wrench.force_noise", w.force_noise, 0.0, 20.0);
  c.range("wrench.moment_noise", w.moment_noise, 0.0, 5.0);
  c.range("wrench.model_error_mass", w.model_error_mass, -kMaxModelErrorMass, kMaxModelErrorMass);
  c.range("wrench.model_error_damping", w.model_error_damping, 0.0, kMaxModelErrorDamping);
  c.range("tracker.latency_jitter", t.latency_jitter, 0.0, kMaxLatencyJitter);
  c.range("tracker.position", t.position.norm(), 0.0, kMaxTrackerDistance);
  c.range("tracker.calibration_position", t.calibration_position.norm(), 0.0, kMaxCalibrationShift);
  c.range("tracker.calibration_rotation", t.calibration_rotation.norm(), 0.0, kMaxCalibrationAngle);
  c.range("tracker.calibration_centre", t.calibration_centre.norm(), 0.0, kMaxTrackerDistance);
}

Scenario scenario_from_string(std::string_view yaml, std::string_view source) {
  const YAML::Node root = common::load_yaml(yaml, source);
  Scenario s;
  Reader reader{std::string(source)};
  try {
    parse(root, reader, s);
  } catch (const YAML::Exception& e) {
    throw Error(std::string(source) + ": " + e.what());
  }
  validate(s, source);
  return s;
}

Scenario load_scenario(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot read the scenario file");
  std::stringstream text;
  text << in.rdbuf();
  return scenario_from_string(text.str(), file.string());
}

}  // namespace baton::sim
