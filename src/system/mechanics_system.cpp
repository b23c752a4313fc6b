#include "wetgrain/system/mechanics_system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "wetgrain/capillary/psychrometry.hpp"
#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/math/dual.hpp"
#include "wetgrain/model/contact_law.hpp"

namespace wetgrain {

namespace {

constexpr int kGrainEntries = 6;  // x, y, theta, vx, vy, omega
constexpr int kPairVariables = 13;  // the 12 mechanical variables and the meniscus volume
constexpr int kPairRoots = 4;     // contact onset/loss, normal branch, stick/slip, meniscus rupture
using D12 = math::Dual<kPairVariables>;  // (13 directions; the name is historical)

double value_of(double x) { return x; }
double value_of(const D12& x) { return x.value; }

// A function value f(x) and its derivative df/dx lifted onto x's type (chain rule).
D12 lift(double f, double df, const D12& x) {
  D12 r(f);
  for (int k = 0; k < kPairVariables; ++k) r.grad[k] = df * x.grad[k];
  return r;
}

template <typename T>
struct PairOutput {
  T fx_i, fy_i;         // force on grain i (grain j gets the opposite)
  T torque_i, torque_j;
  T xi_rate, max_overlap_rate;
};

// The contact law of docs/theory/mechanics.md in its mode form (its parts: model/contact_law.hpp). Variables v (13): x_i, y_i, x_j, y_j,
// vx_i, vy_i, vx_j, vy_j, omega_i, omega_j, xi, delta_max, V (the meniscus volume in liquid
// mode, else unused). Templated on double (right-hand side) and on a 13-direction dual number
// (the pair's Jacobian block, exact to rounding). capillary(gap, V) is the meniscus force.
template <typename T, typename Capillary>
PairOutput<T> pair_dynamics(const Contact& mode, double ri, double rj, const ContactParameters& law,
                            double friction, double friction_relaxation, double plastic_relaxation, const T* v,
                            Capillary&& capillary) {
  const contact_law::PairMotion<T> k =
      contact_law::pair_motion(v[2] - v[0], v[3] - v[1], v[6] - v[4], v[7] - v[5], v[8], v[9], ri, rj);
  const T nx = k.nx, ny = k.ny;
  const T overlap = -k.gap;
  const T vn = k.normal_velocity;   // > 0: separating
  const T vt = k.sliding_velocity;  // sliding velocity of j on i
  PairOutput<T> out{T(0.0), T(0.0), T(0.0), T(0.0), T(0.0), T(0.0)};
  T normal(0.0), tangential(0.0);
  if (mode.contact_mode) {
    T spring(0.0), spring_rate(0.0);
    // The normal law's branch: a mode switched by events (plastic_relaxation = 0), or (option)
    // read from the state, unloading where delta < delta_max: the force is continuous where the
    // branches meet (K_N delta_max either way) and its kink is left to error control. Virgin
    // loading then lies on the switching surface delta = delta_max itself. If delta_max followed
    // delta with delta's own rate, that rate would jump to 0 across the surface, and Newton
    // iterates on either side flip the branch until the corrector fails (measured on the
    // undamped two-grain impact). Instead delta_max is pulled up to delta,
    // d(delta_max)/dt = (delta - delta_max) / tau_p: continuous across the surface, which then
    // attracts from both sides; delta_max lags delta by tau_p d(delta)/dt.
    const bool branch_by_state = plastic_relaxation > 0.0;
    const bool unloading = branch_by_state ? value_of(overlap) < value_of(v[11]) : mode.unloading;
    if (!unloading) {
      spring = contact_law::virgin_spring(law, overlap);
      spring_rate = -law.normal_stiffness * vn;
      out.max_overlap_rate = branch_by_state ? (overlap - v[11]) / plastic_relaxation
                                             : -vn;  // virgin loading: delta_max follows delta
    } else {
      spring = contact_law::unloading_spring(law, overlap, v[11]);
      spring_rate = -law.unloading_stiffness * vn;
      // Slack below the plastic overlap: a kink, left to error control (measured choice,
      // docs/theory/integration.md).
      if (value_of(spring) < 0.0) spring = spring_rate = T(0.0);
    }
    normal = spring + contact_law::normal_dashpot(law, vn);
    if (friction_relaxation > 0.0) {
      // Regularised Coulomb friction (an option, no stick/slip events): the excess of the
      // tangential force (spring and dashpot) over mu N_delta relaxes back to the limit in
      // friction_relaxation seconds (a viscoplastic return), so that while sliding
      // |T| = mu N_delta + K_S friction_relaxation |v_t| (+ the return's lag), as the event
      // mode's |T| = mu N_delta. Continuous, with a kink at the limit left to error control.
      tangential = contact_law::sticking_tangential(law, v[10], vt);
      const double sign = value_of(tangential) >= 0.0 ? 1.0 : -1.0;
      const T excess = sign * tangential - contact_law::coulomb_limit(friction, spring);
      out.xi_rate = vt;
      if (value_of(excess) > 0.0) out.xi_rate = vt - (sign / (law.tangential_stiffness * friction_relaxation)) * excess;
    } else if (mode.slip_sign == 0) {
      tangential = contact_law::sticking_tangential(law, v[10], vt);
      out.xi_rate = vt;
    } else {
      // Sliding: T = +-mu N_delta, carried by the Kelvin element (contact_law::sliding_elongation_rate).
      tangential = contact_law::sliding_tangential(mode.slip_sign, friction, spring);
      out.xi_rate = contact_law::sliding_elongation_rate(law, mode.slip_sign, friction, spring, spring_rate, v[10]);
    }
  }
  const T capillary_force = mode.has_meniscus ? capillary(-overlap, v[12]) : T(0.0);
  const contact_law::PairForce<T> f = contact_law::pair_force(nx, ny, normal, capillary_force, tangential, ri, rj);
  out.fx_i = f.fx_i;
  out.fy_i = f.fy_i;
  out.torque_i = f.torque_i;
  out.torque_j = f.torque_j;
  return out;
}

// A pair's sliding velocity from the grains' synced positions and velocities.
double sliding_velocity(const Particles& p, const Contact& k) {
  return contact_law::pair_kinematics(p.position[k.j] - p.position[k.i], p.velocity[k.j] - p.velocity[k.i], p.spin[k.i],
                                      p.spin[k.j], p.radius[k.i], p.radius[k.j])
      .sliding_velocity;
}

}  // namespace

MechanicsSystem::MechanicsSystem(GranularModel& model, std::function<Controls(double)> controls,
                                 double position_tolerance, bool grains_frozen)
    : model_(model), controls_(std::move(controls)), position_tolerance_(position_tolerance), frozen_(grains_frozen) {
  full_ = model_.settings.water_mode == WaterMode::full;
  liquid_ = model_.settings.water_mode == WaterMode::liquid || full_;  // full mode: liquid water and gas
  pair_entries_ = full_ ? 4 : liquid_ ? 3 : 2;
  if (full_ && !model_.pore_field.built()) {
    throw std::invalid_argument("MechanicsSystem: water.mode = full needs the pore field (GranularModel::initialise_pores)");
  }
  model_.update_neighbours(true);
  reference_ = model_.particles.position;
  initialise_modes();
  model_.update_boundary();
  if (liquid_) {
    // A meniscus volume's tolerance: the position tolerance relative to the mean radius, times
    // the water of a contact meniscus between mean grains at the initial suction (or 5e-3 R^3).
    const double r = 0.5 * model_.particles.mean_diameter();
    double scale = 5e-3 * r * r * r;
    try {
      capillary::PairGeometry g{r, r, 0.0, model_.settings.contact_angle, model_.settings.surface_tension};
      scale = capillary::toroidal_from_suction(g, std::max(controls_(0.0).suction, 1e3)).volume;
    } catch (const capillary::NoBridge&) {
    }
    water_tolerance_ = position_tolerance_ / r * scale;
    flooding_ = model_.pore_field.built();
    model_.settle_water(boundary_suction(0.0));
    refresh_water_topology();
  }
  if (full_) {
    // Gas tolerances on the water's footing: the same relative size (position tolerance over the
    // mean radius) of a mean closed pore's exterior vapour and dry air, and of a meniscus's
    // dissolved air at Henry's equilibrium at 1 atm.
    const double r = 0.5 * model_.particles.mean_diameter();
    const double thickness = model_.thickness > 0.0 ? model_.thickness : 2.0 * r;
    double pore_volume = 0.0;
    int closed = 0;
    for (const Pore& pore : model_.pore_field.network.pores) {
      if (pore.open) continue;
      pore_volume += model_.pore_field.gas_volume[pore.id];
      ++closed;
    }
    pore_volume = closed > 0 ? pore_volume / closed : r * r * thickness;
    const capillary::WaterTransferParameters& par = model_.settings.water_transfer;
    const double relative = position_tolerance_ / r;
    vapour_tolerance_ = relative * capillary::vapour_concentration(par.saturated_vapour_pressure, par) * pore_volume;
    air_tolerance_ = relative * capillary::dry_air_density(par.atmospheric_pressure, par) * pore_volume;
    dissolved_tolerance_ = water_tolerance_ * water::boundary_dissolved_air_concentration(par);
    pore_refresh_distance_ = 0.01 * r;
    refresh_gas_topology();
  }
  build_layout();
}

double MechanicsSystem::boundary_suction(double t) const { return controls_(t).suction; }

void MechanicsSystem::initialise_modes() {
  const Particles& p = model_.particles;
  const Controls c = controls_(0.0);
  // Liquid mode: menisci carry their own water; the path's suction is only the boundary's.
  const bool capillarity = model_.settings.water_mode != WaterMode::dry &&
                           (liquid_ || c.suction > model_.settings.saturation_suction);
  for (Contact& k : model_.contacts) {
    const double gap = norm(p.position[k.j] - p.position[k.i]) - p.radius[k.i] - p.radius[k.j];
    k.gap = gap;
    k.contact_mode = gap < 0.0;
    if (!k.contact_mode) {
      k.tangential_displacement = 0.0;
      k.max_overlap = 0.0;
    }
    k.unloading = k.contact_mode && -gap < k.max_overlap;
    if (k.contact_mode && !k.unloading) k.max_overlap = -gap;
    k.slip_sign = 0;
    if (k.contact_mode && friction_relaxation_ == 0.0) {
      decide_friction_mode(k, c.friction, mode_spring(k, -gap, k.max_overlap), sliding_velocity(p, k),
                           k.tangential_displacement);
    }
    if (!capillarity) k.has_meniscus = false;
    if (capillarity && k.contact_mode && !k.submerged) k.has_meniscus = true;
  }
}

void MechanicsSystem::build_layout() {
  const Particles& p = model_.particles;
  layout_ = StateLayout();
  const double vel_tol = position_tolerance_ * 1e6;  // m/s: positions over a ~1 us mechanical time
  // Each component lays out its blocks, one per member, and gets its slices back.
  int first = layout_.size();
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double r = p.radius[k];
    layout_.add("grain " + std::to_string(k), {"x", "y", "theta", "vx", "vy", "omega"},
                {"m", "m", "rad", "m/s", "m/s", "rad/s"},
                {position_tolerance_, position_tolerance_, position_tolerance_ / r, vel_tol, vel_tol, vel_tol / r});
  }
  grains_ = layout_.slices_since(first, kGrainEntries);
  first = layout_.size();
  for (const Contact& c : model_.contacts) {
    const std::string owner = "pair " + std::to_string(c.i) + "-" + std::to_string(c.j);
    if (full_) {
      layout_.add(owner, {"xi", "delta_max", "V", "dissolved_air"}, {"m", "m", "m^3", "kg"},
                  {position_tolerance_, position_tolerance_, water_tolerance_, dissolved_tolerance_});
    } else if (liquid_) {
      layout_.add(owner, {"xi", "delta_max", "V"}, {"m", "m", "m^3"},
                  {position_tolerance_, position_tolerance_, water_tolerance_});
    } else {
      layout_.add(owner, {"xi", "delta_max"}, {"m", "m"}, {position_tolerance_, position_tolerance_});
    }
  }
  pairs_ = layout_.slices_since(first, pair_entries_);
  first = layout_.size();
  for (int pore : gas_pore_of_slot_) {
    layout_.add("pore " + std::to_string(pore), {"vapour", "dry_air"}, {"kg", "kg"}, {vapour_tolerance_, air_tolerance_});
  }
  pores_ = layout_.slices_since(first, 2);
  inflow_index_ = -1;
  air_inflow_index_ = -1;
  if (liquid_) {
    inflow_index_ = layout_.add("water", {"boundary_inflow"}, {"m^3"},
                                {water_tolerance_ * std::sqrt(static_cast<double>(model_.contacts.size()) + 1.0)});
  }
  if (full_) {
    air_inflow_index_ = layout_.add(
        "air", {"boundary_inflow"}, {"kg"},
        {air_tolerance_ * std::sqrt(static_cast<double>(gas_pore_of_slot_.size()) + 1.0)});
  }
  const int n = layout_.size();
  saved_state_.assign(n, 0.0);
  for (std::size_t g = 0; g < p.size(); ++g) {
    double* s = &saved_state_[grains_.index(g)];
    // Positions are states as displacements from the neighbour list's reference positions, so
    // that CVODE's error weights rtol |y| + atol see the displacement (~ overlaps), not the
    // distance from an arbitrary origin (which would make rtol |x| larger than the overlaps).
    s[0] = p.position[g].x - reference_[g].x;
    s[1] = p.position[g].y - reference_[g].y;
    s[2] = p.angle[g];
    s[3] = p.velocity[g].x;
    s[4] = p.velocity[g].y;
    s[5] = p.spin[g];
  }
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    const Contact& c = model_.contacts[q];
    saved_state_[pairs_.index(q)] = c.tangential_displacement;
    saved_state_[pairs_.index(q, 1)] = c.max_overlap;
    if (liquid_) saved_state_[volume_index(q)] = c.has_meniscus ? c.meniscus_volume : 0.0;
  }
  if (liquid_) saved_state_[inflow_index_] = model_.boundary_inflow;
  if (full_) write_gas_state(saved_state_.data());
  build_pattern();  // after the state: the full mode's gas pattern is recorded at it
}

