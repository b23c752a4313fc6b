// The quasi-static integrator's mechanics core (quasistatic/*.hpp, issue 14): the pair law's
// return mapping and tangent, closed-form pairs, the floppy-mode treatment and a 40-grain path
// against the dynamic integrators.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "temp_dir.hpp"
#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/model/granular_model.hpp"
#include "wetgrain/model/loading_path.hpp"
#include "wetgrain/model/sample.hpp"
#include "wetgrain/quasistatic/pair_law.hpp"
#include "wetgrain/quasistatic/quasistatic_solver.hpp"
#include "system_test_helpers.hpp"

using namespace wetgrain;
using namespace wetgrain::quasistatic;

namespace {

constexpr double kSuction = 90e3;

// The uniform-mode meniscus force at a gap (toroidal bridge at the suction), with its slope.
bool meniscus(double r1, double r2, double gap, double& force, double& slope) {
  capillary::PairGeometry g;
  g.r1 = r1;
  g.r2 = r2;
  g.gap = gap;
  capillary::BridgeDerivatives d;
  try {
    const capillary::BridgeState b = capillary::toroidal_from_suction(g, kSuction, &d);
    force = b.force;
    slope = d.dforce_dgap_at_suction;
    return gap <= capillary::lian_rupture_distance(b.volume, 0.0);
  } catch (const capillary::NoBridge&) {
    return false;
  }
}

// Two grains of 20 um, grain 1 above grain 0 at `overlap`, with (wet) or without a meniscus.
GranularModel pair_model(double overlap, bool wet) {
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6;
  GranularModel m;
  m.particles.add({0.0, 0.0}, r, law.density);
  m.particles.add({0.0, 2.0 * r - overlap}, r, law.density);
  m.settings.law = law;
  m.settings.water_mode = wet ? WaterMode::uniform : WaterMode::dry;
  m.settings.suction = wet ? kSuction : 0.0;
  m.settings.friction = law.friction;
  m.apply_boundary_stress = false;
  m.thickness = 2.0 * r;
  m.update_neighbours(true);
  REQUIRE(m.contacts.size() == 1);
  m.contacts[0].max_overlap = std::max(overlap, 0.0);
  m.contacts[0].has_meniscus = wet;
  return m;
}

Controls pair_controls(bool wet) { return Controls{0.0, 0.0, wet ? kSuction : 0.0, 0.5}; }

// A sample of the repository (a path below its root) at point A: stiff grains, menisci at the
// uniform suction, p = 2 kPa, the forces and the boundary of its state.
GranularModel model_of(const std::string& sample_path) {
  GranularModel m = testing::repository_sample(sample_path, ContactParameters::stiff(), kSuction, 2e3);
  m.evaluate_explicit_forces(0.0);
  m.update_boundary();
  return m;
}

GranularModel sample_model() { return model_of("tests/data/small_40.sample"); }

LoadingPath first_ramp() {
  return LoadingPath::parse(Controls{2e3, 0.0, kSuction, 0.5}, {"ramp 10us p=6kPa", "hold 60us min=5us"});
}

}  // namespace

TEST_CASE("pair law: the Jacobian of the return mapping matches finite differences on every branch", "[quasistatic]") {
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6, mu = 0.5;
  const Vec2 branch{1e-7, 2.0 * r - 2e-9};  // committed overlap ~2 nm, slightly tilted
  struct Case {
    const char* name;
    PairHistory h;
    std::vector<double> du;
    bool unloading, sliding;
  };
  const double d0 = norm(branch), delta0 = 2.0 * r - d0;
  // du: (dx_i, dy_i, dth_i, dx_j, dy_j, dth_j); a normal approach of j is -dy_j.
  const std::vector<Case> cases = {
      {"virgin loading, sticking", {delta0, delta0, 1e-10, true}, {1e-11, 2e-11, 1e-7, -3e-11, -3e-10, 2e-7}, false, false},
      {"unloading, sticking", {delta0, delta0 * 1.3, 1e-10, true}, {1e-11, 2e-11, 1e-7, -3e-11, 2e-10, 2e-7}, true, false},
      {"virgin loading, sliding +", {delta0, delta0, 3e-9, true}, {0, 0, 0, -5e-9, -1e-10, 0}, false, true},
      {"unloading, sliding -", {delta0, delta0 * 1.2, -3e-9, true}, {0, 0, 0, 5e-9, 1e-10, 1e-5}, true, true},
      {"dry, virgin loading, sliding", {delta0, delta0, 2e-9, false}, {0, 0, -1e-4, -5e-9, -2e-10, 0}, false, true},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    auto cap = [&](const auto& gap, auto& f) {
      double value = 0.0, slope = 0.0;
      if (!meniscus(r, r, math::value_of(gap), value, slope)) return false;
      f = math::function_of(gap, value, slope);
      return true;
    };
    math::Dual<6> dd[6];
    for (int a = 0; a < 6; ++a) dd[a] = math::Dual<6>::variable(c.du[static_cast<std::size_t>(a)], a);
    const PairTrial<math::Dual<6>> exact = pair_trial(c.h, r, r, branch, law, mu, dd, cap);
    REQUIRE(exact.touching);
    REQUIRE(exact.unloading == c.unloading);
    REQUIRE(exact.sliding == c.sliding);
    // Central differences with steps of 1e-13 m (1e-8 rad): the branch and the stick/slip side
    // are unchanged within them (checked), the truncation error is O(h^2) relative to the 1e-9 m
    // scale of the overlaps (~1e-8), rounding eps |F| / h ~ 1e-16 * 1e-5 N / 1e-13 m ~ 1e-8 N/m
    // against entries of ~1e3 N/m: a relative tolerance of 1e-6 of the block's largest entry.
    double largest = 0.0, worst = 0.0;
    for (int a = 0; a < 6; ++a) {
      const double h = a == 2 || a == 5 ? 1e-8 : 1e-13;
      std::vector<double> up = c.du, dn = c.du;
      up[static_cast<std::size_t>(a)] += h;
      dn[static_cast<std::size_t>(a)] -= h;
      const PairTrial<double> p = pair_trial(c.h, r, r, branch, law, mu, up.data(), cap);
      const PairTrial<double> q = pair_trial(c.h, r, r, branch, law, mu, dn.data(), cap);
      REQUIRE(p.sliding == c.sliding);
      REQUIRE(q.sliding == c.sliding);
      REQUIRE(p.unloading == c.unloading);
      REQUIRE(q.unloading == c.unloading);
      const double fd[4] = {(p.fx_i - q.fx_i) / (2 * h), (p.fy_i - q.fy_i) / (2 * h),
                            (p.torque_i - q.torque_i) / (2 * h), (p.tangential - q.tangential) / (2 * h)};
      const double ad[4] = {exact.fx_i.d(a), exact.fy_i.d(a), exact.torque_i.d(a), exact.tangential.d(a)};
      for (int k = 0; k < 4; ++k) {
        // Moments and forces in one unit: a moment's entries over the radius.
        const double w = k == 2 ? 1.0 / r : 1.0;
        const double col = a == 2 || a == 5 ? 1.0 / r : 1.0;
        largest = std::max(largest, std::fabs(ad[k]) * w * col);
        worst = std::max(worst, std::fabs(ad[k] - fd[k]) * w * col);
      }
    }
    CHECK(worst <= 1e-6 * largest);
    // On the slip side the tangential force is the Coulomb limit exactly, and its tangent is
    // mu dN (no K_S): the two sides' tangents differ.
    if (c.sliding) {
      CHECK_THAT(std::fabs(exact.tangential.value), Catch::Matchers::WithinRel(mu * exact.spring.value, 1e-14));
      for (int a = 0; a < 6; ++a)
        CHECK_THAT(std::fabs(exact.tangential.d(a)), Catch::Matchers::WithinAbs(mu * std::fabs(exact.spring.d(a)), 1e-9));
    }
  }
}

