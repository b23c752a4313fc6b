// stats.json: RunStats's one writer and one reader (run_stats.hpp).
#include "wetgrain/run/run_stats.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>

#include "wetgrain/io/run_directory.hpp"

namespace wetgrain::run {

const std::array<long MechanicsEventCounts::*, 14>& event_count_fields() {
  using E = MechanicsEventCounts;
  static const std::array<long E::*, 14> fields{
      &E::contact_onsets, &E::contact_losses,     &E::unloadings,         &E::reloadings,  &E::slips,
      &E::sticks,         &E::menisci_formed,     &E::menisci_ruptured,   &E::neighbour_rebuilds,
      &E::closest_approaches, &E::water_settlements, &E::pore_changes, &E::switches_without_restart,
      &E::friction_corrections};
  return fields;
}

const std::array<long CvodeStats::*, 18>& cvode_count_fields() {
  using C = CvodeStats;
  static const std::array<long C::*, 18> fields{
      &C::steps, &C::rhs_evaluations, &C::jacobian_evaluations, &C::linear_setups, &C::newton_iterations,
      &C::newton_convergence_failures, &C::error_test_failures, &C::root_function_evaluations, &C::roots_found,
      &C::reinitialisations, &C::reallocations, &C::switches_without_restart, &C::klu_analyses,
      &C::klu_factorisations, &C::klu_full_factorisations, &C::warnings, &C::restart_flips, &C::unresolved_flips};
  return fields;
}

MechanicsEventCounts& operator+=(MechanicsEventCounts& sum, const MechanicsEventCounts& e) {
  for (long MechanicsEventCounts::*field : event_count_fields()) sum.*field += e.*field;
  sum.worst_event_water_change = std::max(sum.worst_event_water_change, e.worst_event_water_change);
  sum.worst_event_air_change = std::max(sum.worst_event_air_change, e.worst_event_air_change);
  return sum;
}

CvodeRunStats& operator+=(CvodeRunStats& sum, const CvodeRunStats& other) {
  sum.totals += other.totals;
  sum.events += other.events;
  sum.pore_geometry_refreshes += other.pore_geometry_refreshes;
  sum.menisci_submerged += other.menisci_submerged;
  sum.menisci_formed += other.menisci_formed;
  return sum;
}

namespace {

void write_balance(std::ostream& out, const char* name, const BalanceStats& b) {
  out << ",\n  \"" << name << "\": {\"initial\": " << b.initial << ", \"final\": " << b.final_amount
      << ", \"boundary_inflow\": " << b.boundary_inflow << ", \"balance_error\": " << b.balance_error << "}";
}

// The reader: a JSON object of numbers, strings and objects, flattened to "outer.inner" keys.
class FlatJson {
 public:
  FlatJson(const std::string& text, const std::string& origin) : text_(text), origin_(origin) {
    skip_space();
    read_object("");
    skip_space();
    if (at_ != text_.size()) fail("text after the object");
  }
  bool has(const std::string& key) const { return numbers_.count(key) > 0 || strings_.count(key) > 0; }
  bool has_object(const std::string& key) const { return objects_.count(key) > 0; }
  double number(const std::string& key) const {
    const auto it = numbers_.find(key);
    if (it == numbers_.end()) throw std::runtime_error(origin_ + ": no number \"" + key + "\"");
    return it->second;
  }
  long count(const std::string& key) const { return std::lround(number(key)); }
  std::string string(const std::string& key) const {
    const auto it = strings_.find(key);
    if (it == strings_.end()) throw std::runtime_error(origin_ + ": no string \"" + key + "\"");
    return it->second;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(origin_ + ": not a stats.json (" + what + " at byte " + std::to_string(at_) + ")");
  }
  void skip_space() {
    while (at_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[at_]))) ++at_;
  }
  void expect(char c) {
    skip_space();
    if (at_ >= text_.size() || text_[at_] != c) fail(std::string("expected '") + c + "'");
    ++at_;
  }
  std::string read_string() {
    expect('"');
    std::string out;
    while (at_ < text_.size() && text_[at_] != '"') {
      char c = text_[at_++];
      if (c == '\\') {
        if (at_ >= text_.size()) fail("an unfinished escape");
        const char e = text_[at_++];
        if (e == 'u') {  // json_string writes control characters as \u00XX
          if (at_ + 4 > text_.size()) fail("an unfinished \\u escape");
          c = static_cast<char>(std::strtol(text_.substr(at_, 4).c_str(), nullptr, 16));
          at_ += 4;
        } else {
          c = e == 'n' ? '\n' : e == 't' ? '\t' : e == 'r' ? '\r' : e == 'b' ? '\b' : e == 'f' ? '\f' : e;
        }
      }
      out += c;
    }
    expect('"');
    return out;
  }
  void read_object(const std::string& prefix) {
    if (!prefix.empty()) objects_[prefix.substr(0, prefix.size() - 1)] = true;
    expect('{');
    skip_space();
    if (at_ < text_.size() && text_[at_] == '}') {
      ++at_;
      return;
    }
    while (true) {
      const std::string key = prefix + read_string();
      expect(':');
      skip_space();
      if (at_ >= text_.size()) fail("a missing value");
      if (text_[at_] == '{') {
        read_object(key + ".");
      } else if (text_[at_] == '"') {
        strings_[key] = read_string();
      } else {
        const char* begin = text_.c_str() + at_;
        char* end = nullptr;
        const double value = std::strtod(begin, &end);
        if (end == begin) fail("a value that is not a number, a string or an object");
        at_ += static_cast<std::size_t>(end - begin);
        numbers_[key] = value;
      }
      skip_space();
      if (at_ < text_.size() && text_[at_] == ',') {
        ++at_;
        continue;
      }
      expect('}');
      return;
    }
  }
  const std::string& text_;
  std::string origin_;
  std::size_t at_ = 0;
  std::map<std::string, double> numbers_;
  std::map<std::string, std::string> strings_;
  std::map<std::string, bool> objects_;
};

