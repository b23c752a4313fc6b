// The cost of one Newton-matrix factorisation on a sample, with and without the Schur complement
// on the velocities (docs/theory/integration.md): M = I - gamma J at the sample's initial state,
// KLU with AMD ordering and the driver's pivot tolerance; the Schur complement S folds each
// position column into its velocity's, times gamma.
//   build/bench/bench_newton_matrix models/samples/point_a_stiff.sample [uniform|liquid]
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <klu.h>

#include "wetgrain/model/sample.hpp"
#include "wetgrain/system/mechanics_system.hpp"

using namespace wetgrain;

namespace {

void factor(const char* what, std::int64_t n, std::vector<std::int64_t>& p, std::vector<std::int64_t>& i,
            std::vector<double>& x) {
  klu_l_common common;
  klu_l_defaults(&common);
  common.ordering = 0;
  common.tol = 1e-6;
  klu_l_symbolic* symbolic = klu_l_analyze(n, p.data(), i.data(), &common);
  klu_l_numeric* numeric = klu_l_factor(p.data(), i.data(), x.data(), symbolic, &common);
  const int repeats = 20;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < repeats; ++k) klu_l_refactor(p.data(), i.data(), x.data(), symbolic, numeric, &common);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / repeats;
  std::printf("| %s | %lld | %zu | %lld | %.2f |\n", what, static_cast<long long>(n), i.size(),
              static_cast<long long>(numeric->lnz + numeric->unz), ms);
  klu_l_free_numeric(&numeric, &common);
  klu_l_free_symbolic(&symbolic, &common);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_newton_matrix SAMPLE [uniform|liquid]\n");
    return 2;
  }
  const bool liquid = argc > 2 && std::string(argv[2]) == "liquid";
  const ContactParameters law = ContactParameters::stiff();
  const SampleFile sample = read_sample(argv[1], law.density);
  GranularModel m;
  m.particles = sample.particles;
  m.contacts = sample.contacts;
  m.settings.law = law;
  m.settings.water_mode = liquid ? WaterMode::liquid : WaterMode::uniform;
  m.settings.suction = 90e3;
  m.thickness = m.particles.mean_diameter();
  m.update_neighbours(true);
  m.update_boundary();
  m.evaluate_explicit_forces(0.0);
  m.update_boundary();
  if (liquid) m.initialise_liquid(90e3);
  Controls c;
  c.p = 2e3;
  c.suction = 90e3;
  c.friction = 0.5;
  MechanicsSystem system(m, [&](double) { return c; }, 1e-12);
  const int n = system.size();
  const SparsityPattern& pattern = system.pattern();
  std::vector<double> y(n), jacobian(pattern.nonzeros());
  system.state(y.data());
  system.jacobian(0.0, y.data(), jacobian.data());
  const double gamma = 1e-8;  // h beta of a typical step [s]
  std::vector<std::int64_t> p(pattern.row_start), i(pattern.columns);
  std::vector<double> x(jacobian.size());
  for (int r = 0; r < n; ++r) {
    for (std::int64_t k = p[r]; k < p[r + 1]; ++k) x[k] = (i[k] == r ? 1.0 : 0.0) - gamma * jacobian[k];
  }
  std::printf("# %s, %s water: one KLU refactorisation of the Newton matrix (AMD, pivot tolerance 1e-6)\n", argv[1],
              liquid ? "liquid" : "uniform");
  std::printf("| matrix | unknowns | entries | L+U entries | refactorisation ms |\n|---|---|---|---|---|\n");
  factor("I - gamma J", n, p, i, x);
  std::vector<int> reduced(n, -1), velocity(n, -1);
  for (const auto& [position, v] : system.kinematic_pairs()) velocity[position] = v;
  int next = 0;
  for (int k = 0; k < n; ++k) {
    if (velocity[k] < 0) reduced[k] = next++;
  }
  std::vector<std::int64_t> sp{0}, si;
  std::vector<double> sx;
  for (int r = 0; r < n; ++r) {
    if (reduced[r] < 0) continue;
    std::map<int, double> row;
    for (std::int64_t k = p[r]; k < p[r + 1]; ++k) {
      const int col = static_cast<int>(i[k]);
      if (reduced[col] < 0) {
        row[reduced[velocity[col]]] += gamma * x[k];
      } else {
        row[reduced[col]] += x[k];
      }
    }
    for (const auto& [col, v] : row) {
      si.push_back(col);
      sx.push_back(v);
    }
    sp.push_back(static_cast<std::int64_t>(si.size()));
  }
  factor("Schur complement on the velocities", next, sp, si, sx);
  return 0;
}