TEST_CASE("pair: a meniscus-bound pair under a normal load lands on the closed-form overlap, loading and unloading",
          "[quasistatic]") {
  // Grain 0 held; grain 1 pressed towards grain 0 by a dead load F, free in x and y, its spin
  // held (rolling over the top of grain 0 under a dead load is an inverted pendulum: Hill's
  // test reports it, and rightly). Closed form: K_N d = F + F_cap(-d) on
  // virgin loading, K_D (d - d_max (1 - K_N/K_D)) = F + F_cap(-d) on unloading, solved by
  // bisection on the bridge function.
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6;
  auto closed_form = [&](double F, double d_max) {
    auto g = [&](double d) {
      double fc = 0.0, slope = 0.0;
      meniscus(r, r, -d, fc, slope);
      const double spring = d >= d_max ? law.normal_stiffness * d
                                       : std::max(0.0, law.unloading_stiffness * (d - d_max * (1 - law.normal_stiffness / law.unloading_stiffness)));
      return spring - F - fc;
    };
    double lo = 0.0, hi = 1e-7;
    REQUIRE(g(lo) < 0.0);
    REQUIRE(g(hi) > 0.0);
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      (g(mid) > 0.0 ? hi : lo) = mid;
    }
    return 0.5 * (lo + hi);
  };
  GranularModel m = pair_model(0.0, true);
  double F = 2e-5;  // N, about 2 nm of overlap on K_N
  QuasiStaticOptions o;
  o.fixed_unknowns = {0, 1, 2, 5};
  o.force_scale = F;
  o.external_load = [&](double, std::vector<Vec2>& f) { f[1] += Vec2{0.0, -F}; };
  QuasiStaticSolver solver(m, o);
  const AdvanceResult loaded = solver.equilibrate(pair_controls(true));
  INFO(loaded.reason);
  REQUIRE(loaded.status == AdvanceResult::Status::reached);
  const double d1 = m.contacts[0].max_overlap;
  const double expected1 = closed_form(F, 0.0);
  // The residual tolerance is 1e-9 of F, i.e. of K_N d: the overlap to ~1e-9 relative; 1e-8 allows
  // for the meniscus's slope.
  CHECK_THAT(-m.contacts[0].gap, Catch::Matchers::WithinRel(expected1, 1e-8));
  CHECK_THAT(d1, Catch::Matchers::WithinRel(expected1, 1e-8));
  CHECK_FALSE(m.contacts[0].unloading);
  CHECK(m.contacts[0].capillary_force > 0.0);
  CHECK(std::fabs(m.particles.position[1].x) < 1e-18);  // no tangential load, no tangential motion

  F = 0.5e-5;  // unload: the K_D branch about the plastic overlap
  const AdvanceResult unloaded = solver.equilibrate(pair_controls(true));
  REQUIRE(unloaded.status == AdvanceResult::Status::reached);
  const double expected2 = closed_form(F, d1);
  CHECK(m.contacts[0].unloading);
  CHECK_THAT(-m.contacts[0].gap, Catch::Matchers::WithinRel(expected2, 1e-8));
  CHECK_THAT(m.contacts[0].max_overlap, Catch::Matchers::WithinRel(d1, 1e-15));
  INFO(solver.stats().to_json());
  CHECK(solver.stats().increments == 2);
}