// stats.json's names of quasistatic_count_fields(), in its order.
const std::array<const char*, 16> quasistatic_count_names{
    "increments", "rejected", "newton_solves", "newton_iterations", "newton_failures", "linear_setups",
    "residual_evaluations", "pattern_changes", "proximal_backoffs", "definiteness_checks", "definiteness_failures",
    "slips", "contacts_made", "contacts_lost", "menisci_formed", "menisci_ruptured"};

// stats.json's quasistatic_water object: CVODE's counts over the water advances and the water's
// events, by name.
const std::array<std::pair<const char*, long CvodeStats::*>, 7> water_cvode_fields{{
    {"steps", &CvodeStats::steps}, {"rhs_evaluations", &CvodeStats::rhs_evaluations},
    {"linear_setups", &CvodeStats::linear_setups}, {"newton_iterations", &CvodeStats::newton_iterations},
    {"newton_convergence_failures", &CvodeStats::newton_convergence_failures},
    {"error_test_failures", &CvodeStats::error_test_failures}, {"roots_found", &CvodeStats::roots_found}}};
const std::array<std::pair<const char*, long MechanicsEventCounts::*>, 3> water_event_fields{{
    {"menisci_ruptured", &MechanicsEventCounts::menisci_ruptured},
    {"water_settlements", &MechanicsEventCounts::water_settlements},
    {"pore_changes", &MechanicsEventCounts::pore_changes}}};

