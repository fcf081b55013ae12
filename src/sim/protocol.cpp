// Campaign protocols: the offers of `paper28`, `random` and protocol files (docs/campaign.md).

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <utility>

#include "baton/error.hpp"
#include "baton/sim/campaign.hpp"
#include "baton/sim/random.hpp"
#include "baton/sim/replay.hpp"
#include "baton/sim/sensor_variation.hpp"
#include "common/yaml_check.hpp"

namespace baton::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kStartOut = 0.40;   // the person's rest: this far out from the offer [m]
constexpr double kStartDown = 0.25;  // ... and this far below it [m]

std::uint64_t mix(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The rod axis tilted by `tilt` from vertical towards the horizontal direction at angle `towards`
// (from +x_w) [rad].
Vector3 tilted_axis(double tilt, double towards) noexcept {
  return {std::sin(tilt) * std::cos(towards), std::sin(tilt) * std::sin(towards), std::cos(tilt)};
}

Matrix3 offer_rotation(const Vector3& axis, const Vector3& position) {
  const Vector3 radial(position.x(), position.y(), 0.0);
  return rotation_with_z(axis.normalized(),
                         radial.norm() > 1e-9 ? Vector3(radial.normalized()) : Vector3::UnitX());
}

// The person's hand rests `out` from the offer (horizontally, towards where they stand, or
// along the offer's azimuth) and `down` below it.
void place_person(HumanParams& h, const Vector3& position, double out, double down) {
  Vector3 dir(position.x(), position.y(), 0.0);
  if (h.has_stand_position) dir = Vector3(h.stand_position.x(), h.stand_position.y(), 0.0) - dir;
  dir = dir.norm() > 1e-9 ? Vector3(dir.normalized()) : Vector3(Vector3::UnitX());
  h.start_position = position + out * dir - down * Vector3::UnitZ();
}

// The person's hand starts 0.30–0.50 m out and 0.15–0.35 m down, and outside the skill's
// default workspace (the 0.8 m sphere) grown by 5 cm — further out if need be — so the skill
// sees the rod enter it.
void place_start(HumanParams& h, const Vector3& position, Random& rng) {
  const double down = rng.uniform(0.15, 0.35);
  double out = rng.uniform(0.30, 0.50);
  place_person(h, position, out, down);
  while (h.start_position.norm() < 0.85 && out < 2.0) {
    out += 0.02;
    place_person(h, position, out, down);
  }
}

// The person's timing, stiffness, tremor and drift over the ranges of docs/conventions.md §5.1,
// drawn in the order of the random protocol of the earlier friendly world (the sensors follow:
// vary_sensors).
void vary_timing(Scenario& s, Random& rng) {
  HumanParams& h = s.human;
  h.start_time = rng.uniform(0.3, 1.5);
  h.reach_duration = rng.uniform(0.6, 1.0);
  h.withdraw_duration = rng.uniform(0.6, 1.0);
  h.reaction_delay = rng.uniform(0.10, 0.25);
  h.stiffness = rng.uniform(200.0, 800.0);
  h.tremor_frequency = rng.uniform(6.0, 12.0);
  h.tremor_amplitude = std::exp(rng.uniform(std::log(5e-6), std::log(2e-4)));
  h.drift_amplitude = rng.uniform(0.001, 0.005);
  h.drift_period = rng.uniform(5.0, 10.0);
}

std::string line_of(const YAML::Node& node) {
  return std::to_string(node.Mark().line + 1);
}

// Reads a protocol file's nodes, with errors naming the file, the line and the key.
class ProtocolReader {
 public:
  explicit ProtocolReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& what) const {
    throw Error(source_ + ":" + line_of(node) + ": key '" + key + "': " + what);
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

  Vector3 vec3(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 3) fail(node, key, "expected a list of 3 numbers");
    return {number(node[0], key + "[0]"), number(node[1], key + "[1]"),
            number(node[2], key + "[2]")};
  }

  Vector3 axis(const YAML::Node& node, const std::string& key) const {
    const Vector3 a = vec3(node, key);
    if (a.norm() < 1e-9) fail(node, key, "the rod axis must not be zero");
    return a.normalized();
  }

  bool boolean(const YAML::Node& node, const std::string& key) const {
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(node, key, "expected true or false");
    }
  }

  Scenario base(const YAML::Node& node) const {
    if (!node.IsMap()) fail(node, "base", "expected a scenario (a map of docs/sim.md keys)");
    // The campaign's base values unless the file gives them.
    YAML::Node merged = YAML::Clone(node);
    const Scenario defaults = campaign_base_scenario();
    if (!merged["duration"]) merged["duration"] = defaults.duration;
    YAML::Emitter out;
    out << merged;
    Scenario s = scenario_from_string(out.c_str(), source_ + ":" + line_of(node) + " (base)");
    if (s.human.role != HumanRole::giver) {
      fail(node["human"]["role"], "base.human.role", "the person of a campaign is a giver");
    }
    return s;
  }

  Offer offer(const YAML::Node& node, const Scenario& base, std::size_t i) const {
    const std::string where = "offers[" + std::to_string(i) + "]";
    if (!node.IsMap()) fail(node, where, "expected a map with position and axis or rpy");
    const YAML::Node position = node["position"];
    if (!position) fail(node, where + ".position", "missing (the rod's {obj} at the offer, {w})");
    const Vector3 p = vec3(position, where + ".position");
    if (node["axis"] && node["rpy"])
      fail(node["rpy"], where + ".rpy", "give axis or rpy, not both");
    Matrix3 R = offer_rotation(Vector3::UnitZ(), p);
    if (node["axis"]) R = offer_rotation(axis(node["axis"], where + ".axis"), p);
    if (node["rpy"]) {
      const Vector3 rpy = vec3(node["rpy"], where + ".rpy");
      R = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
    }
    std::string label = "offer-" + std::to_string(i + 1);
    if (node["label"]) label = node["label"].as<std::string>();
    Offer o = make_offer(base, p, R, label);
    HumanParams& h = o.scenario.human;
    for (const auto& entry : node) {
      const std::string key = entry.first.as<std::string>();
      const std::string full = where + "." + key;
      const YAML::Node& v = entry.second;
      if (key == "position" || key == "axis" || key == "rpy" || key == "label") continue;
      if (key == "start_position") {
        h.start_position = vec3(v, full);
      } else if (key == "start_time") {
        h.start_time = number(v, full);
      } else if (key == "reach_duration") {
        h.reach_duration = number(v, full);
      } else if (key == "withdraw_duration") {
        h.withdraw_duration = number(v, full);
      } else if (key == "reaction_delay") {
        h.reaction_delay = number(v, full);
      } else if (key == "stiffness") {
        h.stiffness = number(v, full);
      } else if (key == "hold_forever") {
        h.hold_forever = boolean(v, full);
      } else if (key == "support_yield_time") {
        h.support_yield_time = number(v, full);
      } else if (key == "intent_break_time") {
        h.intent_break_time = number(v, full);
      } else if (key == "reoffer_time") {
        h.reoffer_time = number(v, full);
      } else if (key == "reoffer_position") {
        h.reoffer_position = vec3(v, full);
      } else if (key == "reoffer_axis") {
        h.reoffer_orientation = offer_rotation(axis(v, full), h.reoffer_position);
      } else {
        fail(entry.first, full, "unknown key");
      }
    }
    validate(o.scenario, source_ + ":" + line_of(node) + " (" + where + ")");
    return o;
  }

  const std::string& source() const noexcept { return source_; }

 private:
  std::string source_;
};

}  // namespace