TEST_CASE("pair: a growing tangential load sticks on the spring, then equilibrium is lost at exactly mu N",
          "[quasistatic]") {
  // Grain 0 held, grain 1 above it with its spin held (so that it cannot roll), pressed down by
  // F_n and pushed along -x (the contact's t = perp(n) = (-1, 0)) by F_t = rate * t. Closed form
  // at the equilibrium geometry (the normal tilts by dx / d ~ 5e-5): T = -F.t and N = -F.n
  // (grain 1's balance, F the load), sticking K_S xi = T; the residual tolerance (1e-9 of F_n)
  // bounds the error. The limit point: at -F.t = mu (-F.n) no equilibrium is left, the increments
  // halve down to the smallest (1e-8 of the path) and advance() reports equilibrium_lost.
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6, Fn = 2e-5, mu = law.friction;
  const double rate = mu * Fn;  // F_t reaches mu F_n at t = 1 s of path time
  GranularModel m = pair_model(Fn / law.normal_stiffness, false);
  QuasiStaticOptions o;
  o.fixed_unknowns = {0, 1, 2, 5};
  o.force_scale = Fn;
  o.initial_increment = 0.05;
  o.max_increment = 0.1;
  o.min_increment = 1e-8;
  o.external_load = [&](double t, std::vector<Vec2>& f) { f[1] += Vec2{-rate * t, -Fn}; };
  QuasiStaticSolver solver(m, o);
  const Controls dry = pair_controls(false);
  const AdvanceResult stick = solver.advance(0.5, [&](double) { return dry; });
  REQUIRE(stick.status == AdvanceResult::Status::reached);
  const Contact& c = m.contacts[0];
  auto load_t = [&](double t) { return dot(Vec2{-rate * t, -Fn}, perp(c.normal)); };
  auto load_n = [&](double t) { return -dot(Vec2{-rate * t, -Fn}, c.normal); };
  CHECK_FALSE(c.sliding);
  CHECK(std::fabs(m.particles.position[1].x) > 1e-9);  // it moved: the tilt is in the check
  CHECK_THAT(c.tangential_force, Catch::Matchers::WithinAbs(load_t(0.5), 1e-9 * Fn));
  CHECK_THAT(c.spring_force, Catch::Matchers::WithinAbs(load_n(0.5), 1e-9 * Fn));
  CHECK_THAT(c.tangential_displacement * law.tangential_stiffness, Catch::Matchers::WithinRel(c.tangential_force, 1e-14));
  CHECK_THAT(c.tangential_force, Catch::Matchers::WithinRel(0.5 * mu * Fn, 1e-3));  // the nominal value, tilt aside
  (void)r;
  const AdvanceResult slide = solver.advance(1.5, [&](double) { return dry; });
  INFO(solver.stats().to_json());
  REQUIRE(slide.status == AdvanceResult::Status::equilibrium_lost);
  // The last equilibrium: T within the residual tolerance and the smallest increment of mu N.
  CHECK(std::fabs(c.tangential_force) <= mu * c.spring_force * (1.0 + 1e-12));
  CHECK(std::fabs(c.tangential_force) >= mu * c.spring_force * (1.0 - 1e-6));
  // ... where the load's own ratio is mu, to the residual tolerance and the smallest increment.
  CHECK_THAT(load_t(slide.t) / load_n(slide.t), Catch::Matchers::WithinRel(mu, 1e-6));
  CHECK(solver.stats().rejected > 0);
}

TEST_CASE("40 grains: the system's Jacobian (contacts, menisci, boundary tractions) matches finite differences",
          "[quasistatic]") {
  GranularModel m = sample_model();
  // Away from the kinks of the law: at the sample's state every contact sits on delta = delta_max
  // (virgin), where central differences straddle K_N and K_D. Histories moved off them: half the
  // contacts unloading (delta_max 1.5 delta), half loading (delta_max 0.5 delta), xi at a third of
  // the Coulomb limit.
  for (std::size_t k = 0; k < m.contacts.size(); ++k) {
    Contact& c = m.contacts[k];
    if (!c.touching()) continue;
    c.max_overlap = (k % 2 ? 1.5 : 0.5) * (-c.gap);
    c.tangential_displacement = (k % 3 == 0 ? -1.0 : 1.0) * m.settings.law.friction * c.spring_force / (3.0 * m.settings.law.tangential_stiffness);
  }
  QuasiStaticSolver solver(m);
  const Controls c{4e3, 0.2, kSuction, 0.5};
  std::vector<double> du(3 * m.particles.size(), 0.0);
  // Central differences with steps of 1e-6 of the unknowns' scales (a typical overlap / 1e6): no
  // contact changes branch within them; the truncation error is O(1e-12), rounding ~1e-10
  // relative: a tolerance of 1e-6 relative to each row's largest entry.
  CHECK(solver.jacobian_error(du, c) <= 1e-6);
  // Away from the committed state: a deterministic pattern of increments of 1e-11 m.
  for (std::size_t k = 0; k < du.size(); ++k) du[k] = (k % 3 == 2 ? 1e-7 : 1e-11) * std::sin(1.0 + static_cast<double>(k));
  CHECK(solver.jacobian_error(du, c) <= 1e-6);
}

TEST_CASE("40 grains: a solver's kept meniscus answers never outlive the suction or the gap they were for",
          "[quasistatic]") {
  // The solver keeps each pair's last bridge (the residual, the Jacobian and the commit ask for it
  // at the same gap). Asked again at another suction, or at the same suction after another gap, its
  // residual must be the one a fresh solver computes there, to the bit.
  GranularModel m = sample_model();
  QuasiStaticSolver solver(m);
  const Controls wet{4e3, 0.2, 10e3, 0.5}, dry{4e3, 0.2, kSuction, 0.5};
  std::vector<double> du(3 * m.particles.size(), 0.0), moved(du.size());
  for (std::size_t k = 0; k < du.size(); ++k) moved[k] = (k % 3 == 2 ? 1e-7 : 1e-11) * std::cos(2.0 + static_cast<double>(k));
  const auto fresh = [&](const std::vector<double>& u, const Controls& c) {
    GranularModel copy = sample_model();
    return QuasiStaticSolver(copy).residual(u, c);
  };
  const std::vector<double> first = solver.residual(du, dry);
  CHECK(first == fresh(du, dry));
  const std::vector<double> at_wet = solver.residual(du, wet);
  CHECK(at_wet == fresh(du, wet));
  CHECK(at_wet != first);  // the menisci pull less at 10 kPa: the kept answers were not reused
  CHECK(solver.residual(moved, dry) == fresh(moved, dry));
  CHECK(solver.residual(du, dry) == first);
}