void write_quasistatic(std::ostream& out, const QuasiStaticRunStats& q) {
  const quasistatic::QuasiStaticStats& v = q.solver;
  out << ",\n  \"quasistatic\": {\"dynamics\": " << io::json_string(q.dynamics)
      << ", \"linear_solver\": " << io::json_string(q.linear_solver);
  for (std::size_t k = 0; k < quasistatic_count_names.size(); ++k)
    out << ", \"" << quasistatic_count_names[k] << "\": " << v.*quasistatic::quasistatic_count_fields()[k];
  out << ", \"smallest_increment\": " << v.smallest_increment << ", \"largest_increment\": " << v.largest_increment
      << ", \"largest_balancing_moment\": " << v.largest_balancing_moment << ", \"wall_seconds\": " << v.wall_seconds
      << ", \"episodes\": " << q.episodes << ", \"dynamic_steps\": " << q.dynamic_steps
      << ", \"dynamic_simulated_time\": " << q.dynamic_simulated_time
      << ", \"dynamic_wall_seconds\": " << q.dynamic_wall_seconds << ", \"return_attempts\": " << q.return_attempts
      << ", \"returns_refused\": " << q.returns_refused << "}";
  if (q.water_advances > 0) {
    out << ",\n  \"quasistatic_water\": {\"advances\": " << q.water_advances << ", \"wall_seconds\": "
        << q.water_wall_seconds;
    for (const auto& [name, field] : water_cvode_fields) out << ", \"" << name << "\": " << q.water.totals.*field;
    for (const auto& [name, field] : water_event_fields) out << ", \"" << name << "\": " << q.water.events.*field;
    out << ", \"worst_event_water_change\": " << q.water.events.worst_event_water_change << "}";
  }
  // Objects keyed by number, not arrays: the reader flattens objects.
  out << ",\n  \"handovers\": {";
  for (std::size_t k = 0; k < q.log.size(); ++k) {
    const DynamicEpisode& e = q.log[k];
    out << (k ? ",\n    \"" : "\n    \"") << k + 1 << "\": {\"start\": " << e.start << ", \"end\": " << e.end
        << ", \"steps\": " << e.steps << ", \"wall_seconds\": " << e.wall_seconds
        << ", \"reason\": " << io::json_string(e.reason) << "}";
  }
  out << (q.log.empty() ? "}" : "\n  }");
  out << ",\n  \"quasistatic_reasons\": {";
  for (std::size_t k = 0; k < v.reasons.size(); ++k)
    out << (k ? ",\n    \"" : "\n    \"") << k + 1 << "\": " << io::json_string(v.reasons[k]);
  out << (v.reasons.empty() ? "}" : "\n  }");
}

QuasiStaticRunStats read_quasistatic(const FlatJson& j) {
  QuasiStaticRunStats q;
  quasistatic::QuasiStaticStats& v = q.solver;
  q.dynamics = j.string("quasistatic.dynamics");
  q.linear_solver = j.string("quasistatic.linear_solver");
  for (std::size_t k = 0; k < quasistatic_count_names.size(); ++k)
    v.*quasistatic::quasistatic_count_fields()[k] = j.count(std::string("quasistatic.") + quasistatic_count_names[k]);
  v.smallest_increment = j.number("quasistatic.smallest_increment");
  v.largest_increment = j.number("quasistatic.largest_increment");
  v.largest_balancing_moment = j.number("quasistatic.largest_balancing_moment");
  v.wall_seconds = j.number("quasistatic.wall_seconds");
  q.episodes = j.count("quasistatic.episodes");
  q.dynamic_steps = j.count("quasistatic.dynamic_steps");
  q.dynamic_simulated_time = j.number("quasistatic.dynamic_simulated_time");
  q.dynamic_wall_seconds = j.number("quasistatic.dynamic_wall_seconds");
  q.return_attempts = j.count("quasistatic.return_attempts");
  q.returns_refused = j.count("quasistatic.returns_refused");
  if (j.has_object("quasistatic_water")) {
    q.water_advances = j.count("quasistatic_water.advances");
    q.water_wall_seconds = j.number("quasistatic_water.wall_seconds");
    for (const auto& [name, field] : water_cvode_fields) q.water.totals.*field = j.count(std::string("quasistatic_water.") + name);
    for (const auto& [name, field] : water_event_fields) q.water.events.*field = j.count(std::string("quasistatic_water.") + name);
    q.water.events.worst_event_water_change = j.number("quasistatic_water.worst_event_water_change");
  }
  for (std::size_t k = 1; j.has_object("handovers." + std::to_string(k)); ++k) {
    const std::string key = "handovers." + std::to_string(k) + ".";
    DynamicEpisode e;
    e.start = j.number(key + "start");
    e.end = j.number(key + "end");
    e.steps = j.count(key + "steps");
    e.wall_seconds = j.number(key + "wall_seconds");
    e.reason = j.string(key + "reason");
    q.log.push_back(e);
  }
  for (std::size_t k = 1; j.has("quasistatic_reasons." + std::to_string(k)); ++k)
    v.reasons.push_back(j.string("quasistatic_reasons." + std::to_string(k)));
  return q;
}

