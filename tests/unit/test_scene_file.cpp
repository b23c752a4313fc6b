// Scene files (io/scene_file.hpp): defaults, every error kind with its file:line:key message,
// --set overrides, the resolved-ini round trip, and the generated key documentation.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <stdexcept>
#include <system_error>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "temp_dir.hpp"
#include "wetgrain/io/scene_file.hpp"
#include "wetgrain/physics/constants.hpp"

using wetgrain::Scene;
using wetgrain::SceneError;
using wetgrain::SceneKey;

namespace {

// One fresh directory per test run, removed at exit, so parallel runs cannot collide.
const std::string& scratch_directory() {
  static const std::string directory = wetgrain::testing::temp_dir("scene-test");
  return directory;
}

std::string write_file(const std::string& name, const std::string& content) {
  const std::string path = scratch_directory() + "/" + name;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path) << content;
  return path;
}

// The smallest valid scene: the two required top-level keys and one segment.
const std::string minimal_scene =
    "# a comment\n"
    "sample = samples/point_a.sample\n"
    "material = soft\n"
    "\n"
    "[path]\n"
    "segment = ramp 2ms p=10kPa\n";

std::string load_error(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    Scene::load(path, overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string error_for(const std::string& name, const std::string& content,
                      const std::vector<std::string>& overrides = {}) {
  return load_error(write_file(name, content), overrides);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("a minimal scene resolves with the table's defaults", "[scene]") {
  const std::string path = write_file("minimal/scene.ini", minimal_scene);
  const Scene scene = Scene::load(path);
  CHECK(scene.source_path() == path);
  CHECK(scene.text("material") == "soft");
  CHECK_FALSE(scene.is_default("material"));
  CHECK(scene.origin("material") == path + ":3");
  CHECK(scene.text("title").empty());
  CHECK(scene.text("integrator") == "explicit");
  CHECK(scene.text("water.mode") == "uniform");
  CHECK(scene.is_default("water.mode"));
  CHECK(scene.origin("water.mode") == "default");
  CHECK(scene.quantity("water.contact_angle") == 0.0);
  CHECK(scene.quantity("water.saturation_suction") == 1e3);
  CHECK(scene.quantity("contact.density") == 2650.0);
  CHECK(scene.quantity("explicit.flow_time_step") == 5e-7);
  CHECK_FALSE(scene.boolean("explicit.allow_unstable"));
  CHECK(scene.quantity("cvode.rtol") == 1e-6);
  CHECK(scene.quantity("cvode.atol_position") == 1e-12);
  CHECK(scene.quantity("cvode.max_step") == 0.0);
  CHECK(scene.quantity("equilibrium.kinetic_energy") == 1e-16);
  CHECK(scene.quantity("equilibrium.unbalanced_force") == 1e-3);
  CHECK(scene.quantity("output.interval") == 1e-5);
  CHECK(scene.quantity("output.snapshot_interval") == 0.0);
  CHECK(scene.quantity("output.force_threshold") == 0.15);
  CHECK(scene.quantity("path.initial_p") == 2e3);
  CHECK(scene.quantity("path.initial_phi_mob") == 0.0);
  CHECK(scene.quantity("path.initial_suction") == 90e3);
  CHECK(scene.all("path.segment") == std::vector<std::string>{"ramp 2ms p=10kPa"});

  // Symbolic defaults are left to the caller.
  for (const char* key : {"contact.friction", "contact.normal_stiffness", "contact.unloading_stiffness",
                          "contact.tangential_stiffness", "contact.normal_damping", "contact.tangential_damping",
                          "contact.global_damping", "contact.global_rotational_damping", "explicit.time_step"}) {
    INFO(key);
    CHECK(scene.is_symbolic(key));
    CHECK(scene.text(key) == "material");
  }
  CHECK(scene.text("boundary.thickness") == "mean_diameter");
  CHECK(scene.quantity_or("contact.friction", 0.5) == 0.5);
  CHECK(scene.quantity_or("boundary.thickness", 40e-6) == 40e-6);
  CHECK_THROWS_AS(scene.quantity("contact.friction"), std::logic_error);

  // The sample is relative to the scene file's directory.
  CHECK(scene.sample_path() == scratch_directory() + "/minimal/samples/point_a.sample");

  // The loading path starts from path.initial_* and the friction the caller resolved.
  const wetgrain::LoadingPath path_program = scene.loading_path(0.5);
  CHECK(path_program.initial().p == 2e3);
  CHECK(path_program.initial().suction == 90e3);
  CHECK(path_program.initial().friction == 0.5);
  CHECK(path_program.final_controls().p == Approx(10e3));
  CHECK(path_program.end_time() == Approx(2e-3));

  // Asking for what the table does not hold, or as the wrong kind, is a bug of the caller.
  CHECK_THROWS_AS(scene.quantity("water.moed"), std::logic_error);
  CHECK_THROWS_AS(scene.quantity("water.mode"), std::logic_error);
  CHECK_THROWS_AS(scene.boolean("water.mode"), std::logic_error);
  CHECK_THROWS_AS(scene.text("path.segment"), std::logic_error);
}

TEST_CASE("sections, comments, units and repeated segments are read", "[scene]") {
  const std::string path = write_file("full/scene.ini",
                                      "title = Collapse on wetting (6.2)   # trailing comment\n"
                                      "sample = /data/samples/a.sample\n"
                                      "material = stiff\n"
                                      "integrator = cvode\n"
                                      "[water]\n"
                                      "mode = full\n"
                                      "  contact_angle =  10deg  \n"
                                      "[contact]\n"
                                      "friction = 0.3\n"
                                      "normal_stiffness = 9800N/m\n"
                                      "normal_damping = 1.96e-3N.s/m\n"
                                      "[explicit]\n"
                                      "allow_unstable = yes\n"
                                      "time_step = 5ns\n"
                                      "[boundary]\n"
                                      "thickness = 40um\n"
                                      "[path]\n"
                                      "initial_p = 10kPa\n"
                                      "segment = ramp 1ms s=10kPa\n"
                                      "segment = hold 5ms min=0.5ms\n"
                                      "segment = ramp 1ms s=0\n");
  const Scene scene = Scene::load(path);
  CHECK(scene.text("title") == "Collapse on wetting (6.2)");
  CHECK(scene.sample_path() == "/data/samples/a.sample");  // absolute paths are kept
  CHECK(scene.text("integrator") == "cvode");
  CHECK(scene.text("water.mode") == "full");
  CHECK(scene.origin("water.mode") == path + ":6");
  CHECK(scene.quantity("water.contact_angle") == Approx(10 * wetgrain::constants::pi / 180));
  CHECK(scene.quantity_or("contact.friction", 0.5) == 0.3);
  CHECK_FALSE(scene.is_symbolic("contact.friction"));
  CHECK(scene.quantity("contact.normal_stiffness") == 9800.0);
  CHECK(scene.quantity("contact.normal_damping") == 1.96e-3);
  CHECK(scene.boolean("explicit.allow_unstable"));
  CHECK(scene.quantity("explicit.time_step") == 5e-9);
  CHECK(scene.quantity("boundary.thickness") == 40e-6);
  CHECK(scene.quantity("path.initial_p") == 10e3);
  CHECK(scene.all("path.segment") ==
        std::vector<std::string>{"ramp 1ms s=10kPa", "hold 5ms min=0.5ms", "ramp 1ms s=0"});
  CHECK(scene.loading_path(0.3).end_time() == Approx(7e-3));
}

TEST_CASE("CRLF line ends, tabs and '=' inside a value read as Boost reads them", "[scene]") {
  const Scene scene = Scene::load(write_file("crlf.ini",
                                             "title = a=b\r\n"
                                             "\tsample\t=\tx.sample\r\n"
                                             "material = soft\r\n"
                                             "   # indented comment\r\n"
                                             "[path]\r\n"
                                             "segment = hold 1ms\r\n"
                                             "segment = ramp 1ms p = 3kPa\r\n"));
  CHECK(scene.text("title") == "a=b");
  CHECK(scene.text("sample") == "x.sample");
  CHECK(scene.text("material") == "soft");
  CHECK(scene.origin("path.segment") == scratch_directory() + "/crlf.ini:6");
  CHECK(scene.all("path.segment") == std::vector<std::string>{"hold 1ms", "ramp 1ms p = 3kPa"});
  CHECK(scene.loading_path(0.5).final_controls().p == Approx(3e3));
}

TEST_CASE("a bad choice names file, line, key, value and the choices", "[scene]") {
  const std::string path = write_file("choice.ini", minimal_scene + "[water]\nmode = wet\n");
  CHECK(load_error(path) == path + ":8: water.mode = 'wet': expected one of dry, uniform, liquid, full");
  CHECK(contains(error_for("choice2.ini", "sample = a\nmaterial = rubber\n[path]\nsegment = hold 1ms\n"),
                 "choice2.ini:2: material = 'rubber': expected one of stiff, soft"));
}

TEST_CASE("unknown keys are errors that suggest the closest key", "[scene]") {
  CHECK(contains(error_for("typo.ini", minimal_scene + "[water]\nmoed = dry\n"),
                 "typo.ini:8: water.moed = 'dry': unknown key; did you mean water.mode?"));
  CHECK(contains(error_for("typo2.ini", minimal_scene + "[contact]\nnormal_stifness = 1\n"),
                 "typo2.ini:8: contact.normal_stifness = '1': unknown key; did you mean contact.normal_stiffness?"));
  // A key under the wrong section.
  CHECK(contains(error_for("section.ini", minimal_scene + "[explicit]\nrtol = 1e-6\n"),
                 "did you mean cvode.rtol?"));
  // A top-level key written after a section header.
  const std::string after = error_for("toplevel.ini", minimal_scene + "title = late\n");
  CHECK(contains(after, "toplevel.ini:7: path.title = 'late': unknown key; did you mean title? "
                        "(top-level keys go before the first [section])"));
  // Nothing close: no guess, but where the keys are listed.
  const std::string far = error_for("far.ini", "zzzzzz = 1\n" + minimal_scene);
  CHECK(contains(far, "far.ini:1: zzzzzz = '1': unknown key; expected a key listed by 'wetgrain run --help-keys'"));
  CHECK_FALSE(contains(far, "did you mean"));
  CHECK(wetgrain::closest_scene_key("water.moed") == "water.mode");
  CHECK(wetgrain::closest_scene_key("equilibrium.kinetic_enrgy") == "equilibrium.kinetic_energy");
  CHECK(wetgrain::closest_scene_key("qqqqqqq").empty());
}

TEST_CASE("unknown sections and malformed lines are reported at their line", "[scene]") {
  CHECK(contains(error_for("badsection.ini", minimal_scene + "[wter]\nmode = dry\n"),
                 "badsection.ini:7: unknown section [wter]; did you mean [water]? expected one of [water], [contact]"));
  CHECK(contains(error_for("nosection.ini", minimal_scene + "[]\n"), "nosection.ini:7: unknown section []"));
  CHECK(contains(error_for("garbage.ini", "sample = a\nmaterial soft\n"),
                 "garbage.ini:2: 'material soft' is neither a key = value line nor a [section]; expected key = value"));
  CHECK(contains(error_for("nokey.ini", "sample = a\n = soft\n"), "nokey.ini:2: '= soft' has no key"));
  CHECK(contains(error_for("bom.ini", "\xEF\xBB\xBF" + minimal_scene), "bom.ini:1: the file starts with a UTF-8 byte-order mark"));
  CHECK(contains(load_error(scratch_directory() + "/does_not_exist.ini"), "does_not_exist.ini: cannot open the scene file"));
}

TEST_CASE("missing required keys are named with what they expect", "[scene]") {
  CHECK(error_for("nomaterial.ini", "sample = a\n[path]\nsegment = hold 1ms\n") ==
        scratch_directory() + "/nomaterial.ini: missing required key material (expected one of stiff, soft): " +
            wetgrain::find_scene_key("material")->doc);
  CHECK(contains(error_for("nosample.ini", "material = soft\n[path]\nsegment = hold 1ms\n"),
                 "nosample.ini: missing required key sample (expected sample = VALUE)"));
  CHECK(contains(error_for("nopath.ini", "sample = a\nmaterial = soft\n"),
                 "nopath.ini: missing required key path.segment (expected at least one segment, "
                 "e.g. path.segment = ramp 2ms p=10kPa)"));
  CHECK(contains(error_for("emptysample.ini", "sample =\nmaterial = soft\n[path]\nsegment = hold 1ms\n"),
                 "emptysample.ini:1: sample = '': empty; expected Sample file"));
}

TEST_CASE("bad units and wrong dimensions are errors naming the expected unit", "[scene]") {
  CHECK(contains(error_for("dimension.ini", minimal_scene + "[water]\ncontact_angle = 10kPa\n"),
                 "dimension.ini:8: water.contact_angle = '10kPa': '10kPa' is a pressure; expected a"));
  CHECK(contains(error_for("unknownunit.ini", minimal_scene + "[water]\nsaturation_suction = 1kPsi\n"),
                 "unknownunit.ini:8: water.saturation_suction = '1kPsi': '1kPsi' has an unknown unit 'kPsi'; "
                 "expected a pressure (a number, SI or with a unit: Pa, kPa, MPa)"));
  CHECK(contains(error_for("notnumber.ini", minimal_scene + "[cvode]\nrtol = tight\n"),
                 "notnumber.ini:8: cvode.rtol = 'tight': 'tight' is not a number; expected a number"));
  // A symbolic key lists its word as the alternative, and only its own word is accepted.
  CHECK(contains(error_for("symbol.ini", minimal_scene + "[contact]\nnormal_stiffness = stiff\n"),
                 "expected a stiffness (a number, SI or with a unit: N/m), or 'material'"));
  CHECK(contains(error_for("wrongsymbol.ini", minimal_scene + "[boundary]\nthickness = material\n"),
                 "boundary.thickness = 'material': 'material' is not a number; expected a length"));
  CHECK(contains(error_for("wrongsymbol.ini", minimal_scene + "[boundary]\nthickness = material\n"),
                 "or 'mean_diameter'"));
  // Pa.s is a dynamic viscosity: a slip of dimension for a dashpot.
  CHECK(contains(error_for("pas.ini", minimal_scene + "[contact]\nnormal_damping = 1e-3Pa.s\n"),
                 "contact.normal_damping = '1e-3Pa.s': '1e-3Pa.s' is a dynamic viscosity"));
  CHECK(contains(error_for("boolean.ini", minimal_scene + "[explicit]\nallow_unstable = maybe\n"),
                 "boolean.ini:8: explicit.allow_unstable = 'maybe': expected true or false"));
}

TEST_CASE("out-of-range values are errors stating the range with its bounds' openness", "[scene]") {
  auto with = [](const std::string& section, const std::string& line) {
    return error_for("range.ini", minimal_scene + "[" + section + "]\n" + line + "\n");
  };
  CHECK(contains(with("water", "contact_angle = 90deg"),
                 "range.ini:8: water.contact_angle = '90deg': out of range; expected a value in [0, 90deg)"));
  CHECK(with("water", "contact_angle = 0") == "(no error)");  // inclusive lower bound
  CHECK(contains(with("water", "contact_angle = -1deg"), "out of range"));
  CHECK(contains(with("cvode", "rtol = 1"), "cvode.rtol = '1': out of range; expected a value in (0, 1)"));
  CHECK(contains(with("cvode", "rtol = 0"), "out of range; expected a value in (0, 1)"));
  CHECK(with("output", "force_threshold = 0") == "(no error)");
  CHECK(contains(with("output", "force_threshold = 1"), "expected a value in [0, 1)"));
  CHECK(contains(with("explicit", "time_step = 0"), "explicit.time_step = '0': out of range; expected a value > 0, or 'material'"));
  CHECK(contains(with("water", "saturation_suction = -1kPa"), "expected a value >= 0"));
  CHECK(contains(with("path", "initial_phi_mob = -90deg"), "expected a value in (-90deg, 90deg)"));
  CHECK(contains(with("contact", "density = 0"), "expected a value > 0"));
}

TEST_CASE("a repeated single-valued key is an error; path.segment may repeat", "[scene]") {
  const std::string message = error_for("duplicate.ini", "sample = a\nmaterial = soft\nmaterial = stiff\n[path]\nsegment = hold 1ms\n");
  CHECK(contains(message, "duplicate.ini:3: material = 'stiff': duplicate key, already set on line 2; "
                          "expected each key once (only path.segment may repeat)"));
  // The same key through a section and through its dotted name is still one key.
  CHECK(contains(error_for("duplicate2.ini", minimal_scene + "[water]\nmode = dry\n[water]\nmode = full\n"),
                 "duplicate2.ini:10: water.mode = 'full': duplicate key, already set on line 8"));
}

TEST_CASE("a bad segment is reported at its line with the segment's own message", "[scene]") {
  CHECK(contains(error_for("segment.ini", minimal_scene + "segment = ramp 2ms q=1kPa\n"),
                 "segment.ini:7: path.segment = 'ramp 2ms q=1kPa': unknown control 'q' in 'q=1kPa'; expected p"));
  CHECK(contains(error_for("segment2.ini", minimal_scene + "segment = hold -1ms\n"),
                 "segment2.ini:7: path.segment = 'hold -1ms': duration '-1ms' is negative; expected a time > 0"));
}

TEST_CASE("set overrides (--set) replace the file, is checked the same way, and names --set in errors", "[scene]") {
  const std::string path = write_file("overrides/scene.ini", minimal_scene + "[water]\nmode = liquid\n");
  const Scene scene = Scene::load(path, {"water.mode=dry", "contact.friction = 0", "title=sweep 1",
                                         "path.initial_suction=10kPa"});
  CHECK(scene.text("water.mode") == "dry");
  CHECK(scene.origin("water.mode") == "--set");
  CHECK(scene.quantity_or("contact.friction", 0.5) == 0.0);
  CHECK_FALSE(scene.is_default("contact.friction"));
  CHECK(scene.text("title") == "sweep 1");
  CHECK(scene.quantity("path.initial_suction") == 10e3);

  // The first --set of path.segment replaces the file's path; later ones append.
  const Scene repathed = Scene::load(path, {"path.segment=step s=0", "path.segment=hold 2ms"});
  CHECK(repathed.all("path.segment") == std::vector<std::string>{"step s=0", "hold 2ms"});

  // --set can supply a required key the file lacks.
  const std::string partial = write_file("overrides/partial.ini", "sample = a\n[path]\nsegment = hold 1ms\n");
  CHECK(Scene::load(partial, {"material=stiff"}).text("material") == "stiff");

  CHECK(load_error(path, {"water.mode=wet"}) == "--set: water.mode = 'wet': expected one of dry, uniform, liquid, full");
  CHECK(contains(load_error(path, {"water.moed=dry"}), "--set: water.moed = 'dry': unknown key; did you mean water.mode?"));
  CHECK(load_error(path, {"watermode"}) == "--set 'watermode': expected key=value, e.g. --set water.mode=dry");
  CHECK(contains(load_error(path, {"=dry"}), "--set '=dry': expected key=value"));
  CHECK(contains(load_error(path, {"cvode.rtol=2"}), "--set: cvode.rtol = '2': out of range; expected a value in (0, 1)"));
  CHECK(contains(load_error(path, {"path.initial_p=2um"}), "--set: path.initial_p = '2um': '2um' is a length"));
  CHECK(contains(load_error(path, {"path.segment=ramp 1ms"}), "--set: path.segment = 'ramp 1ms': ramp without a target"));
  CHECK(contains(load_error(path, {"water.mode=dry", "water.mode=full"}),
                 "--set: water.mode = 'full': given twice on the command line (first 'dry')"));
  CHECK(contains(load_error(path, {"title=a # b"}), "--set: title = 'a # b': contains '#'"));
  CHECK(contains(load_error(partial), "partial.ini: missing required key material"));
}

TEST_CASE("resolved_ini lists every key and loads back to the same values", "[scene]") {
  const std::string path = write_file("roundtrip/scene.ini",
                                      "title = Round trip\n"
                                      "sample = ../samples/a.sample\n"
                                      "material = stiff\n"
                                      "[water]\n"
                                      "contact_angle = 5deg\n"
                                      "[contact]\n"
                                      "normal_stiffness = material\n"
                                      "[path]\n"
                                      "segment = ramp 2ms p=10kPa\n"
                                      "segment = hold 5ms min=0.5ms\n"
                                      "segment = step mu=0\n");
  const Scene original = Scene::load(path, {"water.mode=liquid", "cvode.rtol=1e-8"});
  const std::string resolved = original.resolved_ini();
  INFO(resolved);
  CHECK(contains(resolved, "\n[water]\nmode = liquid"));
  CHECK(contains(resolved, "# --set\n"));
  CHECK(contains(resolved, "contact_angle = 5deg\n"));  // given in the file: no comment
  CHECK(contains(resolved, "saturation_suction = 1kPa"));
  CHECK(contains(resolved, "# default\n"));
  CHECK(contains(resolved, "# Overrides: --set water.mode=liquid --set cvode.rtol=1e-8\n"));
  CHECK(contains(resolved, "given as ../samples/a.sample"));
  for (const SceneKey& key : wetgrain::scene_keys()) {
    INFO(key.name);
    const std::size_t dot = key.name.find('.');
    const std::string written = dot == std::string::npos ? key.name : key.name.substr(dot + 1);
    CHECK(contains(resolved, "\n" + written + " = "));
  }

  // Written elsewhere, the resolved scene still finds the sample and gives the same values.
  const std::string copy = write_file("elsewhere/deeper/resolved.ini", resolved);
  const Scene reloaded = Scene::load(copy);
  CHECK(reloaded.sample_path() == original.sample_path());
  CHECK(reloaded.sample_path() == scratch_directory() + "/samples/a.sample");
  for (const SceneKey& key : wetgrain::scene_keys()) {
    INFO(key.name);
    if (key.name == "sample") continue;  // written absolute; compared through sample_path above
    CHECK(reloaded.all(key.name) == original.all(key.name));
    if (key.kind == SceneKey::Kind::quantity && !original.is_symbolic(key.name)) {
      CHECK(reloaded.quantity(key.name) == original.quantity(key.name));
    }
  }
}

TEST_CASE("the key table is consistent and its defaults pass its own checks", "[scene]") {
  std::set<std::string> names;
  for (const SceneKey& key : wetgrain::scene_keys()) {
    INFO(key.name);
    CHECK(names.insert(key.name).second);  // unique
    CHECK_FALSE(key.doc.empty());
    CHECK(wetgrain::find_scene_key(key.name) == &key);
    if (!key.required) CHECK(wetgrain::check_scene_value(key, key.default_value).empty());
    if (key.min && key.max) CHECK(key.min->value < key.max->value);
    if (key.kind == SceneKey::Kind::choice) CHECK_FALSE(key.choices.empty());
    if (!key.symbol.empty()) CHECK(key.kind == SceneKey::Kind::quantity);
  }
  CHECK(wetgrain::find_scene_key("water.moed") == nullptr);
  CHECK(wetgrain::scene_sections() == std::vector<std::string>{"water", "contact", "boundary", "explicit",
                                                               "cvode", "quasistatic", "equilibrium", "output", "path"});
}

TEST_CASE("integer keys accept whole numbers within their range", "[scene]") {
  // No key of the table is an integer yet; the kind is checked on a key made for the test.
  SceneKey count;
  count.name = "test.count";
  count.kind = SceneKey::Kind::integer;
  count.min = wetgrain::SceneBound{1.0, false, "1"};
  CHECK(wetgrain::check_scene_value(count, "12").empty());
  CHECK(wetgrain::check_scene_value(count, "1").empty());
  CHECK(wetgrain::check_scene_value(count, "0") == "out of range; expected an integer >= 1");
  CHECK(wetgrain::check_scene_value(count, "1.5") == "not an integer; expected a whole number");
  CHECK(wetgrain::check_scene_value(count, "") == "not an integer; expected a whole number");
  CHECK(wetgrain::check_scene_value(count, "3x") == "not an integer; expected a whole number");
}

TEST_CASE("docs/scene_keys.md is the generated key table", "[scene][docs]") {
  std::ifstream file(WETGRAIN_SOURCE_DIR "/docs/scene_keys.md", std::ios::binary);
  REQUIRE(file);
  std::ostringstream committed;
  committed << file.rdbuf();
  // On failure: regenerate docs/scene_keys.md from scene_keys_help() (wetgrain run --help-keys).
  CHECK(committed.str() == wetgrain::scene_keys_help());
}
