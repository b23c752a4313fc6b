// `wetgrain bench work-precision | stability | scaling | make-sample`: speed against accuracy
// (docs/benchmarks.md). Every point of a study is one `wetgrain run` of the scene with `--set`
// overrides, run in a forked child process by the library function behind `wetgrain run`
// (run::run_scene), its statistics read back from its stats.json (run::RunStats::from_json):
//   * it is the code path of `wetgrain run` (same checks, outputs), so a number here is the
//     number a user gets from the command written next to it in the CSV;
//   * getrusage of the child (wait4) gives that run's own CPU seconds and peak RSS, untouched by
//     the bench's own work and by earlier points; a point that diverges or is refused (exit 1 or
//     2) is a row with its message, never a crash of the study.
// Errors are measured on the run's own outputs: final.sample (grain positions) for the small
// scenes, timeseries.csv (porosity, l11, l22, mean suction) for the samples.
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>

#include "cli.hpp"
#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/io/atomic_file.hpp"
#include "wetgrain/io/csv_writer.hpp"
#include "wetgrain/io/scene_file.hpp"
#include "wetgrain/model/sample.hpp"
#include "wetgrain/run/run_scene.hpp"

namespace po = boost::program_options;

namespace wetgrain::app {

namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  return io::format_round_trip(v);
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}


std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find this program's path (/proc/self/exe)");
  buf[n] = '\0';
  return buf;
}

// One point of a study: the child's exit, its own resources, its statistics.
struct ChildRun {
  std::string dir;
  int exit_code = -1;
  std::string message;  // last line of the child's stderr when it failed
  double cpu_seconds = nan_value, wall_seconds = nan_value;
  double peak_rss_kb = nan_value;
  std::optional<run::RunStats> stats;  // its stats.json, when it completed
  bool ok() const { return exit_code == 0; }
  // A count of the run's statistics, NaN when it failed.
  double count(long run::RunStats::*field) const { return stats ? static_cast<double>((*stats).*field) : nan_value; }
  double simulated_time() const { return stats ? stats->simulated_time : nan_value; }
  // A counter of CVODE's, or an event count of its systems; NaN for the explicit scheme.
  double cvode(long CvodeStats::*field) const {
    return stats && stats->cvode ? static_cast<double>(stats->cvode->totals.*field) : nan_value;
  }
  double event(long MechanicsEventCounts::*field) const {
    return stats && stats->cvode ? static_cast<double>(stats->cvode->events.*field) : nan_value;
  }
};

std::string status_of(const ChildRun& r);

// How a study treats its points (--points): run them one after another (the default); only plan
// them, writing each point's arguments (DIR/point.args) and the list of points (OUT/plan.txt) for
// a workflow that runs each as its own job (`wetgrain bench point DIR`); or collect the records of
// points a workflow ran, and write the study's tables and charts from them.
enum class PointMode { run, plan, collect };
PointMode point_mode = PointMode::run;
std::vector<std::string> planned_points;

void set_point_mode(const po::variables_map& vm) {
  const std::string m = vm["points"].as<std::string>();
  if (m == "run") point_mode = PointMode::run;
  else if (m == "plan") point_mode = PointMode::plan;
  else if (m == "collect") point_mode = PointMode::collect;
  else throw CliError("--points = '" + m + "': expected run, plan or collect");
}

// Writes `text` unless the file already holds it: a plan made again leaves unchanged points'
// files (and their times) alone, so that a workflow reruns only the points that changed.
void write_if_changed(const std::string& path, const std::string& text) {
  if (read_text(path) != text) io::write_file_atomically(path, text);
}

// The child: `wetgrain run` by the library itself, its output into the point's log, its exit
// code that of the command (2 for a refused input, 1 for a failure). args: wetgrain run SCENE
// --out DIR --quiet --overwrite [--set KEY=VALUE]...
[[noreturn]] void run_child(const std::vector<std::string>& args, const std::string& log) {
  std::FILE* out = std::freopen(log.c_str(), "w", stdout);
  if (out == nullptr || dup2(fileno(stdout), fileno(stderr)) < 0) _exit(127);
  int code = 0;
  try {
    run::RunRequest request;
    request.scene_path = args.at(2);
    for (std::size_t k = 3; k + 1 < args.size(); ++k) {
      if (args[k] == "--set") request.overrides.push_back(args[k + 1]);
      if (args[k] == "--out") request.out_dir = args[k + 1];
    }
    request.overwrite = true;  // a study reruns into its own directories
    request.quiet = true;
    request.program = std::string("wetgrain ") + WETGRAIN_VERSION;
    request.command = args;
    const run::RunResult result = run::run_scene(request);
    std::printf("wetgrain run: %s -> %s: %s, %ld steps, %.1f s wall, final porosity %.5f\n", request.scene_path.c_str(),
                request.out_dir.value_or("").c_str(), result.stats.integrator.c_str(), result.stats.steps, result.stats.wall_seconds,
                result.stats.final_porosity);
  } catch (const run::RunInputError& e) {
    std::fprintf(stderr, "wetgrain run: %s\n", e.what());
    code = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wetgrain run: error: %s\n", e.what());
    code = 1;
  }
  std::fflush(nullptr);
  _exit(code);
}

std::string point_args_text(const std::vector<std::string>& args) {
  std::string text;
  for (const std::string& a : args) text += a + "\n";
  return text;
}

// The statistics of a finished point (its stats.json), or the last line of its log when it failed.
void read_outcome(ChildRun& r) {
  if (r.ok()) {
    r.stats = run::RunStats::from_json(read_text(r.dir + "/stats.json"), r.dir + "/stats.json");
    return;
  }
  std::istringstream lines(read_text(r.dir + "/log.txt"));
  std::string line, last;
  while (std::getline(lines, line)) {
    if (!line.empty() && line.find("warning") == std::string::npos) last = line;
  }
  r.message = last.empty() ? "exit code " + std::to_string(r.exit_code) + " with no message (see " + r.dir + "/log.txt)" : last;
}

// A point's record (DIR/point.txt): its exit code and the child's own resources, written after it ran.
void write_point_record(const ChildRun& r) {
  std::ostringstream t;
  t << "exit_code " << r.exit_code << "\ncpu_seconds " << fmt(r.cpu_seconds) << "\nwall_seconds " << fmt(r.wall_seconds)
    << "\npeak_rss_kb " << fmt(r.peak_rss_kb) << "\n";
  io::write_file_atomically(r.dir + "/point.txt", t.str());
}

ChildRun read_point_record(const std::string& dir) {
  const std::string path = dir + "/point.txt";
  const std::string text = read_text(path);
  if (text.empty()) throw std::runtime_error(path + ": no record: the point was not run (wetgrain bench point " + dir + ")");
  ChildRun r;
  r.dir = dir;
  std::istringstream in(text);
  std::string key, value;
  bool have_exit = false;
  while (in >> key >> value) {
    if (key == "exit_code") {
      r.exit_code = std::stoi(value);
      have_exit = true;
    } else if (key == "cpu_seconds") {
      r.cpu_seconds = std::strtod(value.c_str(), nullptr);
    } else if (key == "wall_seconds") {
      r.wall_seconds = std::strtod(value.c_str(), nullptr);
    } else if (key == "peak_rss_kb") {
      r.peak_rss_kb = std::strtod(value.c_str(), nullptr);
    }
  }
  if (!have_exit) throw std::runtime_error(path + ": no exit_code line; expected the record `wetgrain bench point` writes");
  read_outcome(r);
  return r;
}

// Runs the point whose arguments are `args` in a forked child; its record goes to DIR/point.txt.
ChildRun execute_point(const std::vector<std::string>& args, const std::string& dir) {
  const std::string log = dir + "/log.txt";
  std::fflush(nullptr);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) run_child(args, log);
  int status = 0;
  struct rusage usage {};
  if (wait4(pid, &status, 0, &usage) < 0) throw std::runtime_error("wait4 failed");
  ChildRun r;
  r.dir = dir;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.cpu_seconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                  1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  r.peak_rss_kb = static_cast<double>(usage.ru_maxrss);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  write_point_record(r);
  read_outcome(r);
  return r;
}

