// Explicit relaxation scheme for liquid film flow between menisci: see film_network.hpp.
#include "wetgrain/water/film_network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "wetgrain/capillary/film.hpp"
#include "wetgrain/capillary/toroidal_bridge.hpp"

namespace wetgrain::water {
namespace {

using capillary::BridgeDerivatives;
using capillary::BridgeState;
using capillary::NoBridge;

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("film_relaxation_step: " + what);
}

void validate(const std::vector<FilmGrain>& grains, const std::vector<FilmMeniscus>& menisci) {
  const int n = static_cast<int>(grains.size());
  for (int g = 0; g < n; ++g) {
    const FilmGrain& grain = grains[g];
    if (!(grain.radius > 0.0) || !std::isfinite(grain.radius)) {
      std::ostringstream m;
      m << "grain " << g << " radius = " << grain.radius << " must be positive";
      fail(m.str());
    }
    if (grain.on_boundary && !(norm(grain.outward) > 0.0)) {
      std::ostringstream m;
      m << "boundary grain " << g << " has a zero outward direction";
      fail(m.str());
    }
  }
  for (std::size_t k = 0; k < menisci.size(); ++k) {
    const FilmMeniscus& men = menisci[k];
    if (men.grain_a < 0 || men.grain_a >= n || men.grain_b < 0 || men.grain_b >= n ||
        men.grain_a == men.grain_b) {
      std::ostringstream m;
      m << "meniscus " << k << " joins grains " << men.grain_a << " and " << men.grain_b
        << " (need two distinct indices in [0, " << n << "))";
      fail(m.str());
    }
    const double ra = grains[men.grain_a].radius;
    const double rb = grains[men.grain_b].radius;
    if (std::fabs(men.geometry.r1 - ra) > 1e-12 * ra ||
        std::fabs(men.geometry.r2 - rb) > 1e-12 * rb) {
      std::ostringstream m;
      m << "meniscus " << k << " radii (" << men.geometry.r1 << ", " << men.geometry.r2
        << ") differ from its grains' (" << ra << ", " << rb << ")";
      fail(m.str());
    }
  }
}

// The solved state of one meniscus during a step.
struct Solved {
  bool ok = false;
  BridgeState bridge;
  double compliance = 0.0;  // c = -ds/dV [Pa/m^3]
};

bool solve(const FilmMeniscus& men, double volume, Solved& out) {
  try {
    BridgeDerivatives d;
    out.bridge = capillary::toroidal_from_volume(men.geometry, volume, &d, men.psi_hint);
    out.compliance = -d.dsuction_dvolume;
    out.ok = true;
  } catch (const NoBridge&) {
    out.ok = false;
  }
  return out.ok;
}

// Unit direction of meniscus m seen from grain g's centre, and its filling angle on grain g.
Vec2 direction_from(const std::vector<FilmGrain>& grains, const FilmMeniscus& men, int g) {
  const int other = (men.grain_a == g) ? men.grain_b : men.grain_a;
  return grains[other].centre - grains[g].centre;
}
double filling_angle_on(const FilmMeniscus& men, const BridgeState& b, int g) {
  return (men.grain_a == g) ? b.psi1 : b.psi2;
}
double angle_between(const Vec2& u, const Vec2& v) {
  return std::atan2(std::fabs(cross(u, v)), dot(u, v));  // in [0, pi]
}

// Eq 13 conductance between menisci i and j on grain g (j < 0: the boundary film).
double conductance(const std::vector<FilmGrain>& grains, const std::vector<FilmMeniscus>& menisci,
                   const std::vector<Solved>& state, int g, int i, int j, double boundary_suction,
                   const capillary::WaterTransferParameters& parameters,
                   const FilmStepOptions& options) {
  const FilmGrain& grain = grains[g];
  const Vec2 di = direction_from(grains, menisci[i], g);
  const double psi_i = filling_angle_on(menisci[i], state[i].bridge, g);
  const double s_i = state[i].bridge.suction;
  if (j >= 0) {
    const Vec2 dj = direction_from(grains, menisci[j], g);
    return film_exchange_flow(grain.radius, angle_between(di, dj), psi_i, filling_angle_on(menisci[j], state[j].bridge, g),
                              s_i, state[j].bridge.suction, false, parameters, options)
        .conductance;
  }
  return film_exchange_flow(grain.radius, angle_between(di, grain.outward), psi_i, 0.0, s_i, boundary_suction, true,
                            parameters, options)
      .conductance;
}

// (1 - exp(-x)) / x, continuous at x = 0.
double relaxation_factor(double x) {
  if (std::fabs(x) < 1e-300) return 1.0;
  return -std::expm1(-x) / x;
}

class Stepper {
 public:
  Stepper(const std::vector<FilmGrain>& grains, std::vector<FilmMeniscus>& menisci,
          double boundary_suction, double dt, const capillary::WaterTransferParameters& parameters,
          const FilmStepOptions& options)
      : grains_(grains),
        menisci_(menisci),
        boundary_suction_(boundary_suction),
        dt_(dt),
        parameters_(parameters),
        options_(options),
        state_(menisci.size()) {}

