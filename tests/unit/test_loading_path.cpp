// The loading path (model/loading_path.hpp): interpolation of the four controls, breakpoints,
// holds ended early at equilibrium, and the parse errors users see.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "wetgrain/model/loading_path.hpp"
#include "wetgrain/physics/constants.hpp"

using wetgrain::Controls;
using wetgrain::LoadingPath;
using wetgrain::LoadingPathError;

namespace {

constexpr double deg = wetgrain::constants::pi / 180.0;
constexpr double ms = 1e-3;

// Point A of every test, with the material's friction.
Controls point_a() { return Controls{2e3, 0.0, 90e3, 0.5}; }

// ramp 0-2 ms, hold 2-7 ms, ramp 7-8 ms, step at 8 ms, hold 8-9 ms.
LoadingPath example_path() {
  return LoadingPath::parse(point_a(), {"ramp 2ms p=10kPa", "hold 5ms", "ramp 1ms s=10kPa phi=20deg",
                                        "step mu=0", "hold 1ms min=0.5ms"});
}

std::string parse_error(const std::vector<std::string>& segments, Controls initial = point_a()) {
  try {
    LoadingPath::parse(initial, segments);
  } catch (const LoadingPathError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("controls interpolate linearly within ramps and stay put in holds", "[loading_path]") {
  const LoadingPath path = example_path();
  REQUIRE(path.segment_count() == 5);
  CHECK(path.end_time() == Approx(9 * ms));

  const Controls mid_ramp = path.at(1 * ms);
  CHECK(mid_ramp.p == Approx(6e3));
  CHECK(mid_ramp.suction == 90e3);  // unnamed controls keep their value
  CHECK(mid_ramp.phi_mob == 0.0);
  CHECK(mid_ramp.friction == 0.5);

  CHECK(path.at(2 * ms).p == Approx(10e3));
  CHECK(path.at(4.5 * ms).p == Approx(10e3));

  const Controls mid_second_ramp = path.at(7.5 * ms);
  CHECK(mid_second_ramp.suction == Approx(50e3));
  CHECK(mid_second_ramp.phi_mob == Approx(10 * deg));
  CHECK(mid_second_ramp.p == Approx(10e3));

  // The step is right-continuous; a segment's own law gives the value it reaches at its end.
  CHECK(path.at(8 * ms).friction == 0.0);
  CHECK(path.at(8 * ms, 2).friction == 0.5);
  CHECK(path.at(8 * ms, 2).suction == Approx(10e3));
  CHECK(path.at(0.5 * ms, 2).suction == 90e3);  // clamped to the segment's start

  // Outside the path: the initial and the final controls.
  CHECK(path.at(-1.0).p == 2e3);
  const Controls after = path.at(1.0);
  CHECK(after.p == Approx(10e3));
  CHECK(after.suction == Approx(10e3));
  CHECK(after.phi_mob == Approx(20 * deg));
  CHECK(after.friction == 0.0);
  CHECK(path.initial().suction == 90e3);
}

TEST_CASE("eq 19 gives the principal stresses from p and phi_mob", "[loading_path]") {
  const Controls c{10e3, 30 * deg, 0.0, 0.5};
  CHECK(c.vertical_stress() == Approx(15e3));
  CHECK(c.horizontal_stress() == Approx(5e3));
  const Controls isotropic{2e3, 0.0, 90e3, 0.5};
  CHECK(isotropic.vertical_stress() == isotropic.horizontal_stress());
}

TEST_CASE("breakpoints are the segment boundaries and segment_at finds the segment in force",
          "[loading_path]") {
  const LoadingPath path = example_path();
  const std::vector<double> times = path.breakpoints();
  REQUIRE(times.size() == 6);
  CHECK(times[0] == 0.0);
  CHECK(times[1] == Approx(2 * ms));
  CHECK(times[2] == Approx(7 * ms));
  CHECK(times[3] == Approx(8 * ms));
  CHECK(times[4] == times[3]);  // the step has zero length
  CHECK(times[5] == Approx(9 * ms));
  for (int i = 0; i < path.segment_count(); ++i) {
    CHECK(times[static_cast<std::size_t>(i)] == path.start_time(i));
    CHECK(times[static_cast<std::size_t>(i) + 1] == path.end_time(i));  // exactly: no gaps
  }

  CHECK(path.segment_at(-1.0) == 0);
  CHECK(path.segment_at(0.0) == 0);
  CHECK(path.segment_at(times[1]) == 1);  // a boundary belongs to the segment it starts
  CHECK(path.segment_at(7.9 * ms) == 2);
  CHECK(path.segment_at(times[3]) == 4);  // a step is never in force
  CHECK(path.segment_at(times[5]) == 4);
  CHECK(path.segment_at(1.0) == 4);

  CHECK(path.kind(0) == LoadingPath::Kind::ramp);
  CHECK(path.is_hold(1));
  CHECK(path.kind(3) == LoadingPath::Kind::step);
  CHECK(path.hold_min_duration(4) == Approx(0.5 * ms));
  CHECK(path.hold_min_duration(1) == 0.0);
  CHECK(path.nominal_duration(1) == Approx(5 * ms));
  CHECK(path.text(2) == "ramp 1ms s=10kPa phi=20deg");
  CHECK_THROWS_AS(path.kind(5), std::out_of_range);
}

TEST_CASE("ending a hold early moves every later segment earlier", "[loading_path]") {
  LoadingPath path = example_path();
  path.end_hold_at(1, 3 * ms);  // equilibrium 1 ms into the 5 ms hold
  CHECK(path.ended_early(1));
  CHECK_FALSE(path.ended_early(4));
  const std::vector<double> times = path.breakpoints();
  CHECK(times[2] == 3 * ms);  // exactly the time given
  CHECK(times[3] == Approx(4 * ms));
  CHECK(times[5] == Approx(5 * ms));
  CHECK(path.end_time() == Approx(5 * ms));
  for (int i = 0; i < path.segment_count(); ++i) {
    CHECK(times[static_cast<std::size_t>(i) + 1] == path.end_time(i));
  }
  // The following ramp keeps its 1 ms duration and its targets.
  CHECK(path.at(3.5 * ms).suction == Approx(50e3));
  CHECK(path.at(3.5 * ms).p == Approx(10e3));
  CHECK(path.segment_at(3.5 * ms) == 2);
  CHECK(path.describe(1).find("ended at equilibrium after 1 ms") != std::string::npos);

  // Misuse is a bug of the runner.
  CHECK_THROWS_AS(path.end_hold_at(0, 1 * ms), std::logic_error);               // not a hold
  CHECK_THROWS_AS(path.end_hold_at(4, path.start_time(4) + 0.1 * ms), std::logic_error);  // before min
  CHECK_THROWS_AS(path.end_hold_at(4, path.end_time() + 1 * ms), std::logic_error);      // after its end
  path.end_hold_at(4, path.start_time(4) + 0.5 * ms);  // exactly at the minimum is allowed
  CHECK(path.end_time() == Approx(4.5 * ms));

  // Ending a hold at its own end changes nothing.
  LoadingPath untouched = example_path();
  untouched.end_hold_at(1, untouched.end_time(1));
  CHECK_FALSE(untouched.ended_early(1));
  CHECK(untouched.end_time() == Approx(9 * ms));
}

TEST_CASE("describe gives one readable line per segment", "[loading_path]") {
  const LoadingPath path = example_path();
  CHECK(path.describe(0) == "segment 1 (t = 0 s to 2 ms): ramp over 2 ms to p = 10 kPa");
  CHECK(path.describe(1) == "segment 2 (t = 2 ms to 7 ms): hold up to 5 ms");
  CHECK(path.describe(2) == "segment 3 (t = 7 ms to 8 ms): ramp over 1 ms to phi = 20 deg, s = 10 kPa");
  CHECK(path.describe(3) == "segment 4 (t = 8 ms): step to mu = 0");
  CHECK(path.describe(4) == "segment 5 (t = 8 ms to 9 ms): hold up to 1 ms (at least 500 us)");
}

TEST_CASE("segments accept spaces around '=' and every unit of the dimension", "[loading_path]") {
  const LoadingPath path = LoadingPath::parse(point_a(), {"ramp 2000us p = 0.01MPa  s= 0.5kPa mu =0.1"});
  CHECK(path.end_time() == Approx(2 * ms));
  CHECK(path.final_controls().p == Approx(10e3));
  CHECK(path.final_controls().suction == Approx(500.0));
  CHECK(path.final_controls().friction == Approx(0.1));
  CHECK(LoadingPath::parse(point_a(), {"ramp 1ms phi=0.2rad"}).final_controls().phi_mob == Approx(0.2));
  CHECK(LoadingPath::parse(point_a(), {"ramp 1ms phi=-10deg"}).final_controls().phi_mob == Approx(-10 * deg));
}

TEST_CASE("every parse error names the segment and what was expected", "[loading_path]") {
  struct Case {
    std::string segment;
    std::string expected;  // a substring of the message
  };
  const std::vector<Case> cases{
      {"", "empty segment; expected ramp DURATION CONTROL=VALUE..., hold DURATION [min=DURATION] or step"},
      {"rmp 2ms p=1kPa", "unknown segment kind 'rmp'; expected ramp DURATION"},
      {"ramp p=10kPa", "missing duration; expected ramp DURATION CONTROL=VALUE..., e.g. ramp 2ms p=10kPa"},
      {"ramp -2ms p=10kPa", "duration '-2ms' is negative; expected a time > 0"},
      {"ramp 0s p=10kPa", "duration '0s' is zero; expected a time > 0 (for an instantaneous change write a step"},
      {"ramp 2kPa p=10kPa", "duration: '2kPa' is a pressure; expected a time"},
      {"ramp 2ms", "ramp without a target; expected at least one CONTROL=VALUE with CONTROL one of p (net mean stress)"},
      {"ramp 2ms q=10kPa", "unknown control 'q' in 'q=10kPa'; expected p (net mean stress), phi"},
      {"ramp 2ms p=10um", "p: '10um' is a length; expected a pressure"},
      {"ramp 2ms s=10kPsi", "s: '10kPsi' has an unknown unit 'kPsi'; expected a pressure"},
      {"ramp 2ms mu=0.3kPa", "mu: '0.3kPa' is a pressure; expected a number"},
      {"ramp 2 ms p=10kPa", "'ms' is a unit apart from its number; expected each quantity without a space (2ms, 10kPa)"},
      {"ramp 2ms p10kPa", "unexpected 'p10kPa'; expected CONTROL=VALUE"},
      {"ramp 2ms p=1kPa p=2kPa", "control p given twice; expected each control at most once"},
      {"ramp 2ms p=-1kPa", "p '-1kPa': a net mean stress cannot be negative; expected p >= 0"},
      {"ramp 2ms s=-1kPa", "expected s >= 0"},
      {"ramp 2ms mu=-0.1", "expected mu >= 0"},
      {"ramp 2ms phi=90deg", "phi '90deg': out of range; expected -90deg < phi < 90deg"},
      {"hold", "missing duration; expected hold DURATION [min=DURATION]"},
      {"hold -5ms", "duration '-5ms' is negative"},
      {"hold 5ms p=1kPa", "a hold keeps the controls constant, so 'p=1kPa' needs a ramp or a step"},
      {"hold 5ms min=6ms", "min '6ms' is longer than the hold's 5ms; expected 0 <= min <= the duration"},
      {"hold 5ms min=-1ms", "min '-1ms' is negative"},
      {"hold 5ms min=1ms min=2ms", "min given twice"},
      {"hold 5ms max=1ms", "unknown hold option 'max'; expected hold DURATION [min=DURATION]"},
      {"hold 5ms 2ms", "unexpected '2ms'; expected hold DURATION [min=DURATION]"},
      {"step 2ms p=1kPa", "a step is instantaneous and takes no duration; expected step CONTROL=VALUE"},
      {"step", "step without a target; expected at least one CONTROL=VALUE"},
  };
  for (const Case& c : cases) {
    INFO("segment: '" << c.segment << "'");
    const std::string message = parse_error({"hold 1ms", c.segment});
    CHECK(message.find("path segment 2 '" + c.segment + "': ") == 0);
    CHECK(message.find(c.expected) != std::string::npos);
    // The same detail without the number, as the scene reader uses it.
    try {
      LoadingPath::check_segment(c.segment);
      FAIL("check_segment accepted '" << c.segment << "'");
    } catch (const LoadingPathError& e) {
      CHECK(e.segment_text() == c.segment);
      CHECK(e.detail().find(c.expected) != std::string::npos);
      CHECK(std::string(e.what()) == "path segment '" + c.segment + "': " + e.detail());
    }
  }
}

TEST_CASE("a path needs segments and sensible initial controls", "[loading_path]") {
  CHECK(parse_error({}) == "loading path: no segments; expected at least one of ramp DURATION CONTROL=VALUE..., "
                           "hold DURATION [min=DURATION] or step CONTROL=VALUE...");
  Controls negative_friction = point_a();
  negative_friction.friction = -0.1;
  CHECK(parse_error({"hold 1ms"}, negative_friction).find("initial mu = -0.1 (SI): a friction cannot be negative") !=
        std::string::npos);
  Controls vertical_phi = point_a();
  vertical_phi.phi_mob = 90 * deg;
  CHECK(parse_error({"hold 1ms"}, vertical_phi).find("initial phi") != std::string::npos);
}
