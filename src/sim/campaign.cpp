// Campaign runs, per-trial rows, statistics, trials.csv / summary.json and the merge of shards
// (docs/campaign.md). Protocols are in protocol.cpp.

#include "baton/sim/campaign.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "baton/error.hpp"
#include "baton/sim/human.hpp"
#include "baton/sim/output_file.hpp"

namespace baton::sim {

namespace {

// The real-valued columns of TrialVariation, after the fixed ones and left_handed.
using VariationColumn = std::pair<const char*, double TrialVariation::*>;
const std::vector<VariationColumn>& variation_columns() {
  static const std::vector<VariationColumn> columns = {
      {"stand_x", &TrialVariation::stand_x},
      {"stand_y", &TrialVariation::stand_y},
      {"release_load_fraction", &TrialVariation::release_load_fraction},
      {"release_confirm_time", &TrialVariation::release_confirm_time},
      {"reaction_delay", &TrialVariation::reaction_delay},
      {"release_duration", &TrialVariation::release_duration},
      {"let_go_time", &TrialVariation::let_go_time},
      {"hold_time", &TrialVariation::hold_time},
      {"hesitation_time", &TrialVariation::hesitation_time},
      {"hesitation_duration", &TrialVariation::hesitation_duration},
      {"withdraw_if_closer_than", &TrialVariation::withdraw_if_closer_than},
      {"withdraw_if_faster_than", &TrialVariation::withdraw_if_faster_than},
      {"stiffness", &TrialVariation::stiffness},
      {"rod_length", &TrialVariation::rod_length},
      {"rod_radius", &TrialVariation::rod_radius},
      {"rod_mass", &TrialVariation::rod_mass},
      {"rod_com_height", &TrialVariation::rod_com_height},
      {"rod_grasp_height", &TrialVariation::rod_grasp_height},
      {"rod_grip_height", &TrialVariation::rod_grip_height},
      {"wrench_bias_force", &TrialVariation::wrench_bias_force},
      {"tracker_latency", &TrialVariation::tracker_latency},
      {"wrench_bias_moment", &TrialVariation::wrench_bias_moment},
      {"wrench_model_error_mass", &TrialVariation::wrench_model_error_mass},
      {"wrench_model_error_damping", &TrialVariation::wrench_model_error_damping},
      {"tracker_calibration_position", &TrialVariation::tracker_calibration_position},
      {"tracker_calibration_angle", &TrialVariation::tracker_calibration_angle},
      {"support_yield_time", &TrialVariation::support_yield_time}};
  return columns;
}

const std::vector<std::string>& row_columns() {
  static const std::vector<std::string> columns = {"index",
                                                   "label",
                                                   "offer_x",
                                                   "offer_y",
                                                   "offer_z",
                                                   "axis_x",
                                                   "axis_y",
                                                   "axis_z",
                                                   "seed",
                                                   "success",
                                                   "failure_kind",
                                                   "failure_reason",
                                                   "failure",
                                                   "failure_time_s",
                                                   "grasped",
                                                   "retracted",
                                                   "taken",
                                                   "handover_time_s",
                                                   "reach_time_s",
                                                   "closing_time_s",
                                                   "holding_time_s",
                                                   "release_time_s",
                                                   "give_time_s",
                                                   "duration_s",
                                                   "max_contact_force_n",
                                                   "mean_contact_force_n",
                                                   "peak_approach_speed_mps",
                                                   "peak_speed_near_hand_mps",
                                                   "speed_at_contact_mps",
                                                   "both_hold_time_s",
                                                   "violations_position",
                                                   "violations_velocity",
                                                   "violations_acceleration",
                                                   "violations_jerk",
                                                   "violations_rejected",
                                                   "failed_grasps",
                                                   "hand_command_changes",
                                                   "collisions",
                                                   "left_handed",
                                                   "hold_forever"};
  static const std::vector<std::string> all = [] {
    std::vector<std::string> c = columns;
    for (const auto& [name, member] : variation_columns())
      c.push_back(name);
    return c;
  }();
  return all;
}

// The shortest text that reads back to the same double.
std::string number(double v) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, v);
  return ec == std::errc() ? std::string(text, end) : std::string("nan");
}

// A cell quoted when it holds a comma, a quote or a line break (RFC 4180); rows_from_csv reads it
// back.
std::string csv_cell(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + '"';
}

