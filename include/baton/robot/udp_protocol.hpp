#pragma once
// The UDP bridge's datagram protocol, version 2 (docs/realtime.md, "The UDP protocol"): three
// streams, each its own datagram type —
//   state   robot → baton    every robot cycle (1 kHz)
//   command baton → robot    one per robot cycle: it answers one state (received or predicted)
//   object  tracker → baton  every tracker sample, and every 10 ms while the object is not seen
// Every datagram starts with a 12-byte header: magic "BATN", version (u16), type (u16), the
// sender's sequence number (u32, +1 per datagram of that stream). Fields follow in order, packed,
// little-endian, doubles IEEE-754 binary64. encode/decode are noexcept and allocation-free.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace baton::robot::udp {

static_assert(std::endian::native == std::endian::little,
              "the UDP protocol's encoder assumes a little-endian host");

/// The first four bytes of every datagram.
inline constexpr std::uint32_t kMagic = 0x4E544142;  ///< the bytes 'B' 'A' 'T' 'N'
inline constexpr std::uint16_t kVersion = 2;         ///< this protocol's version
inline constexpr std::size_t kHeaderSize = 12;       ///< magic, version, type, sequence [bytes]

/// The datagram types.
enum class Type : std::uint16_t { state = 1, command = 2, object = 3 };

/// Robot → baton.
struct StateMessage {
  std::uint32_t sequence = 0;      ///< +1 per datagram
  double time = 0.0;               ///< the robot's clock [s]
  std::array<double, 7> q{};       ///< [rad]
  std::array<double, 7> dq{};      ///< [rad/s]
  std::array<double, 6> wrench{};  ///< force [N], moment [N·m] the robot exerts, {w}, about {tf}
  /// handover::HandState (0 open, 1 closing, 2 closed, 3 opening, 4 stopped)
  std::uint8_t hand = 0;
  double hand_closure = 0.0;  ///< 0 open … 1 closed
  std::uint8_t flags = 0;     ///< bit 0: the robot stopped with an error
  /// The joint velocity [rad/s] the robot commanded itself in its previous cycle: baton's
  /// command for that cycle as applied, or the robot's own extrapolation when none came in time
  /// (a Panda's dq_d).
  std::array<double, 7> dq_c{};
  std::array<double, 7> ddq_c{};  ///< its backward difference [rad/s²] (a Panda's ddq_d)
};
/// A state datagram's size [bytes].
inline constexpr std::size_t kStateSize =
    kHeaderSize + 8 + 56 + 56 + 48 + 1 + 8 + 1 + 56 + 56;  // 302
inline constexpr std::uint8_t kRobotError = 1;  ///< state flag: the robot stopped with an error

/// Baton → robot.
struct CommandMessage {
  std::uint32_t sequence = 0;  ///< +1 per datagram
  /// The robot cycle it is for: the sequence number of the state it answers — the one received,
  /// or, when that state did not arrive, the one it predicts (the last received + the cycles
  /// since).
  std::uint32_t state_sequence = 0;
  double state_time = 0.0;       ///< the last received state's time [s]
  std::array<double, 7> qdot{};  ///< joint velocities [rad/s]
  /// handover::HandCommand (0 open, 1 close, 2 hold; a robot keeps its last command for any
  /// other value)
  std::uint8_t hand = 0;
  std::uint8_t flags = 0;  ///< bit 0: a controlled stop is running; bit 1: the last one
};
/// A command datagram's size [bytes].
inline constexpr std::size_t kCommandSize = kHeaderSize + 4 + 8 + 56 + 1 + 1;  // 82
inline constexpr std::uint8_t kStopping = 1;  ///< command flag: a controlled stop runs
inline constexpr std::uint8_t kFinal = 2;     ///< command flag: the last command

/// Tracker → baton: {obj} in {w} (the robot's base frame).
struct ObjectMessage {
  std::uint32_t sequence = 0;  ///< +1 per datagram
  double stamp = 0.0;          ///< capture time [s], the robot's clock
  std::uint8_t valid = 0;      ///< 1: the object is seen; 0: the pose is to be ignored
  std::array<double, 3> p{};   ///< [m]
  std::array<double, 4> rotation{1.0, 0.0, 0.0, 0.0};  ///< unit quaternion w, x, y, z
};
/// An object datagram's size [bytes].
inline constexpr std::size_t kObjectSize = kHeaderSize + 8 + 1 + 24 + 32;  // 77

inline constexpr std::size_t kMaxDatagram = 512;  ///< the receive buffers' size [bytes]

/// What decoding a datagram found.
enum class Decode : std::uint8_t { ok, wrong_size, bad_magic, bad_version, wrong_type };
/// A short description ("wrong size", ...).
std::string_view to_string(Decode d) noexcept;

/// Encode into `out` (at least the message's size); returns the number of bytes.
std::size_t encode(const StateMessage& m, std::span<std::byte> out) noexcept;
/// Encode a command datagram (as the state's).
std::size_t encode(const CommandMessage& m, std::span<std::byte> out) noexcept;
/// Encode an object datagram (as the state's).
std::size_t encode(const ObjectMessage& m, std::span<std::byte> out) noexcept;
/// Decode a whole datagram (its exact size).
Decode decode(std::span<const std::byte> in, StateMessage& m) noexcept;
/// Decode a command datagram (as the state's).
Decode decode(std::span<const std::byte> in, CommandMessage& m) noexcept;
/// Decode an object datagram (as the state's).
Decode decode(std::span<const std::byte> in, ObjectMessage& m) noexcept;

/// Whether sequence `a` is after `b` (wrapping at 2³²).
inline bool newer(std::uint32_t a, std::uint32_t b) noexcept {
  return static_cast<std::int32_t>(a - b) > 0;
}

}  // namespace baton::robot::udp
