#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/campaign.hpp"
#include "support/expect_error.hpp"

namespace baton::sim {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

// The skill as the campaigns run it, receiving (human-to-robot), seed 1.
CampaignOptions receiving_options() {
  CampaignOptions options;
  options.seed = 1;
  options.parameters.robot_to_human = false;
  return options;
}

double azimuth(const Vector3& p) {
  return std::atan2(p.y(), p.x());
}
double tilt(const Matrix3& R) {
  return std::acos(std::clamp(R(2, 2), -1.0, 1.0));
}

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A fresh folder under the build tree's temp area.
std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("baton_test_campaign_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

// Expects protocol_from_string(yaml) to fail with a message containing every one of `parts`.
void expect_protocol_error(const std::string& yaml, std::initializer_list<const char*> parts) {
  test::expect_error([&] { protocol_from_string(yaml, "p.yaml"); }, parts);
}

// The skill sees the rod offered: it starts outside the skill's default workspace, or (the
// workspace contains the whole handover envelope, and the person's hand may start
// inside it) the person's reach moves it well over the skill's intent motion (docs/handover.md).
bool offered_from_start(const HumanParams& h) {
  const handover::Parameters skill;
  return !skill.workspace.contains(h.start_position, 0.03) ||
         (h.offer_position - h.start_position).norm() >= 2.0 * skill.intent_motion;
}

TEST(Campaign, Paper28CoversTheQuarterSphereWorkspace) {
  const Protocol p = paper28_protocol();
  ASSERT_EQ(p.offers.size(), 28u);
  const handover::Workspace workspace;  // the skill's: 0.85 m around the shoulder, in front
  const OfferRegion region;
  double min_az = 10, max_az = -10, min_z = 10, max_z = -10;
  std::set<long> tilts;
  std::set<std::string> labels;
  for (const Offer& o : p.offers) {
    const HumanParams& h = o.scenario.human;
    EXPECT_TRUE(workspace.contains(h.offer_position, -0.03)) << o.label;  // well inside
    EXPECT_TRUE(region.contains(h.offer_position)) << o.label;
    // The person starts outside the workspace, so the rod enters it.
    EXPECT_FALSE(workspace.contains(h.start_position, 0.03)) << o.label;
    EXPECT_EQ(h.role, HumanRole::giver);
    EXPECT_NEAR(h.offer_orientation.determinant(), 1.0, 1e-12);
    EXPECT_GT(h.offer_orientation(2, 2), 0.0);  // the rod points up
    min_az = std::min(min_az, azimuth(h.offer_position));
    max_az = std::max(max_az, azimuth(h.offer_position));
    min_z = std::min(min_z, h.offer_position.z());
    max_z = std::max(max_z, h.offer_position.z());
    tilts.insert(std::lround(tilt(h.offer_orientation) * 180 / std::numbers::pi));
    labels.insert(o.label);
  }
  // Spread: both sides beyond ±60°, 0.25 m of heights, four tilts (0–40°), distinct labels.
  EXPECT_LT(min_az, -60.0 * std::numbers::pi / 180);
  EXPECT_GT(max_az, 60.0 * std::numbers::pi / 180);
  EXPECT_GE(max_z - min_z, 0.25 - 1e-12);
  EXPECT_EQ(tilts, (std::set<long>{0, 20, 30, 40}));
  EXPECT_EQ(labels.size(), 28u);
  // Every offer has its own position and rod orientation.
  for (std::size_t i = 0; i < p.offers.size(); ++i) {
    for (std::size_t j = i + 1; j < p.offers.size(); ++j) {
      const HumanParams& a = p.offers[i].scenario.human;
      const HumanParams& b = p.offers[j].scenario.human;
      EXPECT_GT((a.offer_position - b.offer_position).norm(), 0.05) << i << " " << j;
    }
  }
}

TEST(Campaign, RandomProtocolIsDeterministicAndInsideTheRegion) {
  const Protocol a = random_protocol(200, 7), b = random_protocol(200, 7),
                 c = random_protocol(200, 8), prefix = random_protocol(5, 7);
  const OfferRegion region;
  int different = 0, left = 0, right = 0, dropouts = 0;
  double min_start = 10, max_start = -10, min_k = 1e9, max_k = 0, max_tilt = 0;
  ASSERT_EQ(a.size(), 200u);
  EXPECT_TRUE(a.offers.empty());  // generated one by one
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Offer oa = a.offer(i), ob = b.offer(i);
    const HumanParams& h = oa.scenario.human;
    const HumanParams& hb = ob.scenario.human;
    EXPECT_EQ(h.offer_position, hb.offer_position);
    EXPECT_EQ(h.offer_orientation, hb.offer_orientation);
    EXPECT_EQ(h.start_time, hb.start_time);
    EXPECT_EQ(h.stand_position, hb.stand_position);
    EXPECT_EQ(oa.scenario.rod.mass, ob.scenario.rod.mass);
    EXPECT_EQ(oa.scenario.tracker.position_noise, ob.scenario.tracker.position_noise);
    if (h.offer_position != c.offer(i).scenario.human.offer_position) ++different;
    if (i < prefix.size()) {
      EXPECT_EQ(h.offer_position, prefix.offer(i).scenario.human.offer_position);
    }
    EXPECT_TRUE(region.contains(h.offer_position)) << i;
    EXPECT_TRUE(offered_from_start(h)) << i;
    max_tilt = std::max(max_tilt, tilt(h.offer_orientation));
    (h.offer_position.y() > 0 ? left : right) += 1;
    min_start = std::min(min_start, h.start_time);
    max_start = std::max(max_start, h.start_time);
    min_k = std::min(min_k, h.stiffness);
    max_k = std::max(max_k, h.stiffness);
    dropouts += oa.scenario.tracker.dropouts.empty() ? 0 : 1;
    validate(oa.scenario, "random");
  }
  EXPECT_EQ(different, 200);
  EXPECT_GT(left, 60);
  EXPECT_GT(right, 60);
  EXPECT_LE(max_tilt, region.max_tilt);
  EXPECT_GT(max_tilt, 0.6);
  EXPECT_LT(min_start, 0.5);
  EXPECT_GT(max_start, 1.3);
  EXPECT_LT(min_k, 260.0);
  EXPECT_GT(max_k, 740.0);
  EXPECT_GT(dropouts, 25);
  EXPECT_LT(dropouts, 80);
}

TEST(Campaign, WorkspaceProtocolCoversTheEnvelopeAndVariesPersonAndRod) {
  const Protocol a = workspace_protocol(400, 3), b = workspace_protocol(400, 3);
  const Envelope e;
  ASSERT_EQ(a.size(), 400u);
  EXPECT_TRUE(a.offers.empty());
  std::map<std::string, int> regions;
  int left_handed = 0, let_go = 0, hesitant = 0;
  double min_mass = 10, max_mass = 0, min_len = 10, max_len = 0, max_tilt = 0, max_offset = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Offer o = a.offer(i);
    const Scenario& s = o.scenario;
    const HumanParams& h = s.human;
    EXPECT_EQ(h.offer_position, b.offer(i).scenario.human.offer_position);
    EXPECT_TRUE(e.contains(h.offer_position)) << i;
    EXPECT_TRUE(offered_from_start(h)) << i;
    validate(s, "workspace");
    const Region g = region_of(h.offer_position);
    ++regions[g.reach];
    ++regions[g.height];
    ++regions[g.side];
    max_tilt = std::max(max_tilt, tilt(h.offer_orientation));
    ASSERT_TRUE(h.has_stand_position);
    const Vector3 out = h.stand_position - Vector3(h.offer_position.x(), h.offer_position.y(), 0);
    const double offset = std::remainder(
        std::atan2(out.y(), out.x()) - std::atan2(h.offer_position.y(), h.offer_position.x()),
        2.0 * std::numbers::pi);
    max_offset = std::max(max_offset, std::abs(offset));
    EXPECT_GE(out.norm(), 0.3 - 1e-9);
    EXPECT_LE(out.norm(), 0.6 + 1e-9);
    EXPECT_GE(h.release_load_fraction, 0.1);
    EXPECT_LE(h.release_load_fraction, 0.8);
    EXPECT_GE(h.reaction_delay, 0.1);
    EXPECT_LE(h.reaction_delay, 0.4);
    left_handed += h.handedness == Handedness::left;
    let_go += h.let_go_time >= 0.0;
    hesitant += h.hesitation_time >= 0.0;
    min_mass = std::min(min_mass, s.rod.mass);
    max_mass = std::max(max_mass, s.rod.mass);
    min_len = std::min(min_len, s.rod.length);
    max_len = std::max(max_len, s.rod.length);
  }
  for (const char* r : {"near", "far", "low", "middle", "high", "right", "centre", "left"}) {
    EXPECT_GT(regions[r], 20) << r;
  }
  EXPECT_LE(max_tilt, e.max_tilt + 1e-9);
  EXPECT_GT(max_tilt, 0.7);
  EXPECT_GT(max_offset, 35.0 * std::numbers::pi / 180.0);
  EXPECT_LE(max_offset, 40.0 * std::numbers::pi / 180.0 + 1e-9);
  EXPECT_GT(left_handed, 15);
  EXPECT_GT(let_go, 4);
  EXPECT_LT(let_go, 40);
  EXPECT_GT(hesitant, 30);
  EXPECT_LT(min_mass, 0.15);
  EXPECT_GT(max_mass, 0.95);
  EXPECT_LT(min_len, 0.21);
  EXPECT_GT(max_len, 0.39);
}

