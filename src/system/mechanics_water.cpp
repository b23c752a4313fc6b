// Liquid water in the implicit system (water.mode = liquid): every meniscus's volume V is a state,
// and film flow by eq 13 moves water between the menisci of each grain and between a boundary
// grain's menisci and its exposed film at the imposed suction (docs/theory/water_laws.md). The exchange
// law is the explicit scheme's own (water::film_exchange_flow), here as a continuous right-hand
// side:
//   dV_a/dt = sum over grains g of a, over the other wet menisci b on g:  q_g(a, b)
//             + on a boundary grain g:                                  q_g(a, film)
//   d(inflow)/dt = sum of the boundary terms,
// with q_g(a, b) = K (s_a - s_b) = -q_g(b, a). So sum V - inflow is constant along solutions, and
// the Jacobian's column sums over (V, -inflow) vanish term by term: Newton's corrections keep the
// invariant to rounding, as BDF does for any linear invariant.
// Modes (changed only at events): which menisci hold water, the grains on the boundary and the
// walk's centre (the outward direction of a boundary grain's film is its position minus that
// centre, the centre held fixed between events).
#include <algorithm>
#include <cmath>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/math/dual.hpp"
#include "wetgrain/system/mechanics_system.hpp"
#include "wetgrain/water/film_network.hpp"
#include "wetgrain/water/pore_gas.hpp"