bool OfferRegion::contains(const Vector3& p, double tolerance) const noexcept {
  const double reach = std::hypot(p.x(), p.y());
  return p.norm() <= max_radius + tolerance && reach >= min_reach - tolerance &&
         p.z() >= min_height - tolerance && p.z() <= max_height + tolerance &&
         std::abs(std::atan2(p.y(), p.x())) <= max_azimuth + tolerance;
}

Vector3 cylindrical_point(double reach, double azimuth, double height) noexcept {
  return {reach * std::cos(azimuth), reach * std::sin(azimuth), height};
}

Scenario campaign_base_scenario() {
  Scenario s;
  s.name = "campaign";
  s.duration = 15.0;
  // No q0: each trial starts at the skill's rest configuration (docs/sim.md, "Trials").
  s.human.role = HumanRole::giver;
  return s;
}

Offer make_offer(const Scenario& base, const Vector3& position, const Matrix3& orientation,
                 std::string label) {
  Offer o{std::move(label), base};
  o.scenario.name = o.label;
  HumanParams& h = o.scenario.human;
  h.role = HumanRole::giver;
  h.offer_position = position;
  h.offer_orientation = orientation;
  place_person(h, position, kStartOut, kStartDown);
  return o;
}

Protocol paper28_protocol(const Scenario& base) {
  // Layers (height, horizontal reach) from low to high; 7 azimuths each, staggered.
  struct Layer {
    double height, reach, first_azimuth, step;
  };
  const Layer layers[4] = {{0.25, 0.62, -67.5, 22.5},
                           {0.33, 0.54, -60.0, 20.0},
                           {0.42, 0.62, -67.5, 22.5},
                           {0.50, 0.54, -60.0, 20.0}};
  const double tilts[4] = {0.0, 20.0, 30.0, 40.0};
  Protocol p{"paper28", {}};
  p.offers.reserve(28);
  for (int layer = 0; layer < 4; ++layer) {
    for (int k = 0; k < 7; ++k) {
      const int j = 7 * layer + k;
      const Layer& g = layers[layer];
      const double azimuth = (g.first_azimuth + g.step * k) * kDeg;
      const Vector3 position = cylindrical_point(g.reach, azimuth, g.height);
      // Tilt magnitude cycles through 0–40°; its direction turns by the golden angle.
      const double tilt = tilts[(k + layer) % 4] * kDeg;
      const double towards = azimuth + j * 137.508 * kDeg;
      const Vector3 axis = tilted_axis(tilt, towards);
      char label[16];
      std::snprintf(label, sizeof label, "paper28-%02d", j + 1);
      p.offers.push_back(make_offer(base, position, offer_rotation(axis, position), label));
    }
  }
  return p;
}