void MechanicsSystem::build_pattern() {
  const Particles& p = model_.particles;
  // Pattern: every grain's own 6x6 block (kinematics, damping; diagonal always stored), and for
  // each pair the rows of both grains' velocities and spins and of the pair's two states against
  // the pair's 12 variables. Boundary tractions couple walk neighbours, which are bonded pairs.
  const int n = layout_.size();
  std::vector<std::vector<std::int64_t>> rows(n);
  if (frozen_) {  // the water alone: the diagonal, then the water's and the gases' entries
    for (int r = 0; r < n; ++r) rows[r].push_back(r);
  }
  auto grain_column = [this](int g, int e) { return static_cast<std::int64_t>(grains_.index(g, e)); };
  for (std::size_t g = 0; g < p.size() && !frozen_; ++g) {
    for (int e = 0; e < grains_.entries(); ++e) {
      for (int f = 0; f < grains_.entries(); ++f) rows[grains_.index(g, e)].push_back(grain_column(static_cast<int>(g), f));
    }
  }
  for (std::size_t q = 0; q < model_.contacts.size() && !frozen_; ++q) {
    const Contact& c = model_.contacts[q];
    std::vector<std::int64_t> cols;
    for (int g : {c.i, c.j}) {
      for (int e = 0; e < grains_.entries(); ++e) cols.push_back(grain_column(g, e));
    }
    for (int e = 0; e < pairs_.entries(); ++e) cols.push_back(pairs_.index(q, e));
    std::vector<std::int64_t> pair_rows(cols);  // the same entries' rows
    for (std::int64_t r : pair_rows) rows[r].insert(rows[r].end(), cols.begin(), cols.end());
  }
  if (liquid_) {
    rows[inflow_index_].push_back(inflow_index_);  // stored diagonal
    water_pattern(rows);
  }
  if (full_ && static_cast<int>(saved_state_.size()) == n) {
    // The gas terms emit every entry their topology allows (gas_jacobian): record where.
    solve_menisci(saved_state_.data(), true);
    gas_jacobian(0.0, saved_state_.data(), [&rows](int row, int column, double) { rows[row].push_back(column); });
  }
  pattern_.row_start.assign(1, 0);
  pattern_.columns.clear();
  for (auto& r : rows) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    pattern_.columns.insert(pattern_.columns.end(), r.begin(), r.end());
    pattern_.row_start.push_back(static_cast<std::int64_t>(pattern_.columns.size()));
  }
}