TEST(Campaign, GeneratedProtocolsNeedAtLeastOneOffer) {
  test::expect_error([] { (void)make_protocol("workspace", 0, 1); }, {"workspace", "--n"});
  test::expect_error([] { (void)make_protocol("random", 0, 1); }, {"random", "--n"});
  test::expect_error([] { (void)make_protocol("everywhere", 5, 1); }, {"everywhere"});
  EXPECT_EQ(make_protocol("workspace", 3, 1).size(), 3u);
}

TEST(Campaign, SummaryByRegionAndExcludedDrops) {
  std::vector<TrialRow> rows(4);
  const Vector3 places[4] = {{0.3, 0.0, 0.2}, {0.6, 0.4, 0.5}, {0.6, -0.4, 0.8}, {0.3, 0.0, 0.3}};
  const FailureKind kinds[4] = {FailureKind::none, FailureKind::dropped_by_person,
                                FailureKind::collision_robot_person, FailureKind::none};
  for (std::size_t i = 0; i < 4; ++i) {
    rows[i].index = i;
    rows[i].offer_position = places[i];
    rows[i].success = kinds[i] == FailureKind::none;
    rows[i].failure_kind = kinds[i];
  }
  CampaignInfo info;
  info.offers = 4;
  const CampaignSummary s = summarize(info, rows);
  EXPECT_EQ(s.excluded, 1u);
  EXPECT_DOUBLE_EQ(s.success_rate, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.success_rate_all, 0.5);
  EXPECT_EQ(s.by_region.at("near").trials, 2u);
  EXPECT_EQ(s.by_region.at("near").successes, 2u);
  EXPECT_EQ(s.by_region.at("far").excluded, 1u);
  EXPECT_EQ(s.by_region.at("high").failures.at("collision: robot_person"), 1u);
  EXPECT_EQ(s.by_region.at("left").trials, 1u);
  EXPECT_EQ(s.by_region.at("right").trials, 1u);
  EXPECT_EQ(s.by_region.at("centre").trials, 2u);
  EXPECT_EQ(s.by_region.at("low").trials, 2u);
  EXPECT_EQ(s.by_region.at("near/low/centre").trials, 2u);
  const std::string json = campaign_summary_json(s);
  for (const char* key : {"\"by_region\"", "\"near\"", "\"cells\"", "\"near/low/centre\"",
                          "\"excluded_dropped_by_person\": 1", "\"success_rate_all_trials\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  }
}

TEST(Campaign, APersonWhoseReleaseAsksALiftBeyondThePullLimitIsCountedStillAFailure) {
  TrialVariation heavy;  // 1 kg, 200 N/m, lets go at 20 %: 3.9 cm up, 5.8 N at 2 cm
  heavy.rod_mass = 1.0;
  heavy.stiffness = 200.0;
  heavy.release_load_fraction = 0.2;
  EXPECT_TRUE(release_needs_pull(heavy));
  TrialVariation v = heavy;
  v.stiffness = 450.0;  // 1.74 cm up
  EXPECT_FALSE(release_needs_pull(v));
  v = heavy;
  v.rod_mass = 0.5;  // 0.9 N at 2 cm: the world's rule does not count a pull there
  v.release_load_fraction = 0.1;
  EXPECT_FALSE(release_needs_pull(v));
  v = heavy;
  v.let_go_time = 2.0;
  EXPECT_FALSE(release_needs_pull(v));
  v = heavy;
  v.hold_forever = true;
  EXPECT_FALSE(release_needs_pull(v));

  std::vector<TrialRow> rows(3);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].index = i;
    rows[i].variation = heavy;
  }
  rows[0].success = true;
  rows[1].failure_kind = FailureKind::timeout;
  rows[2].variation.stiffness = 800.0;
  rows[2].failure_kind = FailureKind::timeout;
  CampaignInfo info;
  info.offers = 3;
  const CampaignSummary s = summarize(info, rows);
  EXPECT_EQ(s.release_needs_pull, 2u);
  EXPECT_EQ(s.release_needs_pull_failed, 1u);
  EXPECT_EQ(s.successes, 1u);
  EXPECT_EQ(s.excluded, 0u);  // still counted against the skill
  const std::string json = campaign_summary_json(s);
  const std::size_t at = json.find("\"release_needs_pull\"");
  ASSERT_NE(at, std::string::npos) << json;
  const std::string entry = json.substr(at, json.find('}', at) - at);
  EXPECT_NE(entry.find("\"trials\": 2"), std::string::npos) << entry;
  EXPECT_NE(entry.find("\"failed\": 1"), std::string::npos) << entry;
}