namespace wetgrain {

namespace {

// Variables of one exchange: x, y of the grain g, of the other grain of meniscus a, of the other
// grain of meniscus b; V_a, V_b.
constexpr int kExchangeVariables = 8;
using D8 = math::Dual<kExchangeVariables>;

D8 abs_of(const D8& x) { return std::signbit(x.value) ? -1.0 * x : x; }  // -0 too: atan2(-0, -1) = -pi

// The values and first derivatives of one meniscus as seen from one of its grains.
struct MeniscusView {
  D8 suction, psi;  // on this grain
};

// Meniscus q (gap from the grains at positions pg and po, volume slot `volume_variable`),
// as seen from the grain `g` whose filling angle is psi1 when g is the pair's grain i.
MeniscusView view(const capillary::BridgeState& b, const capillary::BridgeDerivatives& d, bool g_is_first,
                  const D8 (&pg)[2], const D8 (&po)[2], double rg, double ro, int volume_variable) {
  const D8 dx = po[0] - pg[0], dy = po[1] - pg[1];
  const D8 gap = math::sqrt(dx * dx + dy * dy) - (rg + ro);
  MeniscusView v;
  const double ds_dgap = d.dsuction_dgap_at_volume, ds_dv = d.dsuction_dvolume;
  const double dp_dgap = g_is_first ? d.dpsi1_dgap_at_volume : d.dpsi2_dgap_at_volume;
  const double dp_dv = g_is_first ? d.dpsi1_dvolume : d.dpsi2_dvolume;
  v.suction = D8(b.suction);
  v.psi = D8(g_is_first ? b.psi1 : b.psi2);
  for (int k = 0; k < kExchangeVariables; ++k) {
    v.suction.grad[k] = ds_dgap * gap.grad[k];
    v.psi.grad[k] = dp_dgap * gap.grad[k];
  }
  v.suction.grad[volume_variable] += ds_dv;
  v.psi.grad[volume_variable] += dp_dv;
  return v;
}

D8 angle_between(const D8& ux, const D8& uy, const D8& vx, const D8& vy) {
  return math::atan2(abs_of(ux * vy - uy * vx), ux * vx + uy * vy);  // in [0, pi]
}

// The flow into a (of water, eq 13, or of dissolved air at fixed concentrations, eq 14), with its
// derivatives along the exchange's variables through the suctions, filling angles and angle.
template <typename Flow>
D8 flow_dual(const Flow& f, double flow_into_a, const MeniscusView& a, const D8& sb, const D8& psib, const D8& angle) {
  D8 q(flow_into_a);
  for (int k = 0; k < kExchangeVariables; ++k) {
    q.grad[k] = f.dflow_dsuction_i * a.suction.grad[k] + f.dflow_dsuction_j * sb.grad[k] +
                f.dflow_dfilling_angle_i * a.psi.grad[k] + f.dflow_dfilling_angle_j * psib.grad[k] +
                f.dflow_dangle * angle.grad[k];
  }
  return q;
}

// Eq 14 between menisci a and b on a grain (water::film_air_exchange) at concentrations ca, cb.
// The law is linear in cb - ca: it is evaluated at the unit difference (0, 1) and scaled, so that
// a trial state holding a slightly negative air mass (within its tolerance) is no error.
capillary::FilmAirDiffusion film_air(double radius, double angle, double psi_a, double psi_b, double sa, double sb,
                                     double ca, double cb, const capillary::WaterTransferParameters& parameters) {
  capillary::FilmAirDiffusion d = water::film_air_exchange(radius, angle, psi_a, psi_b, sa, sb, 0.0, 1.0, parameters);
  const double difference = cb - ca;
  d.air_flow_into_i *= difference;
  d.dflow_dsuction_i *= difference;
  d.dflow_dsuction_j *= difference;
  d.dflow_dfilling_angle_i *= difference;
  d.dflow_dfilling_angle_j *= difference;
  d.dflow_dangle *= difference;
  return d;  // dflow_dconcentration_i, _j (-K, +K) do not depend on the concentrations
}

// The air the film water carries, upwind (capillary::advected_dissolved_air_into_i, without its
// admissibility checks for the same reason).
double advected_air(double flow_into_a, double ca, double cb) { return flow_into_a * (flow_into_a > 0.0 ? cb : ca); }

}  // namespace

void MechanicsSystem::set_water_jacobian(WaterJacobian choice) {
  water_jacobian_ = choice;
  build_pattern();
}

Vec2 MechanicsSystem::position(const double* y, int grain) const {
  return {y[grains_.index(grain)] + reference_[grain].x, y[grains_.index(grain, 1)] + reference_[grain].y};
}

void MechanicsSystem::refresh_water_topology() {
  const std::size_t n = model_.particles.size();
  wet_.assign(model_.contacts.size(), 0);
  menisci_of_.assign(n, {});
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    const Contact& c = model_.contacts[q];
    if (!(c.has_meniscus && c.meniscus_volume > 0.0)) continue;
    wet_[q] = 1;
    menisci_of_[c.i].push_back(static_cast<int>(q));
    menisci_of_[c.j].push_back(static_cast<int>(q));
  }
  on_boundary_.assign(n, 0);
  if (model_.boundary_films) {
    for (int g : model_.boundary.walk) on_boundary_[g] = 1;
  }
  walk_centre_ = walk_centre(model_.boundary, model_.particles.position);
  bridge_.assign(model_.contacts.size(), capillary::BridgeState{});
  bridge_d_.assign(model_.contacts.size(), capillary::BridgeDerivatives{});
  // Which menisci are at or below s_sat now (the flooding root watches the others).
  saturated_.assign(model_.contacts.size(), 0);
  if (!flooding_) return;
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    if (!wet_[q]) continue;
    const Contact& c = model_.contacts[q];
    const capillary::PairGeometry geometry{model_.particles.radius[c.i], model_.particles.radius[c.j], c.gap,
                                           model_.settings.contact_angle, model_.settings.surface_tension};
    try {
      saturated_[q] = capillary::toroidal_from_volume(geometry, c.meniscus_volume, nullptr, c.psi_hint).suction <=
                      model_.settings.saturation_suction;
    } catch (const capillary::NoBridge&) {
    }
  }
}

bool MechanicsSystem::solve_menisci(const double* y, bool derivatives) {
  const Particles& p = model_.particles;
  capillary::PairGeometry geometry;
  geometry.contact_angle = model_.settings.contact_angle;
  geometry.surface_tension = model_.settings.surface_tension;
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    if (!wet_[q]) continue;
    const Contact& k = model_.contacts[q];
    const double volume = y[volume_index(q)];
    if (!(volume > 0.0)) return false;  // a trial state that drained a meniscus: a smaller step
    geometry.r1 = p.radius[k.i];
    geometry.r2 = p.radius[k.j];
    geometry.gap = norm(position(y, k.j) - position(y, k.i)) - geometry.r1 - geometry.r2;
    try {
      bridge_[q] = capillary::toroidal_from_volume(geometry, volume, derivatives ? &bridge_d_[q] : nullptr, k.psi_hint);
    } catch (const capillary::NoBridge&) {
      return false;
    }
  }
  return true;
}