namespace {

struct RunState {
  SampleFile sample;
  double porosity = 0.0;
};

// `wetgrain run` on the first ramp of tests/data/small_loading.ini with an integrator.
RunState dynamic_run(const std::string& integrator, const std::string& dir, const std::string& ramp,
                     const std::string& unload = "") {
  std::filesystem::create_directories(dir);
  const std::string scene = dir + "/ramp.ini";
  {
    std::ofstream s(scene);
    s << "sample = " << WETGRAIN_SOURCE_DIR << "/tests/data/small_40.sample\nmaterial = stiff\n[water]\nmode = uniform\n"
      << "[path]\ninitial_p = 2kPa\ninitial_suction = 90kPa\nsegment = ramp " << ramp
      << " p=6kPa\nsegment = hold 60us min=5us\n"
      << (unload.empty() ? "" : "segment = ramp " + unload + " p=2kPa\nsegment = hold 60us min=5us\n") << "[output]\ninterval = 1us\n[equilibrium]\nkinetic_energy = 1e-19\n"
      << "unbalanced_force = 1e-3\n";
  }
  const std::string out = dir + "/" + integrator;
  const std::string command = std::string(WETGRAIN_BINARY) + " run " + scene + " --set integrator=" + integrator +
                              " --out " + out + " --overwrite --quiet >/dev/null 2>" + dir + "/err.txt";
  REQUIRE(std::system(command.c_str()) == 0);
  RunState r;
  r.sample = read_sample(out + "/final.sample", ContactParameters::stiff().density);
  GranularModel m;
  m.particles = r.sample.particles;
  m.contacts = r.sample.contacts;
  m.settings.law = ContactParameters::stiff();
  m.settings.suction = kSuction;
  m.thickness = m.particles.mean_diameter();
  m.update_neighbours(true);
  m.evaluate_explicit_forces(0.0);
  m.update_boundary();
  r.porosity = m.measure().boundary.porosity;
  return r;
}

double largest_distance(const Particles& a, const Particles& b) {
  double d = 0.0;
  for (std::size_t g = 0; g < a.size(); ++g) d = std::max(d, norm(a.position[g] - b.position[g]));
  return d;
}

// The same after the best-fitting (least-squares, small) rigid motion of b onto a is taken off:
// a free sample's rigid motion is not decided by equilibrium (the dynamic runs turn slowly under
// the law's net moment; docs in quasistatic_solver.cpp), only its shape is.
double shape_distance(const Particles& a, const Particles& b) {
  const std::size_t n = a.size();
  Vec2 centre, mean;
  for (std::size_t g = 0; g < n; ++g) {
    centre += a.position[g];
    mean += b.position[g] - a.position[g];
  }
  centre *= 1.0 / static_cast<double>(n);
  mean *= 1.0 / static_cast<double>(n);
  double rot = 0.0, rr = 0.0;
  for (std::size_t g = 0; g < n; ++g) {
    const Vec2 x = a.position[g] - centre;
    rot += cross(x, b.position[g] - a.position[g] - mean);
    rr += norm2(x);
  }
  const double omega = rot / rr;
  double d = 0.0;
  for (std::size_t g = 0; g < n; ++g) {
    const Vec2 x = a.position[g] - centre;
    d = std::max(d, norm(b.position[g] - a.position[g] - mean - omega * perp(x)));
  }
  return d;
}

}  // namespace

TEST_CASE("40 grains: the first ramp of small_loading (p 2 -> 6 kPa, hold) against the explicit scheme and CVODE",
          "[quasistatic]") {
  GranularModel m = sample_model();
  const Particles start = m.particles;
  LoadingPath path = first_ramp();
  QuasiStaticOptions o;
  QuasiStaticSolver solver(m, o);
  auto controls = [&](double t) { return path.at(t); };
  const AdvanceResult at0 = solver.equilibrate(path.at(0.0));
  INFO(at0.reason);
  REQUIRE(at0.status == AdvanceResult::Status::reached);
  const Particles at_a = m.particles;
  REQUIRE(solver.advance(10e-6, controls).status == AdvanceResult::Status::reached);
  REQUIRE(solver.advance(70e-6, controls).status == AdvanceResult::Status::reached);
  const double qs_porosity = m.measure().boundary.porosity;
  const QuasiStaticStats& s = solver.stats();
  WARN("quasi-static: " << s.to_json());
  CHECK(s.increments <= 20);  // measured 11 (4 on the ramp, 7 on the hold)
  CHECK(s.rejected == 0);
  WARN("point A re-equilibrated: largest move " << largest_distance(at_a, start) << " m");

  const std::string dir = wetgrain::testing::temp_dir("qs-ramp");
  const RunState ex = dynamic_run("explicit", dir, "10us");
  const RunState cv = dynamic_run("cvode", dir, "10us");
  const double spread = largest_distance(ex.sample.particles, cv.sample.particles);
  const double moved = largest_distance(ex.sample.particles, start);
  const double qs_ex = largest_distance(m.particles, ex.sample.particles);
  const double qs_cv = largest_distance(m.particles, cv.sample.particles);
  WARN("largest displacement over the ramp " << moved << " m; explicit vs CVODE " << spread << " m (shape "
       << shape_distance(ex.sample.particles, cv.sample.particles) << "); quasi-static vs explicit " << qs_ex << " m (shape "
       << shape_distance(m.particles, ex.sample.particles) << "), vs CVODE " << qs_cv << " m (shape "
       << shape_distance(m.particles, cv.sample.particles) << "); porosity qs " << std::setprecision(12) << qs_porosity
       << " explicit " << ex.porosity << " cvode " << cv.porosity);
  // The dynamic runs' final state depends on the ramp's rate (inertia, the dashpots' delay, the
  // unloading of overshooting contacts: CVODE counts 87 unloadings on the 10 us ramp): the
  // quasi-static path is their slow limit. CVODE on slower ramps (cheap: its steps hardly grow).
  const RunState cv100 = dynamic_run("cvode", dir + "/100", "100us");
  const RunState cv1000 = dynamic_run("cvode", dir + "/1000", "1ms");
  const double qs_100 = shape_distance(m.particles, cv100.sample.particles);
  const double qs_1000 = shape_distance(m.particles, cv1000.sample.particles);
  const double rate_effect = shape_distance(cv.sample.particles, cv100.sample.particles);
  WARN("CVODE, ramp 10 us vs 100 us: " << rate_effect << " m; quasi-static vs CVODE ramp 100 us: " << qs_100
       << " m, ramp 1 ms: " << qs_1000 << " m; porosity CVODE 100 us " << std::setprecision(12) << cv100.porosity
       << ", 1 ms " << cv1000.porosity);
  CHECK(qs_ex < 0.1 * moved);
  // Measured (2026-12-17): explicit vs CVODE at 10 us 7.8e-13 m; quasi-static vs CVODE 1.0e-11 m
  // (10 us), 7.6e-13 m (100 us), 4.9e-14 m (1 ms). The quasi-static state is the limit the
  // dynamic runs approach as the ramp slows, and on the 1 ms ramp it agrees within the dynamic
  // integrators' own spread (their 10 us difference; tolerance 2.5e-13 m, five times the measure).
  CHECK(qs_100 < qs_cv);
  CHECK(qs_1000 < qs_100);
  CHECK(qs_1000 <= 2.5e-13);
  CHECK(qs_1000 <= spread);
  CHECK(std::fabs(qs_porosity - cv1000.porosity) <= std::fabs(ex.porosity - cv.porosity) + 1e-10);
}

