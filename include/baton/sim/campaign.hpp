#pragma once
// Evaluation campaigns (docs/campaign.md): many simulated handovers, each an offer of the rod by
// the simulated giver, run with the handover skill and summarised. A protocol is the list of
// offers (`paper28`: the paper's 28 offers over its quarter-sphere workspace, §4.2 and Fig. 6;
// `random`: N offers with the person and the sensors varied from the seed; or a YAML file). Trial
// i's seed depends only on the campaign seed and i, so a campaign gives the same rows with any
// number of worker threads and in any shard; the summary is computed from the rows in index order,
// and every number in trials.csv round-trips exactly, so merged shards equal the unsharded run.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/geometry.hpp"
#include "baton/sim/random.hpp"
#include "baton/sim/scenario.hpp"
#include "baton/sim/sensor_variation.hpp"
#include "baton/sim/trial.hpp"

namespace baton::sim {

class MotionRecording;

/// Where the protocols put offers: the part of the paper's workspace (the quarter sphere of radius
/// 0.8 m centred at the robot base, x ≥ 0 in front of the robot, z ≥ 0 above its base: the skill's
/// handover::Workspace) where a person standing in front of the robot offers a rod and the Panda
/// reaches it comfortably: within `max_radius` of the base (inside the sphere by more than the
/// skill's hysteresis and the tracker's noise), at least `min_reach` from the base's vertical axis
/// (clear of the robot's resting hand at (0.41, 0, 0.62) and its body), between `min_height` and
/// `max_height` above the base (around the default offer's 0.40 m), and within `max_azimuth` of
/// +x_w either side (azimuth φ from +x_w towards +y_w, the robot's left). All in {w}.
struct OfferRegion {
  double max_radius = 0.76;   ///< [m]
  double min_reach = 0.48;    ///< [m]
  double min_height = 0.22;   ///< [m]
  double max_height = 0.55;   ///< [m]
  double max_azimuth = 1.22;  ///< 70° [rad]
  double max_tilt = 0.79;     ///< rod axis up to 45° from vertical (random protocol) [rad]

  /// Whether p ({w}) is in the region (within `tolerance` [m, rad]).
  bool contains(const Vector3& p, double tolerance = 1e-9) const noexcept;
};

/// The point at horizontal distance `reach` [m] from the base's vertical axis, azimuth [rad] and
/// height [m], in {w}.
Vector3 cylindrical_point(double reach, double azimuth, double height) noexcept;

/// One offer: the giver's scenario of a trial (its seed is set per trial) and a label.
struct Offer {
  std::string label;  ///< its name in trials.csv and for `--rerun` (e.g. "workspace-0042")
  Scenario scenario;  ///< the giver's scenario (the offer pose is its object's rest pose)
};

/// The handover envelope (docs/conventions.md §6): where a person may offer a rod that a Panda can
/// take — within `max_shoulder` of the shoulder (the joint-2 axis, `shoulder_height` above the
/// base) and at least `min_shoulder` from it, at least `min_reach` from the base's vertical axis,
/// between `min_height` and `max_height` above the base, within `max_azimuth` of +x_w, the rod
/// tilted up to `max_tilt` from vertical. All in {w}.
struct Envelope {
  double shoulder_height = 0.333;           ///< [m]
  double max_shoulder = 0.8;                ///< [m]
  double min_shoulder = 0.3;                ///< [m]
  double min_reach = 0.2;                   ///< [m]
  double min_height = 0.15;                 ///< [m]
  double max_height = 0.95;                 ///< [m]
  double max_azimuth = 1.3089969389957472;  ///< 75° [rad]
  double max_tilt = std::numbers::pi / 4;   ///< 45° [rad]

