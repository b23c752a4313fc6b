// Sample files and the point-A generator (docs/theory/model.md §2; docs/theory/mechanics.md, "Point A").
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "wetgrain/model/sample.hpp"

using namespace wetgrain;

namespace {
GeneratorSettings small_settings(unsigned seed) {
  GeneratorSettings g;
  g.grains = 24;
  g.seed = seed;
  g.ramp_time = 2e-5;
  g.max_settle_time = 4e-5;
  return g;
}
// The message parse_sample throws for `text` read as f.sample, or "" when it is accepted.
std::string error_of(const std::string& text) {
  try {
    parse_sample(text, "f.sample", 2650);
  } catch (const std::runtime_error& e) {
    return std::string(e.what());
  }
  return std::string();
}
}  // namespace

TEST_CASE("the generator is deterministic for a seed and differs between seeds", "[sample]") {
  // Soft grains: their explicit step is 20 times the stiff one's, so this test stays cheap.
  const ContactParameters law = ContactParameters::soft();
  const std::string a = format_sample(generate_sample(small_settings(5), law));
  const std::string b = format_sample(generate_sample(small_settings(5), law));
  const std::string c = format_sample(generate_sample(small_settings(6), law));
  CHECK(a == b);
  CHECK(a != c);
  // Equal numbers of each diameter (docs/theory/model.md §2), and a bonded cluster.
  const SampleFile s = parse_sample(a, "generated", law.density);
  int counts[3] = {0, 0, 0};
  for (double r : s.particles.radius) counts[r < 17e-6 ? 0 : (r < 22e-6 ? 1 : 2)]++;
  CHECK(counts[0] == 8);
  CHECK(counts[1] == 8);
  CHECK(counts[2] == 8);
  CHECK(s.contacts.size() >= 12);
  // The header's report describes the state it heads: its contact count is the file's.
  GranularModel m;
  m.particles = s.particles;
  m.contacts = s.contacts;
  m.settings.law = law;
  m.update_neighbours(true);
  m.update_boundary();
  const PointAReport r = describe_point_a(m);
  int touching = 0, virgin = 0;
  for (const Contact& k : m.contacts) {
    touching += k.touching() ? 1 : 0;
    virgin += k.touching() && -k.gap >= 0.99 * k.max_overlap ? 1 : 0;
  }
  CHECK(r.solid_contacts == touching);
  CHECK(r.virgin_contacts == virgin);
  CHECK(r.grains == 24);
  CHECK(s.header.back().find("solid contacts on the virgin branch") != std::string::npos);
}

TEST_CASE("sample files round-trip exactly and reject malformed text with file:line", "[sample]") {
  SampleFile s;
  s.header.push_back("hand-made");
  s.particles.add({1e-5, -2e-5}, 15e-6, 2650);
  s.particles.add({4.5e-5, -2e-5}, 20e-6, 2650);
  s.particles.velocity[1] = {0.1 / 3, -1e-300};
  Contact c;
  c.i = 0;
  c.j = 1;
  c.tangential_displacement = 1.0 / 3e9;
  c.max_overlap = 2e-9;
  c.has_meniscus = true;
  s.contacts.push_back(c);
  const std::string text = format_sample(s);
  const SampleFile back = parse_sample(text, "x", 2650);
  CHECK(format_sample(back) == text);
  CHECK(back.particles.velocity[1].x == s.particles.velocity[1].x);
  CHECK(back.contacts[0].tangential_displacement == c.tangential_displacement);
  CHECK(error_of("hello\n").find("f.sample:1") != std::string::npos);
  const std::string truncated = text.substr(0, text.find("contacts"));
  CHECK(error_of(truncated).find("truncated") != std::string::npos);
  std::string bad_radius = text;
  bad_radius.replace(bad_radius.find(" 1.5e-05 "), 9, " -1.5e-05 ");
  CHECK(error_of(bad_radius).find("positive radius") != std::string::npos);
}

