// The one place where scene-file keys are declared (docs/develop/architecture.md, rule 7): kind,
// unit, default, range and doc of each, the check every value passes, the nearest-key suggestion
// for typos, and the Markdown of docs/scene_keys.md. Adding a key here documents it everywhere.
#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <utility>

#include "wetgrain/io/scene_file.hpp"

namespace wetgrain {

using units::Dimension;

namespace {

// Declares one key fluently, so each table row reads like its documentation.
class Declare {
 public:
  Declare(const char* name, SceneKey::Kind kind, Dimension dimension = Dimension::dimensionless) {
    key_.name = name;
    key_.kind = kind;
    key_.dimension = dimension;
  }
  Declare& defaults(const char* value) {
    key_.default_value = value;
    return *this;
  }
  // The default is a word the caller resolves ("material"); the word is then accepted as a value.
  Declare& defaults_to_symbol(const char* symbol) {
    key_.symbol = symbol;
    key_.default_value = symbol;
    return *this;
  }
  Declare& required() {
    key_.required = true;
    return *this;
  }
  Declare& repeatable() {
    key_.repeatable = true;
    return *this;
  }
  Declare& choices(std::vector<std::string> choices) {
    key_.choices = std::move(choices);
    return *this;
  }
  Declare& at_least(const char* text) { return bound(key_.min, text, false); }
  Declare& above(const char* text) { return bound(key_.min, text, true); }
  Declare& at_most(const char* text) { return bound(key_.max, text, false); }
  Declare& below(const char* text) { return bound(key_.max, text, true); }
  Declare& doc(const char* text) {
    key_.doc = text;
    return *this;
  }
  operator SceneKey() const { return key_; }

