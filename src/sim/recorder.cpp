#include "baton/sim/recorder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "baton/error.hpp"
#include "baton/sim/output_file.hpp"

namespace baton::sim {

namespace {

constexpr std::size_t kBufferSize = 1 << 20;

std::vector<std::string> make_columns() {
  std::vector<std::string> c = {"t", "state"};
  auto add = [&c](const char* prefix, const char* name) {
    std::string column(prefix);
    column.append(name);
    c.push_back(std::move(column));
  };
  for (const char* n : {"1", "2", "3", "4", "5", "6", "7"})
    add("q", n);
  for (const char* n : {"1", "2", "3", "4", "5", "6", "7"})
    add("qd", n);
  for (const char* p : {"tool_", "obj_", "obj_meas_"}) {
    for (const char* a : {"x", "y", "z", "qw", "qx", "qy", "qz"})
      add(p, a);
  }
  add("obj_valid", "");
  for (const char* a : {"fx", "fy", "fz", "mx", "my", "mz"})
    add("raw_", a);
  for (const char* a : {"fx", "fy", "fz", "mx", "my", "mz"})
    add("contact_", a);
  for (const char* n : {"contact_norm", "true_contact_force", "hand_state", "hand_command",
                        "hand_closure", "holder", "human_phase", "hand_object_distance",
                        "base_object_distance", "human_hand_distance", "human_robot_distance",
                        "expected_mass", "person_force", "person_offset", "event"}) {
    add(n, "");
  }
  return c;
}

const std::vector<std::string> kColumns = make_columns();

// One CSV row assembled in a fixed buffer and handed to the file in pieces when it fills, so a
// row of any length is written whole (no truncation, no allocation). A number takes at most 32
// characters: fixed-point with the column's decimals, scientific beyond 1e12 in magnitude.
class RowWriter {
 public:
  explicit RowWriter(std::FILE* file) : file_(file) {}

  void number(double v, int decimals, bool comma = true) {
    make_room(40);
    if (comma) row_[k_++] = ',';
    const char* format = std::fabs(v) < 1e12 || !std::isfinite(v) ? "%.*f" : "%.*e";
    k_ += static_cast<std::size_t>(
        std::max(0, std::snprintf(row_ + k_, kRoom - k_, format, decimals, v)));
  }
  void integer(int v) {
    make_room(16);
    k_ += static_cast<std::size_t>(std::max(0, std::snprintf(row_ + k_, kRoom - k_, ",%d", v)));
  }
  void text(std::string_view s, bool comma = true) {
    if (comma) text(",", false);
    while (!s.empty()) {
      make_room(1);
      const std::size_t n = std::min(s.size(), kRoom - k_);
      std::memcpy(row_ + k_, s.data(), n);
      k_ += n;
      s.remove_prefix(n);
    }
  }
  void pose(const Frame& f) {
    const Eigen::Quaterniond q(f.R);
    for (const double v : {f.p.x(), f.p.y(), f.p.z(), q.w(), q.x(), q.y(), q.z()})
      number(v, 5);
  }
  void vector(const Vector3& v, int decimals) {
    for (const double x : {v.x(), v.y(), v.z()})
      number(x, decimals);
  }
  /// Writes what is left; the number of bytes of the whole row, 0 on a write error.
  std::size_t finish() {
    flush();
    return error_ ? 0 : written_;
  }