void vary_person_and_rod(Offer& offer, Random& rng) {
  Scenario& s = offer.scenario;
  HumanParams& h = s.human;
  const Vector3& p = h.offer_position;
  // Standing point: ±40° around the offer's azimuth (seen from the base), 0.3–0.6 m beyond it.
  const double azimuth = std::atan2(p.y(), p.x()) + rng.uniform(-40.0, 40.0) * kDeg;
  const double out = rng.uniform(0.3, 0.6);
  h.has_stand_position = true;
  h.stand_position =
      Vector3(p.x(), p.y(), 0.0) + out * Vector3(std::cos(azimuth), std::sin(azimuth), 0.0);
  h.handedness = rng.uniform() < 0.9 ? Handedness::right : Handedness::left;
  // The release rule, its own (never the skill's): a share of the weight, a confirmation time,
  // a reaction, a gradual opening.
  h.release_load_fraction = rng.uniform(0.1, 0.8);
  h.release_confirm_time = rng.uniform(0.03, 0.3);
  h.reaction_delay = rng.uniform(0.1, 0.4);
  h.release_duration = rng.uniform(0.05, 0.3);
  const double offered = h.start_time + h.reach_duration;  // the reach ends
  // 4 %: lets go early, 0.5–3 s after the reach ends (when the robot approaches and closes).
  h.let_go_time = rng.uniform() < 0.04 ? offered + rng.uniform(0.5, 3.0) : -1.0;
  // 20 %: slow to trust the robot, holds on 0.1–1 s after the load is taken.
  h.hold_time = rng.uniform() < 0.2 ? rng.uniform(0.1, 1.0) : 0.0;
  // 15 %: hesitates during the reach for 0.1–0.5 s.
  if (rng.uniform() < 0.15) {
    h.hesitation_time = h.start_time + rng.uniform(0.2, 0.8) * h.reach_duration;
    h.hesitation_duration = rng.uniform(0.1, 0.5);
  } else {
    h.hesitation_time = -1.0;
    h.hesitation_duration = 0.0;
  }
  // Everyone withdraws from a hand that comes close fast: 5–15 cm, above 0.5–1.0 m/s.
  h.withdraw_if_closer_than = rng.uniform(0.05, 0.15);
  h.withdraw_if_faster_than = rng.uniform(0.5, 1.0);
  // The rod: 0.20–0.40 m, radius 1.2–2.5 cm, 0.1–1.0 kg, the person's grip 3–6 cm above the
  // bottom, the robot's grasp 11.5 cm above the grip plus half the extra length, the centre of
  // mass anywhere between 10 % and 90 % of the length.
  RodParams& r = s.rod;
  r.length = rng.uniform(0.20, 0.40);
  r.radius = rng.uniform(0.012, 0.025);
  r.mass = rng.uniform(0.1, 1.0);
  r.grip_height = rng.uniform(0.03, 0.06);
  r.grasp_height = std::min(r.length - 0.03, r.grip_height + 0.115 + 0.5 * (r.length - 0.25));
  r.com_height = rng.uniform(0.1, 0.9) * r.length;
}

