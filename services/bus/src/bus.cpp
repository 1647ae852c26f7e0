#include "foos/bus/bus.h"

#include <pthread.h>

#include <csignal>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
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

Participant::Participant(const std::string& name, const std::string& profile_file) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (!profile_file.empty() &&
      factory->load_XML_profiles_file(profile_file) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("cannot load the DDS profile file " + profile_file);
  int domain = 0;
  if (const char* d = std::getenv("FOOS_DOMAIN")) domain = std::atoi(d);
  dds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(name);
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