  /// Whether p ({w}) is in the envelope (within `tolerance` [m, rad]).
  bool contains(const Vector3& p, double tolerance = 1e-9) const noexcept;
};

/// The fixed partition of the envelope campaigns report by (summary.json `by_region`): near the
/// base axis (ρ < 0.45 m) or far; low (z < 0.35 m), middle or high (z > 0.65 m); right
/// (azimuth < −25°), centre or left (> +25°).
struct Region {
  static constexpr double near_reach = 0.45;                  ///< [m]
  static constexpr double low_height = 0.35;                  ///< [m]
  static constexpr double high_height = 0.65;                 ///< [m]
  static constexpr double side_azimuth = 0.4363323129985824;  ///< 25° [rad]
  const char* reach;                                          ///< "near" or "far"
  const char* height;                                         ///< "low", "middle" or "high"
  const char* side;                                           ///< "right", "centre" or "left"
};
/// The region of an offer position ({w}).
Region region_of(const Vector3& offer) noexcept;

/// A campaign's offers: a fixed list (paper28, files) or generated one by one from the campaign
/// seed and the index (random, workspace: memory does not grow with the number of offers).
struct Protocol {
  std::string name;           ///< "paper28", "random", "workspace" or the file's `name`
  std::vector<Offer> offers;  ///< the fixed list (empty for a generated protocol)
  std::size_t generated = 0;  ///< a generated protocol's number of offers
  std::function<Offer(std::size_t)> generate;  ///< offer i of a generated protocol
  /// Applied to every offer, in order (time limit, replay).
  std::vector<std::function<void(Offer&)>> modifiers;
  /// The world its trials run in (a file's `world:` or `base.world.kind`; `--world` overrides).
  WorldKind world = WorldKind::kinematic;