// One CSV line's cells (quoted cells with "" for a quote). False on an unterminated quote.
bool split_csv(std::string_view line, std::vector<std::string>& cells) {
  cells.clear();
  std::string cell;
  bool in_quotes = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_quotes) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        in_quotes = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      in_quotes = true;
    } else if (c == ',') {
      cells.push_back(std::move(cell));
      cell.clear();
    } else {
      cell += c;
    }
  }
  cells.push_back(std::move(cell));
  return !in_quotes;
}

nlohmann::ordered_json stats_json(const Statistics& s) {
  return {{"count", s.count},   {"mean", s.mean}, {"std", s.std},
          {"median", s.median}, {"min", s.min},   {"max", s.max}};
}

// Files larger than this are not read by the merge: a trials.csv row is about 300 bytes, so this
// is about 3 million trials per shard.
constexpr std::uintmax_t kMaxShardFileBytes = std::uintmax_t{1} << 30;
// The largest campaign (summary.json's `offers`) merge accepts: it lists the missing trials.
constexpr std::size_t kMaxMergedOffers = 10'000'000;

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot read");
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (!ec && size > kMaxShardFileBytes) {
    throw Error(file.string() + ": larger than " + std::to_string(kMaxShardFileBytes >> 20) +
                " MiB (the limit of a campaign output read by merge)");
  }
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

bool operator==(const TrialRow& a, const TrialRow& b) noexcept {
  const Violations &va = a.violations, &vb = b.violations;
  return a.index == b.index && a.label == b.label && a.offer_position == b.offer_position &&
         a.offer_axis == b.offer_axis && a.seed == b.seed && a.success == b.success &&
         a.failure_kind == b.failure_kind && a.failure_time_s == b.failure_time_s &&
         a.variation == b.variation && a.failure_reason == b.failure_reason &&
         a.failure == b.failure && a.grasped == b.grasped && a.retracted == b.retracted &&
         a.taken == b.taken && a.handover_time_s == b.handover_time_s &&
         a.reach_time_s == b.reach_time_s && a.closing_time_s == b.closing_time_s &&
         a.holding_time_s == b.holding_time_s && a.release_time_s == b.release_time_s &&
         a.give_time_s == b.give_time_s && a.speed_at_contact_mps == b.speed_at_contact_mps &&
         a.duration_s == b.duration_s && a.max_contact_force_n == b.max_contact_force_n &&
         a.mean_contact_force_n == b.mean_contact_force_n &&
         a.peak_approach_speed_mps == b.peak_approach_speed_mps &&
         a.peak_speed_near_hand_mps == b.peak_speed_near_hand_mps &&
         a.both_hold_time_s == b.both_hold_time_s && va.position == vb.position &&
         va.velocity == vb.velocity && va.acceleration == vb.acceleration && va.jerk == vb.jerk &&
         va.rejected == vb.rejected && a.failed_grasps == b.failed_grasps &&
         a.hand_command_changes == b.hand_command_changes && a.collisions == b.collisions;
}

Shard parse_shard(std::string_view text) {
  const std::size_t slash = text.find('/');
  std::size_t k = 0, n = 0;
  const char* end = text.data() + text.size();
  bool ok = slash != std::string_view::npos;
  if (ok) {
    const auto a = std::from_chars(text.data(), text.data() + slash, k);
    const auto b = std::from_chars(text.data() + slash + 1, end, n);
    ok = a.ec == std::errc() && a.ptr == text.data() + slash && b.ec == std::errc() &&
         b.ptr == end && n >= 1 && k >= 1 && k <= n;
  }
  if (!ok) {
    throw Error("shard '" + std::string(text) + "': expected K/N with 1 <= K <= N, e.g. 2/8");
  }
  return {k, n};
}

bool release_needs_pull(const TrialVariation& v) noexcept {
  if (v.hold_forever || v.let_go_time >= 0.0 || v.support_yield_time > 0.0 || v.stiffness <= 0.0)
    return false;
  const double weight = v.rod_mass * kGravity;
  const double lift = (1.0 - v.release_load_fraction) * weight / v.stiffness;
  return lift > kPullDistance && weight - v.stiffness * kPullDistance > kPullForce;
}

