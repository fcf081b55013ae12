#pragma once
// The one-actuator soft hand as the skill and every world see it: one command, four states.

#include <cstdint>
#include <string_view>

namespace baton::handover {

/// The hand's command: open or close (the one actuator).
enum class HandCommand : std::uint8_t { open, close };
/// The hand's state as reported by the hand (a world or a driver).
enum class HandState : std::uint8_t { open, closing, closed, opening };

/// "open", "closing", "closed" or "opening".
std::string_view to_string(HandState state) noexcept;
/// "open" or "close".
std::string_view to_string(HandCommand command) noexcept;

}  // namespace baton::handover
