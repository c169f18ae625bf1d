// A Scene as one GameFormer-Planner .npz ({map_name}_{token}.npz): keys map_name, token (0-d
// strings) and the seven tensors of core/data/scene.h. Reading accepts float32 or float64 tensors
// (numeric dtypes are converted), checks every key's shape and finiteness, and names the file and
// key in every error; map_name and token are optional on read (training never uses them).
#pragma once

#include "core/data/scene.h"
#include "storage/npz.h"

#include <filesystem>

namespace up::storage {

NpzArchive scene_to_npz(const Scene& scene);
Scene scene_from_npz(const NpzArchive& archive);

Scene read_scene_npz(const std::filesystem::path& path);
void write_scene_npz(const std::filesystem::path& path, const Scene& scene,
                     ZipCompression compression = ZipCompression::kStored);

}  // namespace up::storage
