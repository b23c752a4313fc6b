// `wetgrain run SCENE.ini`: runs one experiment (a scene file) and writes its outputs.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/geometry/pore_network.hpp"
#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/io/atomic_file.hpp"
#include "wetgrain/io/bounded_read.hpp"
#include "wetgrain/io/checkpoint.hpp"
#include "wetgrain/io/csv_writer.hpp"
#include "wetgrain/io/run_directory.hpp"
#include "wetgrain/io/scene_file.hpp"
#include "wetgrain/io/svg_force_chains.hpp"
#include "wetgrain/io/vtk_writer.hpp"
#include "wetgrain/model/core_porosity.hpp"
#include "wetgrain/model/sample.hpp"
#include "wetgrain/model/state_checks.hpp"
#include "wetgrain/system/mechanics_system.hpp"

namespace po = boost::program_options;

namespace wetgrain::app {

namespace {

using Clock = std::chrono::steady_clock;

// SIGINT and SIGTERM ask the run to stop at the next step (the explicit scheme) or the next
// return of CVODE (an output time or an event): the handler only records the signal.
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void on_stop_signal(int signal_number) { stop_signal = signal_number; }

// Thrown (not a std::exception, so nothing else catches it) where the run notices the signal.
struct Interrupted {
  int signal_number;
  std::string where;  // "t = ... s (step ..., segment k of K)"
};

void add_event_counts(MechanicsEventCounts& sum, const MechanicsEventCounts& e) {
  sum.contact_onsets += e.contact_onsets;
  sum.contact_losses += e.contact_losses;
  sum.unloadings += e.unloadings;
  sum.reloadings += e.reloadings;
  sum.slips += e.slips;
  sum.sticks += e.sticks;
  sum.menisci_formed += e.menisci_formed;
  sum.menisci_ruptured += e.menisci_ruptured;
  sum.neighbour_rebuilds += e.neighbour_rebuilds;
  sum.closest_approaches += e.closest_approaches;
  sum.water_settlements += e.water_settlements;
  sum.pore_changes += e.pore_changes;
  sum.switches_without_restart += e.switches_without_restart;
  sum.worst_event_water_change = std::max(sum.worst_event_water_change, e.worst_event_water_change);
  sum.worst_event_air_change = std::max(sum.worst_event_air_change, e.worst_event_air_change);
}

std::vector<long long> event_count_ints(const MechanicsEventCounts& e) {
  return {e.contact_onsets, e.contact_losses, e.unloadings, e.reloadings, e.slips, e.sticks, e.menisci_formed,
          e.menisci_ruptured, e.neighbour_rebuilds, e.closest_approaches, e.water_settlements, e.pore_changes,
          e.switches_without_restart};
}

void set_event_counts(MechanicsEventCounts& e, const std::vector<long long>& v) {
  if (v.size() != 13) throw io::CheckpointError("checkpoint: cvode.carried_counts: expected 13 counts");
  long* fields[] = {&e.contact_onsets, &e.contact_losses, &e.unloadings, &e.reloadings, &e.slips, &e.sticks,
                    &e.menisci_formed, &e.menisci_ruptured, &e.neighbour_rebuilds, &e.closest_approaches,
                    &e.water_settlements, &e.pore_changes, &e.switches_without_restart};
  for (std::size_t k = 0; k < 13; ++k) *fields[k] = static_cast<long>(v[k]);
}

std::vector<long long> cvode_stats_ints(const CvodeStats& s) {
  return {s.steps, s.rhs_evaluations, s.jacobian_evaluations, s.linear_setups, s.newton_iterations,
          s.newton_convergence_failures, s.error_test_failures, s.root_function_evaluations, s.roots_found,
          s.reinitialisations, s.reallocations, s.switches_without_restart, s.klu_analyses, s.klu_factorisations,
          s.klu_full_factorisations, s.warnings};
}

void set_cvode_stats(CvodeStats& s, const std::vector<long long>& v) {
  if (v.size() != 16) throw io::CheckpointError("checkpoint: cvode.totals: expected 16 counts");
  long* fields[] = {&s.steps, &s.rhs_evaluations, &s.jacobian_evaluations, &s.linear_setups, &s.newton_iterations,
                    &s.newton_convergence_failures, &s.error_test_failures, &s.root_function_evaluations,
                    &s.roots_found, &s.reinitialisations, &s.reallocations, &s.switches_without_restart,
                    &s.klu_analyses, &s.klu_factorisations, &s.klu_full_factorisations, &s.warnings};
  for (std::size_t k = 0; k < 16; ++k) *fields[k] = static_cast<long>(v[k]);
}

// The checkpoint of the run in `dir` (checkpoint.wgc, or the previous one if the newest is
// missing), refused by name when it is not a checkpoint or another version wrote it.
io::CheckpointData read_checkpoint_of(const std::string& dir) {
  if (dir.empty()) throw CliError("--resume '': an empty directory name; expected the directory of an interrupted run");
  std::string path = dir + "/checkpoint.wgc";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 && ::stat((dir + "/checkpoint.previous.wgc").c_str(), &st) == 0) {
    path = dir + "/checkpoint.previous.wgc";
  }
  try {
    io::CheckpointData data =
        io::CheckpointData::parse(io::read_bounded_file(path, std::size_t{1} << 30, "checkpoint"), path);
    const std::string program = data.text("run.program");
    const std::string ours = std::string("wetgrain ") + WETGRAIN_VERSION;
    if (program != ours) {
      throw CliError(path + ": run.program = '" + program + "': written by another version; expected a checkpoint of " + ours);
    }
    return data;
  } catch (const io::InputFileError& e) {
    throw CliError(std::string(e.what()) + " (--resume " + dir + ")");
  } catch (const io::CheckpointError& e) {
    throw CliError(e.what());
  }
}

const char* signal_name(int signal_number) {
  return signal_number == SIGINT ? "SIGINT" : signal_number == SIGTERM ? "SIGTERM" : "a signal";
}

// Floors and ceilings of a run (checked before it starts; docs/scene_keys.md, "Limits").
constexpr double min_time_step = 1e-15;      // [s], explicit.time_step, explicit.flow_time_step, cvode.max_step
constexpr double max_steps = 1e10;           // explicit steps (or CVODE steps forced by cvode.max_step)
constexpr double max_output_rows = 1e7;      // rows of timeseries.csv
constexpr double max_snapshots = 1e5;        // snapshots (5 files each)
constexpr double max_simulated_time = 1e3;   // [s] of path
// A run has diverged when its kinetic energy is above this many times what the start, the
// boundary and the menisci could have supplied (EnergyAudit): 2 leaves room for the energy error
// of a stable step (an elastic impact sits at 1), far below the 10^2.. 10^5 of stable runs' margin.
constexpr double energy_factor = 2.0;


Snapshot make_snapshot(const GranularModel& m, double t, const std::string& label, const Controls& c) {
  Snapshot s;
  s.time = t;
  s.label = label;
  s.applied_p = c.p;
  s.suction = c.suction;
  const Particles& p = m.particles;
  std::vector<char> on_boundary(p.size(), 0);
  for (int g : m.boundary.walk) on_boundary[g] = 1;
  for (std::size_t k = 0; k < p.size(); ++k) {
    SnapshotGrain g;
    g.id = static_cast<int>(k);
    g.position = p.position[k];
    g.radius = p.radius[k];
    g.velocity = p.velocity[k];
    g.angle = p.angle[k];
    g.spin = p.spin[k];
    g.on_boundary = on_boundary[k];
    s.grains.push_back(g);
  }
  for (const Contact& c2 : m.contacts) {
    if (!c2.touching() && !c2.has_meniscus) continue;
    SnapshotContact sc;
    sc.i = c2.i;
    sc.j = c2.j;
    sc.normal = c2.normal;
    sc.gap = c2.gap;
    sc.mechanical_normal = c2.mechanical_normal();
    sc.capillary = c2.capillary_force;
    sc.total_normal = c2.total_normal();
    sc.tangential = -c2.tangential_force;  // on grain j
    sc.in_contact = c2.touching();
    sc.has_meniscus = c2.has_meniscus;
    sc.suction = c2.suction;
    sc.meniscus_volume = c2.meniscus_volume;
    sc.sliding = c2.sliding;
    s.contacts.push_back(sc);
  }
  s.boundary = m.boundary.walk;
  return s;
}

// The pore-size table of the current state: one row per closed pore (write_pore_sizes_csv).
std::string pore_table(const GranularModel& m, const std::string& label) {
  std::vector<std::pair<int, int>> bonds;
  std::vector<double> meniscus_area;
  for (const Contact& c : m.contacts) {
    if (!c.touching() && !c.has_meniscus) continue;
    bonds.emplace_back(c.i, c.j);
    double area = 0.0;
    if (c.has_meniscus && c.suction > 0.0) {
      capillary::PairGeometry g{m.particles.radius[c.i], m.particles.radius[c.j], c.gap,
                                m.settings.contact_angle, m.settings.surface_tension};
      try {
        const capillary::BridgeState b = capillary::toroidal_from_suction(g, c.suction);
        area = meniscus_cross_section_area(g.r1, g.r2, g.gap, b.psi1, b.psi2, b.meridian_radius);
      } catch (const capillary::NoBridge&) {
      }
    }
    meniscus_area.push_back(area);
  }
  const PoreNetwork network = build_pore_network(m.particles.position, m.particles.radius, bonds, meniscus_area);
  std::ostringstream out;
  write_pore_sizes_csv(out, network, {label, std::to_string(network.closed_pore_count()) + " closed pores"});
  return out.str();
}

// One row per meniscus: its distance from the centre of the boundary walk, suction and volume;
// the orientation of the line of its capillary force (the branch from grain i to grain j, an
// angle from the horizontal in [0, pi): the force is a pull along that line, so an angle and its
// opposite are one orientation; Figure 32), the capillary force, and the total normal force
// (mechanical minus capillary; negative where the meniscus wins, the dotted lines of Figure 31),
// and the gap between the solids (negative: touching).
std::string menisci_table(const GranularModel& m, double t, const std::string& label) {
  const Vec2 centre = walk_centre(m.boundary, m.particles.position);
  std::ostringstream out;
  out << "# " << label << "\n# t = " << io::format_round_trip(t) << " s; SI units\n"
      << "i,j,radius,suction,volume,orientation,capillary_force,total_normal,gap\n";
  for (const Contact& c : m.contacts) {
    if (!c.has_meniscus) continue;
    const Vec2 mid = 0.5 * (m.particles.position[c.i] + m.particles.position[c.j]);
    const Vec2 branch = m.particles.position[c.j] - m.particles.position[c.i];
    double orientation = std::atan2(branch.y, branch.x);
    if (orientation < 0.0) orientation += constants::pi;
    if (orientation >= constants::pi) orientation -= constants::pi;
    out << c.i << ',' << c.j << ',' << io::format_round_trip(norm(mid - centre)) << ','
        << io::format_round_trip(c.suction) << ',' << io::format_round_trip(c.meniscus_volume) << ','
        << io::format_round_trip(orientation) << ',' << io::format_round_trip(c.capillary_force) << ','
        << io::format_round_trip(c.total_normal()) << ',' << io::format_round_trip(c.gap) << "\n";
  }
  return out.str();
}



// The creep test of a hold's equilibrium: the porosity has changed by less than rate x window
// over the last `window` of the hold (rows are (t, porosity) at output times, oldest first). False
// while the hold is younger than the window: creep cannot be ruled out yet.
bool creeping_slower_than(const std::vector<std::pair<double, double>>& rows, double t, double window, double rate) {
  if (rows.empty() || rows.front().first > t - window * (1.0 - 1e-9)) return false;
  // The last row at least `window` before t.
  auto before = std::upper_bound(rows.begin(), rows.end(), t - window * (1.0 - 1e-9),
                                 [](double time, const std::pair<double, double>& row) { return time < row.first; });
  --before;
  const double change = std::fabs(rows.back().second - before->second);
  return change < rate * (t - before->first);
}

}  // namespace