TEST(Campaign, RerunReproducesTheCampaignsTrial) {
  Protocol p = workspace_protocol(3, 5);
  p.modifiers.push_back([](Offer& o) { o.scenario.duration = 4.0; });
  CampaignOptions options;
  options.seed = 5;
  options.parameters.robot_to_human = false;
  const std::vector<TrialRow> rows = run_campaign(panda(), p, options);
  ASSERT_EQ(rows.size(), 3u);
  const TrialSummary again = rerun_trial(panda(), p, 2, options, nullptr);
  EXPECT_EQ(make_row(2, p.offer(2), again), rows[2]);
  EXPECT_EQ(rows[2].variation, variation_of(p.offer(2).scenario));
  test::expect_error([&] { (void)rerun_trial(panda(), p, 3, options, nullptr); }, {"rerun", "3"});
}

// Two `workspace` offers (seed 1) whose rod the reach pressed 4.5–5.7 cm from the grasp centre,
// beside the palm, until the world's 20 N limit (21.3 and 20.1 N): the skill now backs away from
// the push and reaches again, and the force stays below the limit.
TEST(Campaign, AReachPushingTheRodBesideThePalmBacksOffBeforeTheForceLimit) {
  const Protocol p = workspace_protocol(1000, 1);
  CampaignOptions options = receiving_options();
  // The approach-cone rule's grasp, which pushed these rods beside the palm (the grasp choice
  // approaches 139 otherwise, and it does not push).
  options.parameters.grasp_choice.enabled = false;
  // Distances to the grasp point (measured to the rod's axis, grasp.axial_tolerance, offer 139's
  // rod is within the palm's grasp zone and is grasped on contact).
  options.parameters.grasp.axial_tolerance = 0.0;
  for (const std::size_t index : {139u, 31u}) {
    const TrialSummary s = rerun_trial(panda(), p, index, options, nullptr);
    EXPECT_NE(s.outcome.kind, FailureKind::contact_force)
        << index << ": " << s.failure.value_or("");
    EXPECT_LT(s.max_contact_force_n, 20.0) << index;
    const auto pushed = std::find_if(s.transitions.begin(), s.transitions.end(), [](const auto& t) {
      return t.reason == handover::Reason::pushed;
    });
    ASSERT_NE(pushed, s.transitions.end()) << index;
    EXPECT_EQ(pushed->from, handover::State::reaching);
    const auto again = std::find_if(pushed, s.transitions.end(), [](const auto& t) {
      return t.from == handover::State::idle && t.to == handover::State::reaching;
    });
    EXPECT_NE(again, s.transitions.end()) << index << ": the offer was not reached for again";
  }
}

// random-0518 (seed 1): the avoidance rows hold the hand 4–7 cm to the side of the rod while the
// approach goes on, and the open finger meets the rod beside the palm, pushing it and the person's
// arm into the hand (from 1 to 11 N in 0.2 s, below thresholds.push for its push_time). With a
// finger that near the rod the push is thresholds.finger_push: the reach backs off before it.
TEST(Campaign, AFingerPushingTheRodBesideThePalmBacksOffAtTheLowerFingerPushForce) {
  const Protocol p = random_protocol(1000, 1);
  CampaignOptions options = receiving_options();
  const TrialSummary s = rerun_trial(panda(), p, 517, options, nullptr);
  EXPECT_TRUE(s.collisions.empty()) << s.failure.value_or("");
  EXPECT_NE(std::find_if(s.transitions.begin(), s.transitions.end(),
                         [](const auto& t) { return t.reason == handover::Reason::pushed; }),
            s.transitions.end());
  EXPECT_LT(s.max_contact_force_n, options.parameters.push_force);  // 7.1–7.2 N
  // At push_force the finger pushed to 11.7 N (and, in the Release build, the person's forearm
  // into the hand: `collision: robot_person` at 13.26 s).
  CampaignOptions old = options;
  old.parameters.finger_push_force = old.parameters.push_force;
  const TrialSummary o = rerun_trial(panda(), p, 517, old, nullptr);
  EXPECT_GT(o.max_contact_force_n, 10.0) << o.failure.value_or("success");
}

// workspace-0479 (seed 1) with the shaped approach: a 0.94 kg rod on a 218 N/m arm whose support
// yields (0.43 s). The lift left the rod above where the arm holds it, the support went on
// shedding weight through the release check's push down as fast as the push loaded the arm, the
// load stayed put, and the skill retracted while the person still carried 4.8 N (`pulled from the
// person` at 6.78 s, before the check's leg back up). Raised back, the rod unloads the arm: the
// check sees it, the lift goes on, and the person lets go.
TEST(Campaign, AReleaseCheckOnTheWayBackUpSeesASupportThatYieldsAsTheRodSinks) {
  const Protocol p = workspace_protocol(1000, 1);
  CampaignOptions options = receiving_options();
  options.parameters.approach.shaped = true;
  // The approach as it was when the case was found: the limit near the person's hand changes
  // this offer's timing (released at 6.78 s with it, a success that no longer needs the leg up).
  options.parameters.approach.hand_speed = options.parameters.approach.far_speed;
  const TrialSummary s = rerun_trial(panda(), p, 478, options, nullptr);
  EXPECT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_NE(s.outcome.kind, FailureKind::pulled_from_person);
  // The first check passed on the way down (the load moved 0.1–0.3 N with the 3 mm sink); its leg
  // up failed, so the first release is later than the down leg's 6.78 s.
  const auto released = std::find_if(s.transitions.begin(), s.transitions.end(), [](const auto& t) {
    return t.reason == handover::Reason::released;
  });
  ASSERT_NE(released, s.transitions.end());
  EXPECT_GT(released->t, 7.0);
}

