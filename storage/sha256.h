// SHA-256 (OpenSSL EVP) of byte ranges, as lowercase hex. Used for checkpoint payloads, parameter
// fingerprints and configuration hashes.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace up::storage {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void update(const void* data, size_t bytes);
  void update(std::string_view text) { update(text.data(), text.size()); }
  std::string hex_digest();  // finishes the hash; the object may not be updated afterwards

 private:
  void* context_;  // EVP_MD_CTX*
};

std::string sha256_hex(const void* data, size_t bytes);
inline std::string sha256_hex(std::string_view text) { return sha256_hex(text.data(), text.size()); }

}  // namespace up::storage