// One point of a study: run (and its progress line "wetgrain bench LABEL ... ok, 0.12 s CPU" on
// stderr), planned, or read back from the record a workflow's job left (point_mode).
ChildRun run_point(const std::string& label, const std::string& scene, const std::vector<std::string>& sets,
                   const std::string& dir) {
  io::make_directories(dir);
  std::vector<std::string> args{"wetgrain", "run", scene, "--out", dir, "--quiet", "--overwrite"};
  for (const std::string& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  std::string command;
  for (const std::string& a : args) command += (a.find(' ') != std::string::npos ? "'" + a + "'" : a) + " ";
  const std::string args_text = point_args_text(args);
  if (point_mode == PointMode::collect) {
    if (read_text(dir + "/point.args") != args_text) {
      throw std::runtime_error(dir + "/point.args does not hold this study's point (" + command +
                               "): plan the study again (--points plan) and run its points");
    }
    return read_point_record(dir);
  }
  write_if_changed(dir + "/command.txt", command + "\n");
  write_if_changed(dir + "/point.args", args_text);
  if (point_mode == PointMode::plan) {
    planned_points.push_back(dir);
    ChildRun r;
    r.dir = dir;
    r.exit_code = -2;
    r.message = "planned, not run";
    return r;
  }
  std::fprintf(stderr, "wetgrain bench %s ... ", label.c_str());
  const ChildRun r = execute_point(args, dir);
  std::fprintf(stderr, "%s, %.2f s CPU\n", status_of(r).c_str(), r.cpu_seconds);
  return r;
}

// A point's directory name: its integrator and setting ("cvode rtol=1e-06" -> cvode_rtol_1e-06), so
// that a point keeps its directory when the sweep around it changes.
std::string point_name(const std::string& integrator, const std::string& setting) {
  std::string name = integrator + "_" + setting;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '_';
  }
  return name;
}

// The end of a study in plan mode: OUT/plan.txt lists its points' directories, one per line.
int finish_plan(const std::string& out) {
  std::string text;
  for (const std::string& d : planned_points) text += d + "\n";
  write_if_changed(out + "/plan.txt", text);
  std::printf("wetgrain bench: %zu points planned -> %s/plan.txt (run each with wetgrain bench point DIR, then --points collect)\n",
              planned_points.size(), out.c_str());
  return 0;
}

// `wetgrain bench point DIR`: runs one planned point (DIR/point.args), writes DIR/point.txt.
int point(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    throw CliError("expected: wetgrain bench point DIR (a point planned by a study's --points plan: DIR/point.args)");
  }
  const std::string dir = argv[1];
  std::vector<std::string> args;
  std::istringstream in(read_text(dir + "/point.args"));
  for (std::string line; std::getline(in, line);) args.push_back(line);
  if (args.size() < 5 || args[0] != "wetgrain" || args[1] != "run") {
    throw CliError(dir + "/point.args: missing or not a planned point; expected the lines 'wetgrain', 'run', SCENE, ... "
                   "written by wetgrain bench STUDY --points plan");
  }
  const auto at = std::find(args.begin(), args.end(), "--out");
  if (at == args.end() || at + 1 == args.end() || *(at + 1) != dir) {
    throw CliError(dir + "/point.args: its --out is not " + dir + "; expected the point's own directory");
  }
  const ChildRun r = execute_point(args, dir);
  std::printf("wetgrain bench point: %s: %s, %.2f s CPU\n", dir.c_str(), status_of(r).c_str(), r.cpu_seconds);
  return 0;
}

// A CSV file of numbers with a header row ('#' comment lines skipped).
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int index(const std::string& name) const {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (columns[k] == name) return static_cast<int>(k);
    }
    return -1;
  }
  std::vector<double> column(const std::string& name) const {
    std::vector<double> out;
    const int k = index(name);
    if (k < 0) return out;
    for (const auto& row : rows) out.push_back(row[static_cast<std::size_t>(k)]);
    return out;
  }
};

Table read_table(const std::string& path) {
  Table t;
  std::istringstream in(read_text(path));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::istringstream parts(line);
    std::string cell;
    while (std::getline(parts, cell, ',')) cells.push_back(cell);
    if (t.columns.empty()) {
      t.columns = cells;
      continue;
    }
    std::vector<double> row;
    for (const std::string& c : cells) row.push_back(std::strtod(c.c_str(), nullptr));
    row.resize(t.columns.size(), nan_value);
    t.rows.push_back(row);
  }
  return t;
}

double max_of(const std::vector<double>& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (double x : v) m = std::max(m, x);
  return m;
}

// Linear interpolation of (t, q) at time `at` (clamped to the ends).
double interpolate(const std::vector<double>& t, const std::vector<double>& q, double at) {
  if (t.empty()) return nan_value;
  if (at <= t.front()) return q.front();
  if (at >= t.back()) return q.back();
  const auto hi = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), at) - t.begin());
  const std::size_t lo = hi - 1;
  if (t[hi] == t[lo]) return q[hi];
  const double w = (at - t[lo]) / (t[hi] - t[lo]);
  return (1.0 - w) * q[lo] + w * q[hi];
}

// --- observables ---

const std::vector<std::string> trajectory_observables{"porosity", "l11", "l22", "mean_suction"};

// Trajectory error of each observable: max over the run's rows of |q - q_ref(t)| divided by
// max |q_ref| (relative to the observable's size; 0 when the reference is identically 0).
std::map<std::string, double> trajectory_errors(const Table& run, const Table& ref) {
  std::map<std::string, double> out;
  const std::vector<double> t = run.column("t"), tr = ref.column("t");
  for (const std::string& name : trajectory_observables) {
    const std::vector<double> q = run.column(name), qr = ref.column(name);
    if (q.empty() || qr.empty()) {
      out[name] = nan_value;
      continue;
    }
    double scale = 0.0, worst = 0.0;
    for (double x : qr) scale = std::max(scale, std::fabs(x));
    // Rows past the reference's end are not compared (a run that lands a step late).
    for (std::size_t k = 0; k < q.size(); ++k) {
      if (t[k] > tr.back() * (1.0 + 1e-9)) continue;
      worst = std::max(worst, std::fabs(q[k] - interpolate(tr, qr, t[k])));
    }
    out[name] = scale > 0.0 ? worst / scale : worst;
  }
  return out;
}

std::vector<Vec2> final_positions(const std::string& dir) {
  const SampleFile s = read_sample(dir + "/final.sample", 2650.0);
  return s.particles.position;
}

double position_error(const std::vector<Vec2>& x, const std::vector<Vec2>& ref) {
  if (x.size() != ref.size()) return nan_value;
  double worst = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) worst = std::max(worst, norm(x[k] - ref[k]));
  return worst;
}

// The closed-form two-grain head-on impact (linear spring-dashpot, K_N = K_D, no tangential
// motion, no global damping, dry, no boundary stress): positions at time T.
// Overlap d during contact: mu d'' + eta d' + K d = 0 from d = 0, d' = v0 (the approach speed at
// onset); underdamped: d = v0 e^{-zeta w0 t'} sin(w t') / w, contact ends at t' = pi / w with
// separation speed e v0, e = exp(-zeta pi / sqrt(1 - zeta^2)).
struct ImpactReference {
  std::vector<Vec2> positions;
  std::string description;
};