 private:
  Declare& bound(std::optional<SceneBound>& slot, const char* text, bool exclusive) {
    slot = SceneBound{units::parse_quantity(text, key_.dimension), exclusive, text};
    return *this;
  }
  SceneKey key_;
};

using Kind = SceneKey::Kind;

std::vector<SceneKey> declare_keys() {
  return {
      Declare("title", Kind::text).defaults("").doc("Free text naming the experiment, copied into the outputs."),
      Declare("sample", Kind::text).required().doc(
          "Sample file to start from (point A); a relative path is relative to this scene file's directory."),
      Declare("material", Kind::choice).required().choices({"stiff", "soft"}).doc(
          "Grain parameters of Table III: stiff (tests 6.1-6.2) or soft (6.3-6.6)."),
      Declare("integrator", Kind::choice).defaults("explicit").choices({"explicit", "cvode", "ida", "quasistatic"}).doc(
          "explicit: the paper's central differences at a fixed step; cvode: implicit BDF with events; ida: the "
          "inertia-free DAE by IDA (force and moment balance algebraic, with the dashpots; positions, contact history and "
          "water differential; the cvode.* keys apply); quasistatic: "
          "the path as a sequence of equilibria (KINSOL and KLU), with dynamic episodes where equilibrium is lost "
          "(water.mode dry, uniform or liquid)."),

      Declare("water.mode", Kind::choice).defaults("uniform").choices({"dry", "uniform", "liquid", "full"}).doc(
          "dry: no water; uniform: menisci held at the path's suction, no water state; "
          "liquid: film transfer only; full: vapour, air and liquid transfer (docs/theory/model.md §3)."),
      Declare("water.contact_angle", Kind::quantity, Dimension::angle).defaults("0").at_least("0").below("90deg").doc(
          "Contact angle of water on the grains, theta_c of every meniscus (docs/theory/capillary_bridge.md, Geometry)."),
      Declare("water.saturation_suction", Kind::quantity, Dimension::pressure).defaults("1kPa").at_least("0").doc(
          "s_sat: a pore floods when the suction of its menisci falls to this value (docs/theory/water_laws.md §10)."),

      Declare("contact.friction", Kind::quantity).defaults_to_symbol("material").at_least("0").doc(
          "Coulomb coefficient mu, T <= mu N (eq 15); the initial value of the path's control mu."),
      Declare("contact.normal_stiffness", Kind::quantity, Dimension::stiffness).defaults_to_symbol("material").above("0").doc(
          "K_N, normal spring on virgin loading (eq 16)."),
      Declare("contact.unloading_stiffness", Kind::quantity, Dimension::stiffness).defaults_to_symbol("material").above("0").doc(
          "K_D, normal spring on unloading and reloading; at least K_N."),
      Declare("contact.tangential_stiffness", Kind::quantity, Dimension::stiffness).defaults_to_symbol("material").above("0").doc(
          "K_S, tangential spring (eq 15)."),
      Declare("contact.normal_damping", Kind::quantity, Dimension::viscosity).defaults_to_symbol("material").at_least("0").doc(
          "eta_N, normal dashpot of a contact."),
      Declare("contact.tangential_damping", Kind::quantity, Dimension::viscosity).defaults_to_symbol("material").at_least("0").doc(
          "eta_S, tangential dashpot of a contact."),
      Declare("contact.global_damping", Kind::quantity, Dimension::viscosity).defaults_to_symbol("material").at_least("0").doc(
          "eta_GL, global viscous damping of each grain's velocity."),
      Declare("contact.global_rotational_damping", Kind::quantity).defaults_to_symbol("material").at_least("0").doc(
          "eta_Gtheta in N m s (a plain number), global viscous damping of each grain's spin; material: by "
          "contact.rotational_damping."),
      Declare("contact.rotational_damping", Kind::choice).defaults("same_rate").choices({"same_rate", "printed"}).doc(
          "Where eta_Gtheta comes from when contact.global_rotational_damping = material. same_rate: (2/5) R^2 eta_GL "
          "with R = 20 um, the damping rate of translation (1.25e-15 N m s soft, 3.1e-14 stiff); printed: Table III "
          "as printed (9.40e-12 soft, 2.35e-10 stiff), which damps spin 7 500 times faster and freezes rolling "
          "(docs/develop/decisions.md)."),
      Declare("contact.density", Kind::quantity, Dimension::density).defaults("2650kg/m3").above("0").doc(
          "Solid density of the grains (quartz; docs/theory/mechanics.md, Grains)."),

      Declare("boundary.thickness", Kind::quantity, Dimension::length).defaults_to_symbol("mean_diameter").above("0").doc(
          "Out-of-plane thickness t turning boundary stresses into forces, F = sigma n L t (docs/theory/mechanics.md, The boundary and the applied stress)."),

      Declare("explicit.time_step", Kind::quantity, Dimension::time).defaults_to_symbol("material").above("0").doc(
          "Mechanical step of the explicit scheme; material: the step measured stable and converged with rolling free, "
          "2.5e-9 s stiff, 5e-8 s soft (the paper's 5e-9 s and 1.25e-7 s chatter then; docs/develop/decisions.md)."),
      Declare("explicit.allow_unstable", Kind::boolean).defaults("false").doc(
          "The critical step is a conservative estimate: above it, a warning; above ten times it, an error unless true."),
      Declare("explicit.flow_time_step", Kind::quantity, Dimension::time).defaults("5e-7s").above("0").doc(
          "Step of the explicit water-transfer relaxation (the paper's 5e-7 s)."),
      Declare("explicit.density_scaling", Kind::quantity).defaults("1").at_least("1").doc(
          "Density scaling f: every grain's inertia times f in the explicit update (forces and equilibria unchanged); the critical step grows by sqrt(f). Quasi-static paths only."),
      Declare("explicit.local_damping", Kind::quantity).defaults("0").at_least("0").below("1").doc(
          "Cundall's local non-viscous damping alpha: each force and torque component reduced by alpha |F| against the grain's velocity; an oscillator keeps (1 - alpha)/(1 + alpha) of its energy per half cycle."),

      Declare("cvode.rtol", Kind::quantity).defaults("1e-6").above("0").below("1").doc(
          "CVODE relative tolerance."),
      Declare("cvode.atol_position", Kind::quantity, Dimension::length).defaults("1e-12m").above("0").doc(
          "CVODE absolute tolerance on grain positions."),
      Declare("cvode.max_step", Kind::quantity, Dimension::time).defaults("0").at_least("0").doc(
          "Largest step CVODE may take; 0: unlimited."),
      Declare("cvode.restart_step_fraction", Kind::quantity).defaults("0").at_least("0").at_most("1").doc(
          "After an event CVODE restarts with this fraction of its previous step; 0: CVODE's own initial-step estimate."),
      Declare("cvode.ida_restart_step_fraction", Kind::quantity).defaults("0.5").at_least("0").at_most("1").doc(
          "integrator = ida: after an event IDA restarts with this fraction of its previous step; 0: IDA's own first step "
          "(a thousandth of the interval to the next output, which knows nothing of the solution: 1.5 times the wall time "
          "on a window of test 6.1, measured)."),
      Declare("cvode.friction_relaxation_time", Kind::quantity, Dimension::time).defaults("0").at_least("0").doc(
          "0: stick and slip are modes switched by events (the model). > 0: regularised friction, the tangential spring's "
          "excess over mu N relaxing back in this time, with no stick/slip events (an option to compare, not the model)."),
      Declare("cvode.normal_branch", Kind::choice).defaults("auto").choices({"auto", "events", "error_control"}).doc(
          "The normal law's loading/unloading switch (CVODE and IDA): a mode changed by root-found events, or read from "
          "the state (delta < delta_max) with its kink left to the error control. auto: with CVODE events below 1 000 "
          "grains and error_control from 1 000 (every contact's switch an event and a restart costs N^2.5 per simulated "
          "second: hours at 10 000 grains; docs/benchmarks.md, \"Session 15\"); with IDA events at every size (its "
          "Newton iteration on the algebraic force balance fails at the kink: 3.5 times the CPU at 1 000 grains)."),
      Declare("cvode.linear_solver", Kind::choice).defaults("auto").choices({"auto", "klu", "umfpack"}).doc(
          "The sparse LU of CVODE's and IDA's Newton matrix (its Schur complement on the velocities and the water): "
          "klu (left-looking, the faster on the paper's 592 grains), umfpack (multifrontal, dense fronts through "
          "BLAS: 1.9 times faster at 3 000 grains, 3.5 times at 10 000), or auto: umfpack above 1 000 grains, else klu "
          "(docs/benchmarks.md, \"Session 16\")."),
      Declare("cvode.water_jacobian", Kind::choice).defaults("exact").choices({"exact", "volumes"}).doc(
          "Liquid water: the Newton matrix keeps all the film flow's derivatives (exact), or only those with "
          "respect to the meniscus volumes (volumes: less KLU fill; the same solution, a modified Newton iteration)."),
      Declare("cvode.setup_gamma_change", Kind::quantity).defaults("0.3").above("0").doc(
          "CVODE sets the Newton matrix up again (a KLU factorisation) when h x beta has changed by more than this "
          "fraction since the last setup (CVodeSetDeltaGammaMaxLSetup; 0.3 is CVODE's default)."),
      Declare("cvode.refine_solves", Kind::choice).defaults("auto").choices({"auto", "true", "false"}).doc(
          "One step of iterative refinement after each Newton solve (a residual on the whole matrix and a second "
          "solve), so that the solve's rounding does not break the water and air balances; auto: in the liquid "
          "and full water modes, which have them."),
      Declare("cvode.max_order", Kind::integer).defaults("5").at_least("1").at_most("5").doc(
          "The largest BDF order CVODE may use (1 to 5; orders 1 and 2 are A-stable, 3 to 5 are not: with lightly "
          "damped oscillations, such as free spins, they can amplify what their error test accepts)."),
      Declare("cvode.stability_limit_detection", Kind::boolean).defaults("false").doc(
          "CVODE's BDF stability limit detection (CVodeSetStabLimDet): lowers the order where it detects that the "
          "steps are at the stability limit of orders 3 to 5 (eigenvalues near the imaginary axis)."),
      Declare("cvode.restart_after_switches", Kind::boolean).defaults("true").doc(
          "true: CVODE re-initialises after every event. false: after events that only switch friction (stick/slip) "
          "or the normal law's branch, the modes switch and CVODE carries on with its history (an option to compare)."),
      Declare("cvode.pore_refresh_distance", Kind::quantity, Dimension::length).defaults("0m").at_least("0").doc(
          "water.mode = full: the pores' gas volumes, areas and centroids (fixed between events) are refreshed when "
          "some grain has moved this far, or a meniscus's water changed by cvode.pore_refresh_water_fraction, since "
          "the last refresh; 0: 1 % of the mean radius."),
      Declare("cvode.pore_refresh_water_fraction", Kind::quantity).defaults("0.1").above("0").doc(
          "water.mode = full: the change of a meniscus's water, as a fraction of it, that refreshes the pore geometry."),

      Declare("quasistatic.dynamics", Kind::choice).defaults("explicit").choices({"explicit", "cvode"}).doc(
          "integrator = quasistatic: the integrator of a dynamic episode, where equilibrium is lost (the explicit "
          "scheme at explicit.time_step, or CVODE with the cvode.* keys)."),
      Declare("quasistatic.residual_tolerance", Kind::quantity).defaults("1e-9").above("0").below("1").doc(
          "Equilibrium: every grain's unbalanced force below this times the force scale (p t dbar, or the mean "
          "contact force if larger), its moment below it times the force scale times its radius."),
      Declare("quasistatic.initial_increment", Kind::quantity, Dimension::time).defaults("1e-7s").above("0").doc(
          "The first increment of path time; increments double after easy Newton solves and halve after failures."),
      Declare("quasistatic.min_increment", Kind::quantity, Dimension::time).defaults("1e-12s").above("0").doc(
          "Below this increment equilibrium is lost (a limit point): the state goes to the dynamic integrator."),
      Declare("quasistatic.max_increment", Kind::quantity, Dimension::time).defaults("0s").at_least("0").doc(
          "The largest increment of path time; 0: 1 ms (the output rows bound it too)."),
      Declare("quasistatic.max_displacement", Kind::quantity, Dimension::length).defaults("0m").at_least("0").doc(
          "Path tolerance: an increment that moves a grain further is halved; 0: a quarter of the neighbour list's skin."),
      Declare("quasistatic.drag", Kind::boolean).defaults("true").doc(
          "true: overdamped increments, F(du) = D du / h with D the global damping (eta_GL, eta_Gtheta): a mechanism "
          "the load drives creeps at the global damping's rate, as in the dynamics, and a hold ends when the residual "
          "meets quasistatic.residual_tolerance; false: every increment an exact equilibrium F(du) = 0, where a "
          "mechanism is a loss of equilibrium (a dynamic episode)."),
      Declare("quasistatic.max_iterations", Kind::integer).defaults("10").at_least("1").at_most("1000").doc(
          "Newton iterations per solve (KINSOL); a solve that needs more fails and its increment is halved."),
      Declare("quasistatic.jacobian_refresh", Kind::integer).defaults("1").at_least("1").at_most("100").doc(
          "Newton iterations between Jacobian evaluations and KLU factorisations: 1 is the exact Newton method, more "
          "a modified Newton method (KINSOL's msbset)."),
      Declare("quasistatic.linear_solver", Kind::choice).defaults("auto").choices({"auto", "klu", "umfpack"}).doc(
          "The sparse LU of the Newton matrix: klu (the faster on the paper's 592 grains), umfpack (multifrontal, "
          "dense fronts through BLAS: the faster from about 1 000 grains), or auto: umfpack above 1 000 grains "
          "(3 000 unknowns), else klu (docs/benchmarks.md, \"Session 12\")."),
      Declare("quasistatic.ordering", Kind::choice).defaults("amd").choices({"amd", "colamd"}).doc(
          "KLU's fill-reducing ordering of the Newton matrix: amd, or colamd (SUNDIALS' default, which orders for "
          "A^T A: more fill here, docs/benchmarks.md, \"Session 12\")."),
      Declare("quasistatic.line_search", Kind::boolean).defaults("true").doc(
          "KINSOL's line search on each Newton step (false: full steps, one residual evaluation per iteration)."),
      Declare("quasistatic.floppy", Kind::choice).defaults("proximal").choices({"proximal", "fixed", "none"}).doc(
          "Floppy modes (rattlers, free spins): proximal rounds down to equilibrium (pseudo-transient continuation), "
          "one fixed stiffness-proportional term left in the answer, or none (a singular Newton matrix)."),
      Declare("quasistatic.hill_test", Kind::choice).defaults("count").choices({"off", "count", "handover"}).doc(
          "Hill's test (the symmetric tangent stiffness positive definite, done up to 600 unknowns): off, counted in "
          "stats.json, or a hand-over to the dynamics where it fails (friction's non-symmetric tangent can fail it "
          "in a stable state)."),
      Declare("quasistatic.water", Kind::choice).defaults("cvode").choices({"cvode", "flow_step"}).doc(
          "integrator = quasistatic with water.mode = liquid (water staggered with the mechanics): over each increment "
          "the water moves with the grains held, by CVODE (BDF and KLU on the water's own equations and events, "
          "increments sized by quasistatic.water_change) or by the paper's explicit flow scheme (one "
          "explicit.flow_time_step per increment); then the grains go to equilibrium at the new meniscus water."),
      Declare("quasistatic.water_change", Kind::quantity).defaults("0.2").above("0").at_most("1").doc(
          "quasistatic.water = cvode: the largest relative change of a meniscus's water an increment aims at; the "
          "next increment grows (at most twice) or shrinks by the measured change against this."),
      Declare("quasistatic.return_check_interval", Kind::quantity, Dimension::time).defaults("1us").above("0").doc(
          "A dynamic episode checks the equilibrium criterion ([equilibrium] thresholds) this often in path time, "
          "and where it holds tries the equilibrium solve that ends the episode."),

      Declare("equilibrium.kinetic_energy", Kind::quantity).defaults("1e-16").above("0").doc(
          "Equilibrium needs the total kinetic energy below this, in J (a plain number)."),
      Declare("equilibrium.unbalanced_force", Kind::quantity).defaults("1e-3").above("0").below("1").doc(
          "Equilibrium also needs the largest unbalanced force on a grain over the mean contact force below this."),
      Declare("equilibrium.porosity_rate", Kind::quantity).defaults("0.05").above("0").doc(
          "Equilibrium also needs the porosity to change more slowly than this, per second (a plain number; "
          "0.05/s is 5e-5 per ms), over the last equilibrium.creep_window of the hold: a heavily damped creep has "
          "almost no kinetic energy."),
      Declare("equilibrium.creep_window", Kind::quantity, Dimension::time).defaults("100us").above("0").doc(
          "The window of the creep test: the porosity change over the last this-much of a hold (measured at output "
          "rows) is compared with equilibrium.porosity_rate times the window."),

      Declare("equilibrium.suction_spread", Kind::quantity).defaults("0").at_least("0").doc(
          "water.mode = liquid or full: equilibrium also needs every unsubmerged meniscus's suction within this "
          "fraction of the boundary's (of s_sat where the boundary's is lower: the timeseries column suction_spread); "
          "0: not part of the criterion."),

      Declare("output.interval", Kind::quantity, Dimension::time).defaults("1e-5s").above("0").doc(
          "Time between rows of the time-series output."),
      Declare("output.snapshot_interval", Kind::quantity, Dimension::time).defaults("0").at_least("0").doc(
          "Time between full snapshots; 0: only at the path's breakpoints."),
      Declare("output.checkpoint_interval", Kind::quantity, Dimension::time).defaults("0").at_least("0").doc(
          "Simulated time between checkpoints (checkpoint.wgc, for wetgrain run --resume DIR), taken at output rows; "
          "0: only when SIGINT or SIGTERM stops the run. With CVODE every checkpoint re-initialises the integrator."),
      Declare("output.force_threshold", Kind::quantity).defaults("0.15").at_least("0").below("1").doc(
          "Force-chain pictures leave out forces below this fraction of the largest (Figure 10)."),

      Declare("path.initial_p", Kind::quantity, Dimension::pressure).defaults("2kPa").at_least("0").doc(
          "Net mean stress p at t = 0 (point A: 2 kPa)."),
      Declare("path.initial_phi_mob", Kind::quantity, Dimension::angle).defaults("0").above("-90deg").below("90deg").doc(
          "Mobilised friction angle at t = 0, sin phi = (sigma1 - sigma2)/(sigma1 + sigma2) (eq 19)."),
      Declare("path.initial_suction", Kind::quantity, Dimension::pressure).defaults("90kPa").at_least("0").doc(
          "Suction at the sample boundary at t = 0 (point A: 90 kPa)."),
      Declare("path.segment", Kind::path_segment).required().repeatable().doc(
          "One segment of the loading path, in order; at least one (see Loading-path segments below)."),
  };
}

// Optimal string alignment distance: Levenshtein plus adjacent transpositions, so that the
// commonest typo ("moed" for "mode") costs 1.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::string leaf(const std::string& name) {
  const std::size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(dot + 1);
}

std::string section(const std::string& name) {
  const std::size_t dot = name.find('.');
  return dot == std::string::npos ? "" : name.substr(0, dot);
}

std::string join(const std::vector<std::string>& items, const std::string& separator,
                 const std::string& quote = "") {
  std::string out;
  for (const std::string& item : items) {
    if (!out.empty()) out += separator;
    out += quote + item + quote;
  }
  return out;
}

// "in [0, 90deg)", "> 0", ">= 0", or "" for an unbounded key.
std::string range_text(const SceneKey& key) {
  if (key.min && key.max) {
    return "in " + std::string(key.min->exclusive ? "(" : "[") + key.min->text + ", " + key.max->text +
           (key.max->exclusive ? ")" : "]");
  }
  if (key.min) return (key.min->exclusive ? "> " : ">= ") + key.min->text;
  if (key.max) return (key.max->exclusive ? "< " : "<= ") + key.max->text;
  return "";
}

bool in_range(const SceneKey& key, double value) {
  if (key.min && (key.min->exclusive ? !(value > key.min->value) : !(value >= key.min->value))) return false;
  if (key.max && (key.max->exclusive ? !(value < key.max->value) : !(value <= key.max->value))) return false;
  return true;
}

const std::vector<std::string>& boolean_words(bool value) {
  static const std::vector<std::string> yes{"true", "yes", "on", "1"};
  static const std::vector<std::string> no{"false", "no", "off", "0"};
  return value ? yes : no;
}

bool is_one_of(const std::string& value, const std::vector<std::string>& words) {
  return std::find(words.begin(), words.end(), value) != words.end();
}

std::string symbol_alternative(const SceneKey& key) {
  return key.symbol.empty() ? "" : ", or '" + key.symbol + "'";
}

}  // namespace