BalanceStats read_balance(const FlatJson& j, const std::string& name) {
  BalanceStats b;
  b.initial = j.number(name + ".initial");
  b.final_amount = j.number(name + ".final");
  b.boundary_inflow = j.number(name + ".boundary_inflow");
  b.balance_error = j.number(name + ".balance_error");
  return b;
}

}  // namespace

std::string RunStats::to_json() const {
  std::ostringstream out;
  out.precision(10);
  out << "{\n  \"integrator\": \"" << integrator << "\",\n  \"scene\": " << io::json_string(scene) << ",\n"
      << "  \"wall_seconds\": " << wall_seconds << ",\n  \"steps\": " << steps << ",\n"
      << "  \"rhs_evaluations\": " << rhs_evaluations << ",\n"
      << "  \"time_step\": " << time_step << ",\n  \"critical_time_step\": " << critical_time_step << ",\n"
      << "  \"density_scaling\": " << density_scaling << ",\n  \"local_damping\": " << local_damping << ",\n"
      << "  \"simulated_time\": " << simulated_time << ",\n  \"neighbour_list_builds\": " << neighbour_list_builds << ",\n"
      << "  \"equilibrium_checks\": " << equilibrium_checks << ",\n"
      << "  \"events\": {\"contacts_made\": " << events.contacts_made << ", \"contacts_lost\": " << events.contacts_lost
      << ", \"menisci_formed\": " << events.menisci_formed << ", \"menisci_ruptured\": " << events.menisci_ruptured
      << ", \"slips\": " << events.slips << "},\n"
      << "  \"pores\": {\"rebuilds\": " << pore_rebuilds << ", \"floods\": " << floods << ", \"drains\": " << drains
      << ", \"submerged_menisci\": " << submerged_menisci << "},\n"
      << "  \"grains\": " << grains << ",\n  \"final_porosity\": " << final_porosity << ",\n  \"snapshots\": " << snapshots;
  if (water) write_balance(out, "water", *water);
  if (air) write_balance(out, "air", *air);
  if (cvode) {
    const MechanicsEventCounts& e = cvode->events;
    out << ",\n  \"cvode\": " << cvode->totals.to_json() << ",\n  \"cvode_events\": {\"contact_onsets\": "
        << e.contact_onsets << ", \"contact_losses\": " << e.contact_losses << ", \"unloadings\": " << e.unloadings
        << ", \"reloadings\": " << e.reloadings << ", \"slips\": " << e.slips << ", \"sticks\": " << e.sticks
        << ", \"friction_corrections\": " << e.friction_corrections
        << ", \"menisci_formed\": " << e.menisci_formed << ", \"menisci_ruptured\": " << e.menisci_ruptured
        << ", \"neighbour_rebuilds\": " << e.neighbour_rebuilds << ", \"water_settlements\": " << e.water_settlements
        << ", \"pore_changes\": " << e.pore_changes << ", \"pore_geometry_refreshes\": " << cvode->pore_geometry_refreshes
        << ", \"worst_event_water_change\": " << e.worst_event_water_change
        << ", \"worst_event_air_change\": " << e.worst_event_air_change << "}"
        << ",\n  \"saturation_rule\": {\"menisci_submerged\": " << cvode->menisci_submerged
        << ", \"menisci_formed\": " << cvode->menisci_formed << "}";
    if (!cvode->normal_branch.empty()) out << ",\n  \"cvode_normal_branch\": " << io::json_string(cvode->normal_branch);
    if (!cvode->linear_solver.empty()) out << ",\n  \"cvode_linear_solver\": " << io::json_string(cvode->linear_solver);
  }
  if (quasistatic) write_quasistatic(out, *quasistatic);
  out << "\n}\n";
  return out.str();
}

