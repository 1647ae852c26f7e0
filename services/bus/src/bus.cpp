#include "foos/bus/bus.h"

#include <pthread.h>

#include <csignal>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

namespace foos::bus {

std::string rod_command_topic(int side) {
  return side == 0 ? "foos/home/rod_command" : "foos/away/rod_command";
}

namespace {
std::atomic<bool> g_shutdown{false};
std::mutex g_mutex;
std::condition_variable g_cv;
}  // namespace

void Shutdown::install() {
  static std::once_flag once;
  std::call_once(once, [] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
      int sig = 0;
      sigwait(&set, &sig);
      request();
    }).detach();
  });
}

bool Shutdown::requested() {
  return g_shutdown.load();
}

void Shutdown::request() {
  {
    std::lock_guard lock(g_mutex);
    g_shutdown.store(true);
  }
  g_cv.notify_all();
}

bool Shutdown::wait_for(std::chrono::nanoseconds timeout) {
  std::unique_lock lock(g_mutex);
  return g_cv.wait_for(lock, timeout, [] { return g_shutdown.load(); });
}

namespace {

// Loads a profile file once per process and makes its default participant profile the
// factory's default QoS. Fast DDS 2.x only does that for the file in
// FASTRTPS_DEFAULT_PROFILES_FILE (3.x: FASTDDS_DEFAULT_PROFILES_FILE), and a file loaded later
// leaves the default QoS as it was: without the reset a profile's transports and peers were
// silently ignored.
void use_profile_file(dds::DomainParticipantFactory* factory, const std::string& path,
                      const std::string& named_by) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  if (loaded.count(path)) return;
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("the DDS profile file " + path + " (" + named_by + ") does not exist");
  if (factory->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("cannot load the DDS profile file " + path + " (" + named_by +
                             "): not valid Fast DDS XML");
  factory->set_default_participant_qos(dds::PARTICIPANT_QOS_DEFAULT);
  loaded.insert(path);
}

}  // namespace

std::string default_profile_file() {
  for (const char* var : {"FASTDDS_DEFAULT_PROFILES_FILE", "FASTRTPS_DEFAULT_PROFILES_FILE"})
    if (const char* v = std::getenv(var); v && *v) return v;
  return "";
}

Participant::Participant(const std::string& name, const std::string& profile_file) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  factory->load_profiles();  // the library's own (FASTRTPS_DEFAULT_PROFILES_FILE), first
  const std::string env = default_profile_file();
  if (!profile_file.empty())
    use_profile_file(factory, profile_file, "--dds-profile");
  else if (!env.empty())
    use_profile_file(factory, env, "FASTDDS_DEFAULT_PROFILES_FILE");
  int domain = 0;
  if (const char* d = std::getenv("FOOS_DOMAIN")) domain = std::atoi(d);
  dds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(name);
  // Without a profile, deploy/dds/localhost.xml's transport: UDP only. Fast DDS's built-in
  // shared memory often left a process killed with SIGKILL and restarted deaf to its topics.
  if (profile_file.empty() && env.empty() && qos.transport().use_builtin_transports) {
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  }
  // A participant killed without a goodbye stays matched until its lease runs out, and a
  // reliable keep-all writer (table_state) keeps every sample it has not acknowledged: at a
  // lockstep table's 1,000-2,000 ticks/s, Fast DDS's 20 s lease filled the 5,000-sample history
  // of the table state in 3-5 s and every write then blocked for a second, stalling the match
  // until the dead reader's lease ran out (tests/services/test_match.cpp). Our lease is 3 s,
  // announced every second, unless a profile file sets another.
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  const dds::DomainParticipantQos library_qos;
  const auto& library = library_qos.wire_protocol().builtin.discovery_config;
  if (discovery.leaseDuration == library.leaseDuration &&
      discovery.leaseDuration_announcementperiod == library.leaseDuration_announcementperiod) {
    discovery.leaseDuration = eprosima::fastrtps::Duration_t(kLeaseS, 0);
    discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(1, 0);
  }
  participant_ = factory->create_participant(domain, qos);
  if (!participant_)
    throw std::runtime_error("cannot create the DDS participant (domain " + std::to_string(domain) +
                             ")");
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
}

Participant::~Participant() {
  // Writers and readers are deleted by their owners first; then the rest, in order.
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace foos::bus