ImpactReference analytic_impact(const Scene& scene, double T) {
  const std::string origin = scene.source_path();
  ContactParameters law;
  try {
    law = run::resolve_law(scene);
  } catch (const SceneError& e) {
    throw CliError(e.what());
  }
  const double density = law.density;
  auto refuse = [&](const std::string& why) {
    throw CliError("--reference analytic: " + origin + ": " + why +
                   " (the closed form is a two-grain head-on impact on a linear spring-dashpot)");
  };
  if (scene.text("water.mode") != "dry") refuse("water.mode must be dry");
  if (law.unloading_stiffness != law.normal_stiffness) refuse("contact.unloading_stiffness must equal contact.normal_stiffness");
  if (law.global_damping != 0.0) refuse("contact.global_damping must be 0");
  if (scene.quantity("path.initial_p") != 0.0) refuse("path.initial_p must be 0");
  const SampleFile s = read_sample(scene.sample_path(), density);
  const Particles& p = s.particles;
  if (p.size() != 2) refuse("the sample must hold exactly 2 grains");
  const Vec2 axis = (1.0 / norm(p.position[1] - p.position[0])) * (p.position[1] - p.position[0]);
  const Vec2 dv = p.velocity[1] - p.velocity[0];
  const double v0 = -(dv.x * axis.x + dv.y * axis.y);  // approach speed
  const double side = std::fabs(dv.x * axis.y - dv.y * axis.x);
  if (!(v0 > 0.0) || side > 1e-12 * std::fabs(v0)) refuse("the grains must approach head-on");
  const double m1 = p.mass[0], m2 = p.mass[1], M = m1 + m2, mu = m1 * m2 / M;
  const Vec2 cm0 = (1.0 / M) * (m1 * p.position[0] + m2 * p.position[1]);
  const Vec2 vcm = (1.0 / M) * (m1 * p.velocity[0] + m2 * p.velocity[1]);
  const double R = p.radius[0] + p.radius[1];
  const double gap0 = norm(p.position[1] - p.position[0]) - R;
  if (!(gap0 > 0.0)) refuse("the grains must start apart");
  const double w0 = std::sqrt(law.normal_stiffness / mu);
  const double zeta = law.normal_damping / (2.0 * std::sqrt(law.normal_stiffness * mu));
  if (!(zeta < 1.0)) refuse("the contact must be underdamped (zeta < 1)");
  const double w = w0 * std::sqrt(1.0 - zeta * zeta);
  const double t_on = gap0 / v0, t_c = constants::pi / w;
  const double e = std::exp(-zeta * constants::pi / std::sqrt(1.0 - zeta * zeta));
  double d = 0.0;  // centre distance
  if (T <= t_on) {
    d = R + gap0 - v0 * T;
  } else if (T <= t_on + t_c) {
    const double tp = T - t_on;
    d = R - v0 * std::exp(-zeta * w0 * tp) * std::sin(w * tp) / w;
  } else {
    d = R + e * v0 * (T - t_on - t_c);
  }
  const Vec2 cm = cm0 + T * vcm;
  ImpactReference ref;
  ref.positions = {cm - (m2 / M * d) * axis, cm + (m1 / M * d) * axis};
  ref.description = "analytic (linear spring-dashpot, zeta = " + short_number(zeta) +
                    ", restitution " + short_number(e) + ", contact " + short_number(t_c) + " s)";
  return ref;
}

// --- shared option handling ---

std::vector<double> number_list(const po::variables_map& vm, const std::string& name, units::Dimension dim,
                                const std::vector<double>& fallback, bool allow_zero = false) {
  if (!vm.count(name)) return fallback;
  const std::string text = vm[name].as<std::string>();
  std::vector<double> out;
  std::istringstream parts(text);
  std::string piece;
  while (std::getline(parts, piece, ',')) {
    double v = nan_value;
    try {
      v = units::parse_quantity(piece, dim);
    } catch (const std::exception&) {
      v = nan_value;
    }
    if (!std::isfinite(v) || v < 0.0 || (v == 0.0 && !allow_zero)) {
      throw CliError("--" + name + " = '" + text + "': '" + piece + "' is not a " +
                     (allow_zero ? "non-negative" : "positive") + " number; expected a comma-separated list, e.g. --" +
                     name + " 1,2,4");
    }
    out.push_back(v);
  }
  if (out.empty()) throw CliError("--" + name + " = '" + text + "': expected a comma-separated list of numbers");
  return out;
}

struct Study {
  std::string scene_path;
  std::vector<std::string> sets;
  Scene scene;
  std::string out;
  double base_dt = 0.0;
  double output_interval = 0.0;
  int grains = 0;
  std::string observable;  // positions | trajectories
};

Study load_study(const po::variables_map& vm, const std::string& command) {
  Study s;
  if (!vm.count("scene")) throw CliError("--scene is required: wetgrain bench " + command + " --scene SCENE.ini --out DIR");
  if (!vm.count("out")) throw CliError("--out is required: wetgrain bench " + command + " --scene SCENE.ini --out DIR");
  s.scene_path = vm["scene"].as<std::string>();
  s.out = vm["out"].as<std::string>();
  if (vm.count("set")) s.sets = vm["set"].as<std::vector<std::string>>();
  try {
    s.scene = Scene::load(s.scene_path, s.sets);
    const ContactParameters law = ContactParameters::by_name(s.scene.text("material"));
    s.base_dt = s.scene.quantity_or("explicit.time_step", law.explicit_time_step);
    s.output_interval = s.scene.quantity("output.interval");
    s.scene.loading_path(law.friction);
    s.grains = static_cast<int>(read_sample(s.scene.sample_path(), 2650.0).particles.size());
  } catch (const SceneError& e) {
    throw CliError(e.what());
  } catch (const std::exception& e) {
    throw CliError(s.scene_path + ": " + e.what());
  }
  const std::string obs = vm["observable"].as<std::string>();
  if (obs != "auto" && obs != "positions" && obs != "trajectories") {
    throw CliError("--observable = '" + obs + "': expected auto, positions or trajectories");
  }
  s.observable = obs == "auto" ? (s.grains <= 100 ? "positions" : "trajectories") : obs;
  return s;
}

// A step that fits the output grid: interval / round(interval / dt), so that every run writes its
// rows (and ends) at the same times.
double fit_step(double dt, double interval) {
  const double n = std::max(1.0, std::round(interval / dt));
  return interval / n;
}

std::string plots_directory(const po::variables_map& vm) {
  if (vm.count("plots")) return vm["plots"].as<std::string>();
  const std::string exe = self_exe();  // build/wetgrain -> scripts/plots next to build/
  std::string dir = exe.substr(0, exe.find_last_of('/'));
  return dir.substr(0, dir.find_last_of('/')) + "/scripts/plots";
}

void draw(const po::variables_map& vm, const std::string& script, const std::string& out, const std::string& extra = "") {
  const std::string path = plots_directory(vm) + "/" + script;
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    std::fprintf(stderr, "wetgrain bench: no chart: %s not found (give --plots DIR)\n", path.c_str());
    return;
  }
  const std::string command = "gnuplot -e \"dir='" + out + "'" + extra + "\" '" + path + "'";
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "wetgrain bench: gnuplot failed on %s (the CSV is written)\n", path.c_str());
  }
}

// The error of a finished run against the study's reference.
struct Reference {
  std::string description;
  std::vector<Vec2> positions;
  Table trajectories;
  bool analytic = false;
  const Scene* scene = nullptr;
};

struct Errors {
  double error = nan_value;
  std::map<std::string, double> parts;
};

Errors measure(const Study& s, const Reference& ref, const ChildRun& r) {
  Errors e;
  if (!r.ok()) return e;
  if (s.observable == "positions") {
    std::vector<Vec2> target = ref.positions;
    if (ref.analytic) target = analytic_impact(*ref.scene, r.simulated_time()).positions;
    e.error = position_error(final_positions(r.dir), target);
  } else {
    e.parts = trajectory_errors(read_table(r.dir + "/timeseries.csv"), ref.trajectories);
    e.error = 0.0;
    for (const auto& kv : e.parts) {
      if (std::isfinite(kv.second)) e.error = std::max(e.error, kv.second);
    }
  }
  return e;
}

Reference reference_from_run(const Study& s, const ChildRun& r, const std::string& description) {
  if (point_mode == PointMode::plan) return {};  // nothing has run yet
  if (!r.ok()) {
    throw std::runtime_error("the reference run (" + description + ") failed: " + r.message + " (see " + r.dir + "/log.txt)");
  }
  Reference ref;
  ref.description = description;
  if (s.observable == "positions") {
    ref.positions = final_positions(r.dir);
  } else {
    ref.trajectories = read_table(r.dir + "/timeseries.csv");
  }
  return ref;
}

