#include "baton/robot/udp_driver.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>

#include "baton/error.hpp"

namespace baton::robot {

namespace {

sockaddr_in ipv4(const std::string& host, std::uint16_t port, std::string_view what) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
    throw Error(std::string(what) + ": '" + host + "' is not an IPv4 address");
  }
  return a;
}

handover::HandState hand_state(std::uint8_t v) noexcept {
  switch (v) {
    case 1:
      return handover::HandState::closing;
    case 2:
      return handover::HandState::closed;
    case 3:
      return handover::HandState::opening;
    case 4:
      return handover::HandState::stopped;
    default:
      return handover::HandState::open;
  }
}

}  // namespace

UdpEndpoint parse_endpoint(std::string_view text, std::string_view what) {
  UdpEndpoint e;
  std::string_view port = text;
  if (const auto colon = text.rfind(':'); colon != std::string_view::npos) {
    e.host = std::string(text.substr(0, colon));
    port = text.substr(colon + 1);
  }
  unsigned value = 0;
  const auto [ptr, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc() || ptr != port.data() + port.size() || value > 65535) {
    throw Error(std::string(what) + ": '" + std::string(text) +
                "' is not HOST:PORT or PORT (a port 0…65535)");
  }
  e.port = static_cast<std::uint16_t>(value);
  ipv4(e.host, e.port, what);  // checks the host
  return e;
}

UdpSocket::UdpSocket(std::uint16_t local_port, std::string_view local_host) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0) throw Error(std::string("UDP: cannot create a socket: ") + std::strerror(errno));
  const sockaddr_in a = ipv4(std::string(local_host), local_port, "UDP bind address");
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(fd_);
    throw Error("UDP: cannot bind port " + std::to_string(local_port) + ": " + std::strerror(e));
  }
  ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL, 0) | O_NONBLOCK);
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  port_ = ntohs(bound.sin_port);
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpSocket::set_peer(const UdpEndpoint& peer) {
  static_assert(sizeof(sockaddr_in) <= sizeof peer_);
  const sockaddr_in a = ipv4(peer.host, peer.port, "UDP peer");
  std::memcpy(peer_, &a, sizeof a);
  has_peer_ = true;
}

long UdpSocket::receive(std::span<std::byte> buffer) noexcept {
  const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
  if (n >= 0) return static_cast<long>(n);
  return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -1;
}

bool UdpSocket::send(std::span<const std::byte> data) noexcept {
  if (!has_peer_) return false;
  const ssize_t n = ::sendto(fd_, data.data(), data.size(), 0,
                             reinterpret_cast<const sockaddr*>(peer_), sizeof(sockaddr_in));
  return n == static_cast<ssize_t>(data.size());
}

bool UdpSocket::wait(double timeout) noexcept {
  pollfd p{fd_, POLLIN, 0};
  const double t = std::max(0.0, timeout);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t);
  ts.tv_nsec = static_cast<long>((t - static_cast<double>(ts.tv_sec)) * 1e9);
  return ::ppoll(&p, 1, &ts, nullptr) > 0 && (p.revents & POLLIN);
}

UdpDriver::UdpDriver(std::uint16_t listen_port, const UdpEndpoint& robot, double start_timeout)
    : socket_(listen_port), start_timeout_(start_timeout) {
  socket_.set_peer(robot);
}

bool UdpDriver::drain() noexcept {
  std::array<std::byte, udp::kMaxDatagram> buffer;
  udp::StateMessage m;
  bool fresh = false;
  for (int i = 0; i < 256; ++i) {
    const long n = socket_.receive(buffer);
    if (n <= 0) break;
    if (udp::decode(std::span<const std::byte>(buffer.data(), static_cast<std::size_t>(n)), m) !=
        udp::Decode::ok) {
      ++counters_.rejected;
      continue;
    }
    if (have_state_ && !udp::newer(m.sequence, latest_.sequence)) {
      ++counters_.stale;
      continue;
    }
    if (have_state_) counters_.lost += m.sequence - latest_.sequence - 1;
    latest_ = m;
    have_state_ = true;
    fresh = true;
    ++counters_.received;
  }
  fresh_ = fresh_ || fresh;
  return fresh;
}

void UdpDriver::start(RobotState& state) {
  const double step = 0.05;
  for (double waited = 0.0; !drain() && waited < start_timeout_; waited += step)
    socket_.wait(step);
  if (!have_state_) {
    throw Error("baton run --driver udp: no state datagram from the robot on port " +
                std::to_string(socket_.port()) + " within " + std::to_string(start_timeout_) +
                " s");
  }
  state.q = Eigen::VectorXd::Zero(7);
  state.qdot = Eigen::VectorXd::Zero(7);
  fill(state);
  fresh_ = false;
  answer_ = latest_.sequence;
}

