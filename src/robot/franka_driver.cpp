// The libfranka shell (built only with libfranka; see franka_driver.hpp).
#include "baton/robot/franka_driver.hpp"

#include <franka/exception.h>
#include <franka/gripper.h>
#include <franka/robot.h>

#include <array>
#include <atomic>
#include <chrono>
#include <thread>

#include "baton/error.hpp"
#include "baton/robot/franka_conversion.hpp"
#include "baton/robot/ring_buffer.hpp"

namespace baton::robot {

namespace {
constexpr double kDt = 1e-3;  // libfranka's control period [s]
}  // namespace

class FrankaDriver::Impl {
 public:
  explicit Impl(const std::string& ip)
      : robot(ip), gripper(ip), states(8), commands(8), stream(kDt) {}

  ::franka::Robot robot;
  ::franka::Gripper gripper;
  SpscRing<franka::StateFields> states;     // callback → read()
  SpscRing<franka::CycleCommand> commands;  // write() → callback
  // The callback's.
  franka::CommandStream stream;
  std::uint64_t cycle = 0;
  double time = 0.0;
  // read()'s and write()'s.
  franka::StateFields latest;
  std::uint64_t answer = 0;  // the callback cycle the next command is for
  std::atomic<std::uint64_t> published{0};
  std::uint64_t consumed = 0;
  std::atomic<bool> failed{false}, running{false};
  // The skill's hand command (write()), the one the hand thread runs or ran (running), and the
  // gripper's state it read after it.
  std::atomic<handover::HandCommand> hand_command{handover::HandCommand::open},
      hand_running{handover::HandCommand::open};
  std::atomic<bool> hand_busy{false}, hand_grasped{false};
  std::atomic<std::uint64_t> hand_action{0};   // +1 per move or grasp started
  std::atomic<std::uint64_t> hand_stopped{0};  // the last one hand_stop stopped
  std::atomic<double> hand_width{0.0}, hand_max_width{0.08};
  std::atomic<const char*> error{""};
  // hand runs the gripper's blocking moves and grasps; hand_stop stops a running one when the
  // command changed under it (a hold: the pre-shape stops where it is; or the reverse).
  std::thread control, hand, hand_stop;
};

FrankaDriver::FrankaDriver(const std::string& robot_ip) {
  try {
    impl_ = std::make_unique<Impl>(robot_ip);
  } catch (const ::franka::Exception& e) {
    throw Error("baton run --driver franka: cannot connect to " + robot_ip + ": " + e.what());
  }
}

FrankaDriver::~FrankaDriver() {
  stop();
}

void FrankaDriver::start(RobotState& state) {
  Impl& m = *impl_;
  m.running = true;
  m.control = std::thread([&m] {
    try {
      m.robot.control(
          [&m](const ::franka::RobotState& s,
               ::franka::Duration period) -> ::franka::JointVelocities {
            m.time += period.toSec();
            ++m.cycle;
            franka::CycleCommand c;
            while (m.commands.pop(c))
              m.stream.offer(c);
            const ::franka::JointVelocities v(m.stream.next(m.cycle));
            franka::StateFields f;
            f.cycle = m.cycle;
            f.time = m.time;
            f.q = s.q;
            f.dq = s.dq;
            f.O_F_ext_hat_K = s.O_F_ext_hat_K;
            f.dq_c = m.stream.velocity();
            f.ddq_c = m.stream.acceleration();
            m.states.push(f);
            m.published.fetch_add(1, std::memory_order_release);
            return m.stream.finished() ? ::franka::MotionFinished(v) : v;
          },
          ::franka::ControllerMode::kJointImpedance, /*limit_rate=*/false);
    } catch (const ::franka::Exception&) {
      m.error = "libfranka stopped the control loop (a franka::Exception)";
      m.failed = true;
    }
    m.running = false;
  });
  m.hand = std::thread([&m] {
    using handover::HandCommand;
    HandCommand done = HandCommand::open;
    while (m.running) {
      const HandCommand want = m.hand_command.load();
      if (want != done) {
        m.hand_running = want;
        std::uint64_t action = 0;
        if (want != HandCommand::hold) {
          action = m.hand_action.fetch_add(1) + 1;
          m.hand_busy = true;
          try {
            // Each returns when it finishes, or early when hand_stop stops it.
            if (want == HandCommand::close) {
              m.gripper.grasp(0.0, 0.1, 20.0, 0.08, 0.08);
            } else {
              m.gripper.move(m.hand_max_width.load(), 0.1);
            }
          } catch (const ::franka::Exception&) {
            // The grasp found nothing within epsilon (closed on nothing), or it was stopped.
          }
        }
        try {
          const ::franka::GripperState g = m.gripper.readOnce();
          m.hand_width = g.width;
          m.hand_max_width = g.max_width;
          m.hand_grasped = g.is_grasped;
        } catch (const ::franka::Exception&) {
          // The last state read stays.
        }
        // A stopped move or grasp left the fingers where they stopped: held, so that a command
        // that came back to it meanwhile (close, hold, close) runs again.
        done = action != 0 && m.hand_stopped.load() == action ? HandCommand::hold : want;
        m.hand_running = done;
        m.hand_busy = false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  m.hand_stop = std::thread([&m] {
    while (m.running) {
      const std::uint64_t action = m.hand_action.load();
      if (m.hand_busy.load() && action != m.hand_stopped.load() &&
          m.hand_command.load() != m.hand_running.load()) {
        m.hand_stopped = action;
        try {
          m.gripper.stop();
        } catch (const ::franka::Exception&) {
          // Nothing was running any more.
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  state.q = Eigen::VectorXd::Zero(7);
  state.qdot = Eigen::VectorXd::Zero(7);
  for (int i = 0; i < 5000 && m.published.load() == 0 && !m.failed; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (m.published.load() == 0) {
    stop();
    throw Error("baton run --driver franka: the robot sent no state (is it in FCI mode?)");
  }
  read(state);
}

DriverStatus FrankaDriver::read(RobotState& state) noexcept {
  Impl& m = *impl_;
  if (m.failed) return DriverStatus::error;
  bool fresh = false;
  franka::StateFields f;
  while (m.states.pop(f)) {
    m.latest = f;
    fresh = true;
  }
  if (!fresh) {
    ++m.answer;  // the runner predicts this cycle: its command is for the callback's next cycle
    return DriverStatus::no_new_state;
  }
  m.answer = m.latest.cycle + 1;
  franka::to_robot_state(m.latest, state);
  franka::GripperFields g;
  g.commanded = m.hand_running;
  g.busy = m.hand_busy;
  g.is_grasped = m.hand_grasped;
  g.width = m.hand_width;
  g.max_width = m.hand_max_width;
  state.hand = franka::hand_state(g);
  state.hand_closure = franka::hand_closure(g);
  return DriverStatus::ok;
}

DriverStatus FrankaDriver::write(const RobotCommand& command) noexcept {
  Impl& m = *impl_;
  if (m.failed) return DriverStatus::error;
  franka::CycleCommand c;
  c.cycle = m.answer;
  c.qdot = franka::joint_velocities(command);
  m.hand_command = command.hand;
  return m.commands.push(c) ? DriverStatus::ok : DriverStatus::error;
}

bool FrankaDriver::commanded(Eigen::Ref<Eigen::VectorXd> velocity,
                             Eigen::Ref<Eigen::VectorXd> acceleration) const noexcept {
  const Impl& m = *impl_;
  if (m.latest.cycle == 0 || velocity.size() != 7 || acceleration.size() != 7) return false;
  for (Eigen::Index i = 0; i < 7; ++i) {
    velocity[i] = m.latest.dq_c[static_cast<std::size_t>(i)];
    acceleration[i] = m.latest.ddq_c[static_cast<std::size_t>(i)];
  }
  return true;
}

void FrankaDriver::wait_for_state(double timeout) noexcept {
  Impl& m = *impl_;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (m.published.load(std::memory_order_acquire) == m.consumed &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::yield();
  }
  m.consumed = m.published.load(std::memory_order_acquire);
}

void FrankaDriver::stop() noexcept {
  if (!impl_) return;
  Impl& m = *impl_;
  franka::CycleCommand c;
  c.final = true;  // zero velocity: the runner's stop has already ramped down
  m.commands.push(c);
  if (m.control.joinable()) m.control.join();
  m.running = false;
  if (m.hand.joinable()) m.hand.join();
  if (m.hand_stop.joinable()) m.hand_stop.join();
}

std::string_view FrankaDriver::error() const noexcept {
  return impl_->error.load();
}

}  // namespace baton::robot