RunStats RunStats::from_json(const std::string& text, const std::string& origin) {
  const FlatJson j(text, origin);
  RunStats s;
  s.integrator = j.string("integrator");
  s.scene = j.string("scene");
  s.wall_seconds = j.number("wall_seconds");
  s.steps = j.count("steps");
  s.rhs_evaluations = j.count("rhs_evaluations");
  s.time_step = j.number("time_step");
  s.critical_time_step = j.number("critical_time_step");
  s.density_scaling = j.number("density_scaling");
  s.local_damping = j.number("local_damping");
  s.simulated_time = j.number("simulated_time");
  s.neighbour_list_builds = j.count("neighbour_list_builds");
  s.equilibrium_checks = j.count("equilibrium_checks");
  s.events.contacts_made = j.count("events.contacts_made");
  s.events.contacts_lost = j.count("events.contacts_lost");
  s.events.menisci_formed = j.count("events.menisci_formed");
  s.events.menisci_ruptured = j.count("events.menisci_ruptured");
  s.events.slips = j.count("events.slips");
  s.pore_rebuilds = j.count("pores.rebuilds");
  s.floods = j.count("pores.floods");
  s.drains = j.count("pores.drains");
  s.submerged_menisci = j.count("pores.submerged_menisci");
  s.grains = j.count("grains");
  s.final_porosity = j.number("final_porosity");
  s.snapshots = j.count("snapshots");
  if (j.has_object("water")) s.water = read_balance(j, "water");
  if (j.has_object("air")) s.air = read_balance(j, "air");
  if (j.has_object("cvode")) {
    CvodeRunStats c;
    CvodeStats& t = c.totals;
    const std::pair<const char*, long*> totals[] = {
        {"steps", &t.steps}, {"rhs_evaluations", &t.rhs_evaluations}, {"jacobian_evaluations", &t.jacobian_evaluations},
        {"linear_setups", &t.linear_setups}, {"newton_iterations", &t.newton_iterations},
        {"newton_convergence_failures", &t.newton_convergence_failures}, {"error_test_failures", &t.error_test_failures},
        {"root_function_evaluations", &t.root_function_evaluations}, {"roots_found", &t.roots_found},
        {"reinitialisations", &t.reinitialisations}, {"reallocations", &t.reallocations},
        {"switches_without_restart", &t.switches_without_restart}, {"klu_analyses", &t.klu_analyses},
        {"klu_factorisations", &t.klu_factorisations}, {"klu_full_factorisations", &t.klu_full_factorisations},
        {"warnings", &t.warnings}, {"restart_flips", &t.restart_flips}, {"unresolved_flips", &t.unresolved_flips}};
    for (const auto& [key, field] : totals) *field = j.count(std::string("cvode.") + key);
    t.wall_seconds = j.number("cvode.wall_seconds");
    MechanicsEventCounts& e = c.events;
    const std::pair<const char*, long*> counts[] = {
        {"contact_onsets", &e.contact_onsets}, {"contact_losses", &e.contact_losses}, {"unloadings", &e.unloadings},
        {"reloadings", &e.reloadings}, {"slips", &e.slips}, {"sticks", &e.sticks},
        {"friction_corrections", &e.friction_corrections},
        {"menisci_formed", &e.menisci_formed}, {"menisci_ruptured", &e.menisci_ruptured},
        {"neighbour_rebuilds", &e.neighbour_rebuilds}, {"water_settlements", &e.water_settlements},
        {"pore_changes", &e.pore_changes}, {"pore_geometry_refreshes", &c.pore_geometry_refreshes}};
    for (const auto& [key, field] : counts) *field = j.count(std::string("cvode_events.") + key);
    e.worst_event_water_change = j.number("cvode_events.worst_event_water_change");
    e.worst_event_air_change = j.number("cvode_events.worst_event_air_change");
    c.menisci_submerged = j.count("saturation_rule.menisci_submerged");
    c.menisci_formed = j.count("saturation_rule.menisci_formed");
    if (j.has("cvode_normal_branch")) c.normal_branch = j.string("cvode_normal_branch");
    if (j.has("cvode_linear_solver")) c.linear_solver = j.string("cvode_linear_solver");
    s.cvode = c;
  }
  if (j.has_object("quasistatic")) s.quasistatic = read_quasistatic(j);
  return s;
}

}  // namespace wetgrain::run
