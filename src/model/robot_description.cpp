#include "baton/model/robot_description.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "baton/error.hpp"
#include "baton/model/robot_model.hpp"
#include "common/yaml_check.hpp"

namespace baton::model {
namespace {

// "SOURCE:LINE: key 'KEY': " for messages about one key.
std::string where(std::string_view source, const YAML::Node& node, const std::string& key) {
  std::string s(source);
  if (node && !node.Mark().is_null()) s += ":" + std::to_string(node.Mark().line + 1);
  return s + ": key '" + key + "': ";
}

std::string link_list(const RobotModel& model) {
  std::string s;
  for (int i = 0; i < model.num_links(); ++i)
    s += (i ? ", " : "") + model.link_name(i);
  return s;
}

bool has_capsule(const RobotModel& model, std::string_view link) {
  const auto& caps = model.collision_capsules();
  return std::any_of(caps.begin(), caps.end(), [&](const Capsule& c) { return c.link == link; });
}

// Whether `ancestor` is on the chain from the base to `link` (or is `link`).
bool at_or_below(const RobotModel& model, std::string_view link, std::string_view ancestor) {
  const int a = model.link_index(ancestor);
  const std::vector<int> chain = model.chain_to(link);
  return std::find(chain.begin(), chain.end(), a) != chain.end();
}

std::string read_name(const YAML::Node& node, std::string_view source, const std::string& key) {
  if (!node || !node.IsScalar() || node.Scalar().empty()) {
    throw Error(where(source, node, key) + "expected a link name");
  }
  return node.Scalar();
}

std::vector<LinkPair> read_pairs(const YAML::Node& root, std::string_view source,
                                 const std::string& key) {
  std::vector<LinkPair> pairs;
  const YAML::Node list = root[key];
  if (!list) return pairs;
  if (!list.IsSequence()) {
    throw Error(where(source, list, key) + "expected a list of link pairs [[a, b], ...]");
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    const YAML::Node pair = list[i];
    if (!pair.IsSequence() || pair.size() != 2) {
      throw Error(where(source, pair, item) + "expected a pair of link names [a, b]");
    }
    pairs.emplace_back(read_name(pair[0], source, item + "[0]"),
                       read_name(pair[1], source, item + "[1]"));
  }
  return pairs;
}

}  // namespace

bool RobotDescription::never_collides(std::string_view a, std::string_view b) const noexcept {
  return std::any_of(never_collide.begin(), never_collide.end(), [&](const LinkPair& p) {
    return (p.first == a && p.second == b) || (p.first == b && p.second == a);
  });
}

namespace {
// Everything validate() checks but the ready configuration: the links and the pairs.
void check_links(const RobotDescription& d, const RobotModel& model, std::string_view source) {
  const std::string robot = "robot '" + model.name() + "'";
  const auto fail = [&](const std::string& key, const std::string& what) {
    throw Error(std::string(source) + ": key '" + key + "': " + what);
  };
  const auto check_link = [&](const std::string& key, const std::string& link) {
    if (!model.has_link(link)) {
      fail(key, "'" + link + "' is not a link of " + robot +
                    " below its base (links: " + link_list(model) + ")");
    }
  };
  check_link("flange", d.flange);
  check_link("hand", d.hand);
  check_link("tool", d.tool);
  if (!at_or_below(model, d.hand, d.flange)) {
    fail("hand", "'" + d.hand + "' is not at or below the flange '" + d.flange + "'");
  }
  if (!has_capsule(model, d.hand)) {
    fail("hand", "'" + d.hand + "' carries no collision capsule (the palm: a URDF <collision> " +
                     "cylinder or sphere)");
  }
  if (!at_or_below(model, d.tool, d.hand)) {
    fail("tool", "'" + d.tool + "' is not at or below the hand '" + d.hand + "'");
  }
  if (!d.fingers.empty()) {
    check_link("fingers", d.fingers);
    if (d.fingers == d.hand || !at_or_below(model, d.fingers, d.hand)) {
      fail("fingers", "'" + d.fingers + "' is not below the hand '" + d.hand + "'");
    }
    if (!has_capsule(model, d.fingers)) {
      fail("fingers", "'" + d.fingers + "' carries no collision capsule (the fingers' envelope: " +
                          "a URDF <collision> cylinder or sphere)");
    }
  }
  for (std::size_t i = 0; i < d.on_table.size(); ++i) {
    check_link("on_table[" + std::to_string(i) + "]", d.on_table[i]);
  }
  const auto check_pairs = [&](const char* key, const std::vector<LinkPair>& pairs) {
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const std::string item = std::string(key) + "[" + std::to_string(i) + "]";
      check_link(item + "[0]", pairs[i].first);
      check_link(item + "[1]", pairs[i].second);
      if (pairs[i].first == pairs[i].second) fail(item, "a pair of one link with itself");
      for (std::size_t j = 0; j < i; ++j) {
        const bool same =
            (pairs[j].first == pairs[i].first && pairs[j].second == pairs[i].second) ||
            (pairs[j].first == pairs[i].second && pairs[j].second == pairs[i].first);
        if (same) fail(item, "the pair is listed twice");
      }
    }
  };
  check_pairs("never_collide", d.never_collide);
  check_pairs("avoid_self", d.avoid_self);
  for (std::size_t i = 0; i < d.avoid_self.size(); ++i) {
    const std::string item = "avoid_self[" + std::to_string(i) + "]";
    for (const std::string* link : {&d.avoid_self[i].first, &d.avoid_self[i].second}) {
      if (!has_capsule(model, *link)) fail(item, "'" + *link + "' carries no collision capsule");
    }
    if (d.never_collides(d.avoid_self[i].first, d.avoid_self[i].second)) {
      fail(item, "the pair is also in never_collide");
    }
  }
}
}  // namespace

