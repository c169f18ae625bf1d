#include "phases/config_file.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <stdexcept>

namespace up::phases {
namespace {

std::string location(const std::string& path, const YAML::Node& node) {
  return path + ":" + std::to_string(node.Mark().line + 1);
}

// A YAML sequence of scalars as the "[a, b]" text the list keys parse.
std::string sequence_text(const YAML::Node& node, const std::string& where, const std::string& key) {
  std::string text = "[";
  for (size_t i = 0; i < node.size(); ++i) {
    if (!node[i].IsScalar())
      throw std::invalid_argument(where + ": key '" + key + "': list items must be plain values");
    text += (i ? ", " : "") + node[i].Scalar();
  }
  return text + "]";
}

void apply_node(RunConfig& config, const YAML::Node& node, const std::string& prefix, const std::string& path) {
  for (const auto& entry : node) {
    if (!entry.first.IsScalar())
      throw std::invalid_argument(location(path, entry.first) + ": keys must be plain names");
    const std::string key = prefix.empty() ? entry.first.Scalar() : prefix + "." + entry.first.Scalar();
    const YAML::Node& value = entry.second;
    const std::string where = location(path, entry.first);
    const ConfigField* field = find_config_field(key);
    if (value.IsMap() && !field) {
      apply_node(config, value, key, path);
    } else if (value.IsSequence()) {
      if (field && !field->is_list)
        throw std::invalid_argument(where + ": key '" + key + "': expected a single value, got a list");
      set_config_value(config, key, sequence_text(value, where, key), where);
    } else if (value.IsScalar()) {
      if (field && field->is_list)
        throw std::invalid_argument(where + ": key '" + key + "': expected a list [a, b, ...]");
      set_config_value(config, key, value.Scalar(), where);
    } else if (value.IsNull()) {
      throw std::invalid_argument(where + ": key '" + key + "' has no value");
    } else {
      throw std::invalid_argument(where + ": key '" + key + "': expected a single value, got a mapping");
    }
  }
}

}  // namespace

RunConfig load_run_config(const std::string& path, const std::vector<std::string>& overrides) {
  RunConfig config;
  if (!path.empty()) {
    if (!std::filesystem::is_regular_file(path)) throw std::invalid_argument(path + ": no such configuration file");
    YAML::Node root;
    try {
      root = YAML::LoadFile(path);
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
    }
    if (!root.IsNull()) {
      if (!root.IsMap()) throw std::invalid_argument(path + ": the top level must be a mapping of keys");
      apply_node(config, root, "", path);
    }
  }
  for (const std::string& assignment : overrides) apply_override(config, assignment);
  validate_config(config);
  return config;
}

}  // namespace up::phases
