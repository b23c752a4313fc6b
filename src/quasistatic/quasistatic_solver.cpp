// The quasi-static integrator's mechanics core (quasistatic_solver.hpp). One increment: the path's
// controls at t + h, the committed state (positions, histories) and KINSOL on the grains' balance
// with the increments as unknowns; proximal rounds for the floppy modes; acceptance checks (path
// tolerance on displacements, the neighbour list's validity, Hill's condition); the commit.
#include "wetgrain/quasistatic/quasistatic_solver.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/integrators/newton_solver.hpp"
#include "wetgrain/math/dual.hpp"
#include "wetgrain/quasistatic/pair_law.hpp"

namespace wetgrain::quasistatic {

namespace {

using D6 = math::Dual<6>;

std::string json_escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') o += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) continue;
    o += ch;
  }
  return o;
}

// The controls of one increment, as the residual reads them.
struct Load {
  double suction = 0.0, friction = 0.0, sigma_h = 0.0, sigma_v = 0.0;
  bool capillarity = false;
  bool liquid = false;  // each meniscus holds its own water (water.mode = liquid)
};

// Dense Cholesky of a symmetric matrix (row-major, n x n), in place: false when not positive definite.
bool cholesky(std::vector<double>& a, int n) {
  for (int j = 0; j < n; ++j) {
    double d = a[static_cast<std::size_t>(j) * n + j];
    for (int k = 0; k < j; ++k) d -= a[static_cast<std::size_t>(j) * n + k] * a[static_cast<std::size_t>(j) * n + k];
    if (!(d > 0.0)) return false;
    const double l = std::sqrt(d);
    a[static_cast<std::size_t>(j) * n + j] = l;
    for (int i = j + 1; i < n; ++i) {
      double s = a[static_cast<std::size_t>(i) * n + j];
      for (int k = 0; k < j; ++k) s -= a[static_cast<std::size_t>(i) * n + k] * a[static_cast<std::size_t>(j) * n + k];
      a[static_cast<std::size_t>(i) * n + j] = s / l;
    }
  }
  return true;
}

}  // namespace

const std::array<long QuasiStaticStats::*, 16>& quasistatic_count_fields() {
  using S = QuasiStaticStats;
  static const std::array<long S::*, 16> fields{
      &S::increments, &S::rejected, &S::newton_solves, &S::newton_iterations, &S::newton_failures,
      &S::linear_setups, &S::residual_evaluations, &S::pattern_changes, &S::proximal_backoffs,
      &S::definiteness_checks, &S::definiteness_failures, &S::slips, &S::contacts_made, &S::contacts_lost,
      &S::menisci_formed, &S::menisci_ruptured};
  return fields;
}

QuasiStaticStats& QuasiStaticStats::operator+=(const QuasiStaticStats& o) {
  for (long QuasiStaticStats::*field : quasistatic_count_fields()) this->*field += o.*field;
  if (o.smallest_increment > 0.0)
    smallest_increment = smallest_increment > 0.0 ? std::min(smallest_increment, o.smallest_increment) : o.smallest_increment;
  largest_increment = std::max(largest_increment, o.largest_increment);
  largest_balancing_moment = std::max(largest_balancing_moment, o.largest_balancing_moment);
  wall_seconds += o.wall_seconds;
  for (const std::string& r : o.reasons)
    if (reasons.size() < 50) reasons.push_back(r);
  return *this;
}

std::string QuasiStaticStats::to_json() const {
  std::ostringstream o;
  o.precision(10);
  o << "{\"increments\": " << increments << ", \"rejected\": " << rejected << ", \"newton_solves\": " << newton_solves
    << ", \"newton_iterations\": " << newton_iterations << ", \"newton_failures\": " << newton_failures
    << ", \"linear_setups\": " << linear_setups << ", \"residual_evaluations\": " << residual_evaluations
    << ", \"proximal_backoffs\": " << proximal_backoffs << ", \"pattern_changes\": " << pattern_changes << ", \"definiteness_checks\": " << definiteness_checks
    << ", \"definiteness_failures\": " << definiteness_failures
    << ", \"slips\": " << slips << ", \"contacts_made\": " << contacts_made << ", \"contacts_lost\": " << contacts_lost
    << ", \"menisci_formed\": " << menisci_formed << ", \"menisci_ruptured\": " << menisci_ruptured
    << ", \"smallest_increment\": " << smallest_increment << ", \"largest_increment\": " << largest_increment
    << ", \"largest_balancing_moment\": " << largest_balancing_moment
    << ", \"wall_seconds\": " << wall_seconds << ", \"reasons\": [";
  for (std::size_t k = 0; k < reasons.size(); ++k) o << (k ? ", " : "") << '"' << json_escape(reasons[k]) << '"';
  o << "]}";
  return o.str();
}

struct QuasiStaticSolver::Impl : NonlinearSystem {
  GranularModel& m;
  QuasiStaticOptions opt;
  QuasiStaticStats stats;
  double t = 0.0;
  int grains = 0;
  std::vector<PairHistory> history;  // per model contact, committed
  std::vector<int> walk;             // the boundary walk of the committed state
  SparsityPattern pat;
  std::vector<double> scale_u, scale_f;
  std::vector<char> fixed;
  double fscale = 0.0;
  Load load;
  // proximal term
  std::vector<double> prox_c, prox_centre;
  bool prox_on = false;
  std::vector<double> last_du;
  double last_h = 0.0;  // the last accepted increment's length (the predictor's secant)
  bool predict_ok = false;  // last_du extrapolates (no breakpoint since)
  double next_h = 0.0;  // the increment the next advance() starts with
  std::unique_ptr<NewtonSolver> newton;
  double cap_limit = 0.0;
  mutable bool wild_trial = false;
  long last_iterations_ = 0;

  Impl(GranularModel& model, const QuasiStaticOptions& o, double t0) : m(model), opt(o), t(t0) {}

  int size() const override { return 3 * grains; }
  const SparsityPattern& pattern() const override { return pat; }
  void scales(double* su, double* sf) const override {
    std::copy(scale_u.begin(), scale_u.end(), su);
    std::copy(scale_f.begin(), scale_f.end(), sf);
  }

  std::vector<Vec2> ext;  // the external forces at the load's time