std::vector<std::string> with(std::vector<std::string> sets, std::initializer_list<std::string> more) {
  sets.insert(sets.end(), more.begin(), more.end());
  return sets;
}

std::string status_of(const ChildRun& r) {
  if (r.ok()) return "ok";
  if (r.message.find("diverged") != std::string::npos) return "blow-up";
  if (r.exit_code == 2) return "refused";
  return "failed";
}

std::string csv_text(std::string s) {
  for (char& c : s) {
    if (c == ',' || c == '\n' || c == '"') c = ';';
  }
  return s;
}

void add_common_options(po::options_description& o) {
  o.add_options()
      ("scene", po::value<std::string>(), "the scene file")
      ("out", po::value<std::string>(), "output directory")
      ("set", po::value<std::vector<std::string>>()->composing(), "override a scene key in every run (repeatable)")
      ("observable", po::value<std::string>()->default_value("auto"),
       "positions (final grain positions) | trajectories (porosity, l11, l22, mean suction) | auto (positions up to 100 grains)")
      ("plots", po::value<std::string>(), "directory of the gnuplot scripts (default: scripts/plots next to build/)")
      ("points", po::value<std::string>()->default_value("run"),
       "run (each point in turn) | plan (write each point's arguments and OUT/plan.txt for a workflow) | "
       "collect (the tables from the points a workflow ran)")
      ("help", "this help");
}

// --- work-precision ---

// The sweeps of a work-precision study, from its options.
struct WorkPrecisionPlan {
  std::string reference_kind;
  bool scale_atol = true, run_explicit = true, run_cvode = true, run_quasistatic = false;
  std::vector<double> steps, rtols, factors, alphas, increments;
  Reference analytic;
};

// --integrators: a comma list of the allowed names, each at most once, in the order given.
std::vector<std::string> integrator_list(const std::string& text, const std::vector<std::string>& allowed) {
  std::string choices;  // "explicit, cvode or quasistatic"
  for (std::size_t k = 0; k < allowed.size(); ++k) choices += (k == 0 ? "" : k + 1 == allowed.size() ? " or " : ", ") + allowed[k];
  std::vector<std::string> out;
  std::stringstream list(text);
  std::string name;
  while (std::getline(list, name, ',')) {
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      throw CliError("--integrators = '" + text + "': '" + name + "' is not " + choices);
    }
    if (std::find(out.begin(), out.end(), name) != out.end()) throw CliError("--integrators = '" + text + "': '" + name + "' twice");
    out.push_back(name);
  }
  if (out.empty()) throw CliError("--integrators = '" + text + "': expected a comma list of " + choices);
  return out;
}

WorkPrecisionPlan read_work_precision_plan(const po::variables_map& vm, const Study& s) {
  WorkPrecisionPlan plan;
  const std::string reference_kind = vm["reference"].as<std::string>();
  plan.reference_kind = reference_kind;
  plan.scale_atol = vm["scale-atol"].as<std::string>() == "true";
  if (vm["scale-atol"].as<std::string>() != "true" && vm["scale-atol"].as<std::string>() != "false") {
    throw CliError("--scale-atol = '" + vm["scale-atol"].as<std::string>() + "': expected true or false");
  }
  if (reference_kind != "analytic" && reference_kind != "cvode" && reference_kind != "explicit") {
    throw CliError("--reference = '" + reference_kind + "': expected analytic, cvode or explicit");
  }
  const std::vector<std::string> which =
      integrator_list(vm["integrators"].as<std::string>(), {"explicit", "cvode", "quasistatic"});
  const auto chosen = [&](const char* name) { return std::find(which.begin(), which.end(), name) != which.end(); };
  plan.run_explicit = chosen("explicit");
  plan.run_cvode = chosen("cvode");
  plan.run_quasistatic = chosen("quasistatic");
  plan.increments = number_list(vm, "increments", units::Dimension::time,
                                {s.output_interval, s.output_interval / 4, s.output_interval / 16, s.output_interval / 64});
  std::sort(plan.increments.begin(), plan.increments.end(), std::greater<>());
  for (double h : plan.increments) {
    if (!(h > 0.0)) throw CliError("--increments: " + short_number(h) + " s is not positive");
  }
  if (reference_kind == "cvode" && !plan.run_cvode) throw CliError("--reference = cvode needs cvode in --integrators");
  if (reference_kind == "explicit" && !plan.run_explicit) throw CliError("--reference = explicit needs explicit in --integrators");
  std::vector<double>& steps = plan.steps;
  steps = number_list(vm, "steps", units::Dimension::time,
                      {2 * s.base_dt, s.base_dt, s.base_dt / 2, s.base_dt / 4, s.base_dt / 8, s.base_dt / 16});
  for (double& dt : steps) dt = fit_step(dt, s.output_interval);
  std::sort(steps.begin(), steps.end(), std::greater<>());
  std::vector<double>& rtols = plan.rtols;
  rtols = number_list(vm, "rtols", units::Dimension::dimensionless, {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10});
  std::sort(rtols.begin(), rtols.end(), std::greater<>());
  for (double r : rtols) {
    if (!(r < 1.0)) throw CliError("--rtols: " + short_number(r) + " is not below 1");
  }
  plan.factors = number_list(vm, "density-scaling", units::Dimension::dimensionless, {4, 16, 100});
  for (double f : plan.factors) {
    if (f < 1.0) throw CliError("--density-scaling: " + short_number(f) + " is below 1; expected factors >= 1");
  }
  plan.alphas = number_list(vm, "local-damping", units::Dimension::dimensionless, {0.1, 0.7});
  for (double a : plan.alphas) {
    if (!(a < 1.0)) throw CliError("--local-damping: " + short_number(a) + " is not below 1; expected 0 <= alpha < 1");
  }
  if (reference_kind == "analytic") {
    analytic_impact(s.scene, 0.0);  // refuses a scene without a closed form, before any run
    plan.analytic.analytic = true;
    plan.analytic.scene = &s.scene;
    plan.analytic.description = analytic_impact(s.scene, 0.0).description;
  }
  return plan;
}

struct WorkPoint {
  std::string integrator, setting;
  double parameter;
  std::vector<std::string> sets;
  ChildRun result;
};

std::vector<WorkPoint> work_points(const Study& s, const WorkPrecisionPlan& plan) {
  std::vector<WorkPoint> points;
  const std::string allow = "explicit.allow_unstable=true";
  if (plan.run_explicit) {
    for (double dt : plan.steps) {
      points.push_back({"explicit", "dt=" + short_number(dt), dt,
                        with(s.sets, {"integrator=explicit", "explicit.time_step=" + fmt(dt) + "s", allow}), {}});
    }
    for (double f : plan.factors) {
      const double dt = fit_step(s.base_dt * std::sqrt(f), s.output_interval);
      points.push_back({"explicit_density_scaled", "f=" + short_number(f) + " dt=" + short_number(dt), f,
                        with(s.sets, {"integrator=explicit", "explicit.time_step=" + fmt(dt) + "s",
                                      "explicit.density_scaling=" + fmt(f), allow}),
                        {}});
    }
    for (double a : plan.alphas) {
      points.push_back({"explicit_local_damping", "alpha=" + short_number(a) + " dt=" + short_number(s.base_dt), a,
                        with(s.sets, {"integrator=explicit", "explicit.time_step=" + fmt(s.base_dt) + "s",
                                      "explicit.local_damping=" + fmt(a), allow}),
                        {}});
    }
  }
  if (plan.run_quasistatic) {
    // The overdamped increments' accuracy is their length (backward Euler in path time): the
    // largest increment is swept (the output rows cut it too).
    for (double h : plan.increments) {
      points.push_back({"quasistatic", "h=" + short_number(h), h,
                        with(s.sets, {"integrator=quasistatic", "quasistatic.max_increment=" + fmt(h) + "s",
                                      "quasistatic.initial_increment=" + fmt(std::min(h, 1e-7)) + "s"}),
                        {}});
    }
  }
  if (plan.run_cvode) {
    for (double r : plan.rtols) {
      // The absolute tolerance follows: atol_position = rtol x 1 um (the scene default 1e-12 m at the
      // default rtol 1e-6), else the tightest runs stop at the fixed atol's floor.
      std::vector<std::string> cv = with(s.sets, {"integrator=cvode", "cvode.rtol=" + fmt(r)});
      if (plan.scale_atol) cv.push_back("cvode.atol_position=" + fmt(r * 1e-6) + "m");
      points.push_back({"cvode", "rtol=" + short_number(r), r, cv, {}});
    }
  }
  return points;
}

