// `foos teleop --table-id T --side S --rod ROLE [--record OUT.pb] [--joystick /dev/input/js0]`:
// drive one rod of a (simulated, realtime-clock) table by hand. An OpenCV window draws the table
// from table_state (sim2d's renderer); the keyboard (arrows or WASD) or a gamepad (the Linux
// joystick API) drives the rod through its side's rod_command in Power mode; with --record the
// rod's motion is recorded from rod_feedback as `foos demo record` does, and written on exit.
//
// Keys (OpenCV waitKeyEx codes of GTK and Qt alike): left/a and right/d move the rod along its
// axis (-/+ lateral), up/w turns the figures forward (+ angle, the kick), down/s back; a key
// drives its axis for key_hold_s after each press (the keyboard's auto-repeat keeps it going),
// then the axis holds. Space stops both axes, 1..9 set the power to 0.1..0.9, q or Esc quits.
#pragma once

#include <cstdint>
#include <string>

#include "command.h"
#include "foos/control/rod_command.h"

namespace foos::cli {

enum class TeleopKey { None, Moved, Stopped, PowerSet, Quit, Unknown };

struct TeleopConfig {
  double power = 0.3;        // |u| of a key's axis
  double key_hold_s = 0.15;  // a press drives its axis this long
  double deadzone = 0.1;     // of a gamepad axis, as a fraction of full scale
};

// The key and gamepad state of one rod, and the command it asks for.
class Teleop {
 public:
  explicit Teleop(const TeleopConfig& config = {}) : config_(config) {}
  // A key (cv::waitKeyEx's code; -1: none) pressed at now_s.
  TeleopKey press(int key, double now_s);
  // A gamepad's axes in [-1, 1] (after joystick_axis); they drive until changed.
  void set_gamepad(double lateral, double rotary);
  // Power on an axis driven now, Hold when neither is.
  control::RodCommand command(double now_s) const;
  double power() const { return config_.power; }

 private:
  TeleopConfig config_;
  double lateral_dir_ = 0, rotary_dir_ = 0;
  double lateral_until_s_ = -1, rotary_until_s_ = -1;
  double pad_lateral_ = 0, pad_rotary_ = 0;
};

// A joystick axis (linux/joystick.h's js_event value, -32767..32767) as [-1, 1], 0 within the
// deadzone and rescaled outside it.
double joystick_axis(int16_t raw, double deadzone);

// Why the window cannot open, or "" when a display is set (DISPLAY or WAYLAND_DISPLAY).
std::string no_display_reason();

Command add_teleop_command(CLI::App& foos);

}  // namespace foos::cli