void vary_support(HumanParams& h, Random& rng) {
  h.support_yield_time = rng.uniform(0.2, 1.0);
}

namespace {

Offer random_offer(const Scenario& base, std::uint64_t seed, std::size_t i) {
  const OfferRegion region;
  Random rng(mix(trial_seed(seed, i) ^ 0x6f666665725f5f31ULL));  // the offer's own stream
  // Position uniform in the region's volume: rejection from its bounding box.
  Vector3 position;
  do {
    position = Vector3(rng.uniform(0.0, region.max_radius),
                       rng.uniform(-region.max_radius, region.max_radius),
                       rng.uniform(region.min_height, region.max_height));
  } while (!region.contains(position));
  // Rod axis uniform on the cap within max_tilt of vertical.
  const double tilt = std::acos(rng.uniform(std::cos(region.max_tilt), 1.0));
  const Vector3 axis = tilted_axis(tilt, rng.uniform(0.0, 2.0 * std::numbers::pi));
  char label[32];
  std::snprintf(label, sizeof label, "random-%04zu", i + 1);
  Offer o = make_offer(base, position, offer_rotation(axis, position), label);
  Random person(mix(trial_seed(seed, i) ^ 0x706572736f6e5f31ULL));  // the person's own stream
  vary_timing(o.scenario, rng);
  vary_sensors(o.scenario, rng);
  vary_person_and_rod(o, person);
  place_start(o.scenario.human, position, person);
  vary_support(o.scenario.human, person);
  return o;
}

Offer workspace_offer(const Scenario& base, std::uint64_t seed, std::size_t i) {
  const Envelope e;
  Random rng(mix(trial_seed(seed, i) ^ 0x656e76656c6f7065ULL));  // the offer's own stream
  Vector3 position;
  do {
    position =
        Vector3(rng.uniform(0.0, e.max_shoulder), rng.uniform(-e.max_shoulder, e.max_shoulder),
                rng.uniform(e.min_height, e.max_height));
  } while (!e.contains(position));
  const double tilt = std::acos(rng.uniform(std::cos(e.max_tilt), 1.0));
  const Vector3 axis = tilted_axis(tilt, rng.uniform(0.0, 2.0 * std::numbers::pi));
  char label[32];
  std::snprintf(label, sizeof label, "workspace-%04zu", i + 1);
  Offer o = make_offer(base, position, offer_rotation(axis, position), label);
  vary_timing(o.scenario, rng);
  vary_sensors(o.scenario, rng);
  vary_person_and_rod(o, rng);
  place_start(o.scenario.human, position, rng);
  vary_support(o.scenario.human, rng);
  return o;
}

}  // namespace

Protocol random_protocol(std::size_t n, std::uint64_t seed, const Scenario& base) {
  Protocol p{
      "random", {}, n, [base, seed](std::size_t i) { return random_offer(base, seed, i); }, {}};
  return p;
}

Protocol workspace_protocol(std::size_t n, std::uint64_t seed, const Scenario& base) {
  Protocol p{"workspace",
             {},
             n,
             [base, seed](std::size_t i) { return workspace_offer(base, seed, i); },
             {}};
  return p;
}

Offer Protocol::offer(std::size_t i) const {
  Offer o = generate ? generate(i) : offers.at(i);
  for (const auto& modify : modifiers)
    modify(o);
  return o;
}

void Protocol::truncate(std::size_t n) {
  if (generate) {
    generated = std::min(generated, n);
  } else if (n < offers.size()) {
    offers.resize(n);
  }
}

void Protocol::set_world(WorldKind kind) {
  world = kind;
  modifiers.push_back([kind](Offer& offer) { offer.scenario.world.kind = kind; });
}

void Protocol::scale_duration(double factor) {
  if (!(std::isfinite(factor) && factor > 0.0)) {
    throw Error("protocol " + name + ": a duration factor must be finite and > 0 (got " +
                std::to_string(factor) + ")");
  }
  modifiers.push_back([factor](Offer& offer) { offer.scenario.duration *= factor; });
}

bool Envelope::contains(const Vector3& p, double tolerance) const noexcept {
  const double to_shoulder = (p - Vector3(0.0, 0.0, shoulder_height)).norm();
  const double reach = std::hypot(p.x(), p.y());
  return to_shoulder <= max_shoulder + tolerance && to_shoulder >= min_shoulder - tolerance &&
         reach >= min_reach - tolerance && p.z() >= min_height - tolerance &&
         p.z() <= max_height + tolerance &&
         std::abs(std::atan2(p.y(), p.x())) <= max_azimuth + tolerance;
}