void MechanicsSystem::state(double* y) const { std::copy(saved_state_.begin(), saved_state_.end(), y); }

void MechanicsSystem::absolute_tolerances(double* atol) const {
  for (int i = 0; i < layout_.size(); ++i) atol[i] = layout_.tolerance(i);
}

double MechanicsSystem::max_suction(double r1, double r2, double gap) {
  if (gap <= 0.0) return std::numeric_limits<double>::infinity();
  if (r1 > r2) std::swap(r1, r2);
  const auto key = std::make_tuple(r1, r2, model_.settings.contact_angle);
  auto it = max_suction_tables_.find(key);
  if (it == max_suction_tables_.end()) {
    std::vector<std::pair<double, double>> table;
    capillary::PairGeometry g;
    g.r1 = r1;
    g.r2 = r2;
    g.contact_angle = model_.settings.contact_angle;
    g.surface_tension = model_.settings.surface_tension;
    const double lo = 1e-6 * r1, hi = r1;
    for (int k = 0; k < 400; ++k) {
      g.gap = lo * std::pow(hi / lo, k / 399.0);
      const double s = capillary::toroidal_max_suction(g);
      if (s > 0.0) table.emplace_back(std::log(g.gap), std::log(s));
    }
    it = max_suction_tables_.emplace(key, std::move(table)).first;
  }
  const auto& t = it->second;
  const double x = std::log(gap);
  if (t.empty() || x >= t.back().first) return 0.0;
  if (x <= t.front().first) return std::numeric_limits<double>::infinity();
  const auto upper = std::lower_bound(t.begin(), t.end(), std::make_pair(x, -1e300));
  const auto lower = upper - 1;
  const double w = (x - lower->first) / (upper->first - lower->first);
  return std::exp(lower->second + w * (upper->second - lower->second));
}

// The pairs' part of the right-hand side: each pair's contact and capillary forces on its grains
// and its history rates. False where a trial state has no bridge (past rupture).
bool MechanicsSystem::pair_rhs(const Controls& c, const double* y, double* ydot, std::vector<Vec2>& force,
                               std::vector<double>& torque) const {
  const Particles& p = model_.particles;
  const ContactParameters& law = model_.settings.law;
  capillary::PairGeometry geometry;
  geometry.contact_angle = model_.settings.contact_angle;
  geometry.surface_tension = model_.settings.surface_tension;
  bool no_bridge = false;
  for (std::size_t q = 0; q < model_.contacts.size() && !no_bridge; ++q) {
    const Contact& k = model_.contacts[q];
    const double* gi = grains_.of(y, k.i);
    const double* gj = grains_.of(y, k.j);
    const double* s = pairs_.of(y, q);
    const Vec2 ri = reference_[k.i], rj = reference_[k.j];
    const double v[kPairVariables] = {gi[0] + ri.x, gi[1] + ri.y, gj[0] + rj.x, gj[1] + rj.y, gi[3], gi[4], gj[3], gj[4], gi[5], gj[5], s[0], s[1], liquid_ ? s[2] : 0.0};
    geometry.r1 = p.radius[k.i];
    geometry.r2 = p.radius[k.j];
    auto capillary_force = [&](double gap, double /*volume*/) {
      if (liquid_) return wet_[q] ? bridge_[q].force : 0.0;  // solved from V by solve_menisci
      geometry.gap = gap;
      try {
        return capillary::toroidal_from_suction(geometry, c.suction, nullptr, k.psi_hint).force;
      } catch (const capillary::NoBridge&) {
        no_bridge = true;  // a trial state past rupture: ask CVODE for a smaller step
        return 0.0;
      }
    };
    const PairOutput<double> out = pair_dynamics(k, geometry.r1, geometry.r2, law, c.friction, friction_relaxation_, plastic_relaxation_, v, capillary_force);
    force[k.i] += Vec2{out.fx_i, out.fy_i};
    force[k.j] -= Vec2{out.fx_i, out.fy_i};
    torque[k.i] += out.torque_i;
    torque[k.j] += out.torque_j;
    ydot[pairs_.index(q)] = out.xi_rate;
    ydot[pairs_.index(q, 1)] = out.max_overlap_rate;
  }
  return !no_bridge;
}

// The external forces and the boundary's tractions on the grains.
void MechanicsSystem::boundary_forces(const Controls& c, const double* y, std::vector<Vec2>& force) const {
  const int n = model_.particles.count();
  for (std::size_t g = 0; g < model_.external_force.size() && g < force.size(); ++g) force[g] += model_.external_force[g];
  if (model_.apply_boundary_stress && c.p != 0.0) {
    std::vector<Vec2> position(n);
    for (int g = 0; g < n; ++g) position[g] = {y[grains_.index(g)] + reference_[g].x, y[grains_.index(g, 1)] + reference_[g].y};
    StressControl stress{c.p, c.phi_mob};
    add_boundary_tractions(model_.boundary, position, stress.sigma_horizontal(), stress.sigma_vertical(),
                           model_.thickness, force);
  }
}

// The grains' part: kinematics, and Newton's law with global damping under the summed forces.
void MechanicsSystem::grain_rhs(const double* y, const std::vector<Vec2>& force, const std::vector<double>& torque,
                                double* ydot) const {
  const Particles& p = model_.particles;
  const contact_law::GlobalDamping damping = contact_law::GlobalDamping::of(model_.settings.law);
  for (int g = 0; g < p.count(); ++g) {
    const double* s = grains_.of(y, g);
    double* d = grains_.of(ydot, g);
    d[0] = s[3];
    d[1] = s[4];
    d[2] = s[5];
    d[3] = (force[g].x + damping.force(s[3])) / p.mass[g];
    d[4] = (force[g].y + damping.force(s[4])) / p.mass[g];
    d[5] = (torque[g] + damping.torque(s[5])) / p.inertia[g];
  }
}

// The assembler: the components' right-hand sides, summed.
int MechanicsSystem::rhs(double t, const double* y, double* ydot) {
  const Controls c = controls_(t);
  const int n = model_.particles.count();
  std::fill(ydot, ydot + layout_.size(), 0.0);
  if (liquid_ && !solve_menisci(y, false)) return 1;
  // The water's and the gases' rows (the pairs' rows below are only xi and delta_max).
  if (liquid_) water_rhs(y, c.suction, ydot);
  if (full_) gas_rhs(t, y, ydot);
  if (frozen_) return 0;  // the water alone: the grains and histories stay where they are
  std::vector<Vec2> force(n);
  std::vector<double> torque(n, 0.0);
  if (!pair_rhs(c, y, ydot, force, torque)) return 1;
  boundary_forces(c, y, force);
  grain_rhs(y, force, torque, ydot);
  return 0;
}

// The grains' Jacobian entries: kinematics and global damping (diagonal always stored).
void MechanicsSystem::grain_jacobian(const EntryAdder& add) const {
  const Particles& p = model_.particles;
  const ContactParameters& law = model_.settings.law;
  const int n = p.count();
  const contact_law::GlobalDamping damping = contact_law::GlobalDamping::of(law);
  for (int g = 0; g < n; ++g) {
    add(grains_.index(g, 0), grains_.index(g, 3), 1.0);
    add(grains_.index(g, 1), grains_.index(g, 4), 1.0);
    add(grains_.index(g, 2), grains_.index(g, 5), 1.0);
    add(grains_.index(g, 3), grains_.index(g, 3), damping.dforce_dvelocity() / p.mass[g]);
    add(grains_.index(g, 4), grains_.index(g, 4), damping.dforce_dvelocity() / p.mass[g]);
    add(grains_.index(g, 5), grains_.index(g, 5), damping.dtorque_dspin() / p.inertia[g]);
    for (int e = 0; e < 3; ++e) add(grains_.index(g, e), grains_.index(g, e), 0.0);  // stored diagonal
  }
}

