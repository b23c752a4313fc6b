// The contact law's parts (model/contact_law.hpp): analytic limits of the hysteretic spring and
// the global damping's centred update, and the templated parts' dual-number derivatives against
// central finite differences.
#include <catch2/catch.hpp>

#include <cmath>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/math/dual.hpp"
#include "wetgrain/model/contact_law.hpp"

using namespace wetgrain;
namespace law_ = wetgrain::contact_law;

namespace {

using D4 = math::Dual<4>;

// Central difference of f at x along one variable, step h.
template <typename F>
double central(F&& f, double x, double h) {
  return (f(x + h) - f(x - h)) / (2.0 * h);
}

}  // namespace

TEST_CASE("contact law: the hysteretic spring's branches meet and go slack at the plastic overlap") {
  const ContactParameters law = ContactParameters::stiff();
  const double dmax = 2e-8;
  // Virgin loading: K_N delta; at delta = delta_max both branches give K_N delta_max (to rounding).
  CHECK(law_::hysteretic_spring(law, 1.5 * dmax, dmax) == law.normal_stiffness * (1.5 * dmax));
  const double on_unloading = law_::unloading_spring(law, dmax, dmax);
  CHECK(on_unloading == Approx(law.normal_stiffness * dmax).epsilon(1e-12));
  // Zero at the plastic overlap delta_p = delta_max (1 - K_N/K_D), slack (0, not negative) below it.
  const double plastic = dmax * (1.0 - law.normal_stiffness / law.unloading_stiffness);
  CHECK(std::fabs(law_::unloading_spring(law, plastic, dmax)) <= 1e-12 * law.normal_stiffness * dmax);
  CHECK(law_::hysteretic_spring(law, 0.5 * plastic, dmax) == 0.0);
  CHECK(law_::hysteretic_spring(law, -1e-9, dmax) == 0.0);
  // The mode form's branch_spring agrees with the history form on each branch.
  const double delta = 0.5 * (plastic + dmax);
  CHECK(law_::branch_spring(law, delta, dmax, true) == law_::hysteretic_spring(law, delta, dmax));
  CHECK(law_::branch_spring(law, 1.2 * dmax, dmax, false) == law_::hysteretic_spring(law, 1.2 * dmax, dmax));
  // Sliding: |T| = mu N_delta, with the sign given.
  const double spring = law_::virgin_spring(law, dmax);
  CHECK(law_::sliding_tangential(-1, 0.5, spring) == -law_::coulomb_limit(0.5, spring));
}

TEST_CASE("contact law: templated parts' dual derivatives match finite differences") {
  const ContactParameters law = ContactParameters::stiff();
  // Variables: overlap, delta_max, v_n, xi (scaled to the law's sizes).
  const double x0[4] = {1.3e-8, 1.7e-8, 2e-3, 4e-9};
  D4 x[4];
  for (int a = 0; a < 4; ++a) x[a] = D4::variable(x0[a], a);
  auto spring = [&](const auto* v) { return law_::unloading_spring(law, v[0], v[1]); };
  auto normal = [&](const auto* v) { return spring(v) + law_::normal_dashpot(law, v[2]); };
  auto tangential = [&](const auto* v) {
    return law_::sticking_tangential(law, v[3], v[2]) - law_::coulomb_limit(0.4, spring(v)) +
           law_::sliding_tangential(1, 0.4, law_::virgin_spring(law, v[0]));
  };
  const D4 n = normal(x), t = tangential(x);
  CHECK(n.value == normal(x0));
  CHECK(t.value == tangential(x0));
  for (int a = 0; a < 4; ++a) {
    auto along = [&](auto&& f) {
      return [f, a, &x0](double s) {
        double v[4] = {x0[0], x0[1], x0[2], x0[3]};
        v[a] = s;
        return f(static_cast<const double*>(v));
      };
    };
    const double h = 1e-6 * std::fabs(x0[a]);
    // The parts are linear in each variable: the central difference is exact up to rounding of
    // values ~1e3 N (relative 1e-16 over a step of 1e-6): 1e-7 relative.
    CHECK(n.d(a) == Approx(central(along(normal), x0[a], h)).epsilon(1e-7).margin(1e-6));
    CHECK(t.d(a) == Approx(central(along(tangential), x0[a], h)).epsilon(1e-7).margin(1e-6));
  }
}