void MechanicsSystem::water_rhs(const double* y, double boundary_suction, double* ydot) const {
  const capillary::WaterTransferParameters& par = model_.settings.water_transfer;
  const Particles& p = model_.particles;
  auto seen_from = [&](int q, int g, Vec2& direction, double& psi) {
    const Contact& k = model_.contacts[q];
    const int other = k.i == g ? k.j : k.i;
    direction = position(y, other) - position(y, g);
    psi = k.i == g ? bridge_[q].psi1 : bridge_[q].psi2;
  };
  auto angle = [](const Vec2& u, const Vec2& v) { return std::atan2(std::fabs(cross(u, v)), dot(u, v)); };
  for (int g = 0; g < p.count(); ++g) {
    const std::vector<int>& list = menisci_of_[g];
    for (std::size_t a = 0; a < list.size(); ++a) {
      Vec2 da;
      double psi_a;
      seen_from(list[a], g, da, psi_a);
      const double sa = bridge_[list[a]].suction;
      for (std::size_t b = a + 1; b < list.size(); ++b) {
        Vec2 db;
        double psi_b;
        seen_from(list[b], g, db, psi_b);
        const double ab = angle(da, db);
        const double q = water::film_exchange_flow(p.radius[g], ab, psi_a, psi_b, sa, bridge_[list[b]].suction, false, par)
                             .water_flow_into_i;
        ydot[volume_index(list[a])] += q;
        ydot[volume_index(list[b])] -= q;
        if (full_) {
          // The air the film water carries (upwind) and eq 14's diffusion along the film.
          const double ca = y[air_index(list[a])] / y[volume_index(list[a])];
          const double cb = y[air_index(list[b])] / y[volume_index(list[b])];
          const double air =
              advected_air(q, ca, cb) + film_air(p.radius[g], ab, psi_a, psi_b, sa, bridge_[list[b]].suction, ca, cb, par).air_flow_into_i;
          ydot[air_index(list[a])] += air;
          ydot[air_index(list[b])] -= air;
        }
      }
      if (on_boundary_[g]) {
        const double q = water::film_exchange_flow(p.radius[g], angle(da, position(y, g) - walk_centre_), psi_a, 0.0,
                                                   sa, boundary_suction, true, par)
                             .water_flow_into_i;
        ydot[volume_index(list[a])] += q;
        ydot[inflow_index_] += q;
        if (full_) {  // boundary water brings the air of Henry's equilibrium at 1 atm; leaving, its own
          const double air = advected_air(q, y[air_index(list[a])] / y[volume_index(list[a])],
                                          water::boundary_dissolved_air_concentration(par));
          ydot[air_index(list[a])] += air;
          ydot[air_inflow_index_] += air;
        }
      }
    }
  }
}

