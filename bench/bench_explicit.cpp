// Benchmark: throughput of the paper's explicit scheme (particle-steps per second) on a sample at
// point A, dry and with menisci at the uniform suction (90 kPa), at the stiff material's default explicit step (ContactParameters::explicit_time_step).
// Run: build/bench/bench_explicit models/samples/point_a_stiff.sample [steps]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/model/sample.hpp"

using namespace wetgrain;

namespace {
double run(const SampleFile& sample, WaterMode mode, long steps, double* per_step_us, double* dt) {
  GranularModel m;
  m.particles = sample.particles;
  m.contacts = sample.contacts;
  m.settings.law = ContactParameters::stiff();
  m.settings.water_mode = mode;
  m.settings.suction = 90e3;
  m.settings.friction = m.settings.law.friction;
  m.thickness = m.particles.mean_diameter();
  m.stress.p = 2e3;
  m.update_neighbours(true);
  m.update_boundary();
  ExplicitScheme scheme(m, m.settings.law.explicit_time_step);
  *dt = scheme.time_step();
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) scheme.step(static_cast<double>(k) * scheme.time_step());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  *per_step_us = wall / static_cast<double>(steps) * 1e6;
  return static_cast<double>(steps) * static_cast<double>(m.particles.size()) / wall;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_explicit SAMPLE_FILE [steps]\n");
    return 2;
  }
  const long steps = argc > 2 ? std::atol(argv[2]) : 20000;
  const SampleFile sample = read_sample(argv[1], ContactParameters::stiff().density);
  double dry_us = 0, wet_us = 0, dt = 0;
  const double dry = run(sample, WaterMode::dry, steps, &dry_us, &dt);
  const double wet = run(sample, WaterMode::uniform, steps, &wet_us, &dt);
  std::printf("explicit scheme, %zu grains, %ld steps of %g s each\n", sample.particles.size(), steps, dt);
  std::printf("dry:                 %.3g particle-steps/s (%.1f us/step)\n", dry, dry_us);
  std::printf("uniform s = 90 kPa:  %.3g particle-steps/s (%.1f us/step)\n", wet, wet_us);
  return 0;
}