// The pairs' entries: each pair's block of the contact law in its 13 variables (exact, by duals).
void MechanicsSystem::pair_jacobian(const Controls& c, const double* y, const EntryAdder& add) const {
  const Particles& p = model_.particles;
  const ContactParameters& law = model_.settings.law;
  capillary::PairGeometry geometry;
  geometry.contact_angle = model_.settings.contact_angle;
  geometry.surface_tension = model_.settings.surface_tension;
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    const Contact& k = model_.contacts[q];
    const double* gi = grains_.of(y, k.i);
    const double* gj = grains_.of(y, k.j);
    const int xi_entry = pairs_.index(q, 0), dmax_entry = pairs_.index(q, 1), volume_entry = pairs_.index(q, 2);
    const Vec2 ri = reference_[k.i], rj = reference_[k.j];
    const double raw[kPairVariables] = {gi[0] + ri.x, gi[1] + ri.y, gj[0] + rj.x, gj[1] + rj.y, gi[3], gi[4], gj[3], gj[4], gi[5], gj[5], y[xi_entry], y[dmax_entry], liquid_ ? y[volume_entry] : 0.0};
    D12 v[kPairVariables];
    for (int a = 0; a < kPairVariables; ++a) v[a] = D12::variable(raw[a], a);
    geometry.r1 = p.radius[k.i];
    geometry.r2 = p.radius[k.j];
    auto capillary_force = [&](const D12& gap, const D12& volume) {
      if (liquid_) {
        if (!wet_[q]) return D12(0.0);
        D12 r = lift(bridge_[q].force, bridge_d_[q].dforce_dgap_at_volume, gap);
        for (int a = 0; a < kPairVariables; ++a) r.grad[a] += bridge_d_[q].dforce_dvolume * volume.grad[a];
        return r;
      }
      geometry.gap = gap.value;
      capillary::BridgeDerivatives d;
      try {
        const capillary::BridgeState b = capillary::toroidal_from_suction(geometry, c.suction, &d, k.psi_hint);
        return lift(b.force, d.dforce_dgap_at_suction, gap);
      } catch (const capillary::NoBridge&) {
        return D12(0.0);
      }
    };
    const PairOutput<D12> out = pair_dynamics(k, geometry.r1, geometry.r2, law, c.friction, friction_relaxation_, plastic_relaxation_, v, capillary_force);
    // Columns of the 12 variables in the state.
    const int column[kPairVariables] = {grains_.index(k.i), grains_.index(k.i, 1), grains_.index(k.j),
                                        grains_.index(k.j, 1), grains_.index(k.i, 3), grains_.index(k.i, 4),
                                        grains_.index(k.j, 3), grains_.index(k.j, 4), grains_.index(k.i, 5),
                                        grains_.index(k.j, 5), xi_entry, dmax_entry, volume_entry};
    const double mi = p.mass[k.i], mj = p.mass[k.j];
    for (int a = 0; a < (liquid_ ? kPairVariables : kPairVariables - 1); ++a) {
      const int col = column[a];
      add(grains_.index(k.i, 3), col, out.fx_i.d(a) / mi);
      add(grains_.index(k.i, 4), col, out.fy_i.d(a) / mi);
      add(grains_.index(k.j, 3), col, -out.fx_i.d(a) / mj);
      add(grains_.index(k.j, 4), col, -out.fy_i.d(a) / mj);
      add(grains_.index(k.i, 5), col, out.torque_i.d(a) / p.inertia[k.i]);
      add(grains_.index(k.j, 5), col, out.torque_j.d(a) / p.inertia[k.j]);
      add(xi_entry, col, out.xi_rate.d(a));
      add(dmax_entry, col, out.max_overlap_rate.d(a));
    }
  }
}

// The boundary tractions' entries: linear in the walk's positions (segment e = x_c - x_a carries
// (-sigma_h e_y t, sigma_v e_x t) / 2 to each end).
void MechanicsSystem::boundary_jacobian(const Controls& c, const EntryAdder& add) const {
  const Particles& p = model_.particles;
  if (model_.apply_boundary_stress && c.p != 0.0) {
    const StressControl stress{c.p, c.phi_mob};
    const double sh = stress.sigma_horizontal() * model_.thickness, sv = stress.sigma_vertical() * model_.thickness;
    const std::vector<int>& walk = model_.boundary.walk;
    for (std::size_t k = 0; k < walk.size(); ++k) {
      const int a = walk[k], b = walk[(k + 1) % walk.size()];
      for (int end : {a, b}) {
        const double m = p.mass[end];
        // d F_x / d e_y = -sh/2, d F_y / d e_x = +sv/2; de/dx_b = +1, de/dx_a = -1
        add(grains_.index(end, 3), grains_.index(b, 1), -0.5 * sh / m);
        add(grains_.index(end, 3), grains_.index(a, 1), 0.5 * sh / m);
        add(grains_.index(end, 4), grains_.index(b, 0), 0.5 * sv / m);
        add(grains_.index(end, 4), grains_.index(a, 0), -0.5 * sv / m);
      }
    }
  }
}

void MechanicsSystem::EntryAdder::operator()(int row, int column, double value) const {
  const std::int64_t at = pattern.find(row, column);
  if (at < 0) throw std::logic_error("MechanicsSystem: Jacobian entry outside the pattern");
  values[at] += value;
}

// The assembler: the components' Jacobian entries, summed.
int MechanicsSystem::jacobian(double t, const double* y, double* values) {
  const Controls c = controls_(t);
  std::fill(values, values + pattern_.nonzeros(), 0.0);
  const EntryAdder add{pattern_, values};
  if (liquid_ && !solve_menisci(y, true)) return 1;
  if (frozen_) {
    for (int i = 0; i < layout_.size(); ++i) add(i, i, 0.0);  // stored diagonal
  } else {
    grain_jacobian(add);
    pair_jacobian(c, y, add);
    boundary_jacobian(c, add);
  }
  if (liquid_) {
    add(inflow_index_, inflow_index_, 0.0);  // stored diagonal
    water_jacobian(y, c.suction, add);
  }
  if (full_) gas_jacobian(t, y, add);
  return 0;
}

// Per pair kPairRoots, then the neighbour-list expiry and the full mode's pore-geometry refresh.
int MechanicsSystem::root_count() const { return kPairRoots * static_cast<int>(model_.contacts.size()) + 2; }

void MechanicsSystem::root_directions(int* direction) const {
  for (int k = 0; k < root_count(); ++k) direction[k] = -1;
}