bool UdpDriver::commanded(Eigen::Ref<Eigen::VectorXd> velocity,
                          Eigen::Ref<Eigen::VectorXd> acceleration) const noexcept {
  if (!have_state_ || velocity.size() != 7 || acceleration.size() != 7) return false;
  for (Eigen::Index i = 0; i < 7; ++i) {
    velocity[i] = latest_.dq_c[static_cast<std::size_t>(i)];
    acceleration[i] = latest_.ddq_c[static_cast<std::size_t>(i)];
  }
  return true;
}

void UdpDriver::fill(RobotState& state) const noexcept {
  state.time = latest_.time;
  for (Eigen::Index i = 0; i < 7; ++i) {
    state.q[i] = latest_.q[static_cast<std::size_t>(i)];
    state.qdot[i] = latest_.dq[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < 3; ++i) {
    state.wrench.force[i] = latest_.wrench[static_cast<std::size_t>(i)];
    state.wrench.moment[i] = latest_.wrench[static_cast<std::size_t>(i + 3)];
  }
  state.hand = hand_state(latest_.hand);
  state.hand_closure = latest_.hand_closure;
}

DriverStatus UdpDriver::read(RobotState& state) noexcept {
  drain();
  const bool fresh = fresh_ && state.q.size() == 7 && state.qdot.size() == 7;
  fresh_ = false;
  if (!fresh) {
    ++answer_;  // the runner predicts this cycle's state: its command is for the next robot cycle
  } else if (udp::newer(latest_.sequence, answer_)) {
    answer_ = latest_.sequence;
  }
  if (latest_.flags & udp::kRobotError) {
    error_ = "the robot reported an error (state flag)";
    return DriverStatus::error;
  }
  if (!fresh) return DriverStatus::no_new_state;
  fill(state);
  return DriverStatus::ok;
}

DriverStatus UdpDriver::write(const RobotCommand& command) noexcept {
  udp::CommandMessage m;
  m.sequence = ++command_sequence_;
  m.state_sequence = answer_;
  m.state_time = latest_.time;
  for (Eigen::Index i = 0; i < 7 && i < command.joint_velocity.size(); ++i)
    m.qdot[static_cast<std::size_t>(i)] = command.joint_velocity[i];
  m.hand = static_cast<std::uint8_t>(command.hand);
  std::array<std::byte, udp::kCommandSize> buffer;
  const std::size_t n = udp::encode(m, buffer);
  if (!socket_.send(std::span<const std::byte>(buffer.data(), n))) {
    ++counters_.send_errors;
    error_ = "sending the command failed";
    return DriverStatus::error;
  }
  ++counters_.sent;
  return DriverStatus::ok;
}

void UdpDriver::stop() noexcept {
  udp::CommandMessage m;
  m.sequence = ++command_sequence_;
  m.state_sequence = answer_ + 1;  // after the last command: the robot ends there
  m.state_time = latest_.time;
  m.flags = udp::kFinal;
  std::array<std::byte, udp::kCommandSize> buffer;
  const std::size_t n = udp::encode(m, buffer);
  if (socket_.send(std::span<const std::byte>(buffer.data(), n))) ++counters_.sent;
}

UdpObjectSource::UdpObjectSource(std::uint16_t listen_port) : socket_(listen_port) {}

bool UdpObjectSource::drain() noexcept {
  std::array<std::byte, udp::kMaxDatagram> buffer;
  udp::ObjectMessage m;
  for (int i = 0; i < 256; ++i) {
    const long n = socket_.receive(buffer);
    if (n < 0) return false;
    if (n == 0) break;
    if (udp::decode(std::span<const std::byte>(buffer.data(), static_cast<std::size_t>(n)), m) !=
        udp::Decode::ok) {
      ++counters_.rejected;
      continue;
    }
    if (have_ && !udp::newer(m.sequence, latest_.sequence)) {
      ++counters_.stale;
      continue;
    }
    if (have_) counters_.lost += m.sequence - latest_.sequence - 1;
    have_ = true;
    latest_ = m;
    ++counters_.received;
    fresh_ = true;
  }
  return true;
}

SourceStatus UdpObjectSource::read(ObjectPose& pose) noexcept {
  failed_ = !drain() || failed_;
  if (failed_) return SourceStatus::error;
  if (!fresh_) return SourceStatus::no_news;
  fresh_ = false;
  const udp::ObjectMessage& m = latest_;
  pose.stamp = m.stamp;
  pose.valid = m.valid != 0;
  pose.sequence = m.sequence;
  pose.pose.p = expr::Vector3(m.p[0], m.p[1], m.p[2]);
  const Eigen::Quaterniond q(m.rotation[0], m.rotation[1], m.rotation[2], m.rotation[3]);
  if (!q.coeffs().allFinite()) {
    pose.pose.R.setConstant(std::nan(""));  // a valid pose with NaN: the runner stops
  } else if (std::abs(q.norm() - 1.0) > 0.1) {
    pose.valid = false;  // not a rotation: the sample is not used
  } else {
    pose.pose.R = q.normalized().toRotationMatrix();
  }
  return SourceStatus::fresh;
}

}  // namespace baton::robot