// The shaped approach slows near the person's hand, not only near the rod: in `workspace-0512`
// the arm passed within 10 cm of the hand at 0.82 m/s with the tool 0.2–0.4 m from the rod.
TEST(Campaign, TheShapedApproachSlowsWhereverTheArmIsNearThePersonsHand) {
  const Protocol p = workspace_protocol(1000, 1);
  CampaignOptions options = receiving_options();
  options.parameters.approach.shaped = true;
  const TrialSummary s = rerun_trial(panda(), p, 511, options, nullptr);
  EXPECT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_LE(s.peak_speed_near_hand_mps, 0.25);
  CampaignOptions object_only = options;
  object_only.parameters.approach.hand_speed = object_only.parameters.approach.far_speed;
  const TrialSummary o = rerun_trial(panda(), p, 511, object_only, nullptr);
  EXPECT_GT(o.peak_speed_near_hand_mps, 0.5);
}

// The near-hand limit on the trajectory's own timing (approach.hand_limit, off by default):
// `workspace-0243`, -0265 and -0964, whose people withdrew from the default reach's hand coming
// close at 0.75–0.97 m/s, are taken with the tool at most 0.25 m/s within 10 cm of their hand.
TEST(Campaign, TheNearHandLimitOnTheDefaultTimingKeepsTheHandSlowNearThePerson) {
  const Protocol p = workspace_protocol(1000, 1);
  CampaignOptions options = receiving_options();
  CampaignOptions held = options;
  held.parameters.approach.hand_limit = true;
  for (const std::size_t index : {242u, 264u, 963u}) {
    const TrialSummary o = rerun_trial(panda(), p, index, options, nullptr);
    EXPECT_EQ(o.failure.value_or("").rfind("person withdrew", 0), 0u)
        << index << ": " << o.failure.value_or("");
    EXPECT_GT(o.peak_speed_near_hand_mps, 0.5) << index;
    const TrialSummary s = rerun_trial(panda(), p, index, held, nullptr);
    EXPECT_TRUE(s.success) << index << ": " << s.failure.value_or("");
    EXPECT_LE(s.peak_speed_near_hand_mps, 0.25) << index;
  }
}

// The skill (`base`: the default) against it with `change` undone on `indices` of `workspace`
// (1000 offers, seed 1): with it, no collision (and success, if `succeeds`); without it, a
// failure whose reason starts with `old_failure`.
void expect_fixed_by(const std::function<void(baton::handover::Parameters&)>& change,
                     std::initializer_list<std::size_t> indices, bool succeeds,
                     const std::string& old_failure,
                     const baton::handover::Parameters& base = baton::handover::Parameters{}) {
  const Protocol p = workspace_protocol(1000, 1);
  CampaignOptions options;
  options.seed = 1;
  options.parameters = base;
  options.parameters.robot_to_human = false;
  CampaignOptions old = options;
  change(old.parameters);
  for (const std::size_t index : indices) {
    const TrialSummary s = rerun_trial(panda(), p, index, options, nullptr);
    if (succeeds) {
      EXPECT_TRUE(s.success) << index << ": " << s.failure.value_or("");
    }
    EXPECT_TRUE(s.collisions.empty()) << index << ": " << s.failure.value_or("");
    const TrialSummary o = rerun_trial(panda(), p, index, old, nullptr);
    EXPECT_EQ(o.failure.value_or("").rfind(old_failure, 0), 0u)
        << index << " (without the change): " << o.failure.value_or("");
  }
}

// random-0276 (seed 1): the open finger pushed the rod beside the palm and the reach backed off;
// reaching again at the same grasp, it pushed it three more times until the trial's end. The reach
// after a push now starts with the grasp slid along the rod (reach_search.slide_length; without
// the slide, slide_length 0, it pushes again).
TEST(Campaign, AReachAfterAPushTakesTheRodHigherUp) {
  const Protocol p = random_protocol(1000, 1);
  CampaignOptions options = receiving_options();
  const auto pushes = [](const TrialSummary& s) {
    return std::count_if(s.transitions.begin(), s.transitions.end(),
                         [](const auto& t) { return t.reason == handover::Reason::pushed; });
  };
  const TrialSummary s = rerun_trial(panda(), p, 275, options, nullptr);
  EXPECT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_EQ(pushes(s), 1);
  CampaignOptions old = options;
  old.parameters.reach_search.slide_length = 0.0;
  const TrialSummary o = rerun_trial(panda(), p, 275, old, nullptr);
  EXPECT_FALSE(o.success);
  EXPECT_GE(pushes(o), 3);
}

// Rods pushed out of the closing fingers, tracked between 2.5 and 3 cm from the grasp centre:
// at the old grasp_check_distance (3 cm) the hand stayed closed on nothing until the passing
// timeout (`not grasped`); at 2.5 cm the miss is seen, the hand opens and the rod is taken.
// (`workspace-0968`, the third such, closed on a wrench error against the approach, which is no
// longer a contact: AForceAgainstTheApproachIsNotAContact.)
TEST(Campaign, AGraspMissedByTwoAndAHalfCentimetresIsRetried) {
  const auto old_distance = [](baton::handover::Parameters& q) { q.grasp_check_distance = 0.03; };
  expect_fixed_by(old_distance, {3u, 881u}, true, "not grasped");
}

