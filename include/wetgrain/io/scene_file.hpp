#pragma once
// Scene files: the experiments (docs/develop/architecture.md, rule 7). A scene is an INI file read
// with Boost.Program_options' config-file parser; `[water]` followed by `mode = dry` sets the key
// `water.mode`. Every key is declared once, in the table of src/io/scene_keys.cpp, with its kind,
// unit, default, range and a one-line doc; docs/scene_keys.md is generated from that table.
// Unknown keys, bad units, out-of-range values, bad choices, duplicates and missing required keys
// are errors whose one-line message names the file, line, key, value and what was expected:
//
//   models/x.ini:12: water.mode = 'wet': expected one of dry, uniform, liquid, full
//
// Values keep the text the user wrote; quantities are converted to SI when asked for.
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "wetgrain/model/loading_path.hpp"
#include "wetgrain/physics/units.hpp"

namespace wetgrain {

// A scene that cannot be run as written; what() is the one-line message above.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One bound of a numeric key, kept as written ("90deg") for messages and docs.
struct SceneBound {
  double value = 0.0;  // SI
  bool exclusive = false;
  std::string text;
};

struct SceneKey {
  enum class Kind { quantity, integer, boolean, choice, text, path_segment };

  std::string name;  // "water.mode"; the part before the first '.' is the [section]
  Kind kind = Kind::text;
  units::Dimension dimension = units::Dimension::dimensionless;  // quantities only
  std::string default_value;  // as text; unused when required
  bool required = false;      // no default: the scene must give it (repeatable: at least once)
  // A word accepted in place of a number, resolved by the caller from outside knowledge:
  // "material" (Table III) or "mean_diameter" (the sample). Empty when there is none.
  std::string symbol;
  std::optional<SceneBound> min, max;
  std::vector<std::string> choices;  // Kind::choice
  bool repeatable = false;           // may occur several times; values kept in order
  std::string doc;
};

// Every key a scene file may hold, in documentation order (top level first, then by section).
const std::vector<SceneKey>& scene_keys();
// The key called `name`, or nullptr.
const SceneKey* find_scene_key(const std::string& name);
// The known key nearest to a misspelt `name`, or "" when none is close.
std::string closest_scene_key(const std::string& name);
// The [section] names the keys live in, and the one nearest to a misspelt `name` ("" if none).
std::vector<std::string> scene_sections();
std::string closest_scene_section(const std::string& name);
// Checks one value of `key`: empty when valid, else what is wrong and what was expected (the
// caller adds where the value came from). Files, --set and the table's own defaults all pass here.
std::string check_scene_value(const SceneKey& key, const std::string& value);
// The key table as Markdown: the text of docs/scene_keys.md and of `wetgrain run --help-keys`.
std::string scene_keys_help();

class Scene {
 public:
  // A scene file is a page of text; a larger one (or a device, a pipe) is refused unread.
  static constexpr std::size_t max_scene_bytes = 1 << 20;

  // Reads the scene file at `path`, then applies `overrides` ("key=value", from --set) in order.
  // An override of a single-valued key replaces the file's value; the first override of a
  // repeatable key (path.segment) replaces all the file's values and later ones append, so a
  // whole path can be given on the command line. Throws SceneError.
  static Scene load(const std::string& path, const std::vector<std::string>& overrides = {});
  // The same from the file's text (`path` names it in messages and anchors a relative sample);
  // what load() does after reading, and what the fuzz harness (tests/fuzz/) drives.
  static Scene parse(const std::string& content, const std::string& path,
                     const std::vector<std::string>& overrides = {});

  // The value of a quantity key in SI. A symbolic value ("material") has no number: asking for
  // it, or for a key that is not a quantity, is a bug in the caller (std::logic_error).
  double quantity(const std::string& key) const;
  // The quantity, or `symbolic_value` when the scene left it to the caller ("material").
  double quantity_or(const std::string& key, double symbolic_value) const;
  long integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  // Any single-valued key's text as written (or its default), e.g. choices and titles.
  std::string text(const std::string& key) const;
  // Every value of a repeatable key, in order.
  std::vector<std::string> all(const std::string& key) const;

  // The key was not given, so its value is the table's default.
  bool is_default(const std::string& key) const;
  // The value is the key's symbol ("material", "mean_diameter"), for the caller to resolve.
  bool is_symbolic(const std::string& key) const;
  // Where a key's value came from: "models/x.ini:12", "--set" or "default"; for messages about
  // values that are valid alone but not together (the runner's time-step check, for instance).
  std::string origin(const std::string& key) const;

  // Every key with the value used, grouped by section; comments mark defaults and overrides.
  // Loading the text again gives the same values.
  std::string resolved_ini() const;
  std::string source_path() const { return source_path_; }
  // The sample file, resolved against the scene file's directory when relative.
  std::string sample_path() const;

  // The loading path from path.initial_* and path.segment. The initial friction is the resolved
  // contact.friction (the material's unless the scene sets it), which only the caller knows.
  LoadingPath loading_path(double initial_friction) const;

 private:
  struct Entry {
    const SceneKey* key = nullptr;
    std::vector<std::string> values;  // one, unless repeatable
    std::vector<std::string> origins; // per value: "file:line", "--set" or "default"
    bool is_default = true;
  };

  const Entry& entry(const std::string& key, const char* caller) const;
  const SceneKey& quantity_key(const std::string& key, const char* caller) const;

  std::string source_path_;
  std::string scene_directory_;  // absolute, fixed at load so a later chdir cannot move the sample
  std::vector<std::string> overrides_;
  std::vector<Entry> entries_;  // in scene_keys() order
};

}  // namespace wetgrain