TEST_CASE("floppy modes: none is singular, the proximal rounds hold a rattler and reach the true equilibrium, "
          "a fixed regularisation biases the answer by alpha",
          "[quasistatic]") {
  LoadingPath path = first_ramp();
  auto controls = [&](double t) { return path.at(t); };
  // A rattler: grain 40, far from the sample (no contact, no meniscus, not on the walk).
  const Vec2 far{1e-3, 1e-3};
  auto rattler_model = [&] {
    GranularModel m = sample_model();
    m.particles.add(far, 20e-6, m.settings.law.density);
    m.update_neighbours(true);
    m.update_boundary();
    return m;
  };
  {
    // No treatment: the rattler's rows are exactly zero, KLU finds the matrix singular.
    GranularModel m = rattler_model();
    QuasiStaticOptions o;
    o.floppy = QuasiStaticOptions::Floppy::none;
    QuasiStaticSolver solver(m, o);
    const AdvanceResult r = solver.advance(1e-6, controls);
    INFO(r.reason);
    CHECK(r.status == AdvanceResult::Status::equilibrium_lost);
  }
  GranularModel with_rattler = rattler_model();
  QuasiStaticSolver rattler_solver(with_rattler);
  const AdvanceResult rattled = rattler_solver.advance(10e-6, controls);
  INFO(rattled.reason);
  REQUIRE(rattled.status == AdvanceResult::Status::reached);
  CHECK(with_rattler.particles.position[40].x == far.x);  // held exactly by the proximal centre
  CHECK(with_rattler.particles.position[40].y == far.y);
  CHECK(with_rattler.particles.angle[40] == 0.0);

  auto run = [&](QuasiStaticOptions::Floppy floppy, double alpha, QuasiStaticStats* stats) {
    GranularModel m = sample_model();
    QuasiStaticOptions o;
    o.floppy = floppy;
    o.proximal_min = alpha;
    o.proximal_initial = std::max(alpha, o.proximal_initial);
    QuasiStaticSolver solver(m, o);
    REQUIRE(solver.advance(10e-6, controls).status == AdvanceResult::Status::reached);
    if (stats != nullptr) *stats = solver.stats();
    // The true residual (with the rigid balance) at the committed state, over the force scale.
    return std::make_pair(m.particles, solver.residual_norm());
  };
  QuasiStaticStats proximal_stats, fixed_stats;
  const auto [proximal, proximal_residual] = run(QuasiStaticOptions::Floppy::proximal, 1e-8, &proximal_stats);
  const auto [fixed_tiny, fixed_tiny_residual] = run(QuasiStaticOptions::Floppy::fixed, 1e-8, &fixed_stats);
  const auto [fixed_big, fixed_big_residual] = run(QuasiStaticOptions::Floppy::fixed, 1e-3, nullptr);
  const Particles start = sample_model().particles;
  const double moved = largest_distance(proximal, start);
  // The rattler's own answer does not disturb the others': the centroid of the rigid modes moved
  // (a 41st grain), which changes the balance at rounding level.
  CHECK(largest_distance(proximal, [&] {
          Particles p = with_rattler.particles;
          p.radius.pop_back(), p.position.pop_back();
          return p;
        }()) <= 1e-6 * moved);
  const double d_tiny = shape_distance(proximal, fixed_tiny), d_big = shape_distance(proximal, fixed_big);
  WARN("ramp 2 -> 6 kPa: largest displacement " << moved << " m; proximal residual " << proximal_residual << " ("
       << proximal_stats.newton_iterations << " iterations, " << proximal_stats.newton_solves << " solves); fixed alpha 1e-8: "
       << d_tiny << " m from it, residual " << fixed_tiny_residual << " (" << fixed_stats.newton_iterations
       << " iterations); fixed alpha 1e-3: " << d_big << " m, residual " << fixed_big_residual);
  CHECK(proximal_residual <= 1e-9);
  // A fixed term alpha K_N du pulls each increment back towards the committed state: a mode of
  // stiffness k by alpha K_N / k. The softest modes of this sample (eigenvalues of the scaled
  // tangent 0.06-0.2 K_N besides the three rigid ones) amplify alpha about tenfold: measured
  // 8.4e-3 of the displacement at alpha = 1e-3 (residual left 4.4e-4 of the force scale), 8e-8 at
  // alpha = 1e-8 (residual 4.4e-9, a rigid drift of the order tolerance / alpha aside). Bounds:
  // between alpha and 20 alpha of the displacement.
  CHECK(d_big <= 20 * 1e-3 * moved);
  CHECK(d_big >= 1e-3 * moved);
  CHECK(fixed_big_residual > 1e-5);
  CHECK(d_tiny <= 20 * 1e-8 * moved + 1e-18);
}

TEST_CASE("40 grains: the tangent at point A has the three rigid-body null modes and is otherwise positive", "[quasistatic]") {
  // Hill's test in the solver (dense Cholesky of sym(-dF/du) + proximal_min C, scaled) passes at
  // every increment of the wet ramp above; here its ingredients: the scaled symmetric tangent's
  // spectrum, three eigenvalues at rounding level (two translations, one rotation; the residual
  // has no component on them after the rigid balance) and the rest positive, the smallest 0.057
  // (measured) of K_N's scale.
  GranularModel m = sample_model();
  QuasiStaticSolver solver(m);
  const int n = 3 * m.particles.count();
  const std::vector<double> du(static_cast<std::size_t>(n), 0.0);
  const Controls c{2e3, 0.0, kSuction, 0.5};
  const std::vector<double> J = solver.dense_jacobian(du, c);
  const double L = solver.force_scale() / m.settings.law.normal_stiffness;
  Eigen::MatrixXd K(n, n);
  for (int r = 0; r < n; ++r) {
    const double sr = solver.force_scale() * (r % 3 == 2 ? m.particles.radius[static_cast<std::size_t>(r / 3)] : 1.0);
    for (int q = 0; q < n; ++q) {
      const double sq = q % 3 == 2 ? L / m.particles.radius[static_cast<std::size_t>(q / 3)] : L;
      K(r, q) = -J[static_cast<std::size_t>(r * n + q)] * sq / sr;
    }
  }
  // Nearly symmetric: no sliding contact; the boundary's isotropic traction is conservative.
  CHECK((K - K.transpose()).norm() <= 1e-5 * K.norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (K + K.transpose()));
  const Eigen::VectorXd ev = es.eigenvalues();
  for (int k = 0; k < 3; ++k) CHECK(std::fabs(ev(k)) <= 1e-10 * ev(n - 1));
  CHECK(ev(3) >= 1e-2);
}