  FilmStepResult run() {
    for (std::size_t m = 0; m < menisci_.size(); ++m) {
      if (solve(menisci_[m], menisci_[m].volume, state_[m])) {
        menisci_[m].psi_hint = state_[m].bridge.psi1;
      } else {
        ++result_.skipped_menisci;
      }
    }
    std::vector<std::vector<int>> on_grain(grains_.size());
    for (std::size_t m = 0; m < menisci_.size(); ++m) {
      on_grain[menisci_[m].grain_a].push_back(static_cast<int>(m));
      on_grain[menisci_[m].grain_b].push_back(static_cast<int>(m));
    }
    for (std::size_t g = 0; g < grains_.size(); ++g) {
      const std::vector<int>& list = on_grain[g];  // ascending meniscus index by construction
      for (std::size_t a = 0; a < list.size(); ++a) {
        for (std::size_t b = a + 1; b < list.size(); ++b) {
          exchange(static_cast<int>(g), list[a], list[b]);
        }
      }
      if (grains_[g].on_boundary) {
        for (int m : list) exchange(static_cast<int>(g), m, -1);
      }
    }
    return result_;
  }

 private:
  double floor_of(int m) const {
    const capillary::PairGeometry& geo = menisci_[m].geometry;
    const double r = std::min(geo.r1, geo.r2);
    return options_.volume_floor_fraction * r * r * r;
  }

  // Suction difference s_i - s_j after moving `transfer` into i from j (j < 0: the boundary);
  // fills the trial states. Returns false where a bridge has no solution.
  bool trial(int i, int j, double transfer, Solved& ti, Solved& tj, double& difference) const {
    if (!solve(menisci_[i], menisci_[i].volume + transfer, ti)) return false;
    double s_j = boundary_suction_;
    if (j >= 0) {
      if (!solve(menisci_[j], menisci_[j].volume - transfer, tj)) return false;
      s_j = tj.bridge.suction;
    }
    difference = ti.bridge.suction - s_j;
    return true;
  }

  void exchange(int g, int i, int j) {
    if (!state_[i].ok || (j >= 0 && !state_[j].ok)) return;
    const bool boundary = j < 0;
    const double s_j = boundary ? boundary_suction_ : state_[j].bridge.suction;
    const double g0 = state_[i].bridge.suction - s_j;
    ++result_.exchanges;
    if (g0 == 0.0 || dt_ == 0.0) return;

    const double K = conductance(grains_, menisci_, state_, g, i, j, boundary_suction_,
                                 parameters_, options_);
    const double c_sum = state_[i].compliance + (boundary ? 0.0 : state_[j].compliance);
    // Exact transfer of the linearised two-reservoir problem over dt (exponential formulation).
    // c_sum <= 0 (an unstable branch of s(V), not expected on the physical branch) falls back to
    // the explicit transfer, which the limits below keep bounded.
    double transfer = (c_sum > 0.0) ? g0 * K * dt_ * relaxation_factor(K * c_sum * dt_)
                                    : g0 * K * dt_;

    // Volume floor on the donor (the boundary is an infinite reservoir).
    const int donor = (transfer > 0.0) ? j : i;
    if (donor >= 0) {
      const double room = std::max(0.0, menisci_[donor].volume - floor_of(donor));
      if (std::fabs(transfer) > room) {
        transfer = std::copysign(room, transfer);
        ++result_.floor_limited;
      }
    }
    if (transfer == 0.0) return;

    Solved ti, tj;
    double g1 = 0.0;
    // A volume the bridge cannot hold (a quasi-contact's smallest one): halve the transfer.
    int halvings = 0;
    while (!trial(i, j, transfer, ti, tj, g1)) {
      if (++halvings > 60) return;
      transfer *= 0.5;
    }
    if (g1 * g0 < 0.0) {
      // The exact solution never crosses equal suction: cut back to the equalising transfer,
      // bracketed in [0, transfer] (Illinois regula falsi), keeping the uncrossed side.
      ++result_.crossing_limited;
      double lo = 0.0, glo = g0, hi = transfer, ghi = g1;
      int side = 0;
      Solved lo_i = state_[i], lo_j = boundary ? Solved{} : state_[j];
      for (int it = 0; it < 100; ++it) {
        double mid = (lo * ghi - hi * glo) / (ghi - glo);
        const double a = std::min(lo, hi), b = std::max(lo, hi);
        if (!std::isfinite(mid) || !(mid > a && mid < b)) mid = 0.5 * (lo + hi);
        if (!(mid > a && mid < b)) break;  // the bracket is down to adjacent doubles
        Solved mi, mj;
        double gm = 0.0;
        if (!trial(i, j, mid, mi, mj, gm)) break;
        if (gm * g0 > 0.0) {
          lo = mid;
          glo = gm;
          lo_i = mi;
          lo_j = mj;
          if (side == -1) ghi *= 0.5;
          side = -1;
        } else if (gm == 0.0) {
          lo = mid;
          glo = gm;
          lo_i = mi;
          lo_j = mj;
          break;
        } else {
          hi = mid;
          ghi = gm;
          if (side == 1) glo *= 0.5;
          side = 1;
        }
        if (std::fabs(glo) <= 1e-12 * std::fabs(g0)) break;
      }
      transfer = lo;
      ti = lo_i;
      tj = lo_j;
      if (transfer == 0.0) return;
    }

    // Immediate water mass updating: the same double leaves one side and enters the other.
    if (options_.record) options_.record->push_back({i, j, transfer});
    menisci_[i].volume += transfer;
    state_[i] = ti;
    menisci_[i].psi_hint = ti.bridge.psi1;
    if (boundary) {
      result_.boundary_inflow += transfer;
    } else {
      menisci_[j].volume -= transfer;
      state_[j] = tj;
      menisci_[j].psi_hint = tj.bridge.psi1;
    }
  }

