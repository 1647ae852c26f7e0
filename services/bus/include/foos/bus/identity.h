// Who wrote a sample, under DDS Security: the certificate subject a participant authenticated
// with, bound to its GUID. PKI-DH (the builtin authentication) makes a secured participant's
// GUID prefix from its certificate: bit 0 set, then the first 47 bits of the SHA-256 of the
// certificate's subject name (DER); the handshake refuses a participant whose announced GUID
// does not carry its certificate's hash, and every RTPS message is signed with the keys of that
// handshake (docs/threat-model.md). A participant announces its subject in discovery (the
// identity token's "dds.cert.sn"); the bus takes it only when its hash is the one the GUID
// carries, so a subject is never taken on the announcer's word alone (docs/spec.md 4.2).
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace foos::bus {

using GuidPrefix = std::array<uint8_t, 12>;

// True when `subject` (OpenSSL's one-line form, "/C=XX/O=Foos/CN=foos-sim", as the identity
// token carries it) hashes to the 47 bits PKI-DH put at the start of `prefix`. False for a
// subject that does not parse.
bool subject_matches_guid(const std::string& subject, const GuidPrefix& prefix);

// Who a secured participant is, from its certificate's subject: the common name (CN), which
// is its participant name and so its agent id, and the organisational unit (OU), its role
// (table, control, player, referee, observer, sensor, recorder, ...:
// deploy/security/make-certs.sh). Empty fields when unsecured or unknown.
struct Identity {
  std::string name, role;
  bool known() const { return !name.empty(); }
};

// The identity a one-line subject names ("" fields it lacks).
Identity identity_of_subject(const std::string& subject);

// The one-line subject of the first certificate in a PEM file; throws std::runtime_error
// naming the file when it cannot be read.
std::string certificate_subject(const std::string& pem_file);

}  // namespace foos::bus