const std::vector<SceneKey>& scene_keys() {
  static const std::vector<SceneKey> keys = declare_keys();
  return keys;
}

const SceneKey* find_scene_key(const std::string& name) {
  for (const SceneKey& key : scene_keys()) {
    if (key.name == name) return &key;
  }
  return nullptr;
}

namespace {

// The candidate nearest to `word` within a tolerance that grows with its length, or "".
std::string closest_of(const std::string& word, const std::vector<std::string>& candidates,
                       const std::string& leaf_of_word) {
  std::string best;
  std::size_t best_score = std::string::npos;
  for (const std::string& candidate : candidates) {
    std::size_t score = edit_distance(word, candidate);
    if (!leaf_of_word.empty() && leaf_of_word == leaf(candidate)) score = std::min<std::size_t>(score, 1);
    if (score < best_score) {
      best_score = score;
      best = candidate;
    }
  }
  const std::size_t tolerance = std::max<std::size_t>(2, word.size() / 4);
  return best_score <= tolerance ? best : "";
}

}  // namespace

std::vector<std::string> scene_sections() {
  std::vector<std::string> sections;
  for (const SceneKey& key : scene_keys()) {
    const std::string name = section(key.name);
    if (!name.empty() && std::find(sections.begin(), sections.end(), name) == sections.end()) {
      sections.push_back(name);
    }
  }
  return sections;
}