void MechanicsSystem::water_jacobian(const double* y, double boundary_suction,
                                     const std::function<void(int, int, double)>& add) const {
  const capillary::WaterTransferParameters& par = model_.settings.water_transfer;
  const Particles& p = model_.particles;
  const bool lean = water_jacobian_ == WaterJacobian::volumes;
  for (int g = 0; g < p.count(); ++g) {
    const std::vector<int>& list = menisci_of_[g];
    if (list.empty()) continue;
    const Vec2 xg = position(y, g);
    const D8 pg[2] = {D8::variable(xg.x, 0), D8::variable(xg.y, 1)};
    for (std::size_t a = 0; a < list.size(); ++a) {
      const Contact& ka = model_.contacts[list[a]];
      const int oa = ka.i == g ? ka.j : ka.i;
      const Vec2 xa = position(y, oa);
      const D8 pa[2] = {D8::variable(xa.x, 2), D8::variable(xa.y, 3)};
      const MeniscusView va = view(bridge_[list[a]], bridge_d_[list[a]], ka.i == g, pg, pa, p.radius[g], p.radius[oa], 6);
      const D8 dax = pa[0] - pg[0], day = pa[1] - pg[1];
      const int va_row = volume_index(list[a]);
      for (std::size_t b = a + 1; b < list.size(); ++b) {
        const Contact& kb = model_.contacts[list[b]];
        const int ob = kb.i == g ? kb.j : kb.i;
        const Vec2 xb = position(y, ob);
        const D8 pb[2] = {D8::variable(xb.x, 4), D8::variable(xb.y, 5)};
        const MeniscusView vb = view(bridge_[list[b]], bridge_d_[list[b]], kb.i == g, pg, pb, p.radius[g], p.radius[ob], 7);
        const D8 ang = angle_between(dax, day, pb[0] - pg[0], pb[1] - pg[1]);
        const capillary::FilmWaterFlow f = water::film_exchange_flow(p.radius[g], ang.value, va.psi.value, vb.psi.value,
                                                                     va.suction.value, vb.suction.value, false, par);
        const D8 q = flow_dual(f, f.water_flow_into_i, va, vb.suction, vb.psi, ang);
        const int columns[kExchangeVariables] = {grains_.index(g), grains_.index(g, 1), grains_.index(oa), grains_.index(oa, 1), grains_.index(ob), grains_.index(ob, 1), va_row,
                                                 volume_index(list[b])};
        for (int v = lean ? 6 : 0; v < kExchangeVariables; ++v) {
          add(va_row, columns[v], q.d(v));
          add(volume_index(list[b]), columns[v], -q.d(v));
        }
        if (full_) {
          const int qa = list[a], qb = list[b];
          const double Va = y[volume_index(qa)], Vb = y[volume_index(qb)];
          const double Aa = y[air_index(qa)], Ab = y[air_index(qb)];
          const double ca = Aa / Va, cb = Ab / Vb;
          // Upwind advection: q c_up, c_up = A_up / V_up.
          const bool from_b = q.value > 0.0;
          const double c_up = from_b ? cb : ca;
          D8 air(0.0);
          for (int v = 0; v < kExchangeVariables; ++v) air.grad[v] = c_up * q.d(v);
          air.grad[from_b ? 7 : 6] += q.value * -(from_b ? Ab / (Vb * Vb) : Aa / (Va * Va));
          double d_air_a = from_b ? 0.0 : q.value / Va, d_air_b = from_b ? q.value / Vb : 0.0;
          // Eq 14 at fixed concentrations, then through them.
          const capillary::FilmAirDiffusion fd =
              film_air(p.radius[g], ang.value, va.psi.value, vb.psi.value, va.suction.value, vb.suction.value, ca, cb, par);
          const D8 diffusion = flow_dual(fd, fd.air_flow_into_i, va, vb.suction, vb.psi, ang);
          for (int v = 0; v < kExchangeVariables; ++v) air.grad[v] += diffusion.d(v);
          air.grad[6] += fd.dflow_dconcentration_i * -(Aa / (Va * Va));
          air.grad[7] += fd.dflow_dconcentration_j * -(Ab / (Vb * Vb));
          d_air_a += fd.dflow_dconcentration_i / Va;
          d_air_b += fd.dflow_dconcentration_j / Vb;
          for (int v = lean ? 6 : 0; v < kExchangeVariables; ++v) {
            add(air_index(qa), columns[v], air.d(v));
            add(air_index(qb), columns[v], -air.d(v));
          }
          for (int row : {air_index(qa), air_index(qb)}) {
            const double sign = row == air_index(qa) ? 1.0 : -1.0;
            add(row, air_index(qa), sign * d_air_a);
            add(row, air_index(qb), sign * d_air_b);
          }
        }
      }
      if (on_boundary_[g]) {
        const D8 ox = pg[0] - walk_centre_.x, oy = pg[1] - walk_centre_.y;
        const D8 ang = angle_between(dax, day, ox, oy);
        const capillary::FilmWaterFlow f = water::film_exchange_flow(p.radius[g], ang.value, va.psi.value, 0.0,
                                                                     va.suction.value, boundary_suction, true, par);
        const D8 q = flow_dual(f, f.water_flow_into_i, va, D8(boundary_suction), D8(0.0), ang);
        const int columns[7] = {grains_.index(g), grains_.index(g, 1), grains_.index(oa), grains_.index(oa, 1), -1, -1, va_row};
        for (int v = lean ? 6 : 0; v < 7; ++v) {
          if (columns[v] < 0) continue;
          add(va_row, columns[v], q.d(v));
          add(inflow_index_, columns[v], q.d(v));
        }
        if (full_) {
          const double Va = y[volume_index(list[a])], Aa = y[air_index(list[a])];
          const bool inflow = q.value > 0.0;
          const double c_up = inflow ? water::boundary_dissolved_air_concentration(par) : Aa / Va;
          const double dv = inflow ? 0.0 : q.value * -(Aa / (Va * Va)), da = inflow ? 0.0 : q.value / Va;
          for (int row : {air_index(list[a]), air_inflow_index_}) {
            for (int v = lean ? 6 : 0; v < 7; ++v) {
              if (columns[v] >= 0) add(row, columns[v], c_up * q.d(v) + (v == 6 ? dv : 0.0));
            }
            add(row, air_index(list[a]), da);
          }
        }
      }
    }
  }
}

