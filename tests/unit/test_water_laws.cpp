// Unit tests of the water-transfer laws (paper eqs 3-14; docs/theory/water_laws.md):
// psychrometry.hpp, film.hpp, gas_transfer.hpp. Real physics at the scales of docs/theory/water_laws.md §7, each
// tolerance stated with its reason; every analytic derivative against a central difference.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "wetgrain/capillary/film.hpp"
#include "wetgrain/capillary/gas_transfer.hpp"
#include "wetgrain/capillary/psychrometry.hpp"

namespace {

using namespace wetgrain::capillary;
namespace constants = wetgrain::constants;
using constants::pi;

constexpr double grain_radius = 20e-6;  // a 40 um grain, the scale of docs/theory/water_laws.md §7 [m]
constexpr double epsilon = std::numeric_limits<double>::epsilon();

// Filling angle and dV/ds of a strict-contact toroidal bridge between two R = 20 um spheres
// (theta_c = 0), from a quadrature of the toroidal profile (docs/theory/water_laws.md, section
// 7): the film tests need them as inputs, not as results.
constexpr double filling_angle_90kPa = 0.2585;   // [rad]
constexpr double filling_angle_10kPa = 0.5911;   // [rad]
constexpr double dvolume_dsuction_90kPa = -7.0e-22;  // [m^3/Pa]
constexpr double dvolume_dsuction_10kPa = -6.9e-20;  // [m^3/Pa]
constexpr double interface_area_90kPa = 5.42e-11;    // A_LAT of that bridge [m^2]
constexpr double volume_90kPa = 3.87e-17;            // [m^3]

double central_difference(const std::function<double(double)>& f, double x, double step) {
  return (f(x + step) - f(x - step)) / (2.0 * step);
}

// Checks that `call` throws std::invalid_argument whose message names `argument`.
void require_rejects(const std::function<void()>& call, const std::string& argument) {
  try {
    call();
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    INFO("message: " << message);
    CHECK(message.find(argument + " = ") != std::string::npos);
    return;
  }
  FAIL("no std::invalid_argument naming " << argument);
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Eq 12, Kovacs
// ------------------------------------------------------------------------------------------------

TEST_CASE("Kovacs film thickness has the scales of water_laws.md section 7 for 40 um grains", "[water][film]") {
  const double at_90kPa = film_thickness(90e3, grain_radius);
  const double at_10kPa = film_thickness(10e3, grain_radius);
  // docs/theory/water_laws.md §7: delta ~ 0.7 um at 90 kPa and ~ 1.0 um at 10 kPa; 5% on a rounded scale.
  CHECK(at_90kPa == Approx(0.7e-6).epsilon(0.05));
  CHECK(at_10kPa == Approx(1.0e-6).epsilon(0.05));

  // The law itself, written out in its own units (cm, cm of water head): rounding only, 1e-13.
  const double head_cm = 90e3 / (1000.0 * 9.81) * 100.0;
  const double diameter_cm = 40e-4;
  const double by_hand_cm = 2.5e-3 * std::cbrt(diameter_cm / 6.0) / std::pow(head_cm, 1.0 / 6.0);
  CHECK(at_90kPa == Approx(by_hand_cm / 100.0).epsilon(1e-13));
  // delta ~ s^(-1/6): the ratio is 9^(1/6) whatever the units, to rounding.
  CHECK(at_10kPa / at_90kPa == Approx(std::pow(9.0, 1.0 / 6.0)).epsilon(1e-13));
  // Below the cap the capped law is eq 12 exactly.
  CHECK(at_90kPa == kovacs_film_thickness(90e3, grain_radius));
}

TEST_CASE("film thickness is capped at 0.1 R as s -> 0 (water_laws.md section 4)", "[water][film]") {
  const double cap = 0.1 * grain_radius;
  CHECK(film_thickness(0.0, grain_radius) == cap);
  CHECK(film_thickness(-5e3, grain_radius) == cap);  // saturated or wetter: still the cap
  CHECK(film_thickness(1e-30, grain_radius) == cap);
  CHECK(film_thickness_derivative(0.0, grain_radius) == 0.0);
  CHECK(film_thickness_derivative(-5e3, grain_radius) == 0.0);

  const double cap_suction = film_cap_suction(grain_radius);
  // About 166 Pa for R = 20 um: the cap only acts below s_sat = 1 kPa (docs/theory/water_laws.md §10).
  CHECK(cap_suction == Approx(166.3).epsilon(1e-3));
  CHECK(cap_suction < 1e3);
  // Continuity at the cap: eq 12 meets 0.1 R there (rounding of the sixth power, 1e-12).
  CHECK(kovacs_film_thickness(cap_suction, grain_radius) == Approx(cap).epsilon(1e-12));
  CHECK(film_thickness(0.5 * cap_suction, grain_radius) == cap);
  CHECK(film_thickness_derivative(0.5 * cap_suction, grain_radius) == 0.0);
  CHECK(film_thickness(2.0 * cap_suction, grain_radius) < cap);
  CHECK(film_thickness_derivative(2.0 * cap_suction, grain_radius) < 0.0);
}

TEST_CASE("film thickness derivative matches central differences", "[water][film][derivative]") {
  // delta = c s^(-1/6): the central difference's truncation error relative to delta' is
  // (7/6)(13/6)/6 (h/s)^2 = 0.42 (h/s)^2 = 4e-9 at h = 1e-4 s; rounding ~ 6 eps s/h = 1.3e-11.
  for (const double suction : {200.0, 1e3, 1e4, 9e4, 1e6}) {
    const double step = 1e-4 * suction;
    const double numerical = central_difference(
        [](double s) { return film_thickness(s, grain_radius); }, suction, step);
    INFO("suction = " << suction << " Pa");
    CHECK(film_thickness_derivative(suction, grain_radius) == Approx(numerical).epsilon(1e-7));
  }
}

// ------------------------------------------------------------------------------------------------
// Eq 8, psychrometric law; ideal gas; eq 11, Henry
// ------------------------------------------------------------------------------------------------

TEST_CASE("psychrometric law (eq 8) has the scales of water_laws.md section 7", "[water][psychrometry]") {
  CHECK(equilibrium_vapour_pressure(0.0) == constants::saturated_vapour_pressure);  // exact
  const double difference = equilibrium_vapour_pressure(0.0) - equilibrium_vapour_pressure(90e3);
  // docs/theory/water_laws.md §7: the equilibrium vapour pressures at 0 and 90 kPa differ by about 1.5 Pa (1.496).
  CHECK(difference == Approx(1.5).epsilon(0.05));
  // The exponent's scale rho_w R T / M_w = 1.353e8 Pa, by hand: p_v0 (1 - e^(-s/scale)).
  const double kelvin_scale = 1000.0 * 8.314 * 293.16 / 0.018015;
  CHECK(difference == Approx(2250.0 * -std::expm1(-90e3 / kelvin_scale)).epsilon(1e-10));
  // Negative suction (water above air pressure) gives supersaturation.
  CHECK(equilibrium_vapour_pressure(-1e4) > constants::saturated_vapour_pressure);
}

TEST_CASE("psychrometric inverse round trips", "[water][psychrometry]") {
  const double kelvin_scale = 1000.0 * 8.314 * 293.16 / 0.018015;
  for (const double suction : {-1e5, -10.0, 0.0, 1.0, 1e3, 1e4, 9e4, 1e6, 1e8}) {
    INFO("suction = " << suction << " Pa");
    // s -> p -> s: the logarithm near p_v0 has absolute, not relative, conditioning, so the error
    // is bounded by 1e-12 x (rho_w R T / M_w) = 1.4e-4 Pa (rounding alone gives ~1e-8 Pa).
    const double back = suction_from_vapour_pressure(equilibrium_vapour_pressure(suction));
    CHECK(std::abs(back - suction) <= 1e-12 * kelvin_scale);
  }
  for (const double vapour_pressure : {1.0, 100.0, 2000.0, 2249.0, 2250.0, 3000.0}) {
    INFO("vapour pressure = " << vapour_pressure << " Pa");
    // p -> s -> p is well conditioned: relative 1e-12.
    const double back = equilibrium_vapour_pressure(suction_from_vapour_pressure(vapour_pressure));
    CHECK(back == Approx(vapour_pressure).epsilon(1e-12));
  }
  CHECK(suction_from_vapour_pressure(constants::saturated_vapour_pressure) == 0.0);
}

TEST_CASE("psychrometric derivative matches central differences", "[water][psychrometry][derivative]") {
  // p = p_v0 exp(-s/S), S = 1.35e8 Pa: truncation relative to p' is (h/S)^2/6 ~ 1e-13 at
  // h = 100 Pa; rounding ~ eps S / h = 3e-10. Tolerance 1e-8.
  for (const double suction : {-1e4, 0.0, 1e4, 9e4, 1e6, 1e7}) {
    const double numerical = central_difference(
        [](double s) { return equilibrium_vapour_pressure(s); }, suction, 100.0);
    INFO("suction = " << suction << " Pa");
    CHECK(equilibrium_vapour_pressure_derivative(suction) == Approx(numerical).epsilon(1e-8));
    CHECK(equilibrium_vapour_pressure_derivative(suction) < 0.0);
  }
}

TEST_CASE("ideal-gas concentrations of vapour and dry air", "[water][psychrometry]") {
  const double thermal = 8.314 * 293.16;
  // Saturated vapour at 20 C: 2250 x 0.018015 / (R T) = 0.01663 kg/m^3 (by hand, rounding 1e-14).
  CHECK(vapour_concentration(2250.0) == Approx(2250.0 * 0.018015 / thermal).epsilon(1e-14));
  CHECK(vapour_concentration(2250.0) == Approx(0.01663).epsilon(1e-3));
  // Dry air at 1 atm and 20 C: 1.204 kg/m^3 (handbook), 0.5% for the rounded R and M_a.
  CHECK(dry_air_density(101325.0) == Approx(1.204).epsilon(5e-3));
  CHECK(vapour_pressure_from_concentration(vapour_concentration(1234.5)) ==
        Approx(1234.5).epsilon(1e-14));
  CHECK(dry_air_pressure_from_density(dry_air_density(9e4)) == Approx(9e4).epsilon(1e-14));
  CHECK(vapour_concentration(0.0) == 0.0);
}

TEST_CASE("Henry's law (eq 11) gives the solubility of air in water", "[water][psychrometry]") {
  const double at_one_atmosphere = henry_equilibrium_concentration(101325.0);
  // docs/theory/water_laws.md §§5 and 7: with C_H = 6.5e9 Pa, ~0.024-0.025 kg/m^3 at 1 atm (computed: 0.02494).
  CHECK(at_one_atmosphere >= 0.024);
  CHECK(at_one_atmosphere <= 0.025);
  CHECK(at_one_atmosphere == Approx(1.6 * 101325.0 * 1000.0 / 6.5e9).epsilon(1e-14));
  // The paper's 1.6 is M_a/M_w = 1.608 rounded: within 1%.
  CHECK(1.6 == Approx(constants::air_molar_mass / constants::water_molar_mass).epsilon(0.01));
  // Linear law: the derivative is the slope, exactly to rounding.
  CHECK(henry_equilibrium_concentration_derivative() * 101325.0 ==
        Approx(at_one_atmosphere).epsilon(1e-14));
}

// ------------------------------------------------------------------------------------------------
// Film geometry (docs/theory/water_laws.md §4, "Film geometry") and eqs 13-14
// ------------------------------------------------------------------------------------------------

TEST_CASE("film geometry: free length between contact lines and band width", "[water][film]") {
  const FilmGeometry geometry = film_geometry(grain_radius, 0.5 * pi, 0.26, 0.4);
  CHECK(geometry.free_length == Approx(grain_radius * (0.5 * pi - 0.66)).epsilon(1e-14));
  CHECK(geometry.width == Approx(2.0 * grain_radius * std::sin(0.26)).epsilon(1e-14));
  CHECK_FALSE(geometry.free_length_floored);

  // Derivatives against central differences, h = 1e-6 rad: l_C is linear (rounding only,
  // ~eps R / h relative to R = 2e-10), l_T = 2R sin psi has truncation h^2/6 tan-free ~ 2e-13.
  const double step = 1e-6;
  auto free_length = [](double angle, double psi_i, double psi_j) {
    return film_geometry(grain_radius, angle, psi_i, psi_j).free_length;
  };
  auto width = [](double psi_i, double psi_j) {
    return film_geometry(grain_radius, 0.5 * pi, psi_i, psi_j).width;
  };
  CHECK(geometry.dfree_length_dangle ==
        Approx(central_difference([&](double a) { return free_length(a, 0.26, 0.4); }, 0.5 * pi,
                                  step))
            .epsilon(1e-8));
  CHECK(geometry.dfree_length_dfilling_angle_i ==
        Approx(central_difference([&](double p) { return free_length(0.5 * pi, p, 0.4); }, 0.26,
                                  step))
            .epsilon(1e-8));
  CHECK(geometry.dfree_length_dfilling_angle_j ==
        Approx(central_difference([&](double p) { return free_length(0.5 * pi, 0.26, p); }, 0.4,
                                  step))
            .epsilon(1e-8));
  CHECK(geometry.dwidth_dfilling_angle_i ==
        Approx(central_difference([&](double p) { return width(p, 0.4); }, 0.26, step))
            .epsilon(1e-8));
  CHECK(geometry.dwidth_dfilling_angle_j == 0.0);  // the larger angle does not set the width

  // At psi_i == psi_j (the min's kink) each side gets half; the sum is the derivative along the
  // diagonal psi_i = psi_j.
  const FilmGeometry equal = film_geometry(grain_radius, 0.5 * pi, 0.3, 0.3);
  CHECK(equal.dwidth_dfilling_angle_i == equal.dwidth_dfilling_angle_j);
  CHECK(equal.dwidth_dfilling_angle_i + equal.dwidth_dfilling_angle_j ==
        Approx(central_difference([&](double p) { return width(p, p); }, 0.3, step)).epsilon(1e-8));
}

TEST_CASE("film geometry: overlapping menisci throw, or are floored on request", "[water][film]") {
  // 0.5 rad between the menisci, 0.3 + 0.3 rad of it wet: the contact lines cross.
  CHECK_THROWS_AS(film_geometry(grain_radius, 0.5, 0.3, 0.3), MenisciOverlap);
  CHECK_THROWS_AS(film_geometry(grain_radius, 0.6, 0.3, 0.3), MenisciOverlap);  // they touch
  CHECK_THROWS_WITH(film_geometry(grain_radius, 0.5, 0.3, 0.3),
                    Catch::Matchers::Contains("angle_between_menisci = 0.5"));
  const FilmGeometry floored = film_geometry(grain_radius, 0.5, 0.3, 0.3, 1e-7);
  CHECK(floored.free_length_floored);
  CHECK(floored.free_length == 1e-7);
  CHECK(floored.dfree_length_dangle == 0.0);
  CHECK(floored.dfree_length_dfilling_angle_i == 0.0);
  // Above the floor the geometric length is kept.
  const FilmGeometry kept = film_geometry(grain_radius, 1.0, 0.3, 0.3, 1e-7);
  CHECK_FALSE(kept.free_length_floored);
  CHECK(kept.free_length == Approx(0.4 * grain_radius).epsilon(1e-14));
}

TEST_CASE("film water flow (eq 13): conductance, sign and symmetry", "[water][film]") {
  const FilmGeometry geometry = film_geometry(grain_radius, 0.5 * pi, 0.26, 0.4);
  const double suction_i = 9e4;
  const double suction_j = 3e4;
  const FilmWaterFlow flow = film_water_flow(geometry, suction_i, suction_j);

  const double delta = film_thickness(6e4, grain_radius);  // the mean suction (docs/theory/water_laws.md §4, eq 13)
  CHECK(flow.thickness == delta);
  const double conductance =
      geometry.width * delta * delta * delta / (3.0 * constants::water_viscosity * geometry.free_length);
  CHECK(flow.conductance == Approx(conductance).epsilon(1e-14));
  // The paper's form: (gamma_w / 3 eta_w) I l_T delta^3 with I the head gradient; gamma_w cancels.
  const double gamma_w = constants::water_unit_weight;
  const double head_gradient = (suction_i - suction_j) / gamma_w / geometry.free_length;
  CHECK(flow.water_flow_into_i ==
        Approx(gamma_w / (3.0 * constants::water_viscosity) * head_gradient * geometry.width *
               delta * delta * delta)
            .epsilon(1e-13));
  // Water flows toward the higher suction: meniscus i (90 kPa) gains.
  CHECK(flow.water_flow_into_i > 0.0);

  // Swapping the two menisci negates the flow exactly (K is symmetric bit for bit).
  const FilmGeometry swapped_geometry = film_geometry(grain_radius, 0.5 * pi, 0.4, 0.26);
  const FilmWaterFlow swapped = film_water_flow(swapped_geometry, suction_j, suction_i);
  CHECK(swapped.conductance == flow.conductance);
  CHECK(swapped.water_flow_into_i == -flow.water_flow_into_i);
  // Equal suctions: no flow.
  CHECK(film_water_flow(geometry, 5e4, 5e4).water_flow_into_i == 0.0);
}

TEST_CASE("film water flow derivatives match central differences", "[water][film][derivative]") {
  const double psi_i = 0.26;
  const double psi_j = 0.4;
  const double angle = 0.5 * pi;
  auto flow_at = [&](double a, double p_i, double p_j, double s_i, double s_j) {
    return film_water_flow(film_geometry(grain_radius, a, p_i, p_j), s_i, s_j).water_flow_into_i;
  };
  // Suction pairs above the cap, straddling it (mean below 166 Pa) and equal.
  const std::vector<std::pair<double, double>> suction_pairs = {
      {9e4, 3e4}, {1e3, 2e4}, {150.0, 50.0}, {4e4, 4e4}};
  for (const auto& suction_pair : suction_pairs) {
    // Plain copies: C++17 lambdas cannot capture structured bindings.
    const double suction_i = suction_pair.first;
    const double suction_j = suction_pair.second;
    INFO("s_i = " << suction_i << " Pa, s_j = " << suction_j << " Pa");
    const FilmWaterFlow flow =
        film_water_flow(film_geometry(grain_radius, angle, psi_i, psi_j), suction_i, suction_j);
    // Suction: K ~ s_mean^(-1/2), truncation ~ (h/s)^2 = 1e-10 at h = 1e-5 s; rounding
    // ~ eps / 1e-5 = 2e-11. Compared on the scale K (the derivative's size when it cancels).
    const double suction_step = 1e-5 * std::fmin(suction_i, suction_j);
    const double ds_i = central_difference(
        [&](double s) { return flow_at(angle, psi_i, psi_j, s, suction_j); }, suction_i,
        suction_step);
    const double ds_j = central_difference(
        [&](double s) { return flow_at(angle, psi_i, psi_j, suction_i, s); }, suction_j,
        suction_step);
    CHECK(std::abs(flow.dflow_dsuction_i - ds_i) <= 1e-7 * flow.conductance);
    CHECK(std::abs(flow.dflow_dsuction_j - ds_j) <= 1e-7 * flow.conductance);
    // Angles: h = 1e-6 rad, truncation ~ (h/l_C R)^2 ~ 1e-12, rounding ~ eps / 1e-6 = 2e-10;
    // compared on the scale |K dl/dpsi / l| x |s_i - s_j| + tiny (zero when suctions are equal).
    const double angle_step = 1e-6;
    const double angle_scale =
        flow.conductance * std::abs(suction_i - suction_j) / (0.5 * pi - 0.66) + 1e-300;
    const double dpsi_i = central_difference(
        [&](double p) { return flow_at(angle, p, psi_j, suction_i, suction_j); }, psi_i,
        angle_step);
    const double dpsi_j = central_difference(
        [&](double p) { return flow_at(angle, psi_i, p, suction_i, suction_j); }, psi_j,
        angle_step);
    const double dangle = central_difference(
        [&](double a) { return flow_at(a, psi_i, psi_j, suction_i, suction_j); }, angle,
        angle_step);
    CHECK(std::abs(flow.dflow_dfilling_angle_i - dpsi_i) <= 1e-7 * angle_scale);
    CHECK(std::abs(flow.dflow_dfilling_angle_j - dpsi_j) <= 1e-7 * angle_scale);
    CHECK(std::abs(flow.dflow_dangle - dangle) <= 1e-7 * angle_scale);
  }
  // Conductance's own dependence on the mean suction (through delta^3): h = 1e-5 s, as above.
  const FilmGeometry geometry = film_geometry(grain_radius, angle, psi_i, psi_j);
  const double dK = central_difference(
      [&](double s) { return film_water_flow(geometry, s, s).conductance; }, 5e4, 0.5);
  CHECK(film_water_flow(geometry, 5e4, 5e4).dconductance_dmean_suction ==
        Approx(dK).epsilon(1e-7));
}

TEST_CASE("dissolved air along the film (eq 14) and carried by it", "[water][film]") {
  const FilmGeometry geometry = film_geometry(grain_radius, 0.5 * pi, 0.26, 0.4);
  const double c_i = 0.020;
  const double c_j = 0.024;
  const FilmAirDiffusion diffusion = film_dissolved_air_diffusion(geometry, 9e4, 3e4, c_i, c_j);
  const double delta = film_thickness(6e4, grain_radius);
  CHECK(diffusion.conductance == Approx(constants::dissolved_air_diffusivity * geometry.width *
                                        delta / geometry.free_length)
                                     .epsilon(1e-14));
  CHECK(diffusion.air_flow_into_i > 0.0);  // down the concentration gradient, j -> i
  const FilmAirDiffusion swapped = film_dissolved_air_diffusion(
      film_geometry(grain_radius, 0.5 * pi, 0.4, 0.26), 3e4, 9e4, c_j, c_i);
  CHECK(swapped.air_flow_into_i == -diffusion.air_flow_into_i);

  auto flow_at = [&](double p_i, double s_i, double s_j, double ci, double cj) {
    return film_dissolved_air_diffusion(film_geometry(grain_radius, 0.5 * pi, p_i, 0.4), s_i, s_j,
                                        ci, cj)
        .air_flow_into_i;
  };
  // Concentrations: linear, so rounding only (eps / 1e-4 ~ 2e-12 at h = 1e-4 C); tolerance 1e-9.
  CHECK(diffusion.dflow_dconcentration_i ==
        Approx(central_difference([&](double c) { return flow_at(0.26, 9e4, 3e4, c, c_j); }, c_i,
                                  1e-4 * c_i))
            .epsilon(1e-9));
  CHECK(diffusion.dflow_dconcentration_j ==
        Approx(central_difference([&](double c) { return flow_at(0.26, 9e4, 3e4, c_i, c); }, c_j,
                                  1e-4 * c_j))
            .epsilon(1e-9));
  // Suction through delta ~ s^(-1/6): h = 0.3 Pa = 1e-5 s_j, truncation ~ 1e-10; tolerance 1e-7.
  CHECK(diffusion.dflow_dsuction_i ==
        Approx(central_difference([&](double s) { return flow_at(0.26, s, 3e4, c_i, c_j); }, 9e4,
                                  0.3))
            .epsilon(1e-7));
  CHECK(diffusion.dflow_dsuction_j ==
        Approx(central_difference([&](double s) { return flow_at(0.26, 9e4, s, c_i, c_j); }, 3e4,
                                  0.3))
            .epsilon(1e-7));
  // Filling angle: h = 1e-6 rad, as for eq 13.
  CHECK(diffusion.dflow_dfilling_angle_i ==
        Approx(central_difference([&](double p) { return flow_at(p, 9e4, 3e4, c_i, c_j); }, 0.26,
                                  1e-6))
            .epsilon(1e-7));

  // Advection, upwind: water entering i brings j's air; water leaving takes i's.
  CHECK(advected_dissolved_air_into_i(2e-12, c_i, c_j) == 2e-12 * c_j);
  CHECK(advected_dissolved_air_into_i(-2e-12, c_i, c_j) == -2e-12 * c_i);
  CHECK(advected_dissolved_air_into_i(0.0, c_i, c_j) == 0.0);
}

// ------------------------------------------------------------------------------------------------
// Eqs 3-7, pore to pore
// ------------------------------------------------------------------------------------------------

TEST_CASE("pore conduit (eqs 4-5) and convective gas flow (eq 6)", "[water][gas]") {
  const double area_i = 3e-10;
  const double area_j = 5e-10;
  const double distance = 40e-6;
  const PoreConduit conduit = pore_conduit(area_i, area_j, distance);
  CHECK(conduit.area == 4e-10);
  CHECK(conduit.equivalent_radius == Approx(std::sqrt(4e-10 / pi)).epsilon(1e-15));
  CHECK(conduit.length == 0.5 * distance);  // the paper's weighting factor
  WaterTransferParameters longer;
  longer.conduit_length_factor = 0.8;
  CHECK(pore_conduit(area_i, area_j, distance, longer).length == Approx(0.8 * distance));

  const PoreConductance volume = convective_gas_volume_conductance(area_i, area_j, distance);
  const double radius = conduit.equivalent_radius;
  // The paper's eq 6 as printed: (pi/8) (1/l_eq) R_eq^4 / eta_a. Rounding of sqrt and ^4: 1e-13.
  CHECK(volume.conductance == Approx(pi / 8.0 / conduit.length * std::pow(radius, 4) /
                                     constants::air_viscosity)
                                  .epsilon(1e-13));
  const PoreConductance mass = convective_dry_air_mass_conductance(area_i, area_j, distance);
  CHECK(mass.conductance ==
        Approx(volume.conductance * dry_air_density(constants::atmospheric_pressure)).epsilon(1e-14));
  CHECK(convective_gas_volume_conductance(area_j, area_i, distance).conductance ==
        volume.conductance);
  CHECK(convective_gas_volume_conductance(0.0, 0.0, distance).conductance == 0.0);

  // Derivatives: K ~ A_eq^2 (central difference exact but for rounding, eps / 1e-3); K ~ 1/d
  // (truncation (h/d)^2 = 1e-10 at h = 1e-5 d). Tolerance 1e-8.
  CHECK(volume.dconductance_dfree_area ==
        Approx(central_difference(
                   [&](double a) {
                     return convective_gas_volume_conductance(a, area_j, distance).conductance;
                   },
                   area_i, 1e-3 * area_i))
            .epsilon(1e-8));
  CHECK(volume.dconductance_dfree_area ==
        Approx(central_difference(
                   [&](double a) {
                     return convective_gas_volume_conductance(area_i, a, distance).conductance;
                   },
                   area_j, 1e-3 * area_j))
            .epsilon(1e-8));
  CHECK(volume.dconductance_dcentroid_distance ==
        Approx(central_difference(
                   [&](double d) {
                     return convective_gas_volume_conductance(area_i, area_j, d).conductance;
                   },
                   distance, 1e-5 * distance))
            .epsilon(1e-8));
  CHECK(mass.dconductance_dfree_area ==
        Approx(volume.dconductance_dfree_area * dry_air_density(101325.0)).epsilon(1e-14));
}

TEST_CASE("vapour diffusion between pores (eq 7)", "[water][gas]") {
  const double area_i = 3e-10;
  const double area_j = 5e-10;
  const double distance = 40e-6;
  const PoreConductance diffusion = vapour_diffusion_conductance(area_i, area_j, distance);
  const PoreConduit conduit = pore_conduit(area_i, area_j, distance);
  // The paper's D_vap pi R_eq^2 / l_eq, with D_vap = 2.39e-5 m^2/s (docs/theory/water_laws.md §5, corrections).
  CHECK(diffusion.conductance == Approx(2.39e-5 * pi * conduit.equivalent_radius *
                                        conduit.equivalent_radius / conduit.length)
                                     .epsilon(1e-14));
  // Vapour moves from the wetter pore: i at p_v0, j at p_v,eq(90 kPa); i loses.
  const double rate = exchange_rate_into_i(diffusion.conductance, vapour_concentration(2250.0),
                                           vapour_concentration(equilibrium_vapour_pressure(9e4)));
  CHECK(rate < 0.0);
  // Linear in A_eq: central differences exact but for rounding; 1/d as for eq 6. Tolerance 1e-8.
  CHECK(diffusion.dconductance_dfree_area ==
        Approx(central_difference(
                   [&](double a) { return vapour_diffusion_conductance(a, area_j, distance).conductance; },
                   area_i, 1e-3 * area_i))
            .epsilon(1e-8));
  CHECK(diffusion.dconductance_dcentroid_distance ==
        Approx(central_difference(
                   [&](double d) { return vapour_diffusion_conductance(area_i, area_j, d).conductance; },
                   distance, 1e-5 * distance))
            .epsilon(1e-8));
}

TEST_CASE("two-reservoir consistency: eq 3 exchanges conserve mass exactly", "[water][gas]") {
  // Two closed pores holding dry air, gas volumes 2e-15 and 5e-15 m^3, joined by an eq 6
  // conduit; explicit steps of 0.1 of the exchange's time constant. What leaves i enters j: the
  // total mass changes only by the rounding of the two additions, <= 2 eps per step.
  const double volume_i = 2e-15;
  const double volume_j = 5e-15;
  const PoreConductance conductance = convective_dry_air_mass_conductance(3e-10, 5e-10, 40e-6);
  double mass_i = dry_air_density(1.2e5) * volume_i;
  double mass_j = dry_air_density(0.9e5) * volume_j;
  const double total = mass_i + mass_j;
  // dp/dm = R T / (M_a V): the pressure difference decays at rate K (dp/dm_i + dp/dm_j).
  const double dpressure_dmass_i = dry_air_pressure_from_density(1.0 / volume_i);
  const double dpressure_dmass_j = dry_air_pressure_from_density(1.0 / volume_j);
  const double time_constant =
      1.0 / (conductance.conductance * (dpressure_dmass_i + dpressure_dmass_j));
  const double time_step = 0.1 * time_constant;
  const int steps = 400;
  for (int step = 0; step < steps; ++step) {
    const double pressure_i = dry_air_pressure_from_density(mass_i / volume_i);
    const double pressure_j = dry_air_pressure_from_density(mass_j / volume_j);
    const double transferred =
        exchange_rate_into_i(conductance.conductance, pressure_i, pressure_j) * time_step;
    mass_i += transferred;
    mass_j -= transferred;
  }
  CHECK(std::abs(mass_i + mass_j - total) <= 2.0 * steps * epsilon * total);
  // And the pressures have equalised: (1 - 0.1)^400 = 5e-19 of the initial 30 kPa difference.
  const double pressure_i = dry_air_pressure_from_density(mass_i / volume_i);
  const double pressure_j = dry_air_pressure_from_density(mass_j / volume_j);
  CHECK(std::abs(pressure_i - pressure_j) <= 1e-9 * pressure_i);
}

// ------------------------------------------------------------------------------------------------
// Eq 13's time scale: a meniscus pair on one 20 um-radius grain
// ------------------------------------------------------------------------------------------------

TEST_CASE("film flow relaxes a 20 um meniscus pair in ~1e-5 to 1e-4 s (water_laws.md section 7)", "[water][film]") {
  // Time constant of one meniscus against a neighbour held at its suction: |dV/ds| / K; of a
  // pair of equal menisci exchanging with each other: half of it (Delta s decays at 2K/|dV/ds|).
  // dV/ds and psi from the toroidal bridge at 90 and 10 kPa (constants above).
  struct Case {
    double suction;
    double filling_angle;
    double dvolume_dsuction;
    double angle_between;
  };
  const std::vector<Case> cases = {
      {9e4, filling_angle_90kPa, dvolume_dsuction_90kPa, 0.5 * pi},
      {9e4, filling_angle_90kPa, dvolume_dsuction_90kPa, 2.0 * pi / 3.0},
      {9e4, filling_angle_90kPa, dvolume_dsuction_90kPa, pi},
      {9e4, filling_angle_90kPa, -1e-21, 0.5 * pi},  // the brief's round dV/ds
      {1e4, filling_angle_10kPa, dvolume_dsuction_10kPa, 0.5 * pi},
  };
  for (const Case& c : cases) {
    const FilmGeometry geometry =
        film_geometry(grain_radius, c.angle_between, c.filling_angle, c.filling_angle);
    const double conductance = film_water_flow(geometry, c.suction, c.suction).conductance;
    const double single_time = std::abs(c.dvolume_dsuction) / conductance;
    INFO("s = " << c.suction << " Pa, angle = " << c.angle_between << " rad: K = " << conductance
                << " m^3/(Pa s), tau = " << single_time << " s");
    CHECK(single_time >= 1e-5);
    CHECK(single_time <= 1e-4);
    // The pair's e-folding time is half: within [5e-6, 5e-5] s.
    CHECK(0.5 * single_time >= 5e-6);
    CHECK(0.5 * single_time <= 5e-5);
  }
}

TEST_CASE("film flow between two menisci: exact water conservation and exponential relaxation",
          "[water][film]") {
  // Two equal menisci on one grain, linearised around 60 kPa: s(V) = s_0 + (V - V_0) / (dV/ds).
  // The mean suction, hence K, stays fixed, so Delta s(t) = Delta s(0) exp(-t/tau),
  // tau = |dV/ds| / (2K). Integrated with RK4 at tau/200 up to t = tau: RK4's error
  // ~ (1/200)^4 / 120 ~ 5e-12 relative; tolerance 1e-9 on exp(-1).
  const double dvolume_dsuction = dvolume_dsuction_90kPa;
  const double reference_suction = 6e4;
  const double reference_volume = volume_90kPa;
  const FilmGeometry geometry =
      film_geometry(grain_radius, 0.5 * pi, filling_angle_90kPa, filling_angle_90kPa);
  auto suction_of = [&](double volume) {
    return reference_suction + (volume - reference_volume) / dvolume_dsuction;
  };
  auto flow_into_i = [&](double volume_i, double volume_j) {
    return film_water_flow(geometry, suction_of(volume_i), suction_of(volume_j)).water_flow_into_i;
  };
  double volume_i = reference_volume + 3e4 * dvolume_dsuction;  // s_i = 90 kPa
  double volume_j = reference_volume - 3e4 * dvolume_dsuction;  // s_j = 30 kPa
  const double total = volume_i + volume_j;
  const double initial_difference = suction_of(volume_i) - suction_of(volume_j);
  const double conductance = film_water_flow(geometry, 6e4, 6e4).conductance;
  const double time_constant = std::abs(dvolume_dsuction) / (2.0 * conductance);
  const int steps = 200;
  const double dt = time_constant / steps;
  for (int step = 0; step < steps; ++step) {
    // RK4 on V_i; V_j = total - V_i would hide a conservation error, so both are stepped with
    // the one flow, as a model assembly would.
    const double k1 = flow_into_i(volume_i, volume_j);
    const double k2 = flow_into_i(volume_i + 0.5 * dt * k1, volume_j - 0.5 * dt * k1);
    const double k3 = flow_into_i(volume_i + 0.5 * dt * k2, volume_j - 0.5 * dt * k2);
    const double k4 = flow_into_i(volume_i + dt * k3, volume_j - dt * k3);
    const double transferred = dt * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0;
    volume_i += transferred;
    volume_j -= transferred;
  }
  CHECK(std::abs(volume_i + volume_j - total) <= 2.0 * steps * epsilon * total);
  const double difference = suction_of(volume_i) - suction_of(volume_j);
  // The high-suction meniscus took water: its suction fell toward the other's.
  CHECK(difference / initial_difference == Approx(std::exp(-1.0)).epsilon(1e-9));
  // At s_mean = 60 kPa and a right angle between the menisci: 5.16e-6 s (theory page, section 7).
  CHECK(time_constant == Approx(5.16e-6).epsilon(0.01));
}

// ------------------------------------------------------------------------------------------------
// Eqs 9-11, pore to meniscus
// ------------------------------------------------------------------------------------------------

TEST_CASE("evaporation and condensation (eq 9)", "[water][gas]") {
  const double area = 0.5 * interface_area_90kPa;  // half faces this pore (docs/theory/water_laws.md §3)
  const double suction = 9e4;
  const double equilibrium = equilibrium_vapour_pressure(suction);
  CHECK(meniscus_evaporation(equilibrium, suction, area).vapour_flow_into_pore == 0.0);
  const MeniscusEvaporation drying = meniscus_evaporation(0.5 * equilibrium, suction, area);
  CHECK(drying.vapour_flow_into_pore ==
        Approx(5.1e-9 * 0.5 * equilibrium * area).epsilon(1e-14));
  CHECK(meniscus_evaporation(1.1 * equilibrium, suction, area).vapour_flow_into_pore < 0.0);

  // Derivatives: linear in p_v and A (rounding only, eps / 1e-4 at h = 1e-4 x value);
  // exp in s (as for eq 8, h = 100 Pa, truncation 1e-13). Tolerance 1e-8.
  const double vapour_pressure = 2000.0;
  const MeniscusEvaporation evaporation = meniscus_evaporation(vapour_pressure, suction, area);
  CHECK(evaporation.dflow_dvapour_pressure ==
        Approx(central_difference(
                   [&](double p) { return meniscus_evaporation(p, suction, area).vapour_flow_into_pore; },
                   vapour_pressure, 0.2))
            .epsilon(1e-8));
  CHECK(evaporation.dflow_dsuction ==
        Approx(central_difference(
                   [&](double s) {
                     return meniscus_evaporation(vapour_pressure, s, area).vapour_flow_into_pore;
                   },
                   suction, 100.0))
            .epsilon(1e-8));
  CHECK(evaporation.dflow_dinterface_area ==
        Approx(central_difference(
                   [&](double a) {
                     return meniscus_evaporation(vapour_pressure, suction, a).vapour_flow_into_pore;
                   },
                   area, 1e-4 * area))
            .epsilon(1e-8));
}

TEST_CASE("vapour exchange is very slow next to film flow (water_laws.md section 7)", "[water][gas][film]") {
  // A wet pore (p_v = p_v0) against a 90 kPa meniscus: condensation driven by ~1.5 Pa, against
  // the film flow between a 90 kPa and a 10 kPa meniscus on one grain. Computed ratio ~4e10.
  const double condensation = -meniscus_evaporation(equilibrium_vapour_pressure(0.0), 9e4,
                                                    0.5 * interface_area_90kPa)
                                   .vapour_flow_into_pore;
  const FilmGeometry geometry =
      film_geometry(grain_radius, 0.5 * pi, filling_angle_90kPa, filling_angle_10kPa);
  const double film_mass_flow =
      constants::water_density * film_water_flow(geometry, 9e4, 1e4).water_flow_into_i;
  CHECK(condensation > 0.0);
  CHECK(film_mass_flow / condensation > 1e9);
}

TEST_CASE("dissolved air (eq 10): rate form, exact exponential update, stability",
          "[water][gas]") {
  const double area = interface_area_90kPa;
  const double volume = volume_90kPa;
  const double start = 0.010;
  const double equilibrium = henry_equilibrium_concentration(101325.0);
  const double time_constant = dissolved_air_relaxation_time(area, volume);
  CHECK(time_constant == Approx(volume / (8.9e-5 * area)).epsilon(1e-14));  // ~8e-3 s
  CHECK(dissolved_air_concentration_rate(start, equilibrium, area, volume) ==
        Approx((equilibrium - start) / time_constant).epsilon(1e-14));

  // The update is the exact solution C_eq + (C_0 - C_eq) exp(-dt/tau): rounding, 1e-14.
  for (const double fraction : {1e-6, 0.01, 0.5, 1.0, 3.0, 20.0}) {
    const double dt = fraction * time_constant;
    INFO("dt / tau = " << fraction);
    CHECK(dissolved_air_after_step(start, equilibrium, area, volume, dt) ==
          Approx(equilibrium + (start - equilibrium) * std::exp(-fraction)).epsilon(1e-14));
  }
  // ... and equals a fine RK4 integration of the rate ODE over 3 tau (1500 steps, error
  // ~ (1/500)^4 / 120 ~ 1e-13 relative to C_eq - C_0; tolerance 1e-10 of it).
  double integrated = start;
  const int steps = 1500;
  const double dt = 3.0 * time_constant / steps;
  auto rate = [&](double c) {
    return dissolved_air_concentration_rate(c, equilibrium, area, volume);
  };
  for (int step = 0; step < steps; ++step) {
    const double k1 = rate(integrated);
    const double k2 = rate(integrated + 0.5 * dt * k1);
    const double k3 = rate(integrated + 0.5 * dt * k2);
    const double k4 = rate(integrated + dt * k3);
    integrated += dt * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0;
  }
  const double updated =
      dissolved_air_after_step(start, equilibrium, area, volume, 3.0 * time_constant);
  CHECK(std::abs(updated - integrated) <= 1e-10 * (equilibrium - start));

  // Stable for any dt: between C_0 and C_eq, monotone in dt, C_eq in the limit; dt = 0 is C_0.
  CHECK(dissolved_air_after_step(start, equilibrium, area, volume, 0.0) == start);
  double previous = start;
  for (double dt_over_tau = 1e-12; dt_over_tau <= 1e12; dt_over_tau *= 10.0) {
    const double c =
        dissolved_air_after_step(start, equilibrium, area, volume, dt_over_tau * time_constant);
    INFO("dt / tau = " << dt_over_tau);
    CHECK(c >= previous);
    CHECK(c <= equilibrium);
    previous = c;
  }
  CHECK(dissolved_air_after_step(start, equilibrium, area, volume, 1e6 * time_constant) ==
        equilibrium);
  CHECK(dissolved_air_after_step(start, equilibrium, area, volume, 1e300) == equilibrium);
  // Desorption (C_0 above C_eq) is bounded the same way.
  const double degassed = dissolved_air_after_step(0.03, equilibrium, area, volume, 1e3);
  CHECK(degassed >= equilibrium);
  CHECK(degassed <= 0.03);
  // Two half steps are one step (the exact flow is a semigroup): rounding, 1e-13 of the change.
  const double half = dissolved_air_after_step(start, equilibrium, area, volume, 0.35 * time_constant);
  const double twice = dissolved_air_after_step(half, equilibrium, area, volume, 0.35 * time_constant);
  const double once = dissolved_air_after_step(start, equilibrium, area, volume, 0.7 * time_constant);
  CHECK(std::abs(twice - once) <= 1e-13 * (equilibrium - start));
  // No interface (a submerged meniscus): no exchange, infinite time constant.
  CHECK(dissolved_air_after_step(start, equilibrium, 0.0, volume, 1.0) == start);
  CHECK(std::isinf(dissolved_air_relaxation_time(0.0, volume)));
}

TEST_CASE("dissolved air exchange in eq 3 form (eqs 10-11)", "[water][gas][derivative]") {
  const double area = interface_area_90kPa;
  const double concentration = 0.02;
  const double pressure = 1.0e5;
  const DissolvedAirExchange exchange = dissolved_air_exchange(pressure, concentration, area);
  CHECK(exchange.equilibrium_concentration == henry_equilibrium_concentration(pressure));
  CHECK(exchange.air_flow_into_meniscus ==
        Approx(volume_90kPa * dissolved_air_concentration_rate(
                                  concentration, exchange.equilibrium_concentration, area,
                                  volume_90kPa))
            .epsilon(1e-14));
  CHECK(exchange.air_flow_into_meniscus > 0.0);  // undersaturated water dissolves air
  // At Henry's equilibrium, no exchange.
  CHECK(dissolved_air_exchange(pressure, henry_equilibrium_concentration(pressure), area)
            .air_flow_into_meniscus == 0.0);
  // Linear in p_a, C and A: rounding only at h = 1e-4 x value; tolerance 1e-9.
  CHECK(exchange.dflow_ddry_air_pressure ==
        Approx(central_difference(
                   [&](double p) { return dissolved_air_exchange(p, concentration, area).air_flow_into_meniscus; },
                   pressure, 10.0))
            .epsilon(1e-9));
  CHECK(exchange.dflow_dconcentration ==
        Approx(central_difference(
                   [&](double c) { return dissolved_air_exchange(pressure, c, area).air_flow_into_meniscus; },
                   concentration, 2e-6))
            .epsilon(1e-9));
  CHECK(exchange.dflow_dinterface_area ==
        Approx(central_difference(
                   [&](double a) { return dissolved_air_exchange(pressure, concentration, a).air_flow_into_meniscus; },
                   area, 1e-4 * area))
            .epsilon(1e-9));
}

// ------------------------------------------------------------------------------------------------
// Inadmissible input
// ------------------------------------------------------------------------------------------------

TEST_CASE("water laws reject inadmissible input, naming the argument", "[water][errors]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const FilmGeometry geometry = film_geometry(grain_radius, 0.5 * pi, 0.26, 0.4);

  require_rejects([] { kovacs_film_thickness(0.0, grain_radius); }, "suction");
  require_rejects([] { kovacs_film_thickness(9e4, -2e-5); }, "particle_radius");
  require_rejects([&] { film_thickness(nan, grain_radius); }, "suction");
  require_rejects([&] { film_thickness(inf, grain_radius); }, "suction");
  require_rejects([] { film_thickness(9e4, 0.0); }, "particle_radius");
  require_rejects([] { film_thickness_derivative(9e4, -1.0); }, "particle_radius");
  require_rejects([] { film_cap_suction(0.0); }, "particle_radius");
  require_rejects(
      [] {
        WaterTransferParameters bad;
        bad.kovacs_shape = 0.0;
        film_thickness(9e4, grain_radius, bad);
      },
      "parameters.kovacs_shape");
  require_rejects([] { film_geometry(-1e-5, 1.0, 0.2, 0.2); }, "particle_radius");
  require_rejects([] { film_geometry(grain_radius, 4.0, 0.2, 0.2); }, "angle_between_menisci");
  require_rejects([] { film_geometry(grain_radius, 1.0, -0.1, 0.2); }, "filling_angle_i");
  require_rejects([] { film_geometry(grain_radius, 3.0, 0.2, 1.7); }, "filling_angle_j");
  require_rejects([] { film_geometry(grain_radius, 1.0, 0.2, 0.2, -1.0); }, "minimum_free_length");
  require_rejects([&] { film_water_flow(geometry, nan, 1e4); }, "suction_i");
  require_rejects([&] { film_water_flow(FilmGeometry{}, 1e4, 1e4); }, "geometry.particle_radius");
  require_rejects(
      [&] {
        WaterTransferParameters bad;
        bad.water_viscosity = -1e-3;
        film_water_flow(geometry, 1e4, 2e4, bad);
      },
      "parameters.water_viscosity");
  require_rejects([&] { film_dissolved_air_diffusion(geometry, 1e4, 1e4, -0.1, 0.0); },
                  "concentration_i");
  require_rejects([] { advected_dissolved_air_into_i(1e-12, 0.0, -1.0); }, "concentration_j");

  require_rejects([&] { equilibrium_vapour_pressure(nan); }, "suction");
  require_rejects(
      [] {
        WaterTransferParameters bad;
        bad.temperature = 0.0;
        equilibrium_vapour_pressure(1e4, bad);
      },
      "parameters.temperature");
  require_rejects([] { suction_from_vapour_pressure(0.0); }, "vapour_pressure");
  require_rejects([] { vapour_concentration(-1.0); }, "vapour_pressure");
  require_rejects([] { dry_air_density(-1.0); }, "dry_air_pressure");
  require_rejects([] { henry_equilibrium_concentration(-1.0); }, "dry_air_pressure");

  require_rejects([] { exchange_rate_into_i(-1.0, 0.0, 1.0); }, "conductance");
  require_rejects([] { pore_conduit(-1e-10, 1e-10, 1e-5); }, "free_area_i");
  require_rejects([] { convective_gas_volume_conductance(1e-10, -1e-10, 1e-5); }, "free_area_j");
  require_rejects([] { convective_dry_air_mass_conductance(1e-10, 1e-10, 0.0); },
                  "centroid_distance");
  require_rejects([] { vapour_diffusion_conductance(1e-10, 1e-10, -1e-5); }, "centroid_distance");
  require_rejects(
      [] {
        WaterTransferParameters bad;
        bad.conduit_length_factor = 0.0;
        vapour_diffusion_conductance(1e-10, 1e-10, 1e-5, bad);
      },
      "parameters.conduit_length_factor");
  require_rejects([] { meniscus_evaporation(2000.0, 1e4, -1e-11); }, "interface_area");
  require_rejects([] { meniscus_evaporation(-1.0, 1e4, 1e-11); }, "pore_vapour_pressure");
  require_rejects([] { dissolved_air_concentration_rate(0.01, 0.02, 1e-11, 0.0); }, "water_volume");
  require_rejects([] { dissolved_air_after_step(0.01, 0.02, 1e-11, 1e-17, -1.0); }, "time_step");
  require_rejects([] { dissolved_air_relaxation_time(1e-11, -1e-17); }, "water_volume");
  require_rejects([] { dissolved_air_exchange(-1.0, 0.01, 1e-11); }, "dry_air_pressure");
}