std::string closest_scene_section(const std::string& name) { return closest_of(name, scene_sections(), ""); }

std::string closest_scene_key(const std::string& name) {
  // A key whose last part matches exactly is the likeliest intent: a key under the wrong section
  // ("explicit.rtol"), or a top-level key written after a [section] ("water.title").
  std::vector<std::string> names;
  for (const SceneKey& key : scene_keys()) names.push_back(key.name);
  return closest_of(name, names, leaf(name));
}

std::string check_scene_value(const SceneKey& key, const std::string& value) {
  switch (key.kind) {
    case Kind::quantity: {
      if (!key.symbol.empty() && value == key.symbol) return "";
      // units.hpp files Pa.s (dynamic viscosity) and N.s/m (force per velocity) under one
      // Dimension; a dashpot constant is only the latter, and Pa.s there is a slip of dimension.
      if (key.dimension == Dimension::viscosity && value.size() >= 4 &&
          value.compare(value.size() - 4, 4, "Pa.s") == 0) {
        return "'" + value + "' is a dynamic viscosity, but a dashpot constant is a force per velocity; "
               "expected N.s/m" + symbol_alternative(key);
      }
      double number = 0.0;
      try {
        number = units::parse_quantity(value, key.dimension);
      } catch (const units::UnitError& e) {
        return e.what() + symbol_alternative(key);
      }
      if (!in_range(key, number)) return "out of range; expected a value " + range_text(key) + symbol_alternative(key);
      return "";
    }
    case Kind::integer: {
      const char* begin = value.c_str();
      char* end = nullptr;
      const long number = std::strtol(begin, &end, 10);
      if (value.empty() || end == begin || *end != '\0') return "not an integer; expected a whole number";
      if (!in_range(key, static_cast<double>(number))) return "out of range; expected an integer " + range_text(key);
      return "";
    }
    case Kind::boolean:
      if (is_one_of(value, boolean_words(true)) || is_one_of(value, boolean_words(false))) return "";
      return "expected true or false (or yes/no, on/off, 1/0)";
    case Kind::choice:
      if (is_one_of(value, key.choices)) return "";
      return "expected one of " + join(key.choices, ", ");
    case Kind::text:
      if (key.required && value.empty()) return "empty; expected " + key.doc;
      return "";
    case Kind::path_segment:
      try {
        LoadingPath::check_segment(value);
      } catch (const LoadingPathError& e) {
        return e.detail();
      }
      return "";
  }
  return "";
}

