#include "baton/robot/udp_sim_robot.hpp"

#include <pthread.h>
#include <sched.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "baton/error.hpp"
#include "baton/handover/hand.hpp"
#include "baton/handover/parameters.hpp"

namespace baton::robot {

namespace {

// splitmix64: the faults' random stream (seeded, allocation-free).
// Commands kept for later cycles (a robot stalled while baton ran on: 4 s at 1 kHz).
constexpr std::size_t kCommandBuffer = 4096;

double uniform(std::uint64_t& s) noexcept {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

bool after(double t, double limit) noexcept {
  return limit >= 0.0 && t >= limit;
}

std::uint8_t hand_code(handover::HandState h) noexcept {
  return static_cast<std::uint8_t>(h);
}

}  // namespace

namespace {

sim::Scenario at_rest(sim::Scenario s) {
  if (s.q0.size() == 0) s.q0 = handover::Parameters{}.rest_configuration;
  return s;
}

}  // namespace

UdpSimRobot::UdpSimRobot(const model::RobotModel& model, sim::Scenario scenario,
                         UdpSimRobotOptions options)
    : world_(std::make_unique<sim::World>(model, at_rest(std::move(scenario)))),
      options_(std::move(options)),
      socket_(options_.command_port),
      tracker_socket_(0),
      rng_(options_.seed) {
  socket_.set_peer(options_.baton);
  tracker_socket_.set_peer(options_.tracker);
  qdot_ = Eigen::VectorXd::Zero(model.num_joints());
  qddot_ = qdot_;
  buffer_.resize(kCommandBuffer);
  buffered_.assign(kCommandBuffer, false);
  records_.resize(options_.record_cycles);
}

UdpSimRobot::~UdpSimRobot() = default;

void UdpSimRobot::send_state(double t) noexcept {
  const sim::Measurements& m = world_->measurements();
  udp::StateMessage s;
  s.sequence = ++state_sequence_;
  s.time = m.time;
  for (std::size_t i = 0; i < 7; ++i) {
    s.q[i] = m.q[static_cast<Eigen::Index>(i)];
    s.dq[i] = m.qdot[static_cast<Eigen::Index>(i)];
  }
  for (std::size_t i = 0; i < 3; ++i) {
    s.wrench[i] = m.wrench.force[static_cast<Eigen::Index>(i)];
    s.wrench[i + 3] = m.wrench.moment[static_cast<Eigen::Index>(i)];
  }
  s.hand = hand_code(m.hand);
  s.hand_closure = m.hand_closure;
  for (std::size_t i = 0; i < 7; ++i) {
    s.dq_c[i] = qdot_[static_cast<Eigen::Index>(i)];
    s.ddq_c[i] = qddot_[static_cast<Eigen::Index>(i)];
  }
  if (after(t, options_.nan_after)) s.q[3] = std::numeric_limits<double>::quiet_NaN();
  if (after(t, options_.error_after)) s.flags |= udp::kRobotError;
  if (after(t, options_.silent_after)) return;
  if (options_.drop > 0.0 && uniform(rng_) < options_.drop) return;
  std::array<std::byte, udp::kStateSize> buffer;
  udp::encode(s, buffer);
  if (!holding_back_ && options_.reorder > 0.0 && uniform(rng_) < options_.reorder) {
    held_ = buffer;  // sent after the next one
    holding_back_ = true;
    return;
  }
  if (socket_.send(buffer)) ++report_.states_sent;
  if (holding_back_) {
    if (socket_.send(held_)) ++report_.states_sent;
    holding_back_ = false;
  }
}

void UdpSimRobot::send_object(double t) noexcept {
  const sim::TrackedPose& o = world_->measurements().object;
  // Every new sample, and every 10 cycles while the object is not seen (the stream's heartbeat).
  const bool fresh = o.sequence != last_tracker_sequence_;
  if (!fresh && !(report_.cycles % 10 == 0 && !o.valid)) return;
  last_tracker_sequence_ = o.sequence;
  if (after(t, options_.tracker_silent_after)) return;
  udp::ObjectMessage m;
  m.sequence = ++object_sequence_;
  m.stamp = o.stamp;
  m.valid = o.valid ? 1 : 0;
  m.p = {o.pose.p.x(), o.pose.p.y(), o.pose.p.z()};
  const Eigen::Quaterniond q(o.pose.R);
  m.rotation = {q.w(), q.x(), q.y(), q.z()};
  std::array<std::byte, udp::kObjectSize> buffer;
  udp::encode(m, buffer);
  if (tracker_socket_.send(buffer)) ++report_.objects_sent;
}

void UdpSimRobot::receive_commands() noexcept {
  std::array<std::byte, udp::kMaxDatagram> buffer;
  udp::CommandMessage m;
  for (int i = 0; i < 256; ++i) {
    const long n = socket_.receive(buffer);
    if (n <= 0) break;
    UdpCounters& c = report_.command_stream;
    if (udp::decode(std::span<const std::byte>(buffer.data(), static_cast<std::size_t>(n)), m) !=
        udp::Decode::ok) {
      ++c.rejected;
      continue;
    }
    if (have_command_ && !udp::newer(m.sequence, command_.sequence)) {
      ++c.stale;
      continue;
    }
    if (have_command_) c.lost += m.sequence - command_.sequence - 1;
    ++c.received;
    command_ = m;
    have_command_ = true;
    if (m.flags & udp::kFinal) {
      have_final_ = true;
      final_at_ = m.state_sequence;
    } else if (udp::newer(state_sequence_, m.state_sequence)) {
      ++report_.late_commands;  // its cycle has passed
    } else {
      const std::size_t slot = m.state_sequence % kCommandBuffer;
      buffer_[slot] = m;
      buffered_[slot] = true;
    }
  }
}

bool UdpSimRobot::answered() const noexcept {
  if (have_final_ && !udp::newer(final_at_, state_sequence_)) return true;
  const std::size_t slot = state_sequence_ % kCommandBuffer;
  return buffered_[slot] && buffer_[slot].state_sequence == state_sequence_;
}

void UdpSimRobot::send_cycle() noexcept {
  const double t = world_->time();
  send_state(t);
  send_object(t);
}

bool UdpSimRobot::wait_command(double timeout) noexcept {
  SteadyClock clock;
  const double until = clock.now() + timeout;
  receive_commands();
  for (double now = clock.now(); !answered() && now < until; now = clock.now()) {
    if (socket_.wait(until - now)) receive_commands();
  }
  return answered();
}

bool UdpSimRobot::apply_cycle(bool fresh) noexcept {
  const double dt = world_->dt();
  ++report_.cycles;
  if (have_final_ && !udp::newer(final_at_, state_sequence_)) {
    if (fresh) ++report_.commands;
    report_.final_command = true;
    return end("baton's final command");
  }
  const std::size_t slot = state_sequence_ % kCommandBuffer;
  const bool answered_now = answered();
  if (fresh && answered_now) {
    const udp::CommandMessage& m = buffer_[slot];
    buffered_[slot] = false;
    ++report_.commands;
    in_a_row_ = 0;
    applied_any_ = true;
    for (std::size_t i = 0; i < 7; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      qddot_[k] = (m.qdot[i] - qdot_[k]) / dt;
      qdot_[k] = m.qdot[i];
    }
    if (m.hand <= static_cast<std::uint8_t>(handover::HandCommand::hold)) {
      hand_ = static_cast<handover::HandCommand>(m.hand);
    }
  } else if (applied_any_) {
    // A missed cycle: the motion goes on at constant acceleration (a Panda's FCI on a lost
    // command), the hand command is held.
    ++report_.missed;
    ++in_a_row_;
    report_.max_missed_in_a_row = std::max(report_.max_missed_in_a_row, in_a_row_);
    if (in_a_row_ >= static_cast<std::uint64_t>(options_.max_missed)) {
      report_.communication_error = true;
      return end("too many missed commands in a row (communication_constraints_violation)");
    }
    qdot_ += dt * qddot_;
  } else {
    // Waiting for baton to start: the robot holds still (qdot_ is zero), time goes on.
    first_wait_ += dt;
    if (first_wait_ > options_.first_command_timeout) return end("no command from baton");
  }
  const std::uint32_t cycle_state = state_sequence_;
  world_->step(qdot_, hand_);
  if (record_count_ < records_.size()) {
    UdpSimRobotRecord& r = records_[record_count_++];
    const sim::Truth& truth = world_->truth();
    r.time = world_->time();
    r.wall = cycle_wall_;
    r.state = cycle_state;
    r.fresh = fresh && answered_now;
    for (std::size_t i = 0; i < 7; ++i)
      r.qdot[i] = qdot_[static_cast<Eigen::Index>(i)];
    r.hand = hand_;
    r.hand_state = world_->measurements().hand;
    r.holder = truth.holder;
    r.human_phase = truth.human_phase;
    r.human_load = truth.human_load;
    r.contact_force = truth.contact_force;
    r.human_grip = truth.human_grip;
    for (int i = 0; i < 3; ++i) {
      r.tool[static_cast<std::size_t>(i)] = truth.tool.p[i];
      r.force[static_cast<std::size_t>(i)] = world_->measurements().wrench.force[i];
    }
  }
  if (world_->time() >= options_.duration - 1e-9) return end("duration");
  if (stop_) return end("stop requested");
  return true;
}

bool UdpSimRobot::end(const char* why) noexcept {
  report_.end = why;
  report_.time = world_->time();
  report_.status = world_->status();
  return false;
}

const UdpSimRobotReport& UdpSimRobot::run(Clock& clock) {
  if (options_.realtime) {
    sched_param param{};
    param.sched_priority = options_.priority;
    report_.realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  }
  const double dt = world_->dt();
  double deadline = clock.now();
  for (;;) {
    cycle_wall_ = clock.now();
    send_cycle();
    deadline += dt;
    // A stall of this thread (the machine did not run it for more than a cycle) pauses the
    // simulated robot: the cycles are not caught up in a burst, which would send states
    // without waiting for their commands and count baton as silent.
    const double late = clock.now() - deadline;
    if (late > 0.0) {
      ++report_.stalls;
      report_.max_stall = std::max(report_.max_stall, late + dt);
      deadline = clock.now() + dt;
    }
    // The command for this cycle: wait for it until the cycle's end (it may have come before);
    // what has come by then counts.
    wait_command(std::max(0.0, deadline - clock.now()));
    clock.sleep_until(deadline);
    receive_commands();
    if (!apply_cycle(answered())) break;
  }
  return report_;
}

void write_records(std::span<const UdpSimRobotRecord> records, const std::string& file) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw Error("cannot write the robot's record '" + file + "'");
  std::fprintf(f,
               "t,wall_t,state_sequence,fresh,qd1,qd2,qd3,qd4,qd5,qd6,qd7,hand_command,hand_state,"
               "holder,human_phase,human_load,contact_force,human_grip,tool_x,tool_y,tool_z,fx,fy,"
               "fz\n");
  for (const UdpSimRobotRecord& r : records) {
    std::fprintf(f, "%.3f,%.6f,%u,%d", r.time, r.wall, r.state, r.fresh ? 1 : 0);
    for (double v : r.qdot)
      std::fprintf(f, ",%.9g", v);
    std::fprintf(f, ",%s,%s,%s,%s,%.6g,%.6g,%.4g", std::string(handover::to_string(r.hand)).c_str(),
                 std::string(handover::to_string(r.hand_state)).c_str(),
                 std::string(sim::to_string(r.holder)).c_str(),
                 std::string(sim::to_string(r.human_phase)).c_str(), r.human_load, r.contact_force,
                 r.human_grip);
    for (double v : r.tool)
      std::fprintf(f, ",%.7g", v);
    for (double v : r.force)
      std::fprintf(f, ",%.6g", v);
    std::fprintf(f, "\n");
  }
  if (std::fclose(f) != 0) throw Error("cannot write the robot's record '" + file + "'");
}

}  // namespace baton::robot
