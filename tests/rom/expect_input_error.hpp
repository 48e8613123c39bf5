#pragma once
// gtest check shared by the rom tests: f throws an InputError whose message names `name`.
// Header-only: rom_test_utils.cpp also builds rom_tiny_eye_check, which has no gtest.
#include "aqueous/common/error.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <string>

namespace aqueous::test {

/// Prints the message with `what` as its label.
inline void expect_input_error_naming(const std::function<void()>& f, const std::string& name, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no InputError (" << what << ")";
  } catch (const InputError& e) {
    std::printf("%s: %s\n", what.c_str(), e.what());
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

}  // namespace aqueous::test