TEST_CASE("sample files are checked as a state: ids, columns, coinciding grains, contacts, overlaps", "[sample]") {
  // Three grains in a row, 0-1 touching (gap 0), 2 well apart; one history row 0-1.
  const std::string head = "wetgrain-sample 1\ngrains 3\n";
  const std::string g0 = "0 0 0 1e-05 0 0 0 0\n", g1 = "1 2e-05 0 1e-05 0 0 0 0\n", g2 = "2 1e-04 0 1e-05 0 0 0 0\n";
  auto text = [&](const std::string& grains, const std::string& contacts) { return head + grains + contacts; };
  const std::string good_contacts = "contacts 1\n0 1 0 1e-09 1\n";
  REQUIRE(error_of(text(g0 + g1 + g2, good_contacts)).empty());
  // An id of 1.0 or 1.5 is not the integer 1 (it used to shift the columns).
  CHECK(error_of(text(g0 + "1.0 2e-05 0 1e-05 0 0 0 0\n" + g2, good_contacts)).find("f.sample:4: expected grain 1") == 0);
  CHECK(error_of(text(g0 + "1.5 2e-05 0 1e-05 0 0 0 0\n" + g2, good_contacts)).find("id the integer 1") != std::string::npos);
  // Exact column counts.
  CHECK(error_of(text(g0 + "1 2e-05 0 1e-05 0 0 0 0 7\n" + g2, good_contacts)).find("8 columns), found 9") != std::string::npos);
  CHECK(error_of(text(g0 + g1 + g2, "contacts 1\n0 1 0 1e-09 1 0\n")).find("5 columns), found 6") != std::string::npos);
  // Hex floats and non-finite numbers.
  CHECK(error_of(text(g0 + "1 0x1p-16 0 1e-05 0 0 0 0\n" + g2, good_contacts)).find("x a finite decimal number") != std::string::npos);
  CHECK(error_of(text(g0 + "1 2e-05 nan 1e-05 0 0 0 0\n" + g2, good_contacts)).find("y a finite decimal number") != std::string::npos);
  // Two grains at one position: file, line and both ids.
  const std::string coincide = error_of(text(g0 + g1 + "2 0 0 1e-05 0 0 0 0\n", good_contacts));
  CHECK(coincide.find("f.sample:5: grains 0 (line 3) and 2 coincide") == 0);
  // A radius of 1000 m is refused where it is read, not deep inside the bridge geometry.
  CHECK(error_of(text(g0 + g1 + "2 1e-04 0 1000 0 0 0 0\n", good_contacts)).find("f.sample:5: expected grain 2: a positive radius") == 0);
  // Contacts: only between touching grains, with an admissible max_overlap.
  CHECK(error_of(text(g0 + g1 + g2, "contacts 1\n1 2 0 1e-09 0\n")).find("f.sample:7: contact 1-2: the grains do not touch") == 0);
  CHECK(error_of(text(g0 + g1 + g2, "contacts 1\n0 1 0 -1e-09 0\n")).find("max_overlap = -1e-09") != std::string::npos);
  CHECK(error_of(text(g0 + g1 + g2, "contacts 1\n0 1 0 2e-05 0\n")).find("expected a value in [0, smaller radius") != std::string::npos);
  // A meniscus may bridge a small gap, not one as wide as a grain.
  CHECK(error_of(text(g0 + "1 2.1e-05 0 1e-05 0 0 0 0\n" + g2, "contacts 1\n0 1 0 0 1\n")).empty());
  CHECK(error_of(text(g0 + g1 + g2, "contacts 1\n1 2 0 0 1\n")).find("a meniscus across a gap") != std::string::npos);
  // One grain is not a sample (it ran to porosity 0).
  CHECK(error_of("wetgrain-sample 1\ngrains 1\n0 0 0 1e-05 0 0 0 0\ncontacts 0\n").find("N >= 2") != std::string::npos);
  // A NUL byte anywhere.
  CHECK(error_of(text(g0 + g1 + g2, good_contacts) + std::string("#\0\n", 3)).find("NUL") != std::string::npos);
}

TEST_CASE("the quasi-static preparation ends at rest, at p, with every grain in the cluster", "[sample]") {
  // 24 soft grains, both preparations. The quasi-static one follows the membrane compaction with
  // overdamped increments (no inertia), so it must end at rest by its own test, not at the
  // settling limit; its last load is the rise from 0.9 p to p. The explicit one is the sessions
  // 4-9 protocol, kept as --integrator explicit.
  const ContactParameters law = ContactParameters::soft();
  GeneratorSettings g = small_settings(7);
  g.max_settle_time = 2e-3;
  for (const auto integrator : {GeneratorSettings::Integrator::quasistatic, GeneratorSettings::Integrator::explicit_scheme}) {
    g.integrator = integrator;
    const SampleFile s = generate_sample(g, law);
    const bool quasistatic = integrator == GeneratorSettings::Integrator::quasistatic;
    INFO((quasistatic ? "quasistatic" : "explicit"));
    REQUIRE(s.header.size() >= 2);
    CHECK(s.header[1].find("at rest at t = ") != std::string::npos);
    CHECK((s.header[1].find("by the quasi-static integrator") != std::string::npos) == quasistatic);
    // The state read back, at (p, s): the unbalanced force within the generator's threshold
    // (1 % of the mean contact force) and every grain in one bonded cluster.
    GranularModel m;
    m.particles = s.particles;
    m.contacts = s.contacts;
    m.settings.law = law;
    m.settings.water_mode = WaterMode::uniform;
    m.settings.suction = g.suction;
    m.settings.friction = law.friction;
    m.thickness = m.particles.mean_diameter();
    m.stress.p = g.p;
    m.apply_boundary_stress = true;
    m.update_neighbours(true);
    m.update_boundary();
    CHECK(static_cast<int>(m.boundary.component.size()) >= g.grains - 1);
    m.evaluate_explicit_forces(law.explicit_time_step);  // velocities 0: the springs and the tractions alone
    CHECK(m.unbalanced_force_ratio() < 2.0 * g.unbalanced_threshold);
  }
}