Region region_of(const Vector3& p) noexcept {
  const double reach = std::hypot(p.x(), p.y());
  const double azimuth = std::atan2(p.y(), p.x());
  return {reach < Region::near_reach ? "near" : "far",
          p.z() < Region::low_height ? "low" : (p.z() > Region::high_height ? "high" : "middle"),
          azimuth < -Region::side_azimuth ? "right"
                                          : (azimuth > Region::side_azimuth ? "left" : "centre")};
}

Protocol protocol_from_string(std::string_view yaml, std::string_view source) {
  const ProtocolReader r{std::string(source)};
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw Error(std::string(source) + ":" + std::to_string(e.mark.line + 1) +
                ": not valid YAML: " + e.msg);
  }
  common::check_yaml(root, source);
  if (!root.IsMap()) {
    throw Error(std::string(source) + ": expected a map with name, base (optional) and offers");
  }
  Protocol p{"protocol", {}};
  try {
    for (const auto& entry : root) {
      const std::string key = entry.first.as<std::string>();
      if (key != "name" && key != "world" && key != "base" && key != "offers") {
        r.fail(entry.first, key, "unknown key (expected name, world, base, offers)");
      }
    }
    if (root["name"]) p.name = root["name"].as<std::string>();
    Scenario base = root["base"] ? r.base(root["base"]) : campaign_base_scenario();
    if (const YAML::Node world = root["world"]) {
      // The protocol's world (docs/physics.md); base.world.kind says the same or nothing.
      const auto kind = world_kind_from_string(world.IsScalar() ? world.Scalar() : "");
      if (!kind) r.fail(world, "world", "expected kinematic or mujoco");
      if (root["base"] && root["base"]["world"] && base.world.kind != *kind) {
        r.fail(world, "world",
               std::string(to_string(*kind)) + ", but base.world.kind is " +
                   std::string(to_string(base.world.kind)));
      }
      base.world.kind = *kind;
    }
    p.world = base.world.kind;
    const YAML::Node offers = root["offers"];
    if (!offers || !offers.IsSequence() || offers.size() == 0) {
      if (offers) r.fail(offers, "offers", "expected a non-empty list of offers");
      throw Error(std::string(source) + ": key 'offers': missing (a list of offers)");
    }
    for (std::size_t i = 0; i < offers.size(); ++i)
      p.offers.push_back(r.offer(offers[i], base, i));
  } catch (const YAML::Exception& e) {
    throw Error(std::string(source) +
                (e.mark.is_null() ? "" : ":" + std::to_string(e.mark.line + 1)) + ": " + e.msg);
  }
  return p;
}

Protocol load_protocol(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot read the protocol file");
  std::stringstream text;
  text << in.rdbuf();
  return protocol_from_string(text.str(), file.string());
}

Protocol make_protocol(std::string_view name_or_file, std::size_t n, std::uint64_t seed) {
  if (name_or_file == "paper28") return paper28_protocol();
  if (name_or_file == "random" || name_or_file == "workspace") {
    if (n == 0) {
      throw Error("protocol '" + std::string(name_or_file) +
                  "': --n must be at least 1 (the number of offers)");
    }
    return name_or_file == "random" ? random_protocol(n, seed) : workspace_protocol(n, seed);
  }
  const std::filesystem::path file(name_or_file);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw Error("protocol '" + std::string(name_or_file) +
                "': not paper28, random, workspace or a protocol file");
  }
  return load_protocol(file);
}

void apply_replay(Protocol& protocol, const std::shared_ptr<const MotionRecording>& recording) {
  protocol.modifiers.push_back([recording](Offer& o) {
    HumanParams& h = o.scenario.human;
    h.replay = recording;
    h.offer_position = recording->back().p;
    h.offer_orientation = recording->back().R;
    place_person(h, h.offer_position, kStartOut, kStartDown);
  });
}

std::uint64_t trial_seed(std::uint64_t campaign_seed, std::size_t index) noexcept {
  return mix(mix(campaign_seed) + static_cast<std::uint64_t>(index));
}

TrialSpec trial_spec(const Offer& offer, std::uint64_t campaign_seed, std::size_t index) {
  TrialSpec spec;
  spec.name = offer.label;
  spec.duration = offer.scenario.duration;
  spec.stages.push_back(offer.scenario);
  set_seed(spec, trial_seed(campaign_seed, index));
  return spec;
}

}  // namespace baton::sim