TEST_CASE("40 grains, dry: a deviatoric ramp slips contacts in the return mapping and ends at a limit point with its reason",
          "[quasistatic]") {
  // Without menisci and with rolling free the sample has little strength: from p = 2 kPa the
  // mobilised angle is ramped towards 85 degrees. Hill's test fails from the first increment (a
  // dry packing of discs with free rolling is at best neutral: compressed chains soften the
  // rolling modes), so here it is only counted; Newton then follows the path through contact
  // slips until it fails at the smallest increment: equilibrium is lost (measured near 9.6
  // degrees), the hand-over point to the dynamics, reported with its reason.
  GranularModel m = sample_model();
  m.settings.water_mode = WaterMode::dry;
  QuasiStaticOptions o;
  o.definiteness_ends_advance = false;
  QuasiStaticSolver solver(m, o);
  const LoadingPath path = LoadingPath::parse(Controls{2e3, 0.0, 0.0, 0.5}, {"ramp 100us phi=85deg"});
  const AdvanceResult r = solver.advance(100e-6, [&](double t) { return path.at(t); });
  const QuasiStaticStats& s = solver.stats();
  WARN("dry deviatoric: " << r.reason << "; phi_mob = " << path.at(r.t).phi_mob * 180 / constants::pi << " deg; " << s.to_json());
  REQUIRE(r.status == AdvanceResult::Status::equilibrium_lost);
  CHECK(r.reason.find("smallest increment") != std::string::npos);
  CHECK(s.slips > 0);
  CHECK(s.increments > 5);
  CHECK(path.at(r.t).phi_mob > 2.0 * constants::pi / 180);
  CHECK(path.at(r.t).phi_mob < 30.0 * constants::pi / 180);
  // The committed state is an equilibrium: the last accepted increment met the tolerance.
  CHECK(solver.residual_norm() <= 1e-9);
  // Every sliding contact sits exactly on the Coulomb limit.
  for (const Contact& c : m.contacts)
    if (c.sliding) CHECK(std::fabs(c.tangential_force) == Approx(m.settings.friction * c.spring_force).epsilon(1e-12));
}

TEST_CASE("40 grains: the whole small_loading path (loading and unloading) against CVODE and the explicit scheme",
          "[quasistatic]") {
  // p 2 -> 6 -> 2 kPa with holds: the unloading puts contacts on the K_D branch about their
  // plastic overlaps. The quasi-static path against the dynamic runs of the scene as written (10 us
  // ramps) and against CVODE with both ramps slowed to 1 ms (their slow limit, as on the first
  // ramp).
  GranularModel m = sample_model();
  const Particles start = m.particles;
  LoadingPath path = LoadingPath::parse(Controls{2e3, 0.0, kSuction, 0.5},
                                        {"ramp 10us p=6kPa", "hold 60us min=5us", "ramp 10us p=2kPa", "hold 60us min=5us"});
  QuasiStaticSolver solver(m);
  auto controls = [&](double t) { return path.at(t); };
  for (double t : path.breakpoints())
    if (t > 0.0) REQUIRE(solver.advance(t, controls).status == AdvanceResult::Status::reached);
  int unloading = 0, touching = 0;
  for (const Contact& c : m.contacts) {
    unloading += c.touching() && c.unloading;
    touching += c.touching();
  }
  const double qs_porosity = m.measure().boundary.porosity;
  const std::string dir = wetgrain::testing::temp_dir("qs-full");
  const RunState ex = dynamic_run("explicit", dir, "10us", "10us");
  const RunState cv = dynamic_run("cvode", dir, "10us", "10us");
  const RunState slow = dynamic_run("cvode", dir + "/slow", "1ms", "1ms");
  const double spread = shape_distance(ex.sample.particles, cv.sample.particles);
  const double qs_slow = shape_distance(m.particles, slow.sample.particles);
  const double qs_cv = shape_distance(m.particles, cv.sample.particles);
  const double moved = largest_distance(m.particles, start);
  WARN("full path: " << solver.stats().to_json() << "; " << unloading << " of " << touching
       << " contacts unloading; residual displacement " << moved << " m; explicit vs CVODE (10 us) " << spread
       << " m; quasi-static vs CVODE 10 us " << qs_cv << " m, vs CVODE 1 ms ramps " << qs_slow << " m; porosity qs "
       << std::setprecision(12) << qs_porosity << " explicit " << ex.porosity << " cvode " << cv.porosity << " cvode 1 ms "
       << slow.porosity);
  CHECK(unloading > touching / 2);
  CHECK(solver.stats().rejected == 0);
  // Measured: 12 increments (the unloading ramp, elastic on K_D, in one), 50 Newton iterations;
  // quasi-static vs CVODE 1 ms ramps 4.8e-14 m, explicit vs CVODE on the scene 7.8e-13 m, porosity
  // 5e-11 apart from the slow CVODE's and 2.4e-9 between the two dynamic runs.
  CHECK(qs_slow < qs_cv);
  CHECK(qs_slow <= 2.5e-13);
  CHECK(qs_slow <= spread);
  CHECK(std::fabs(qs_porosity - slow.porosity) <= std::fabs(ex.porosity - cv.porosity));
}