TrialVariation variation_of(const Scenario& s) {
  const HumanParams& h = s.human;
  TrialVariation v;
  // The standing point the person model uses (its default on the ray through the offer).
  const Human person(h, s.rod, s.world.table_height, 1);
  v.stand_x = person.stand().x();
  v.stand_y = person.stand().y();
  v.left_handed = h.handedness == Handedness::left;
  v.hold_forever = h.hold_forever;
  v.release_load_fraction = h.release_load_fraction;
  v.release_confirm_time = h.release_confirm_time;
  v.reaction_delay = h.reaction_delay;
  v.release_duration = h.release_duration;
  v.let_go_time = h.let_go_time;
  v.hold_time = h.hold_time;
  v.hesitation_time = h.hesitation_time;
  v.hesitation_duration = h.hesitation_duration;
  v.withdraw_if_closer_than = h.withdraw_if_closer_than;
  v.withdraw_if_faster_than = h.withdraw_if_faster_than;
  v.stiffness = h.stiffness;
  v.rod_length = s.rod.length;
  v.rod_radius = s.rod.radius;
  v.rod_mass = s.rod.mass;
  v.rod_com_height = s.rod.com();
  v.rod_grasp_height = s.rod.grasp_height;
  v.rod_grip_height = s.rod.grip_height;
  v.wrench_bias_force = s.wrench.bias_force;
  v.tracker_latency = s.tracker.latency;
  v.wrench_bias_moment = s.wrench.bias_moment;
  v.wrench_model_error_mass = s.wrench.model_error_mass;
  v.wrench_model_error_damping = s.wrench.model_error_damping;
  v.tracker_calibration_position = s.tracker.calibration_position.norm();
  v.tracker_calibration_angle = s.tracker.calibration_rotation.norm();
  v.support_yield_time = h.support_yield_time;
  return v;
}

TrialRow make_row(std::size_t index, const Offer& offer, const TrialSummary& s) {
  TrialRow r;
  r.index = index;
  r.label = offer.label;
  r.offer_position = offer.scenario.human.offer_position;
  r.offer_axis = offer.scenario.human.offer_orientation.col(2);
  r.seed = s.seed;
  r.success = s.success;
  r.failure = s.failure.value_or("");
  r.failure_kind = s.outcome.kind;
  r.failure_reason = reason(s.outcome);
  if (s.outcome.kind != FailureKind::none && s.outcome.time >= 0.0) {
    r.failure_time_s = s.outcome.time;
  }
  r.variation = variation_of(offer.scenario);
  r.grasped = s.grasped;
  r.retracted = s.retracted;
  r.taken = s.taken;
  // Times are sums of steps: rounded to 1 ns, a sum of 374 steps of 1 ms reads 0.374, not
  // 0.3740000000000003 (trials.csv then holds exactly the row's values).
  const auto ns = [](double t) { return std::round(t * 1e9) / 1e9; };
  if (s.handover_time_s) r.handover_time_s = ns(*s.handover_time_s);
  if (s.handover_phases) {
    r.reach_time_s = ns(s.handover_phases->reach_s);
    r.closing_time_s = ns(s.handover_phases->closing_s);
    r.holding_time_s = ns(s.handover_phases->holding_s);
    r.release_time_s = ns(s.handover_phases->release_s);
  }
  if (s.give_time_s) r.give_time_s = ns(*s.give_time_s);
  r.speed_at_contact_mps = s.speed_at_contact_mps;
  r.duration_s = ns(s.duration_s);
  r.max_contact_force_n = s.max_contact_force_n;
  r.mean_contact_force_n = s.mean_contact_force_n;
  r.peak_approach_speed_mps = s.peak_approach_speed_mps;
  r.peak_speed_near_hand_mps = s.peak_speed_near_hand_mps;
  r.both_hold_time_s = ns(s.both_hold_time_s);
  r.violations = s.violations;
  r.failed_grasps = s.failed_grasps;
  r.hand_command_changes = s.hand_command_changes;
  r.collisions = s.collisions.size();
  return r;
}

