#include "foos/bus/bus.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <pthread.h>

#include <csignal>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

namespace foos::bus {

std::string rod_command_topic(int side) {
  return side == 0 ? "foos/home/rod_command" : "foos/away/rod_command";
}

std::string motor_command_topic(int side) {
  return side == 0 ? "foos/home/motor_command" : "foos/away/motor_command";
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

std::mutex g_profile_mutex;

std::string canonical(const std::string& path) {
  std::error_code ec;
  return std::filesystem::weakly_canonical(path, ec).string();
}

// Fast DDS 2.x loads the file in FASTRTPS_DEFAULT_PROFILES_FILE by itself (load_profiles, once),
// and rejects the profiles of a file loaded a second time under another spelling.
const std::string& fastrtps_profile_file() {
  static const std::string file = [] {
    const char* v = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    return std::string(v ? v : "");
  }();
  return file;
}

// The default participant QoS of a profile file, loaded once per process (g_profile_mutex held).
// Fast DDS 2.9 keeps its built-in default QoS for a file loaded with load_XML_profiles_file
// until set_default_participant_qos(PARTICIPANT_QOS_DEFAULT); without that reset a profile's
// transports and peers were silently ignored. The QoS is copied at once, so a file loaded later
// (another default profile) does not change what an earlier one gave.
dds::DomainParticipantQos profile_qos(const std::string& path, const std::string& named_by) {
  static std::map<std::string, dds::DomainParticipantQos> cache;
  const std::string key = canonical(path);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("the DDS profile file " + path + " (" + named_by + ") does not exist");
  auto* factory = dds::DomainParticipantFactory::get_instance();
  const bool loaded_by_library =
      !fastrtps_profile_file().empty() && canonical(fastrtps_profile_file()) == key;
  if (!loaded_by_library && factory->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("cannot load the DDS profile file " + path + " (" + named_by +
                             "): not valid Fast DDS XML");
  factory->set_default_participant_qos(dds::PARTICIPANT_QOS_DEFAULT);
  return cache.emplace(key, factory->get_default_participant_qos()).first->second;
}

// The QoS a participant starts from: the profile file's, or without one Fast DDS's built-in
// defaults with UDP only (as deploy/dds/localhost.xml: its built-in shared memory often left a
// process killed with SIGKILL and restarted deaf to its topics).
dds::DomainParticipantQos base_qos(const std::string& profile_file) {
  std::lock_guard lock(g_profile_mutex);
  const std::string& fastrtps = fastrtps_profile_file();
  dds::DomainParticipantFactory::get_instance()->load_profiles();  // the library's file, once
  if (!profile_file.empty()) return profile_qos(profile_file, "--dds-profile");
  if (const char* v = std::getenv("FASTDDS_DEFAULT_PROFILES_FILE"); v && *v)
    return profile_qos(v, "FASTDDS_DEFAULT_PROFILES_FILE");
  if (!fastrtps.empty()) return profile_qos(fastrtps, "FASTRTPS_DEFAULT_PROFILES_FILE");
  dds::DomainParticipantQos qos;
  qos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->sendBufferSize = udp->receiveBufferSize = kSocketBufferBytes;
  qos.transport().user_transports.push_back(udp);
  return qos;
}

}  // namespace

std::string socket_buffer_warning() {
  std::string low;
  for (const char* name : {"rmem_max", "wmem_max"}) {
    std::ifstream in(std::string("/proc/sys/net/core/") + name);
    long value = 0;
    if (in >> value && value < kSocketBufferBytes)
      low += std::string(low.empty() ? "" : ", ") + "net.core." + name + " is " +
             std::to_string(value) + " bytes";
  }
  if (low.empty()) return "";
  return low + ": UDP socket buffers are capped below " + std::to_string(kSocketBufferBytes) +
         " bytes, so camera frames may overflow them and wait for a resend (raise them with "
         "sysctl -w net.core.rmem_max=" +
         std::to_string(kSocketBufferBytes) +
         " net.core.wmem_max=" + std::to_string(kSocketBufferBytes) + ")";
}

// The readers the domain's discovery announced, with the table each reads: the parameter of
// its guard filter (guarded_topic), "" for a reader of every table.
// And, under DDS Security, the identity each participant authenticated as (identity.h).
struct Participant::Discovery : dds::DomainParticipantListener {
  mutable std::mutex mutex;
  struct Seen {
    std::string topic, table;
  };
  std::map<eprosima::fastrtps::rtps::GUID_t, Seen> readers;
  std::map<GuidPrefix, Identity> identities;  // by participant

  static GuidPrefix prefix_of(const eprosima::fastrtps::rtps::GUID_t& guid) {
    GuidPrefix p;
    std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), p.begin());
    return p;
  }

