// libFuzzer harness for the scene and sample parsers (built only by scripts/fuzz.sh, never by
// the normal build). The first byte picks the parser; the rest is the file's text. Every input
// must either parse or be refused with the parser's own error (SceneError, or the
// std::runtime_error of a sample file): anything else escaping, a crash, a sanitizer report, a
// hang or an allocation beyond the bound is a finding.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "wetgrain/io/scene_file.hpp"
#include "wetgrain/model/sample.hpp"

using namespace wetgrain;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] & 1) {
    try {
      const SampleFile s = parse_sample(text, "fuzz.sample", 2650.0);
      // What parses must format and parse back to the same text.
      const std::string again = format_sample(s);
      if (format_sample(parse_sample(again, "again.sample", 2650.0)) != again) __builtin_trap();
    } catch (const std::runtime_error&) {
    }
  } else {
    try {
      const Scene scene = Scene::parse(text, "/fuzz/scene.ini");
      // Every value the runner asks for must be readable once the scene loaded.
      (void)scene.loading_path(0.5);
      for (const SceneKey& key : scene_keys()) {
        if (key.kind == SceneKey::Kind::quantity && !scene.is_symbolic(key.name)) (void)scene.quantity(key.name);
        if (key.kind == SceneKey::Kind::integer) (void)scene.integer(key.name);
        if (key.kind == SceneKey::Kind::boolean) (void)scene.boolean(key.name);
      }
      (void)scene.resolved_ini();
    } catch (const SceneError&) {
    }
  }
  return 0;
}