void MechanicsSystem::water_pattern(std::vector<std::vector<std::int64_t>>& rows) const {
  const std::ptrdiff_t first = water_jacobian_ == WaterJacobian::volumes ? 6 : 0;  // skip the positions
  for (std::size_t g = 0; g < menisci_of_.size(); ++g) {
    const std::vector<int>& list = menisci_of_[g];
    auto other = [&](int q) {
      const Contact& k = model_.contacts[q];
      return static_cast<std::size_t>(k.i) == g ? k.j : k.i;
    };
    for (std::size_t a = 0; a < list.size(); ++a) {
      const int oa = other(list[a]);
      const std::int64_t va = volume_index(list[a]);
      for (std::size_t b = a + 1; b < list.size(); ++b) {
        const int ob = other(list[b]);
        const std::int64_t vb = volume_index(list[b]);
        const std::int64_t columns[] = {static_cast<std::int64_t>(grains_.index(g)), static_cast<std::int64_t>(grains_.index(g, 1)), grains_.index(oa),
                                        grains_.index(oa, 1), grains_.index(ob), grains_.index(ob, 1), va, vb};
        for (std::int64_t r : {va, vb}) rows[r].insert(rows[r].end(), std::begin(columns) + first, std::end(columns));
        if (full_) {  // the dissolved air: the same columns and both menisci's air
          const std::int64_t aa = air_index(list[a]), ab = air_index(list[b]);
          for (std::int64_t r : {aa, ab}) {
            rows[r].insert(rows[r].end(), std::begin(columns) + first, std::end(columns));
            rows[r].push_back(aa);
            rows[r].push_back(ab);
          }
        }
      }
      if (on_boundary_[g]) {
        const std::int64_t columns[] = {static_cast<std::int64_t>(grains_.index(g)), static_cast<std::int64_t>(grains_.index(g, 1)), grains_.index(oa),
                                        grains_.index(oa, 1), va};
        for (std::int64_t r : {va, static_cast<std::int64_t>(inflow_index_)}) {
          rows[r].insert(rows[r].end(), std::begin(columns) + (first ? 4 : 0), std::end(columns));
        }
        if (full_) {
          const std::int64_t aa = air_index(list[a]);
          for (std::int64_t r : {aa, static_cast<std::int64_t>(air_inflow_index_)}) {
            rows[r].insert(rows[r].end(), std::begin(columns) + (first ? 4 : 0), std::end(columns));
            rows[r].push_back(aa);
          }
        }
      }
    }
  }
}

}  // namespace wetgrain