  // Fast DDS calls this for a secured participant when its discovery data arrives, before the
  // handshake, so before any endpoint of it can match ours; a changed announcement comes here
  // again, and is taken only if its subject still hashes to the GUID.
  void on_participant_discovery(
      dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    const GuidPrefix prefix = prefix_of(info.info.m_guid);
    std::lock_guard lock(mutex);
    if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT) {
      identities.erase(prefix);
      return;
    }
    std::string subject;
    for (const auto& property : info.info.identity_token_.properties())
      if (property.name() == "dds.cert.sn") subject = property.value();
    if (subject_matches_guid(subject, prefix))
      identities[prefix] = identity_of_subject(subject);
    else
      identities.erase(prefix);
  }

  void on_subscriber_discovery(dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS;
    std::lock_guard lock(mutex);
    const auto& r = info.info;
    if (info.status == Status::REMOVED_READER) {
      readers.erase(r.guid());
      return;
    }
    Seen seen{r.topicName().to_string(), ""};
    const auto& filter = r.content_filter();
    if (filter.filter_class_name == kGuardFilterClass && !filter.expression_parameters.empty())
      seen.table = filter.expression_parameters[0].to_string();
    readers[r.guid()] = std::move(seen);
  }
};

// DDS Security from FOOS_SECURITY_DIR (deploy/security/make-certs.sh): the participant's
// identity is its name. Unset: unsecured, said once per process on stderr.
// Returns the identity, unknown when unsecured.
static Identity secure(dds::DomainParticipantQos& qos, const std::string& name) {
  const char* dir = std::getenv("FOOS_SECURITY_DIR");
  if (dir == nullptr || *dir == '\0') {
    static std::once_flag said;
    std::call_once(said, [&] {
      std::cerr << name
                << ": UNSECURED: any participant on this DDS domain can read and write every "
                   "topic (set FOOS_SECURITY_DIR to run secured: docs/threat-model.md)"
                << std::endl;
    });
    return {};
  }
  const std::filesystem::path root = std::filesystem::absolute(dir);
  const std::filesystem::path mine = root / name;
  for (const std::filesystem::path& f :
       {root / "ca.pem", root / "governance.p7s", mine / "cert.pem", mine / "key.pem",
        mine / "permissions.p7s"})
    if (!std::filesystem::exists(f))
      throw std::runtime_error("FOOS_SECURITY_DIR=" + root.string() + ": no " + f.string() +
                               " for the identity '" + name +
                               "' (deploy/security/make-certs.sh makes them)");
  auto& props = qos.properties().properties();
  auto set = [&](const std::string& k, const std::filesystem::path& v) {
    props.emplace_back(k, "file://" + v.string());
  };
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", root / "ca.pem");
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", mine / "cert.pem");
  set("dds.sec.auth.builtin.PKI-DH.private_key", mine / "key.pem");
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", root / "ca.pem");
  set("dds.sec.access.builtin.Access-Permissions.governance", root / "governance.p7s");
  set("dds.sec.access.builtin.Access-Permissions.permissions", mine / "permissions.p7s");
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  // The certificate must be of this participant's name: its CN is the agent id it speaks for.
  Identity me = identity_of_subject(certificate_subject((mine / "cert.pem").string()));
  if (me.name != name)
    throw std::runtime_error("FOOS_SECURITY_DIR=" + root.string() + ": " +
                             (mine / "cert.pem").string() + " is the certificate of '" + me.name +
                             "', not of '" + name + "'");
  return me;
}