  void set_load(const Controls& c, double time) {
    ext.assign(static_cast<std::size_t>(grains), Vec2{});
    for (std::size_t g = 0; g < m.external_force.size() && g < ext.size(); ++g) ext[g] = m.external_force[g];
    if (opt.external_load) opt.external_load(time, ext);
    load.suction = c.suction;
    load.friction = c.friction;
    load.sigma_h = c.horizontal_stress();
    load.sigma_v = c.vertical_stress();
    // Full mode: the menisci hold their own water as in the liquid mode; the pore gases and the
    // dissolved air do not act on the grains (they move with the water, between increments).
    load.liquid = m.settings.water_mode == WaterMode::liquid || m.settings.water_mode == WaterMode::full;
    load.capillarity = load.liquid || (m.settings.water_mode == WaterMode::uniform && c.suction > m.settings.saturation_suction);
  }

  capillary::PairGeometry geometry(const Contact& c) const {
    capillary::PairGeometry g;
    g.r1 = m.particles.radius[c.i];
    g.r2 = m.particles.radius[c.j];
    g.contact_angle = m.settings.contact_angle;
    g.surface_tension = m.settings.surface_tension;
    return g;
  }

  // The meniscus at a trial gap: exists unless ruptured (Lian's distance) or the toroidal geometry
  // holds no bridge. Uniform mode: at the path's suction. Liquid mode: at the meniscus's own water
  // (fixed within an increment: the water moves between increments, GranularModel's flow step); a
  // meniscus that formed empty (pending its water from the next flow step) pulls nothing.
  // out (optional): volume, filling angle psi1, suction.
  bool bridge(std::size_t k, double gap, double& force, double& dforce, double* out) const {
    const Contact& c = m.contacts[k];
    if (!load.capillarity) return false;
    capillary::PairGeometry g = geometry(c);
    if (!(gap > -0.5 * std::min(g.r1, g.r2))) {
      wild_trial = true;  // an iterate no physical state is near: the residual asks for a shorter step
      return false;
    }
    g.gap = gap;
    capillary::BridgeDerivatives d;
    // A contact whose meniscus a flooded pore submerged forms none until its solids part (as in
    // the dynamics: model/contacts.cpp).
    if (load.liquid && !c.has_meniscus && c.submerged) return false;
    if (load.liquid && !(c.has_meniscus && c.meniscus_volume > 0.0)) {
      force = dforce = 0.0;
      if (out != nullptr) out[0] = out[1] = out[2] = 0.0;
      return true;
    }
    // The residual, the Jacobian and the commit each ask for the bridge at the same gap: the
    // last answer per pair is kept (the same inputs give the same bits, so outputs do not change).
    const double held = load.liquid ? c.meniscus_volume : load.suction;
    BridgeMemo& memo = bridge_memo(k);
    if (!(memo.i == c.i && memo.j == c.j && memo.gap == gap && memo.held == held && memo.hint == c.psi_hint &&
          memo.liquid == load.liquid && memo.angle == g.contact_angle && memo.tension == g.surface_tension)) {
      memo = BridgeMemo{c.i, c.j, gap, held, c.psi_hint, load.liquid, g.contact_angle, g.surface_tension};
      try {
        const capillary::BridgeState b = load.liquid ? capillary::toroidal_from_volume(g, c.meniscus_volume, &d, c.psi_hint)
                                                     : capillary::toroidal_from_suction(g, load.suction, &d, c.psi_hint);
        memo.exists = !(gap > capillary::lian_rupture_distance(b.volume, g.contact_angle));
        memo.force = b.force;
        memo.dforce = load.liquid ? d.dforce_dgap_at_volume : d.dforce_dgap_at_suction;
        memo.out = {b.volume, b.psi1, b.suction};
      } catch (const capillary::NoBridge&) {
        memo.exists = false;
      }
    }
    if (!memo.exists) return false;
    force = memo.force;
    dforce = memo.dforce;
    if (out != nullptr) std::copy(memo.out.begin(), memo.out.end(), out);
    return true;
  }

  // One pair's last bridge (bridge() above): its inputs, then what they gave.
  struct BridgeMemo {
    int i = -1, j = -1;
    double gap = 0.0, held = 0.0, hint = 0.0;
    bool liquid = false;
    double angle = 0.0, tension = 0.0;
    bool exists = false;
    double force = 0.0, dforce = 0.0;
    std::array<double, 3> out{};
  };
  mutable std::vector<BridgeMemo> memos;  // per model contact (keyed by its grains: a new list misses)
  BridgeMemo& bridge_memo(std::size_t k) const {
    if (memos.size() != m.contacts.size()) memos.assign(m.contacts.size(), BridgeMemo{});
    return memos[k];
  }

  template <typename T>
  PairTrial<T> pair(std::size_t k, const T* du) const {
    const Contact& c = m.contacts[k];
    const Vec2 branch = m.particles.position[c.j] - m.particles.position[c.i];
    auto cap = [&](const T& gap, T& f) {
      double value = 0.0, slope = 0.0;
      if (!bridge(k, math::value_of(gap), value, slope, nullptr)) return false;
      f = math::function_of(gap, value, slope);
      return true;
    };
    return pair_trial(history[k], m.particles.radius[c.i], m.particles.radius[c.j], branch, m.settings.law,
                      load.friction, du, cap);
  }

