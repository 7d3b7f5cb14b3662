// Test support: expecting a scene diagnostic. expectError parses a scene text that must
// fail and returns the SceneError; EXPECT_DIAG checks its line, column and message.
#pragma once
#include "field/parser.h"
#include "field/scene.h"

#include <gtest/gtest.h>

#include <string>

namespace testsupport {

// Parses `text` (as "t.cvg") expecting a SceneError; returns it (a test failure if none).
inline field::SceneError expectError(const std::string& text, const field::ParamOverrides& ov = {}) {
  try {
    field::parseScene("t.cvg", text, ov);
  } catch (const field::SceneError& e) {
    return e;
  }
  ADD_FAILURE() << "no SceneError for:\n" << text;
  return field::SceneError("none");
}

}  // namespace testsupport

// The diagnostic of `text` is at LINE:COL and its message contains MSG.
#define EXPECT_DIAG(text, LINE, COL, MSG)                                   \
  do {                                                                     \
    field::SceneError err_ = testsupport::expectError(text);               \
    EXPECT_EQ(err_.location().line, LINE) << err_.what();                  \
    EXPECT_EQ(err_.location().column, COL) << err_.what();                 \
    EXPECT_NE(err_.message().find(MSG), std::string::npos) << err_.what(); \
  } while (0)
