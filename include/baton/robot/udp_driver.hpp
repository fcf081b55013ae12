#pragma once
// The `udp` driver and tracker source (docs/realtime.md, "The UDP bridge"): baton's side of the
// datagram protocol of udp_protocol.hpp. The robot's state datagrams pace the runner (one cycle
// per state, the command sent back at once, as libfranka's callback does); the object pose is its
// own stream on its own port.
//
// Per cycle (read, write, wait_for_state) noexcept, allocation-free, non-blocking sockets (the
// wait is one poll()). Reordered or duplicated datagrams (not newer than the last) are dropped and
// counted: the state never goes back in time. Gaps in the sequence numbers count as lost.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "baton/robot/driver.hpp"
#include "baton/robot/udp_protocol.hpp"

namespace baton::robot {

/// An IPv4 address and port.
struct UdpEndpoint {
  std::string host = "127.0.0.1";  ///< dotted IPv4
  std::uint16_t port = 0;          ///< UDP port
};
/// "HOST:PORT" or "PORT" (host 127.0.0.1). Throws baton::Error naming `what`.
UdpEndpoint parse_endpoint(std::string_view text, std::string_view what);

/// A non-blocking UDP socket bound to a local port (0: any free port), sending to one peer.
class UdpSocket {
 public:
  /// Setup: throws baton::Error if the socket cannot be made or bound.
  explicit UdpSocket(std::uint16_t local_port, std::string_view local_host = "0.0.0.0");
  ~UdpSocket();                                     ///< closes it
  UdpSocket(const UdpSocket&) = delete;             ///< not copyable
  UdpSocket& operator=(const UdpSocket&) = delete;  ///< not copyable

  /// The bound local port.
  std::uint16_t port() const noexcept { return port_; }
  /// Setup: where send() goes. Throws baton::Error for an address that is not IPv4.
  void set_peer(const UdpEndpoint& peer);
  /// One datagram into `buffer`: its size, 0 if none is waiting, −1 on an error.
  long receive(std::span<std::byte> buffer) noexcept;
  /// Sends to the peer; false on an error.
  bool send(std::span<const std::byte> data) noexcept;
  /// Waits up to `timeout` [s] for a datagram; true if one is waiting.
  bool wait(double timeout) noexcept;

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
  unsigned char peer_[16]{};  // sockaddr_in
  bool has_peer_ = false;
};

/// Datagram counters of one stream.
struct UdpCounters {
  std::uint64_t received = 0;     ///< accepted (newer than the last)
  std::uint64_t lost = 0;         ///< missing sequence numbers
  std::uint64_t stale = 0;        ///< reordered or duplicated (not newer): dropped
  std::uint64_t rejected = 0;     ///< not a datagram of this protocol version and type
  std::uint64_t sent = 0;         ///< datagrams sent
  std::uint64_t send_errors = 0;  ///< sends that failed
};

/// baton's side of the robot's state and command streams.
class UdpDriver final : public RobotDriver {
 public:
  /// Listens for state datagrams on `listen_port` (0: any) and sends commands to `robot`.
  /// `start_timeout` [s]: how long start() waits for the first state.
  UdpDriver(std::uint16_t listen_port, const UdpEndpoint& robot, double start_timeout = 5.0);

  void start(RobotState& state) override;
  DriverStatus read(RobotState& state) noexcept override;
  DriverStatus write(const RobotCommand& command) noexcept override;
  /// Sends a final zero command (flag kFinal): the robot side ends.
  void stop() noexcept override;
  /// The state's dq_c and ddq_c.
  bool commanded(Eigen::Ref<Eigen::VectorXd> velocity,
                 Eigen::Ref<Eigen::VectorXd> acceleration) const noexcept override;
  bool paces() const noexcept override { return true; }
  void wait_for_state(double timeout) noexcept override { socket_.wait(timeout); }
  std::string_view error() const noexcept override { return error_; }
  std::string_view name() const noexcept override { return "udp"; }

  /// The state port.
  std::uint16_t port() const noexcept { return socket_.port(); }
  /// The state stream's counters (and the commands sent).
  const UdpCounters& counters() const noexcept { return counters_; }
  /// Setup: sends commands to `robot` from now on.
  void set_robot(const UdpEndpoint& robot) { socket_.set_peer(robot); }
  /// Takes the datagrams waiting now (the next read() reports them), without a cycle: a lockstep
  /// test waits with it until every datagram sent has arrived. Noexcept, allocation-free.
  void receive() noexcept { drain(); }
  /// The state datagrams taken so far (accepted, stale and rejected).
  std::uint64_t datagrams() const noexcept {
    return counters_.received + counters_.stale + counters_.rejected;
  }

 private:
  bool drain() noexcept;  // true if a newer state arrived
  void fill(RobotState& state) const noexcept;
  UdpSocket socket_;
  double start_timeout_;
  udp::StateMessage latest_;
  bool have_state_ = false;
  bool fresh_ = false;  // a newer state taken since the last read()
  std::uint32_t command_sequence_ = 0;
  // The robot cycle the next command is for (CommandMessage::state_sequence): the newest state's
  // sequence, +1 per cycle without a new state; a state not newer than it was already answered on
  // a prediction (the runner takes it without a second command).
  std::uint32_t answer_ = 0;
  UdpCounters counters_;
  const char* error_ = "";
};

/// baton's side of the tracker's object stream.
class UdpObjectSource final : public ObjectPoseSource {
 public:
  /// Listens for object datagrams on `listen_port` (0: any).
  explicit UdpObjectSource(std::uint16_t listen_port);
  SourceStatus read(ObjectPose& pose) noexcept override;
  /// The object port.
  std::uint16_t port() const noexcept { return socket_.port(); }
  /// The object stream's counters.
  const UdpCounters& counters() const noexcept { return counters_; }
  /// Takes the datagrams waiting now (the next read() reports the newest), as UdpDriver::receive.
  void receive() noexcept { drain(); }
  /// Waits up to `timeout` [s] for a datagram; true if one is waiting.
  bool wait(double timeout) noexcept { return socket_.wait(timeout); }
  /// The object datagrams taken so far (accepted, stale and rejected).
  std::uint64_t datagrams() const noexcept {
    return counters_.received + counters_.stale + counters_.rejected;
  }

 private:
  bool drain() noexcept;  // false on a socket error
  UdpSocket socket_;
  bool have_ = false;
  bool fresh_ = false;  // a newer message taken since the last read()
  bool failed_ = false;
  udp::ObjectMessage latest_;
  UdpCounters counters_;
};

}  // namespace baton::robot