// The pairs' root functions, kPairRoots each from g.
void MechanicsSystem::pair_roots(const Controls& c, const double* y, double* g) {
  const Particles& p = model_.particles;
  const double velocity_tolerance = position_tolerance_ * 1e6;  // as in the layout
  const ContactParameters& law = model_.settings.law;
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    const Contact& k = model_.contacts[q];
    const double* s = pairs_.of(y, q);
    const contact_law::PairKinematics kin = pair_kinematics_of(k, y);
    const double gap = kin.gap, vn = kin.normal_velocity, vt = kin.sliding_velocity;
    double* r = g + kPairRoots * q;
    if (frozen_) {  // the water alone: only its own roots (rupture as a meniscus drains, flooding)
      r[0] = r[1] = r[2] = r[3] = 1.0;
      if (liquid_ && wet_[q]) liquid_roots(c, k, gap, s[2], saturated_[q] != 0, r[3]);
      continue;
    }
    // Every root function falls through zero at its event and, after the mode switch, the next
    // mode's function starts at zero rising (or positive): so the same root cannot fire again.
    r[0] = k.contact_mode ? -gap : gap;  // loss / onset
    r[1] = 1.0;
    r[2] = 1.0;
    r[3] = 1.0;
    if (!k.contact_mode) {
      // Closest approach of a near pair (within two skins): falls through zero when the pair
      // turns from approaching to receding faster than the velocity tolerance. CVODE then looks
      // for every root inside [t_n, t_closest], so a contact that begins and ends inside one step
      // is found by its gap root instead of being stepped over. The event changes nothing.
      const double skin = model_.neighbours.skin();
      const double weight = std::min(1.0, std::max(0.0, (2.0 * skin - gap) / skin));
      r[1] = velocity_tolerance - weight * vn;
    }
    if (k.contact_mode) {
      // Loading ends when the overlap stops growing; reloading starts past delta_max.
      // (Carrying on after switches, the next mode's root starts at exactly zero where the
      // state is consistent with the switch, delta_max = delta or |K_S xi + eta_S v_t| = mu N; CVODE, not
      // re-initialised, cannot start from a zero: a thousandth of the position tolerance
      // keeps it off zero. The restarts' own probe handles the zero otherwise.)
      const double hysteresis = continue_after_switches_ ? 1e-3 * position_tolerance_ : 0.0;
      r[1] = plastic_relaxation_ > 0.0 ? 1.0 : (k.unloading ? s[1] - (-gap) + hysteresis : -vn);
      if (friction_relaxation_ > 0.0) {
        r[2] = 1.0;  // regularised friction: no stick/slip events
      } else if (k.slip_sign == 0) {
        const double spring = mode_spring(k, -gap, s[1]);
        r[2] = contact_law::coulomb_limit(c.friction, spring) - std::fabs(contact_law::sticking_tangential(law, s[0], vt)) +
               contact_law::tangential_spring(law, hysteresis);
      } else {
        // Sliding ends when the plastic slip rate lambda = slip_sign (v_t - xi') falls through
        // zero: v_t less the rate at which the Kelvin element carrying T = slip_sign mu N_delta
        // elongates (contact_law::sliding_elongation_rate; without a dashpot, the rate at which
        // xi = slip_sign mu N / K_S follows N). Where N falls the limit recedes and the contact
        // keeps slipping although v_t may already unload the spring; where lambda < 0 the sliding
        // force would do positive work (measured as spins that never decayed after a flooding,
        // with v_t alone as the root). Force and xi' are continuous at lambda = 0 (the stick
        // force there is mu N_delta), so the switch has no Filippov sliding mode. A thousandth of
        // the velocity tolerance keeps a contact that has just slipped at lambda = 0 from sticking
        // again at once; never at zero friction (T = 0 either way).
        const bool unloading = plastic_relaxation_ > 0.0 ? -gap < s[1] : k.unloading;
        const double stiffness = unloading ? law.unloading_stiffness : law.normal_stiffness;
        const double spring = contact_law::branch_spring(law, -gap, s[1], unloading);
        const double spring_rate = spring > 0.0 ? -stiffness * vn : 0.0;
        const double lambda =
            k.slip_sign * (vt - contact_law::sliding_elongation_rate(law, k.slip_sign, c.friction, spring, spring_rate, s[0]));
        // A slack contact (N_delta = 0) slides with T = 0 whichever way: its lambda's sign means
        // nothing until N_delta returns, so its root does not fire (|lambda|); when N_delta
        // returns with lambda < 0 the root jumps below zero and the slider's direction is decided
        // there (friction_event). Without this every sign change of a slack contact's lambda was
        // an event (ACDG: 4 780 of 6 250 slips, measured).
        const double rate = spring > 0.0 ? lambda : std::fabs(lambda);
        r[2] = c.friction != 0.0 ? rate + 1e-3 * velocity_tolerance : 1.0;
      }
    }
    if (liquid_ && wet_[q]) {
      liquid_roots(c, k, gap, s[2], saturated_[q] != 0, r[3]);
    } else if (!liquid_ && k.has_meniscus && gap > 0.0) {
      // Rupture where the gap can no longer hold a bridge at this suction (0.1 % early, so that
      // the root comes before the bridge ceases), or beyond Lian's distance.
      const double smax = max_suction(p.radius[k.i], p.radius[k.j], gap);
      double margin = smax > 0.0 ? std::log(smax) - std::log(c.suction) - 1e-3 : -1.0;
      if (margin > 0.0) {
        capillary::PairGeometry geometry{p.radius[k.i], p.radius[k.j], gap, model_.settings.contact_angle,
                                         model_.settings.surface_tension};
        try {
          const double v = capillary::toroidal_from_suction(geometry, c.suction, nullptr, k.psi_hint).volume;
          margin = std::min(margin, capillary::lian_rupture_distance(v, model_.settings.contact_angle) / gap - 1.0);
        } catch (const capillary::NoBridge&) {
          margin = -1.0;
        }
      }
      r[3] = margin;
    }
  }
}

// Liquid mode: rupture 0.1 % before the rupture distance of the meniscus's own water (Lian's, or
// where the neck closes first); and, where flooding can happen (the boundary suction within ten
// times s_sat), the meniscus's suction reaching s_sat.
void MechanicsSystem::liquid_roots(const Controls& c, const Contact& k, double gap, double volume, bool saturated,
                                   double& root) const {
  if (gap > 0.0) root = liquid_rupture_margin(k, gap, volume);
  const double s_sat = model_.settings.saturation_suction;
  // Only for a meniscus above s_sat at the last event: one already at or below it has crossed
  // (its pore floods, or cannot yet), and a component negative from the start would hide the
  // rupture root's own crossing inside the min.
  if (flooding_ && c.suction <= 10.0 * s_sat && volume > 0.0 && !saturated) {
    const Particles& p = model_.particles;
    capillary::PairGeometry geometry{p.radius[k.i], p.radius[k.j], gap, model_.settings.contact_angle,
                                     model_.settings.surface_tension};
    try {
      const double suction = capillary::toroidal_from_volume(geometry, volume, nullptr, k.psi_hint).suction;
      root = std::min(root, suction / s_sat - 1.0);
    } catch (const capillary::NoBridge&) {
    }
  }
}

contact_law::PairKinematics MechanicsSystem::pair_kinematics_of(const Contact& k, const double* y) const {
  const Particles& p = model_.particles;
  const double* gi = grains_.of(y, k.i);
  const double* gj = grains_.of(y, k.j);
  const Vec2 l{gj[0] + reference_[k.j].x - gi[0] - reference_[k.i].x, gj[1] + reference_[k.j].y - gi[1] - reference_[k.i].y};
  return contact_law::pair_kinematics(l, {gj[3] - gi[3], gj[4] - gi[4]}, gi[5], gj[5], p.radius[k.i], p.radius[k.j]);
}

double MechanicsSystem::mode_spring(const Contact& k, double overlap, double max_overlap) const {
  const bool unloading = plastic_relaxation_ > 0.0 ? overlap < max_overlap : k.unloading;
  return contact_law::branch_spring(model_.settings.law, overlap, max_overlap, unloading);
}

void MechanicsSystem::decide_friction_mode(Contact& k, double friction, double spring, double sliding_velocity,
                                           double& xi) const {
  const ContactParameters& law = model_.settings.law;
  const double trial = contact_law::sticking_tangential(law, xi, sliding_velocity);
  const double limit = contact_law::coulomb_limit(friction, spring);
  // At zero friction a spring at rest sits on the limit and the stick -> slip root, starting at
  // zero, would never cross: sliding.
  if (!(std::fabs(trial) > limit || friction == 0.0)) {
    k.slip_sign = 0;
    return;
  }
  start_sliding(k, trial, limit, xi);
}

void MechanicsSystem::start_sliding(Contact& k, double trial, double limit, double& xi) const {
  const ContactParameters& law = model_.settings.law;
  k.slip_sign = trial > 0.0 ? 1 : -1;
  if (!(law.tangential_damping > 0.0)) xi = k.slip_sign * limit / law.tangential_stiffness;
}