void run_work_points(const Study& s, std::vector<WorkPoint>& points) {
  for (WorkPoint& p : points) {
    p.result = run_point("work-precision: " + p.integrator + " " + p.setting, s.scene_path, p.sets,
                         s.out + "/runs/" + point_name(p.integrator, p.setting));
  }
}

// The tightest finished run of `kind` ("explicit": the plain explicit sweep), or null.
const WorkPoint* tightest_run(const std::vector<WorkPoint>& points, const std::string& kind) {
  const WorkPoint* tight = nullptr;
  for (const WorkPoint& p : points) {
    if (p.integrator == kind && p.result.ok() && (tight == nullptr || p.parameter < tight->parameter)) tight = &p;
  }
  return tight;
}

Reference choose_reference(const Study& s, const WorkPrecisionPlan& plan, const std::vector<WorkPoint>& points) {
  if (plan.reference_kind == "analytic") return plan.analytic;
  if (point_mode == PointMode::plan) return {};
  const WorkPoint* tight = tightest_run(points, plan.reference_kind);
  if (tight == nullptr) throw std::runtime_error("no " + plan.reference_kind + " run finished: no reference (see " + s.out + "/runs)");
  return reference_from_run(s, tight->result, "the tightest " + plan.reference_kind + " run (" + tight->setting + ", " +
                                                  tight->result.dir + ")");
}

std::string work_precision_csv(const Study& s, const Reference& ref, const std::vector<WorkPoint>& points) {
  // Both tightest runs as second opinions: the explicit scheme and CVODE need not converge to
  // the same limit (their formulations differ where the model is non-smooth).
  std::map<std::string, Reference> tightest;
  for (const std::string kind : {"explicit", "cvode"}) {
    if (const WorkPoint* tight = tightest_run(points, kind)) tightest[kind] = reference_from_run(s, tight->result, kind);
  }
  auto error_against = [&](const std::string& kind, const ChildRun& r) {
    return tightest.count(kind) ? measure(s, tightest.at(kind), r).error : nan_value;
  };
  // work_precision.csv
  std::ostringstream csv;
  csv << "# wetgrain bench work-precision --scene " << s.scene_path;
  for (const std::string& x : s.sets) csv << " --set '" << x << "'";
  csv << "\n# observable: " << s.observable
      << (s.observable == "positions" ? " (error: largest distance of a grain's final position from the reference's, m)"
                                      : " (error: max over porosity; l11; l22; mean_suction of max_t |q - q_ref| / max |q_ref|)")
      << "\n# reference: " << ref.description << "\n# cpu_seconds: getrusage of the child run (user + system); "
      << "one run each on a shared 2-core machine\n";
  csv << "integrator,setting,parameter,error,cpu_seconds,rhs_evaluations,steps,status,wall_seconds,peak_rss_kb,"
         "simulated_time,err_porosity,err_l11,err_l22,err_mean_suction,events,newton_convergence_failures,"
         "error_test_failures,klu_factorisations,error_vs_tightest_explicit,error_vs_tightest_cvode,run_dir,message\n";
  for (const WorkPoint& p : points) {
    const ChildRun& r = p.result;
    const Errors e = measure(s, ref, r);
    auto part = [&](const char* k) { return e.parts.count(k) ? fmt(e.parts.at(k)) : std::string("nan"); };
    const double events = r.event(&MechanicsEventCounts::contact_onsets) + r.event(&MechanicsEventCounts::contact_losses) + r.event(&MechanicsEventCounts::unloadings) +
                          r.event(&MechanicsEventCounts::reloadings) + r.event(&MechanicsEventCounts::slips) + r.event(&MechanicsEventCounts::sticks) + r.event(&MechanicsEventCounts::menisci_formed) +
                          r.event(&MechanicsEventCounts::menisci_ruptured) + r.event(&MechanicsEventCounts::neighbour_rebuilds);
    csv << p.integrator << ',' << p.setting << ',' << fmt(p.parameter) << ',' << fmt(e.error) << ','
        << fmt(r.cpu_seconds) << ',' << fmt(r.count(&run::RunStats::rhs_evaluations)) << ',' << fmt(r.count(&run::RunStats::steps)) << ','
        << status_of(r) << ',' << fmt(r.wall_seconds) << ',' << fmt(r.peak_rss_kb) << ','
        << fmt(r.simulated_time()) << ',' << part("porosity") << ',' << part("l11") << ',' << part("l22") << ','
        << part("mean_suction") << ',' << fmt(p.integrator == "cvode" ? events : nan_value) << ','
        << fmt(r.cvode(&CvodeStats::newton_convergence_failures)) << ',' << fmt(r.cvode(&CvodeStats::error_test_failures)) << ','
        << fmt(r.cvode(&CvodeStats::klu_factorisations)) << ',' << fmt(error_against("explicit", r)) << ','
        << fmt(error_against("cvode", r)) << ',' << r.dir << ',' << csv_text(r.message) << "\n";
  }
  return csv.str();
}

// convergence.csv: observed orders between neighbouring points of each sweep.
std::string convergence_csv(const Study& s, const Reference& ref, const std::vector<WorkPoint>& points) {
  std::ostringstream conv;
  conv << "# observed order between neighbouring points: log(e1/e2) / log(p1/p2), p = dt (explicit), rtol (cvode) or "
          "the largest increment (quasistatic: backward Euler, 1 expected where the path is smooth)\n"
       << "# expected: explicit 2 without dashpots (central differences), 1 with the contact dashpots (they see the\n"
       << "# lagged half-step velocity) or with stick/slip switching inside steps; cvode: error proportional to rtol (1)\n"
       << "# reference: " << ref.description << "\n";
  conv << "integrator,parameter,error,observed_order\n";
  std::ostringstream fitted;
  for (const std::string kind : {"explicit", "cvode", "quasistatic"}) {
    double prev_p = nan_value, prev_e = nan_value;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (const WorkPoint& p : points) {
      if (p.integrator != kind) continue;
      const double e = measure(s, ref, p.result).error;
      double order = nan_value;
      if (std::isfinite(prev_e) && std::isfinite(e) && e > 0.0 && prev_e > 0.0) order = std::log(prev_e / e) / std::log(prev_p / p.parameter);
      // The reference's own point has error 0 (or the reference itself): no order there.
      conv << kind << ',' << fmt(p.parameter) << ',' << fmt(e) << ',' << fmt(order) << "\n";
      prev_p = p.parameter;
      prev_e = e;
      if (std::isfinite(e) && e > 0.0) {
        const double x = std::log(p.parameter), y = std::log(e);
        sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
      }
    }
    if (n >= 2) {
      fitted << "# least-squares order of " << kind << " over its sweep: "
             << short_number((n * sxy - sx * sy) / (n * sxx - sx * sx)) << " (" << n << " points)\n";
    }
  }
  conv << fitted.str();
  return conv.str();
}

