// `wetgrain bridge`: one capillary bridge, toroidal or exact Young-Laplace, and
// `wetgrain bridge-table`: a sweep of them as CSV, the data behind the Figure-4 charts.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <iostream>
#include <limits>
#include <string>

#include "cli.hpp"
#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/capillary/young_laplace.hpp"
#include "wetgrain/io/csv_writer.hpp"

namespace po = boost::program_options;
using wetgrain::units::Dimension;

namespace wetgrain::app {

namespace {

struct PairOptions {
  capillary::PairGeometry geometry;
  std::string model = "toroidal";
};

void add_pair_options(po::options_description& options) {
  options.add_options()
      ("r1", po::value<std::string>(), "radius of sphere 1 (length, e.g. 20um)")
      ("r2", po::value<std::string>(), "radius of sphere 2 (length)")
      ("gap", po::value<std::string>()->default_value("0"),
       "surface gap D (length): >0 quasi-contact, 0 strict contact, <0 over-contact")
      ("contact-angle", po::value<std::string>()->default_value("0"), "contact angle (angle, e.g. 10deg)")
      ("model", po::value<std::string>()->default_value("toroidal"), "toroidal | young-laplace");
}

PairOptions read_pair_options(const po::variables_map& vm) {
  PairOptions p;
  for (const char* name : {"r1", "r2"}) {
    if (!vm.count(name)) throw CliError(std::string("--") + name + " is required (a positive length, e.g. 20um)");
  }
  p.geometry.r1 = quantity_option(vm, "r1", Dimension::length);
  p.geometry.r2 = quantity_option(vm, "r2", Dimension::length);
  p.geometry.gap = quantity_option(vm, "gap", Dimension::length);
  p.geometry.contact_angle = quantity_option(vm, "contact-angle", Dimension::angle);
  for (const char* name : {"r1", "r2"}) {
    const double r = std::string(name) == "r1" ? p.geometry.r1 : p.geometry.r2;
    if (!(r > 0.0)) {
      throw CliError(std::string("--") + name + ": '" + vm[name].as<std::string>() +
                     "' is not a positive length");
    }
  }
  if (!(p.geometry.gap > -std::fmin(p.geometry.r1, p.geometry.r2))) {
    throw CliError("--gap: '" + vm["gap"].as<std::string>() +
                   "' is an overlap as deep as the smaller sphere; expected a gap above -min(r1, r2)");
  }
  if (!(p.geometry.contact_angle >= 0.0 && p.geometry.contact_angle < 0.5 * constants::pi)) {
    throw CliError("--contact-angle: '" + vm["contact-angle"].as<std::string>() +
                   "' is outside [0, 90deg)");
  }
  p.model = vm["model"].as<std::string>();
  if (p.model != "toroidal" && p.model != "young-laplace") {
    throw CliError("--model: '" + p.model + "' is not a model; expected toroidal or young-laplace");
  }
  return p;
}

const char* contact_kind(double gap) {
  return gap > 0.0 ? "quasi-contact" : (gap < 0.0 ? "over-contact" : "strict contact");
}


void print_json(const PairOptions& p, const capillary::BridgeState& b, double rupture,
                bool rupture_by_geometry, const capillary::BridgeDerivatives* d) {
  const std::pair<const char*, double> fields[] = {
      {"r1", p.geometry.r1}, {"r2", p.geometry.r2}, {"gap", p.geometry.gap},
      {"contact_angle", p.geometry.contact_angle}, {"volume", b.volume}, {"suction", b.suction},
      {"force", b.force}, {"psi1", b.psi1}, {"psi2", b.psi2}, {"meridian_radius", b.meridian_radius},
      {"neck_radius", b.neck_radius}, {"interface_area", b.interface_area},
      {"rupture_distance", rupture}};
  std::string out = "{\"model\": \"" + p.model + "\"";
  for (const auto& [key, value] : fields) out += std::string(", \"") + key + "\": " + io::format_round_trip(value);
  out += std::string(", \"rupture_criterion\": \"") +
         (rupture_by_geometry ? "neck closes" : "Lian et al. 1993") + "\"";
  if (d) {
    const std::pair<const char*, double> partials[] = {
        {"dforce_dgap_at_volume", d->dforce_dgap_at_volume}, {"dforce_dvolume", d->dforce_dvolume},
        {"dsuction_dgap_at_volume", d->dsuction_dgap_at_volume},
        {"dsuction_dvolume", d->dsuction_dvolume},
        {"dforce_dgap_at_suction", d->dforce_dgap_at_suction},
        {"dvolume_dgap_at_suction", d->dvolume_dgap_at_suction}};
    out += ", \"derivatives\": {";
    bool first = true;
    for (const auto& [key, value] : partials) {
      out += std::string(first ? "" : ", ") + "\"" + key + "\": " + io::format_round_trip(value);
      first = false;
    }
    out += "}";
  }
  std::printf("%s}\n", out.c_str());
}

void print_text(const PairOptions& p, const capillary::BridgeState& b, double rupture,
                bool rupture_by_geometry) {
  const auto& g = p.geometry;
  std::printf("%s bridge, %s\n", p.model.c_str(), contact_kind(g.gap));
  std::printf("  r1, r2            %.6g um, %.6g um\n", g.r1 * 1e6, g.r2 * 1e6);
  std::printf("  gap D             %.6g um\n", g.gap * 1e6);
  std::printf("  contact angle     %.6g deg\n", g.contact_angle * 180.0 / constants::pi);
  std::printf("  volume V          %.6e m^3\n", b.volume);
  std::printf("  suction s         %.6g kPa\n", b.suction * 1e-3);
  std::printf("  force F           %.6g uN (attractive; 2 pi sigma R_eff = %.6g uN)\n", b.force * 1e6,
              4.0 * constants::pi * g.surface_tension * g.r1 * g.r2 / (g.r1 + g.r2) * 1e6);
  std::printf("  filling psi1      %.6g rad (%.4g deg)\n", b.psi1, b.psi1 * 180.0 / constants::pi);
  std::printf("  filling psi2      %.6g rad (%.4g deg)\n", b.psi2, b.psi2 * 180.0 / constants::pi);
  std::printf("  meridian rho      %.6g um\n", b.meridian_radius * 1e6);
  std::printf("  neck radius r_n   %.6g um\n", b.neck_radius * 1e6);
  std::printf("  interface A_LAT   %.6g um^2\n", b.interface_area * 1e12);
  std::printf("  rupture distance  %.6g um (%s)\n", rupture * 1e6,
              rupture_by_geometry ? "where the toroidal neck closes" : "Lian et al. 1993");
}

}  // namespace

int bridge_command(int argc, char** argv) {
  po::options_description options(
      "wetgrain bridge: one liquid bridge between two spheres.\n"
      "Numbers are SI unless they carry a unit (20um, 0.2um, 90kPa, 1e-17m3, 10deg).\n"
      "Give exactly one of --suction and --volume. Options");
  add_pair_options(options);
  options.add_options()
      ("suction", po::value<std::string>(), "matric suction s = p_a - p_w (pressure, e.g. 90kPa)")
      ("volume", po::value<std::string>(), "liquid volume of the bridge (volume, e.g. 4e-17m3)")
      ("json", "print one JSON object of SI values")
      ("help", "this help");
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm)) return 0;
  const PairOptions p = read_pair_options(vm);
  const bool by_suction = vm.count("suction") > 0, by_volume = vm.count("volume") > 0;
  if (by_suction == by_volume) {
    throw CliError(by_suction ? "--suction and --volume are both given; give exactly one"
                              : "give exactly one of --suction (e.g. 90kPa) and --volume (e.g. 4e-17m3)");
  }
  const std::string which = by_suction ? "suction" : "volume";
  const double value = by_suction ? quantity_option(vm, "suction", Dimension::pressure)
                                  : quantity_option(vm, "volume", Dimension::volume);
  if (by_volume && !(value > 0.0)) {
    throw CliError("--volume: '" + vm["volume"].as<std::string>() + "' is not a positive volume");
  }
  capillary::BridgeState bridge;
  capillary::BridgeDerivatives derivatives;
  const bool toroidal = p.model == "toroidal";
  try {
    if (toroidal) {
      bridge = by_suction ? capillary::toroidal_from_suction(p.geometry, value, &derivatives)
                          : capillary::toroidal_from_volume(p.geometry, value, &derivatives);
    } else {
      bridge = by_suction ? capillary::young_laplace_from_suction(p.geometry, value)
                          : capillary::young_laplace_from_volume(p.geometry, value);
    }
  } catch (const capillary::NoBridge& e) {
    throw CliError("--" + which + ": '" + vm[which].as<std::string>() + "' at --gap '" +
                   vm["gap"].as<std::string>() + "': " + e.what());
  }
  bool by_geometry = false;
  const double rupture = capillary::rupture_distance(p.geometry.r1, p.geometry.r2, bridge.volume,
                                                     p.geometry.contact_angle, &by_geometry);
  if (vm.count("json")) {
    print_json(p, bridge, rupture, by_geometry, toroidal ? &derivatives : nullptr);
  } else {
    print_text(p, bridge, rupture, by_geometry);
  }
  return 0;
}