// Neighbour-list expiry: some grain has moved half the skin since the last build.
double MechanicsSystem::neighbour_root(const double* y) const {
  double largest = 0.0;
  for (int k = 0; k < model_.particles.count(); ++k) {
    const double dx = y[grains_.index(k)], dy = y[grains_.index(k, 1)];  // displacements
    largest = std::max(largest, dx * dx + dy * dy);
  }
  const double half_skin = 0.5 * model_.neighbours.skin();
  return half_skin * half_skin - largest;
}

// The assembler: the pairs' roots, then the neighbour list's and the pores'.
void MechanicsSystem::roots(double t, const double* y, double* g) {
  pair_roots(controls_(t), y, g);
  g[kPairRoots * model_.contacts.size()] = neighbour_root(y);
  g[kPairRoots * model_.contacts.size() + 1] = full_ ? pore_refresh_root(y) : 1.0;
}

void MechanicsSystem::sync_model(double t, const double* y) {
  Particles& p = model_.particles;
  if (!frozen_) {
    // Unbalanced force of each grain: m dv/dt + eta_GL v, the contact and boundary forces.
    std::vector<double> ydot(layout_.size());
    rhs(t, y, ydot.data());
    model_.force.assign(p.size(), Vec2{});
    const contact_law::GlobalDamping damping = contact_law::GlobalDamping::of(model_.settings.law);
    for (int g = 0; g < p.count(); ++g) {
      const double* s = grains_.of(y, g);
      const double* d = ydot.data() + grains_.index(g);
      model_.force[g] = {p.mass[g] * d[3] - damping.force(s[3]), p.mass[g] * d[4] - damping.force(s[4])};
    }
  }
  for (int g = 0; g < p.count(); ++g) {
    const double* s = grains_.of(y, g);
    p.position[g] = {s[0] + reference_[g].x, s[1] + reference_[g].y};
    p.angle[g] = s[2];
    p.velocity[g] = {s[3], s[4]};
    p.spin[g] = s[5];
  }
  const ContactParameters& law = model_.settings.law;
  const Controls c = controls_(t);
  capillary::PairGeometry geometry;
  geometry.contact_angle = model_.settings.contact_angle;
  geometry.surface_tension = model_.settings.surface_tension;
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    Contact& k = model_.contacts[q];
    k.tangential_displacement = y[pairs_.index(q)];
    k.max_overlap = y[pairs_.index(q, 1)];
    const contact_law::PairKinematics kin =
        contact_law::pair_kinematics(p.position[k.j] - p.position[k.i], p.velocity[k.j] - p.velocity[k.i],
                                     p.spin[k.i], p.spin[k.j], p.radius[k.i], p.radius[k.j]);
    k.normal = kin.normal;
    k.gap = kin.gap;
    k.sliding = k.slip_sign != 0;
    k.spring_force = k.damping_force = k.tangential_force = k.capillary_force = 0.0;
    if (k.contact_mode) {
      if (plastic_relaxation_ > 0.0) k.unloading = -k.gap < k.max_overlap;
      k.spring_force = contact_law::branch_spring(law, -k.gap, k.max_overlap, k.unloading);
      k.damping_force = contact_law::normal_dashpot(law, kin.normal_velocity);
      k.tangential_force = k.slip_sign == 0 ? contact_law::sticking_tangential(law, k.tangential_displacement, kin.sliding_velocity)
                                            : contact_law::sliding_tangential(k.slip_sign, c.friction, k.spring_force);
      if (friction_relaxation_ > 0.0) {
        k.sliding = std::fabs(k.tangential_force) > contact_law::coulomb_limit(c.friction, k.spring_force);
      }
    }
    // The meniscus: its water is the state in liquid mode (the solve never overwrites it), the
    // bridge's at the path's suction otherwise.
    k.meniscus_volume = liquid_ && k.has_meniscus ? y[volume_index(q)] : 0.0;
    k.suction = 0.0;
    if (k.has_meniscus && (!liquid_ || k.meniscus_volume > 0.0)) {
      geometry.r1 = p.radius[k.i];
      geometry.r2 = p.radius[k.j];
      geometry.gap = k.gap;
      try {
        const capillary::BridgeState b =
            liquid_ ? capillary::toroidal_from_volume(geometry, k.meniscus_volume, nullptr, k.psi_hint)
                    : capillary::toroidal_from_suction(geometry, c.suction, nullptr, k.psi_hint);
        k.capillary_force = b.force;
        if (!liquid_) k.meniscus_volume = b.volume;
        k.suction = b.suction;
        k.psi_hint = b.psi1;
      } catch (const capillary::NoBridge&) {
      }
    }
  }
  if (liquid_) model_.boundary_inflow = y[inflow_index_];
  if (full_) read_gas_state(y);
}

void MechanicsSystem::observe(double t, const double* y) { sync_model(t, y); }

std::vector<std::pair<int, int>> MechanicsSystem::kinematic_pairs() const {
  std::vector<std::pair<int, int>> pairs;
  if (frozen_) return pairs;  // x' = 0, not v: nothing to eliminate
  for (int g = 0; g < model_.particles.count(); ++g) {
    for (int e = 0; e < 3; ++e) pairs.emplace_back(grains_.index(g, e), grains_.index(g, 3 + e));
  }
  return pairs;
}

bool MechanicsSystem::normal_branch_by_state(const std::string& choice, int grains, bool inertia_free) {
  if (choice == "events") return false;
  if (choice == "error_control") return true;
  if (choice == "auto") return !inertia_free && grains >= normal_branch_by_state_from;
  throw std::invalid_argument("cvode.normal_branch = '" + choice + "': expected auto, events or error_control");
}

void MechanicsSystem::set_normal_branch_by_state(bool by_state) {
  // tau_p: a thousandth of the fastest contact's time scale sqrt(m / 2 K_D), so that delta_max
  // lags delta by ~1e-3 of an overlap's change over that time.
  plastic_relaxation_ = 0.0;
  if (by_state) {
    double lightest = std::numeric_limits<double>::infinity();
    for (double mass : model_.particles.mass) lightest = std::min(lightest, mass);
    plastic_relaxation_ = 1e-3 * std::sqrt(0.5 * lightest / model_.settings.law.unloading_stiffness);
  }
}

void MechanicsSystem::set_continue_after_switches(bool carry_on) { continue_after_switches_ = carry_on; }

void MechanicsSystem::store_histories(const std::vector<double>& state) {
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    model_.contacts[q].tangential_displacement = state[pairs_.index(q)];
    model_.contacts[q].max_overlap = state[pairs_.index(q, 1)];
  }
}

void MechanicsSystem::set_friction_relaxation(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) throw std::invalid_argument("MechanicsSystem: friction relaxation time must be >= 0");
  friction_relaxation_ = seconds;
  if (seconds > 0.0) {
    for (Contact& k : model_.contacts) k.slip_sign = 0;
  }
}


double MechanicsSystem::liquid_rupture_margin(const Contact& k, double gap, double volume) const {
  if (!(volume > 0.0)) return -1.0;
  const Particles& p = model_.particles;
  return (1.0 - 1e-3) * capillary::rupture_distance(p.radius[k.i], p.radius[k.j], volume, model_.settings.contact_angle) /
             gap -
         1.0;
}

long MechanicsSystem::refresh_friction_modes(double t) { return refresh_friction_modes(t, saved_state_); }

long MechanicsSystem::refresh_friction_modes(double t, std::vector<double>& state) {
  // A sticking contact whose force exceeds the Coulomb limit of the controls at t (the friction
  // stepped or its slope changed at a path breakpoint) slides: its stick -> slip root is already
  // negative, so CVODE would never see it cross.
  if (friction_relaxation_ > 0.0) return 0;
  const Controls c = controls_(t);
  long switched = 0;
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    Contact& k = model_.contacts[q];
    if (!k.contact_mode || k.slip_sign != 0) continue;
    double& xi = state[pairs_.index(q)];
    const double dmax = state[pairs_.index(q, 1)];
    const contact_law::PairKinematics kin = pair_kinematics_of(k, state.data());
    decide_friction_mode(k, c.friction, mode_spring(k, -kin.gap, dmax), kin.sliding_velocity, xi);
    if (k.slip_sign == 0) continue;
    ++counts_.slips;
    counts_.last_slip = t;
    ++switched;
  }
  return switched;
}