// The contact law of the scene: the material's Table III row, with any key the scene sets.
ContactParameters resolve_law(const Scene& scene) {
  ContactParameters law = ContactParameters::by_name(scene.text("material"));
  auto pick = [&](const char* key, double& field) { field = scene.quantity_or(key, field); };
  pick("contact.friction", law.friction);
  pick("contact.normal_stiffness", law.normal_stiffness);
  pick("contact.unloading_stiffness", law.unloading_stiffness);
  pick("contact.tangential_stiffness", law.tangential_stiffness);
  pick("contact.normal_damping", law.normal_damping);
  pick("contact.tangential_damping", law.tangential_damping);
  pick("contact.global_damping", law.global_damping);
  // eta_Gtheta: a number, or the rule of contact.rotational_damping applied to the resolved eta_GL.
  law.global_rotational_damping = scene.text("contact.rotational_damping") == "printed"
                                      ? law.printed_rotational_damping
                                      : same_rate_rotational_damping(law.global_damping);
  pick("contact.global_rotational_damping", law.global_rotational_damping);
  law.density = scene.quantity("contact.density");
  if (law.unloading_stiffness < law.normal_stiffness) {
    throw SceneError(scene.origin("contact.unloading_stiffness") +
                     ": contact.unloading_stiffness must be at least contact.normal_stiffness (K_D >= K_N)");
  }
  return law;
}

