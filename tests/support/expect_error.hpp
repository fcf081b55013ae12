#pragma once
// Checks of the errors setup code throws: baton::Error with a message naming what is wrong.

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "baton/error.hpp"

namespace baton::test {

/// The message of the baton::Error that `f` throws; "no error" if it throws none.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

/// Expects `f` to throw baton::Error whose message contains every one of `parts`.
template <typename F>
void expect_error(F&& f, std::initializer_list<const char*> parts) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string message = e.what();
    for (const char* part : parts) {
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
    }
  }
}

}  // namespace baton::test
