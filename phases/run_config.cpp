#include "phases/run_config.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace up::phases {
namespace {

std::string_view trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  return text;
}

int64_t parse_int(std::string_view text, int64_t low, int64_t high) {
  text = trim(text);
  int64_t value = 0;
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size())
    throw std::invalid_argument("expected an integer, got '" + std::string(text) + "'");
  if (value < low || value > high)
    throw std::invalid_argument("expected an integer in [" + std::to_string(low) + ", " + std::to_string(high) +
                                "], got " + std::to_string(value));
  return value;
}

double parse_real(std::string_view text, double low, double high) {
  const std::string copy(trim(text));
  char* end = nullptr;
  const double value = std::strtod(copy.c_str(), &end);
  if (copy.empty() || end != copy.c_str() + copy.size() || !std::isfinite(value))
    throw std::invalid_argument("expected a finite number, got '" + copy + "'");
  if (value < low || value > high) {
    std::ostringstream message;
    message << "expected a number in [" << low << ", " << high << "], got " << copy;
    throw std::invalid_argument(message.str());
  }
  return value;
}

bool parse_bool(std::string_view text) {
  text = trim(text);
  if (text == "true" || text == "True" || text == "on" || text == "yes") return true;
  if (text == "false" || text == "False" || text == "off" || text == "no") return false;
  throw std::invalid_argument("expected true or false, got '" + std::string(text) + "'");
}