std::vector<TrialRow> run_campaign(const model::RobotModel& model, const Protocol& protocol,
                                   const CampaignOptions& options) {
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < protocol.size(); ++i) {
    if (options.shard.contains(i)) indices.push_back(i);
  }
  std::vector<TrialRow> rows(indices.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable finished;
  auto worker = [&] {
    try {
      for (std::size_t k = next++; k < indices.size() && !stop; k = next++) {
        const std::size_t i = indices[k];
        const Offer offer = protocol.offer(i);
        Trial trial(model, trial_spec(offer, options.seed, i), options.parameters, options.world);
        rows[k] = make_row(i, offer, trial.run());
        ++done;
        finished.notify_one();
      }
    } catch (...) {
      const std::lock_guard lock(mutex);
      if (!error) error = std::current_exception();
      stop = true;
    }
    finished.notify_one();
  };
  const std::size_t jobs =
      std::clamp<std::size_t>(options.jobs, 1, std::max<std::size_t>(1, indices.size()));
  std::vector<std::thread> threads;
  threads.reserve(jobs);
  for (std::size_t j = 0; j < jobs; ++j)
    threads.emplace_back(worker);
  if (options.progress) {
    std::unique_lock lock(mutex);
    while (true) {
      finished.wait_for(lock, std::chrono::milliseconds(200));
      const std::size_t d = done;
      if (d >= indices.size() || stop) break;
      lock.unlock();
      options.progress(d, indices.size());
      lock.lock();
    }
  }
  for (std::thread& t : threads)
    t.join();
  if (error) std::rethrow_exception(error);
  if (options.progress) options.progress(indices.size(), indices.size());
  return rows;
}

TrialSummary rerun_trial(const model::RobotModel& model, const Protocol& protocol,
                         std::size_t index, const CampaignOptions& options, Recorder* recorder) {
  if (index >= protocol.size()) {
    throw Error("rerun: trial " + std::to_string(index) + " is beyond the protocol's " +
                std::to_string(protocol.size()) + " offers");
  }
  Trial trial(model, trial_spec(protocol.offer(index), options.seed, index), options.parameters,
              options.world);
  return trial.run(recorder);
}

Statistics statistics(std::vector<double> values) {
  Statistics s;
  s.count = values.size();
  if (values.empty()) return s;
  double sum = 0.0;
  for (const double v : values)
    sum += v;
  const double n = static_cast<double>(values.size());
  s.mean = sum / n;
  if (values.size() > 1) {
    double squares = 0.0;
    for (const double v : values)
      squares += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(squares / (n - 1.0));
  }
  std::sort(values.begin(), values.end());
  const std::size_t mid = values.size() / 2;
  s.median = values.size() % 2 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
  s.min = values.front();
  s.max = values.back();
  return s;
}

