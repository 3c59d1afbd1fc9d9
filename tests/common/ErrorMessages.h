#pragma once
// Expectations on the error a call throws: that it throws one of the given type at all, and what
// its message says. An exception of any other type propagates, and the test reports it.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace cinechaser::test {

/// The message of the Error that `call` throws, or "(nothing thrown)" when it returns.
template <class Error, class Call>
std::string errorText(Call&& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

/// Success when `call` throws an Error whose message contains every one of `parts`.
template <class Error, class Call>
::testing::AssertionResult throwsMentioning(Call&& call, std::initializer_list<std::string> parts) {
  try {
    call();
  } catch (const Error& e) {
    const std::string what = e.what();
    for (const std::string& p : parts)
      if (what.find(p) == std::string::npos)
        return ::testing::AssertionFailure() << "'" << p << "' not in: " << what;
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "nothing thrown";
}

}  // namespace cinechaser::test