  /// The number of offers (trials of the campaign).
  std::size_t size() const noexcept { return generate ? generated : offers.size(); }
  /// Offer i (generated or from the list, with the modifiers applied).
  Offer offer(std::size_t i) const;
  /// Keeps the first n offers.
  void truncate(std::size_t n);
  /// Runs every offer in `kind` (`--world`: overrides the file's `world:`); the campaign's
  /// CampaignOptions::world must build that world.
  void set_world(WorldKind kind);
  /// Multiplies every offer's time limit by `factor` (> 0): a bidirectional campaign gives each
  /// trial twice the protocol's, the time of two handovers (docs/campaign.md).
  void scale_duration(double factor);
};

/// The scenario every protocol's offer starts from: a giver with the defaults of docs/sim.md, a
/// 15 s time limit, and the robot starting at the palm-forward rest of the demo (the palm towards
/// the person, z_tf up).
Scenario campaign_base_scenario();

/// The base scenario with the offer at `position` ({obj} in {w}) and `orientation`; the person
/// starts 0.40 m further out (horizontally, along the offer's azimuth) and 0.25 m lower, with the
/// forearm pointing outwards and down along that azimuth, as the default giver does along +x_w.
Offer make_offer(const Scenario& base, const Vector3& position, const Matrix3& orientation,
                 std::string label);

/// The paper's 28 offers (§4.2): 4 height layers (0.25–0.50 m) of 7 azimuths each, −67.5° (right)
/// to +67.5° (left), staggered between layers, inside the offer region; each with its own rod tilt
/// (0–40°) and tilt direction (docs/campaign.md).
Protocol paper28_protocol(const Scenario& base = campaign_base_scenario());
/// N offers drawn from the seed (offer i from its own stream: the first offers of a larger
/// campaign are the same): position uniform in the offer region's volume, rod axis uniform over
/// the directions within max_tilt of vertical, and the person's timing, stiffness, tremor and
/// drift, the tracker's noise, latency and dropouts, and the wrench sensor's bias and noise varied
/// over the ranges of docs/conventions.md §5.1.
Protocol random_protocol(std::size_t n, std::uint64_t seed,
                         const Scenario& base = campaign_base_scenario());
/// N offers uniform over the handover envelope's volume (offer i from its own stream), the rod
/// axis uniform within max_tilt of vertical, and every person, object and sensor variation of
/// `random` (docs/campaign.md, "What is varied").
Protocol workspace_protocol(std::size_t n, std::uint64_t seed,
                            const Scenario& base = campaign_base_scenario());
/// The person and object variations of random/workspace drawn from `rng` into `offer`: where the
/// person stands (±40° around the offer's azimuth, 0.3–0.6 m out) and where their hand rests,
/// handedness, the release rule, early release, holding on, hesitation, withdrawal, the rod.
void vary_person_and_rod(Offer& offer, Random& rng);
/// How fast the person's support yields to a robot that takes some of the weight
/// (HumanParams::support_yield_time, 0.2–1.0 s), drawn last so that the draws before it are those
/// of the world before it had the yield.
void vary_support(HumanParams& h, Random& rng);
/// A protocol file (YAML): `name`, an optional `world` (kinematic or mujoco), an optional `base`
/// scenario (docs/sim.md keys) and `offers`, a list of {position, axis | rpy, label, and per-offer
/// person keys}. Throws baton::Error naming the file, the line and the key.
Protocol load_protocol(const std::filesystem::path& file);
/// The same from a YAML text; `source` names it in errors.
Protocol protocol_from_string(std::string_view yaml, std::string_view source = "<string>");
/// `paper28`, `random` or `workspace` (n offers from `seed`, n ≥ 1) or a protocol file.
Protocol make_protocol(std::string_view name_or_file, std::size_t n, std::uint64_t seed);
/// Every offer replays `recording` (HumanParams::replay); its last pose becomes the offer pose.
void apply_replay(Protocol& protocol, const std::shared_ptr<const MotionRecording>& recording);

/// Trial i's seed: campaign seed and index mixed by splitmix64.
std::uint64_t trial_seed(std::uint64_t campaign_seed, std::size_t index) noexcept;
/// The one-stage trial of an offer, with trial_seed(campaign_seed, index).
TrialSpec trial_spec(const Offer& offer, std::uint64_t campaign_seed, std::size_t index);

/// The slice `index`/`count` (1-based) of a campaign: trial i belongs to shard (i mod count) + 1.
struct Shard {
  std::size_t index = 1;  ///< K of `--shard K/N`, 1 ≤ K ≤ count
  std::size_t count = 1;  ///< N of `--shard K/N`, ≥ 1
  /// Whether trial `trial` (0-based index) belongs to this shard.
  bool contains(std::size_t trial) const noexcept { return trial % count == index - 1; }
  /// Whether this is the whole campaign (1/1).
  bool whole() const noexcept { return count == 1; }
};
/// Parses "K/N" (1 ≤ K ≤ N). Throws baton::Error.
Shard parse_shard(std::string_view text);

/// What a trial varied (random/workspace draw them; fixed protocols have their values): one
/// trials.csv column each, so any trial can be reproduced and looked at.
struct TrialVariation {
  double stand_x = 0.0;       ///< the person's standing point, x in {w} [m]
  double stand_y = 0.0;       ///< the person's standing point, y in {w} [m]
  bool left_handed = false;   ///< the person offers with the left hand
  bool hold_forever = false;  ///< the person never lets go by their release rule
  /// The person releases once carrying less than this share of the rod's weight m g.
  double release_load_fraction = 0.0;
  double release_confirm_time = 0.0;  ///< [s]
  double reaction_delay = 0.0;        ///< [s]
  double release_duration = 0.0;      ///< [s]
  double let_go_time =
      -1.0;  ///< the person lets go at this time whatever the robot does [s]; < 0: never
  double hold_time = 0.0;            ///< holds at least this long after the load first dropped [s]
  double hesitation_time = -1.0;     ///< the person's reach pauses at this time [s]; < 0: never
  double hesitation_duration = 0.0;  ///< [s]
  /// The person withdraws when the robot's hand comes closer than this ... [m] (0: never)
  double withdraw_if_closer_than = 0.0;
  double withdraw_if_faster_than = 0.0;       ///< ... and faster than this [m/s]
  double stiffness = 0.0;                     ///< the person's arm stiffness holding the rod [N/m]
  double rod_length = 0.0;                    ///< [m]
  double rod_radius = 0.0;                    ///< [m]
  double rod_mass = 0.0;                      ///< [kg]
  double rod_com_height = 0.0;                ///< centre of mass above the bottom end [m]
  double rod_grasp_height = 0.0;              ///< {obj} origin above the bottom end [m]
  double rod_grip_height = 0.0;               ///< the person's hand centre above the bottom end [m]
  double wrench_bias_force = 0.0;             ///< [N]
  double tracker_latency = 0.0;               ///< [s]
  double wrench_bias_moment = 0.0;            ///< [N·m]
  double wrench_model_error_mass = 0.0;       ///< [kg]
  double wrench_model_error_damping = 0.0;    ///< [N·s/m]
  double tracker_calibration_position = 0.0;  ///< |calibration shift| [m]
  double tracker_calibration_angle = 0.0;     ///< |calibration rotation| [rad]
  double support_yield_time = 0.0;  ///< the person's support yields with this time constant [s]
  /// Field by field.
  bool operator==(const TrialVariation&) const = default;
};
/// What the scenario of an offer varies (its person, rod and sensor settings).
TrialVariation variation_of(const Scenario& scenario);
/// Whether the person's release rule asks for a lift the world counts as a pull: by their static
/// balance (their arm's spring of `stiffness` about where it holds the rod, carrying the whole
/// weight m g until the robot lifts), the load they carry falls to release_load_fraction · m g
/// only once their hand is (1 − release_load_fraction) · m g / stiffness above where their arm
/// holds it, beyond kPullDistance, while at kPullDistance they still hold with more than
/// kPullForce (m g − stiffness · kPullDistance). No robot wins such a trial; it still counts as
/// a failure (docs/sim.md, "Outcomes"). False for a person who lets go on their own clock, never
/// lets go, or whose support yields (support_yield_time > 0: they give the weight up without
/// being displaced).
bool release_needs_pull(const TrialVariation& v) noexcept;

/// One trial's result: a row of trials.csv.
struct TrialRow {
  std::size_t index = 0;                         ///< the trial's index in the protocol (0-based)
  std::string label;                             ///< the offer's label
  Vector3 offer_position = Vector3::Zero();      ///< {obj} at the offer, {w} [m]
  Vector3 offer_axis = Vector3::UnitZ();         ///< rod axis at the offer, {w}
  std::uint64_t seed = 0;                        ///< trial_seed(campaign seed, index)
  bool success = false;                          ///< TrialSummary::success
  FailureKind failure_kind = FailureKind::none;  ///< the outcome's kind; none on success
  std::string failure_reason;                    ///< reason(outcome); empty on success
  std::string failure;                           ///< TrialSummary::failure; empty on success
  std::optional<double> failure_time_s;          ///< Outcome::time, when there is one [s]
  bool grasped = false;                          ///< the robot closed its hand on the rod
  bool retracted = false;                        ///< the robot retracted holding it
  bool taken = false;                            ///< bidirectional: the person took the rod back
  std::optional<double> handover_time_s;  ///< the paper's (TrialSummary::handover_time_s) [s]
  std::optional<double> reach_time_s;     ///< its phases (TrialSummary::handover_phases): reach [s]
  std::optional<double> closing_time_s;   ///< ... closing the hand [s]
  std::optional<double> holding_time_s;   ///< ... both holding [s]
  std::optional<double> release_time_s;   ///< ... detecting the release [s]
  std::optional<double> give_time_s;      ///< robot-to-human (TrialSummary::give_time_s) [s]
  double duration_s = 0.0;                ///< [s]
  double max_contact_force_n = 0.0;       ///< [N]
  double mean_contact_force_n = 0.0;      ///< [N]
  double peak_approach_speed_mps = 0.0;   ///< [m/s]
  double peak_speed_near_hand_mps = 0.0;  ///< [m/s]
  double speed_at_contact_mps = 0.0;      ///< [m/s]
  double both_hold_time_s = 0.0;          ///< [s]
  Violations violations;                  ///< joint limit violations (TrialSummary::violations)
  std::uint64_t failed_grasps = 0;        ///< grasps missed and retried
  std::uint64_t hand_command_changes = 0;  ///< TrialSummary::hand_command_changes
  std::size_t collisions = 0;              ///< collision events recorded
  TrialVariation variation;                ///< what the trial varied
};
/// Field by field, doubles exactly.
bool operator==(const TrialRow& a, const TrialRow& b) noexcept;

/// The row of trial `index` of `offer` from its summary.
TrialRow make_row(std::size_t index, const Offer& offer, const TrialSummary& summary);

/// Runs every trial of `protocol` in `shard` with `jobs` worker threads, each building its own
/// Trial (the model is shared read-only: its expression nodes are immutable). `progress` (if set)
/// is called from the calling thread about 5 times a second and at the end with (done, total).
struct CampaignOptions {
  handover::Parameters parameters;  ///< the skill's, the same for every trial
  /// Builds every trial's world (empty: the kinematic world); shared by the worker threads, so it
  /// must be callable concurrently (both worlds' factories are).
  WorldFactory world;
  std::uint64_t seed = 1;  ///< the campaign seed (trial_seed)
  std::size_t jobs = 1;    ///< worker threads, ≥ 1
  Shard shard;             ///< the trials to run (default: all)
  /// Called with (done, total) trials; may be empty.
  std::function<void(std::size_t done, std::size_t total)> progress;
};
/// The rows of the shard's trials, in index order.
std::vector<TrialRow> run_campaign(const model::RobotModel& model, const Protocol& protocol,
                                   const CampaignOptions& options);
/// Runs trial `index` of `protocol` (as run_campaign does) with `recorder` on.
TrialSummary rerun_trial(const model::RobotModel& model, const Protocol& protocol,
                         std::size_t index, const CampaignOptions& options, Recorder* recorder);

/// Mean, sample standard deviation (n − 1; 0 for n < 2), median (mean of the middle two for even
/// n), min and max; all 0 for no values.
struct Statistics {
  std::size_t count = 0;  ///< number of values
  double mean = 0.0;      ///< [the values' unit]
  double std = 0.0;       ///< sample standard deviation [the values' unit]
  double median = 0.0;    ///< [the values' unit]
  double min = 0.0;       ///< [the values' unit]
  double max = 0.0;       ///< [the values' unit]
  /// Field by field, doubles exactly.
  bool operator==(const Statistics&) const = default;
};
/// Sums in the given order (the campaign passes values in index order).
Statistics statistics(std::vector<double> values);

/// What identifies a campaign (the same in all its shards).
struct CampaignInfo {
  std::string protocol;                   ///< Protocol::name
  std::uint64_t seed = 1;                 ///< the campaign seed
  std::size_t offers = 0;                 ///< trials of the whole campaign
  std::string reaching = "minimum_jerk";  ///< the skill's reaching profile
  bool bidirectional = false;             ///< robot_to_human (a receiver stage)
  std::string params;                     ///< parameter file, or empty
  std::string replay;                     ///< motion recording, or empty
  std::string world = "kinematic";        ///< the world the trials ran in (docs/physics.md)
  /// Field by field (merge accepts only shards of equal info).
  bool operator==(const CampaignInfo&) const = default;
};

/// Trials, successes and failures of one region of the envelope.
struct RegionSummary {
  std::size_t trials = 0;                       ///< trials with the offer in the region
  std::size_t successes = 0;                    ///< of those, successful
  std::size_t excluded = 0;                     ///< dropped by the person (no robot could win them)
  std::map<std::string, std::size_t> failures;  ///< by category()
  /// Field by field.
  bool operator==(const RegionSummary&) const = default;
};

/// A campaign's (or a merge's) results: summary.json (docs/campaign.md).
struct CampaignSummary {
  CampaignInfo info;          ///< what campaign it is
  std::size_t trials = 0;     ///< trials run (rows)
  std::size_t successes = 0;  ///< successful trials
  /// Trials no robot could win (dropped by the person before the robot's hand reached the rod):
  /// counted apart and left out of success_rate.
  std::size_t excluded = 0;
  double success_rate = 0.0;                              ///< successes / (trials − excluded)
  double success_rate_all = 0.0;                          ///< successes / trials
  std::map<std::string, std::size_t> failures_by_reason;  ///< by reason() (failed trials)
  std::map<std::string, std::size_t> failures_by_kind;    ///< by category()
  /// By region of the envelope: "near"/"far", "low"/"middle"/"high", "right"/"centre"/"left",
  /// and the cells "near/low/right" etc.
  std::map<std::string, RegionSummary> by_region;
  Statistics handover_time_s;           ///< over the successful trials
  Statistics max_contact_force_n;       ///< per-trial maxima, successful trials
  Statistics mean_contact_force_n;      ///< successful trials
  Statistics peak_approach_speed_mps;   ///< successful trials
  Statistics peak_speed_near_hand_mps;  ///< successful trials
  Statistics speed_at_contact_mps;      ///< successful trials
  /// The handover time's phases (TrialSummary::handover_phases), successful trials: reach [s].
  Statistics reach_time_s;
  Statistics closing_time_s;  ///< ... closing the hand [s]
  Statistics holding_time_s;  ///< ... both holding [s]
  Statistics release_time_s;  ///< ... detecting the release [s]
  Statistics give_time_s;     ///< robot-to-human, successful trials
  /// Successful trials faster than kSpeedNearHand within 10 cm of the person's hand.
  std::size_t over_speed_near_hand = 0;
  std::size_t over_speed_at_contact = 0;  ///< ... faster than kSpeedAtContact at contact
  Statistics both_hold_time_s;            ///< successful trials
  /// Hand command changes per trial (TrialSummary::hand_command_changes), every trial.
  Statistics hand_command_changes;
  Violations violations;                   ///< summed over trials
  std::size_t trials_with_violations = 0;  ///< trials with at least one limit violation
  std::size_t collisions = 0;              ///< collision events, summed over trials
  /// Trials whose person's release asks for a pull (release_needs_pull), and of those, failed.
  std::size_t release_needs_pull = 0;
  std::size_t release_needs_pull_failed = 0;  ///< ... of those, failed
  std::vector<std::size_t> missing;  ///< indices < info.offers without a row (partial merge)
};
/// Collaborative-robot comfort limits near a person: the tool speed within 10 cm of
/// their hand and at the palm's contact with the rod they hold [m/s].
inline constexpr double kSpeedNearHand = 0.25;   ///< within 10 cm of the hand [m/s]
inline constexpr double kSpeedAtContact = 0.15;  ///< at the palm's contact with the rod [m/s]

/// The summary of `rows` (sorted by index first).
CampaignSummary summarize(const CampaignInfo& info, std::vector<TrialRow> rows);

/// trials.csv: header and one row per trial (sorted by index); numbers in the shortest form that
/// reads back to the same double.
std::string rows_csv(std::vector<TrialRow> rows);
/// Reads trials.csv. Throws baton::Error naming the file and the line.
std::vector<TrialRow> rows_from_csv(std::string_view csv, std::string_view source = "<string>");
/// summary.json text (2-space indent); `shard` is written only when not the whole campaign.
std::string campaign_summary_json(const CampaignSummary& summary, const Shard& shard = {});

/// Writes trials.csv and summary.json into `dir` (created). Throws baton::Error.
CampaignSummary write_campaign(const std::filesystem::path& dir, const CampaignInfo& info,
                               const std::vector<TrialRow>& rows, const Shard& shard = {});
/// Reads the shard outputs in `dirs` (trials.csv and summary.json each), checks that they are of
/// the same campaign and do not overlap, and returns the info and all rows sorted by index.
/// Throws baton::Error naming the folder.
std::pair<CampaignInfo, std::vector<TrialRow>> read_campaigns(
    const std::vector<std::filesystem::path>& dirs);

}  // namespace baton::sim
