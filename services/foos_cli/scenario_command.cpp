#include "scenario_command.h"

#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "foos/control/scenario.h"

namespace foos::cli {

namespace {

struct ScenarioOptions {
  std::string file;
  control::ScenarioOutputs outputs;
  std::optional<double> video_slowdown;
  bool quiet = false;
};

int run(const ScenarioOptions& options) {
  try {
    const control::Scenario scenario = control::load_scenario(options.file);
    control::ScenarioOutputs outputs = options.outputs;
    outputs.video_slowdown = options.video_slowdown;
    if (!options.quiet) {
      if (!scenario.description.empty()) std::printf("%s\n", scenario.description.c_str());
      // Printed as they happen, so a long run shows its progress.
      outputs.on_step = [](const sim2d::TableState&, const std::vector<sim2d::Event>& events) {
        for (const sim2d::Event& e : events) std::printf("%s\n", sim2d::describe(e).c_str());
      };
    }
    const control::ScenarioResult result = control::run_scenario(scenario, outputs);
    if (!options.quiet) std::printf("%s\n", control::summary(result).c_str());
    return kExitOk;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "foos scenario: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "foos scenario: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foos scenario: %s\n", e.what());
    return kExitFailed;
  }
}

}  // namespace

Command add_scenario_command(CLI::App& foos) {
  // Shared with the callback, which runs after parsing, when this function has returned.
  auto options = std::make_shared<ScenarioOptions>();
  CLI::App* app = foos.add_subcommand(
      "scenario",
      "Run a scenario file: a table, a ball, rods and timed rod commands (see sim2d/README.md)");
  app->add_option("file", options->file, "Scenario YAML file")->required();
  app->add_option("--csv", options->outputs.csv_path,
                  "Write the ball and every rod per physics step to this CSV file");
  app->add_option("--video", options->outputs.video_path, "Write an MP4 video of the run");
  app->add_option("--video-slowdown", options->video_slowdown,
                  "Slow motion factor of the video (4 = four times slower), overrides the "
                  "file's video.slowdown")
      ->check(CLI::PositiveNumber);
  app->add_option("--png", options->outputs.png_path, "Write the final state as a PNG image");
  app->add_flag("--quiet,-q", options->quiet, "Print nothing but errors");
  return {app, [options] { return run(*options); }};
}

}  // namespace foos::cli
