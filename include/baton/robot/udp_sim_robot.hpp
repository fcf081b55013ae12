#pragma once
// The reference robot side of the UDP bridge (docs/realtime.md): the simulated kinematic world
// (one scenario: the person as a giver) played as a robot at 1 kHz by a clock, sending state
// datagrams to baton, the tracked object as its own stream, and applying the commands it
// receives. What a libfranka program or a ROS 2 node does on a real robot, in ~200 lines; the
// program `baton_udp_robot` (apps/baton_udp_robot) and the loopback tests run it.
//
// Like a Panda: each cycle applies the command for that cycle (the one answering its state,
// CommandMessage::state_sequence; commands for later cycles wait in a buffer, for earlier ones
// are late and dropped); a cycle without one counts as missed and carries the motion on at
// constant acceleration (what a Panda's FCI assumes for a lost command); `max_missed` missed in a
// row stop the robot with an error (communication_constraints_violation). Each state reports the
// velocity and acceleration the robot commanded itself in the cycle before (dq_c, ddq_c).
// Faults for the tests: dropped and reordered state datagrams, a silent robot, a silent tracker,
// NaN in the state, the robot's error flag.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "baton/model/robot_model.hpp"
#include "baton/robot/clock.hpp"
#include "baton/robot/udp_driver.hpp"
#include "baton/sim/scenario.hpp"
#include "baton/sim/world.hpp"

namespace baton::robot {

/// The reference robot's addresses, limits and faults.
struct UdpSimRobotOptions {
  UdpEndpoint baton{"127.0.0.1", 30200};    ///< where state datagrams go
  UdpEndpoint tracker{"127.0.0.1", 30202};  ///< where object datagrams go
  std::uint16_t command_port = 30201;       ///< where commands arrive (0: any free port)
  double duration = 60.0;                   ///< robot time limit [s]
  int max_missed = 20;                      ///< missed commands in a row ⇒ stop with an error
  double first_command_timeout = 5.0;       ///< [s] to wait for baton's first command
  bool realtime = true;  ///< run() asks for SCHED_FIFO (as a robot's controller has)
  int priority = 80;     ///< its priority
  // Faults.
  std::uint64_t seed = 1;              ///< the faults' random stream
  double drop = 0.0;                   ///< probability a state datagram is not sent
  double reorder = 0.0;                ///< probability a state datagram is sent after the next
  double silent_after = -1.0;          ///< [s] no more state datagrams (< 0: never)
  double tracker_silent_after = -1.0;  ///< [s] no more object datagrams
  double nan_after = -1.0;             ///< [s] q4 is sent as NaN
  double error_after = -1.0;           ///< [s] the error flag is set
  /// Cycles to record (records(); 0: none). The records are kept in memory, allocated at setup.
  std::size_t record_cycles = 0;
};

/// One cycle of the reference robot as recorded (UdpSimRobotOptions::record_cycles): what the
/// robot applied and the world's ground truth after the step.
struct UdpSimRobotRecord {
  double time = 0.0;             ///< robot time after the step [s]
  double wall = 0.0;             ///< run(): the clock at the cycle's start [s] (0 in lockstep)
  std::uint32_t state = 0;       ///< the state sequence number of the cycle
  bool fresh = false;            ///< this cycle's command came in time (else: missed)
  std::array<double, 7> qdot{};  ///< the joint velocity applied [rad/s]
  handover::HandCommand hand = handover::HandCommand::open;    ///< the hand command applied
  handover::HandState hand_state = handover::HandState::open;  ///< the hand after the step
  sim::RodHolder holder = sim::RodHolder::human;               ///< who holds the rod
  sim::HumanPhase human_phase = sim::HumanPhase::waiting;      ///< what the person does
  double human_load = 0.0;        ///< the vertical force the person carries [N]
  double contact_force = 0.0;     ///< the force exchanged through the rod [N] (sim::Truth)
  double human_grip = 0.0;        ///< the person's grip (1 … 0)
  std::array<double, 3> tool{};   ///< the true {tf} origin in {w} [m]
  std::array<double, 3> force{};  ///< the measured wrist force sent (in {w}) [N]
};

/// records() as CSV (a header, one row per record). Setup: allocates, throws baton::Error naming
/// the file if it cannot be written.
void write_records(std::span<const UdpSimRobotRecord> records, const std::string& file);

/// What the reference robot saw.
struct UdpSimRobotReport {
  std::uint64_t cycles = 0;               ///< robot cycles
  std::uint64_t commands = 0;             ///< cycles with a new command
  std::uint64_t missed = 0;               ///< cycles without one (after the first)
  std::uint64_t late_commands = 0;        ///< commands that came after their cycle (dropped)
  std::uint64_t max_missed_in_a_row = 0;  ///< the longest run of missed cycles
  std::uint64_t states_sent = 0;          ///< state datagrams
  std::uint64_t objects_sent = 0;         ///< object datagrams
  UdpCounters command_stream;             ///< the commands received (lost, stale, rejected)
  bool communication_error = false;       ///< max_missed reached: the robot stopped
  bool final_command = false;             ///< baton's final command arrived
  bool realtime = false;                  ///< SCHED_FIFO was granted
  /// run(): cycles that began more than a cycle late (the thread was not run: a machine stall);
  /// the robot resumes from where it was, without catching up.
  std::uint64_t stalls = 0;
  double max_stall = 0.0;   ///< [s] the longest time between two cycles' starts
  double time = 0.0;        ///< robot time at the end [s]
  std::string_view end;     ///< why it ended (a static string)
  sim::WorldStatus status;  ///< the world's: limit violations, grasps, collisions
};

/// The simulated robot behind the UDP bridge.
class UdpSimRobot {
 public:
  /// Setup: the world and the sockets. Without a q0 the robot starts at the skill's default rest
  /// configuration, as in the simulator's trials. Throws baton::Error.
  UdpSimRobot(const model::RobotModel& model, sim::Scenario scenario, UdpSimRobotOptions options);
  ~UdpSimRobot();  ///< closes the sockets
  /// The bound command port.
  std::uint16_t command_port() const noexcept { return socket_.port(); }
  /// Plays the robot until baton's final command, the duration, a communication error or
  /// request_stop(), paced by `clock` (1 kHz): send_cycle(), the command awaited until the
  /// cycle's deadline, apply_cycle().
  const UdpSimRobotReport& run(Clock& clock);

