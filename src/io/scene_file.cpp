// Reading a scene file: Boost.Program_options parses the INI text; a pre-scan of the same text,
// following the same rules, tells which line each key came from (Boost keeps no line numbers), so
// that every message can point at file:line. Values are then checked against the key table of
// scene_keys.cpp, the --set overrides applied, and missing required keys reported.
#include "wetgrain/io/scene_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <boost/program_options.hpp>

#include "wetgrain/io/bounded_read.hpp"

namespace po = boost::program_options;

namespace wetgrain {

namespace {

// One `key = value` line of the file, with the section prefix applied.
struct LocatedValue {
  std::string key;
  std::string value;
  int line = 0;
};

// Boost's config-file reader trims exactly these characters.
std::string trim_like_boost(const std::string& s) {
  const char* const whitespace = " \t\r\n";
  const std::size_t first = s.find_first_not_of(whitespace);
  if (first == std::string::npos) return "";
  const std::size_t last = s.find_last_not_of(whitespace);
  return s.substr(first, last - first + 1);
}

std::string list_sections(const std::vector<std::string>& sections) {
  std::string out;
  for (const std::string& name : sections) out += (out.empty() ? "[" : ", [") + name + "]";
  return out;
}

// The pre-scan. It applies Boost's rules (common_config_file_iterator::get in Boost 1.74): text
// from '#' on is a comment; lines are trimmed; "[name]" sets the prefix "name."; otherwise the
// line splits at its first '='. Lines Boost would reject, and sections no key lives in, are
// reported here, where the line number is known.
std::vector<LocatedValue> prescan(const std::string& content, const std::string& source) {
  const std::vector<std::string> sections = scene_sections();
  std::vector<LocatedValue> located;
  std::istringstream lines(content);
  std::string raw;
  std::string prefix;
  int number = 0;
  while (std::getline(lines, raw)) {
    ++number;
    const std::string where = source + ":" + std::to_string(number) + ": ";
    if (number == 1 && raw.compare(0, 3, "\xEF\xBB\xBF") == 0) {
      throw SceneError(where + "the file starts with a UTF-8 byte-order mark; expected plain text (save it without the BOM)");
    }
    std::string line = raw.substr(0, raw.find('#'));
    line = trim_like_boost(line);
    if (line.empty()) continue;
    if (line.front() == '[' && line.back() == ']') {
      const std::string name = line.substr(1, line.size() - 2);
      if (std::find(sections.begin(), sections.end(), name) == sections.end()) {
        const std::string guess = closest_scene_section(name);
        const std::string hint = guess.empty() ? "" : "did you mean [" + guess + "]? ";
        throw SceneError(where + "unknown section " + line + "; " + hint + "expected one of " +
                         list_sections(sections));
      }
      prefix = name + ".";
      continue;
    }
    const std::size_t equals = line.find('=');
    if (equals == std::string::npos) {
      throw SceneError(where + "'" + line + "' is neither a key = value line nor a [section]; expected key = value");
    }
    const std::string name = trim_like_boost(line.substr(0, equals));
    if (name.empty()) throw SceneError(where + "'" + line + "' has no key; expected key = value");
    located.push_back({prefix + name, trim_like_boost(line.substr(equals + 1)), number});
  }
  return located;
}

po::options_description boost_description() {
  po::options_description description("scene keys");
  for (const SceneKey& key : scene_keys()) {
    po::typed_value<std::string>* value = po::value<std::string>();
    if (key.repeatable) value->composing();
    description.add_options()(key.name.c_str(), value, key.doc.c_str());
  }
  return description;
}

std::string unknown_key_detail(const std::string& name) {
  std::string detail = "unknown key; ";
  const std::string guess = closest_scene_key(name);
  if (!guess.empty()) {
    detail += "did you mean " + guess + "? ";
    if (guess.find('.') == std::string::npos && name.find('.') != std::string::npos) {
      detail += "(top-level keys go before the first [section]) ";
    }
  }
  return detail + "expected a key listed by 'wetgrain run --help-keys' (docs/scene_keys.md)";
}

std::string value_message(const std::string& where, const std::string& key, const std::string& value,
                          const std::string& detail) {
  return where + ": " + key + " = '" + value + "': " + detail;
}

std::string missing_key_expectation(const SceneKey& key) {
  switch (key.kind) {
    case SceneKey::Kind::choice: {
      std::string choices;
      for (const std::string& choice : key.choices) choices += (choices.empty() ? "" : ", ") + choice;
      return "one of " + choices;
    }
    case SceneKey::Kind::path_segment: return "at least one segment, e.g. " + key.name + " = ramp 2ms p=10kPa";
    default: return key.name + " = VALUE";
  }
}

std::string pad(const std::string& text, std::size_t width) {
  return text.size() >= width ? text + " " : text + std::string(width - text.size(), ' ');
}

}  // namespace

Scene Scene::load(const std::string& path, const std::vector<std::string>& overrides) {
  std::string content;
  try {
    content = io::read_bounded_file(path, max_scene_bytes, "scene file");
  } catch (const io::InputFileError& e) {
    throw SceneError(e.what());
  }
  return parse(content, path, overrides);
}

Scene Scene::parse(const std::string& content, const std::string& path, const std::vector<std::string>& overrides) {
  if (const std::size_t at = io::find_control_character(content); at != std::string::npos) {
    const int line = 1 + static_cast<int>(std::count(content.begin(), content.begin() + static_cast<long>(at), '\n'));
    const std::size_t line_start = content.rfind('\n', at) == std::string::npos ? 0 : content.rfind('\n', at) + 1;
    const std::string before = content.substr(line_start, at - line_start);
    const std::size_t equals = before.find('=');
    const std::string key = equals == std::string::npos ? "" : trim_like_boost(before.substr(0, equals)) + ": ";
    throw SceneError(path + ":" + std::to_string(line) + ": " + key + io::describe_byte(static_cast<unsigned char>(content[at])) +
                     " in the text; expected plain text (tabs and line breaks only)");
  }

  const std::vector<LocatedValue> located = prescan(content, path);

  // Unregistered keys are allowed through so that they are reported below with a line number and
  // a suggestion rather than as Boost's bare "unrecognised option".
  po::parsed_options parsed(nullptr);
  try {
    std::istringstream stream(content);
    parsed = po::parse_config_file(stream, boost_description(), true);
  } catch (const po::error& e) {
    throw SceneError(path + ": " + e.what());
  }
  if (parsed.options.size() != located.size()) {
    throw std::logic_error("scene reader: the line pre-scan found " + std::to_string(located.size()) +
                           " keys in " + path + " but Boost found " + std::to_string(parsed.options.size()));
  }

  Scene scene;
  scene.source_path_ = path;
  scene.overrides_ = overrides;
  scene.scene_directory_ = std::filesystem::absolute(path).parent_path().string();
  for (const SceneKey& key : scene_keys()) {
    Entry entry;
    entry.key = &key;
    scene.entries_.push_back(entry);
  }
  auto entry_of = [&scene](const std::string& name) -> Entry* {
    for (Entry& entry : scene.entries_) {
      if (entry.key->name == name) return &entry;
    }
    return nullptr;
  };

  std::map<std::string, int> first_line;
  for (std::size_t i = 0; i < located.size(); ++i) {
    const LocatedValue& item = located[i];
    const po::option& option = parsed.options[i];
    if (option.string_key != item.key || option.value.size() != 1 || option.value[0] != item.value) {
      throw std::logic_error("scene reader: the line pre-scan of " + path + ":" + std::to_string(item.line) +
                             " read '" + item.key + "' where Boost read '" + option.string_key + "'");
    }
    const std::string where = path + ":" + std::to_string(item.line);
    Entry* entry = option.unregistered ? nullptr : entry_of(item.key);
    if (entry == nullptr) throw SceneError(value_message(where, item.key, item.value, unknown_key_detail(item.key)));
    const auto [previous, first] = first_line.emplace(item.key, item.line);
    if (!first && !entry->key->repeatable) {
      throw SceneError(value_message(where, item.key, item.value,
                                     "duplicate key, already set on line " + std::to_string(previous->second) +
                                         "; expected each key once (only path.segment may repeat)"));
    }
    const std::string problem = check_scene_value(*entry->key, item.value);
    if (!problem.empty()) throw SceneError(value_message(where, item.key, item.value, problem));
    entry->values.push_back(item.value);
    entry->origins.push_back(where);
    entry->is_default = false;
  }

  std::map<std::string, std::string> overridden;  // key -> first value given by --set
  for (const std::string& override_text : overrides) {
    const std::size_t equals = override_text.find('=');
    const std::string name = trim_like_boost(override_text.substr(0, equals));
    if (equals == std::string::npos || name.empty()) {
      throw SceneError("--set '" + override_text + "': expected key=value, e.g. --set water.mode=dry");
    }
    const std::string value = trim_like_boost(override_text.substr(equals + 1));
    Entry* entry = entry_of(name);
    if (entry == nullptr) throw SceneError(value_message("--set", name, value, unknown_key_detail(name)));
    if (const std::size_t at = io::find_control_character(override_text); at != std::string::npos) {
      throw SceneError(value_message("--set", name, value,
                                     io::describe_byte(static_cast<unsigned char>(override_text[at])) +
                                         " in the value; expected plain text"));
    }
    if (value.find_first_of("#\n\r") != std::string::npos) {
      throw SceneError(value_message("--set", name, value,
                                     "contains '#' or a line break, which a scene file cannot hold; "
                                     "expected a one-line value without '#'"));
    }
    const auto [previous, first] = overridden.emplace(name, value);
    if (!first && !entry->key->repeatable) {
      throw SceneError(value_message("--set", name, value,
                                     "given twice on the command line (first '" + previous->second +
                                         "'); expected each key once"));
    }
    const std::string problem = check_scene_value(*entry->key, value);
    if (!problem.empty()) throw SceneError(value_message("--set", name, value, problem));
    if (first) {
      entry->values.clear();
      entry->origins.clear();
    }
    entry->values.push_back(value);
    entry->origins.push_back("--set");
    entry->is_default = false;
  }

  for (Entry& entry : scene.entries_) {
    if (!entry.values.empty()) continue;
    if (entry.key->required) {
      throw SceneError(path + ": missing required key " + entry.key->name + " (expected " +
                       missing_key_expectation(*entry.key) + "): " + entry.key->doc);
    }
    // A repeatable key without a default simply has no values.
    if (!entry.key->repeatable) {
      entry.values.push_back(entry.key->default_value);
      entry.origins.push_back("default");
    }
  }
  return scene;
}

const Scene::Entry& Scene::entry(const std::string& key, const char* caller) const {
  for (const Entry& candidate : entries_) {
    if (candidate.key->name == key) return candidate;
  }
  throw std::logic_error(std::string("Scene::") + caller + ": no scene key '" + key + "'");
}

const SceneKey& Scene::quantity_key(const std::string& key, const char* caller) const {
  const Entry& found = entry(key, caller);
  if (found.key->kind != SceneKey::Kind::quantity) {
    throw std::logic_error(std::string("Scene::") + caller + ": '" + key + "' is not a quantity");
  }
  return *found.key;
}

double Scene::quantity(const std::string& key) const {
  const SceneKey& declared = quantity_key(key, "quantity");
  const std::string& value = entry(key, "quantity").values.front();
  if (!declared.symbol.empty() && value == declared.symbol) {
    throw std::logic_error("Scene::quantity: '" + key + "' is '" + value +
                           "', which the caller must resolve (use quantity_or)");
  }
  return units::parse_quantity(value, declared.dimension);
}

double Scene::quantity_or(const std::string& key, double symbolic_value) const {
  quantity_key(key, "quantity_or");
  return is_symbolic(key) ? symbolic_value : quantity(key);
}

long Scene::integer(const std::string& key) const {
  const Entry& found = entry(key, "integer");
  if (found.key->kind != SceneKey::Kind::integer) {
    throw std::logic_error("Scene::integer: '" + key + "' is not an integer");
  }
  return std::strtol(found.values.front().c_str(), nullptr, 10);
}

bool Scene::boolean(const std::string& key) const {
  const Entry& found = entry(key, "boolean");
  if (found.key->kind != SceneKey::Kind::boolean) {
    throw std::logic_error("Scene::boolean: '" + key + "' is not a boolean");
  }
  const std::string& value = found.values.front();
  return value == "true" || value == "yes" || value == "on" || value == "1";
}

std::string Scene::text(const std::string& key) const {
  const Entry& found = entry(key, "text");
  if (found.key->repeatable) {
    throw std::logic_error("Scene::text: '" + key + "' is repeatable (use all)");
  }
  return found.values.front();
}

std::vector<std::string> Scene::all(const std::string& key) const { return entry(key, "all").values; }

bool Scene::is_default(const std::string& key) const { return entry(key, "is_default").is_default; }

bool Scene::is_symbolic(const std::string& key) const {
  const Entry& found = entry(key, "is_symbolic");
  return !found.key->symbol.empty() && !found.values.empty() && found.values.front() == found.key->symbol;
}

std::string Scene::origin(const std::string& key) const {
  const Entry& found = entry(key, "origin");
  return found.origins.empty() ? "default" : found.origins.front();
}

std::string Scene::sample_path() const {
  const std::filesystem::path given = text("sample");
  if (given.is_absolute()) return given.lexically_normal().string();
  return (std::filesystem::path(scene_directory_) / given).lexically_normal().string();
}

LoadingPath Scene::loading_path(double initial_friction) const {
  const Controls initial{quantity("path.initial_p"), quantity("path.initial_phi_mob"),
                         quantity("path.initial_suction"), initial_friction};
  try {
    return LoadingPath::parse(initial, all("path.segment"));
  } catch (const LoadingPathError& e) {
    throw SceneError(source_path_ + ": " + e.what());
  }
}

std::string Scene::resolved_ini() const {
  constexpr std::size_t comment_column = 44;
  std::string out = "# Resolved scene: every key with the value used. Source: " + source_path_ + "\n";
  if (!overrides_.empty()) {
    out += "# Overrides:";
    for (const std::string& text_given : overrides_) out += " --set " + text_given;
    out += "\n";
  }
  out += "# 'default': not given, the key table's default; '--set': from the command line.\n";
  std::string current_section;
  for (const Entry& found : entries_) {
    const std::string& name = found.key->name;
    const std::size_t dot = name.find('.');
    const std::string section = dot == std::string::npos ? "" : name.substr(0, dot);
    const std::string short_name = dot == std::string::npos ? name : name.substr(dot + 1);
    if (section != current_section) {
      current_section = section;
      out += "\n[" + section + "]\n";
    }
    for (std::size_t i = 0; i < found.values.size(); ++i) {
      // The sample is written absolute, so that the resolved file loads from any directory.
      const std::string value = name == "sample" ? sample_path() : found.values[i];
      std::string comment;
      if (found.origins[i] == "default" || found.origins[i] == "--set") comment = found.origins[i];
      if (name == "sample" && value != found.values[i]) {
        comment += (comment.empty() ? "" : "; ") + std::string("given as ") + found.values[i];
      }
      const std::string line = short_name + " = " + value;
      out += comment.empty() ? line + "\n" : pad(line, comment_column) + "# " + comment + "\n";
    }
  }
  return out;
}

}  // namespace wetgrain