// Two `workspace` offers (seed 1) whose rod struck the back of the hand with the approach-cone rule
// alone: workspace-0622, to the robot's left (0.30 m from the base's axis, 0.37 m high), and
// workspace-0908, 0.22 m from the base's axis and 0.90 m high. From the ready pose the rule's
// grasp ran joint 4 into its folded limit (0622) and joint 7 into its upper limit (0908); with the
// grasp choice (docs/handover.md, "Approach") the rod is taken without a link or the back of the
// hand touching it. Since the kinematic world's fingers block a rod (docs/sim.md, "Hand–rod
// contact"), 0622's rod meets the open finger before the back of the hand: pushed away, the
// reach then stalls beside it; and since a finger's push backs off at thresholds.finger_push,
// 0908's reach backs off before the rod reaches the back of the hand; its re-reach (the grasp
// slid up the rod since a reach after a push slides it) then grazes the back of the hand
// (`collision: rod_hand_back`, 0.0 mm; before the slide: backed off twice, and the third reach
// failed too late to retry).
TEST(Campaign, OffersBehindTheBackOfTheHandAndCloseToTheBaseAreTakenWithoutTouchingTheRod) {
  const auto without_choice = [](baton::handover::Parameters& q) {
    q.grasp_choice.enabled = false;
  };
  // Without the choice the reach stalls beside the rod (since 2026-12-18 its press beside the
  // palm backs it off, and the trial ends still passing instead of still reaching).
  expect_fixed_by(without_choice, {621u}, true, "timeout: still");
  CampaignOptions options = receiving_options();
  const Protocol p = workspace_protocol(1000, 1);
  const TrialSummary s = rerun_trial(panda(), p, 907, options, nullptr);
  EXPECT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_TRUE(s.collisions.empty()) << s.failure.value_or("");
  CampaignOptions old = options;
  without_choice(old.parameters);
  const TrialSummary o = rerun_trial(panda(), p, 907, old, nullptr);
  EXPECT_FALSE(o.success);
  EXPECT_GE(std::count_if(o.transitions.begin(), o.transitions.end(),
                          [](const auto& t) { return t.reason == handover::Reason::pushed; }),
            1);
}

// `workspace` offers (seed 1) whose reach stalled without a contact until the trial's end: at
// its goal with the rod up to 1 cm beyond it (the tracker's calibration error; workspace-0280,
// -0704), or held back by the person's hand row 1.3–3 cm short of the grasp, which lay 9–11 cm
// above the person's grip (-0844). The stalled reach now searches deeper, or slides the
// grasp along the rod away from the held end. Traced with the hand closing on contact: the
// pre-shaping hand takes these without the search. (-0842, held back 9 cm above the grip as
// -0844, is now taken without the search: the grasp slides up the rod for the fingers to clear
// the person's hand, finger_slide() in the skill.)
TEST(Campaign, AStalledReachSearchesDeeperOrAlongTheRodAwayFromThePersonsHand) {
  baton::handover::Parameters on_contact;
  on_contact.grasp.anticipate = false;
  on_contact.grasp.axial_tolerance = 0.0;
  const auto without_search = [](baton::handover::Parameters& q) {
    q.reach_search.speed = 0.0;
    q.reach_search.slide_speed = 0.0;
  };
  expect_fixed_by(without_search, {279u, 703u, 843u}, true, "timeout: still reaching", on_contact);
}

// Low `workspace` offers (seed 1) in which link 7 struck the table as the hand reached down for
// the rod (workspace-0236, -0840): the table's rows keep every capsule's ends above it.
TEST(Campaign, LowOffersAreReachedWithoutTouchingTheTable) {
  expect_fixed_by([](baton::handover::Parameters& q) { q.avoidance.table = false; }, {235u, 839u},
                  false, "collision: robot_table");
}

// Four `workspace` offers (seed 1) of heavy rods held by soft arms whose person the lift pulled:
// the hand turned with the person's pull (the passing admittance's moment), and the person's
// grip, 10–18 cm below the grasp, swung 2 cm from where their arm held it while the hand itself
// rose 0.6–1.5 cm (0117: 0.6 cm); and the palm's push before the contact had moved their hand
// 5–7 mm already (0543). The lift now counts the grip's displacement and the push, and turns
// less while it lifts.
TEST(Campaign, ALiftThatTurnsTheRodDoesNotPullThePersonsHand) {
  const Protocol p = workspace_protocol(1000, 1);
  CampaignOptions options = receiving_options();
  for (const std::size_t index : {116u, 542u, 791u, 915u}) {
    const TrialSummary s = rerun_trial(panda(), p, index, options, nullptr);
    EXPECT_NE(s.outcome.kind, FailureKind::pulled_from_person)
        << index << ": " << s.failure.value_or("");
  }
}

// Two offers (seed 1, the anticipated grasp) whose person the avoidance rows pulled once both held
// the rod: their hand and forearm move with the robot's hand through it, and the rows, fed their
// velocity, read the lift carrying them as the arm approaching and moved the robot's hand away —
// up 2.3 cm (workspace-0716, the hand's rows) or 1.5 cm back along the approach (random-0609, the
// forearm's). The person's rows are now off while both hold the rod; with either set left on,
// its offer is pulled again.
TEST(Campaign, ThePersonsArmRowsDoNotPullTheRodWhileBothHoldIt) {
  CampaignOptions options = receiving_options();
  options.parameters.grasp.anticipate = true;
  options.parameters.grasp.axial_tolerance = 0.03;
  const TrialSummary hand =
      rerun_trial(panda(), workspace_protocol(1000, 1), 715, options, nullptr);
  EXPECT_TRUE(hand.success) << hand.failure.value_or("");
  const TrialSummary forearm =
      rerun_trial(panda(), random_protocol(1000, 1), 608, options, nullptr);
  EXPECT_TRUE(forearm.success) << forearm.failure.value_or("");
}

TEST(Campaign, TrialSeedsDependOnSeedAndIndexOnly) {
  EXPECT_EQ(trial_seed(1, 5), trial_seed(1, 5));
  EXPECT_NE(trial_seed(1, 5), trial_seed(1, 6));
  EXPECT_NE(trial_seed(1, 5), trial_seed(2, 5));
  const Protocol p = paper28_protocol();
  const TrialSpec spec = trial_spec(p.offers[3], 9, 3);
  EXPECT_EQ(spec.seed, trial_seed(9, 3));
  ASSERT_EQ(spec.stages.size(), 1u);
  EXPECT_EQ(spec.stages[0].seed, spec.seed);
  EXPECT_EQ(spec.name, "paper28-04");
}