TEST_CASE("contact law: pair force is opposite on the two grains and its torque is r T") {
  using D3 = math::Dual<3>;
  // Variables: the normal's angle phi, the mechanical normal N, the tangential T.
  const double phi = 0.7, N = 2.5e-3, T = -4e-4, Fw = 1e-3, ri = 2e-5, rj = 3e-5;
  const D3 p = D3::variable(phi, 0), n = D3::variable(N, 1), t = D3::variable(T, 2);
  const law_::PairForce<D3> f = law_::pair_force(math::cos(p), math::sin(p), n, D3(Fw), t, ri, rj);
  // |F|^2 = (F_w - N)^2 + T^2 and the force along the normal is F_w - N.
  CHECK(f.fx_i.value * f.fx_i.value + f.fy_i.value * f.fy_i.value ==
        Approx((Fw - N) * (Fw - N) + T * T).epsilon(1e-14));
  CHECK(f.fx_i.value * std::cos(phi) + f.fy_i.value * std::sin(phi) == Approx(Fw - N).epsilon(1e-14));
  CHECK(f.torque_i.value == ri * T);
  CHECK(f.torque_j.value == rj * T);
  // d fx / d phi against a central difference (the force turns with the normal).
  auto fx = [&](double a) {
    return law_::pair_force(std::cos(a), std::sin(a), N, Fw, T, ri, rj).fx_i;
  };
  CHECK(f.fx_i.d(0) == Approx(central(fx, phi, 1e-6)).epsilon(1e-8));
  CHECK(f.fx_i.d(1) == Approx(-std::cos(phi)).epsilon(1e-14));
  CHECK(f.fx_i.d(2) == Approx(-std::sin(phi)).epsilon(1e-14));
}

TEST_CASE("contact law: pair kinematics of a rolling and approaching pair") {
  // j to the upper right of i, approaching along the normal at 1 m/s with both spinning +1 rad/s.
  const double ri = 1.0, rj = 2.0;
  const Vec2 branch{3.0, 4.0};  // distance 5, gap 2
  const Vec2 n{0.6, 0.8};
  const law_::PairKinematics k = law_::pair_kinematics(branch, -1.0 * n, 1.0, 1.0, ri, rj);
  CHECK(k.distance == 5.0);
  CHECK(k.gap == 2.0);
  CHECK(k.normal.x == Approx(0.6).epsilon(1e-15));
  CHECK(k.tangent.x == Approx(-0.8).epsilon(1e-15));
  CHECK(k.normal_velocity == Approx(-1.0).epsilon(1e-15));
  // Spins of +1 on both move i's contact point along +t by r_i and j's along -t by r_j: v_t = -(r_i + r_j).
  CHECK(k.sliding_velocity == Approx(-(ri + rj)).epsilon(1e-15));
}

