// `wetgrain generate-sample`: makes a point-A sample file (MODEL.md section 2).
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
      "wetgrain generate-sample: random loose placement in a circle, gathering, then isotropic\n"
      "compaction at p and s under boundary tractions until at rest (point A). Options");
  options.add_options()
      ("grains", po::value<int>()->default_value(592), "number of grains (equal numbers of 30, 40, 50 um)")
      ("seed", po::value<std::string>()->default_value("1"), "random seed (the output is deterministic for it)")
      ("material", po::value<std::string>()->default_value("stiff"), "stiff | soft (Table III)")
      ("p", po::value<std::string>()->default_value("2kPa"), "net mean stress at point A")
      ("suction", po::value<std::string>()->default_value("90kPa"), "uniform suction at point A")
      ("out", po::value<std::string>(), "sample file to write (required)")
      ("help", "this help");
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm)) return 0;
  if (!vm.count("out")) throw CliError("--out is required (the sample file to write)");
  GeneratorSettings g;
  g.grains = vm["grains"].as<int>();
  if (g.grains < 3 || g.grains > 100000) {
    throw CliError("--grains " + std::to_string(g.grains) + ": expected at least 3 and at most 100000");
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
  if (!(g.p > 0.0)) throw CliError("--p: expected a positive pressure");
  if (!(g.suction >= 0.0)) throw CliError("--suction: expected a non-negative pressure");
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
                 std::string(phase) == "gathering" ? "grains in the cluster" : "kinetic energy [J]", value, wall);
  });
  std::fprintf(stderr, "\n");
  io::write_file_atomically(vm["out"].as<std::string>(), format_sample(sample));
  std::printf("%s\n", sample.header.back().c_str());
  return 0;
}

}  // namespace wetgrain::app