TEST_CASE("pair: a meniscus-bound pair pulled apart loses equilibrium where the spring goes slack, at F_cap(-delta_p)",
          "[quasistatic]") {
  // A virgin contact at overlap d0 (delta_max = d0) unloads under a growing tensile dead load F:
  // N = F_cap - F on the K_D branch. N reaches 0 at the plastic overlap delta_p = d0 (1 - K_N/K_D);
  // beyond it only the meniscus holds the grain and its attraction falls as the gap opens (a dead
  // load then has no equilibrium): the pull-off force is F_cap at gap -delta_p, closed form from
  // the bridge function. Tolerance 1e-6: the smallest increment (1e-9 of the path) and the
  // residual tolerance are far below.
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6, d0 = 2e-9;
  GranularModel m = pair_model(d0, true);
  double f_slack = 0.0, slope = 0.0;
  REQUIRE(meniscus(r, r, -d0 * (1.0 - law.normal_stiffness / law.unloading_stiffness), f_slack, slope));
  REQUIRE(slope < 0.0);  // the attraction falls as the gap opens
  const double rate = 2.0 * f_slack;  // F(t) = rate t: 2 F* at t = 1
  QuasiStaticOptions o;
  o.fixed_unknowns = {0, 1, 2, 5};
  o.force_scale = f_slack;
  o.initial_increment = 0.02;
  o.max_increment = 0.05;
  o.min_increment = 1e-9;
  o.external_load = [&](double t, std::vector<Vec2>& f) { f[1] += Vec2{0.0, rate * t}; };
  QuasiStaticSolver solver(m, o);
  const Controls wet = pair_controls(true);
  const AdvanceResult r1 = solver.advance(1.0, [&](double) { return wet; });
  INFO(solver.stats().to_json());
  REQUIRE(r1.status == AdvanceResult::Status::equilibrium_lost);
  CHECK_THAT(rate * r1.t, Catch::Matchers::WithinRel(f_slack, 1e-6));
  const Contact& c = m.contacts[0];
  CHECK(c.unloading);
  CHECK(c.spring_force <= 1e-6 * f_slack);
  CHECK(c.has_meniscus);
}

TEST_CASE("pair, dry: a contact that closes within an increment (decided per iterate) lands on F / K_N, then unloads "
          "onto the slack range", "[quasistatic]") {
  // Grain 1 starts 1 nm above grain 0 (a neighbour-list pair, not touching); a dead load F
  // presses it down. The first iterates close the contact (the trial overlap decides), the
  // answer is the virgin branch's d = F / K_N (residual tolerance 1e-9 of F: 1e-8 relative).
  // Unloaded to F = 0, the K_D branch reaches zero force at the plastic overlap d (1 - K_N/K_D),
  // and the slack range below it is a floppy mode: the proximal rounds stop on its edge.
  const ContactParameters law = ContactParameters::stiff();
  GranularModel m = pair_model(-1e-9, false);
  REQUIRE_FALSE(m.contacts[0].touching());
  double F = 2e-5;
  QuasiStaticOptions o;
  o.fixed_unknowns = {0, 1, 2, 3, 5};
  o.force_scale = F;
  o.external_load = [&](double, std::vector<Vec2>& f) { f[1] += Vec2{0.0, -F}; };
  QuasiStaticSolver solver(m, o);
  REQUIRE(solver.equilibrate(pair_controls(false)).status == AdvanceResult::Status::reached);
  const Contact& c = m.contacts[0];
  CHECK(c.touching());
  CHECK(solver.stats().contacts_made == 1);
  const double d1 = F / law.normal_stiffness;
  CHECK_THAT(-c.gap, Catch::Matchers::WithinRel(d1, 1e-8));
  CHECK_THAT(c.max_overlap, Catch::Matchers::WithinRel(d1, 1e-8));
  F = 0.0;
  const AdvanceResult r = solver.equilibrate(pair_controls(false));
  INFO(r.reason << " " << solver.stats().to_json());
  REQUIRE(r.status == AdvanceResult::Status::reached);
  CHECK(c.unloading);
  CHECK(c.spring_force <= 1e-9 * 2e-5);
  CHECK_THAT(-c.gap, Catch::Matchers::WithinRel(d1 * (1.0 - law.normal_stiffness / law.unloading_stiffness), 1e-6));
}

// Not a test (hidden tag): test 6.1 (models/isotropic_loading.ini, 592 stiff grains) followed
// quasi-statically, for the measurements in the session report: increments, iterations, wall time,
// porosity at 10 kPa and after unloading against the explicit scheme's 0.17720 and 0.17721.
TEST_CASE("6.1 quasi-statically (measurement)", "[.][quasistatic_61]") {
  GranularModel m = model_of("models/samples/point_a_stiff.sample");
  WARN("at A (as read): porosity " << std::setprecision(6) << m.measure().boundary.porosity);
  LoadingPath path = LoadingPath::parse(Controls{2e3, 0.0, kSuction, 0.5},
                                        {"hold 20us min=2us", "ramp 100us p=10kPa", "hold 1ms min=5us", "ramp 100us p=2kPa",
                                         "hold 1ms min=5us"});
  QuasiStaticOptions o;
  o.definiteness_ends_advance = false;
  QuasiStaticSolver solver(m, o);
  WARN("at A: residual " << solver.residual_norm() << " of the force scale " << solver.force_scale()
                         << " N; unbalanced force ratio (explicit measure) " << m.unbalanced_force_ratio());
  auto controls = [&](double t) { return path.at(t); };
  const auto bp = path.breakpoints();
  for (std::size_t k = 1; k < bp.size(); ++k) {
    const AdvanceResult r = solver.advance(bp[k], controls);
    WARN("segment " << k << " to t = " << bp[k] << ": status " << static_cast<int>(r.status) << " at " << r.t << " " << r.reason
                    << "; porosity " << std::setprecision(6) << m.measure().boundary.porosity << "; "
                    << solver.stats().increments << " increments, " << solver.stats().newton_iterations << " iterations, "
                    << solver.stats().wall_seconds << " s");
    if (r.status != AdvanceResult::Status::reached) break;
  }
  WARN(solver.stats().to_json());
}

