// SHA-256 (OpenSSL EVP) of byte ranges, as 32 bytes or lowercase hex. Used for the payloads of
// framed files (checkpoints, dictionary files), parameter fingerprints and configuration hashes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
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
  // Each finishes the hash; the object may not be updated afterwards.
  std::array<uint8_t, 32> digest();
  std::string hex_digest();

 private:
  void* context_;  // EVP_MD_CTX*
};

std::array<uint8_t, 32> sha256_digest(const void* data, size_t bytes);
inline std::array<uint8_t, 32> sha256_digest(std::string_view bytes) {
  return sha256_digest(bytes.data(), bytes.size());
}
std::string sha256_hex(const void* data, size_t bytes);
inline std::string sha256_hex(std::string_view text) { return sha256_hex(text.data(), text.size()); }

}  // namespace up::storage