 private:
  static constexpr std::size_t kRoom = 1024;
  void make_room(std::size_t n) {
    if (kRoom - k_ < n) flush();
  }
  void flush() {
    if (std::fwrite(row_, 1, k_, file_) != k_) error_ = true;
    written_ += k_;
    k_ = 0;
  }
  std::FILE* file_;
  char row_[kRoom];
  std::size_t k_ = 0;
  std::size_t written_ = 0;
  bool error_ = false;
};

}  // namespace

const std::vector<std::string>& csv_columns() {
  return kColumns;
}

Recorder::Recorder(const std::filesystem::path& csv_file, std::uint64_t max_bytes)
    : file_(csv_file), max_bytes_(max_bytes) {
  buffer_.resize(kBufferSize);
  std::setvbuf(file_.stream(), buffer_.data(), _IOFBF, buffer_.size());
  for (std::size_t i = 0; i < kColumns.size(); ++i) {
    std::fputs(kColumns[i].c_str(), file_.stream());
    std::fputc(i + 1 < kColumns.size() ? ',' : '\n', file_.stream());
  }
}

Recorder::~Recorder() = default;

void Recorder::record(const Trial& trial, const char* events) noexcept {
  if (!file_.stream() || error_ || full_) return;
  const WorldBackend& w = trial.world();
  const Measurements& m = w.measurements();
  const Truth& tr = w.truth();
  const handover::SkillOutput& out = trial.output();
  RowWriter row(file_.stream());
  row.number(trial.time(), 3, false);
  row.text(handover::to_string(out.state));
  for (Eigen::Index i = 0; i < m.q.size() && i < 7; ++i)
    row.number(m.q[i], 6);
  const Eigen::VectorXd& qd = w.robot().qdot();
  for (Eigen::Index i = 0; i < qd.size() && i < 7; ++i)
    row.number(qd[i], 6);
  row.pose(tr.tool);
  row.pose(tr.object);
  row.pose(m.object.pose);
  row.integer(m.object.valid ? 1 : 0);
  row.vector(m.wrench.force, 4);
  row.vector(m.wrench.moment, 4);
  row.vector(out.contact_force, 4);
  row.vector(out.contact_moment, 4);
  row.number(out.contact_force.norm(), 4);
  row.number(tr.contact_force, 4);
  row.text(to_string(m.hand));
  row.text(to_string(out.hand));
  row.number(m.hand_closure, 4);
  row.text(to_string(tr.holder));
  row.text(to_string(tr.human_phase));
  row.number(tr.hand_object_distance, 5);
  row.number(tr.object.p.norm(), 5);
  row.number((tr.tool.p - tr.human_hand).norm(), 5);
  row.number(tr.human_robot_distance, 5);
  row.number(trial.skill().object_mass(), 4);
  row.number(tr.human_force.norm(), 4);
  row.number(tr.human_offset.norm(), 5);
  row.text(events ? events : "");
  row.text("\n", false);
  const std::size_t bytes = row.finish();
  if (bytes == 0) {
    error_ = true;
    return;
  }
  bytes_ += bytes;
  ++rows_;
  if (bytes_ >= max_bytes_) full_ = true;
}

void Recorder::close() {
  if (!file_.stream()) return;
  if (full_) {
    file_.discard();
    throw Error(file_.path().string() + ": the recording reached its limit of " +
                (max_bytes_ >= (1u << 20) ? std::to_string(max_bytes_ >> 20) + " MiB"
                                          : std::to_string(max_bytes_) + " bytes") +
                " per trial after " + std::to_string(rows_) +
                " rows; not written (shorten the scenario's duration, or run without recording)");
  }
  if (error_) {
    file_.discard();
    throw Error(file_.path().string() + ": write error");
  }
  file_.commit();
}

namespace {

// Times and quantities rounded to 1e-6 (no 17.339000000000002 in the file).
double round6(double v) {
  return std::round(v * 1e6) / 1e6;
}

nlohmann::ordered_json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(round6(*v)) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::string summary_json(const TrialSummary& s) {
  nlohmann::ordered_json j;
  j["scenario"] = s.scenario;
  j["seed"] = s.seed;
  j["success"] = s.success;
  j["failure"] = s.failure ? nlohmann::ordered_json(*s.failure) : nlohmann::ordered_json(nullptr);
  j["bidirectional"] = s.bidirectional;
  j["grasped"] = s.grasped;
  j["retracted"] = s.retracted;
  j["taken"] = s.taken;
  j["handover_time_s"] = optional_number(s.handover_time_s);
  if (s.handover_phases) {
    const HandoverPhases& h = *s.handover_phases;
    j["handover_phases_s"] = {{"reach", round6(h.reach_s)},
                              {"closing", round6(h.closing_s)},
                              {"holding", round6(h.holding_s)},
                              {"release", round6(h.release_s)}};
  } else {
    j["handover_phases_s"] = nullptr;
  }
  j["give_time_s"] = optional_number(s.give_time_s);
  j["duration_s"] = round6(s.duration_s);
  j["cycles"] = s.cycles;
  nlohmann::ordered_json transitions = nlohmann::ordered_json::array();
  for (const TransitionRecord& tr : s.transitions) {
    nlohmann::ordered_json t;
    t["t"] = round6(tr.t);
    t["from"] = std::string(handover::to_string(tr.from));
    t["to"] = std::string(handover::to_string(tr.to));
    t["reason"] = std::string(handover::to_string(tr.reason));
    transitions.push_back(t);
  }
  j["transitions"] = transitions;
  j["dropped_transitions"] = s.dropped_transitions;
  j["max_contact_force_n"] = round6(s.max_contact_force_n);
  j["mean_contact_force_n"] = round6(s.mean_contact_force_n);
  j["violations"] = {{"position", s.violations.position},
                     {"velocity", s.violations.velocity},
                     {"acceleration", s.violations.acceleration},
                     {"jerk", s.violations.jerk},
                     {"rejected", s.violations.rejected}};
  nlohmann::ordered_json collisions = nlohmann::ordered_json::array();
  for (const CollisionRecord& c : s.collisions) {
    collisions.push_back(
        {{"t", round6(c.t)}, {"kind", c.kind}, {"link", c.link}, {"depth_m", c.depth}});
  }
  j["collisions"] = collisions;
  j["peak_approach_speed_mps"] = round6(s.peak_approach_speed_mps);
  j["peak_speed_near_hand_mps"] = round6(s.peak_speed_near_hand_mps);
  j["speed_at_contact_mps"] = round6(s.speed_at_contact_mps);
  j["both_hold_time_s"] = round6(s.both_hold_time_s);
  j["failed_grasps"] = s.failed_grasps;
  j["hand_command_changes"] = s.hand_command_changes;
  return j.dump(2);
}

void write_summary(const TrialSummary& summary, const std::filesystem::path& file) {
  write_output_file(file, summary_json(summary) + '\n');
}

}  // namespace baton::sim