int work_precision(int argc, char** argv) {
  po::options_description options(
      "wetgrain bench work-precision --scene SCENE --out DIR: error against CPU seconds and RHS evaluations\n"
      "for the explicit scheme over a sweep of steps, CVODE over a sweep of rtol, and the explicit scheme's\n"
      "density-scaled and locally damped variants. Options");
  add_common_options(options);
  options.add_options()
      ("steps", po::value<std::string>(), "explicit steps, comma-separated (default: the scene's step x 2, 1, 1/2 ... 1/16)")
      ("rtols", po::value<std::string>(), "CVODE relative tolerances (default 1e-3,...,1e-10)")
      ("density-scaling", po::value<std::string>(), "density-scaling factors f, each run at the scene's step x sqrt(f) (default 4,16,100)")
      ("local-damping", po::value<std::string>(), "Cundall local damping alphas, each at the scene's step (default 0.1,0.7)")
      ("integrators", po::value<std::string>()->default_value("explicit,cvode"),
       "which to run: a comma list of explicit, cvode, quasistatic")
      ("increments", po::value<std::string>(), "quasistatic: the largest increments swept (default: the output interval / 1, 4, 16, 64)")
      ("reference", po::value<std::string>()->default_value("cvode"),
       "analytic (two-grain impact) | cvode (the tightest CVODE run) | explicit (the smallest explicit step)")
      ("scale-atol", po::value<std::string>()->default_value("true"),
       "true: each CVODE run's cvode.atol_position = rtol x 1 um (the default 1e-12 m at rtol 1e-6); false: the scene's");
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm)) return 0;
  set_point_mode(vm);
  Study s = load_study(vm, "work-precision");
  const WorkPrecisionPlan plan = read_work_precision_plan(vm, s);
  io::make_directories(s.out + "/runs");
  std::vector<WorkPoint> points = work_points(s, plan);
  run_work_points(s, points);
  if (point_mode == PointMode::plan) return finish_plan(s.out);
  const Reference ref = choose_reference(s, plan, points);
  io::write_file_atomically(s.out + "/work_precision.csv", work_precision_csv(s, ref, points));
  io::write_file_atomically(s.out + "/convergence.csv", convergence_csv(s, ref, points));
  const bool any_cvode = std::any_of(points.begin(), points.end(),
                                     [](const WorkPoint& p) { return p.integrator == "cvode" && p.result.ok(); });
  draw(vm, "bench_work_precision.gp", s.out, any_cvode ? "" : "; has_cvode=0");
  std::printf("wetgrain bench work-precision: %zu runs -> %s/work_precision.csv, convergence.csv\n", points.size(), s.out.c_str());
  return 0;
}

// --- stability ---

int stability(int argc, char** argv) {
  po::options_description options(
      "wetgrain bench stability --scene SCENE --out DIR: the explicit scheme above its step (energy growth,\n"
      "time to blow-up) and CVODE at loose tolerances and long maximum steps (failures, events, error). Options");
  add_common_options(options);
  options.add_options()
      ("factors", po::value<std::string>(), "explicit steps as multiples of the scene's step (default 1,2,4,6,8,10,12,16,24)")
      ("rtols", po::value<std::string>(), "CVODE relative tolerances (default 1e-1,1e-2,1e-3,1e-4)")
      ("max-steps", po::value<std::string>(), "CVODE maximum steps, 0 = unlimited (default 0,1e-6s,1e-7s)")
      ("atols", po::value<std::string>(), "CVODE cvode.atol_position values (default: the scene's only)")
      ("reference-rtol", po::value<std::string>()->default_value("1e-8"), "the reference: CVODE at this rtol")
      ("integrators", po::value<std::string>()->default_value("explicit,cvode"), "which to run: explicit, cvode or both");
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm)) return 0;
  set_point_mode(vm);
  Study s = load_study(vm, "stability");
  const std::vector<double> factors = number_list(vm, "factors", units::Dimension::dimensionless, {1, 2, 4, 6, 8, 10, 12, 16, 24});
  const std::vector<double> rtols = number_list(vm, "rtols", units::Dimension::dimensionless, {1e-1, 1e-2, 1e-3, 1e-4});
  for (double r : rtols) {
    if (!(r < 1.0)) throw CliError("--rtols: " + short_number(r) + " is not below 1");
  }
  const std::vector<double> max_steps = number_list(vm, "max-steps", units::Dimension::time, {0, 1e-6, 1e-7}, true);
  const std::vector<double> atols = number_list(vm, "atols", units::Dimension::length, {0.0});
  const std::vector<double> ref_rtol = number_list(vm, "reference-rtol", units::Dimension::dimensionless, {1e-8});
  if (ref_rtol.size() != 1 || !(ref_rtol[0] < 1.0)) throw CliError("--reference-rtol: expected one number below 1");
  const std::string which = vm["integrators"].as<std::string>();
  if (which != "explicit" && which != "cvode" && which != "explicit,cvode" && which != "cvode,explicit") {
    throw CliError("--integrators = '" + which + "': expected explicit, cvode or explicit,cvode");
  }
  io::make_directories(s.out + "/runs");
  const ChildRun ref_run = run_point("stability: reference, CVODE rtol " + short_number(ref_rtol[0]), s.scene_path,
                                     with(s.sets, {"integrator=cvode", "cvode.rtol=" + fmt(ref_rtol[0])}), s.out + "/runs/reference");
  Reference ref = reference_from_run(s, ref_run, "CVODE rtol " + short_number(ref_rtol[0]) + " (" + ref_run.dir + ")");
  const double ref_ke = max_of(read_table(ref_run.dir + "/timeseries.csv").column("kinetic_energy"));
  const double ref_slips = ref_run.event(&MechanicsEventCounts::slips), ref_sticks = ref_run.event(&MechanicsEventCounts::sticks);
  const double ref_flicker = ref_run.event(&MechanicsEventCounts::contact_onsets) + ref_run.event(&MechanicsEventCounts::contact_losses);

  std::ostringstream csv;
  csv << "# wetgrain bench stability --scene " << s.scene_path;
  for (const std::string& x : s.sets) csv << " --set '" << x << "'";
  csv << "\n# reference: " << ref.description << "; error as in work_precision.csv (observable " << s.observable << ")\n"
      << "# energy_growth: largest kinetic energy of the run / the reference's; time_to_blowup: the simulated time at\n"
      << "# which the explicit scheme's divergence check fired (a grain moving > 5 % of the smallest radius in a step)\n"
      << "# chatter: (slips + sticks) / the reference's; flicker: contact onsets + losses (the reference's below)\n"
      << "# reference events: slips " << fmt(ref_slips) << ", sticks " << fmt(ref_sticks) << ", onsets+losses " << fmt(ref_flicker) << "\n";
  csv << "integrator,setting,dt_or_rtol,max_step,atol_position,status,error,energy_growth,time_to_blowup,cpu_seconds,steps,"
         "rhs_evaluations,newton_convergence_failures,error_test_failures,chatter,flicker,warnings,run_dir,message\n";
  int index = 0;
  auto row = [&](const std::string& integrator, const std::string& setting, double param, double max_step, double atol,
                 const std::vector<std::string>& sets) {
    ++index;
    const ChildRun r = run_point("stability: " + integrator + " " + setting, s.scene_path, sets,
                                 s.out + "/runs/" + point_name(integrator, setting));
    const Errors e = measure(s, ref, r);
    double growth = nan_value, blowup = nan_value;
    if (r.ok()) growth = max_of(read_table(r.dir + "/timeseries.csv").column("kinetic_energy")) / ref_ke;
    const std::size_t at = r.message.find("diverged at t = ");
    if (at != std::string::npos) blowup = std::strtod(r.message.c_str() + at + 16, nullptr);
    const bool cv = integrator == "cvode";
    csv << integrator << ',' << setting << ',' << fmt(param) << ',' << fmt(max_step) << ',' << fmt(atol) << ',' << status_of(r) << ','
        << fmt(e.error) << ',' << fmt(growth) << ',' << fmt(blowup) << ',' << fmt(r.cpu_seconds) << ','
        << fmt(r.count(&run::RunStats::steps)) << ',' << fmt(r.count(&run::RunStats::rhs_evaluations)) << ',' << fmt(r.cvode(&CvodeStats::newton_convergence_failures))
        << ',' << fmt(r.cvode(&CvodeStats::error_test_failures)) << ','
        << fmt(cv ? (r.event(&MechanicsEventCounts::slips) + r.event(&MechanicsEventCounts::sticks)) / (ref_slips + ref_sticks) : nan_value) << ','
        << fmt(cv ? (r.event(&MechanicsEventCounts::contact_onsets) + r.event(&MechanicsEventCounts::contact_losses)) : nan_value) << ','
        << fmt(r.cvode(&CvodeStats::warnings)) << ',' << r.dir << ',' << csv_text(r.message) << "\n";
  };
  if (which.find("explicit") != std::string::npos) {
    for (double f : factors) {
      const double dt = f * s.base_dt;
      row("explicit", "dt=" + short_number(dt), dt, nan_value, nan_value,
          with(s.sets, {"integrator=explicit", "explicit.time_step=" + fmt(dt) + "s", "explicit.allow_unstable=true"}));
    }
  }
  if (which.find("cvode") != std::string::npos) {
    for (double a : atols) {
      for (double h : max_steps) {
        for (double r : rtols) {
          std::vector<std::string> sets = with(s.sets, {"integrator=cvode", "cvode.rtol=" + fmt(r), "cvode.max_step=" + fmt(h) + "s"});
          if (a > 0.0) sets.push_back("cvode.atol_position=" + fmt(a) + "m");
          const double atol = a > 0.0 ? a : s.scene.quantity("cvode.atol_position");
          row("cvode", "rtol=" + short_number(r) + " max_step=" + (h > 0 ? short_number(h) : std::string("none")) +
                           " atol=" + short_number(atol), r, h, atol, sets);
        }
      }
    }
  }
  if (point_mode == PointMode::plan) return finish_plan(s.out);
  io::write_file_atomically(s.out + "/stability.csv", csv.str());
  draw(vm, "bench_stability.gp", s.out);
  std::printf("wetgrain bench stability: %d runs -> %s/stability.csv\n", index + 1, s.out.c_str());
  return 0;
}

