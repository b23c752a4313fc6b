// `wetgrain generate-sample`: makes a point-A sample file (docs/theory/mechanics.md, "Point A").
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include "cli.hpp"
#include "wetgrain/io/atomic_file.hpp"
#include "wetgrain/model/sample.hpp"

namespace po = boost::program_options;

namespace wetgrain::app {

int generate_sample_command(int argc, char** argv) {
  po::options_description options(
      "wetgrain generate-sample: point A, normally consolidated. The grains are deposited towards the\n"
      "centre in random order (geometry alone: no contact is loaded), the menisci form at s, the\n"
      "boundary tractions rise from 0 to p (quasi-statically by default, --integrator), and the sample\n"
      "is held until at rest. Options");
  options.add_options()
      ("grains", po::value<int>()->default_value(592), "number of grains (equal numbers of 30, 40, 50 um)")
      ("seed", po::value<std::string>()->default_value("1"), "random seed (the output is deterministic for it)")
      ("material", po::value<std::string>()->default_value("stiff"), "stiff | soft (Table III)")
      ("p", po::value<std::string>()->default_value("2kPa"), "net mean stress at point A")
      ("suction", po::value<std::string>()->default_value("90kPa"), "uniform suction at point A")
      ("protocol", po::value<std::string>()->default_value("membrane"),
       "membrane: a loose random placement pressed by a membrane on its convex hull | deposition: grains "
       "deposited towards the centre, rolling to two supports (geometry alone), then pressed")
      ("dilation", po::value<double>()->default_value(1.08), "membrane: the loose placement is the deposited one moved apart "
       "from the centre by this factor (>= 1); 0: a random sequential placement at --placement-fraction instead")
      ("placement-fraction", po::value<double>()->default_value(0.45), "membrane with --dilation 0: solid fraction of the random placement, in (0, 0.55]")
      ("ramp-time", po::value<std::string>()->default_value("100us"), "the stress rises from 0 to p over this time")
      ("integrator", po::value<std::string>()->default_value("quasistatic"),
       "quasistatic: the membrane protocol with the quasi-static integrator with drag (no inertia, so no "
       "impact loads a contact beyond what (p, s) holds): to rest at --preload-fraction p, then the stress "
       "raised to p over --ramp-time and to rest again | explicit: the explicit scheme raises the stress to p "
       "and holds it until at rest (at most 2 ms; the samples of sessions 4-9)")
      ("preload-fraction", po::value<double>()->default_value(0.9),
       "quasistatic: the stress of the first rest over p, in [0.5, 1)")
      ("path-tolerance", po::value<double>()->default_value(0.25),
       "quasistatic: no grain moves more than this fraction of the neighbour list's skin in one increment, in (0, 0.45]")
      ("skin", po::value<double>()->default_value(0.05),
       "the neighbour list's skin over the mean diameter, in (0, 0.5]: with the quasi-static integrator a grain may "
       "move --path-tolerance times it in one increment")
      ("rest-chunk", po::value<double>()->default_value(0.1),
       "quasistatic: the rests advance in chunks (their largest increment) of this fraction of the 0.1 ms creep window, in (0, 1]")
      ("linear-solver", po::value<std::string>()->default_value("auto"),
       "quasistatic: the Newton matrix's sparse LU: auto (umfpack above 1000 grains, else klu) | klu | umfpack")
      ("ordering", po::value<std::string>()->default_value("amd"), "quasistatic with klu: KLU's ordering: amd | colamd")
      ("out", po::value<std::string>(), "sample file to write (required)")
      ("help", "this help");
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm)) return 0;
  if (!vm.count("out")) throw CliError("--out is required (the sample file to write)");
  GeneratorSettings g;
  g.grains = vm["grains"].as<int>();
  if (g.grains < 3 || g.grains > 100000) {
    throw CliError("--grains " + option_text(vm, "grains") + ": expected at least 3 and at most 100000");
  }
  {
    // Boost reads "-1" as the unsigned 4294967295; a seed is written as digits only.
    const std::string seed = vm["seed"].as<std::string>();
    if (seed.empty() || seed.size() > 10 || seed.find_first_not_of("0123456789") != std::string::npos ||
        std::stoull(seed) > 4294967295ULL) {
      throw CliError("--seed '" + seed + "': expected a whole number in [0, 4294967295]");
    }
    g.seed = static_cast<unsigned>(std::stoull(seed));
  }
  if (vm["out"].as<std::string>().empty()) throw CliError("--out '': expected the name of the sample file to write");
  g.p = quantity_option(vm, "p", units::Dimension::pressure);
  g.suction = quantity_option(vm, "suction", units::Dimension::pressure);
  if (!(g.p > 0.0)) throw CliError("--p " + option_text(vm, "p") + ": expected a positive pressure");
  if (!(g.suction >= 0.0)) throw CliError("--suction " + option_text(vm, "suction") + ": expected a non-negative pressure");
  const std::string protocol = vm["protocol"].as<std::string>();
  if (protocol == "membrane") {
    g.protocol = GeneratorSettings::Protocol::membrane;
  } else if (protocol == "deposition") {
    g.protocol = GeneratorSettings::Protocol::deposition;
  } else {
    throw CliError("--protocol " + protocol + ": expected membrane or deposition");
  }
  g.placement_fraction = vm["placement-fraction"].as<double>();
  g.dilation = vm["dilation"].as<double>();
  g.ramp_time = quantity_option(vm, "ramp-time", units::Dimension::time);
  if (!(g.ramp_time > 0.0 && g.ramp_time <= 1e-2)) throw CliError("--ramp-time " + option_text(vm, "ramp-time") + ": expected a time in (0, 10 ms]");
  if (!(g.dilation == 0.0 || (g.dilation >= 1.0 && g.dilation <= 3.0))) {
    throw CliError("--dilation " + option_text(vm, "dilation") + ": expected 0 or a factor in [1, 3]");
  }
  if (!(g.placement_fraction > 0.0 && g.placement_fraction <= 0.55)) {
    throw CliError("--placement-fraction " + option_text(vm, "placement-fraction") + ": expected a value in (0, 0.55]");
  }
  const std::string integrator = vm["integrator"].as<std::string>();
  if (integrator == "quasistatic") {
    g.integrator = GeneratorSettings::Integrator::quasistatic;
  } else if (integrator == "explicit") {
    g.integrator = GeneratorSettings::Integrator::explicit_scheme;
  } else {
    throw CliError("--integrator " + integrator + ": expected quasistatic or explicit");
  }
  if (g.integrator == GeneratorSettings::Integrator::quasistatic && g.protocol == GeneratorSettings::Protocol::deposition) {
    throw CliError("--protocol deposition: the quasi-static preparation is for the membrane protocol; add --integrator explicit");
  }
  g.preload_fraction = vm["preload-fraction"].as<double>();
  if (!(g.preload_fraction >= 0.5 && g.preload_fraction < 1.0)) {
    throw CliError("--preload-fraction " + option_text(vm, "preload-fraction") + ": expected a fraction in [0.5, 1)");
  }
  g.path_tolerance = vm["path-tolerance"].as<double>();
  if (!(g.path_tolerance > 0.0 && g.path_tolerance <= 0.45)) {
    throw CliError("--path-tolerance " + option_text(vm, "path-tolerance") +
                   ": expected a fraction of the skin in (0, 0.45] (an increment must leave the neighbour list valid)");
  }
  g.skin = vm["skin"].as<double>();
  if (!(g.skin > 0.0 && g.skin <= 0.5)) {
    throw CliError("--skin " + option_text(vm, "skin") + ": expected a fraction of the mean diameter in (0, 0.5]");
  }
  g.rest_chunk = vm["rest-chunk"].as<double>();
  if (!(g.rest_chunk > 0.0 && g.rest_chunk <= 1.0)) {
    throw CliError("--rest-chunk " + option_text(vm, "rest-chunk") + ": expected a fraction of the creep window in (0, 1]");
  }
  // The parsers' messages name the value and the choices; the option is named here.
  try {
    g.ordering = ordering_named(vm["ordering"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw CliError(std::string("--ordering ") + e.what());
  }
  try {
    g.linear_solver = linear_solver_named(vm["linear-solver"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw CliError(std::string("--linear-solver ") + e.what());
  }
  ContactParameters law;
  try {
    law = ContactParameters::by_name(vm["material"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw CliError(std::string("--material: ") + e.what());
  }
  const auto start = std::chrono::steady_clock::now();
  const SampleFile sample = generate_sample(g, law, [&](double t, const char* phase, double value) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\rgenerate-sample: t = %.4g s  %-10s  %s %.3g  (%.0f s wall)   ", t, phase,
                 "kinetic energy [J]", value, wall);
  });
  std::fprintf(stderr, "\n");
  io::write_file_atomically(vm["out"].as<std::string>(), format_sample(sample));
  std::printf("%s\n", sample.header.back().c_str());
  return 0;
}

}  // namespace wetgrain::app