CampaignSummary summarize(const CampaignInfo& info, std::vector<TrialRow> rows) {
  std::sort(rows.begin(), rows.end(),
            [](const auto& a, const auto& b) { return a.index < b.index; });
  CampaignSummary s;
  s.info = info;
  s.trials = rows.size();
  std::vector<double> handover, max_force, mean_force, approach, near, contact, both, hand;
  std::vector<double> reach, closing, holding, release, give;
  std::set<std::size_t> present;
  for (const TrialRow& r : rows) {
    present.insert(r.index);
    const Region g = region_of(r.offer_position);
    const std::string cell = std::string(g.reach) + "/" + g.height + "/" + g.side;
    RegionSummary* regions[] = {&s.by_region[g.reach], &s.by_region[g.height], &s.by_region[g.side],
                                &s.by_region[cell]};
    for (RegionSummary* region : regions)
      ++region->trials;
    if (r.success) {
      ++s.successes;
      for (RegionSummary* region : regions)
        ++region->successes;
      if (r.handover_time_s) handover.push_back(*r.handover_time_s);
      if (r.reach_time_s) reach.push_back(*r.reach_time_s);
      if (r.closing_time_s) closing.push_back(*r.closing_time_s);
      if (r.holding_time_s) holding.push_back(*r.holding_time_s);
      if (r.release_time_s) release.push_back(*r.release_time_s);
      if (r.give_time_s) give.push_back(*r.give_time_s);
      contact.push_back(r.speed_at_contact_mps);
      if (r.peak_speed_near_hand_mps > kSpeedNearHand) ++s.over_speed_near_hand;
      if (r.speed_at_contact_mps > kSpeedAtContact) ++s.over_speed_at_contact;
      both.push_back(r.both_hold_time_s);
      // Forces and speeds of handovers that happened: a failed trial's zero force (never
      // touched) or cut-short motion would bias them.
      max_force.push_back(r.max_contact_force_n);
      mean_force.push_back(r.mean_contact_force_n);
      approach.push_back(r.peak_approach_speed_mps);
      near.push_back(r.peak_speed_near_hand_mps);
    } else {
      ++s.failures_by_reason[r.failure_reason.empty() ? "unknown" : r.failure_reason];
      ++s.failures_by_kind[category(r.failure_kind)];
      for (RegionSummary* region : regions) {
        ++region->failures[category(r.failure_kind)];
        if (excluded(r.failure_kind)) ++region->excluded;
      }
      if (excluded(r.failure_kind)) ++s.excluded;
    }
    hand.push_back(static_cast<double>(r.hand_command_changes));
    s.violations.position += r.violations.position;
    s.violations.velocity += r.violations.velocity;
    s.violations.acceleration += r.violations.acceleration;
    s.violations.jerk += r.violations.jerk;
    s.violations.rejected += r.violations.rejected;
    if (r.violations.total() > 0) ++s.trials_with_violations;
    s.collisions += r.collisions;
    if (release_needs_pull(r.variation)) {
      ++s.release_needs_pull;
      if (!r.success) ++s.release_needs_pull_failed;
    }
  }
  s.success_rate = s.trials > s.excluded ? static_cast<double>(s.successes) /
                                               static_cast<double>(s.trials - s.excluded)
                                         : 0.0;
  s.success_rate_all =
      s.trials ? static_cast<double>(s.successes) / static_cast<double>(s.trials) : 0.0;
  s.handover_time_s = statistics(std::move(handover));
  s.max_contact_force_n = statistics(std::move(max_force));
  s.mean_contact_force_n = statistics(std::move(mean_force));
  s.peak_approach_speed_mps = statistics(std::move(approach));
  s.peak_speed_near_hand_mps = statistics(std::move(near));
  s.speed_at_contact_mps = statistics(std::move(contact));
  s.hand_command_changes = statistics(std::move(hand));
  s.reach_time_s = statistics(std::move(reach));
  s.closing_time_s = statistics(std::move(closing));
  s.holding_time_s = statistics(std::move(holding));
  s.release_time_s = statistics(std::move(release));
  s.give_time_s = statistics(std::move(give));
  s.both_hold_time_s = statistics(std::move(both));
  for (std::size_t i = 0; i < info.offers; ++i) {
    if (!present.count(i)) s.missing.push_back(i);
  }
  return s;
}

std::string rows_csv(std::vector<TrialRow> rows) {
  std::sort(rows.begin(), rows.end(),
            [](const auto& a, const auto& b) { return a.index < b.index; });
  std::string out;
  const auto& columns = row_columns();
  for (std::size_t c = 0; c < columns.size(); ++c)
    out += (c ? "," : "") + columns[c];
  out += '\n';
  for (const TrialRow& r : rows) {
    const Violations& v = r.violations;
    const std::vector<std::string> cells = {
        std::to_string(r.index),
        csv_cell(r.label),
        number(r.offer_position.x()),
        number(r.offer_position.y()),
        number(r.offer_position.z()),
        number(r.offer_axis.x()),
        number(r.offer_axis.y()),
        number(r.offer_axis.z()),
        std::to_string(r.seed),
        r.success ? "1" : "0",
        std::string(to_string(r.failure_kind)),
        csv_cell(r.failure_reason),
        csv_cell(r.failure),
        r.failure_time_s ? number(*r.failure_time_s) : std::string(),
        r.grasped ? "1" : "0",
        r.retracted ? "1" : "0",
        r.taken ? "1" : "0",
        r.handover_time_s ? number(*r.handover_time_s) : std::string(),
        r.reach_time_s ? number(*r.reach_time_s) : std::string(),
        r.closing_time_s ? number(*r.closing_time_s) : std::string(),
        r.holding_time_s ? number(*r.holding_time_s) : std::string(),
        r.release_time_s ? number(*r.release_time_s) : std::string(),
        r.give_time_s ? number(*r.give_time_s) : std::string(),
        number(r.duration_s),
        number(r.max_contact_force_n),
        number(r.mean_contact_force_n),
        number(r.peak_approach_speed_mps),
        number(r.peak_speed_near_hand_mps),
        number(r.speed_at_contact_mps),
        number(r.both_hold_time_s),
        std::to_string(v.position),
        std::to_string(v.velocity),
        std::to_string(v.acceleration),
        std::to_string(v.jerk),
        std::to_string(v.rejected),
        std::to_string(r.failed_grasps),
        std::to_string(r.hand_command_changes),
        std::to_string(r.collisions),
        r.variation.left_handed ? "1" : "0",
        r.variation.hold_forever ? "1" : "0"};
    for (std::size_t c = 0; c < cells.size(); ++c)
      out += (c ? "," : "") + cells[c];
    for (const auto& [name, member] : variation_columns()) {
      out += ',';
      out.append(number(r.variation.*member));
    }
    out += '\n';
  }
  return out;
}