  const std::vector<FilmGrain>& grains_;
  std::vector<FilmMeniscus>& menisci_;
  double boundary_suction_;
  double dt_;
  const capillary::WaterTransferParameters& parameters_;
  const FilmStepOptions& options_;
  std::vector<Solved> state_;
  FilmStepResult result_;
};

}  // namespace

FilmStepResult film_relaxation_step(const std::vector<FilmGrain>& grains,
                                    std::vector<FilmMeniscus>& menisci, double boundary_suction,
                                    double dt, const capillary::WaterTransferParameters& parameters,
                                    const FilmStepOptions& options) {
  if (!(dt >= 0.0) || !std::isfinite(dt)) {
    std::ostringstream m;
    m << "dt = " << dt << " must be finite and >= 0";
    fail(m.str());
  }
  if (!std::isfinite(boundary_suction)) fail("boundary_suction must be finite");
  validate(grains, menisci);
  return Stepper(grains, menisci, boundary_suction, dt, parameters, options).run();
}

capillary::FilmWaterFlow film_exchange_flow(double radius, double angle, double psi_i, double psi_j,
                                            double suction_i, double suction_j, bool boundary_film,
                                            const capillary::WaterTransferParameters& parameters,
                                            const FilmStepOptions& options) {
  const double min_length = options.minimum_free_length_fraction * radius;
  if (!boundary_film) {
    return capillary::film_water_flow(capillary::film_geometry(radius, angle, psi_i, psi_j, min_length), suction_i,
                                      suction_j, parameters);
  }
  // DECISION (boundary film): the exposed surface of a boundary grain is a virtual meniscus at
  // the imposed suction, sitting at the outward direction with zero filling angle. l_C is the
  // free length from the real meniscus's contact line to that point, R (angle - psi_i). The band
  // width l_T = 2 R min(sin psi_i, sin 0) would vanish, so the real meniscus's own contact
  // circle, l_T = 2 R sin(psi_i), is used instead.
  capillary::FilmGeometry geo = capillary::film_geometry(radius, angle, psi_i, 0.0, min_length);
  geo.width = 2.0 * radius * std::sin(psi_i);
  geo.dwidth_dfilling_angle_i = 2.0 * radius * std::cos(psi_i);
  geo.dwidth_dfilling_angle_j = 0.0;
  return capillary::film_water_flow(geo, suction_i, suction_j, parameters);
}

std::vector<double> meniscus_suctions(const std::vector<FilmMeniscus>& menisci) {
  std::vector<double> out(menisci.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t m = 0; m < menisci.size(); ++m) {
    Solved s;
    if (solve(menisci[m], menisci[m].volume, s)) out[m] = s.bridge.suction;
  }
  return out;
}

double film_pair_conductance(const std::vector<FilmGrain>& grains,
                             const std::vector<FilmMeniscus>& menisci, int grain, int i, int j,
                             double boundary_suction,
                             const capillary::WaterTransferParameters& parameters,
                             const FilmStepOptions& options) {
  validate(grains, menisci);
  const int n = static_cast<int>(menisci.size());
  if (grain < 0 || grain >= static_cast<int>(grains.size()) || i < 0 || i >= n || j >= n) {
    fail("film_pair_conductance: index out of range");
  }
  std::vector<Solved> state(menisci.size());
  if (!solve(menisci[i], menisci[i].volume, state[i]) ||
      (j >= 0 && !solve(menisci[j], menisci[j].volume, state[j]))) {
    throw NoBridge("film_pair_conductance: a meniscus has no bridge at its volume");
  }
  return conductance(grains, menisci, state, grain, i, j, boundary_suction, parameters, options);
}

double total_water(const std::vector<FilmMeniscus>& menisci) {
  double sum = 0.0;
  for (const FilmMeniscus& m : menisci) sum += m.volume;
  return sum;
}

}  // namespace wetgrain::water