TEST(Campaign, StatisticsOnKnownValues) {
  const Statistics s = statistics({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(5.0 / 3.0));  // sample standard deviation
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(statistics({3.0, 1.0, 2.0}).median, 2.0);
  EXPECT_DOUBLE_EQ(statistics({7.0}).std, 0.0);
  EXPECT_EQ(statistics({}), Statistics{});
}

TEST(Campaign, FailureReasonsAreWrittenFromTheTypedOutcome) {
  Outcome o;
  EXPECT_EQ(reason(o), "");
  o.kind = FailureKind::collision_robot_person;
  o.time = 2.0571;
  o.link = "panda_link7";
  o.other = "forearm";
  o.value = 0.004;
  EXPECT_EQ(reason(o), "collision: robot_person (panda_link7, forearm)");
  EXPECT_EQ(message(o), "collision: robot_person (panda_link7, forearm) at 2.057 s, depth 4.0 mm");
  o.kind = FailureKind::collision_self;
  o.other = "panda_link2";
  EXPECT_EQ(reason(o), "collision: self (panda_link7, panda_link2)");
  o.kind = FailureKind::collision_robot_table;
  EXPECT_EQ(reason(o), "collision: robot_table (panda_link7)");
  o = Outcome{};
  o.kind = FailureKind::passing_timeout;
  o.other = "passing (receive)";
  EXPECT_EQ(reason(o), "timeout: passing (receive)");
  // The message says who failed to do what: the giver did not let go, the receiver did not take.
  EXPECT_NE(message(o).find("the person did not let go"), std::string::npos) << message(o);
  o.other = "passing (give)";
  EXPECT_NE(message(o).find("the person did not take the rod"), std::string::npos) << message(o);
  EXPECT_EQ(message(o).find("let go"), std::string::npos) << message(o);
  o.other = "passing (receive)";
  o.kind = FailureKind::timeout;
  o.other = "reaching";
  EXPECT_EQ(reason(o), "timeout: still reaching");
  o = Outcome{FailureKind::contact_force, 1.5, "", "", 23.4};
  EXPECT_EQ(reason(o), "contact force above 20 N");
  EXPECT_NE(message(o).find("23.4 N"), std::string::npos) << message(o);
  EXPECT_EQ(reason({FailureKind::dropped_by_person}), "dropped by the person");
  EXPECT_EQ(reason({FailureKind::pulled_from_person}), "pulled from the person");
  EXPECT_EQ(reason({FailureKind::person_withdrew}), "person withdrew");
  EXPECT_EQ(reason({FailureKind::dropped}), "dropped");
  // Every kind's name reads back.
  for (int k = 0; k <= static_cast<int>(FailureKind::incomplete); ++k) {
    const auto kind = static_cast<FailureKind>(k);
    EXPECT_EQ(failure_kind_from_string(to_string(kind)), kind) << k;
  }
  EXPECT_FALSE(failure_kind_from_string("collision"));
}

std::vector<TrialRow> known_rows() {
  std::vector<TrialRow> rows(5);
  const double times[5] = {2.0, 3.0, 0.0, 4.0, 0.0};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    TrialRow& r = rows[i];
    r.index = i;
    r.label = "offer, \"" + std::to_string(i) + "\"";  // a comma and quotes
    r.offer_position = Vector3(0.1 + 0.2, 1e-300, std::numbers::pi);
    r.offer_axis = Vector3(0.0, -0.0, 1.0 / 3.0);
    r.seed = trial_seed(1, i);
    r.success = i != 2 && i != 4;
    r.max_contact_force_n = 1.0 + static_cast<double>(i);
    r.peak_approach_speed_mps = 0.1 * static_cast<double>(i);
    if (r.success) {
      r.handover_time_s = times[i];
      r.reach_time_s = 0.5 * times[i];
      r.closing_time_s = 0.1;
      r.holding_time_s = 0.25 * times[i] - 0.1;
      r.release_time_s = 0.25 * times[i];
      r.give_time_s = 1.0 + times[i];
      r.speed_at_contact_mps = times[i] < 3.5 ? 0.1 : 0.2;  // one above the limit
      r.peak_speed_near_hand_mps = 0.1;
      r.grasped = r.retracted = true;
    }
  }
  Outcome collision{FailureKind::collision_rod_link, 3.1, "panda_link7"};
  rows[2].failure_kind = collision.kind;
  rows[2].failure = message(collision);
  rows[2].failure_reason = reason(collision);
  rows[2].failure_time_s = 3.1;
  rows[2].collisions = 1;
  rows[2].variation.rod_mass = 0.1 + 0.2;
  rows[2].variation.left_handed = true;
  Outcome limits{FailureKind::limit_violation};
  limits.violations.velocity = 3;
  rows[4].failure_kind = limits.kind;
  rows[4].failure = message(limits);
  rows[4].failure_reason = reason(limits);
  rows[4].violations.velocity = 3;
  rows[4].variation.let_go_time = 1.0 / 3.0;
  rows[4].variation.hold_forever = true;
  return rows;
}

