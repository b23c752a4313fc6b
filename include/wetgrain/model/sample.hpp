#pragma once
// Sample files: the grains of an equilibrated state (point A of every test, MODEL.md section 2)
// with their contact histories, so that every scene starts from the same grains; and the
// generator that makes them.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "wetgrain/model/granular_model.hpp"

namespace wetgrain {

struct SampleFile {
  std::vector<std::string> header;  // comment lines describing how it was made
  Particles particles;
  std::vector<Contact> contacts;    // histories only (i, j, xi, delta_max, meniscus)
};

// Text format, one record per line, SI, exact round trip of doubles:
//   # comments
//   wetgrain-sample 1
//   grains N
//   id x y radius angle vx vy spin            (N lines)
//   contacts M
//   i j tangential_displacement max_overlap has_meniscus   (M lines)
// Masses come from `density` at load time.
//
// Reading checks the file as a state, not only as text: ids are the integers 0..N-1 in order,
// every line has exactly its columns, numbers are finite decimals (no hex, inf or nan), N >= 2,
// radii lie in [1e-9, 0.1] m, no two grains coincide or overlap by the smaller radius, and a
// contact row carries a spring history only between touching grains, a meniscus only across a
// gap below the smaller radius, max_overlap in [0, smaller radius). Files above max_sample_bytes,
// devices and pipes are refused unread.
std::string format_sample(const SampleFile& sample);
constexpr double min_sample_radius = 1e-9, max_sample_radius = 0.1;  // [m]
constexpr std::size_t max_sample_bytes = std::size_t{256} << 20;
// Throws std::runtime_error "FILE:LINE: what was expected" on any malformed line (and
// io::InputFileError, also a runtime_error, on a file that cannot be read).
SampleFile read_sample(const std::string& path, double density);
SampleFile parse_sample(const std::string& text, const std::string& name, double density);

struct GeneratorSettings {
  int grains = 592;
  unsigned seed = 1;
  std::vector<double> diameters{30e-6, 40e-6, 50e-6};  // equal numbers of each (MODEL.md section 2)
  double placement_fraction = 0.45;  // solid fraction of the loose random placement
  double gathering_acceleration = 2e4;  // central field that brings the grains together [m/s^2]
  double gathering_time = 1e-4;        // [s], at least; on until every grain is in one cluster
  double p = 2e3;                      // point A
  double suction = 90e3;
  double max_settle_time = 1e-3;       // [s]
  double kinetic_energy_threshold = 1e-16;  // [J]
  double unbalanced_threshold = 1e-2;
  double time_step = 0.0;              // 0: half the critical step for six contacts a grain
};

// Random loose placement inside a circle, deterministic for the seed; gathering under a central
// field (no global damping, so that it takes ~1e-4 s); then isotropic compaction at p and s under
// boundary tractions until the kinetic energy and the unbalanced forces have died out.
// `progress(t, phase, value)` is called now and then: value is the number of grains in the bonded
// cluster while gathering, the kinetic energy [J] while compacting.
SampleFile generate_sample(const GeneratorSettings& settings, const ContactParameters& law,
                           const std::function<void(double, const char*, double)>& progress = {});

}  // namespace wetgrain