TEST_CASE("contact law: pair_motion's dual derivatives (the CVODE Jacobian's kinematics) match finite differences") {
  // Variables: lx, ly, dvx, dvy, spin_i, spin_j; a pair 41 um apart (radii 20 and 25 um, 4 um
  // overlap), moving and spinning. The kinematics are smooth away from d = 0, so a central
  // difference with a step of 1e-6 of each variable's size is accurate to ~1e-10 relative (its
  // truncation error, h^2 times the third derivative); the bound 1e-7 leaves room for rounding.
  using D6 = math::Dual<6>;
  const double ri = 20e-6, rj = 25e-6;
  const double x0[6] = {30e-6, 28e-6, 1e-3, -2e-3, 5.0, -3.0};
  const double scale[6] = {40e-6, 40e-6, 1e-3, 1e-3, 5.0, 5.0};
  D6 v[6];
  for (int a = 0; a < 6; ++a) v[a] = D6::variable(x0[a], a);
  const law_::PairMotion<D6> k = law_::pair_motion(v[0], v[1], v[2], v[3], v[4], v[5], ri, rj);
  auto at = [&](int a, double x) {
    double w[6];
    for (int b = 0; b < 6; ++b) w[b] = x0[b];
    w[a] = x;
    return law_::pair_motion(w[0], w[1], w[2], w[3], w[4], w[5], ri, rj);
  };
  CHECK(k.gap.value == Approx(std::hypot(x0[0], x0[1]) - ri - rj).epsilon(1e-15));
  for (int a = 0; a < 6; ++a) {
    const double h = 1e-6 * scale[a];
    auto diff = [&](double law_::PairMotion<double>::*member) {
      return (at(a, x0[a] + h).*member - at(a, x0[a] - h).*member) / (2.0 * h);
    };
    using M = law_::PairMotion<double>;
    CHECK(k.gap.d(a) == Approx(diff(&M::gap)).epsilon(1e-7).margin(1e-9));
    CHECK(k.nx.d(a) == Approx(diff(&M::nx)).epsilon(1e-7).margin(1e-9 / scale[0]));
    CHECK(k.ny.d(a) == Approx(diff(&M::ny)).epsilon(1e-7).margin(1e-9 / scale[0]));
    CHECK(k.normal_velocity.d(a) == Approx(diff(&M::normal_velocity)).epsilon(1e-7).margin(1e-9));
    CHECK(k.sliding_velocity.d(a) == Approx(diff(&M::sliding_velocity)).epsilon(1e-7).margin(1e-9));
  }
  // On doubles it is the explicit scheme's pair_kinematics, to the bit.
  const law_::PairKinematics e = law_::pair_kinematics({x0[0], x0[1]}, {x0[2], x0[3]}, x0[4], x0[5], ri, rj);
  const law_::PairMotion<double> m = at(0, x0[0]);
  CHECK(e.gap == m.gap);
  CHECK(e.normal.x == m.nx);
  CHECK(e.sliding_velocity == m.sliding_velocity);
}

TEST_CASE("contact law: global damping's centred update") {
  const ContactParameters law = ContactParameters::stiff();
  const law_::GlobalDamping d = law_::GlobalDamping::of(law);
  REQUIRE(d.translational > 0.0);
  const double m = 1e-10, dt = 1e-8;
  // Terminal velocity: the fixed point of the update is F / eta_GL, at any dt.
  const Vec2 F{3e-6, -1e-6};
  const Vec2 terminal = (1.0 / d.translational) * F;
  const Vec2 next = d.centred_velocity(terminal, F, dt, m);
  CHECK(next.x == Approx(terminal.x).epsilon(1e-14));
  CHECK(next.y == Approx(terminal.y).epsilon(1e-14));
  // Free decay: one step multiplies v by (1 - a)/(1 + a), a = eta dt / 2m (the trapezoidal rule's
  // factor), which tends to exp(-eta dt / m) for small a.
  const double a = 0.5 * d.translational * dt / m;
  CHECK(d.centred_velocity({1.0, 0.0}, {}, dt, m).x == Approx((1.0 - a) / (1.0 + a)).epsilon(1e-15));
  const double tiny = 1e-6 * m / d.translational;
  CHECK(d.centred_velocity({1.0, 0.0}, {}, tiny, m).x == Approx(std::exp(-d.translational * tiny / m)).epsilon(1e-12));
  const double inertia = 1e-20, tiny_spin = 1e-6 * inertia / d.rotational;
  CHECK(d.centred_spin(1.0, 0.0, tiny_spin, inertia) == Approx(std::exp(-1e-6)).epsilon(1e-12));
  // The rates' form: force -eta v and its derivative.
  CHECK(d.force(2.0) == -2.0 * d.translational);
  CHECK(d.dforce_dvelocity() == -d.translational);
  CHECK(d.dtorque_dspin() == -d.rotational);
}

TEST_CASE("contact law: Lian's rupture distance") {
  // (1 + theta/2) V^(1/3): at theta = 0 the cube root of the volume.
  CHECK(capillary::lian_rupture_distance(8e-18, 0.0) == Approx(2e-6).epsilon(1e-15));
  CHECK(capillary::lian_rupture_distance(8e-18, 0.4) == Approx(1.2 * 2e-6).epsilon(1e-15));
  // rupture_distance never exceeds it.
  CHECK(capillary::rupture_distance(2e-5, 2e-5, 4e-17, 0.0) <= capillary::lian_rupture_distance(4e-17, 0.0));
}