  // F(du) without the proximal term.
  void forces(const double* u, double* f) const {
    std::fill(f, f + 3 * grains, 0.0);
    for (std::size_t k = 0; k < m.contacts.size(); ++k) {
      const Contact& c = m.contacts[k];
      const double du[6] = {u[3 * c.i], u[3 * c.i + 1], u[3 * c.i + 2], u[3 * c.j], u[3 * c.j + 1], u[3 * c.j + 2]};
      const PairTrial<double> p = pair(k, du);
      f[3 * c.i] += p.fx_i;
      f[3 * c.i + 1] += p.fy_i;
      f[3 * c.i + 2] += p.torque_i;
      f[3 * c.j] -= p.fx_i;
      f[3 * c.j + 1] -= p.fy_i;
      f[3 * c.j + 2] += p.torque_j;
    }
    // Boundary tractions on the committed walk at the trial positions (add_boundary_tractions'
    // law, with the segment from committed differences plus increments).
    const std::size_t w = walk.size();
    if (m.apply_boundary_stress && w >= 3) {
      for (std::size_t s = 0; s < w; ++s) {
        const int a = walk[s], b = walk[(s + 1) % w];
        const Vec2 x = m.particles.position[b] - m.particles.position[a];
        const double ex = x.x + (u[3 * b] - u[3 * a]), ey = x.y + (u[3 * b + 1] - u[3 * a + 1]);
        const double tx = -load.sigma_h * ey * m.thickness, ty = load.sigma_v * ex * m.thickness;
        f[3 * a] += 0.5 * tx;
        f[3 * a + 1] += 0.5 * ty;
        f[3 * b] += 0.5 * tx;
        f[3 * b + 1] += 0.5 * ty;
      }
    }
    for (std::size_t g = 0; g < ext.size(); ++g) {
      f[3 * g] += ext[g].x;
      f[3 * g + 1] += ext[g].y;
    }
  }

  // A free sample (no fixed unknowns, no external load): its three rigid-body modes carry no
  // stiffness, and the contact law's torques R_i T and R_j T (not the lever arms to the contact
  // point, R - delta/2) leave a net moment of sum delta T over the contacts, so no exact
  // equilibrium exists (the dynamic integrators turn the sample slowly against the global
  // damping). The residual takes off a balancing load of rigid-body shape, w_k = S r_k (S the
  // residual over the solution scales), with lambda such that the rest does no work on any rigid
  // mode r_k: equilibrium up to rigid motion. Its Jacobian term (rank 3, d lambda / du, of the
  // order of delta K_S / K_N against K) is left out of the Newton matrix.
  bool free_sample = false;
  std::vector<std::array<double, 3>> rigid_r;  // per unknown: the three modes (x, y, rotation)
  double largest_balance = 0.0;                // largest |lambda_rot| moment removed [N m]

  void build_rigid() {
    free_sample = opt.fixed_unknowns.empty() && !opt.external_load && m.external_force.empty();
    rigid_r.assign(static_cast<std::size_t>(3 * grains), {0.0, 0.0, 0.0});
    // The modes of the bonded cluster the walk encloses (all grains without a walk): a rattler
    // outside it has its own null space, held by the proximal term alone.
    std::vector<int> members = m.boundary.valid() ? m.boundary.component : std::vector<int>{};
    if (members.empty())
      for (int g = 0; g < grains; ++g) members.push_back(g);
    Vec2 centre;
    for (int g : members) centre += m.particles.position[static_cast<std::size_t>(g)];
    centre *= 1.0 / static_cast<double>(members.size());
    for (int g : members) {
      const Vec2 x = m.particles.position[static_cast<std::size_t>(g)] - centre;
      const std::size_t q = static_cast<std::size_t>(3 * g);
      rigid_r[q] = {1.0, 0.0, -x.y};
      rigid_r[q + 1] = {0.0, 1.0, x.x};
      rigid_r[q + 2] = {0.0, 0.0, 1.0};
    }
  }