TEST_CASE("pair, liquid water: no meniscus at a submerged contact, an empty one where the solids meet, the "
          "force of its own water, and a rupture that gives the water to the films",
          "[quasistatic]") {
  // Grain 0 held, grain 1 pressed down by a dead load F with its x and spin held: the
  // equilibrium overlap solves K_N d = F + F_cap(d) with the meniscus force at its own water V
  // (toroidal bridge at fixed volume), by bisection; F_cap = 0 while there is no meniscus or it
  // is empty (it gets water at the next flow step, GranularModel::water_flow_step).
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6, F = 2e-5;
  auto liquid_pair = [&](double overlap) {
    GranularModel m = pair_model(overlap, false);
    m.settings.water_mode = WaterMode::liquid;
    m.grain_water.assign(2, 0.0);
    return m;
  };
  QuasiStaticOptions o;
  o.fixed_unknowns = {0, 1, 2, 3, 5};
  o.force_scale = F;
  o.external_load = [&](double, std::vector<Vec2>& f) { f[1] += Vec2{0.0, -F}; };
  const Controls controls{0.0, 0.0, 0.0, 0.5};
  const double dry_overlap = F / law.normal_stiffness;
  {
    GranularModel m = liquid_pair(0.0);
    m.contacts[0].submerged = true;  // a flooded pore took its meniscus
    QuasiStaticSolver solver(m, o);
    REQUIRE(solver.equilibrate(controls).status == AdvanceResult::Status::reached);
    CHECK_FALSE(m.contacts[0].has_meniscus);
    CHECK(m.contacts[0].capillary_force == 0.0);
    CHECK_THAT(-m.contacts[0].gap, Catch::Matchers::WithinRel(dry_overlap, 1e-8));
  }
  GranularModel m = liquid_pair(0.0);
  QuasiStaticSolver solver(m, o);
  REQUIRE(solver.equilibrate(controls).status == AdvanceResult::Status::reached);
  CHECK(m.contacts[0].has_meniscus);  // formed on touching, empty
  CHECK(m.contacts[0].meniscus_volume == 0.0);
  CHECK(m.contacts[0].capillary_force == 0.0);
  CHECK_THAT(-m.contacts[0].gap, Catch::Matchers::WithinRel(dry_overlap, 1e-8));
  // The flow step gives it water V: the pair closes further under its pull.
  const double V = 2e-17;
  m.contacts[0].meniscus_volume = V;
  solver.water_changed();
  REQUIRE(solver.equilibrate(controls).status == AdvanceResult::Status::reached);
  auto g = [&](double d) {
    capillary::PairGeometry pg;
    pg.r1 = pg.r2 = r;
    pg.gap = -d;
    return law.normal_stiffness * d - F - capillary::toroidal_from_volume(pg, V).force;
  };
  double lo = dry_overlap, hi = 1e-7;
  REQUIRE(g(lo) < 0.0);
  REQUIRE(g(hi) > 0.0);
  for (int k = 0; k < 200; ++k) (g(0.5 * (lo + hi)) > 0.0 ? hi : lo) = 0.5 * (lo + hi);
  CHECK_THAT(-m.contacts[0].gap, Catch::Matchers::WithinRel(0.5 * (lo + hi), 1e-8));
  CHECK(m.contacts[0].meniscus_volume == V);  // the mechanics never change the water
  CHECK(m.contacts[0].capillary_force > 0.0);
  CHECK(m.grain_water[0] + m.grain_water[1] == 0.0);
  // Held 1 um apart, beyond Lian's distance for a smaller meniscus (2e-19 m3: 0.58 um), it
  // ruptures: its water, exactly, goes to the two films, half each.
  const double Vr = 2e-19;
  GranularModel apart = liquid_pair(-1e-6);
  apart.contacts[0].has_meniscus = true;
  apart.contacts[0].meniscus_volume = Vr;
  REQUIRE(1e-6 > capillary::lian_rupture_distance(Vr, 0.0));
  QuasiStaticOptions held;
  held.fixed_unknowns = {0, 1, 2, 3, 4, 5};
  held.force_scale = F;
  QuasiStaticSolver apart_solver(apart, held);
  REQUIRE(apart_solver.equilibrate(controls).status == AdvanceResult::Status::reached);
  CHECK_FALSE(apart.contacts[0].has_meniscus);
  CHECK(apart.contacts[0].meniscus_volume == 0.0);
  CHECK(apart.grain_water[0] == 0.5 * Vr);
  CHECK(apart.grain_water[0] + apart.grain_water[1] == Vr);
  CHECK_FALSE(apart.contacts[0].submerged);
}

TEST_CASE("drag: a grain pulled across twenty skins moves at F / D, its neighbour list rebuilt before the solves "
          "that would expire it", "[quasistatic]") {
  // Grain 1 (dry, 20 um) starts 1 um from the fixed grain 0 and a constant force F pulls it away
  // under drag: every overdamped increment D du / h = F moves it by exactly F h / D (no contact,
  // no meniscus), so at T it is F T / D further, to rounding (tolerance 1e-9 relative). It
  // travels 20 skins, 40 lifetimes of the neighbour list (half a skin each), in increments of at
  // most 0.45 skin. The predictor (the last increment, exact here) says when the next increment
  // would take the grain past half the skin, and the list is rebuilt before that solve: no
  // solve is thrown away for an expired list.
  GranularModel m = pair_model(-1e-6, false);
  const double skin = m.skin, D = m.settings.law.global_damping, F = 1e-6;
  const double T = 20.0 * skin * D / F;
  QuasiStaticOptions o;
  o.drag = true;
  o.fixed_unknowns = {0, 1, 2};
  o.force_scale = F;
  o.max_displacement = 0.45 * skin;
  o.initial_increment = 1e-3 * T;
  o.max_increment = T;
  o.min_increment = 1e-9 * T;
  o.external_load = [&](double, std::vector<Vec2>& f) { f[1] += Vec2{0.0, F}; };
  const double y0 = m.particles.position[1].y;
  const int builds0 = m.neighbours.builds();
  QuasiStaticSolver solver(m, o);
  const AdvanceResult r = solver.advance(T, [](double) { return pair_controls(false); });
  INFO(r.reason << " " << solver.stats().to_json());
  REQUIRE(r.status == AdvanceResult::Status::reached);
  CHECK_THAT(m.particles.position[1].y - y0, Catch::Matchers::WithinRel(F * T / D, 1e-9));
  CHECK(std::fabs(m.particles.position[1].x) < 1e-12 * skin);
  CHECK(m.neighbours.builds() - builds0 >= 39);
  for (const std::string& why : solver.stats().reasons) CHECK(why.find("expired") == std::string::npos);
}