Participant::Participant(const std::string& name, const std::string& profile_file) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  int domain = 0;
  if (const char* d = std::getenv("FOOS_DOMAIN")) domain = std::atoi(d);
  dds::DomainParticipantQos qos = base_qos(profile_file);
  qos.name(name);
  const Identity me = secure(qos, name);
  secured_ = me.known();
  // A participant killed without a goodbye stays matched until its lease runs out, and a
  // reliable keep-all writer (table_state) keeps every sample it has not acknowledged: with
  // Fast DDS's 20 s lease the dead reader filled the table state's history at lockstep speed and
  // every write then blocked, stalling the match until the lease ran out
  // (tests/services/test_match.cpp). Ours is kLeaseS, announced every second; a profile may set
  // either (a value equal to Fast DDS's default counts as unset), and the announcement stays
  // below the lease, as Fast DDS requires.
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  const dds::DomainParticipantQos library_qos;
  const auto& library = library_qos.wire_protocol().builtin.discovery_config;
  if (discovery.leaseDuration == library.leaseDuration)
    discovery.leaseDuration = eprosima::fastrtps::Duration_t(kLeaseS, 0);
  if (discovery.leaseDuration_announcementperiod == library.leaseDuration_announcementperiod)
    discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(1, 0);
  if (!(discovery.leaseDuration_announcementperiod < discovery.leaseDuration))
    discovery.leaseDuration_announcementperiod =
        eprosima::fastrtps::Duration_t(discovery.leaseDuration.to_ns() * 1e-9 / 3);
  discovery_ = std::make_unique<Discovery>();
  participant_ =
      factory->create_participant(domain, qos, discovery_.get(), dds::StatusMask::none());
  if (!participant_)
    throw std::runtime_error("cannot create the DDS participant (domain " + std::to_string(domain) +
                             ")");
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (participant_->register_content_filter_factory(kGuardFilterClass, &guards_) !=
      ReturnCode_t::RETCODE_OK)
    throw std::runtime_error(name + ": cannot register the readers' guard filter");
  if (secured_) {
    // Its own samples (a process reading what it writes) come from the identity it loaded.
    std::lock_guard lock(discovery_->mutex);
    discovery_->identities[Discovery::prefix_of(participant_->guid())] = me;
  }
}

Identity Participant::identity_of(const eprosima::fastrtps::rtps::GUID_t& writer) const {
  std::lock_guard lock(discovery_->mutex);
  const auto it = discovery_->identities.find(Discovery::prefix_of(writer));
  return it == discovery_->identities.end() ? Identity{} : it->second;
}

int Participant::readers_of(const std::string& topic, const std::string& table_id) const {
  std::lock_guard lock(discovery_->mutex);
  int n = 0;
  for (const auto& [guid, seen] : discovery_->readers)
    n += seen.topic == topic && (seen.table.empty() || seen.table == table_id);
  return n;
}

dds::ContentFilteredTopic* Participant::guarded_topic(dds::Topic* topic, GuardFilter* guard,
                                                      const std::string& table_id) {
  std::lock_guard lock(mutex_);
  const std::string id = guards_.add(guard);
  // The expression names the reader's guard, its parameter the table it reads (announced in
  // discovery); the filtered topic's name is this process's own.
  dds::ContentFilteredTopic* t = participant_->create_contentfilteredtopic(
      topic->get_name() + "/" + id, topic, id,
      table_id.empty() ? std::vector<std::string>{} : std::vector<std::string>{table_id},
      kGuardFilterClass);
  if (!t) {
    guards_.remove(id);
    throw std::runtime_error("cannot create the guarded view of " + topic->get_name());
  }
  guard_ids_[t] = id;
  return t;
}

void Participant::remove_guarded_topic(dds::ContentFilteredTopic* guarded) {
  std::lock_guard lock(mutex_);
  participant_->delete_contentfilteredtopic(guarded);
  if (const auto it = guard_ids_.find(guarded); it != guard_ids_.end()) {
    guards_.remove(it->second);
    guard_ids_.erase(it);
  }
}

Participant::~Participant() {
  // Writers and readers are deleted by their owners first; then the rest, in order.
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace foos::bus
