#pragma once
// The one-actuator soft hand as the skill and every world see it: one command, four states.

#include <cstdint>
#include <string_view>

namespace baton::handover {

/// The hand's command: open, close, or hold the fingers where they are (the one actuator
/// stopped: the anticipated grasp's pre-shape, docs/handover.md; a Panda's gripper stops its
/// running move or grasp).
enum class HandCommand : std::uint8_t { open, close, hold };
/// The hand's state as reported by the hand (a world or a driver): `stopped` is still between
/// open and closed (held there).
enum class HandState : std::uint8_t { open, closing, closed, opening, stopped };

/// "open", "closing", "closed", "opening" or "stopped".
std::string_view to_string(HandState state) noexcept;
/// "open", "close" or "hold".
std::string_view to_string(HandCommand command) noexcept;

}  // namespace baton::handover