int run_command(int argc, char** argv) {
  po::options_description options(
      "wetgrain run SCENE.ini: runs one experiment. Options");
  options.add_options()
      ("scene", po::value<std::string>(), "the scene file (positional)")
      ("set", po::value<std::vector<std::string>>()->composing(), "override a key: --set key=value (repeatable)")
      ("out", po::value<std::string>(), "output directory (default: out/<scene name>); refused if it holds an earlier run")
      ("overwrite", "replace the earlier run in --out: its files (and nothing else) are removed first")
      ("resume", po::value<std::string>(), "continue the interrupted run in DIR from its checkpoint (no scene, --set or --out)")
      ("help-keys", "print every scene key, its unit, default and meaning (Markdown)")
      ("print-layout", "print the implicit integrator's state layout (every entry, unit, tolerance) and stop")
      ("quiet", "no progress line")
      ("help", "this help");
  po::positional_options_description positional;
  positional.add("scene", 1);
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm, &positional)) return 0;
  if (vm.count("help-keys")) {
    std::cout << scene_keys_help();
    return 0;
  }
  // --resume DIR: the scene, its overrides and the output directory are the checkpoint's.
  std::optional<io::CheckpointData> checkpoint;
  std::string resume_dir;
  std::string scene_path;
  std::vector<std::string> overrides;
  if (vm.count("resume")) {
    for (const char* other : {"scene", "set", "out", "overwrite", "print-layout"}) {
      if (vm.count(other)) {
        throw CliError(std::string("--resume: ") + (std::string(other) == "scene" ? "a scene file" : std::string("--") + other) +
                       " given too; expected --resume DIR alone (the scene and its settings are the checkpoint's)");
      }
    }
    resume_dir = vm["resume"].as<std::string>();
    if (resume_dir.empty()) throw CliError("--resume '': an empty directory name; expected the directory of an interrupted run");
    try {
      io::check_resumable_directory(resume_dir);  // before the checkpoint: a complete run has none
    } catch (const io::OutputDirectoryError& e) {
      throw CliError(e.what());
    }
    checkpoint = read_checkpoint_of(resume_dir);
    std::string joined;
    try {
      scene_path = checkpoint->text("run.scene");
      joined = checkpoint->text("run.overrides");
    } catch (const io::CheckpointError& e) {
      throw CliError(e.what());
    }
    if (io::find_control_character(scene_path) != std::string::npos || scene_path.empty() ||
        io::find_control_character(joined) != std::string::npos) {
      throw CliError(checkpoint->name() + ": run.scene or run.overrides holds a control character or is empty; "
                     "expected the scene path and --set values of the run");
    }
    std::size_t start = 0;
    while (start < joined.size()) {
      const std::size_t end = std::min(joined.find('\n', start), joined.size());
      overrides.push_back(joined.substr(start, end - start));
      start = end + 1;
    }
  } else {
    if (!vm.count("scene")) throw CliError("give a scene file: wetgrain run SCENE.ini");
    scene_path = vm["scene"].as<std::string>();
    if (vm.count("set")) overrides = vm["set"].as<std::vector<std::string>>();
  }

  // --- everything that can be wrong with the input is checked before anything is written ---
  Scene scene;
  ContactParameters law;
  SampleFile sample;
  LoadingPath path;
  try {
    scene = Scene::load(scene_path, overrides);
    law = resolve_law(scene);
    path = scene.loading_path(law.friction);
  } catch (const SceneError& e) {
    throw CliError(e.what());
  } catch (const LoadingPathError& e) {
    throw CliError(scene_path + ": " + e.what());
  }
  const std::string mode_name = scene.text("water.mode");
  const WaterMode mode = water_mode_by_name(mode_name);
  const bool water_state = mode == WaterMode::liquid || mode == WaterMode::full;
  const double saturation_suction = scene.quantity("water.saturation_suction");
  if (mode == WaterMode::uniform && scene.text("integrator") == "cvode") {
    // CVODE applies the saturation rule (no menisci at s <= s_sat) at path breakpoints only (see
    // apply_saturation_rule below): a ramp that crosses s_sat inside it would keep its menisci, or
    // keep none, on the wrong side. The path must put a breakpoint at s_sat.
    for (int k = 0; k < path.segment_count(); ++k) {
      const double s0 = path.at(path.start_time(k), k).suction, s1 = path.at(path.end_time(k), k).suction;
      if ((s0 - saturation_suction) * (s1 - saturation_suction) < 0.0) {
        throw CliError(scene_path + ": path segment " + std::to_string(k + 1) + " '" + path.text(k) +
                       "' takes the suction across water.saturation_suction = " + std::to_string(saturation_suction / 1e3) +
                       " kPa inside a ramp; with integrator = cvode and water.mode = uniform end the ramp at s_sat "
                       "(a breakpoint) and step on from there");
      }
    }
  }
  try {
    sample = read_sample(scene.sample_path(), law.density);
  } catch (const std::runtime_error& e) {
    throw CliError(scene.origin("sample") + ": sample = '" + scene.text("sample") + "': " + e.what());
  }
  // The scene hash of a checkpoint: every key with the value used, and the sample's bytes.
  std::string scene_hash;
  try {
    scene_hash = io::fnv1a_hex(scene.resolved_ini() + "\n--sample--\n" +
                               io::read_bounded_file(scene.sample_path(), max_sample_bytes, "sample file"));
  } catch (const std::runtime_error& e) {
    throw CliError(scene.origin("sample") + ": " + e.what());
  }
  if (checkpoint && checkpoint->text("run.scene_hash") != scene_hash) {
    throw CliError(checkpoint->name() + ": written for another scene (scene hash " + checkpoint->text("run.scene_hash") +
                   ", now " + scene_hash + "): " + scene_path + ", its --set values or its sample changed since; "
                   "expected the checkpoint of this scene");
  }
  std::string out_dir;
  if (checkpoint) {
    out_dir = resume_dir;
  } else if (vm.count("out")) {
    out_dir = vm["out"].as<std::string>();
  } else {
    std::string base = scene_path.substr(scene_path.find_last_of('/') + 1);
    base = base.substr(0, base.find_last_of('.'));
    out_dir = "out/" + base;
  }

  GranularModel model;
  model.particles = sample.particles;
  model.contacts = sample.contacts;
  model.settings.law = law;
  model.settings.water_mode = mode;
  model.settings.contact_angle = scene.quantity("water.contact_angle");
  model.settings.saturation_suction = saturation_suction;
  model.thickness = scene.quantity_or("boundary.thickness", model.particles.mean_diameter());
  Controls controls = path.at(0.0);
  model.settings.suction = controls.suction;
  model.settings.friction = controls.friction;
  model.stress.p = controls.p;
  model.stress.phi_mob = controls.phi_mob;
  model.update_neighbours(true);
  // One evaluation with dt = 0 fills the contacts' forces for the boundary and the first row.
  model.update_boundary();
  model.evaluate_explicit_forces(0.0);
  model.update_boundary();
  model.events = ContactEvents{};  // the sample's own contacts are not events of this run
  if (water_state) {
    model.initialise_liquid(controls.suction);
    model.initialise_pores(controls.suction);  // pores, flooding; full mode: their gas
  }
  if (checkpoint) {
    // The whole state of the checkpoint replaces the one just made from the sample.
    try {
      io::restore_model(*checkpoint, model);
    } catch (const io::CheckpointError& e) {
      throw CliError(e.what());
    }
  }

  ExplicitOptions explicit_options;
  explicit_options.density_scaling = scene.quantity("explicit.density_scaling");
  explicit_options.local_damping = scene.quantity("explicit.local_damping");
  // A resumed run quotes the critical step of the start, as the run it continues did.
  const double critical = checkpoint ? checkpoint->real("run.critical")
                                     : critical_time_step(model.particles, model.contacts, law, 1, explicit_options.density_scaling);
  const double dt = scene.quantity_or("explicit.time_step", law.explicit_time_step);
  const bool explicit_run = scene.text("integrator") == "explicit";
  // Floors and ceilings, checked before anything is written: a step or an interval so small that
  // the run would never end (1e-20 s, a denormal 1e-310 s) is refused, not started.
  {
    const double duration = path.end_time();
    auto refuse_count = [&](const std::string& key, double value, double count, double ceiling, const char* what) {
      if (!(count <= ceiling)) {
        char text[320];
        std::snprintf(text, sizeof text, ": %s = %.6g s gives %.3g %s over the path's %.6g s; expected at most %.3g", key.c_str(),
                      value, count, what, duration, ceiling);
        throw CliError(scene.origin(key) + text);
      }
    };
    if (!(duration <= max_simulated_time)) {
      char text[200];
      std::snprintf(text, sizeof text, ": path.segment: the path lasts %.6g s; expected at most %.6g s of simulated time",
                    duration, max_simulated_time);
      throw CliError(scene_path + text);
    }
    if (explicit_run) {
      if (!(dt >= min_time_step)) {
        char text[200];
        std::snprintf(text, sizeof text, ": explicit.time_step = %.6g s; expected at least %.3g s", dt, min_time_step);
        throw CliError(scene.origin("explicit.time_step") + text);
      }
      refuse_count("explicit.time_step", dt, duration / dt, max_steps, "steps");
    }
    if (const double h = scene.quantity("cvode.max_step"); h > 0.0) {
      if (!(h >= min_time_step)) {
        char text[200];
        std::snprintf(text, sizeof text, ": cvode.max_step = %.6g s; expected 0 (unlimited) or at least %.3g s", h, min_time_step);
        throw CliError(scene.origin("cvode.max_step") + text);
      }
      if (!explicit_run) refuse_count("cvode.max_step", h, duration / h, max_steps, "steps at least");
    }
    refuse_count("output.interval", scene.quantity("output.interval"), duration / scene.quantity("output.interval"),
                 max_output_rows, "rows");
    if (scene.quantity("output.snapshot_interval") > 0.0) {
      refuse_count("output.snapshot_interval", scene.quantity("output.snapshot_interval"),
                   duration / scene.quantity("output.snapshot_interval"), max_snapshots, "snapshots");
    }
    if (explicit_run) {
      const double flow = scene.quantity("explicit.flow_time_step");
      if (!(flow >= min_time_step)) {
        char text[200];
        std::snprintf(text, sizeof text, ": explicit.flow_time_step = %.6g s; expected at least %.3g s", flow, min_time_step);
        throw CliError(scene.origin("explicit.flow_time_step") + text);
      }
    }
  }

  if (explicit_run && dt > 10.0 * critical && !scene.boolean("explicit.allow_unstable")) {
    char text[300];
    std::snprintf(text, sizeof text, ": explicit.time_step = %.6g s is %.3g times the critical step %.3g s; expected at "
                  "most ten times it, or explicit.allow_unstable = true to run it anyway", dt, dt / critical, critical);
    throw CliError(scene.origin("explicit.time_step") + text);
  }
  if (vm.count("print-layout")) {  // nothing is written
    MechanicsSystem layout_only(model, [&path](double time) { return path.at(time); },
                                scene.quantity("cvode.atol_position"));
    if (scene.text("cvode.water_jacobian") == "volumes") layout_only.set_water_jacobian(MechanicsSystem::WaterJacobian::volumes);
    std::cout << "# state layout of " << scene_path << " (water mode " << mode_name << "): " << layout_only.size()
              << " entries, " << layout_only.pattern().nonzeros() << " Jacobian non-zeros, "
              << layout_only.root_count() << " root functions\n"
              << layout_only.layout().describe();
    return 0;
  }
  try {
    if (checkpoint) {
      io::check_resumable_directory(out_dir);
    } else {
      io::prepare_output_directory(out_dir, vm.count("overwrite") > 0);
    }
  } catch (const io::OutputDirectoryError& e) {
    throw CliError(e.what());
  }
  if (explicit_run) {
    std::fprintf(stderr, "wetgrain run %s: %zu grains, %s grains, water %s, explicit dt = %.3g s, critical step %.3g s\n",
                 scene_path.c_str(), model.particles.size(), law.name.c_str(), mode_name.c_str(), dt, critical);
  } else {
    std::fprintf(stderr, "wetgrain run %s: %zu grains, %s grains, water %s, CVODE rtol = %.3g\n", scene_path.c_str(),
                 model.particles.size(), law.name.c_str(), mode_name.c_str(), scene.quantity("cvode.rtol"));
  }
  if (explicit_run && dt > critical) {
    std::fprintf(stderr, "wetgrain run: warning: the step %.3g s is %.2f x the estimated critical step %.3g s "
                 "(a conservative bound: watch for divergence)\n", dt, dt / critical, critical);
  }
  io::RunStatus status;
  status.status = "running";
  status.program = std::string("wetgrain ") + WETGRAIN_VERSION;
  status.scene = scene_path;
  for (int k = 0; k < argc; ++k) status.command.push_back(argv[k]);
  status.pid = static_cast<long>(::getpid());
  status.started = io::utc_now();
  io::write_run_status(out_dir, status);
  {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
  }
  // From here on every way out sets run.json: complete (below), interrupted, or failed with the reason.
  try {
    const double output_interval = scene.quantity("output.interval");
    const double snapshot_interval = scene.quantity("output.snapshot_interval");
    const double threshold = scene.quantity("output.force_threshold");
    const double ke_threshold = scene.quantity("equilibrium.kinetic_energy");
    const double unbalanced_threshold = scene.quantity("equilibrium.unbalanced_force");
    const double creep_rate = scene.quantity("equilibrium.porosity_rate");
    const double creep_window = scene.quantity("equilibrium.creep_window");

    const std::vector<std::string> columns{
        "t", "p", "phi_mob", "s", "mu", "porosity", "l11", "l22", "coordination", "kinetic_energy",
        "negative_normal_fraction", "negative_drawn_fraction", "love_weber_p", "unbalanced_force", "menisci", "solid_contacts",
        "segment", "water_volume", "boundary_inflow", "water_balance_error", "mean_suction", "pore_water",
        "flooded_pores", "air_mass", "air_balance_error", "core_porosity"};
    io::write_units_csv(out_dir + "/units.csv",
                        {{"t", "s"}, {"p", "Pa"}, {"phi_mob", "rad"}, {"s", "Pa"}, {"mu", "1"},
                         {"porosity", "1"}, {"l11", "m"}, {"l22", "m"}, {"coordination", "1"},
                         {"kinetic_energy", "J"}, {"negative_normal_fraction", "1"},
                         {"negative_drawn_fraction", "1 (among contacts above output.force_threshold of the largest force)"},
                         {"love_weber_p", "Pa"},
                         {"unbalanced_force", "1 (largest unbalanced force / mean contact force)"},
                         {"menisci", "count"}, {"solid_contacts", "count"}, {"segment", "index (0-based)"},
                         {"water_volume", "m3 (menisci and grain films)"}, {"boundary_inflow", "m3 (cumulative)"},
                         {"water_balance_error", "1 ((water - initial - inflow) / initial)"},
                         {"mean_suction", "Pa (volume-weighted over the menisci)"},
                         {"pore_water", "m3 (flooded-pore water and pore vapour as liquid; part of water_volume)"},
                         {"flooded_pores", "count"}, {"air_mass", "kg (pore dry air and dissolved air; full mode)"},
                         {"air_balance_error", "1 ((air - initial - inflow) / initial; full mode)"},
                         {"core_porosity", "1 (void fraction within 0.6 R_s of the grains' median centre, model/core_porosity.hpp)"}});
    io::CsvWriter timeseries(out_dir + "/timeseries.csv", columns,
                             {"wetgrain run " + scene_path, "SI units; see units.csv",
                              "title: " + scene.text("title")});
    io::VtkSeriesWriter vtk(out_dir, "snapshot");
    if (checkpoint) {
      // The rows the interrupted run wrote up to its checkpoint, from its temporary, then ours.
      const std::string old_temporary = out_dir + "/" + checkpoint->text("run.timeseries_temporary");
      const long long bytes = checkpoint->integer("run.timeseries_bytes");
      std::string old;
      try {
        old = io::read_bounded_file(old_temporary, static_cast<std::size_t>(bytes) + (std::size_t{1} << 30), "time series");
      } catch (const io::InputFileError& e) {
        throw CliError(std::string(e.what()) + " (the interrupted run's rows up to its checkpoint)");
      }
      const std::string header = io::read_bounded_file(timeseries.temporary_path(), std::size_t{1} << 20, "time series");
      if (static_cast<long long>(old.size()) < bytes || old.compare(0, header.size(), header) != 0) {
        throw CliError(old_temporary + ": shorter than the checkpoint's " + std::to_string(bytes) +
                       " bytes or with another header; expected the interrupted run's time series");
      }
      timeseries.append_rows_text(old.substr(header.size(), static_cast<std::size_t>(bytes) - header.size()),
                                  static_cast<std::size_t>(checkpoint->integer("run.timeseries_rows")));
      if (old_temporary != timeseries.temporary_path()) (void)std::remove(old_temporary.c_str());
      std::vector<double> times = checkpoint->doubles("run.snapshot_times");
      vtk.restore(times);
      io::remove_stale_temporaries(out_dir);  // what a killed process was writing when it died
    }

    // --- the integrator: the paper's explicit scheme or CVODE, behind one "advance to t" ---
    const long flow_every = std::max(1L, std::lround(scene.quantity("explicit.flow_time_step") / dt));
    const bool use_cvode = scene.text("integrator") == "cvode";
    int segment = 0;
    if (checkpoint) {
      // The segment and the holds that ended early, before anything reads the path (the implicit
      // system's controls do).
      try {
        segment = static_cast<int>(checkpoint->ints("run.counters", 5)[0]);
        const std::vector<long long> held = checkpoint->ints("run.ended_holds");
        const std::vector<double> held_until = checkpoint->doubles("run.ended_hold_times", static_cast<long>(held.size()));
        for (std::size_t k = 0; k < held.size(); ++k) path.end_hold_at(static_cast<int>(held[k]), held_until[k]);
      } catch (const io::CheckpointError& e) {
        throw CliError(e.what());
      }
    }
    ExplicitScheme scheme(model, dt, explicit_options);
    scheme.reported_critical_step = critical;
    if (checkpoint) scheme.restore_steps(static_cast<long>(checkpoint->integer("run.explicit_steps")));
    std::unique_ptr<MechanicsSystem> system;
    std::unique_ptr<CvodeIntegrator> cvode;
    CvodeStats cvode_totals;
    CvodeOptions cvode_options;
    cvode_options.rtol = scene.quantity("cvode.rtol");
    cvode_options.max_step = scene.quantity("cvode.max_step");
    cvode_options.restart_step_fraction = scene.quantity("cvode.restart_step_fraction");
    cvode_options.delta_gamma_max_setup = scene.quantity("cvode.setup_gamma_change");
    {
      const std::string refine = scene.text("cvode.refine_solves");
      cvode_options.refine_solves = refine == "true" || (refine == "auto" && water_state);
    }
    // The implicit system, made from the model: at the start, and again at every checkpoint (a
    // re-initialisation), so that a run resumed from a checkpoint is the run that went on from it.
    auto make_system = [&]() {
      system = std::make_unique<MechanicsSystem>(
          model, [&path, &segment](double time) { return path.at(time, segment); }, scene.quantity("cvode.atol_position"));
      if (scene.text("cvode.water_jacobian") == "volumes") system->set_water_jacobian(MechanicsSystem::WaterJacobian::volumes);
      system->set_friction_relaxation(scene.quantity("cvode.friction_relaxation_time"));
      system->set_normal_branch_by_state(scene.text("cvode.normal_branch") == "error_control");
      system->set_continue_after_switches(!scene.boolean("cvode.restart_after_switches"));
      system->set_pore_refresh_water_fraction(scene.quantity("cvode.pore_refresh_water_fraction"));
      if (scene.quantity("cvode.pore_refresh_distance") > 0.0) {
        system->set_pore_refresh_distance(scene.quantity("cvode.pore_refresh_distance"));
      }
    };
    if (use_cvode) make_system();
    // The event counts of the systems a checkpoint replaced (stats.json reports the sum).
    MechanicsEventCounts carried_counts;
    long carried_refreshes = 0;
    std::function<void()> write_checkpoint;
    double t = 0.0;
    auto add_stats = [&](const CvodeStats& s) {
      cvode_totals.steps += s.steps;
      cvode_totals.rhs_evaluations += s.rhs_evaluations;
      cvode_totals.jacobian_evaluations += s.jacobian_evaluations;
      cvode_totals.linear_setups += s.linear_setups;
      cvode_totals.newton_iterations += s.newton_iterations;
      cvode_totals.newton_convergence_failures += s.newton_convergence_failures;
      cvode_totals.error_test_failures += s.error_test_failures;
      cvode_totals.root_function_evaluations += s.root_function_evaluations;
      cvode_totals.roots_found += s.roots_found;
      cvode_totals.reinitialisations += s.reinitialisations;
      cvode_totals.reallocations += s.reallocations;
      cvode_totals.switches_without_restart += s.switches_without_restart;
      cvode_totals.klu_analyses += s.klu_analyses;
      cvode_totals.klu_factorisations += s.klu_factorisations;
      cvode_totals.klu_full_factorisations += s.klu_full_factorisations;
      cvode_totals.warnings += s.warnings;
      cvode_totals.wall_seconds += s.wall_seconds;
    };
    auto steps_taken = [&]() { return use_cvode ? cvode_totals.steps + (cvode ? cvode->stats().steps : 0) : scheme.steps(); };
    // Advances the model to `target` within the current segment; the explicit scheme lands on its
    // step grid, CVODE exactly (a stop time).
    auto interrupt = [&]() {
      char text[200];
      std::snprintf(text, sizeof text, "t = %.9g s (step %ld, segment %d of %d)", t, steps_taken(), segment + 1,
                    path.segment_count());
      status.simulated_time = t;
      status.steps = steps_taken();
      status.segment = segment;
      throw Interrupted{static_cast<int>(stop_signal), text};
    };
    auto advance = [&](double target) {
      if (!use_cvode) {
        while (t < target - 0.5 * dt) {
          controls = path.at(t, segment);
          model.settings.suction = controls.suction;
          model.settings.friction = controls.friction;
          model.stress.p = controls.p;
          model.stress.phi_mob = controls.phi_mob;
          scheme.step(t);
          t = static_cast<double>(scheme.steps()) * dt;  // on the step grid, no drift from summing
          // The paper's flow scheme at its own, larger step, interleaved with the mechanics.
          if (water_state && scheme.steps() % flow_every == 0) {
            const double boundary_suction = path.at(t, segment).suction;
            model.water_flow_step(static_cast<double>(flow_every) * dt, boundary_suction);
            model.pore_water_step(static_cast<double>(flow_every) * dt, boundary_suction);
          }
          if (stop_signal) {
            write_checkpoint();
            interrupt();
          }
        }
      } else {
        if (!cvode) {
          system->refresh_friction_modes(t);  // a friction changed at the breakpoint (path segment)
          cvode = std::make_unique<CvodeIntegrator>(*system, cvode_options, t);
        }
        cvode->advance_to(target);
        t = target;
        controls = path.at(t, segment);
        model.settings.suction = controls.suction;
        model.settings.friction = controls.friction;
        model.stress.p = controls.p;
        model.stress.phi_mob = controls.phi_mob;
      }
    };
    // A path breakpoint changes the controls' slope: CVODE restarts there from the current state.
    auto restart_at_breakpoint = [&]() {
      if (!use_cvode || !cvode) return;
      add_stats(cvode->stats());
      system->set_state(t, cvode->state());
      cvode.reset();
    };
    // The saturation rule (docs/theory/mechanics.md, "Menisci") for CVODE in the uniform mode,
    // applied where a segment begins (the explicit scheme applies it at every step,
    // src/model/contacts.cpp): a segment whose
    // suction stays at or below s_sat has no menisci (they are submerged: no capillary force), and
    // in one whose suction rises above s_sat every pair whose solids touch gets one. The path has a
    // breakpoint wherever it crosses s_sat (checked above), so the rule holds through each segment.
    long menisci_submerged = 0, menisci_emerged = 0;
    auto apply_saturation_rule = [&](int k) {
      if (!use_cvode || mode != WaterMode::uniform || k >= path.segment_count()) return;
      const double highest = std::max(path.at(path.start_time(k), k).suction, path.at(path.end_time(k), k).suction);
      const bool capillarity = highest > saturation_suction;
      bool changed = false;
      for (Contact& c : model.contacts) {
        if (!capillarity && c.has_meniscus) {
          c.has_meniscus = false;
          c.psi_hint = 0.0;
          c.meniscus_volume = c.suction = c.capillary_force = 0.0;
          ++menisci_submerged;
          changed = true;
        } else if (capillarity && c.contact_mode && !c.has_meniscus) {
          c.has_meniscus = true;
          ++menisci_emerged;
          changed = true;
        }
      }
      if (changed) model.update_boundary();  // the bonds (contacts or menisci) changed
    };
    if (!checkpoint) apply_saturation_rule(0);  // a resumed run has it in its state

    const auto start = Clock::now();
    auto last_progress = start;
    const bool quiet = vm.count("quiet") > 0;
    double next_output = output_interval, next_snapshot = snapshot_interval;
    int snapshot_index = 0;
    double last_row_time = -1.0;
    // Divergence checks at every row, before it is written (a row with a NaN or a blown-up
    // energy is never a result): every number of the state finite, and the kinetic energy within
    // what the boundary and the menisci could have supplied (model/state_checks.hpp).
    EnergyAudit audit(model);
    const bool audit_trace = std::getenv("WETGRAIN_ENERGY_TRACE") != nullptr;
    auto check_state = [&]() {
      auto where = [&]() {
        char text[200];
        std::snprintf(text, sizeof text, "run diverged at t = %.9g s (step %ld, segment %d): ", t, steps_taken(), segment + 1);
        return std::string(text);
      };
      const std::string non_finite = first_non_finite(model);
      if (!non_finite.empty()) throw BlowUp(where() + non_finite);
      audit.update(model);
      if (audit_trace) {
        std::fprintf(stderr, "energy t=%.6g K=%.6g available=%.6g ratio=%.3g W_b=%.3g W_cap=%.3g\n", t, audit.kinetic(),
                     audit.available(), audit.kinetic() / audit.available(), audit.boundary_work(), audit.capillary_work());
      }
      if (audit.exceeded(energy_factor)) {
        const Particles& p = model.particles;
        std::size_t worst = 0;
        double worst_energy = -1.0;
        for (std::size_t k = 0; k < p.size(); ++k) {
          const double e = 0.5 * p.mass[k] * norm2(p.velocity[k]) + 0.5 * p.inertia[k] * p.spin[k] * p.spin[k];
          if (e > worst_energy) worst_energy = e, worst = k;
        }
        char text[600];
        std::snprintf(text, sizeof text,
                      "the kinetic energy %.3g J is more than twice the %.3g J the run could have supplied (start %.3g J, "
                      "boundary work %.3g J, capillary work %.3g J, capillary potential %.3g J); grain %zu carries the most, "
                      "%.3g J, at (%.6g, %.6g) m.%s",
                      audit.kinetic(), audit.available(), audit.initial(), audit.boundary_work(), audit.capillary_work(),
                      audit.capillary_potential(), worst, worst_energy, p.position[worst].x, p.position[worst].y,
                      explicit_run ? " The step is probably above the stable one (see the critical step at the start)." : "");
        throw BlowUp(where() + text);
      }
    };
    auto write_row = [&](const SampleMeasures& s) {
      if (t == last_row_time) return;  // a segment's end can coincide with an output time
      last_row_time = t;
      check_state();
      timeseries.write_row({t, controls.p, controls.phi_mob, controls.suction, controls.friction,
                            s.boundary.porosity, s.boundary.l11, s.boundary.l22, s.coordination,
                            s.kinetic_energy, s.negative_normal_fraction, s.negative_drawn_fraction, s.love_weber_p,
                            model.unbalanced_force_ratio(), static_cast<double>(s.menisci),
                            static_cast<double>(s.solid_contacts), static_cast<double>(segment),
                            model.total_water(), model.boundary_inflow, model.water_balance_error(),
                            model.mean_suction(), model.pore_water(), static_cast<double>(model.flooded_pore_count()),
                            model.total_air(), model.air_balance_error(), core_porosity(model.particles, overlapping_pairs(model.particles, model.contacts))});
    };
    auto write_snapshot = [&](const std::string& label) {
      const Snapshot snap = make_snapshot(model, t, label, controls);
      vtk.add(snap);
      char name[64];
      std::snprintf(name, sizeof name, "/forces_%03d", snapshot_index);
      io::ForceChainOptions all;
      all.title = label;
      io::write_force_chains_svg(out_dir + name + "_all.svg", snap, all);
      io::ForceChainOptions strong = all;
      strong.threshold_fraction = threshold;
      io::write_force_chains_svg(out_dir + name + ".svg", snap, strong);
      io::ForceChainOptions negative = all;  // Figure 31, left: contacts the menisci pull together
      negative.negative_only = true;
      io::write_force_chains_svg(out_dir + name + "_negative.svg", snap, negative);
      // Pores (Figures 12 and 21): faces of the bond graph, free areas net of grains and menisci.
      std::snprintf(name, sizeof name, "/pores_%03d.csv", snapshot_index);
      io::write_file_atomically(out_dir + name, pore_table(model, label));
      // Menisci (Figure 15): the suction of each against its distance from the sample's centre.
      std::snprintf(name, sizeof name, "/menisci_%03d.csv", snapshot_index);
      io::write_file_atomically(out_dir + name, menisci_table(model, t, label));
      ++snapshot_index;
    };
    long equilibrium_checks = 0;
    const double checkpoint_interval = scene.quantity("output.checkpoint_interval");
    double next_checkpoint = checkpoint_interval;
    std::vector<long long> ended_holds;       // segments whose hold ended early at equilibrium
    std::vector<double> ended_hold_times;     // and when
    // The hold's porosity at its output rows, for the creep test of the equilibrium criterion.
    std::vector<std::pair<double, double>> hold_porosity;
    // The checkpoint: the whole state and the loop's cursor (io/checkpoint.hpp), written so that
    // the previous one is kept until this one is complete. With CVODE it is a re-initialisation:
    // the state goes back to the model, from which the system is made again afterwards.
    write_checkpoint = [&]() {
      if (use_cvode) {
        if (cvode) {
          add_stats(cvode->stats());
          system->set_state(t, cvode->state());
          cvode.reset();
        }
        add_event_counts(carried_counts, system->event_counts());
        carried_refreshes += system->pore_refreshes();
      }
      io::CheckpointData d;
      d.put_text("run.program", std::string("wetgrain ") + WETGRAIN_VERSION);
      d.put_text("run.scene", scene_path);
      std::string joined;
      for (const std::string& o : overrides) joined += (joined.empty() ? "" : "\n") + o;
      d.put_text("run.overrides", joined);
      d.put_text("run.scene_hash", scene_hash);
      d.put_double("run.critical", critical);
      d.put_doubles("run.times", {t, next_output, next_snapshot, next_checkpoint, last_row_time});
      d.put_ints("run.counters", {segment, snapshot_index, equilibrium_checks, menisci_submerged, menisci_emerged});
      d.put_int("run.explicit_steps", scheme.steps());
      d.put_ints("run.ended_holds", ended_holds);
      d.put_doubles("run.ended_hold_times", ended_hold_times);
      {
        std::vector<double> rows;
        for (const auto& [time, porosity] : hold_porosity) {
          rows.push_back(time);
          rows.push_back(porosity);
        }
        d.put_doubles("run.hold_porosity", rows);
      }
      d.put_doubles("run.controls", {controls.p, controls.phi_mob, controls.suction, controls.friction});
      const std::string temporary = timeseries.temporary_path();
      d.put_text("run.timeseries_temporary", temporary.substr(temporary.find_last_of('/') + 1));
      struct stat st {};
      if (::stat(temporary.c_str(), &st) != 0) throw std::runtime_error("checkpoint: cannot stat " + temporary);
      d.put_int("run.timeseries_bytes", static_cast<long long>(st.st_size));
      d.put_int("run.timeseries_rows", static_cast<long long>(timeseries.rows_written()));
      d.put_doubles("run.snapshot_times", vtk.times());
      const EnergyAudit::Saved a = audit.save();
      d.put_doubles("audit.sums", {a.initial, a.boundary_work, a.capillary_work});
      std::vector<double> flat;
      for (const Vec2& x : a.last_position) flat.insert(flat.end(), {x.x, x.y});
      d.put_doubles("audit.last_position", flat);
      flat.clear();
      for (const Vec2& x : a.last_traction) flat.insert(flat.end(), {x.x, x.y});
      d.put_doubles("audit.last_traction", flat);
      d.put_ints("audit.keys", a.keys);
      d.put_doubles("audit.gaps", a.gaps);
      d.put_doubles("audit.forces", a.forces);
      d.put_ints("cvode.totals", cvode_stats_ints(cvode_totals));
      d.put_double("cvode.wall_seconds", cvode_totals.wall_seconds);
      d.put_ints("cvode.carried_counts", event_count_ints(carried_counts));
      d.put_doubles("cvode.carried_worst", {carried_counts.worst_event_water_change, carried_counts.worst_event_air_change});
      d.put_int("cvode.carried_refreshes", carried_refreshes);
      io::save_model(d, model);
      {
        io::AtomicFile file(out_dir + "/checkpoint.wgc");
        file.write(d.serialise());
        const std::string current = out_dir + "/checkpoint.wgc", previous = out_dir + "/checkpoint.previous.wgc";
        struct stat existing {};
        if (::stat(current.c_str(), &existing) == 0) (void)std::rename(current.c_str(), previous.c_str());
        file.commit();
      }
      status.checkpoint = "checkpoint.wgc";
      status.simulated_time = t;
      status.steps = steps_taken();
      status.segment = segment;
      io::write_run_status(out_dir, status);
      if (use_cvode) make_system();
    };
    if (checkpoint) {
      const io::CheckpointData& c = *checkpoint;
      try {
        const std::vector<double> times = c.doubles("run.times", 5);
        t = times[0];
        next_output = times[1];
        next_snapshot = times[2];
        next_checkpoint = times[3];
        last_row_time = times[4];
        const std::vector<long long> counters = c.ints("run.counters", 5);
        segment = static_cast<int>(counters[0]);
        snapshot_index = static_cast<int>(counters[1]);
        equilibrium_checks = counters[2];
        menisci_submerged = counters[3];
        menisci_emerged = counters[4];
        ended_holds = c.ints("run.ended_holds");
        ended_hold_times = c.doubles("run.ended_hold_times", static_cast<long>(ended_holds.size()));
        {
          const std::vector<double> rows = c.doubles("run.hold_porosity");
          if (rows.size() % 2 != 0) throw io::CheckpointError("run.hold_porosity: expected (time, porosity) pairs");
          hold_porosity.clear();
          for (std::size_t k = 0; k + 1 < rows.size(); k += 2) hold_porosity.emplace_back(rows[k], rows[k + 1]);
        }
        const std::vector<double> ctl = c.doubles("run.controls", 4);
        controls.p = ctl[0];
        controls.phi_mob = ctl[1];
        controls.suction = ctl[2];
        controls.friction = ctl[3];
        EnergyAudit::Saved a;
        const std::vector<double> sums = c.doubles("audit.sums", 3);
        a.initial = sums[0];
        a.boundary_work = sums[1];
        a.capillary_work = sums[2];
        const std::vector<double> lp = c.doubles("audit.last_position"), lt = c.doubles("audit.last_traction");
        for (std::size_t k = 0; k + 1 < lp.size(); k += 2) a.last_position.push_back({lp[k], lp[k + 1]});
        for (std::size_t k = 0; k + 1 < lt.size(); k += 2) a.last_traction.push_back({lt[k], lt[k + 1]});
        a.keys = c.ints("audit.keys");
        a.gaps = c.doubles("audit.gaps", static_cast<long>(a.keys.size()));
        a.forces = c.doubles("audit.forces", static_cast<long>(a.keys.size()));
        audit.restore(a);
        set_cvode_stats(cvode_totals, c.ints("cvode.totals"));
        cvode_totals.wall_seconds = c.real("cvode.wall_seconds");
        set_event_counts(carried_counts, c.ints("cvode.carried_counts"));
        const std::vector<double> worst = c.doubles("cvode.carried_worst", 2);
        carried_counts.worst_event_water_change = worst[0];
        carried_counts.worst_event_air_change = worst[1];
        carried_refreshes = static_cast<long>(c.integer("cvode.carried_refreshes"));
      } catch (const io::CheckpointError& e) {
        throw CliError(e.what());
      }
    } else {
      write_row(model.measure(threshold));
      write_snapshot("start (point A)");
    }
    while (segment < path.segment_count()) {
      const bool hold = path.is_hold(segment);
      while (t < path.end_time(segment) - 0.5 * dt) {
        const double segment_end = path.end_time(segment);
        double target = std::min(next_output, segment_end);
        if (snapshot_interval > 0.0) target = std::min(target, next_snapshot);
        advance(target);
        const bool output_due = t >= next_output - 0.5 * dt;
        bool hold_ended = false;
        if (output_due) {
          // The row's measures also serve the equilibrium test (porosity and kinetic energy do not
          // depend on the force threshold).
          const SampleMeasures s = model.measure(threshold);
          write_row(s);
          next_output += output_interval;
          // A hold ends early at equilibrium (after its minimum duration), checked at output rows.
          if (hold) hold_porosity.emplace_back(t, s.boundary.porosity);
          if (hold && t - path.start_time(segment) >= path.hold_min_duration(segment) && t < segment_end - 0.5 * dt) {
            ++equilibrium_checks;
            if (s.kinetic_energy < ke_threshold && model.unbalanced_force_ratio() < unbalanced_threshold &&
                creeping_slower_than(hold_porosity, t, creep_window, creep_rate)) {
              path.end_hold_at(segment, t);
              ended_holds.push_back(segment);
              ended_hold_times.push_back(t);
              hold_ended = true;
            }
          }
          // Checkpoints and (for CVODE) stops by a signal happen here, at output rows.
          const bool checkpoint_due = checkpoint_interval > 0.0 && t >= next_checkpoint - 0.5 * dt;
          if (checkpoint_due) {
            while (next_checkpoint < t + 0.5 * dt) next_checkpoint += checkpoint_interval;
            write_checkpoint();
          }
          if (stop_signal) {
            if (!checkpoint_due) write_checkpoint();
            interrupt();
          }
          if (hold_ended) break;
        }
        if (snapshot_interval > 0.0 && t >= next_snapshot - 0.5 * dt) {
          write_snapshot("t = " + std::to_string(t) + " s");
          next_snapshot += snapshot_interval;
        }
        const auto now = Clock::now();
        if (!quiet && std::chrono::duration<double>(now - last_progress).count() > 1.0) {
          last_progress = now;
          const double wall = std::chrono::duration<double>(now - start).count();
          const double rate = static_cast<double>(steps_taken()) / wall;
          const double eta = wall / std::max(t, 1e-300) * (path.end_time() - t);
          std::fprintf(stderr, "\rt = %.4g / %.4g s  segment %d/%d (%s)  %.0f steps/s  ETA %.0f s     ", t,
                       path.end_time(), segment + 1, path.segment_count(), path.describe(segment).c_str(), rate, eta);
        }
      }
      controls = path.at(t, segment);
      write_row(model.measure(threshold));
      {
        char label[160];
        std::snprintf(label, sizeof label, "end of segment %d (p = %.4g kPa, phi_mob = %.3g deg, s = %.4g kPa)",
                      segment + 1, controls.p / 1e3, controls.phi_mob * 180.0 / constants::pi, controls.suction / 1e3);
        write_snapshot(label);
      }
      restart_at_breakpoint();
      hold_porosity.clear();
      ++segment;
      apply_saturation_rule(segment);
    }
    if (!quiet) std::fprintf(stderr, "\n");
    timeseries.finish();
    if (use_cvode) {  // stats.json: the counts of every system this run made
      add_event_counts(carried_counts, system->event_counts());
      carried_refreshes += system->pore_refreshes();
    }
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    const SampleMeasures final_state = model.measure();
    std::ostringstream stats;
    stats.precision(10);
    if (cvode) add_stats(cvode->stats());
    const long rhs_evaluations = use_cvode ? cvode_totals.rhs_evaluations : scheme.force_evaluations();
    stats << "{\n  \"integrator\": \"" << (use_cvode ? "cvode" : "explicit") << "\",\n  \"scene\": "
          << io::json_string(scene_path) << ",\n"
          << "  \"wall_seconds\": " << wall << ",\n  \"steps\": " << steps_taken() << ",\n"
          << "  \"rhs_evaluations\": " << rhs_evaluations << ",\n"
          << "  \"time_step\": " << dt << ",\n  \"critical_time_step\": " << critical << ",\n"
          << "  \"density_scaling\": " << explicit_options.density_scaling << ",\n  \"local_damping\": "
          << explicit_options.local_damping << ",\n"
          << "  \"simulated_time\": " << t << ",\n  \"neighbour_list_builds\": " << model.neighbours.builds() << ",\n"
          << "  \"equilibrium_checks\": " << equilibrium_checks << ",\n"
          << "  \"events\": {\"contacts_made\": " << model.events.contacts_made << ", \"contacts_lost\": "
          << model.events.contacts_lost << ", \"menisci_formed\": " << model.events.menisci_formed
          << ", \"menisci_ruptured\": " << model.events.menisci_ruptured << ", \"slips\": " << model.events.slips << "},\n"
          << "  \"pores\": {\"rebuilds\": " << model.pore_events.rebuilds << ", \"floods\": " << model.pore_events.floods
          << ", \"drains\": " << model.pore_events.drains << ", \"submerged_menisci\": " << model.pore_events.submerged
          << "},\n"
          << "  \"grains\": " << model.particles.size() << ",\n  \"final_porosity\": " << final_state.boundary.porosity
          << ",\n  \"snapshots\": " << snapshot_index;
    if (water_state) {
      stats << ",\n  \"water\": {\"initial\": " << model.initial_water << ", \"final\": " << model.total_water()
            << ", \"boundary_inflow\": " << model.boundary_inflow << ", \"balance_error\": " << model.water_balance_error()
            << "}";
    }
    if (mode == WaterMode::full) {
      stats << ",\n  \"air\": {\"initial\": " << model.initial_air << ", \"final\": " << model.total_air()
            << ", \"boundary_inflow\": " << model.air_boundary_inflow << ", \"balance_error\": " << model.air_balance_error()
            << "}";
    }
    if (use_cvode) {
      const MechanicsEventCounts& e = carried_counts;
      stats << ",\n  \"cvode\": " << cvode_totals.to_json() << ",\n  \"cvode_events\": {\"contact_onsets\": "
            << e.contact_onsets << ", \"contact_losses\": " << e.contact_losses << ", \"unloadings\": " << e.unloadings
            << ", \"reloadings\": " << e.reloadings << ", \"slips\": " << e.slips << ", \"sticks\": " << e.sticks
            << ", \"menisci_formed\": " << e.menisci_formed << ", \"menisci_ruptured\": " << e.menisci_ruptured
            << ", \"neighbour_rebuilds\": " << e.neighbour_rebuilds << ", \"water_settlements\": " << e.water_settlements
            << ", \"pore_changes\": " << e.pore_changes << ", \"pore_geometry_refreshes\": " << carried_refreshes
            << ", \"worst_event_water_change\": " << e.worst_event_water_change
            << ", \"worst_event_air_change\": " << e.worst_event_air_change << "}"
            << ",\n  \"saturation_rule\": {\"menisci_submerged\": " << menisci_submerged
            << ", \"menisci_formed\": " << menisci_emerged << "}";
    }
    stats << "\n}\n";
    io::write_file_atomically(out_dir + "/stats.json", stats.str());
    io::write_file_atomically(out_dir + "/scene.ini", scene.resolved_ini());
    // The final state, as a sample file other scenes can start from.
    SampleFile final_sample;
    final_sample.header.push_back("final state of wetgrain run " + scene_path + " at t = " + std::to_string(t) + " s");
    final_sample.particles = model.particles;
    final_sample.contacts = model.contacts;
    io::write_file_atomically(out_dir + "/final.sample", format_sample(final_sample));
    // A complete run needs no checkpoint: it is not a result, and resuming it is refused anyway.
    (void)std::remove((out_dir + "/checkpoint.wgc").c_str());
    (void)std::remove((out_dir + "/checkpoint.previous.wgc").c_str());
    status.checkpoint.clear();
    status.status = "complete";
    status.exit_code = 0;
    status.simulated_time = t;
    status.steps = steps_taken();
    status.segment = segment;
    io::write_run_status(out_dir, status);
    std::printf("wetgrain run: %s -> %s: %s, %ld steps, %.1f s wall, final porosity %.5f\n", scene_path.c_str(),
                out_dir.c_str(), use_cvode ? "cvode" : "explicit", steps_taken(), wall, final_state.boundary.porosity);
  } catch (const Interrupted& stop) {
    status.status = "interrupted";
    status.reason = std::string(signal_name(stop.signal_number)) + " at " + stop.where;
    status.exit_code = 128 + stop.signal_number;
    try {
      io::write_run_status(out_dir, status);
    } catch (...) {
    }
    if (!vm.count("quiet")) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "wetgrain run: interrupted by %s at %s; no result yet, checkpoint %s/checkpoint.wgc: "
                 "wetgrain run --resume %s\n", signal_name(stop.signal_number), stop.where.c_str(), out_dir.c_str(),
                 out_dir.c_str());
    return status.exit_code;
  } catch (const std::exception& e) {
    status.status = "failed";
    status.reason = e.what();
    status.exit_code = dynamic_cast<const CliError*>(&e) ? 2 : 1;
    try {
      io::write_run_status(out_dir, status);
    } catch (...) {
    }
    throw;
  }
  return 0;
}

}  // namespace wetgrain::app
