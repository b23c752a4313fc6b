#pragma once
// Sample files: the grains of an equilibrated state (point A of every test,
// docs/theory/model.md §2) with their contact histories, so that every scene starts from the same
// grains; and the generator that makes them.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "wetgrain/integrators/newton_solver.hpp"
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
  std::vector<double> diameters{30e-6, 40e-6, 50e-6};  // equal numbers of each
  double p = 2e3;                      // point A
  double suction = 90e3;
  enum class Protocol { membrane, deposition };
  Protocol protocol = Protocol::membrane;
  double placement_fraction = 0.45;    // membrane with dilation 0: solid fraction of the random placement
  double dilation = 1.08;              // membrane: the deposited grains moved apart by this factor
  double max_compaction_time = 2e-2;   // membrane: at most this long to one bonded cluster [s]
  double straggler_speed = 0.05;       // membrane: a grain outside the cluster is drawn in at least this fast [m/s]
  double ramp_time = 1e-4;             // the boundary tractions rise 0 -> p over this [s]
  double max_settle_time = 2e-3;       // at most this long at p [s]
  double kinetic_energy_threshold = 1e-16;  // [J]
  double unbalanced_threshold = 1e-2;
  double porosity_rate = 0.05;         // creep test: |dn| < rate x window [1/s] ...
  double creep_window = 1e-4;          // ... over the last window [s]
  double time_step = 0.0;              // 0: the material's explicit step (ContactParameters)
  // The integrator of the preparation. quasistatic (the default): the membrane protocol with the
  // quasi-static integrator with drag (overdamped increments, no inertia), the tractions raised to
  // preload_fraction x p, the sample followed to rest there, the tractions raised to p over
  // ramp_time and the sample followed to rest again: the last thing that loads the contacts is that
  // monotonic rise to p. explicit: the explicit scheme raises the stress to p and holds it until at
  // rest or for at most max_settle_time (the samples of sessions 4-9).
  enum class Integrator { explicit_scheme, quasistatic };
  Integrator integrator = Integrator::quasistatic;
  double preload_fraction = 0.9;       // quasistatic: the stress of the first rest over p
  double max_quasistatic_time = 0.1;   // quasistatic: at most this much path time to each rest [s]
  // quasistatic: no grain moves more than this fraction of the neighbour list's skin in one
  // increment (the quasi-static integrator's path tolerance; at most 0.45: an increment that
  // expires the list is solved again on a list rebuilt at its start, valid for half the skin).
  double path_tolerance = 0.25;
  // The neighbour list's skin over the mean diameter (the model's default, 0.05). A larger skin
  // lets an increment move a grain further (path_tolerance x skin) for more candidate pairs.
  double skin = 0.05;
  // quasistatic: the rests advance in chunks of this fraction of creep_window, their largest
  // increment; the creep test reads the porosity at each chunk's end.
  double rest_chunk = 0.1;
  NewtonOptions::LinearSolver linear_solver = NewtonOptions::LinearSolver::automatic;  // quasistatic: the LU
  NewtonOptions::Ordering ordering = NewtonOptions::Ordering::amd;  // quasistatic: KLU's ordering
};

// Point A, normally consolidated (docs/theory/mechanics.md, "Point A"): the grains are deposited
// towards the centre in random order (deterministic for the seed; model/deposition.hpp), geometry
// alone, so that no contact is loaded; the membrane protocol (the default) then moves them apart by
// `dilation` and presses them with tractions rising from 0 to p on the convex hull of the centres
// until they form one bonded cluster, then on its outer face (the deposition protocol uses the
// outer face from the start); the menisci at s form wherever grains touch, and the sample is held
// at (p, s) until at rest. No stage loads the grains beyond (p, s).
// `progress(t, phase, value)` is called now and then with the kinetic energy [J].
SampleFile generate_sample(const GeneratorSettings& settings, const ContactParameters& law,
                           const std::function<void(double, const char*, double)>& progress = {});

// What point A is like (kept in the sample header): porosity, coordination, the share of solid
// contacts on the virgin branch (overlap within 1 % of its largest), the largest overlap over the
// pair's mean diameter, the sample's equivalent diameter sqrt(4 A / pi), and the closed pores' sizes.
struct PointAReport {
  int grains = 0, cluster = 0, solid_contacts = 0, virgin_contacts = 0, closed_pores = 0;
  double porosity = 0.0, coordination = 0.0, largest_overlap = 0.0, diameter = 0.0;
  double pore_median = 0.0, pore_p90 = 0.0, pore_largest = 0.0;  // equivalent diameters [m]
};
PointAReport describe_point_a(const GranularModel& model);
std::string format_point_a_report(const PointAReport& report);

}  // namespace wetgrain