std::vector<TrialRow> rows_from_csv(std::string_view csv, std::string_view source) {
  std::vector<TrialRow> rows;
  std::vector<std::string> cells;
  std::size_t start = 0, line_number = 0;
  bool header = true;
  const auto& columns = row_columns();
  while (start < csv.size()) {
    // A record ends at the first line break outside quotes (a quoted cell may hold one).
    std::size_t end = start;
    for (bool quoted = false; end < csv.size() && (quoted || csv[end] != '\n'); ++end) {
      if (csv[end] == '"') quoted = !quoted;
    }
    std::string_view line = csv.substr(start, end - start);
    ++line_number;
    const std::size_t first_line = line_number;
    line_number += static_cast<std::size_t>(std::count(line.begin(), line.end(), '\n'));
    start = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    const std::string where = std::string(source) + ":" + std::to_string(first_line) + ": ";
    if (!split_csv(line, cells)) throw Error(where + "unterminated quote");
    if (header) {
      if (cells != columns) throw Error(where + "not a campaign trials.csv header");
      header = false;
      continue;
    }
    if (cells.size() != columns.size()) {
      throw Error(where + "expected " + std::to_string(columns.size()) + " columns, got " +
                  std::to_string(cells.size()));
    }
    std::size_t c = 0;
    auto fail = [&](const char* what) -> void {
      throw Error(where + "column '" + columns[c] + "': " + what + ", got '" + cells[c] + "'");
    };
    auto real = [&]() {
      double v = 0.0;
      const std::string& s = cells[c];
      const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || ptr != s.data() + s.size()) fail("expected a number");
      ++c;
      return v;
    };
    auto integer = [&]() {
      std::uint64_t v = 0;
      const std::string& s = cells[c];
      const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || ptr != s.data() + s.size()) fail("expected an integer >= 0");
      ++c;
      return v;
    };
    auto flag = [&]() {
      if (cells[c] != "0" && cells[c] != "1") fail("expected 0 or 1");
      return cells[c++] == "1";
    };
    auto text = [&]() { return cells[c++]; };
    TrialRow r;
    r.index = integer();
    r.label = text();
    r.offer_position.x() = real();
    r.offer_position.y() = real();
    r.offer_position.z() = real();
    r.offer_axis.x() = real();
    r.offer_axis.y() = real();
    r.offer_axis.z() = real();
    r.seed = integer();
    r.success = flag();
    const std::optional<FailureKind> kind = failure_kind_from_string(cells[c]);
    if (!kind) fail("expected a failure kind");
    r.failure_kind = *kind;
    ++c;
    r.failure_reason = text();
    r.failure = text();
    if (cells[c].empty()) {
      ++c;
    } else {
      r.failure_time_s = real();
    }
    r.grasped = flag();
    r.retracted = flag();
    r.taken = flag();
    auto optional_real = [&](std::optional<double>& v) {
      if (cells[c].empty()) {
        ++c;
      } else {
        v = real();
      }
    };
    optional_real(r.handover_time_s);
    optional_real(r.reach_time_s);
    optional_real(r.closing_time_s);
    optional_real(r.holding_time_s);
    optional_real(r.release_time_s);
    optional_real(r.give_time_s);
    r.duration_s = real();
    r.max_contact_force_n = real();
    r.mean_contact_force_n = real();
    r.peak_approach_speed_mps = real();
    r.peak_speed_near_hand_mps = real();
    r.speed_at_contact_mps = real();
    r.both_hold_time_s = real();
    r.violations.position = integer();
    r.violations.velocity = integer();
    r.violations.acceleration = integer();
    r.violations.jerk = integer();
    r.violations.rejected = integer();
    r.failed_grasps = integer();
    r.hand_command_changes = integer();
    r.collisions = integer();
    r.variation.left_handed = flag();
    r.variation.hold_forever = flag();
    for (const auto& [name, member] : variation_columns())
      r.variation.*member = real();
    rows.push_back(std::move(r));
  }
  if (header) throw Error(std::string(source) + ": empty (no trials.csv header)");
  return rows;
}