TEST_CASE("the quasi-static preparation reaches the same point A with UMFPACK, KLU by COLAMD and a coarser path or skin", "[sample]") {
  // The linear solver and KLU's ordering change only the rounding of each Newton step; every
  // increment is still solved to the residual tolerance (1e-9 of the force scale, a displacement
  // of about 1e-9 of an overlap, ~1e-15 m), so while every discrete decision (contacts made,
  // slips) is the same the centres agree to 1e-12 m (measured: 6e-17 and 3.5e-16 m). A coarser path (--path-tolerance 0.45, --rest-chunk 1: the recipe for large
  // samples) follows other increments to the same kind of state: at rest, in one bonded cluster,
  // at a porosity within 0.01 of the fine path's (measured: 1e-4 on 1000 grains).
  const ContactParameters law = ContactParameters::soft();
  GeneratorSettings g = small_settings(9);
  g.grains = 60;
  g.dilation = 1.0;  // the dense placement of the recipe for large samples
  const SampleFile base = generate_sample(g, law);
  REQUIRE(base.header.size() >= 2);
  CHECK(base.header[1].find("factorisations by KLU") != std::string::npos);
  for (int variant = 0; variant < 4; ++variant) {
    GeneratorSettings v = g;
    if (variant == 0) v.linear_solver = NewtonOptions::LinearSolver::umfpack;
    if (variant == 1) v.ordering = NewtonOptions::Ordering::colamd;
    if (variant >= 2) v.path_tolerance = 0.45, v.rest_chunk = 1.0;
    if (variant == 3) v.skin = 0.1;  // twice the skin: increments twice as long
    INFO("variant " << variant);
    const SampleFile s = generate_sample(v, law);
    REQUIRE(s.particles.size() == base.particles.size());
    CHECK(s.header[1].find("at rest at t = ") != std::string::npos);
    CHECK((s.header[1].find("factorisations by UMFPACK") != std::string::npos) == (variant == 0));
    if (variant < 2) {
      double worst = 0.0;
      for (std::size_t k = 0; k < s.particles.size(); ++k)
        worst = std::max(worst, norm(s.particles.position[k] - base.particles.position[k]));
      CHECK(worst < 1e-12);
      CHECK(s.contacts.size() == base.contacts.size());
    } else {
      GranularModel a, b;
      for (auto [m, f] : {std::pair{&a, &base}, std::pair{&b, &s}}) {
        m->particles = f->particles;
        m->contacts = f->contacts;
        m->settings.law = law;
        m->update_neighbours(true);
        m->update_boundary();
      }
      CHECK(std::fabs(describe_point_a(a).porosity - describe_point_a(b).porosity) < 0.01);
      CHECK(static_cast<int>(b.boundary.component.size()) == g.grains);
    }
  }
}

TEST_CASE("the generator refuses a path tolerance, rest chunk or skin out of range", "[sample]") {
  const ContactParameters law = ContactParameters::soft();
  for (const auto& [tolerance, chunk] : {std::pair{0.0, 0.1}, std::pair{0.5, 0.1}, std::pair{0.25, 0.0}, std::pair{0.25, 1.5}}) {
    GeneratorSettings g = small_settings(3);
    g.path_tolerance = tolerance;
    g.rest_chunk = chunk;
    CHECK_THROWS_AS(generate_sample(g, law), std::invalid_argument);
  }
  for (const double skin : {0.0, -0.1, 0.6}) {
    GeneratorSettings g = small_settings(3);
    g.skin = skin;
    CHECK_THROWS_AS(generate_sample(g, law), std::invalid_argument);
  }
}
