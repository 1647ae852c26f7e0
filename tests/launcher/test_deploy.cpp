// The deploy files: the match cluster loads and is what the docker-compose file runs; the compose
// file validates with docker-compose (installed by deploy/setup.sh; its absence is a failure).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "foos/launcher/cluster.h"
#include "test_util.h"

namespace foos::launcher {
namespace {

using namespace test;

const std::string kRoot = FOOS_SOURCE_DIR;
const std::string kCompose = kRoot + "/deploy/docker-compose.yml";
const std::string kMatch = kRoot + "/deploy/clusters/match.yaml";
constexpr const char* kDockerCompose = "/usr/bin/docker-compose";

// The match cluster as the image sees it: its repository at /foos, every default in place.
Cluster match_in_image() {
  Vars v;
  v.from_environment = false;
  v.defaults = {{"FOOS_BIN", "/foos/build/bin"},
                {"FOOS_ROOT", "/foos"},
                {"OUT", "out"},
                {"CLOCK", "lockstep"}};
  return load_cluster(kMatch, v);
}

// docker-compose with none of the caller's variables, so only the file's defaults count.
// `files` after docker-compose.yml: its overrides (docker-compose.secure.yml).
int docker_compose(const std::vector<std::string>& args, ScratchDir& dir, std::string* out,
                   std::string* err, const std::vector<std::string>& files = {}) {
  std::vector<std::string> argv = {
      "/usr/bin/env", "-i",    "PATH=/usr/bin:/bin", "HOME=" + dir.path().string(), kDockerCompose,
      "-f",           kCompose};
  for (const std::string& f : files) argv.push_back("-f"), argv.push_back(f);
  argv.insert(argv.end(), args.begin(), args.end());
  Child c(argv, dir, "compose");
  const int code = c.wait(60);
  if (out) *out = c.out();
  if (err) *err = c.err();
  return code;
}

TEST(Deploy, MatchClusterRunsEveryServiceWithTheRefereeAsMain) {
  const Cluster c = match_in_image();
  std::vector<std::string> names, programs;
  for (const auto& p : c.processes) {
    names.push_back(p.name);
    programs.push_back(p.command[0]);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"sim", "recorder", "control-home", "control-away",
                                             "player-home", "player-away", "referee"}));
  EXPECT_EQ(programs, (std::vector<std::string>{
                          "/foos/build/bin/foos-sim", "/foos/build/bin/foos-recorder",
                          "/foos/build/bin/foos-control", "/foos/build/bin/foos-control",
                          "/foos/build/bin/foos-opponent", "/foos/build/bin/foos-opponent",
                          "/foos/build/bin/foos-referee"}));
  for (const auto& p : c.processes) EXPECT_EQ(p.main, p.name == "referee") << p.name;
  EXPECT_EQ(c.env, (EnvList{{"FASTDDS_DEFAULT_PROFILES_FILE", "/foos/deploy/dds/localhost.xml"},
                            {"FOOS_CLOCK", "lockstep"}}));
  EXPECT_TRUE(std::filesystem::exists(kRoot + "/deploy/dds/localhost.xml"));
}

TEST(Deploy, ComposeFileValidates) {
  ASSERT_TRUE(std::filesystem::exists(kDockerCompose))
      << kDockerCompose << " is missing: deploy/setup.sh installs it (Debian's docker-compose)";
  ScratchDir dir;
  std::string err;
  EXPECT_EQ(docker_compose({"config", "-q"}, dir, nullptr, &err), 0) << err;
}

// Every process of match.yaml is a compose service of the same name running the same program
// (from PATH in the image) with the same arguments and environment.
TEST(Deploy, ComposeRunsWhatTheMatchClusterRuns) {
  ASSERT_TRUE(std::filesystem::exists(kDockerCompose))
      << kDockerCompose << " is missing: deploy/setup.sh installs it (Debian's docker-compose)";
  ScratchDir dir;
  std::string out, err;
  ASSERT_EQ(docker_compose({"config"}, dir, &out, &err), 0) << err;
  const YAML::Node services = YAML::Load(out)["services"];
  const Cluster c = match_in_image();
  EXPECT_EQ(services.size(), c.processes.size());
  for (const ProcessSpec& p : c.processes) {
    const YAML::Node s = services[p.name];
    ASSERT_TRUE(s) << "no compose service " << p.name;
    std::vector<std::string> expected = p.command;
    expected[0] = std::filesystem::path(expected[0]).filename().string();
    EXPECT_EQ(s["command"].as<std::vector<std::string>>(), expected) << p.name;
    for (const auto& [name, value] : c.env)
      EXPECT_EQ(s["environment"][name].as<std::string>(""), value) << p.name << " " << name;
    EXPECT_EQ(s["network_mode"].as<std::string>(""), "host") << p.name;
    EXPECT_EQ(s["ipc"].as<std::string>(""), "host") << p.name;
    EXPECT_EQ(s["working_dir"].as<std::string>(""), "/foos") << p.name;
    for (const std::string& dep : p.depends_on)
      EXPECT_TRUE(s["depends_on"][dep]) << p.name << " " << dep;
  }
  EXPECT_TRUE(services["recorder"]["volumes"]) << "the recording needs a volume";
}

// docker-compose.secure.yml over docker-compose.yml: every service runs secured from the
// mounted security folder and keeps its own volumes; each runs a program whose participant
// name (its identity) deploy/security/make-certs.sh makes.
TEST(Deploy, SecureComposeProfileGivesEveryServiceItsIdentity) {
  ASSERT_TRUE(std::filesystem::exists(kDockerCompose))
      << kDockerCompose << " is missing: deploy/setup.sh installs it (Debian's docker-compose)";
  ScratchDir dir;
  std::string out, err, plain;
  ASSERT_EQ(
      docker_compose({"config"}, dir, &out, &err, {kRoot + "/deploy/docker-compose.secure.yml"}), 0)
      << err;
  ASSERT_EQ(docker_compose({"config"}, dir, &plain, &err), 0) << err;
  const YAML::Node services = YAML::Load(out)["services"];
  const YAML::Node open_services = YAML::Load(plain)["services"];
  std::ifstream certs(kRoot + "/deploy/security/make-certs.sh");
  const std::string script((std::istreambuf_iterator<char>(certs)), {});
  EXPECT_EQ(services.size(), open_services.size());
  for (const auto& entry : services) {
    const std::string name = entry.first.as<std::string>();
    const YAML::Node s = entry.second;
    EXPECT_EQ(s["environment"]["FOOS_SECURITY_DIR"].as<std::string>(""), "/foos/security") << name;
    std::vector<std::string> volumes = s["volumes"].as<std::vector<std::string>>();
    EXPECT_EQ(std::count_if(volumes.begin(), volumes.end(),
                            [](const std::string& v) {
                              return v.find(":/foos/security:ro") != std::string::npos;
                            }),
              1)
        << name;
    const size_t own = open_services[name]["volumes"] ? open_services[name]["volumes"].size() : 0;
    EXPECT_EQ(volumes.size(), own + 1) << name;
    // The identity: the program's participant name (foos-control.home for --side home).
    const auto command = s["command"].as<std::vector<std::string>>();
    std::string identity = command[0];
    for (size_t i = 0; i + 1 < command.size(); ++i)
      if (command[i] == "--side") identity += "." + command[i + 1];
    EXPECT_NE(script.find("\"" + identity + "|"), std::string::npos) << name << ": " << identity;
  }
}

}  // namespace
}  // namespace foos::launcher