// "[a, b, c]" (or "a, b, c", or "[]") -> {"a", "b", "c"}
std::vector<std::string_view> split_list(std::string_view text) {
  text = trim(text);
  if (!text.empty() && text.front() == '[') {
    if (text.back() != ']') throw std::invalid_argument("expected a list [a, b, ...], got '" + std::string(text) + "'");
    text = trim(text.substr(1, text.size() - 2));
  }
  std::vector<std::string_view> items;
  while (!text.empty()) {
    const size_t comma = text.find(',');
    items.push_back(trim(text.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return items;
}

// The shortest text that reads back as exactly `value`.
std::string format_real(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

template <typename List>
std::string format_list(const List& values) {
  std::string text = "[";
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) text += ", ";
    if constexpr (std::is_floating_point_v<typename List::value_type>) text += format_real(values[i]);
    else text += std::to_string(values[i]);
  }
  return text + "]";
}

// Field builders: `member` picks the field out of a RunConfig.
template <typename Member>
ConfigField int_field(std::string key, std::string description, Member member, int64_t low,
                      int64_t high = std::numeric_limits<int32_t>::max()) {
  return {std::move(key), std::move(description),
          [=](RunConfig& c, std::string_view t) { member(c) = parse_int(t, low, high); },
          [=](const RunConfig& c) { return std::to_string(member(c)); }};
}

template <typename Member>
ConfigField real_field(std::string key, std::string description, Member member, double low, double high) {
  return {std::move(key), std::move(description),
          [=](RunConfig& c, std::string_view t) { member(c) = parse_real(t, low, high); },
          [=](const RunConfig& c) { return format_real(member(c)); }};
}

template <typename Member>
ConfigField bool_field(std::string key, std::string description, Member member) {
  return {std::move(key), std::move(description), [=](RunConfig& c, std::string_view t) { member(c) = parse_bool(t); },
          [=](const RunConfig& c) { return std::string(member(c) ? "true" : "false"); }};
}

template <typename Member>
ConfigField string_field(std::string key, std::string description, Member member) {
  return {std::move(key), std::move(description),
          [=](RunConfig& c, std::string_view t) {
            if (trim(t).empty()) throw std::invalid_argument("expected a non-empty string");
            member(c) = std::string(trim(t));
          },
          [=](const RunConfig& c) { return member(c); }};
}

template <typename Member>
ConfigField int_list_field(std::string key, std::string description, Member member) {
  ConfigField field{std::move(key), std::move(description),
                    [=](RunConfig& c, std::string_view t) {
                      std::vector<int64_t> values;
                      for (std::string_view item : split_list(t)) values.push_back(parse_int(item, 0, 1 << 20));
                      member(c) = std::move(values);
                    },
                    [=](const RunConfig& c) { return format_list(member(c)); }};
  field.is_list = true;
  return field;
}

template <typename Member>
ConfigField real_list_field(std::string key, std::string description, Member member, double low, double high) {
  ConfigField field{std::move(key), std::move(description),
                    [=](RunConfig& c, std::string_view t) {
                      std::vector<double> values;
                      for (std::string_view item : split_list(t)) values.push_back(parse_real(item, low, high));
                      member(c) = std::move(values);
                    },
                    [=](const RunConfig& c) { return format_list(member(c)); }};
  field.is_list = true;
  return field;
}

// The keys of one phase schedule under `prefix` ("gftm", "main", "hftdn").
void add_schedule_fields(std::vector<ConfigField>& fields, const std::string& prefix,
                         PhaseSchedule RunConfig::*schedule) {
  auto of = [schedule](auto& c) -> auto& { return c.*schedule; };
  fields.push_back(int_field(
      prefix + ".epochs", "training epochs", [=](auto& c) -> auto& { return of(c).epochs; }, 0, 100000));
  fields.push_back(int_field(
      prefix + ".batch_size",
      "global batch size (split over ranks)", [=](auto& c) -> auto& { return of(c).batch_size; }, 1, 1 << 20));
  fields.push_back(real_field(
      prefix + ".lr", "AdamW learning rate", [=](auto& c) -> auto& { return of(c).lr; }, 0.0, 10.0));
  fields.push_back(real_field(
      prefix + ".weight_decay", "AdamW decoupled weight decay", [=](auto& c) -> auto& { return of(c).weight_decay; },
      0.0, 10.0));
  fields.push_back(int_list_field(
      prefix + ".lr_milestones",
      "MultiStepLR epochs (increasing)", [=](auto& c) -> auto& { return of(c).lr_milestones; }));
  fields.push_back(real_field(
      prefix + ".lr_gamma", "MultiStepLR factor", [=](auto& c) -> auto& { return of(c).lr_gamma; }, 0.0, 1.0));
  fields.push_back(real_field(
      prefix + ".grad_clip", "max gradient L2 norm (0 = off)", [=](auto& c) -> auto& { return of(c).grad_clip; }, 0.0,
      1e6));
}

std::vector<ConfigField> build_fields() {
  std::vector<ConfigField> f;
  f.push_back(string_field(
      "run_dir", "directory of checkpoints, metrics and logs", [](auto& c) -> auto& { return c.run_dir; }));
  f.push_back({"seed", "seed of every random stream of the run",
               [](RunConfig& c, std::string_view t) {
                 c.seed = static_cast<uint64_t>(parse_int(t, 0, std::numeric_limits<int64_t>::max()));
               },
               [](const RunConfig& c) { return std::to_string(c.seed); }});
  f.push_back(string_field(
      "data.dir", "data directory (scenes, pairs)", [](auto& c) -> auto& { return c.data.dir; }));
  f.push_back(bool_field(
      "data.generate_when_absent", "generate synthetic data when data.dir has none",
      [](auto& c) -> auto& { return c.data.generate_when_absent; }));
  f.push_back(int_field(
      "data.train_scenes", "synthetic training scenes", [](auto& c) -> auto& { return c.data.train_scenes; }, 1,
      1 << 30));
  f.push_back(int_field(
      "data.heldout_scenes", "synthetic held-out scenes", [](auto& c) -> auto& { return c.data.heldout_scenes; }, 1,
      1 << 30));
  f.push_back(int_field(
      "data.pairs", "synthetic auxiliary trajectory pairs", [](auto& c) -> auto& { return c.data.pairs; }, 1, 1 << 30));
  f.push_back(int_field(
      "data.heldout_pairs", "held-out auxiliary pairs", [](auto& c) -> auto& { return c.data.heldout_pairs; }, 1,
      1 << 30));
  f.push_back(int_field(
      "model.d_model", "main network width", [](auto& c) -> auto& { return c.model.d_model; }, 1, 4096));
  f.push_back(int_field(
      "model.heads", "attention heads", [](auto& c) -> auto& { return c.model.heads; }, 1, 256));
  f.push_back(int_field(
      "model.encoder_layers", "encoder layers", [](auto& c) -> auto& { return c.model.encoder_layers; }, 1, 64));
  f.push_back(int_field(
      "model.ffn_dim", "feed-forward width", [](auto& c) -> auto& { return c.model.ffn_dim; }, 1, 65536));
  f.push_back(real_field(
      "model.dropout", "dropout probability", [](auto& c) -> auto& { return c.model.dropout; }, 0.0, 0.99));
  f.push_back(int_field(
      "model.modes", "prediction modes per agent", [](auto& c) -> auto& { return c.model.modes; }, 1, 64));
  f.push_back(int_field(
      "model.decoder_levels", "interaction levels above level 0",
      [](auto& c) -> auto& { return c.model.decoder_levels; }, 0, 8));
  f.push_back(bool_field(
      "ablation.gftm", "use the GFTM planning prior", [](auto& c) -> auto& { return c.ablation.gftm; }));
  f.push_back(bool_field(
      "ablation.s2d", "mask the prior with S2D in phase II", [](auto& c) -> auto& { return c.ablation.s2d; }));
  f.push_back(bool_field(
      "ablation.hftdn", "build the dictionary and train HFTDN", [](auto& c) -> auto& { return c.ablation.hftdn; }));
  f.push_back(real_field(
      "s2d.threshold", "S2D mask threshold ε", [](auto& c) -> auto& { return c.s2d.threshold; }, 0.0, 1.0));
  f.push_back(int_field(
      "dictionary.clusters", "k-means clusters per bin", [](auto& c) -> auto& { return c.dictionary.clusters; }, 1,
      1024));
  f.push_back(real_list_field(
      "dictionary.bin_resolution", "bin widths r of the 5 motion features",
      [](auto& c) -> auto& { return c.dictionary.bin_resolution; }, 1e-9, 1e9));
  f.push_back(int_field(
      "retrieval.top_k", "dictionary entries retrieved per query", [](auto& c) -> auto& { return c.retrieval.top_k; },
      1, 1024));
  f.push_back(int_field(
      "retrieval.groups", "UDTGM groups (divides top_k)", [](auto& c) -> auto& { return c.retrieval.groups; }, 1,
      1024));
  f.push_back(real_field(
      "retrieval.alpha", "weight of similarity vs distance", [](auto& c) -> auto& { return c.retrieval.alpha; }, 0.0,
      1.0));
  add_schedule_fields(f, "gftm", &RunConfig::gftm);
  add_schedule_fields(f, "main", &RunConfig::main);
  add_schedule_fields(f, "hftdn", &RunConfig::hftdn);
  f.push_back(int_field(
      "checkpoint.every_steps", "steps between checkpoints (0 = phase ends only)",
      [](auto& c) -> auto& { return c.checkpoint.every_steps; }, 0, 1 << 30));
  f.push_back(int_field(
      "checkpoint.keep_last", "step checkpoints kept besides phase finals",
      [](auto& c) -> auto& { return c.checkpoint.keep_last; }, 1, 1000));
  f.push_back(int_field(
      "dist.bucket_bytes", "gradient all-reduce bucket size in bytes",
      [](auto& c) -> auto& { return c.dist.bucket_bytes; }, 4, 1 << 30));
  f.push_back(bool_field(
      "dist.overlap", "start each bucket's all-reduce during backward",
      [](auto& c) -> auto& { return c.dist.overlap; }));
  f.push_back({"dist.non_finite", "a non-finite loss or gradient on any rank: skip (the step) or stop",
               [](RunConfig& c, std::string_view t) {
                 const std::string policy(trim(t));
                 if (policy == "skip") c.dist.non_finite = dist::NonFinitePolicy::kSkipStep;
                 else if (policy == "stop") c.dist.non_finite = dist::NonFinitePolicy::kStop;
                 else throw std::invalid_argument("expected skip or stop, got '" + policy + "'");
               },
               [](const RunConfig& c) {
                 return std::string(c.dist.non_finite == dist::NonFinitePolicy::kStop ? "stop" : "skip");
               }});
  f.push_back(real_field(
      "dist.step_timeout_seconds", "watchdog: abort the job when a step takes longer (0 = off)",
      [](auto& c) -> auto& { return c.dist.step_timeout_seconds; }, 0.0, 1e7));
  f.push_back(int_field(
      "dist.checksum_every_steps", "steps between cross-rank parameter checksums (0 = off)",
      [](auto& c) -> auto& { return c.dist.checksum_every_steps; }, 0, 1 << 30));
  f.push_back(int_field(
      "logging.progress_every_steps", "steps between progress lines",
      [](auto& c) -> auto& { return c.logging.progress_every_steps; }, 1, 1 << 30));
  f.push_back({"logging.level", "trace, debug, info, warn or error",
               [](RunConfig& c, std::string_view t) {
                 const std::string level(trim(t));
                 if (level != "trace" && level != "debug" && level != "info" && level != "warn" && level != "error")
                   throw std::invalid_argument("expected trace, debug, info, warn or error, got '" + level + "'");
                 c.logging.level = level;
               },
               [](const RunConfig& c) { return c.logging.level; }});
  return f;
}

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = above;
    }
  }
  return row[b.size()];
}

