// Writes TFRecord framing (the inverse of tfrecord_reader.h): length, masked CRC-32C of the
// length, data, masked CRC-32C of the data. Used to make test inputs and fuzzing seeds.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace up::storage {

std::string frame_tfrecord(std::span<const uint8_t> data);  // one framed record

}  // namespace up::storage
