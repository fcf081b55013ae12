#pragma once
// Shell quoting for the commands baton hands to /bin/sh (gnuplot, ffmpeg). Private to the project
// (src/, apps/).

#include <string>
#include <string_view>

namespace baton::common {

/// `text` as one single-quoted shell word: safe for any name, with `'` written as `'\''`.
inline std::string shell_quote(std::string_view text) {
  std::string quoted = "'";
  for (const char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

}  // namespace baton::common