int bridge_table_command(int argc, char** argv) {
  po::options_description options(
      "wetgrain bridge-table: a sweep of bridges as CSV on stdout, toroidal and Young-Laplace side by\n"
      "side (at equal volume in a filling-angle sweep, equal suction in a suction sweep). Sweeps the toroidal filling angle psi1 (--sweep filling-angle) or\n"
      "the suction on a log scale (--sweep suction). Options");
  add_pair_options(options);
  options.add_options()
      ("sweep", po::value<std::string>()->default_value("filling-angle"), "filling-angle | suction")
      ("from", po::value<std::string>(), "first psi1 (angle) or suction (pressure)")
      ("to", po::value<std::string>(), "last psi1 (angle) or suction (pressure)")
      ("points", po::value<int>()->default_value(40), "number of rows")
      ("help", "this help");
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm)) return 0;
  const PairOptions p = read_pair_options(vm);
  const std::string sweep = vm["sweep"].as<std::string>();
  if (sweep != "filling-angle" && sweep != "suction") {
    throw CliError("--sweep: '" + sweep + "' is not a sweep; expected filling-angle or suction");
  }
  const Dimension dim = sweep == "suction" ? Dimension::pressure : Dimension::angle;
  for (const char* name : {"from", "to"}) {
    if (!vm.count(name)) throw CliError(std::string("--") + name + " is required");
  }
  const double from = quantity_option(vm, "from", dim), to = quantity_option(vm, "to", dim);
  const int points = vm["points"].as<int>();
  if (points < 2) throw CliError("--points: expected at least 2");
  if (sweep == "suction" && !(from > 0.0 && to > 0.0)) {
    throw CliError("--from/--to: a suction sweep is logarithmic and needs positive suctions");
  }
  const double twopisr = 4.0 * constants::pi * p.geometry.surface_tension * p.geometry.r1 *
                         p.geometry.r2 / (p.geometry.r1 + p.geometry.r2);
  std::printf("# gap=%.17g m r1=%.17g m r2=%.17g m contact_angle=%.17g rad; F_norm = F/(4 pi sigma r1 r2/(r1+r2)); "
              "err_* = toroidal/young_laplace - 1 (at equal %s); nan where no bridge\n",
              p.geometry.gap, p.geometry.r1, p.geometry.r2, p.geometry.contact_angle,
              sweep == "filling-angle" ? "volume" : "suction");
  std::printf("suction,psi1_tor,volume_tor,force_tor,fnorm_tor,psi1_yl,volume_yl,force_yl,fnorm_yl,err_force,err_volume\n");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < points; ++i) {
    const double t = static_cast<double>(i) / (points - 1);
    capillary::BridgeState tor;
    try {
      if (sweep == "filling-angle") {
        tor = capillary::toroidal_from_filling_angle(p.geometry, from + t * (to - from));
      } else {
        tor = capillary::toroidal_from_suction(p.geometry, from * std::pow(to / from, t));
      }
    } catch (const capillary::NoBridge&) {
      continue;  // outside the toroidal geometry's range: no row
    }
    double psi_yl = nan, v_yl = nan, f_yl = nan;
    try {
      // A filling-angle sweep compares bridges holding the same water (on a quasi-contact it also
      // runs along the small-neck branch, where equal suction would pair two different bridges);
      // a suction sweep compares at equal suction.
      const capillary::BridgeState yl = sweep == "filling-angle"
                                            ? capillary::young_laplace_from_volume(p.geometry, tor.volume)
                                            : capillary::young_laplace_from_suction(p.geometry, tor.suction);
      psi_yl = yl.psi1;
      v_yl = yl.volume;
      f_yl = yl.force;
    } catch (const capillary::NoBridge&) {
    }
    std::printf("%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", tor.suction,
                tor.psi1, tor.volume, tor.force, tor.force / twopisr, psi_yl, v_yl, f_yl, f_yl / twopisr,
                tor.force / f_yl - 1.0, tor.volume / v_yl - 1.0);
  }
  return 0;
}

}  // namespace wetgrain::app
