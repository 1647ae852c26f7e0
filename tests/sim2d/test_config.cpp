// Table files: defaults match docs/spec.md, overrides apply, and a bad file is refused at load with
// the file, the key path and the reason.
#include <gtest/gtest.h>

#include <cmath>

#include "foos/sim2d/table_model.h"
#include "temp_file.h"

namespace foos::sim2d {
namespace {

std::string write_file(const std::string& name, const std::string& text) {
  return testing::write_temp_file(name, text);
}

// The message a table file is refused with, or "" when it loads.
std::string refusal(const std::string& text) {
  try {
    load_table_config(write_file("table.yaml", text));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TableConfig, DefaultsAreSpecTable) {
  const TableModel m = build_model(TableConfig::defaults());
  EXPECT_DOUBLE_EQ(m.half_length_m, 0.600);
  EXPECT_DOUBLE_EQ(m.half_width_m, 0.340);
  EXPECT_DOUBLE_EQ(m.ball_radius_m, 0.0175);
  EXPECT_EQ(m.figure_count(), 26);  // 3 + 2 + 5 + 3 per side
  EXPECT_DOUBLE_EQ(m.rods[rod_index("home.goalie")].x_m, -0.525);
  EXPECT_DOUBLE_EQ(m.rods[rod_index("away.attack")].x_m, -0.225);
  EXPECT_DOUBLE_EQ(m.rods[rod_index("home.midfield")].travel_m, 0.060);
  // docs/spec.md: the foot cuts the ball's centre plane while |theta| <~ 35 deg; the 14 mm
  // thick toe reaches the ball's upper half up to ~60.9 deg (0.1 deg; measured in
  // Pin.TheBallRollsUnderAboveTheThickFootsRollUnderAngle).
  EXPECT_NEAR(m.block_angle_rad * 180 / M_PI, 35.15, 0.1);
  EXPECT_NEAR(m.roll_under_angle_rad * 180 / M_PI, 60.89, 0.1);
  EXPECT_EQ(m.rods[0].lateral.latency_steps, 10);
}

TEST(TableConfig, FileOverridesDefaults) {
  const TableConfig c = load_table_config(write_file("ok.yaml", R"(
table:
  ball: {rolling_deceleration_mps2: 0.3}
  motors:
    lateral: {latency_s: 0.02}
  rods:
    - {id: home.goalie, figures: 1}
    - id: away.attack
      rotary: {max_speed_radps: 60}
  mechanical_errors:
    random: {angle_offset_rad: 0.05}
    figures:
      - {rod: home.attack, figure: 1, angle_offset_rad: 0.1, x_offset_m: 0.002}
)"));
  EXPECT_EQ(c.ball.rolling_deceleration_mps2, 0.3);
  EXPECT_EQ(c.rods[0].figures, 1);
  EXPECT_EQ(c.rods[rod_index("away.attack")].rotary.max_speed, 60);
  EXPECT_EQ(c.rods[rod_index("away.attack")].lateral.latency_s, 0.02);
  EXPECT_EQ(c.rods[rod_index("home.defense")].lateral.latency_s, 0.02);
  const TableModel m = build_model(c, 9);
  const FigureModel& f = m.figures[m.rods[rod_index("home.attack")].first_figure + 1];
  EXPECT_NEAR(f.angle_offset_rad, 0.1, 0.05 + 1e-12);
  EXPECT_NEAR(f.x_offset_m, 0.002, 1e-12);
}

TEST(TableConfig, ImpossibleValueNamesKeyPathAndValue) {
  EXPECT_NE(refusal("table:\n  rods:\n    - {id: home.goalie}\n    - {id: home.defense}\n"
                    "    - {id: home.midfield, travel_m: -0.1}\n")
                .find("table.rods[2].travel_m: must be > 0, got -0.1"),
            std::string::npos);
}

TEST(TableConfig, ErrorsNameTheFile) {
  EXPECT_NE(refusal("table:\n  ball: {mass_kg: -1}\n").find("table.yaml: table.ball.mass_kg"),
            std::string::npos);
}

TEST(TableConfig, UnknownKeySuggestsTheNearestOne) {
  EXPECT_NE(refusal("table:\n  ball: {diamter_m: 0.035}\n")
                .find("table.ball.diamter_m: unknown key (did you mean 'diameter_m'?)"),
            std::string::npos);
  EXPECT_NE(refusal("tabel: {}\n").find("tabel: unknown key (did you mean 'table'?)"),
            std::string::npos);
}

TEST(TableConfig, WrongTypeIsRefused) {
  EXPECT_NE(refusal("table:\n  ball: {mass_kg: heavy}\n")
                .find("table.ball.mass_kg: must be a number, got 'heavy'"),
            std::string::npos);
  EXPECT_NE(
      refusal("table:\n  ball: {mass_kg: .nan}\n").find("table.ball.mass_kg: must be a finite"),
      std::string::npos);
  EXPECT_NE(refusal("table:\n  rods: {id: home.goalie}\n").find("table.rods: must be a list"),
            std::string::npos);
  EXPECT_NE(refusal("table:\n  rods:\n    - {id: home.goalie, figures: 2.5}\n")
                .find("table.rods[0].figures: must be a whole number"),
            std::string::npos);
}

TEST(TableConfig, BadRodIdAndCrossFieldChecks) {
  EXPECT_NE(refusal("table:\n  rods:\n    - {id: home.striker}\n")
                .find("table.rods[0].id: 'home.striker' is not a rod id"),
            std::string::npos);
  EXPECT_NE(refusal("table:\n  field: {goal_width_m: 0.9}\n")
                .find("table.field.goal_width_m: must be < field.width_m"),
            std::string::npos);
  EXPECT_NE(refusal("table:\n  rods:\n    - {id: home.midfield, travel_m: 0.2}\n")
                .find("table.rods[2].travel_m: the outer figure would leave the field"),
            std::string::npos);
  EXPECT_NE(refusal("table:\n  motors:\n    rotary: {latency_s: 0.5}\n")
                .find("latency_s: at most 0.063 s"),
            std::string::npos);
}

TEST(TableConfig, SyntaxErrorNamesTheLine) {
  EXPECT_NE(refusal("table:\n  ball: {mass_kg: 1\n").find("table.yaml: line"), std::string::npos);
  EXPECT_NE(refusal("table:\n  ball: [1, 2]\n").find("table.ball: must be a map"),
            std::string::npos);
}

TEST(TableConfig, MissingFileIsRefused) {
  try {
    load_table_config("/nonexistent/table.yaml");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/table.yaml: cannot open the file");
  }
}

}  // namespace
}  // namespace foos::sim2d