void MechanicsSystem::set_state(double t, const std::vector<double>& y) {
  if (static_cast<int>(y.size()) != layout_.size()) throw std::logic_error("MechanicsSystem::set_state: wrong size");
  saved_state_ = y;
  sync_model(t, y.data());
}

// Which roots fired, by kind (see roots()).
MechanicsSystem::FiredRoots MechanicsSystem::classify_roots(const int* found) const {
  const std::size_t pairs = model_.contacts.size();
  FiredRoots fired;
  fired.neighbours = found[kPairRoots * pairs] != 0;
  fired.pores = found[kPairRoots * pairs + 1] != 0;
  // Only closest approaches fired: nothing changes, CVODE carries on without a restart.
  bool other = fired.neighbours || fired.pores;
  for (std::size_t q = 0; q < pairs && !other; ++q) {
    const int* f = found + kPairRoots * q;
    other = f[0] != 0 || f[2] != 0 || f[3] != 0 || (f[1] != 0 && model_.contacts[q].contact_mode);
  }
  fired.only_closest_approaches = !other;
  // Only switches of friction and of the normal law's branch (no contact, meniscus, neighbour
  // or pore event)?
  fired.only_switches = !fired.neighbours && !fired.pores;
  for (std::size_t q = 0; q < pairs && fired.only_switches; ++q) {
    const int* f = found + kPairRoots * q;
    fired.only_switches = f[0] == 0 && f[3] == 0;
  }
  return fired;
}

// Contact onset or loss (root 0), decided by the mode, not by the sign of the gap: at a located
// root the gap is zero to within CVODE's root tolerance, of either sign.
void MechanicsSystem::contact_event(double t, std::size_t q, double friction, bool capillarity,
                                    std::vector<double>& state) {
  Contact& k = model_.contacts[q];
  double& xi = state[pairs_.index(q)];
  double& dmax = state[pairs_.index(q, 1)];
  if (!k.contact_mode) {  // onset: a new contact, virgin loading
    k.contact_mode = true;
    k.unloading = false;
    k.slip_sign = 0;
    xi = 0.0;
    dmax = std::max(0.0, -k.gap);
    // A new contact whose dashpot alone exceeds the limit (mu N_delta ~ 0 at onset) slides.
    if (friction_relaxation_ == 0.0) {
      decide_friction_mode(k, friction, mode_spring(k, -k.gap, dmax), sliding_velocity(model_.particles, k), xi);
      if (k.slip_sign != 0) ++counts_.slips;
    }
    ++counts_.contact_onsets;
    counts_.last_onset = t;
    if (capillarity && !k.has_meniscus && !k.submerged) {
      k.has_meniscus = true;
      ++counts_.menisci_formed;
    }
  } else {  // loss: the history goes with it
    if (liquid_ && k.has_meniscus && !(state[volume_index(q)] > 0.0)) k.has_meniscus = false;  // never got water
    k.submerged = false;  // separated: a new contact may form a meniscus again
    k.contact_mode = false;
    k.unloading = false;
    k.slip_sign = 0;
    xi = 0.0;
    dmax = 0.0;
    ++counts_.contact_losses;
    counts_.last_loss = t;
  }
}

// The normal law's branch (root 1 of a contact): loading -> unloading, or reloading past delta_max.
void MechanicsSystem::branch_event(double t, std::size_t q, std::vector<double>& state) {
  Contact& k = model_.contacts[q];
  double& dmax = state[pairs_.index(q, 1)];
  if (!k.unloading) {
    k.unloading = true;
    ++counts_.unloadings;
    counts_.last_unloading = t;
  } else {
    k.unloading = false;
    dmax = std::max(dmax, -k.gap);
    ++counts_.reloadings;
    counts_.last_reloading = t;
  }
}

// Stick -> slip (xi put on the Coulomb limit) or slip -> stick (root 2 of a contact).
void MechanicsSystem::friction_event(double t, std::size_t q, double friction, std::vector<double>& state) {
  Contact& k = model_.contacts[q];
  const ContactParameters& law = model_.settings.law;
  double& xi = state[pairs_.index(q)];
  const double dmax = state[pairs_.index(q, 1)];
  if (k.slip_sign == 0) {
    // At the root the sticking force is on the limit: the sign is its sign (the state is synced).
    const double trial = contact_law::sticking_tangential(law, xi, sliding_velocity(model_.particles, k));
    start_sliding(k, trial, contact_law::coulomb_limit(friction, mode_spring(k, -k.gap, dmax)), xi);
    ++counts_.slips;
    counts_.last_slip = t;
  } else {
    // The slider stops (lambda fell through zero). Sticking carries T = sign (mu N_delta + eta_S
    // lambda): inside the limit unless mu N_delta < eta_S |lambda| (a slack or just-touching
    // contact), where the force beyond the limit has turned: it slides the other way.
    const int before = k.slip_sign;
    decide_friction_mode(k, friction, mode_spring(k, -k.gap, dmax), sliding_velocity(model_.particles, k), xi);
    if (k.slip_sign == 0) {
      ++counts_.sticks;
      counts_.last_stick = t;
    } else if (k.slip_sign != before) {
      ++counts_.slips;
      counts_.last_slip = t;
    }
  }
}

// Root 3 of a meniscus: its rupture (or, in liquid mode, its suction reaching s_sat: then no
// rupture). Returns whether it ruptured.
bool MechanicsSystem::rupture_event(double t, std::size_t q, std::vector<double>& state) {
  Contact& k = model_.contacts[q];
  bool ruptures = k.has_meniscus;
  if (ruptures && liquid_) {
    // The root is also the flooding one (s reaching s_sat): a rupture only where the rupture
    // margin is the one at zero.
    const double v = state[volume_index(q)];
    ruptures = k.gap > 0.0 && v > 0.0 && liquid_rupture_margin(k, k.gap, v) < 1e-6;
  }
  if (!ruptures) return false;
  if (liquid_) {
    // The water goes to the two grains' films, and from there (settle_water) to their
    // remaining menisci.
    k.meniscus_volume = state[volume_index(q)];
    if (full_) k.dissolved_air = state[air_index(q)];
    release_meniscus(k, &model_.grain_water, full_ ? &model_.grain_air : nullptr);
    state[volume_index(q)] = 0.0;
    if (full_) state[air_index(q)] = 0.0;
  }
  k.has_meniscus = false;
  k.psi_hint = 0.0;
  ++counts_.menisci_ruptured;
  counts_.last_rupture = t;
  counts_.last_rupture_gap = k.gap;
  return true;
}

// Every pair's fired roots, in the order onset/loss, branch, friction, rupture. Returns whether a
// bond (a contact or a meniscus) came or went.
bool MechanicsSystem::pair_events(double t, const int* found, double friction, bool capillarity,
                                  std::vector<double>& state) {
  bool bonds_changed = false;
  long closest_approaches = 0;
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    const int* f = found + kPairRoots * q;
    if (f[0] != 0) {
      contact_event(t, q, friction, capillarity, state);
      bonds_changed = true;
    }
    const bool touching = model_.contacts[q].contact_mode;
    if (!touching && f[1] != 0) ++closest_approaches;  // nothing to switch
    if (touching && f[1] != 0) branch_event(t, q, state);
    if (touching && f[2] != 0) friction_event(t, q, friction, state);
    if (f[3] != 0 && rupture_event(t, q, state)) bonds_changed = true;
  }
  counts_.closest_approaches += closest_approaches > 0 ? 1 : 0;
  return bonds_changed;
}