std::string campaign_summary_json(const CampaignSummary& s, const Shard& shard) {
  nlohmann::ordered_json j;
  j["protocol"] = s.info.protocol;
  j["seed"] = s.info.seed;
  j["offers"] = s.info.offers;
  j["reaching"] = s.info.reaching;
  j["bidirectional"] = s.info.bidirectional;
  j["params"] = s.info.params;
  j["replay"] = s.info.replay;
  j["world"] = s.info.world;
  if (!shard.whole()) j["shard"] = std::to_string(shard.index) + "/" + std::to_string(shard.count);
  j["trials"] = s.trials;
  j["successes"] = s.successes;
  j["excluded_dropped_by_person"] = s.excluded;
  j["success_rate"] = s.success_rate;
  j["success_rate_all_trials"] = s.success_rate_all;
  j["release_needs_pull"] = {{"trials", s.release_needs_pull},
                             {"failed", s.release_needs_pull_failed}};
  const auto counts = [](const std::map<std::string, std::size_t>& m) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (const auto& [key, count] : m)
      o[key] = count;
    return o;
  };
  j["failures_by_reason"] = counts(s.failures_by_reason);
  j["failures_by_kind"] = counts(s.failures_by_kind);
  nlohmann::ordered_json regions = nlohmann::ordered_json::object();
  for (const char* name : {"near", "far", "low", "middle", "high", "right", "centre", "left"}) {
    const auto it = s.by_region.find(name);
    const RegionSummary r = it == s.by_region.end() ? RegionSummary{} : it->second;
    const std::size_t counted = r.trials - r.excluded;
    regions[name] = {
        {"trials", r.trials},
        {"successes", r.successes},
        {"excluded_dropped_by_person", r.excluded},
        {"success_rate",
         counted ? static_cast<double>(r.successes) / static_cast<double>(counted) : 0.0},
        {"failures_by_reason", counts(r.failures)}};
  }
  nlohmann::ordered_json cells = nlohmann::ordered_json::object();
  for (const auto& [name, r] : s.by_region) {
    if (name.find('/') == std::string::npos) continue;
    cells[name] = {{"trials", r.trials},
                   {"successes", r.successes},
                   {"excluded_dropped_by_person", r.excluded},
                   {"failures_by_reason", counts(r.failures)}};
  }
  regions["cells"] = cells;
  j["by_region"] = regions;
  j["handover_time_s"] = stats_json(s.handover_time_s);
  j["max_contact_force_n"] = stats_json(s.max_contact_force_n);
  j["mean_contact_force_n"] = stats_json(s.mean_contact_force_n);
  j["peak_approach_speed_mps"] = stats_json(s.peak_approach_speed_mps);
  j["handover_phases_s"] = {{"reach", stats_json(s.reach_time_s)},
                            {"closing", stats_json(s.closing_time_s)},
                            {"holding", stats_json(s.holding_time_s)},
                            {"release", stats_json(s.release_time_s)}};
  j["give_time_s"] = stats_json(s.give_time_s);
  j["peak_speed_near_hand_mps"] = stats_json(s.peak_speed_near_hand_mps);
  j["speed_at_contact_mps"] = stats_json(s.speed_at_contact_mps);
  j["speed_limits"] = {{"near_hand_mps", kSpeedNearHand},
                       {"at_contact_mps", kSpeedAtContact},
                       {"successes_over_near_hand", s.over_speed_near_hand},
                       {"successes_over_at_contact", s.over_speed_at_contact}};
  j["both_hold_time_s"] = stats_json(s.both_hold_time_s);
  j["hand_command_changes"] = stats_json(s.hand_command_changes);
  j["violations"] = {
      {"position", s.violations.position},         {"velocity", s.violations.velocity},
      {"acceleration", s.violations.acceleration}, {"jerk", s.violations.jerk},
      {"rejected", s.violations.rejected},         {"total", s.violations.total()},
      {"trials", s.trials_with_violations}};
  j["collisions"] = s.collisions;
  if (shard.whole()) j["missing_trials"] = s.missing;
  return j.dump(2) + "\n";
}

