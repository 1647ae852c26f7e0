#include "teleop_command.h"

#include <fcntl.h>
#include <linux/joystick.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "demo_command.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"
#include "foos/service/validate.h"
#include "foos/sim2d/render.h"

namespace foos::cli {

namespace {
// cv::waitKeyEx's arrow codes: GTK (X11 keysyms) and Qt.
constexpr int kGtkLeft = 0xFF51, kGtkUp = 0xFF52, kGtkRight = 0xFF53, kGtkDown = 0xFF54;
constexpr int kQtLeft = 0x1000012, kQtUp = 0x1000013, kQtRight = 0x1000014, kQtDown = 0x1000015;
constexpr int kEsc = 27;
}  // namespace

TeleopKey Teleop::press(int key, double now_s) {
  if (key < 0) return TeleopKey::None;
  const int k = key >= 'A' && key <= 'Z' ? key - 'A' + 'a' : key;
  auto drive_lateral = [&](double dir) {
    lateral_dir_ = dir;
    lateral_until_s_ = now_s + config_.key_hold_s;
    return TeleopKey::Moved;
  };
  auto drive_rotary = [&](double dir) {
    rotary_dir_ = dir;
    rotary_until_s_ = now_s + config_.key_hold_s;
    return TeleopKey::Moved;
  };
  switch (k) {
    case kGtkLeft:
    case kQtLeft:
    case 'a':
      return drive_lateral(-1);
    case kGtkRight:
    case kQtRight:
    case 'd':
      return drive_lateral(+1);
    case kGtkUp:
    case kQtUp:
    case 'w':
      return drive_rotary(+1);
    case kGtkDown:
    case kQtDown:
    case 's':
      return drive_rotary(-1);
    case ' ':
      lateral_until_s_ = rotary_until_s_ = -1;
      pad_lateral_ = pad_rotary_ = 0;
      return TeleopKey::Stopped;
    case 'q':
    case kEsc:
      return TeleopKey::Quit;
    default:
      if (k >= '1' && k <= '9') {
        config_.power = (k - '0') / 10.0;
        return TeleopKey::PowerSet;
      }
      return TeleopKey::Unknown;
  }
}

void Teleop::set_gamepad(double lateral, double rotary) {
  pad_lateral_ = std::clamp(lateral, -1.0, 1.0);
  pad_rotary_ = std::clamp(rotary, -1.0, 1.0);
}

control::RodCommand Teleop::command(double now_s) const {
  double lateral = pad_lateral_, rotary = pad_rotary_;
  if (now_s < lateral_until_s_) lateral = lateral_dir_ * config_.power;
  if (now_s < rotary_until_s_) rotary = rotary_dir_ * config_.power;
  control::RodCommand c;
  if (lateral == 0 && rotary == 0) return c;  // hold
  c.mode = control::Mode::Power;
  c.lateral = lateral;
  c.rotary = rotary;
  return c;
}

double joystick_axis(int16_t raw, double deadzone) {
  const double v = std::clamp(raw / 32767.0, -1.0, 1.0);
  if (std::abs(v) <= deadzone) return 0;
  return (v - std::copysign(deadzone, v)) / (1 - deadzone);
}

std::string no_display_reason() {
  for (const char* var : {"DISPLAY", "WAYLAND_DISPLAY"})
    if (const char* v = std::getenv(var); v && *v) return "";
  return "no display: set DISPLAY or use foos demo record";
}

namespace {

struct Options {
  service::CommonOptions common;
  std::string side = "home", role = "attack", record, joystick;
  TeleopConfig teleop;
  double rate_hz = 50;
};

// A gamepad through the Linux joystick API: axis 0 moves the rod, axis 1 (the same stick's
// vertical, pushed up = forward) turns it.
class Joystick {
 public:
  explicit Joystick(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY | O_NONBLOCK)) {
    if (fd_ < 0) throw std::runtime_error(path + ": cannot open the joystick");
  }
  ~Joystick() { ::close(fd_); }
  Joystick(const Joystick&) = delete;
  Joystick& operator=(const Joystick&) = delete;
  // Reads every pending event; true when an axis changed.
  bool poll() {
    bool changed = false;
    js_event e;
    while (::read(fd_, &e, sizeof e) == static_cast<ssize_t>(sizeof e)) {
      if ((e.type & ~JS_EVENT_INIT) != JS_EVENT_AXIS || e.number > 1) continue;
      axes_[e.number] = e.value;
      changed = true;
    }
    return changed;
  }
  int16_t axis(int i) const { return axes_[i]; }

 private:
  int fd_;
  int16_t axes_[2] = {0, 0};
};

int run(const Options& o) {
  std::string rod;
  try {
    rod = demo_rod_id(o.side, o.role);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "foos teleop: %s\n", e.what());
    return kExitBadInput;
  }
  if (const std::string why = no_display_reason(); !why.empty()) {
    std::fprintf(stderr, "foos teleop: %s\n", why.c_str());
    return kExitFailed;
  }
  const int side = o.side == "home" ? 0 : 1;
  const int role = sim2d::rod_index(rod) % sim2d::kRodsPerSide;
  const sim2d::TableModel model = service::load_model(o.common);
  std::unique_ptr<Joystick> pad;
  if (!o.joystick.empty()) pad = std::make_unique<Joystick>(o.joystick);