// Carries the water over exactly through the events: the volumes into the contacts, the life
// cycle (pending menisci, grain films, and with a pore field the flooding and draining of the
// pores), and back into the state.
void MechanicsSystem::carry_water(double suction, bool bonds_changed, std::vector<double>& state) {
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    Contact& k = model_.contacts[q];
    k.meniscus_volume = k.has_meniscus ? state[volume_index(q)] : 0.0;
  }
  model_.boundary_inflow = state[inflow_index_];
  if (full_) read_gas_state(state.data());  // dissolved air, pore contents, air inflow
  if (bonds_changed) model_.update_boundary();
  model_.settle_water(suction);
  if (flooding_) {
    // Pores flood, menisci are submerged or form again as the pores drain (the explicit
    // scheme's pore step, without time: GranularModel::pore_water_step), at every event; the
    // flooding root makes the crossing of s_sat one.
    for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
      Contact& k = model_.contacts[q];
      if (k.has_meniscus && k.meniscus_volume > 0.0) {
        capillary::PairGeometry geometry{model_.particles.radius[k.i], model_.particles.radius[k.j], k.gap,
                                         model_.settings.contact_angle, model_.settings.surface_tension};
        try {
          k.suction = capillary::toroidal_from_volume(geometry, k.meniscus_volume, nullptr, k.psi_hint).suction;
        } catch (const capillary::NoBridge&) {
        }
      }
    }
    const long before = model_.pore_events.floods + model_.pore_events.drains + model_.pore_events.submerged;
    model_.pore_water_step(0.0, suction);
    for (Contact& k : model_.contacts) {
      if (k.contact_mode && !k.has_meniscus && !k.submerged) k.has_meniscus = true;  // forms again (pending)
    }
    model_.settle_water(suction);
    counts_.pore_changes += model_.pore_events.floods + model_.pore_events.drains + model_.pore_events.submerged - before;
  }
  bool moved = false;
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    const double v = model_.contacts[q].has_meniscus ? model_.contacts[q].meniscus_volume : 0.0;
    moved = moved || v != state[volume_index(q)];
    state[volume_index(q)] = v;
  }
  state[inflow_index_] = model_.boundary_inflow;
  if (moved) ++counts_.water_settlements;
}

// Neighbour list expired: rebuild, carry the histories over, and lay the state out anew.
void MechanicsSystem::rebuild_neighbours(const std::vector<double>& state, EventOutcome& out) {
  store_histories(state);
  model_.update_neighbours(true);
  reference_ = model_.particles.position;
  for (Contact& k : model_.contacts) {  // pairs new to the list start apart
    const double gap = norm(model_.particles.position[k.j] - model_.particles.position[k.i]) -
                       model_.particles.radius[k.i] - model_.particles.radius[k.j];
    if (!k.contact_mode && gap < 0.0) {
      std::ostringstream msg;
      msg << "MechanicsSystem: grains " << k.i << " and " << k.j << " are in the rebuilt neighbour list overlapping by "
          << -gap << " m without a contact (skin " << model_.neighbours.skin()
          << " m): their contact onset was missed, or they closed a gap larger than the skin between two rebuilds";
      throw std::runtime_error(msg.str());
    }
    k.gap = gap;
  }
  ++counts_.neighbour_rebuilds;
  if (liquid_) {
    model_.update_boundary();
    refresh_water_topology();
  }
  if (full_) refresh_gas_topology();
  const SparsityPattern old = pattern_;
  build_layout();
  out.layout_changed = true;
  out.pattern_changed = !(old == pattern_);
}

// The water's and the pores' topology after the events, and the layout and pattern that follow.
void MechanicsSystem::refresh_topology(const std::vector<double>& state, bool water_unchanged, EventOutcome& out) {
  if (water_unchanged) {
    // Nothing of the water or the pores changed: the layout and the pattern stand.
  } else if (full_ && !out.layout_changed) {
    // The pores' slots follow the field that pore_water_step rebuilt (their geometry refreshed):
    // the layout is laid out anew from the model, the histories carried into it first.
    store_histories(state);
    refresh_water_topology();
    refresh_gas_topology();
    const SparsityPattern old = pattern_;
    const int old_size = layout_.size();
    build_layout();
    // Same size and pattern (no pore came or went): the entries' tolerances are the same too, so
    // CVODE re-initialises in place and KLU keeps its analysis.
    out.layout_changed = layout_.size() != old_size;
    out.pattern_changed = !(old == pattern_);
  } else if (liquid_) {
    // The menisci holding water, the boundary grains and the pattern that follows from them.
    refresh_water_topology();
    if (!out.layout_changed) {
      const SparsityPattern old = pattern_;
      build_pattern();
      out.pattern_changed = !(old == pattern_);
    }
  }
}

EventOutcome MechanicsSystem::handle_events(double t, const double* y, const int* found) {
  EventOutcome out;
  const FiredRoots fired = classify_roots(found);
  if (fired.only_closest_approaches) {
    ++counts_.closest_approaches;
    return out;
  }
  out.modes_changed = true;
  // The whole model is brought to y, even for the switches alone (which read only the gaps):
  // that also refreshes each meniscus's filling-angle warm start. A gaps-only update was tried
  // and reverted: with normal_branch = error_control it took 1681 Newton failures on 6.1 and
  // moved its porosity by 1e-4 (docs/develop/next-steps.md).
  sync_model(t, y);
  const double water_total_before = liquid_ ? model_.total_water() : 0.0;
  const double air_total_before = full_ ? model_.total_air() : 0.0;
  const double water_before = water_total_before - (liquid_ ? model_.boundary_inflow : 0.0);
  const double air_before = air_total_before - (full_ ? model_.air_boundary_inflow : 0.0);
  std::vector<double> state(y, y + layout_.size());
  const Controls c = controls_(t);
  const bool capillarity = model_.settings.water_mode != WaterMode::dry &&
                           (liquid_ || c.suction > model_.settings.saturation_suction);
  bool bonds_changed = pair_events(t, found, c.friction, capillarity, state);
  if (continue_after_switches_ && fired.only_switches) {
    // Stick <-> slip and loading <-> unloading only: the state and the force are continuous
    // through them (the tangential force on the limit, delta_max at delta, to the root's
    // accuracy) and the state is left untouched;
    // the new modes take over and CVODE keeps its history (EventOutcome::keep_history).
    saved_state_.assign(y, y + layout_.size());
    out.keep_history = true;
    ++counts_.switches_without_restart;
    return out;
  }
  out.state_changed = true;
  // CVODE restarts here: every sticking contact must start inside its limit (a stick -> slip root
  // that starts at or below zero never falls through it).
  const long corrected = refresh_friction_modes(t, state);
  counts_.friction_corrections += corrected;
  // Full mode: a switch of friction or of the normal law's branch changes no bond and no water,
  // so the pores keep their field and their frozen geometry (a refresh would start a fast gas
  // transient at every such event); the liquid mode checks its pores at every event.
  const bool water_unchanged = full_ && fired.only_switches;
  if (liquid_ && !water_unchanged) carry_water(c.suction, bonds_changed, state);
  saved_state_ = state;
  if (fired.neighbours) {
    rebuild_neighbours(state, out);
    bonds_changed = true;
  }
  if (bonds_changed) model_.update_boundary();
  if (fired.pores) ++pore_refreshes_;
  refresh_topology(state, water_unchanged, out);
  // What the event did to the balances (each carry should move one double from one store to
  // another): reported in stats.json, relative to the larger of the totals before and after.
  auto record = [](double& worst, double total_before, double balance_before, double total, double inflow) {
    const double scale = std::max(total, total_before);
    if (scale > 0.0) worst = std::max(worst, std::fabs((total - inflow) - balance_before) / scale);
  };
  if (liquid_) {
    record(counts_.worst_event_water_change, water_total_before, water_before, model_.total_water(),
           model_.boundary_inflow);
  }
  if (full_) {
    record(counts_.worst_event_air_change, air_total_before, air_before, model_.total_air(), model_.air_boundary_inflow);
  }
  return out;
}

}  // namespace wetgrain