CampaignSummary write_campaign(const std::filesystem::path& dir, const CampaignInfo& info,
                               const std::vector<TrialRow>& rows, const Shard& shard) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create the output folder '" + dir.string() + "': " + ec.message());
  // A shard lists no missing trials (all the other shards' would be missing): summarised with no
  // offers to look for, its memory does not grow with the campaign's size (--n 10000000 --shard
  // 1/10000000 took 139 MB for the list).
  CampaignInfo counted = info;
  if (!shard.whole()) counted.offers = 0;
  CampaignSummary s = summarize(counted, rows);
  s.info = info;
  // Both or neither: a failure to write one leaves the folder's previous pair as it was.
  write_output_files({{dir / "trials.csv", rows_csv(rows)},
                      {dir / "summary.json", campaign_summary_json(s, shard)}});
  return s;
}

namespace {

// A count or seed of a summary.json: a non-negative integer as JSON writes it, nothing else (a
// float such as 1e300 converted to an integer would be undefined behaviour, a negative one wraps).
std::uint64_t unsigned_key(const nlohmann::json& j, const char* key,
                           const std::filesystem::path& file) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_number_unsigned()) {
    throw Error(file.string() + ": '" + key + "' must be an integer ≥ 0, got " + v.dump());
  }
  return v.get<std::uint64_t>();
}

}  // namespace

std::pair<CampaignInfo, std::vector<TrialRow>> read_campaigns(
    const std::vector<std::filesystem::path>& dirs) {
  if (dirs.empty()) throw Error("merge: no campaign folders given");
  CampaignInfo info;
  std::vector<TrialRow> rows;
  std::set<std::size_t> seen;
  for (std::size_t d = 0; d < dirs.size(); ++d) {
    const std::filesystem::path& dir = dirs[d];
    const auto json_file = dir / "summary.json";
    CampaignInfo here;
    std::size_t trials = 0;
    try {
      const nlohmann::json j = nlohmann::json::parse(read_file(json_file));
      here.protocol = j.at("protocol").get<std::string>();
      here.seed = unsigned_key(j, "seed", json_file);
      here.offers = unsigned_key(j, "offers", json_file);
      here.reaching = j.at("reaching").get<std::string>();
      here.bidirectional = j.at("bidirectional").get<bool>();
      here.params = j.at("params").get<std::string>();
      here.replay = j.at("replay").get<std::string>();
      here.world = j.value("world", std::string("kinematic"));  // older summaries: kinematic
      trials = unsigned_key(j, "trials", json_file);
    } catch (const nlohmann::json::exception& e) {
      throw Error(json_file.string() + ": not a campaign summary: " + e.what());
    }
    // The file's counts are claims: `offers` sizes the list of missing trials, so it is bounded,
    // and `trials` must be the rows trials.csv really has.
    if (here.offers > kMaxMergedOffers) {
      throw Error(json_file.string() + ": 'offers' is " + std::to_string(here.offers) +
                  "; merge accepts campaigns of at most " + std::to_string(kMaxMergedOffers) +
                  " offers");
    }
    if (d == 0) {
      info = here;
    } else if (!(here == info)) {
      throw Error("merge: " + dir.string() + " is from another campaign than " +
                  dirs.front().string() +
                  " (protocol, seed, offers, reaching, params, replay or world)");
    }
    const auto csv_file = dir / "trials.csv";
    std::vector<TrialRow> shard_rows = rows_from_csv(read_file(csv_file), csv_file.string());
    if (shard_rows.size() != trials) {
      throw Error(json_file.string() + ": 'trials' is " + std::to_string(trials) + " but " +
                  csv_file.string() + " has " + std::to_string(shard_rows.size()) +
                  " rows (the pair is not from one run)");
    }
    for (TrialRow& r : shard_rows) {
      if (r.index >= info.offers) {
        throw Error(csv_file.string() + ": trial " + std::to_string(r.index) +
                    " is beyond the campaign's " + std::to_string(info.offers) + " offers");
      }
      if (!seen.insert(r.index).second) {
        throw Error("merge: trial " + std::to_string(r.index) + " appears twice (again in " +
                    csv_file.string() + ")");
      }
      rows.push_back(std::move(r));
    }
  }
  std::sort(rows.begin(), rows.end(),
            [](const auto& a, const auto& b) { return a.index < b.index; });
  return {info, rows};
}

}  // namespace baton::sim