std::string scene_keys_help() {
  std::string out =
      "# Scene-file keys\n\n"
      "<!-- Generated from the key table in src/io/scene_keys.cpp by scene_keys_help(), the text of\n"
      "     `wetgrain run --help-keys`; a unit test fails when this file differs. Do not edit. -->\n\n"
      "A scene file (`models/*.ini`) is one experiment. It is INI text: `key = value` lines; a\n"
      "`[section]` line prefixes the keys after it, so `[water]` then `mode = dry` sets `water.mode`;\n"
      "top-level keys come before the first section; `#` starts a comment, so no value can contain\n"
      "it. Quantities are numbers with an optional unit (`2kPa`, `20um`, `5ms`, `10deg`, `2650kg/m3`,\n"
      "`1e-3N.s/m`); a bare number is SI. Only `path.segment` may be given more than once.\n\n"
      "Unknown keys, missing required keys, bad units, out-of-range values, bad choices and repeated\n"
      "keys are errors; the message names the file, line, key, value and what was expected.\n"
      "`wetgrain run SCENE --set key=value` overrides a key after the file is read, checked the same\n"
      "way; the first `--set path.segment=...` replaces the file's path and later ones append.\n"
      "A default of `material` is taken from the material's row of Table III\n"
      "(docs/theory/mechanics.md, Table III), and `mean_diameter` is the sample's mean grain\n"
      "diameter; either word may also be written as the value.\n\n"
      "Numbers are decimal only: hexadecimal floats (`0x1p-1`), `inf` and `nan` are refused, as are\n"
      "control characters (a NUL, an escape) anywhere in the file or in a `--set` value. A scene file\n"
      "is at most 1 MiB and a sample file at most 256 MiB; a device, a pipe or a directory is refused\n"
      "unread.\n\n"
      "**Limits, checked before a run starts** (exit 2): `explicit.time_step`, `explicit.flow_time_step`\n"
      "and a non-zero `cvode.max_step` at least 1e-15 s; at most 1e10 explicit steps (or CVODE steps\n"
      "forced by `cvode.max_step`) over the path, 1e7 rows (`output.interval`), 1e5 snapshots\n"
      "(`output.snapshot_interval`) and 1e3 s of simulated time; `explicit.time_step` at most ten times\n"
      "the estimated critical step unless `explicit.allow_unstable = true`.\n\n"
      "**Sample files** (`sample`) are checked as a state: ids are the integers 0..N-1 in order, every\n"
      "line has exactly its columns (8 for a grain, 5 for a contact), N >= 2, radii lie in\n"
      "[1e-9, 0.1] m, no two grains coincide or overlap by as much as the smaller radius, a contact row\n"
      "joins touching grains (a gap up to 1e-3 of the smaller radius) unless it only carries a\n"
      "meniscus (then a gap below the smaller radius), and `max_overlap` lies in [0, smaller radius).\n";
  std::string current_section = "-";
  for (const SceneKey& key : scene_keys()) {
    const std::string key_section = section(key.name);
    if (key_section != current_section) {
      current_section = key_section;
      out += "\n## " + (key_section.empty() ? std::string("Top level") : "[" + key_section + "]") + "\n\n";
      out += "| key | value | default | allowed | meaning |\n|---|---|---|---|---|\n";
    }
    std::string value_kind;
    std::string allowed = range_text(key);
    switch (key.kind) {
      case Kind::quantity:
        if (key.dimension == Dimension::dimensionless) {
          value_kind = "number";
        } else if (key.dimension == Dimension::viscosity) {
          value_kind = "damping (N.s/m)";  // not Pa.s; see check_scene_value
        } else {
          value_kind = units::dimension_name(key.dimension) + " (" + units::accepted_suffixes(key.dimension) + ")";
        }
        break;
      case Kind::integer: value_kind = "integer"; break;
      case Kind::boolean:
        value_kind = "boolean";
        allowed = "true, false";
        break;
      case Kind::choice:
        value_kind = "choice";
        allowed = join(key.choices, ", ", "`");
        break;
      case Kind::text: value_kind = "text"; break;
      case Kind::path_segment: value_kind = "segment"; break;
    }
    if (key.repeatable) value_kind += ", repeatable";
    if (!key.symbol.empty()) allowed += (allowed.empty() ? "`" : " or `") + key.symbol + "`";
    const std::string default_text =
        key.required ? (key.repeatable ? "required, at least once" : "required") : key.default_value.empty() ? "(empty)" : "`" + key.default_value + "`";
    out += "| `" + key.name + "` | " + value_kind + " | " + default_text + " | " + allowed + " | " +
           key.doc + " |\n";
  }
  out += "\n## Loading-path segments\n\n" + LoadingPath::syntax_help();
  return out;
}

}  // namespace wetgrain
