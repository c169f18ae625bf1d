#include "storage/crc32.h"

#include <isa-l/crc.h>

namespace up::storage {

uint32_t crc32_update(uint32_t crc, const void* data, size_t bytes) {
  return crc32_gzip_refl(crc, static_cast<const unsigned char*>(data), bytes);
}

}  // namespace up::storage
