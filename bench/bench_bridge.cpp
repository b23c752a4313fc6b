// Benchmark: one toroidal bridge evaluation, (geometry, V) -> s, F and their derivatives, the call
// every meniscus makes in every right-hand-side evaluation; and (geometry, s) -> V, F for menisci
// at prescribed suction. Run: build/bench/bench_bridge [repeats]
// Prints nanoseconds per evaluation over a population of menisci like a sample's: three grain
// sizes, gaps from over- to quasi-contact, suctions 5-200 kPa.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "wetgrain/capillary/toroidal_bridge.hpp"

using namespace wetgrain::capillary;

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 200;
  std::mt19937 rng(1);
  const double radii[3] = {15e-6, 20e-6, 25e-6};
  std::uniform_int_distribution<int> pick(0, 2);
  std::uniform_real_distribution<double> gap(-0.3e-6, 0.3e-6), log_s(std::log(5e3), std::log(2e5));
  std::vector<PairGeometry> geometry;
  std::vector<double> volume, suction;
  while (geometry.size() < 1500) {  // ~1500 menisci in a 592-grain sample
    PairGeometry g;
    g.r1 = radii[pick(rng)];
    g.r2 = radii[pick(rng)];
    g.gap = gap(rng);
    const double s = std::exp(log_s(rng));
    try {
      const BridgeState b = toroidal_from_suction(g, s);
      geometry.push_back(g);
      volume.push_back(b.volume);
      suction.push_back(s);
    } catch (const NoBridge&) {
    }
  }
  using clock = std::chrono::steady_clock;
  double checksum = 0.0;
  BridgeDerivatives d;
  auto t0 = clock::now();
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t i = 0; i < geometry.size(); ++i) {
      const BridgeState b = toroidal_from_volume(geometry[i], volume[i], &d);
      checksum += b.force + d.dforce_dgap_at_volume * 1e-12;
    }
  }
  auto t1 = clock::now();
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t i = 0; i < geometry.size(); ++i) {
      const BridgeState b = toroidal_from_suction(geometry[i], suction[i], &d);
      checksum += b.force;
    }
  }
  auto t2 = clock::now();
  const double n = static_cast<double>(repeats) * static_cast<double>(geometry.size());
  const double ns_volume = std::chrono::duration<double, std::nano>(t1 - t0).count() / n;
  const double ns_suction = std::chrono::duration<double, std::nano>(t2 - t1).count() / n;
  std::printf("bridge evaluations: %zu menisci x %d repeats (checksum %.6e)\n", geometry.size(), repeats, checksum);
  std::printf("toroidal_from_volume  + derivatives: %8.1f ns/evaluation\n", ns_volume);
  std::printf("toroidal_from_suction + derivatives: %8.1f ns/evaluation\n", ns_suction);
  std::printf("one right-hand side of 1500 menisci (volume given): %.1f us\n", ns_volume * 1.5);
  return 0;
}
