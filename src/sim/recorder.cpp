#include "baton/sim/recorder.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "baton/error.hpp"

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
  for (const char* n :
       {"contact_norm", "true_contact_force", "hand_state", "hand_command", "hand_closure",
        "holder", "human_phase", "hand_object_distance", "base_object_distance",
        "human_hand_distance", "human_robot_distance", "event"}) {
    add(n, "");
  }
  return c;
}

const std::vector<std::string> kColumns = make_columns();

int put_pose(char* out, std::size_t n, const Frame& f) {
  const Eigen::Quaterniond q(f.R);
  return std::snprintf(out, n, ",%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f", f.p.x(), f.p.y(), f.p.z(),
                       q.w(), q.x(), q.y(), q.z());
}

int put3(char* out, std::size_t n, const Vector3& v, const char* format) {
  return std::snprintf(out, n, format, v.x(), v.y(), v.z());
}

}  // namespace

const std::vector<std::string>& csv_columns() {
  return kColumns;
}

Recorder::Recorder(const std::filesystem::path& csv_file) : path_(csv_file) {
  file_ = std::fopen(csv_file.c_str(), "w");
  if (!file_) {
    throw Error(csv_file.string() + ": cannot write the recording: " + std::strerror(errno));
  }
  buffer_.resize(kBufferSize);
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
  for (std::size_t i = 0; i < kColumns.size(); ++i) {
    std::fputs(kColumns[i].c_str(), file_);
    std::fputc(i + 1 < kColumns.size() ? ',' : '\n', file_);
  }
}

Recorder::~Recorder() {
  if (file_) std::fclose(file_);
}

void Recorder::record(const Trial& trial, const char* events) noexcept {
  if (!file_) return;
  const World& w = trial.world();
  const Measurements& m = w.measurements();
  const Truth& tr = w.truth();
  const handover::SkillOutput& out = trial.output();
  char row[2048];
  std::size_t k = 0;
  auto room = [&] { return sizeof row - k; };
  auto advance = [&](int written) {
    if (written > 0) k = std::min(k + static_cast<std::size_t>(written), sizeof row - 1);
  };
  advance(std::snprintf(row + k, room(), "%.3f,%s", trial.time(),
                        std::string_view(handover::to_string(out.state)).data()));
  for (Eigen::Index i = 0; i < m.q.size() && i < 7; ++i) {
    advance(std::snprintf(row + k, room(), ",%.6f", m.q[i]));
  }
  const Eigen::VectorXd& qd = w.robot().qdot();
  for (Eigen::Index i = 0; i < qd.size() && i < 7; ++i) {
    advance(std::snprintf(row + k, room(), ",%.6f", qd[i]));
  }
  advance(put_pose(row + k, room(), tr.tool));
  advance(put_pose(row + k, room(), tr.object));
  advance(put_pose(row + k, room(), m.object.pose));
  advance(std::snprintf(row + k, room(), ",%d", m.object.valid ? 1 : 0));
  advance(put3(row + k, room(), m.wrench.force, ",%.4f,%.4f,%.4f"));
  advance(put3(row + k, room(), m.wrench.moment, ",%.4f,%.4f,%.4f"));
  advance(put3(row + k, room(), out.contact_force, ",%.4f,%.4f,%.4f"));
  advance(put3(row + k, room(), out.contact_moment, ",%.4f,%.4f,%.4f"));
  advance(std::snprintf(row + k, room(), ",%.4f,%.4f,%s,%s,%.4f,%s,%s,%.5f,%.5f,%.5f,%.5f,%s\n",
                        out.contact_force.norm(), tr.contact_force, to_string(m.hand),
                        out.hand == handover::HandCommand::close ? "close" : "open", m.hand_closure,
                        to_string(tr.holder), to_string(tr.human_phase), tr.hand_object_distance,
                        tr.object.p.norm(), (tr.tool.p - tr.human_hand).norm(),
                        tr.human_robot_distance, events ? events : ""));
  if (std::fwrite(row, 1, k, file_) != k) error_ = true;
  ++rows_;
}

void Recorder::close() {
  if (!file_) return;
  const bool bad = std::fclose(file_) != 0 || error_;
  file_ = nullptr;
  if (bad) throw Error(path_.string() + ": write error");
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
  j["both_hold_time_s"] = round6(s.both_hold_time_s);
  j["failed_grasps"] = s.failed_grasps;
  return j.dump(2);
}

void write_summary(const TrialSummary& summary, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!(out << summary_json(summary) << '\n')) {
    throw Error(file.string() + ": cannot write the summary");
  }
}

}  // namespace baton::sim
