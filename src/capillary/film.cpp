// Kovacs film thickness (eq 12), film liquid flow (eq 13) and dissolved-air diffusion along the
// film (eq 14). See film.hpp and docs/theory/water_laws.md.
#include "wetgrain/capillary/film.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "water_law_checks.hpp"

namespace wetgrain::capillary {

namespace {

using water_law_checks::reject_argument;
using water_law_checks::require_finite;
using water_law_checks::require_non_negative;
using water_law_checks::require_positive;

// Kovacs' law is dimensional: delta, D_H and s are all in centimetres (s as a water head).
constexpr double centimetres_per_metre = 100.0;

void check_kovacs_parameters(const char* law, const WaterTransferParameters& parameters) {
  require_positive(law, "parameters.kovacs_constant", parameters.kovacs_constant);
  require_positive(law, "parameters.kovacs_shape", parameters.kovacs_shape);
  require_positive(law, "parameters.water_density", parameters.water_density);
  require_positive(law, "parameters.gravity", parameters.gravity);
}

double film_cap(const char* law, double particle_radius, const WaterTransferParameters& parameters) {
  require_positive(law, "parameters.film_cap_fraction", parameters.film_cap_fraction);
  return parameters.film_cap_fraction * particle_radius;
}

// Eq 12 without argument checks (callers check): suction > 0, particle_radius > 0.
double kovacs_unchecked(double suction, double particle_radius,
                        const WaterTransferParameters& parameters) {
  const double diameter_cm = 2.0 * particle_radius * centimetres_per_metre;  // D_H = 2 R
  const double head_cm = suction / parameters.water_unit_weight() * centimetres_per_metre;
  const double thickness_cm = parameters.kovacs_constant *
                              std::cbrt(diameter_cm / parameters.kovacs_shape) /
                              std::pow(head_cm, 1.0 / 6.0);
  return thickness_cm / centimetres_per_metre;
}

// delta and d delta/ds of the capped law.
struct Thickness {
  double value;
  double derivative;
};

Thickness capped_thickness(const char* law, double suction, double particle_radius,
                           const WaterTransferParameters& parameters) {
  require_finite(law, "suction", suction);
  require_positive(law, "particle_radius", particle_radius);
  check_kovacs_parameters(law, parameters);
  const double cap = film_cap(law, particle_radius, parameters);
  if (suction <= 0.0) return {cap, 0.0};  // s -> 0 (and a saturated s <= 0) -> the cap (docs/theory/water_laws.md section 4)
  const double kovacs = kovacs_unchecked(suction, particle_radius, parameters);
  if (kovacs >= cap) return {cap, 0.0};
  return {kovacs, -kovacs / (6.0 * suction)};  // delta ~ s^(-1/6)
}

void check_film_geometry(const char* law, const FilmGeometry& geometry) {
  require_positive(law, "geometry.particle_radius", geometry.particle_radius);
  require_positive(law, "geometry.free_length", geometry.free_length);
  require_non_negative(law, "geometry.width", geometry.width);
}

}  // namespace

double kovacs_film_thickness(double suction, double particle_radius,
                             const WaterTransferParameters& parameters) {
  constexpr const char* law = "kovacs_film_thickness (eq 12)";
  require_positive(law, "suction", suction);
  require_positive(law, "particle_radius", particle_radius);
  check_kovacs_parameters(law, parameters);
  return kovacs_unchecked(suction, particle_radius, parameters);
}

double film_thickness(double suction, double particle_radius,
                      const WaterTransferParameters& parameters) {
  return capped_thickness("film_thickness (eq 12, capped)", suction, particle_radius, parameters)
      .value;
}

double film_thickness_derivative(double suction, double particle_radius,
                                 const WaterTransferParameters& parameters) {
  return capped_thickness("film_thickness_derivative (eq 12, capped)", suction, particle_radius,
                          parameters)
      .derivative;
}

double film_cap_suction(double particle_radius, const WaterTransferParameters& parameters) {
  constexpr const char* law = "film_cap_suction (eq 12)";
  require_positive(law, "particle_radius", particle_radius);
  check_kovacs_parameters(law, parameters);
  const double cap = film_cap(law, particle_radius, parameters);
  // Invert eq 12: s^(1/6) = delta_K(s = 1)/cap, with delta_K evaluated at a unit suction of 1 Pa.
  const double thickness_at_one_pascal = kovacs_unchecked(1.0, particle_radius, parameters);
  return std::pow(thickness_at_one_pascal / cap, 6.0);
}

FilmGeometry film_geometry(double particle_radius, double angle_between_menisci,
                           double filling_angle_i, double filling_angle_j,
                           double minimum_free_length) {
  constexpr const char* law = "film_geometry (eq 13, docs/theory/water_laws.md section 4)";
  constexpr double half_pi = 0.5 * constants::pi;
  require_positive(law, "particle_radius", particle_radius);
  if (!(angle_between_menisci >= 0.0 && angle_between_menisci <= constants::pi)) {
    reject_argument(law, "angle_between_menisci", angle_between_menisci, "an angle in [0, pi]");
  }
  if (!(filling_angle_i >= 0.0 && filling_angle_i <= half_pi)) {
    reject_argument(law, "filling_angle_i", filling_angle_i, "an angle in [0, pi/2]");
  }
  if (!(filling_angle_j >= 0.0 && filling_angle_j <= half_pi)) {
    reject_argument(law, "filling_angle_j", filling_angle_j, "an angle in [0, pi/2]");
  }
  require_non_negative(law, "minimum_free_length", minimum_free_length);

  FilmGeometry geometry;
  geometry.particle_radius = particle_radius;

  // l_T: sin is increasing on [0, pi/2], so the smaller contact circle has the smaller angle.
  const double width_slope_i = 2.0 * particle_radius * std::cos(filling_angle_i);
  const double width_slope_j = 2.0 * particle_radius * std::cos(filling_angle_j);
  if (filling_angle_i < filling_angle_j) {
    geometry.width = 2.0 * particle_radius * std::sin(filling_angle_i);
    geometry.dwidth_dfilling_angle_i = width_slope_i;
  } else if (filling_angle_j < filling_angle_i) {
    geometry.width = 2.0 * particle_radius * std::sin(filling_angle_j);
    geometry.dwidth_dfilling_angle_j = width_slope_j;
  } else {
    geometry.width = 2.0 * particle_radius * std::sin(filling_angle_i);
    geometry.dwidth_dfilling_angle_i = 0.5 * width_slope_i;
    geometry.dwidth_dfilling_angle_j = 0.5 * width_slope_j;
  }

  // l_C: the arc of the particle's great circle left dry of both menisci.
  const double geometric_length =
      particle_radius * (angle_between_menisci - filling_angle_i - filling_angle_j);
  if (geometric_length > minimum_free_length) {
    geometry.free_length = geometric_length;
    geometry.dfree_length_dangle = particle_radius;
    geometry.dfree_length_dfilling_angle_i = -particle_radius;
    geometry.dfree_length_dfilling_angle_j = -particle_radius;
  } else if (minimum_free_length > 0.0) {
    geometry.free_length = minimum_free_length;
    geometry.free_length_floored = true;
  } else {
    std::ostringstream message;
    message << law << ": the menisci's contact lines meet or overlap on the particle, free film "
            << "length R (angle_between_menisci - filling_angle_i - filling_angle_j) = "
            << geometric_length << " m <= 0 (angle_between_menisci = " << angle_between_menisci
            << ", filling_angle_i = " << filling_angle_i << ", filling_angle_j = "
            << filling_angle_j << " rad, particle_radius = " << particle_radius
            << " m); pass a positive minimum_free_length to floor it";
    throw MenisciOverlap(message.str());
  }
  return geometry;
}

FilmWaterFlow film_water_flow(const FilmGeometry& geometry, double suction_i, double suction_j,
                              const WaterTransferParameters& parameters) {
  constexpr const char* law = "film_water_flow (eq 13)";
  check_film_geometry(law, geometry);
  require_finite(law, "suction_i", suction_i);
  require_finite(law, "suction_j", suction_j);
  require_positive(law, "parameters.water_viscosity", parameters.water_viscosity);
  const double mean_suction = 0.5 * (suction_i + suction_j);
  const Thickness delta = capped_thickness(law, mean_suction, geometry.particle_radius, parameters);

  const double l_T = geometry.width;
  const double l_C = geometry.free_length;
  const double delta_cubed_over_3eta =
      delta.value * delta.value * delta.value / (3.0 * parameters.water_viscosity);

  FilmWaterFlow flow;
  flow.thickness = delta.value;
  flow.conductance = l_T * delta_cubed_over_3eta / l_C;
  // dK/ds_mean = 3 K delta'/delta, written without the division.
  flow.dconductance_dmean_suction = l_T * delta.value * delta.value * delta.derivative /
                                    (parameters.water_viscosity * l_C);
  const double suction_difference = suction_i - suction_j;
  flow.water_flow_into_i = flow.conductance * suction_difference;
  // s_mean moves by half of each suction's change.
  const double through_thickness = 0.5 * flow.dconductance_dmean_suction * suction_difference;
  flow.dflow_dsuction_i = flow.conductance + through_thickness;
  flow.dflow_dsuction_j = -flow.conductance + through_thickness;

  // K = (delta^3 / 3 eta) l_T / l_C: dK = (delta^3 / 3 eta) (dl_T / l_C - l_T dl_C / l_C^2).
  auto dconductance = [&](double dwidth, double dfree_length) {
    return delta_cubed_over_3eta * (dwidth - l_T * dfree_length / l_C) / l_C;
  };
  flow.dflow_dfilling_angle_i =
      dconductance(geometry.dwidth_dfilling_angle_i, geometry.dfree_length_dfilling_angle_i) *
      suction_difference;
  flow.dflow_dfilling_angle_j =
      dconductance(geometry.dwidth_dfilling_angle_j, geometry.dfree_length_dfilling_angle_j) *
      suction_difference;
  flow.dflow_dangle = dconductance(0.0, geometry.dfree_length_dangle) * suction_difference;
  return flow;
}

FilmAirDiffusion film_dissolved_air_diffusion(const FilmGeometry& geometry, double suction_i,
                                              double suction_j, double concentration_i,
                                              double concentration_j,
                                              const WaterTransferParameters& parameters) {
  constexpr const char* law = "film_dissolved_air_diffusion (eq 14)";
  check_film_geometry(law, geometry);
  require_finite(law, "suction_i", suction_i);
  require_finite(law, "suction_j", suction_j);
  require_non_negative(law, "concentration_i", concentration_i);
  require_non_negative(law, "concentration_j", concentration_j);
  require_positive(law, "parameters.dissolved_air_diffusivity",
                   parameters.dissolved_air_diffusivity);
  const double mean_suction = 0.5 * (suction_i + suction_j);
  const Thickness delta = capped_thickness(law, mean_suction, geometry.particle_radius, parameters);

  const double l_T = geometry.width;
  const double l_C = geometry.free_length;
  const double diffusivity = parameters.dissolved_air_diffusivity;
  const double concentration_difference = concentration_j - concentration_i;

  FilmAirDiffusion diffusion;
  diffusion.thickness = delta.value;
  diffusion.conductance = diffusivity * l_T * delta.value / l_C;
  diffusion.air_flow_into_i = diffusion.conductance * concentration_difference;
  diffusion.dflow_dconcentration_i = -diffusion.conductance;
  diffusion.dflow_dconcentration_j = diffusion.conductance;
  const double dconductance_dmean_suction = diffusivity * l_T * delta.derivative / l_C;
  diffusion.dflow_dsuction_i = 0.5 * dconductance_dmean_suction * concentration_difference;
  diffusion.dflow_dsuction_j = diffusion.dflow_dsuction_i;

  // K_ad = D delta l_T / l_C: dK_ad = D delta (dl_T / l_C - l_T dl_C / l_C^2).
  auto dconductance = [&](double dwidth, double dfree_length) {
    return diffusivity * delta.value * (dwidth - l_T * dfree_length / l_C) / l_C;
  };
  diffusion.dflow_dfilling_angle_i =
      dconductance(geometry.dwidth_dfilling_angle_i, geometry.dfree_length_dfilling_angle_i) *
      concentration_difference;
  diffusion.dflow_dfilling_angle_j =
      dconductance(geometry.dwidth_dfilling_angle_j, geometry.dfree_length_dfilling_angle_j) *
      concentration_difference;
  diffusion.dflow_dangle =
      dconductance(0.0, geometry.dfree_length_dangle) * concentration_difference;
  return diffusion;
}

double advected_dissolved_air_into_i(double water_flow_into_i, double concentration_i,
                                     double concentration_j) {
  constexpr const char* law = "advected_dissolved_air_into_i (eq 13 carrying eq 10's C_air)";
  require_finite(law, "water_flow_into_i", water_flow_into_i);
  require_non_negative(law, "concentration_i", concentration_i);
  require_non_negative(law, "concentration_j", concentration_j);
  const double upwind_concentration = water_flow_into_i > 0.0 ? concentration_j : concentration_i;
  return water_flow_into_i * upwind_concentration;
}

}  // namespace wetgrain::capillary