// --- large samples for cost measurements ---

// A dense hexagonal lattice of equal grains (diameter 40 um, the mean of the paper's three) with
// every neighbour pair overlapping by about the equilibrium overlap under p and s, jittered by a
// fraction of it, cut to the N sites nearest the centre (a round cluster), then a short explicit
// relaxation at (p, s) with the material's damping. Contacts and menisci like a sample's (six per
// grain), made in seconds: for cost measurements only, not a point-A sample.
SampleFile lattice_sample(int grains, unsigned seed, double relax_time, const ContactParameters& law, double p,
                          double suction) {
  const double r = 20e-6;
  const double overlap = 1e-9;  // ~ (capillary + boundary force) / K_N for the stiff grains
  const double a = 2.0 * r - overlap;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.25 * overlap, 0.25 * overlap);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(grains)) * 1.2)) + 2;
  std::vector<Vec2> sites;
  for (int j = -side; j <= side; ++j) {
    for (int i = -side; i <= side; ++i) {
      sites.push_back({(i + 0.5 * (j & 1)) * a, j * a * std::sqrt(3.0) / 2.0});
    }
  }
  std::stable_sort(sites.begin(), sites.end(), [](const Vec2& u, const Vec2& v) { return norm(u) < norm(v); });
  GranularModel m;
  for (int k = 0; k < grains; ++k) m.particles.add(sites[static_cast<std::size_t>(k)] + Vec2{jitter(rng), jitter(rng)}, r, law.density);
  m.settings.law = law;
  m.settings.water_mode = WaterMode::uniform;
  m.settings.suction = suction;
  m.settings.friction = law.friction;
  m.thickness = m.particles.mean_diameter();
  m.stress.p = p;
  m.update_neighbours(true);
  m.update_boundary();
  m.evaluate_explicit_forces(0.0);
  m.update_boundary();
  ExplicitScheme scheme(m, law.explicit_time_step);
  double t = 0.0;
  while (t < relax_time) {
    scheme.step(t);
    t = static_cast<double>(scheme.steps()) * law.explicit_time_step;
  }
  SampleFile out;
  out.particles = m.particles;
  for (auto& v : out.particles.velocity) v = {};
  for (auto& w : out.particles.spin) w = 0.0;
  out.contacts = m.contacts;
  const SampleMeasures ms = m.measure();
  std::ostringstream h;
  h << "NOT a point-A sample: for cost measurements (wetgrain bench make-sample). Hexagonal lattice of " << grains
    << " equal 40 um grains, seed " << seed << ", overlap " << overlap << " m, jitter +-" << 0.25 * overlap
    << " m, relaxed " << relax_time << " s at p = " << p << " Pa, s = " << suction << " Pa (material " << law.name
    << "); kinetic energy " << ms.kinetic_energy << " J, unbalanced force ratio " << m.unbalanced_force_ratio()
    << ", porosity " << ms.boundary.porosity;
  out.header.push_back("wetgrain sample (docs/theory/mechanics.md, Point A)");
  out.header.push_back(h.str());
  return out;
}

int make_sample(int argc, char** argv) {
  po::options_description options(
      "wetgrain bench make-sample --grains N --out FILE: a large sample in seconds for cost measurements\n"
      "(hexagonal lattice of equal grains with jitter and a short relaxation; not a point-A sample). Options");
  options.add_options()
      ("grains", po::value<int>()->default_value(1000), "number of grains")
      ("seed", po::value<unsigned>()->default_value(1), "seed of the jitter")
      ("relax", po::value<std::string>()->default_value("2us"), "relaxation time at p and s")
      ("out", po::value<std::string>(), "sample file to write (required)")
      ("help", "this help");
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm)) return 0;
  if (!vm.count("out")) throw CliError("--out is required (the sample file to write)");
  const int grains = vm["grains"].as<int>();
  if (grains < 3) throw CliError("--grains = " + std::to_string(grains) + ": expected at least 3");
  const double relax = quantity_option(vm, "relax", units::Dimension::time);
  if (!(relax >= 0.0)) throw CliError("--relax: expected a non-negative time");
  const SampleFile s = lattice_sample(grains, vm["seed"].as<unsigned>(), relax, ContactParameters::stiff(), 2e3, 90e3);
  io::write_file_atomically(vm["out"].as<std::string>(), format_sample(s));
  std::printf("%s\n", s.header.back().c_str());
  return 0;
}

// --- cost scaling ---

// Least-squares slope of log y against log x over the points with x >= from (finite, positive
// y): the exponent of a power law y ~ x^k; NaN with fewer than two points.
double power_exponent(const std::vector<double>& x, const std::vector<double>& y, double from) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!(x[k] >= from) || !(y[k] > 0.0) || !std::isfinite(y[k])) continue;
    const double lx = std::log(x[k]), ly = std::log(y[k]);
    n += 1;
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  if (n < 2 || sxx * n - sx * sx <= 0.0) return nan_value;
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