TEST(Campaign, SummaryCountsFailuresByReason) {
  CampaignInfo info;
  info.protocol = "test";
  info.offers = 6;
  std::vector<TrialRow> rows = known_rows();
  std::reverse(rows.begin(), rows.end());  // the order of the rows does not matter
  const CampaignSummary s = summarize(info, rows);
  EXPECT_EQ(s.trials, 5u);
  EXPECT_EQ(s.successes, 3u);
  EXPECT_DOUBLE_EQ(s.success_rate, 0.6);
  EXPECT_EQ(s.failures_by_reason,
            (std::map<std::string, std::size_t>{{"collision: rod_link (panda_link7)", 1},
                                                {"limit violation", 1}}));
  EXPECT_DOUBLE_EQ(s.handover_time_s.mean, 3.0);  // successes only: 2, 3, 4
  EXPECT_DOUBLE_EQ(s.handover_time_s.std, 1.0);
  EXPECT_DOUBLE_EQ(s.handover_time_s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.reach_time_s.median, 1.5);
  EXPECT_DOUBLE_EQ(s.closing_time_s.median, 0.1);
  EXPECT_DOUBLE_EQ(s.holding_time_s.median, 0.65);
  EXPECT_DOUBLE_EQ(s.release_time_s.max, 1.0);
  EXPECT_DOUBLE_EQ(s.give_time_s.median, 4.0);
  EXPECT_DOUBLE_EQ(s.speed_at_contact_mps.max, 0.2);
  EXPECT_EQ(s.over_speed_at_contact, 1u);
  EXPECT_EQ(s.over_speed_near_hand, 0u);
  EXPECT_DOUBLE_EQ(s.max_contact_force_n.max, 4.0);  // successes only: 1, 2, 4
  EXPECT_EQ(s.max_contact_force_n.count, 3u);
  EXPECT_EQ(s.violations.velocity, 3u);
  EXPECT_EQ(s.trials_with_violations, 1u);
  EXPECT_EQ(s.collisions, 1u);
  EXPECT_EQ(s.missing, std::vector<std::size_t>{5});
  const std::string json = campaign_summary_json(s);
  for (const char* key :
       {"\"trials\": 5", "\"successes\": 3", "\"success_rate\": 0.6", "\"failures_by_reason\"",
        "\"handover_time_s\"", "\"median\": 3.0", "\"max_contact_force_n\"", "\"violations\"",
        "\"handover_phases_s\"", "\"speed_limits\"", "\"successes_over_at_contact\": 1"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  }
}

TEST(Campaign, RowsRoundTripThroughCsvExactly) {
  const std::vector<TrialRow> rows = known_rows();
  const std::string csv = rows_csv(rows);
  EXPECT_EQ(rows_from_csv(csv, "trials.csv"), rows);
  EXPECT_EQ(rows_csv(rows_from_csv(csv, "trials.csv")), csv);
}

TEST(Campaign, BadTrialsCsvNamesTheLine) {
  std::string csv = rows_csv(known_rows());
  const std::size_t line3 = csv.find('\n', csv.find('\n') + 1) + 1;
  const std::size_t cell = csv.find(",0.30000000000000004,", line3);
  ASSERT_NE(cell, std::string::npos);
  csv.replace(cell, 21, ",zero,");
  try {
    rows_from_csv(csv, "trials.csv");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("trials.csv:3: column 'offer_x'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(rows_from_csv("index,label\n", "trials.csv"), Error);
}

TEST(Campaign, ShardsPartitionTheTrials) {
  EXPECT_EQ(parse_shard("2/3").index, 2u);
  EXPECT_EQ(parse_shard("2/3").count, 3u);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "1/3x", ""}) {
    EXPECT_THROW(parse_shard(bad), Error) << bad;
  }
  for (std::size_t i = 0; i < 20; ++i) {
    int owners = 0;
    for (std::size_t k = 1; k <= 3; ++k)
      owners += Shard{k, 3}.contains(i) ? 1 : 0;
    EXPECT_EQ(owners, 1);
  }
}

// A shard's summary lists no missing trials, so its memory does not grow with the campaign: one
// trial of 10 million used to build a list of the 9 999 999 others (80 MB). The whole campaign
// (and a merge) still lists what is missing, and the shard's summary keeps `offers`.
TEST(Campaign, AShardsSummaryDoesNotGrowWithTheCampaign) {
  TrialRow row;
  row.index = 0;
  CampaignInfo info;
  info.protocol = "random";
  info.offers = 10'000'000;
  const auto dir = scratch("huge_shard");
  const CampaignSummary shard = write_campaign(dir, info, {row}, Shard{1, 10'000'000});
  EXPECT_TRUE(shard.missing.empty()) << shard.missing.size();
  EXPECT_EQ(shard.info.offers, 10'000'000u);
  EXPECT_NE(read(dir / "summary.json").find("\"offers\": 10000000"), std::string::npos);
  info.offers = 3;
  const CampaignSummary whole = write_campaign(dir, info, {row});
  EXPECT_EQ(whole.missing, (std::vector<std::size_t>{1, 2}));
}

TEST(Protocol, TheWorldKeyChoosesTheWorldOfEveryOffer) {
  const char* offers = "offers:\n  - {position: [0.55, 0, 0.4], axis: [0, 0, 1]}\n";
  EXPECT_EQ(protocol_from_string(offers, "p.yaml").world, WorldKind::kinematic);
  const Protocol top = protocol_from_string(std::string("world: mujoco\n") + offers, "p.yaml");
  EXPECT_EQ(top.world, WorldKind::mujoco);
  EXPECT_EQ(top.offer(0).scenario.world.kind, WorldKind::mujoco);
  const Protocol base =
      protocol_from_string(std::string("base: {world: {kind: mujoco}}\n") + offers, "p.yaml");
  EXPECT_EQ(base.world, WorldKind::mujoco);
  expect_protocol_error(std::string("world: ode\n") + offers,
                        {"p.yaml", "world", "expected kinematic or mujoco"});
  expect_protocol_error(std::string("world: mujoco\nbase: {world: kinematic}\n") + offers,
                        {"p.yaml", "world", "base.world.kind is kinematic"});
  expect_protocol_error(std::string("base: {world: physx}\n") + offers, {"p.yaml", "world"});
}

TEST(Campaign, TheSummaryNamesTheWorldAndMergeKeepsWorldsApart) {
  const Protocol protocol = paper28_protocol();
  CampaignInfo info;
  info.protocol = "paper28";
  info.offers = 2;
  info.world = "mujoco";
  EXPECT_NE(campaign_summary_json(summarize(info, {})).find("\"world\": \"mujoco\""),
            std::string::npos);
  const auto a = scratch("world_a"), b = scratch("world_b");
  TrialRow row;
  row.index = 0;
  row.label = protocol.offer(0).label;
  write_campaign(a, info, {row}, parse_shard("1/2"));
  CampaignInfo kinematic = info;
  kinematic.world = "kinematic";
  row.index = 1;
  write_campaign(b, kinematic, {row}, parse_shard("2/2"));
  test::expect_error([&] { read_campaigns({a, b}); }, {"another campaign", "world"});
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

TEST(Campaign, ProtocolFile) {
  const Protocol p = protocol_from_string(R"(
name: mine
base:
  duration: 9.0
  tracker: {dropout_rate: 0.0}
offers:
  - position: [0.55, 0.1, 0.40]
    axis: [0, 0.3, 1]
    label: left
    start_time: 1.2
    reach_duration: 0.7
  - position: [0.5, -0.2, 0.35]
    rpy: [0.2, 0, 0]
    reaction_delay: 0.2
    hold_forever: true
)",
                                          "p.yaml");
  EXPECT_EQ(p.name, "mine");
  ASSERT_EQ(p.offers.size(), 2u);
  const Scenario& a = p.offers[0].scenario;
  EXPECT_EQ(p.offers[0].label, "left");
  EXPECT_EQ(p.offers[1].label, "offer-2");
  EXPECT_DOUBLE_EQ(a.duration, 9.0);
  EXPECT_DOUBLE_EQ(a.tracker.dropout_rate, 0.0);
  EXPECT_EQ(a.q0.size(), 0);  // starts at the skill's rest unless the base says
  EXPECT_DOUBLE_EQ(a.human.start_time, 1.2);
  EXPECT_DOUBLE_EQ(a.human.reach_duration, 0.7);
  EXPECT_NEAR((a.human.offer_orientation.col(2) - Vector3(0, 0.3, 1).normalized()).norm(), 0.0,
              1e-12);
  const HumanParams& b = p.offers[1].scenario.human;
  EXPECT_NEAR(tilt(b.offer_orientation), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(b.reaction_delay, 0.2);
  EXPECT_TRUE(b.hold_forever);
}

TEST(Campaign, BadProtocolFilesNameTheLineAndKey) {
  expect_protocol_error("offers:\n  - position: [0.5, 0, 0.4]\n    axiz: [0, 0, 1]\n",
                        {"p.yaml:3:", "offers[0].axiz", "unknown key"});
  expect_protocol_error("offers:\n  - axis: [0, 0, 1]\n", {"p.yaml:2:", "offers[0].position"});
  expect_protocol_error("offers:\n  - position: [0.5, 0, 0.4]\n  - position: [0.5, 0]\n",
                        {"p.yaml:3:", "offers[1].position", "3 numbers"});
  expect_protocol_error("offers:\n  - {position: [0.5, 0, 0.4], axis: [0, 0, 0]}\n",
                        {"p.yaml:2:", "axis", "zero"});
  expect_protocol_error("offers:\n  - {position: [0.5, 0, 0.4], start_time: -3}\n",
                        {"p.yaml:2", "offers[0]", "human.start_time", "out of range"});
  expect_protocol_error("name: x\noffer: []\n", {"p.yaml:2:", "'offer'", "unknown key"});
  expect_protocol_error("offers: []\n", {"p.yaml:1:", "offers", "non-empty"});
  expect_protocol_error("base:\n  human: {stifness: 3}\noffers:\n  - {position: [0.5, 0, 0.4]}\n",
                        {"p.yaml", "base", "human.stifness"});
  expect_protocol_error("offers:\n  - position: [0.5, 0, 0.4\n", {"p.yaml", "not valid YAML"});
  EXPECT_THROW(make_protocol("no_such_protocol", 1, 1), Error);
}

// A tiny campaign: the first 6 paper28 offers with a 2.5 s time limit (the approaches start;
// rows differ per offer and seed).
Protocol tiny() {
  Protocol p = paper28_protocol();
  p.offers.resize(6);
  for (Offer& o : p.offers)
    o.scenario.duration = 2.5;
  return p;
}

CampaignInfo tiny_info() {
  CampaignInfo info;
  info.protocol = "paper28";
  info.seed = 11;
  info.offers = 6;
  return info;
}

TEST(Campaign, ResultsDoNotDependOnJobsAndShardsMergeExactly) {
  const Protocol p = tiny();
  CampaignOptions options;
  options.seed = 11;
  options.parameters.robot_to_human = false;
  options.jobs = 1;
  std::size_t reported = 0;
  options.progress = [&reported](std::size_t done, std::size_t total) {
    EXPECT_LE(done, total);
    reported = done;
  };
  const std::vector<TrialRow> one = run_campaign(panda(), p, options);
  EXPECT_EQ(reported, 6u);
  options.jobs = 2;
  options.progress = nullptr;
  const std::vector<TrialRow> two = run_campaign(panda(), p, options);
  ASSERT_EQ(one.size(), 6u);
  EXPECT_EQ(one, two);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].index, i);
    EXPECT_EQ(one[i].seed, trial_seed(11, i));
  }

  const auto whole = scratch("whole");
  write_campaign(whole, tiny_info(), one);
  std::vector<std::filesystem::path> shards;
  for (std::size_t k = 1; k <= 3; ++k) {
    options.shard = {k, 3};
    const std::vector<TrialRow> rows = run_campaign(panda(), p, options);
    EXPECT_EQ(rows.size(), 2u);
    shards.push_back(scratch("shard" + std::to_string(k)));
    write_campaign(shards.back(), tiny_info(), rows, options.shard);
  }
  const auto [info, rows] = read_campaigns(shards);
  EXPECT_EQ(info, tiny_info());
  const auto merged = scratch("merged");
  write_campaign(merged, info, rows);
  EXPECT_EQ(read(merged / "trials.csv"), read(whole / "trials.csv"));
  EXPECT_EQ(read(merged / "summary.json"), read(whole / "summary.json"));
  EXPECT_NE(read(shards[0] / "summary.json").find("\"shard\": \"1/3\""), std::string::npos);

  // Overlapping shards and shards of another campaign are refused.
  EXPECT_THROW(read_campaigns({shards[0], shards[0]}), Error);
  CampaignInfo other = tiny_info();
  other.seed = 12;
  const auto foreign = scratch("foreign");
  write_campaign(foreign, other, {}, Shard{1, 3});
  EXPECT_THROW(read_campaigns({shards[0], foreign}), Error);
  for (const auto& dir : {whole, merged, foreign})
    std::filesystem::remove_all(dir);
  for (const auto& dir : shards)
    std::filesystem::remove_all(dir);
}

