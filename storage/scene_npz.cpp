#include "storage/scene_npz.h"

namespace up::storage {

NpzArchive scene_to_npz(const Scene& scene) {
  validate_scene(scene, "scene_to_npz: " + scene.token);
  NpzArchive archive;
  archive.add("map_name", npy_from_string(scene.map_name));
  archive.add("token", npy_from_string(scene.token));
  for (const SceneTensorField& f : scene_tensor_fields())
    archive.add(std::string(f.key), npy_from_tensor(scene.*f.in_scene));
  return archive;
}

Scene scene_from_npz(const NpzArchive& archive) {
  Scene scene;
  if (archive.contains("map_name")) scene.map_name = archive.text("map_name");
  if (archive.contains("token")) scene.token = archive.text("token");
  for (const SceneTensorField& f : scene_tensor_fields()) scene.*f.in_scene = archive.tensor(f.key, f.sample_shape);
  return scene;
}

Scene read_scene_npz(const std::filesystem::path& path) { return scene_from_npz(read_npz(path)); }

void write_scene_npz(const std::filesystem::path& path, const Scene& scene, ZipCompression compression) {
  write_npz(path, scene_to_npz(scene), compression);
}

}  // namespace up::storage