  bus::Shutdown::install();
  bus::Participant participant("foos-teleop", o.common.dds_profile);
  bus::Writer<msg::RodCommands, msg::RodCommandsPubSubType> writer(participant,
                                                                   bus::rod_command_topic(side));
  std::mutex mutex;
  std::optional<msg::TableState> latest;
  bus::Reader<msg::TableState, msg::TableStatePubSubType> states(
      participant, bus::kTableStateTopic,
      [&](msg::TableState&& m) {
        std::lock_guard lock(mutex);
        latest = std::move(m);
      },
      false, service::checked<msg::TableState>(o.common.table_id));
  std::optional<DemoRecorder> recorder;
  if (!o.record.empty()) recorder.emplace(participant, o.common.table_id, rod);

  const std::string window = "foos teleop: " + o.common.table_id + " " + rod;
  try {
    cv::namedWindow(window, cv::WINDOW_AUTOSIZE);
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "foos teleop: cannot open a window (%s); use foos demo record\n",
                 e.what());
    return kExitFailed;
  }
  std::printf("driving %s of %s: arrows/WASD, space stops, 1-9 power, q quits%s\n", rod.c_str(),
              o.common.table_id.c_str(), recorder ? (", recording to " + o.record).c_str() : "");
  std::fflush(stdout);
  Teleop teleop(o.teleop);
  cv::Mat image;
  const auto t0 = std::chrono::steady_clock::now();
  const int wait_ms = std::max(1, static_cast<int>(1000 / o.rate_hz));
  uint64_t tick = 0;
  uint32_t epoch = 0;
  while (!bus::Shutdown::requested()) {
    std::optional<msg::TableState> s;
    {
      std::lock_guard lock(mutex);
      s = latest;
    }
    if (s) {
      tick = s->tick();
      epoch = s->epoch();
      sim2d::render(model, service::from_msg(model, *s), image);
    } else {
      image = cv::Mat(sim2d::render_size(model), CV_8UC3, cv::Scalar(40, 40, 40));
      cv::putText(image, "waiting for table_state of " + o.common.table_id, {40, 60},
                  cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(255, 255, 255), 2);
    }
    char status[160];
    std::snprintf(status, sizeof status, "%s  power %.1f%s", rod.c_str(), teleop.power(),
                  recorder ? "  REC" : "");
    cv::putText(image, status, {10, image.rows - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(0, 255, 255), 1);
    cv::imshow(window, image);
    const int key = cv::waitKeyEx(wait_ms);
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (teleop.press(key, now) == TeleopKey::Quit) break;
    if (cv::getWindowProperty(window, cv::WND_PROP_VISIBLE) < 1) break;  // closed
    if (pad && pad->poll())
      teleop.set_gamepad(joystick_axis(pad->axis(0), o.teleop.deadzone),
                         -joystick_axis(pad->axis(1), o.teleop.deadzone));
    msg::RodCommands out;
    out.table_id(o.common.table_id);
    out.agent_id("foos-teleop." + o.side);
    out.tick(tick);
    out.epoch(epoch);
    out.rods().push_back(service::encode(role, teleop.command(now)));
    writer.write(out);
  }
  // The rod holds once its commands stop (the control's watchdog); say so at once.
  msg::RodCommands hold;
  hold.table_id(o.common.table_id);
  hold.agent_id("foos-teleop." + o.side);
  hold.tick(tick);
  hold.epoch(epoch);
  hold.rods().push_back(service::encode(role, control::RodCommand{}));
  writer.write(hold);
  cv::destroyAllWindows();
  if (!recorder) return kExitOk;
  return save_recorded_demonstration(recorder->samples(), rod,
                                     "recorded by foos teleop on " + o.common.table_id + ", " + rod,
                                     o.record);
}

}  // namespace

Command add_teleop_command(CLI::App& foos) {
  CLI::App* app = foos.add_subcommand(
      "teleop",
      "drive a rod by keyboard or gamepad in a window (run foos-sim with --clock realtime)");
  auto o = std::make_shared<Options>();
  service::add_common_options(*app, o->common);
  app->add_option("--side", o->side, "home or away")
      ->check(CLI::IsMember({"home", "away"}))
      ->capture_default_str();
  app->add_option("--rod", o->role, "goalie, defense, midfield or attack")
      ->check(CLI::IsMember({"goalie", "defense", "midfield", "attack"}))
      ->capture_default_str();
  app->add_option("--record", o->record, "record the rod's motion as a demonstration (.pb)");
  app->add_option("--joystick", o->joystick, "a gamepad, e.g. /dev/input/js0");
  app->add_option("--power", o->teleop.power, "power of a key's axis")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app->add_option("--rate-hz", o->rate_hz, "commands and frames per second")
      ->check(CLI::Range(1.0, 200.0))
      ->capture_default_str();
  return {app, [o] {
            try {
              return run(*o);
            } catch (const std::exception& e) {
              std::fprintf(stderr, "foos teleop: %s\n", e.what());
              return kExitFailed;
            }
          }};
}

}  // namespace foos::cli
