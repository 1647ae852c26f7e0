#include "foos/bus/identity.h"

#include <openssl/evp.h>
#include <openssl/objects.h>
#include <openssl/pem.h>
#include <openssl/sha.h>
#include <openssl/x509.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

namespace foos::bus {

namespace {

// "/C=XX/O=Foos/CN=foos-sim" -> {{"C","XX"},{"O","Foos"},{"CN","foos-sim"}}; empty when not of
// that form. A value may not hold '/' (none of ours does; X509_NAME_oneline escapes nothing).
std::vector<std::pair<std::string, std::string>> components(const std::string& subject) {
  std::vector<std::pair<std::string, std::string>> out;
  if (subject.empty() || subject[0] != '/') return {};
  size_t at = 1;
  while (at <= subject.size()) {
    const size_t end = std::min(subject.find('/', at), subject.size());
    const std::string part = subject.substr(at, end - at);
    const size_t eq = part.find('=');
    if (eq == std::string::npos || eq == 0) return {};
    out.emplace_back(part.substr(0, eq), part.substr(eq + 1));
    at = end + 1;
  }
  return out;
}

}  // namespace

bool subject_matches_guid(const std::string& subject, const GuidPrefix& prefix) {
  const auto parts = components(subject);
  if (parts.empty()) return false;
  std::unique_ptr<X509_NAME, decltype(&X509_NAME_free)> name(X509_NAME_new(), X509_NAME_free);
  if (!name) return false;
  for (const auto& [key, value] : parts)
    if (X509_NAME_add_entry_by_txt(name.get(), key.c_str(), MBSTRING_UTF8,
                                   reinterpret_cast<const unsigned char*>(value.data()),
                                   static_cast<int>(value.size()), -1, 0) != 1)
      return false;
  unsigned char md[SHA256_DIGEST_LENGTH];
  unsigned int length = 0;
  if (X509_NAME_digest(name.get(), EVP_sha256(), md, &length) != 1 ||
      length != SHA256_DIGEST_LENGTH)
    return false;
  // PKI-DH: prefix bit 0 is 1, bits 1..47 are the digest's bits 0..46.
  if ((prefix[0] & 0x80) == 0) return false;
  md[5] &= 0xFE;
  for (int i = 0; i < 6; ++i) {
    const uint8_t bits = static_cast<uint8_t>((prefix[i] << 1) | (i < 5 ? prefix[i + 1] >> 7 : 0));
    if (bits != md[i]) return false;
  }
  return true;
}

Identity identity_of_subject(const std::string& subject) {
  Identity id;
  for (const auto& [key, value] : components(subject)) {
    if (key == "CN") id.name = value;
    if (key == "OU") id.role = value;
  }
  return id;
}

std::string certificate_subject(const std::string& pem_file) {
  std::unique_ptr<FILE, decltype(&std::fclose)> f(std::fopen(pem_file.c_str(), "r"), std::fclose);
  if (!f) throw std::runtime_error("cannot open the certificate " + pem_file);
  std::unique_ptr<X509, decltype(&X509_free)> cert(
      PEM_read_X509(f.get(), nullptr, nullptr, nullptr), X509_free);
  if (!cert) throw std::runtime_error(pem_file + " holds no PEM certificate");
  char* line = X509_NAME_oneline(X509_get_subject_name(cert.get()), nullptr, 0);
  if (!line) throw std::runtime_error(pem_file + ": its subject does not print");
  std::string subject(line);
  OPENSSL_free(line);
  return subject;
}

}  // namespace foos::bus