int scaling(int argc, char** argv) {
  po::options_description options(
      "wetgrain bench scaling --out DIR: CPU and wall time per simulated second, per step, and peak memory per\n"
      "grain against the number of grains, on lattice samples (make-sample) and a short loading ramp, for every\n"
      "integrator; the fitted exponents in DIR/exponents.csv. Options");
  options.add_options()
      ("out", po::value<std::string>(), "output directory")
      ("grains", po::value<std::string>()->default_value("100,300,1000,3000,10000"), "sample sizes")
      ("integrators", po::value<std::string>()->default_value("explicit,cvode,ida,quasistatic"),
       "which to run: a comma list of explicit, cvode, ida, quasistatic")
      ("cvode-grains", po::value<std::string>(), "sizes CVODE is run on (default: every --grains)")
      ("ida-grains", po::value<std::string>(), "sizes IDA is run on (default: every --grains)")
      ("quasistatic-grains", po::value<std::string>(), "sizes the quasi-static integrator is run on (default: every --grains)")
      ("segment", po::value<std::string>()->default_value("ramp 2us p=2.2kPa"), "the path of every run")
      ("set", po::value<std::vector<std::string>>()->composing(), "override a scene key in every run (repeatable)")
      ("plots", po::value<std::string>(), "directory of the gnuplot scripts")
      ("points", po::value<std::string>()->default_value("run"), "run | plan | collect (as in work-precision)")
      ("help", "this help");
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm)) return 0;
  set_point_mode(vm);
  if (!vm.count("out")) throw CliError("--out is required: wetgrain bench scaling --out DIR");
  const std::string out = vm["out"].as<std::string>();
  const std::vector<double> sizes = number_list(vm, "grains", units::Dimension::dimensionless, {});
  for (double n : sizes) {
    if (n < 3 || n != std::floor(n)) throw CliError("--grains: " + short_number(n) + " is not a whole number of at least 3");
  }
  const std::vector<std::string> integrators =
      integrator_list(vm["integrators"].as<std::string>(), {"explicit", "cvode", "ida", "quasistatic"});
  std::map<std::string, std::vector<double>> sizes_of;
  for (const std::string& k : integrators) {
    sizes_of[k] = k == "explicit" ? sizes : number_list(vm, k + "-grains", units::Dimension::dimensionless, sizes);
  }
  const std::string segment = vm["segment"].as<std::string>();
  std::vector<std::string> sets = vm.count("set") ? vm["set"].as<std::vector<std::string>>() : std::vector<std::string>{};
  sets.push_back("path.segment=" + segment);
  io::make_directories(out + "/samples");
  io::make_directories(out + "/runs");
  std::ostringstream csv;
  csv << "# wetgrain bench scaling: lattice samples (wetgrain bench make-sample), uniform water s = 90 kPa, path '" << segment
      << "'\n# cpu_seconds: getrusage of the child run; peak_rss_kb: its ru_maxrss; one run each on a shared 2-core machine;"
         " normal_branch: CVODE's and IDA's (stats.json cvode_normal_branch: events or error_control); linear_solver: their LU"
         " (stats.json cvode_linear_solver: klu or umfpack)\n";
  csv << "integrator,grains,cpu_seconds,wall_seconds,steps,rhs_evaluations,simulated_time,cpu_per_simulated_second,"
         "wall_per_simulated_second,cpu_per_step,peak_rss_kb,rss_per_grain_kb,contacts,normal_branch,linear_solver,status,run_dir,"
         "message\n";
  struct Row {
    double grains, cpu_per_step, cpu_per_second, rss;
  };
  std::map<std::string, std::vector<Row>> rows;
  for (double n : sizes) {
    const int grains = static_cast<int>(n);
    const std::string sample = out + "/samples/lattice_" + std::to_string(grains) + ".sample";
    const std::string scene = out + "/samples/lattice_" + std::to_string(grains) + ".ini";
    struct stat st {};
    if (stat(sample.c_str(), &st) != 0) {
      if (point_mode == PointMode::collect) throw std::runtime_error(sample + ": missing; plan the study first (--points plan)");
      std::fprintf(stderr, "wetgrain bench scaling: making %d grains ... ", grains);
      const auto t0 = std::chrono::steady_clock::now();
      io::write_file_atomically(sample, format_sample(lattice_sample(grains, 1, 2e-6, ContactParameters::stiff(), 2e3, 90e3)));
      std::fprintf(stderr, "%.1f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const SampleFile loaded = read_sample(sample, 2650.0);
    write_if_changed(scene, "# cost-scaling scene (wetgrain bench scaling); the lattice sample is not a point A\n"
                            "title = cost scaling, " + std::to_string(grains) + " grains\nsample = " +
                                sample.substr(sample.find_last_of('/') + 1) +
                                "\nmaterial = stiff\n\n[water]\nmode = uniform\n\n[path]\ninitial_p = 2kPa\n"
                                "initial_suction = 90kPa\nsegment = hold 1us min=1us\n\n[output]\ninterval = 1us\n");
    for (const std::string& integrator : integrators) {
      const std::vector<double>& only = sizes_of[integrator];
      if (std::find(only.begin(), only.end(), n) == only.end()) continue;
      const std::string dir = out + "/runs/" + integrator + "_" + std::to_string(grains);
      const ChildRun r = run_point("scaling: " + integrator + ", " + std::to_string(grains) + " grains", scene,
                                   with(sets, {"integrator=" + integrator}), dir);
      const double simulated = r.simulated_time(), steps = r.count(&run::RunStats::steps);
      csv << integrator << ',' << grains << ',' << fmt(r.cpu_seconds) << ',' << fmt(r.wall_seconds) << ',' << fmt(steps) << ','
          << fmt(r.count(&run::RunStats::rhs_evaluations)) << ',' << fmt(simulated) << ',' << fmt(r.cpu_seconds / simulated) << ','
          << fmt(r.wall_seconds / simulated) << ',' << fmt(r.cpu_seconds / steps) << ',' << fmt(r.peak_rss_kb) << ','
          << fmt(r.peak_rss_kb / grains) << ',' << loaded.contacts.size() << ','
          << (r.stats && r.stats->cvode ? r.stats->cvode->normal_branch : std::string()) << ','
          << (r.stats && r.stats->cvode ? r.stats->cvode->linear_solver : std::string()) << ',' << status_of(r) << ','
          << dir << ',' << csv_text(r.message) << "\n";
      if (r.ok()) rows[integrator].push_back({n, r.cpu_seconds / steps, r.cpu_seconds / simulated, r.peak_rss_kb});
    }
  }
  if (point_mode == PointMode::plan) return finish_plan(out);
  io::write_file_atomically(out + "/scaling.csv", csv.str());
  // The exponents: over every size, and over the sizes from 1 000 grains (where the fixed costs
  // of a run no longer hide the growth).
  std::ostringstream ex;
  ex << "# wetgrain bench scaling: least-squares exponent k of y ~ N^k (log-log), from scaling.csv's ok rows\n"
        "integrator,quantity,from_grains,to_grains,points,exponent\n";
  for (const std::string& integrator : integrators) {
    for (const double from : {0.0, 1000.0}) {
      std::vector<Row> fit;  // the ok rows from `from` grains on, in increasing size
      for (const Row& r : rows[integrator]) {
        if (r.grains >= from) fit.push_back(r);
      }
      if (fit.size() < 2) continue;
      std::sort(fit.begin(), fit.end(), [](const Row& a, const Row& b) { return a.grains < b.grains; });
      std::vector<double> n;
      for (const Row& r : fit) n.push_back(r.grains);
      for (const auto& [name, field] : {std::pair<const char*, double Row::*>{"cpu_per_step", &Row::cpu_per_step},
                                        {"cpu_per_simulated_second", &Row::cpu_per_second},
                                        {"peak_rss_kb", &Row::rss}}) {
        std::vector<double> y;
        for (const Row& r : fit) y.push_back(r.*field);
        ex << integrator << ',' << name << ',' << fmt(fit.front().grains) << ',' << fmt(fit.back().grains) << ',' << fit.size()
           << ',' << fmt(power_exponent(n, y, from)) << "\n";
      }
    }
  }
  io::write_file_atomically(out + "/exponents.csv", ex.str());
  draw(vm, "bench_scaling.gp", out);
  std::printf("wetgrain bench scaling: -> %s/scaling.csv, exponents.csv\n", out.c_str());
  return 0;
}

}  // namespace

int bench_command(int argc, char** argv) {
  const std::string usage =
      "expected: wetgrain bench work-precision|stability|scaling|make-sample|point [options] (--help on each)";
  if (argc < 2) throw CliError(usage);
  const std::string sub = argv[1];
  if (sub == "--help" || sub == "-h") {
    std::cout << "wetgrain bench: speed against accuracy (docs/benchmarks.md)\n"
                 "  work-precision --scene SCENE --out DIR   explicit steps, CVODE tolerances, scaled and damped variants\n"
                 "  stability --scene SCENE --out DIR        the explicit scheme above its step; CVODE at loose settings\n"
                 "  scaling --out DIR                        cost against the number of grains (lattice samples)\n"
                 "  make-sample --grains N --out FILE        a large lattice sample for cost measurements (not point A)\n"
                 "  point DIR                                one point a study planned (--points plan), for a workflow\n";
    return 0;
  }
  if (sub == "work-precision") return work_precision(argc - 1, argv + 1);
  if (sub == "stability") return stability(argc - 1, argv + 1);
  if (sub == "scaling") return scaling(argc - 1, argv + 1);
  if (sub == "make-sample") return make_sample(argc - 1, argv + 1);
  if (sub == "point") return point(argc - 1, argv + 1);
  throw CliError("unknown study '" + sub + "'; " + usage);
}

}  // namespace wetgrain::app