void RobotDescription::validate(const RobotModel& model, std::string_view source) const {
  check_links(*this, model, source);
  const std::string robot = "robot '" + model.name() + "'";
  const auto fail = [&](const std::string& key, const std::string& what) {
    throw Error(std::string(source) + ": key '" + key + "': " + what);
  };
  if (ready.size() != model.num_joints()) {
    fail("ready_configuration", "has " + std::to_string(ready.size()) + " joints, " + robot + " " +
                                    std::to_string(model.num_joints()));
  }
  for (const Joint& j : model.joints()) {
    const double v = ready[j.index];
    if (!std::isfinite(v) || v < j.limits.lower || v > j.limits.upper) {
      fail("ready_configuration." + j.name, std::to_string(v) + " is outside its limits [" +
                                                std::to_string(j.limits.lower) + ", " +
                                                std::to_string(j.limits.upper) + "]");
    }
  }
}

RobotDescription RobotDescription::parse(std::string_view yaml, const RobotModel& model,
                                         std::string_view source) {
  const YAML::Node root = common::load_yaml(yaml, source);
  if (!root.IsMap()) {
    throw Error(std::string(source) + ": expected a mapping with keys 'flange', 'hand', 'tool', " +
                "'ready_configuration'");
  }
  static constexpr const char* kKeys[] = {"robot",         "flange",     "hand",
                                          "tool",          "fingers",    "on_table",
                                          "never_collide", "avoid_self", "ready_configuration"};
  for (const auto& entry : root) {
    const std::string& key = entry.first.Scalar();
    if (std::none_of(std::begin(kKeys), std::end(kKeys), [&](const char* k) { return key == k; })) {
      throw Error(where(source, entry.first, key) +
                  "unknown key (expected robot, flange, hand, tool, fingers, on_table, "
                  "never_collide, avoid_self, ready_configuration)");
    }
  }
  if (const YAML::Node robot = root["robot"]; robot && !robot.IsScalar()) {
    throw Error(where(source, robot, "robot") + "expected a name");
  }
  RobotDescription d;
  for (const auto& [key, field] :
       {std::pair{"flange", &d.flange}, std::pair{"hand", &d.hand}, std::pair{"tool", &d.tool}}) {
    if (!root[key]) throw Error(std::string(source) + ": missing key '" + key + "'");
    *field = read_name(root[key], source, key);
  }
  if (const YAML::Node fingers = root["fingers"]) d.fingers = read_name(fingers, source, "fingers");
  if (const YAML::Node table = root["on_table"]) {
    if (!table.IsSequence()) throw Error(where(source, table, "on_table") + "expected a list");
    for (std::size_t i = 0; i < table.size(); ++i) {
      d.on_table.push_back(read_name(table[i], source, "on_table[" + std::to_string(i) + "]"));
    }
  }
  d.never_collide = read_pairs(root, source, "never_collide");
  d.avoid_self = read_pairs(root, source, "avoid_self");
  check_links(d, model, source);  // the links first, in the file's order, then the joints

  const YAML::Node ready = root["ready_configuration"];
  if (!ready) throw Error(std::string(source) + ": missing key 'ready_configuration'");
  if (!ready.IsMap()) {
    throw Error(where(source, ready, "ready_configuration") +
                "expected {joint: position, ...} for every actuated joint [rad] or [m]");
  }
  d.ready = Eigen::VectorXd::Zero(model.num_joints());
  std::vector<bool> seen(static_cast<std::size_t>(model.num_joints()), false);
  for (const auto& entry : ready) {
    const std::string& name = entry.first.Scalar();
    const std::string key = "ready_configuration." + name;
    const auto& joints = model.joints();
    const auto joint =
        std::find_if(joints.begin(), joints.end(), [&](const Joint& j) { return j.name == name; });
    if (joint == joints.end()) {
      throw Error(where(source, entry.first, key) + "not an actuated joint of robot '" +
                  model.name() + "'");
    }
    double v = 0.0;
    try {
      v = entry.second.as<double>();
    } catch (const YAML::Exception&) {
      throw Error(where(source, entry.second, key) + "not a number");
    }
    d.ready[joint->index] = v;
    seen[static_cast<std::size_t>(joint->index)] = true;
  }
  for (const Joint& j : model.joints()) {
    if (!seen[static_cast<std::size_t>(j.index)]) {
      throw Error(where(source, ready, "ready_configuration") + "no position for joint '" + j.name +
                  "'");
    }
  }
  d.validate(model, source);
  return d;
}

RobotDescription RobotDescription::load(const std::filesystem::path& file,
                                        const RobotModel& model) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error("cannot read robot description '" + file.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), model, file.string());
}

}  // namespace baton::model
