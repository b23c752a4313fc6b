// Checkpoints (io/checkpoint.hpp): the record format round-trips every double exactly and refuses
// malformed text by name; save_model then restore_model gives back every member it saves, on a
// full-water-mode model with pores, gases and contact histories.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "wetgrain/io/checkpoint.hpp"
#include "wetgrain/model/sample.hpp"

using namespace wetgrain;

namespace {

std::string error_of(const std::string& text) {
  try {
    io::CheckpointData::parse(text, "c.wgc");
  } catch (const io::CheckpointError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("checkpoint records round-trip exactly and malformed files are refused by name", "[checkpoint]") {
  io::CheckpointData d;
  const std::vector<double> values{0.1, -0.0, 1e-310, std::numeric_limits<double>::max(), 1.0 / 3.0};
  d.put_doubles("x", values);
  d.put_ints("n", {-3, 0, 1LL << 40});
  d.put_text("s", std::string("a\nb\0c", 5));
  const io::CheckpointData back = io::CheckpointData::parse(d.serialise(), "c.wgc");
  const std::vector<double> x = back.doubles("x", 5);
  for (std::size_t k = 0; k < values.size(); ++k) {
    CHECK(std::signbit(x[k]) == std::signbit(values[k]));
    CHECK(x[k] == values[k]);  // bit patterns: exact, not to a tolerance
  }
  CHECK(back.ints("n") == std::vector<long long>{-3, 0, 1LL << 40});
  CHECK(back.text("s") == std::string("a\nb\0c", 5));
  CHECK(back.serialise() == d.serialise());
  CHECK_THROWS_WITH(back.doubles("x", 4), Catch::Contains("'x' has 5 values; expected 4"));
  CHECK_THROWS_WITH(back.doubles("missing"), Catch::Contains("no record 'missing'"));
  CHECK_THROWS_WITH(back.ints("x"), Catch::Contains("wrong kind"));
  CHECK(error_of("wetgrain-checkpoint 1\nend\n").find("another version of wetgrain") != std::string::npos);
  CHECK(error_of("wetgrain-checkpoint 2\nx d 1 3ff0\nend\n").empty());  // parses; the number is checked when read
  CHECK(error_of("wetgrain-checkpoint 2\nx d 2 3ff0000000000000\nend\n").find("1 values for a count of 2") != std::string::npos);
  CHECK(error_of("wetgrain-checkpoint 2\nx d 0\n").find("truncated") != std::string::npos);
  CHECK(error_of("").find("empty file") != std::string::npos);
}

TEST_CASE("save_model and restore_model give back the whole saved state of a full-mode model", "[checkpoint]") {
  const SampleFile sample = read_sample(std::string(WETGRAIN_SOURCE_DIR) + "/tests/data/small_40.sample", 2650.0);
  auto make = [&sample]() {
    GranularModel m;
    m.particles = sample.particles;
    m.contacts = sample.contacts;
    m.settings.law = ContactParameters::stiff();
    m.settings.water_mode = WaterMode::full;
    m.settings.suction = 90e3;
    m.thickness = m.particles.mean_diameter();
    m.update_neighbours(true);
    m.update_boundary();
    m.evaluate_explicit_forces(0.0);
    m.update_boundary();
    m.initialise_liquid(90e3);
    m.initialise_pores(90e3);
    return m;
  };
  GranularModel a = make();
  // Move it on a little so that histories, films and pore contents are not the sample's.
  a.particles.velocity[3] = {1e-4, -2e-4};
  a.particles.spin[5] = 3.0;
  a.evaluate_explicit_forces(5e-9);
  a.explicit_water_step(5e-7, 50e3);
  REQUIRE(a.pore_field.built());
  REQUIRE(a.pore_field.network.pores.size() > 2);
  io::CheckpointData saved;
  io::save_model(saved, a);
  const std::string text = saved.serialise();

  GranularModel b = make();  // what a resumed run has before it restores
  io::restore_model(io::CheckpointData::parse(text, "c.wgc"), b);
  io::CheckpointData again;
  io::save_model(again, b);
  CHECK(again.serialise() == text);
  // And what the model computes from it is the same to the bit.
  CHECK(b.total_water() == a.total_water());
  CHECK(b.total_air() == a.total_air());
  CHECK(b.unbalanced_force_ratio() == a.unbalanced_force_ratio());
  a.evaluate_explicit_forces(5e-9);
  b.evaluate_explicit_forces(5e-9);
  for (std::size_t k = 0; k < a.force.size(); ++k) {
    CHECK(b.force[k].x == a.force[k].x);
    CHECK(b.force[k].y == a.force[k].y);
  }
}
