// Shared assertion: f() throws gaitlab::Error whose message contains every word (and, if asked,
// is a single line, as the CLI prints it).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "lib/error.h"

namespace gaitlab::test_util {

inline void ExpectErrorNaming(const std::function<void()>& f, const std::vector<std::string>& words,
                              bool one_line = false) {
  try {
    f();
    ADD_FAILURE() << "no error thrown";
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const auto& w : words) EXPECT_NE(msg.find(w), std::string::npos) << "'" << w << "' not in: " << msg;
    if (one_line) {
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a gaitlab::Error: " << e.what();
  } catch (...) {
    ADD_FAILURE() << "non-standard exception";
  }
}

}  // namespace gaitlab::test_util