TEST(Campaign, DifferentSeedsGiveDifferentTrials) {
  Protocol p = tiny();
  p.offers.resize(2);
  CampaignOptions options;
  options.parameters.robot_to_human = false;
  options.seed = 1;
  const auto a = run_campaign(panda(), p, options);
  options.seed = 2;
  const auto b = run_campaign(panda(), p, options);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_NE(a[0].seed, b[0].seed);
  // The sensor noise differs: so does the robot's motion.
  EXPECT_NE(a[0].peak_approach_speed_mps, b[0].peak_approach_speed_mps);
}

}  // namespace
}  // namespace baton::sim

namespace baton::sim {
namespace {

// paper28-09: on main before the avoidance rows the robot's hand met the person's forearm at
// 2.37 s; with the rows (the arm tracked by the world's trackers) the same trial has no contact
// with the person, and without them it collides again (the check can fail). Both with the
// approach-cone rule's grasp: the grasp choice's grasp does not cross the forearm even without the
// rows; with both on the trial has no contact with the person either.
TEST(Campaign, Paper28Offer9NoLongerCrossesTheForearm) {
  const Protocol protocol = paper28_protocol();
  {
    handover::Parameters params;
    params.robot_to_human = false;
    Trial trial(panda(), trial_spec(protocol.offer(8), 1, 8), params);
    const TrialSummary& s = trial.run();
    EXPECT_TRUE(std::none_of(s.collisions.begin(), s.collisions.end(), [](const auto& c) {
      return c.type == CollisionKind::robot_person;
    })) << s.failure.value_or("success");
  }
  for (const bool avoid : {true, false}) {
    handover::Parameters params;
    params.robot_to_human = false;
    params.avoidance.enabled = avoid;
    params.grasp_choice.enabled = false;
    Trial trial(panda(), trial_spec(protocol.offer(8), 1, 8), params);
    const TrialSummary& s = trial.run();
    const bool person = std::any_of(s.collisions.begin(), s.collisions.end(), [](const auto& c) {
      return c.type == CollisionKind::robot_person;
    });
    EXPECT_EQ(person, !avoid) << (avoid ? "with" : "without")
                              << " avoidance: " << s.failure.value_or("success");
  }
}

}  // namespace
}  // namespace baton::sim