bool key_is_under(std::string_view key, std::string_view prefix) {
  return key == prefix || (key.size() > prefix.size() && key.starts_with(prefix) && key[prefix.size()] == '.');
}

}  // namespace

const std::vector<ConfigField>& config_fields() {
  static const std::vector<ConfigField> fields = build_fields();
  return fields;
}

const ConfigField* find_config_field(std::string_view key) {
  for (const ConfigField& field : config_fields())
    if (field.key == key) return &field;
  return nullptr;
}

void set_config_value(RunConfig& config, std::string_view key, std::string_view text, std::string_view where) {
  const ConfigField* field = find_config_field(key);
  if (!field) {
    const ConfigField* closest = &config_fields().front();
    for (const ConfigField& candidate : config_fields())
      if (edit_distance(candidate.key, key) < edit_distance(closest->key, key)) closest = &candidate;
    throw std::invalid_argument(std::string(where) + ": unknown key '" + std::string(key) + "' (did you mean '" +
                                closest->key + "'?)");
  }
  try {
    field->parse(config, text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(where) + ": key '" + std::string(key) + "': " + e.what());
  }
}

void validate_config(const RunConfig& config) {
  auto fail = [](const std::string& key, const std::string& what) {
    throw std::invalid_argument("configuration: key '" + key + "': " + what);
  };
  if (config.model.d_model % config.model.heads != 0) fail("model.heads", "must divide model.d_model");
  if (config.retrieval.top_k % config.retrieval.groups != 0) fail("retrieval.groups", "must divide retrieval.top_k");
  if (config.dictionary.bin_resolution.size() != 5) fail("dictionary.bin_resolution", "needs exactly 5 values");
  const std::pair<const char*, const PhaseSchedule*> schedules[] = {
      {"gftm", &config.gftm}, {"main", &config.main}, {"hftdn", &config.hftdn}};
  for (const auto& [name, schedule] : schedules)
    for (size_t i = 1; i < schedule->lr_milestones.size(); ++i)
      if (schedule->lr_milestones[i] <= schedule->lr_milestones[i - 1])
        fail(std::string(name) + ".lr_milestones", "must be strictly increasing");
}