  void balance(double* f, double* moment = nullptr) const {
    if (!free_sample) return;
    double a[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, b[3] = {0, 0, 0};
    const std::size_t n = static_cast<std::size_t>(3 * grains);
    for (std::size_t r = 0; r < n; ++r) {
      const double w = scale_f[r] / scale_u[r];
      for (int j = 0; j < 3; ++j) {
        b[j] += rigid_r[r][static_cast<std::size_t>(j)] * f[r];
        for (int k = 0; k < 3; ++k) a[j][k] += rigid_r[r][static_cast<std::size_t>(j)] * w * rigid_r[r][static_cast<std::size_t>(k)];
      }
    }
    // 3 x 3 solve by Cramer's rule (the matrix is the rigid modes' Gram matrix: positive definite).
    auto det3 = [](const double m3[3][3]) {
      return m3[0][0] * (m3[1][1] * m3[2][2] - m3[1][2] * m3[2][1]) - m3[0][1] * (m3[1][0] * m3[2][2] - m3[1][2] * m3[2][0]) +
             m3[0][2] * (m3[1][0] * m3[2][1] - m3[1][1] * m3[2][0]);
    };
    const double det = det3(a);
    if (!(std::fabs(det) > 0.0)) return;
    double lambda[3];
    for (int k = 0; k < 3; ++k) {
      double c[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) c[i][j] = j == k ? b[i] : a[i][j];
      lambda[k] = det3(c) / det;
    }
    for (std::size_t r = 0; r < n; ++r) {
      const double w = scale_f[r] / scale_u[r];
      for (int k = 0; k < 3; ++k) f[r] -= lambda[k] * w * rigid_r[r][static_cast<std::size_t>(k)];
    }
    if (moment != nullptr) *moment = b[2];
  }

  int residual(const double* u, double* f) override {
    wild_trial = false;
    forces(u, f);
    if (wild_trial) return 1;
    balance(f);
    const int n = size();
    for (int r = 0; r < n; ++r) {
      if (fixed[static_cast<std::size_t>(r)]) {
        f[r] = u[r] * (scale_f[static_cast<std::size_t>(r)] / scale_u[static_cast<std::size_t>(r)]);
      } else if (prox_on) {
        f[r] -= prox_c[static_cast<std::size_t>(r)] * (u[r] - prox_centre[static_cast<std::size_t>(r)]);
      }
      if (!std::isfinite(f[r])) return 1;
    }
    return 0;
  }

  void add(double* values, int row, int col, double v) const {
    const std::int64_t at = pat.find(row, col);
    if (at < 0) throw std::logic_error("QuasiStaticSolver: a Jacobian entry outside the pattern");
    values[at] += v;
  }

  // Where a pair's 6 x 6 block lies in the pattern's values: start[row grain][column grain][row
  // unknown] is the entry of that row's first unknown of the column grain (the pattern holds each
  // neighbour's three unknowns side by side). Found once per pattern and pair, not per entry.
  struct PairSlots {
    int i = -1, j = -1;
    std::int64_t start[2][2][3];
  };
  mutable std::vector<PairSlots> slots;  // per model contact; cleared when the pattern changes
  const PairSlots& pair_slots(std::size_t k) const {
    if (slots.size() != m.contacts.size()) slots.assign(m.contacts.size(), PairSlots{});
    PairSlots& s = slots[k];
    const Contact& c = m.contacts[k];
    if (s.i == c.i && s.j == c.j) return s;
    s.i = c.i;
    s.j = c.j;
    const int grain[2] = {c.i, c.j};
    for (int r = 0; r < 2; ++r)
      for (int q = 0; q < 2; ++q)
        for (int a = 0; a < 3; ++a) {
          const std::int64_t at = pat.find(3 * grain[r] + a, 3 * grain[q]);
          if (at < 0 || pat.find(3 * grain[r] + a, 3 * grain[q] + 2) != at + 2)
            throw std::logic_error("QuasiStaticSolver: a Jacobian entry outside the pattern");
          s.start[r][q][a] = at;
        }
    return s;
  }

  int jacobian(const double* u, double* values) override {
    std::fill(values, values + pat.nonzeros(), 0.0);
    wild_trial = false;
    for (std::size_t k = 0; k < m.contacts.size(); ++k) {
      const Contact& c = m.contacts[k];
      D6 du[6];
      const int col[6] = {3 * c.i, 3 * c.i + 1, 3 * c.i + 2, 3 * c.j, 3 * c.j + 1, 3 * c.j + 2};
      for (int a = 0; a < 6; ++a) du[a] = D6::variable(u[col[a]], a);
      const PairTrial<D6> p = pair(k, du);
      if (!p.touching && !p.meniscus) continue;
      const PairSlots& at = pair_slots(k);
      for (int a = 0; a < 6; ++a) {
        const int block = a < 3 ? 0 : 1, b = a % 3;  // the column's grain (i, j) and its unknown
        values[at.start[0][block][0] + b] += p.fx_i.d(a);
        values[at.start[0][block][1] + b] += p.fy_i.d(a);
        values[at.start[0][block][2] + b] += p.torque_i.d(a);
        values[at.start[1][block][0] + b] -= p.fx_i.d(a);
        values[at.start[1][block][1] + b] -= p.fy_i.d(a);
        values[at.start[1][block][2] + b] += p.torque_j.d(a);
      }
    }
    if (wild_trial) return 1;
    const std::size_t w = walk.size();
    if (m.apply_boundary_stress && w >= 3) {
      const double kx = -0.5 * load.sigma_h * m.thickness, ky = 0.5 * load.sigma_v * m.thickness;
      for (std::size_t s = 0; s < w; ++s) {
        const int a = walk[s], b = walk[(s + 1) % w];
        for (int end : {a, b}) {
          // f_end.x += kx (y_b - y_a), f_end.y += ky (x_b - x_a)
          add(values, 3 * end, 3 * b + 1, kx);
          add(values, 3 * end, 3 * a + 1, -kx);
          add(values, 3 * end + 1, 3 * b, ky);
          add(values, 3 * end + 1, 3 * a, -ky);
        }
      }
    }
    const int n = size();
    for (int r = 0; r < n; ++r) {
      const std::size_t rr = static_cast<std::size_t>(r);
      if (fixed[rr]) {
        for (std::int64_t e = pat.row_start[rr]; e < pat.row_start[rr + 1]; ++e) values[e] = 0.0;
        values[pat.find(r, r)] = scale_f[rr] / scale_u[rr];
      } else if (prox_on) {
        values[pat.find(r, r)] -= prox_c[rr];
      }
    }
    for (std::int64_t e = 0; e < pat.nonzeros(); ++e)
      if (!std::isfinite(values[e])) return 1;
    return 0;
  }

  // Candidates: the neighbour list's pairs (reach + skin: every pair that can touch or hold a
  // meniscus while no grain moves more than half the skin), and the walk's segments.
  void build_pattern() {
    std::vector<std::vector<int>> adjacent(static_cast<std::size_t>(grains));
    for (int g = 0; g < grains; ++g) adjacent[static_cast<std::size_t>(g)].push_back(g);
    for (const Contact& c : m.contacts) {
      adjacent[static_cast<std::size_t>(c.i)].push_back(c.j);
      adjacent[static_cast<std::size_t>(c.j)].push_back(c.i);
    }
    for (std::size_t s = 0; s < walk.size() && walk.size() >= 3; ++s) {
      const int a = walk[s], b = walk[(s + 1) % walk.size()];
      adjacent[static_cast<std::size_t>(a)].push_back(b);
      adjacent[static_cast<std::size_t>(b)].push_back(a);
    }
    SparsityPattern p;
    p.row_start.push_back(0);
    for (int g = 0; g < grains; ++g) {
      auto& list = adjacent[static_cast<std::size_t>(g)];
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
      for (int a = 0; a < 3; ++a) {
        for (int nb : list)
          for (int b = 0; b < 3; ++b) p.columns.push_back(3 * nb + b);
        p.row_start.push_back(static_cast<std::int64_t>(p.columns.size()));
      }
    }
    const bool changed = !(p == pat);
    pat = std::move(p);
    slots.clear();
    if (changed && newton) {
      newton->pattern_changed();
      ++stats.pattern_changes;
    }
  }

  void build_history() {
    history.assign(m.contacts.size(), PairHistory{});
    for (std::size_t k = 0; k < m.contacts.size(); ++k) {
      const Contact& c = m.contacts[k];
      PairHistory& h = history[k];
      const Vec2 branch = m.particles.position[c.j] - m.particles.position[c.i];
      h.overlap = m.particles.radius[c.i] + m.particles.radius[c.j] - norm(branch);
      h.max_overlap = h.overlap > 0.0 ? c.max_overlap : 0.0;
      h.xi = h.overlap > 0.0 ? c.tangential_displacement : 0.0;
      h.meniscus = c.has_meniscus;
    }
    walk = m.boundary.walk;
    build_rigid();
  }

  void setup() {
    grains = m.particles.count();
    if (grains < 1) throw std::invalid_argument("QuasiStaticSolver: no grains");
    if (m.skin <= 0.0) m.skin = 0.05 * m.particles.mean_diameter();
    if (m.neighbours.builds() == 0) m.update_neighbours(true);
    fixed.assign(static_cast<std::size_t>(3 * grains), 0);
    for (int r : opt.fixed_unknowns) {
      if (r < 0 || r >= 3 * grains) throw std::invalid_argument("QuasiStaticSolver: a fixed unknown out of range");
      fixed[static_cast<std::size_t>(r)] = 1;
    }
    if (!(opt.min_increment > 0) || !(opt.initial_increment >= opt.min_increment) ||
        !(opt.max_increment >= opt.initial_increment) || !(opt.growth >= 1.0) || !(opt.residual_tolerance > 0) ||
        !(opt.proximal_min > 0) || !(opt.proximal_initial >= opt.proximal_min) || !(opt.proximal_shrink > 0) ||
        !(opt.proximal_shrink <= 1) || opt.max_rounds < 1 || !(opt.proximal_backoff >= 1) ||
        !(opt.proximal_max >= opt.proximal_initial))
      throw std::invalid_argument("QuasiStaticSolver: inconsistent options");
    build_history();
    // The force scale: the traction on one mean segment, or the mean contact force if larger.
    committed_controls = Controls{m.stress.p, m.stress.phi_mob, m.settings.suction, m.settings.friction};
    committed_time = t;
    set_load(committed_controls, t);
    fscale = opt.force_scale;
    if (!(fscale > 0.0)) {
      double sum = 0.0;
      int count = 0;
      const std::vector<double> zero(6, 0.0);
      for (std::size_t k = 0; k < m.contacts.size(); ++k) {
        const PairTrial<double> p = pair(k, zero.data());
        if (p.touching) {
          sum += p.spring + p.capillary;
          ++count;
        }
      }
      fscale = std::max(m.stress.p * m.thickness * m.particles.mean_diameter(), count ? sum / count : 0.0);
      if (!(fscale > 0.0)) throw std::invalid_argument("QuasiStaticSolver: no force scale (no load, no contact): set options.force_scale");
    }
    const double length = fscale / m.settings.law.normal_stiffness;  // a typical overlap
    scale_u.resize(static_cast<std::size_t>(3 * grains));
    scale_f.resize(static_cast<std::size_t>(3 * grains));
    prox_c.resize(static_cast<std::size_t>(3 * grains));
    for (int g = 0; g < grains; ++g) {
      const double r = m.particles.radius[static_cast<std::size_t>(g)];
      for (int a = 0; a < 3; ++a) {
        const std::size_t q = static_cast<std::size_t>(3 * g + a);
        scale_u[q] = a < 2 ? length : length / r;
        scale_f[q] = a < 2 ? fscale : fscale * r;
      }
    }
    cap_limit = opt.max_displacement > 0.0 ? opt.max_displacement : 0.25 * m.skin;
    last_du.assign(static_cast<std::size_t>(3 * grains), 0.0);
    build_pattern();
    NewtonOptions no;
    // Tighter than the equilibrium test, which the true residual F = G + C (du - centre) must meet.
    no.residual_tolerance = 0.1 * opt.residual_tolerance;
    no.max_iterations = opt.newton_max_iterations;
    no.jacobian_refresh = opt.jacobian_refresh;
    no.line_search = opt.line_search;
    no.ordering = opt.ordering;
    no.linear_solver = opt.linear_solver;
    newton = std::make_unique<NewtonSolver>(*this, no);
  }

  void set_proximal(double alpha) {
    const double k = alpha * m.settings.law.normal_stiffness;
    for (int g = 0; g < grains; ++g) {
      const double r = m.particles.radius[static_cast<std::size_t>(g)];
      prox_c[static_cast<std::size_t>(3 * g)] = prox_c[static_cast<std::size_t>(3 * g + 1)] = k;
      prox_c[static_cast<std::size_t>(3 * g + 2)] = k * r * r;
    }
  }

  double true_residual(const std::vector<double>& du) const {
    std::vector<double> f(du.size());
    forces(du.data(), f.data());
    balance(f.data());
    double norm_max = 0.0;
    for (std::size_t r = 0; r < f.size(); ++r)
      if (!fixed[r]) norm_max = std::max(norm_max, std::fabs(f[r]) / scale_f[r]);
    return norm_max;
  }

  void note(const std::string& reason) {
    if (stats.reasons.size() < 50) stats.reasons.push_back(reason);
  }

  std::string at_time(double time) const {
    std::ostringstream o;
    o.precision(9);
    o << "t = " << time << " s";
    return o.str();
  }

  // Solves one increment at the current load; du in: the guess, out: the answer. Empty string on
  // success, else the reason.
  std::string solve_increment(std::vector<double>& du, double h) {
    if (opt.drag && h > 0.0) return solve_with_drag(du, h);
    const NewtonStats before = newton->stats();
    std::string reason;
    const bool fixed_mode = opt.floppy != QuasiStaticOptions::Floppy::proximal;
    double alpha = fixed_mode ? opt.proximal_min : opt.proximal_initial;
    prox_centre.assign(du.size(), 0.0);  // round 0: about the committed state (floppy grains stay)
    prox_on = opt.floppy != QuasiStaticOptions::Floppy::none;
    bool done = false;
    last_iterations_ = 0;
    for (int round = 0; round < (fixed_mode ? 1 : opt.max_rounds); ++round) {
      set_proximal(alpha);
      const std::vector<double> round_start = du;
      const NewtonResult r = newton->solve(du);
      last_iterations_ = std::max(last_iterations_, r.iterations);
      if (r.status != NewtonStatus::converged) {
        // Pseudo-transient continuation's back-off: a stiffer proximal term (a shorter pseudo
        // time step) makes the round's problem closer to linear; retried from the round's start.
        if (!fixed_mode && alpha * opt.proximal_backoff <= opt.proximal_max) {
          alpha *= opt.proximal_backoff;
          du = round_start;
          ++stats.proximal_backoffs;
          continue;
        }
        reason = "Newton: " + r.message;
        break;
      }
      if (fixed_mode || true_residual(du) <= opt.residual_tolerance) {
        done = true;
        break;
      }
      prox_centre = du;
      alpha = std::max(alpha * opt.proximal_shrink, opt.proximal_min);
    }
    prox_on = false;
    if (!done && reason.empty()) reason = "the proximal rounds did not reach equilibrium (a mechanism?)";
    count_newton(before);
    if (!reason.empty()) return reason;
    return displacement_check(du);
  }

  void count_newton(const NewtonStats& before) {
    const NewtonStats& after = newton->stats();
    stats.newton_solves += after.solves - before.solves;
    stats.newton_iterations += after.iterations - before.iterations;
    stats.newton_failures += after.failed + after.stalled - before.failed - before.stalled;
    stats.linear_setups += after.jacobian_evaluations - before.jacobian_evaluations;
    stats.residual_evaluations += after.residual_evaluations - before.residual_evaluations;
  }

  // The overdamped increment (options.drag): F(du) = D du / h, D the global damping of every
  // grain's translation (eta_GL) and spin (eta_Gtheta). One Newton solve; the answer is the
  // backward-Euler step of the dynamics without inertia and contact dashpots, not an equilibrium
  // unless du -> 0 (a hold that has stopped creeping).
  std::string solve_with_drag(std::vector<double>& du, double h) {
    const NewtonStats before = newton->stats();
    const double ct = m.settings.law.global_damping / h, cr = m.settings.law.global_rotational_damping / h;
    for (int g = 0; g < grains; ++g) {
      prox_c[static_cast<std::size_t>(3 * g)] = prox_c[static_cast<std::size_t>(3 * g + 1)] = ct;
      prox_c[static_cast<std::size_t>(3 * g + 2)] = cr;
    }
    prox_centre.assign(du.size(), 0.0);
    prox_on = true;
    const NewtonResult r = newton->solve(du);
    prox_on = false;
    last_iterations_ = r.iterations;
    count_newton(before);
    if (r.status != NewtonStatus::converged) return "Newton (overdamped increment): " + r.message;
    return displacement_check(du);
  }

  std::string displacement_check(const std::vector<double>& du) const {
    double largest = 0.0;
    for (int g = 0; g < grains; ++g)
      largest = std::max(largest, std::hypot(du[static_cast<std::size_t>(3 * g)], du[static_cast<std::size_t>(3 * g + 1)]));
    if (largest > cap_limit) {
      std::ostringstream o;
      o << "a grain moved " << largest << " m in one increment (path tolerance " << cap_limit << " m)";
      return o.str();
    }
    return {};
  }

  // Hill's condition: sym(-dF/du) + C(proximal_min) positive definite over the free unknowns.
  bool definite(const std::vector<double>& du) {
    const int n = size();
    if (opt.definiteness_max_unknowns <= 0 || n > opt.definiteness_max_unknowns) return true;
    ++stats.definiteness_checks;
    std::vector<double> values(static_cast<std::size_t>(pat.nonzeros()));
    set_proximal(opt.proximal_min);
    prox_on = true;
    jacobian(du.data(), values.data());
    prox_on = false;
    std::vector<double> a(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
    for (int r = 0; r < n; ++r)
      for (std::int64_t e = pat.row_start[static_cast<std::size_t>(r)]; e < pat.row_start[static_cast<std::size_t>(r) + 1]; ++e) {
        const int c = static_cast<int>(pat.columns[static_cast<std::size_t>(e)]);
        // Scaled: K_rc s_u(c) / s_f(r), so that rows of forces and moments compare.
        if (fixed[static_cast<std::size_t>(r)] || fixed[static_cast<std::size_t>(c)]) {
          if (r == c) a[static_cast<std::size_t>(r) * n + c] = 1.0;
          continue;
        }
        const double v = -values[e] * scale_u[static_cast<std::size_t>(c)] / scale_f[static_cast<std::size_t>(r)];
        a[static_cast<std::size_t>(r) * n + c] += 0.5 * v;
        a[static_cast<std::size_t>(c) * n + r] += 0.5 * v;
      }
    return cholesky(a, n);
  }

  // Writes the accepted increment into the model: positions, histories, forces, events.
  Controls committed_controls;
  double committed_time = 0.0;

  // h: the increment's length (the overdamped increments' velocities are du / h).
  void commit(const std::vector<double>& du, const Controls& controls, double h) {
    committed_controls = controls;
    std::vector<double> f(du.size());
    forces(du.data(), f.data());
    if (free_sample) {
      std::vector<double> balanced = f;
      double moment = 0.0;
      balance(balanced.data(), &moment);
      stats.largest_balancing_moment = std::max(stats.largest_balancing_moment, std::fabs(moment));
    }
    // Full mode: a ruptured meniscus's dissolved air goes to the films (below).
    const bool full = m.settings.water_mode == WaterMode::full;
    if (full && m.grain_air.size() != m.particles.size()) m.grain_air.assign(m.particles.size(), 0.0);
    for (std::size_t k = 0; k < m.contacts.size(); ++k) {
      Contact& c = m.contacts[k];
      const double d[6] = {du[3 * c.i], du[3 * c.i + 1], du[3 * c.i + 2], du[3 * c.j], du[3 * c.j + 1], du[3 * c.j + 2]};
      const PairTrial<double> p = pair(k, d);
      const bool was_touching = history[k].overlap > 0.0;
      if (p.touching && !was_touching) ++stats.contacts_made, ++m.events.contacts_made;
      if (!p.touching && was_touching) ++stats.contacts_lost, ++m.events.contacts_lost;
      if (p.sliding && !c.sliding) ++stats.slips, ++m.events.slips;
      if (p.meniscus && !c.has_meniscus) ++stats.menisci_formed, ++m.events.menisci_formed;
      if (!p.meniscus && c.has_meniscus) ++stats.menisci_ruptured, ++m.events.menisci_ruptured;
      c.normal = p.normal;
      c.gap = -p.overlap;
      c.spring_force = p.spring;
      c.damping_force = 0.0;
      c.capillary_force = p.capillary;
      c.tangential_force = p.tangential;
      c.tangential_displacement = p.xi;
      c.max_overlap = p.max_overlap;
      c.sliding = p.sliding;
      c.contact_mode = p.touching;
      c.unloading = p.unloading;
      c.slip_sign = p.sliding ? (p.tangential >= 0.0 ? 1 : -1) : 0;
      if (load.liquid) {
        // The water is conserved: a ruptured meniscus gives its water (and in full mode its
        // dissolved air) to its grains' films, half each (as in the dynamics); a new one forms
        // empty and gets water when the water next moves.
        if (!p.meniscus && c.has_meniscus) release_meniscus(c, &m.grain_water, full ? &m.grain_air : nullptr);
        if (p.meniscus && !c.has_meniscus) c.meniscus_volume = c.dissolved_air = 0.0;
      }
      c.has_meniscus = p.meniscus;
      if (!p.touching && p.overlap < 0.0) c.submerged = false;  // parted: a new contact may form one again
      if (p.meniscus) {
        double force = 0.0, slope = 0.0, state[3] = {0.0, 0.0, 0.0};
        bridge(k, -p.overlap, force, slope, state);
        if (!load.liquid) c.meniscus_volume = state[0];  // liquid: the volume is the state, untouched
        if (state[1] > 0.0) c.psi_hint = state[1];
        c.suction = load.liquid ? state[2] : load.suction;
      } else {
        c.meniscus_volume = c.suction = c.psi_hint = 0.0;
      }
    }
    Particles& pp = m.particles;
    m.force.assign(static_cast<std::size_t>(grains), Vec2{});
    m.torque.assign(static_cast<std::size_t>(grains), 0.0);
    for (int g = 0; g < grains; ++g) {
      const std::size_t q = static_cast<std::size_t>(g);
      pp.position[q] += Vec2{du[3 * q], du[3 * q + 1]};
      pp.angle[q] += du[3 * q + 2];
      // Overdamped increments move at du / h (their kinetic energy and the net force D du / h are
      // what the run's equilibrium test of a hold reads); exact equilibria are at rest.
      const bool moving = opt.drag && h > 0.0;
      pp.velocity[q] = moving ? Vec2{du[3 * q] / h, du[3 * q + 1] / h} : Vec2{};
      pp.spin[q] = moving ? du[3 * q + 2] / h : 0.0;
      m.force[q] = Vec2{f[3 * q], f[3 * q + 1]};
      m.torque[q] = f[3 * q + 2];
    }
    m.settings.suction = controls.suction;
    m.settings.friction = controls.friction;
    m.stress.p = controls.p;
    m.stress.phi_mob = controls.phi_mob;
    // The neighbour list is rebuilt when expired (histories merged), the walk from the new bonds.
    m.update_neighbours(false);
    m.update_boundary();
    build_history();
    build_pattern();
  }

  // The neighbour list rebuilt at the committed positions, with the histories and the pattern.
  void rebuild_list() {
    m.update_neighbours(true);
    build_history();
    build_pattern();
  }

  // Whether the committed positions moved by factor x du leave the neighbour list's validity.
  bool expires(const std::vector<double>& du, double factor) const {
    std::vector<Vec2> x = m.particles.position;
    for (std::size_t g = 0; g < x.size(); ++g) x[g] += factor * Vec2{du[3 * g], du[3 * g + 1]};
    return m.neighbours.expired(x);
  }

  AdvanceResult run(double t_target, const std::function<Controls(double)>& controls, bool zero_length) {
    const auto start = std::chrono::steady_clock::now();
    AdvanceResult result;
    if (zero_length && opt.drag) {  // overdamped increments start from any state
      result.t = t;
      return result;
    }
    double h = next_h > 0.0 ? next_h : opt.initial_increment;
    // The predictor extrapolates from the last accepted increment while the path's controls keep
    // their slope: across advance() calls (output rows), until new_segment() (a breakpoint).
    bool first = true, rebuilt = false;
    while (zero_length ? first : t < t_target) {
      const double step = zero_length ? 0.0 : std::min(h, t_target - t);
      // The last increment lands exactly on the target.
      const double t_new = zero_length ? t : (t_target - t <= h * (1.0 + 1e-12) ? t_target : t + step);
      const Controls c = controls(t_new);
      set_load(c, t_new);
      std::vector<double> du(last_du.size(), 0.0);
      const bool predicted = opt.predictor && predict_ok && last_h > 0.0 && !zero_length;
      if (predicted)
        for (std::size_t r = 0; r < du.size(); ++r) du[r] = fixed[r] ? 0.0 : last_du[r] * ((t_new - t) / last_h);
      // A list the predicted increment (with a quarter's margin) would expire is rebuilt now, at the
      // committed state, rather than after a solve that the expiry would reject.
      if (predicted && !rebuilt && expires(du, 1.25)) {
        rebuild_list();
        rebuilt = true;
      }
      std::string reason = solve_increment(du, t_new - t);
      if (reason.empty() && !rebuilt && expires(du, 1.0)) {
        // Candidates may be missing: rebuild the list at the committed positions and solve again
        // (an increment moves no grain more than the path tolerance, a quarter of the skin).
        rebuild_list();
        ++stats.rejected;
        note(at_time(t_new) + ": the neighbour list expired within the increment (rebuilt at the committed state)");
        rebuilt = true;
        continue;
      }
      if (reason.empty() && rebuilt && expires(du, 1.0))
        reason = "the neighbour list expired again after a rebuild (increment beyond half the skin)";
      rebuilt = false;
      if (!reason.empty()) {
        ++stats.rejected;
        std::ostringstream length;
        length.precision(6);
        length << t_new - t;
        note(at_time(t_new) + ", increment " + length.str() + " s: " + reason);
        // Halve the increment that failed (h itself may exceed it: the call's target cut it).
        h = std::min(h, t_new - t);
        if (zero_length || h * 0.5 < opt.min_increment) {
          result.status = AdvanceResult::Status::equilibrium_lost;
          result.reason = at_time(t_new) + ": " + reason + (zero_length ? "" : " at the smallest increment");
          break;
        }
        h *= 0.5;
        continue;
      }
      if (!definite(du)) {
        const std::string why = at_time(t_new) + ": the tangent stiffness is not positive definite (Hill's condition)";
        note(why);
        ++stats.definiteness_failures;
        if (opt.definiteness_ends_advance) {
          result.status = AdvanceResult::Status::equilibrium_lost;
          result.reason = why;
          break;
        }
      }
      commit(du, c, t_new - t);
      ++stats.increments;
      const double taken = t_new - t;
      if (taken > 0.0) {
        stats.smallest_increment = stats.smallest_increment > 0.0 ? std::min(stats.smallest_increment, taken) : taken;
        stats.largest_increment = std::max(stats.largest_increment, taken);
        last_du = du;
        last_h = taken;
        predict_ok = true;
      }
      t = t_new;
      committed_time = t;
      first = false;
      if (!zero_length) {
        // Grow after easy solves: the most iterations one round of this increment took.
        h = std::min(opt.max_increment, h * (last_iterations_ <= opt.easy_iterations ? opt.growth : 1.0));
      }
    }
    if (!zero_length) next_h = h;  // the next advance starts at the size reached
    result.t = t;
    stats.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }
};

QuasiStaticSolver::QuasiStaticSolver(GranularModel& model, const QuasiStaticOptions& options, double t0)
    : impl_(std::make_unique<Impl>(model, options, t0)) {
  impl_->setup();
}
QuasiStaticSolver::~QuasiStaticSolver() = default;

AdvanceResult QuasiStaticSolver::advance(double t_target, const std::function<Controls(double)>& controls) {
  return impl_->run(t_target, controls, false);
}
void QuasiStaticSolver::new_segment() { impl_->predict_ok = false; }
void QuasiStaticSolver::water_changed() {
  impl_->build_history();
  impl_->build_pattern();
}
AdvanceResult QuasiStaticSolver::equilibrate(const Controls& controls) {
  return impl_->run(impl_->t, [&](double) { return controls; }, true);
}
double QuasiStaticSolver::time() const { return impl_->t; }
const QuasiStaticStats& QuasiStaticSolver::stats() const { return impl_->stats; }
const QuasiStaticOptions& QuasiStaticSolver::options() const { return impl_->opt; }
double QuasiStaticSolver::force_scale() const { return impl_->fscale; }
double QuasiStaticSolver::residual_norm() const {
  Impl& s = *impl_;
  s.set_load(s.committed_controls, s.committed_time);
  std::vector<double> zero(s.last_du.size(), 0.0);
  return s.true_residual(zero);
}
const std::vector<double>& QuasiStaticSolver::last_increment() const { return impl_->last_du; }

std::vector<double> QuasiStaticSolver::residual(const std::vector<double>& du, const Controls& controls) {
  Impl& s = *impl_;
  if (static_cast<int>(du.size()) != s.size()) throw std::invalid_argument("QuasiStaticSolver::residual: wrong size");
  s.set_load(controls, s.t);
  std::vector<double> f(du.size());
  s.forces(du.data(), f.data());
  return f;
}

std::vector<double> QuasiStaticSolver::dense_jacobian(const std::vector<double>& du, const Controls& controls) {
  Impl& s = *impl_;
  const int n = s.size();
  if (static_cast<int>(du.size()) != n) throw std::invalid_argument("QuasiStaticSolver::dense_jacobian: wrong size");
  s.set_load(controls, s.t);
  s.prox_on = false;
  std::vector<double> values(static_cast<std::size_t>(s.pat.nonzeros()));
  s.jacobian(du.data(), values.data());
  std::vector<double> dense(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
  for (int r = 0; r < n; ++r)
    for (std::int64_t e = s.pat.row_start[static_cast<std::size_t>(r)]; e < s.pat.row_start[static_cast<std::size_t>(r) + 1]; ++e)
      dense[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(s.pat.columns[static_cast<std::size_t>(e)])] =
          values[static_cast<std::size_t>(e)];
  return dense;
}

double QuasiStaticSolver::jacobian_error(const std::vector<double>& du, const Controls& controls, double relative_step) {
  Impl& s = *impl_;
  const int n = s.size();
  if (static_cast<int>(du.size()) != n) throw std::invalid_argument("QuasiStaticSolver::jacobian_error: wrong size");
  s.set_load(controls, s.t);
  s.prox_on = false;
  // The Jacobian is that of F itself: the free sample's rigid-mode balance is left out of it.
  const bool free_sample = s.free_sample;
  s.free_sample = false;
  std::vector<double> values(static_cast<std::size_t>(s.pat.nonzeros()));
  s.jacobian(du.data(), values.data());
  std::vector<double> fd(values.size(), 0.0), up = du, fp(du.size()), fm(du.size());
  for (int c = 0; c < n; ++c) {
    const double h = relative_step * s.scale_u[static_cast<std::size_t>(c)];
    up[static_cast<std::size_t>(c)] = du[static_cast<std::size_t>(c)] + h;
    s.residual(up.data(), fp.data());
    up[static_cast<std::size_t>(c)] = du[static_cast<std::size_t>(c)] - h;
    s.residual(up.data(), fm.data());
    up[static_cast<std::size_t>(c)] = du[static_cast<std::size_t>(c)];
    for (int r = 0; r < n; ++r) {
      const double v = (fp[static_cast<std::size_t>(r)] - fm[static_cast<std::size_t>(r)]) / (2.0 * h);
      const std::int64_t at = s.pat.find(r, c);
      if (at >= 0) fd[static_cast<std::size_t>(at)] = v;
      else if (v != 0.0) {
        s.free_sample = free_sample;
        return std::numeric_limits<double>::infinity();  // a coupling outside the pattern
      }
    }
  }
  s.free_sample = free_sample;
  double worst = 0.0;
  for (int r = 0; r < n; ++r) {
    double row_max = 0.0, err = 0.0;
    for (std::int64_t e = s.pat.row_start[static_cast<std::size_t>(r)]; e < s.pat.row_start[static_cast<std::size_t>(r) + 1]; ++e) {
      // Compare in scaled units (entry times its column's scale over its row's).
      const double w = s.scale_u[static_cast<std::size_t>(s.pat.columns[static_cast<std::size_t>(e)])] / s.scale_f[static_cast<std::size_t>(r)];
      row_max = std::max(row_max, std::fabs(values[static_cast<std::size_t>(e)]) * w);
      err = std::max(err, std::fabs(values[static_cast<std::size_t>(e)] - fd[static_cast<std::size_t>(e)]) * w);
    }
    if (row_max > 0.0) worst = std::max(worst, err / row_max);
  }
  return worst;
}

bool uses_umfpack(NewtonOptions::LinearSolver choice, int grains) { return wetgrain::uses_umfpack(choice, 3 * grains); }

}  // namespace wetgrain::quasistatic
