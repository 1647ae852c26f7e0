#include <gtest/gtest.h>

#include <limits>

#include "foos/control/rod_command.h"

namespace foos::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

RodCommand make(Mode mode, double lateral, double rotary) {
  RodCommand c;
  c.mode = mode;
  c.lateral = lateral;
  c.rotary = rotary;
  return c;
}

RodCommand primitives(AxisPrimitives lateral, AxisPrimitives rotary = {}) {
  RodCommand c;
  c.mode = Mode::Primitives;
  c.lateral_primitives = std::move(lateral);
  c.rotary_primitives = std::move(rotary);
  return c;
}

void expect_refused(const RodCommand& c, const std::string& reason) {
  const CommandResult r = validate_command(c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, reason);
}

TEST(ValidateCommand, AcceptsEveryModeInRange) {
  EXPECT_TRUE(validate_command(make(Mode::Hold, 0, 0)).ok);
  EXPECT_TRUE(validate_command(make(Mode::Power, -1, 1)).ok);
  EXPECT_TRUE(validate_command(make(Mode::Discrete, 0, -1)).ok);
  // An absolute angle may be any number of turns away.
  EXPECT_TRUE(validate_command(make(Mode::Target, 1, 40.0)).ok);
  EXPECT_TRUE(validate_command(primitives({{{0, 0.5}, {0.1, -1}}, 0.2})).ok);
  EXPECT_TRUE(validate_command(primitives({})).ok);
}

TEST(ValidateCommand, RefusesNonFiniteNumbersAnywhereNamingTheField) {
  expect_refused(make(Mode::Power, 0, kNaN), "rotary: not a finite number (nan)");
  expect_refused(make(Mode::Target, -kInf, 0), "lateral: not a finite number (-inf)");
  // Even in a field the mode does not use: a NaN there is a broken sender.
  expect_refused(make(Mode::Hold, 0, kNaN), "rotary: not a finite number (nan)");
  RodCommand c = primitives({{{0, 0.5}, {0.1, kInf}}, 0.2});
  expect_refused(c, "lateral_primitives.steps[1].u: not a finite number (inf)");
  c = make(Mode::Power, 0, 0);
  c.rotary_primitives.end_s = kNaN;
  expect_refused(c, "rotary_primitives.end_s: not a finite number (nan)");
}

TEST(ValidateCommand, RefusesOutOfRangeValuesForTheMode) {
  expect_refused(make(Mode::Discrete, 1.5, 0),
                 "lateral: discrete value must be 0 (hold) or a power level in [-1, +1] (got 1.5)");
  expect_refused(make(Mode::Power, 0, 1.5), "rotary: power must be in [-1, 1] (got 1.5)");
  expect_refused(make(Mode::Target, 1.1, 0),
                 "lateral: target (fraction of travel) must be in [-1, 1] (got 1.1)");
  // Hold uses neither field, so their range does not matter.
  EXPECT_TRUE(validate_command(make(Mode::Hold, 7, -7)).ok);
}

TEST(ValidateCommand, RefusesBadPrimitiveSchedules) {
  expect_refused(primitives({{{0.1, 0.5}, {0.05, 1}}, 0.2}),
                 "lateral_primitives.steps[1].start_s: start times must not decrease (got 0.05 "
                 "after 0.1)");
  expect_refused(primitives({{{-0.1, 0.5}}, 0.2}),
                 "lateral_primitives.steps[0].start_s: must be >= 0 (got -0.1)");
  expect_refused(primitives({}, {{{0.3, 0.5}}, 0.2}),
                 "rotary_primitives.end_s: must be >= the last start_s 0.3 (got 0.2)");
  expect_refused(primitives({{{0, 0.5}}, 10.5}),
                 "lateral_primitives.end_s: must be <= 10 s (got 10.5)");
  expect_refused(primitives({{{0, -1.2}}, 1}),
                 "lateral_primitives.steps[0].u: must be in [-1, 1] (got -1.2)");
}

TEST(ValidateCommand, RefusesAnUnknownMode) {
  expect_refused(make(static_cast<Mode>(9), 0, 0), "mode: unknown value 9");
}

}  // namespace
}  // namespace foos::control