void apply_override(RunConfig& config, std::string_view assignment, std::string_view where) {
  const std::string context = std::string(where) + " '" + std::string(assignment) + "'";
  const size_t equals = assignment.find('=');
  if (equals == std::string_view::npos || equals == 0) throw std::invalid_argument(context + ": expected key=value");
  set_config_value(config, assignment.substr(0, equals), assignment.substr(equals + 1), context);
}

RunConfig run_config_from_canonical_text(std::string_view text, std::string_view where) {
  RunConfig config;
  for (int number = 1; !text.empty(); ++number) {
    const size_t end = text.find('\n');
    const std::string_view line = trim(text.substr(0, end));
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
    if (!line.empty())
      apply_override(config, line, std::string(where) + ": configuration line " + std::to_string(number));
  }
  validate_config(config);
  return config;
}

std::string canonical_config_text(const RunConfig& config) { return canonical_config_text(config, {""}); }

std::string canonical_config_text(const RunConfig& config, const std::vector<std::string>& prefixes) {
  std::string text;
  for (const ConfigField& field : config_fields()) {
    const bool wanted = std::any_of(prefixes.begin(), prefixes.end(), [&](const std::string& prefix) {
      return prefix.empty() || key_is_under(field.key, prefix);
    });
    if (wanted) text += field.key + "=" + field.format(config) + "\n";
  }
  return text;
}

}  // namespace up::phases