  /// One cycle in the caller's hands (a lockstep test): the state and object datagrams of the
  /// world's present time, with the faults applied (noexcept, allocation-free).
  void send_cycle() noexcept;
  /// Waits up to `timeout` [s, the wall clock] for the command of this cycle (the one answering
  /// the state send_cycle() sent); true if it is there (it may have come before).
  bool wait_command(double timeout) noexcept;
  /// Ends the cycle: this cycle's command if `fresh` (it came in time), else a missed cycle (the
  /// motion carried on at constant acceleration), and one world step. False: the robot has ended
  /// (report().end says why).
  bool apply_cycle(bool fresh) noexcept;
  /// Ends run() at its next cycle (any thread).
  void request_stop() noexcept { stop_ = true; }
  /// The simulated world.
  const sim::World& world() const noexcept { return *world_; }
  /// What run() saw.
  const UdpSimRobotReport& report() const noexcept { return report_; }
  /// The recorded cycles (UdpSimRobotOptions::record_cycles; the first ones, if there were more).
  std::span<const UdpSimRobotRecord> records() const noexcept {
    return {records_.data(), record_count_};
  }

 private:
  void send_state(double t) noexcept;
  void send_object(double t) noexcept;
  void receive_commands() noexcept;
  bool answered() const noexcept;      // this cycle's command is in the buffer
  bool end(const char* why) noexcept;  // false

  std::unique_ptr<sim::World> world_;
  UdpSimRobotOptions options_;
  UdpSocket socket_;
  UdpSocket tracker_socket_;
  udp::CommandMessage command_;  // the newest command received (its sequence: stale detection)
  bool have_command_ = false;    // a command was received
  bool applied_any_ = false;     // a command was applied
  // Commands by the cycle they are for (state_sequence modulo the size).
  std::vector<udp::CommandMessage> buffer_;
  std::vector<bool> buffered_;
  bool have_final_ = false;
  std::uint32_t final_at_ = 0;  // the cycle of baton's final command
  std::uint32_t state_sequence_ = 0, object_sequence_ = 0;
  std::uint64_t last_tracker_sequence_ = 0;
  std::uint64_t rng_;
  bool holding_back_ = false;
  std::array<std::byte, udp::kStateSize> held_{};
  std::atomic<bool> stop_{false};
  std::uint64_t in_a_row_ = 0;  // missed commands in a row
  double first_wait_ = 0.0;     // [s] robot time waited for baton's first command
  handover::HandCommand hand_ = handover::HandCommand::open;
  UdpSimRobotReport report_;
  Eigen::VectorXd qdot_, qddot_;  // the commanded velocity and its backward difference
  std::vector<UdpSimRobotRecord> records_;
  std::size_t record_count_ = 0;
  double cycle_wall_ = 0.0;  // run(): the clock at this cycle's start
};

}  // namespace baton::robot
