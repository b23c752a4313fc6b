#include "wetgrain/model/loading_path.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <utility>

#include "wetgrain/physics/constants.hpp"
#include "wetgrain/physics/units.hpp"

namespace wetgrain {

using units::Dimension;

double Controls::vertical_stress() const { return p * (1.0 + std::sin(phi_mob)); }
double Controls::horizontal_stress() const { return p * (1.0 - std::sin(phi_mob)); }

namespace {

const char* const kGrammar =
    "ramp DURATION CONTROL=VALUE..., hold DURATION [min=DURATION] or step CONTROL=VALUE...";
const char* const kControlList =
    "p (net mean stress), phi (mobilised friction angle), s (suction) or mu (contact friction)";

std::string message_with_segment(const std::string& text, const std::string& detail, int number) {
  std::string where = "path segment";
  if (number > 0) where += " " + std::to_string(number);
  return where + " '" + text + "': " + detail;
}

// "" when `value` is allowed for control `name` (p, phi, s, mu), else why not and what was expected.
// sigma2 = p (1 - sin phi) of eq 19 must stay a compression, hence |phi| < 90deg.
std::string control_range_problem(const std::string& name, double value) {
  if (name == "phi") {
    return std::fabs(value) < 0.5 * constants::pi ? "" : "out of range; expected -90deg < phi < 90deg";
  }
  if (value >= 0.0) return "";
  const std::string quantity = name == "p" ? "net mean stress" : name == "s" ? "suction" : "friction";
  return "a " + quantity + " cannot be negative; expected " + name + " >= 0";
}

// "p = 10kPa" and "p=10kPa" mean the same; joining around '=' first lets the segment be split on
// whitespace afterwards.
std::vector<std::string> tokens_of(const std::string& text) {
  std::string joined;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      std::size_t next = i;
      while (next < text.size() && std::isspace(static_cast<unsigned char>(text[next]))) ++next;
      const bool before_equals = next < text.size() && text[next] == '=';
      const bool after_equals = !joined.empty() && joined.back() == '=';
      if (!before_equals && !after_equals) joined += ' ';
      i = next - 1;
    } else {
      joined += c;
    }
  }
  std::vector<std::string> tokens;
  std::string current;
  for (char c : joined) {
    if (c == ' ') {
      if (!current.empty()) tokens.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) tokens.push_back(current);
  return tokens;
}

// True for a word like "ms" or "kPa": a unit that lost its number to a space ("2 ms").
bool is_unit_word(const std::string& word) {
  if (word.empty() || std::isdigit(static_cast<unsigned char>(word[0])) || word[0] == '.' || word[0] == '-' ||
      word[0] == '+') {
    return false;  // a number of its own, not a bare unit
  }
  for (Dimension d : {Dimension::time, Dimension::pressure, Dimension::angle, Dimension::length}) {
    try {
      units::parse_quantity("1" + word, d);
      return true;
    } catch (const units::UnitError&) {
    }
  }
  return false;
}

std::string stray_token_detail(const std::string& token, const std::string& expected) {
  if (is_unit_word(token)) {
    return "'" + token + "' is a unit apart from its number; expected each quantity without a space (2ms, 10kPa)";
  }
  return "unexpected '" + token + "'; expected " + expected;
}

// A duration token: a time > 0. `what` names it in messages ("duration", "min").
double parse_duration(const std::string& token, const std::string& what, const std::string& hint) {
  double value = 0.0;
  try {
    value = units::parse_quantity(token, Dimension::time);
  } catch (const units::UnitError& e) {
    throw std::invalid_argument(what + ": " + e.what());
  }
  if (value < 0.0) throw std::invalid_argument(what + " '" + token + "' is negative; expected a time > 0");
  if (value == 0.0) throw std::invalid_argument(what + " '" + token + "' is zero; expected a time > 0" + hint);
  return value;
}

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

std::string format_time(double seconds) {
  const double magnitude = std::fabs(seconds);
  if (magnitude == 0.0 || magnitude >= 1.0) return format_number(seconds) + " s";
  if (magnitude >= 1e-3) return format_number(seconds * 1e3) + " ms";
  if (magnitude >= 1e-6) return format_number(seconds * 1e6) + " us";
  return format_number(seconds * 1e9) + " ns";
}

}  // namespace

LoadingPathError::LoadingPathError(const std::string& segment_text, const std::string& detail,
                                   int segment_number)
    : std::runtime_error(message_with_segment(segment_text, detail, segment_number)),
      segment_text_(segment_text),
      detail_(detail) {}

LoadingPathError::LoadingPathError(const std::string& detail)
    : std::runtime_error("loading path: " + detail), detail_(detail) {}

// Parse errors are raised inside as std::invalid_argument carrying only the detail, and turned
// into LoadingPathError once, here, where the segment text is at hand.
LoadingPath::Segment LoadingPath::parse_one(const std::string& text) {
  try {
    const std::vector<std::string> tokens = tokens_of(text);
    if (tokens.empty()) throw std::invalid_argument(std::string("empty segment; expected ") + kGrammar);
    Segment segment;
    segment.text = text;
    const std::string& word = tokens[0];
    std::size_t next = 1;
    if (word == "ramp" || word == "hold") {
      segment.kind = word == "ramp" ? Kind::ramp : Kind::hold;
      const std::string usage = word == "ramp" ? "ramp DURATION CONTROL=VALUE..., e.g. ramp 2ms p=10kPa"
                                               : "hold DURATION [min=DURATION], e.g. hold 5ms";
      if (tokens.size() < 2 || tokens[1].find('=') != std::string::npos) {
        throw std::invalid_argument("missing duration; expected " + usage);
      }
      const std::string zero_hint =
          word == "ramp" ? " (for an instantaneous change write a step, e.g. step p=10kPa)" : "";
      segment.duration = parse_duration(tokens[1], "duration", zero_hint);
      next = 2;
    } else if (word == "step") {
      segment.kind = Kind::step;
      if (tokens.size() >= 2 && tokens[1].find('=') == std::string::npos) {
        bool is_time = true;
        try {
          units::parse_quantity(tokens[1], Dimension::time);
        } catch (const units::UnitError&) {
          is_time = false;
        }
        if (is_time) {
          throw std::invalid_argument("a step is instantaneous and takes no duration; expected "
                                      "step CONTROL=VALUE..., or a ramp DURATION CONTROL=VALUE...");
        }
      }
    } else {
      throw std::invalid_argument("unknown segment kind '" + word + "'; expected " + kGrammar);
    }

    bool has_min = false;
    for (std::size_t i = next; i < tokens.size(); ++i) {
      const std::string& token = tokens[i];
      const std::size_t equals = token.find('=');
      const std::string expected = segment.kind == Kind::hold
                                       ? "hold DURATION [min=DURATION]"
                                       : std::string("CONTROL=VALUE with CONTROL one of ") + kControlList;
      if (equals == std::string::npos) throw std::invalid_argument(stray_token_detail(token, expected));
      const std::string name = token.substr(0, equals);
      const std::string value = token.substr(equals + 1);

      if (segment.kind == Kind::hold) {
        if (name != "min") {
          if (name == "p" || name == "phi" || name == "s" || name == "mu") {
            throw std::invalid_argument("a hold keeps the controls constant, so '" + token +
                                        "' needs a ramp or a step; expected hold DURATION [min=DURATION]");
          }
          throw std::invalid_argument("unknown hold option '" + name + "'; expected hold DURATION [min=DURATION]");
        }
        if (has_min) throw std::invalid_argument("min given twice; expected hold DURATION [min=DURATION]");
        has_min = true;
        double min_duration = 0.0;
        try {
          min_duration = units::parse_quantity(value, Dimension::time);
        } catch (const units::UnitError& e) {
          throw std::invalid_argument(std::string("min: ") + e.what());
        }
        if (min_duration < 0.0) {
          throw std::invalid_argument("min '" + value + "' is negative; expected 0 <= min <= the duration");
        }
        if (min_duration > segment.duration) {
          throw std::invalid_argument("min '" + value + "' is longer than the hold's " + tokens[1] +
                                      "; expected 0 <= min <= the duration");
        }
        segment.min_duration = min_duration;
        continue;
      }

      // A ramp or step target.
      struct Target {
        const char* name;
        Dimension dimension;
        bool Segment::*given;
        double Controls::*value;
      };
      static const Target targets[] = {
          {"p", Dimension::pressure, &Segment::sets_p, &Controls::p},
          {"phi", Dimension::angle, &Segment::sets_phi, &Controls::phi_mob},
          {"s", Dimension::pressure, &Segment::sets_suction, &Controls::suction},
          {"mu", Dimension::dimensionless, &Segment::sets_friction, &Controls::friction},
      };
      const Target* control = nullptr;
      for (const Target& candidate : targets) {
        if (name == candidate.name) control = &candidate;
      }
      if (control == nullptr) {
        throw std::invalid_argument("unknown control '" + name + "' in '" + token + "'; expected " +
                                    kControlList);
      }
      bool* given = &(segment.*(control->given));
      double* slot = &(segment.target.*(control->value));
      const Dimension dimension = control->dimension;
      if (*given) throw std::invalid_argument("control " + name + " given twice; expected each control at most once");
      double target = 0.0;
      try {
        target = units::parse_quantity(value, dimension);
      } catch (const units::UnitError& e) {
        throw std::invalid_argument(name + ": " + e.what());
      }
      const std::string problem = control_range_problem(name, target);
      if (!problem.empty()) throw std::invalid_argument(name + " '" + value + "': " + problem);
      *given = true;
      *slot = target;
    }
    const bool has_target = segment.sets_p || segment.sets_phi || segment.sets_suction || segment.sets_friction;
    if (segment.kind != Kind::hold && !has_target) {
      throw std::invalid_argument(word + " without a target; expected at least one CONTROL=VALUE with CONTROL one of " +
                                  kControlList);
    }
    return segment;
  } catch (const std::invalid_argument& e) {
    throw LoadingPathError(text, e.what());
  }
}

void LoadingPath::check_segment(const std::string& text) { parse_one(text); }

LoadingPath LoadingPath::parse(const Controls& initial, const std::vector<std::string>& segments) {
  if (segments.empty()) {
    throw LoadingPathError(std::string("no segments; expected at least one of ") + kGrammar);
  }
  const std::pair<const char*, double> initial_values[] = {
      {"p", initial.p}, {"phi", initial.phi_mob}, {"s", initial.suction}, {"mu", initial.friction}};
  for (const auto& [name, value] : initial_values) {
    const std::string problem = control_range_problem(name, value);
    if (!problem.empty()) {
      throw LoadingPathError("initial " + std::string(name) + " = " + format_number(value) + " (SI): " + problem);
    }
  }
  LoadingPath path;
  path.initial_ = initial;
  Controls current = initial;
  double time = 0.0;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    Segment segment;
    try {
      segment = parse_one(segments[i]);
    } catch (const LoadingPathError& e) {
      throw LoadingPathError(e.segment_text(), e.detail(), static_cast<int>(i) + 1);
    }
    segment.length = segment.duration;
    segment.start = time;
    segment.end = time + segment.length;
    segment.from = current;
    segment.to = current;
    if (segment.sets_p) segment.to.p = segment.target.p;
    if (segment.sets_phi) segment.to.phi_mob = segment.target.phi_mob;
    if (segment.sets_suction) segment.to.suction = segment.target.suction;
    if (segment.sets_friction) segment.to.friction = segment.target.friction;
    current = segment.to;
    time = segment.end;
    path.segments_.push_back(std::move(segment));
  }
  return path;
}

std::string LoadingPath::syntax_help() {
  return "Each `path.segment` line is one segment of the loading path; they run in the order "
         "written, from t = 0 and the `path.initial_*` values (the friction starts at "
         "`contact.friction`). Write each quantity without a space (`2ms`, `10kPa`, `20deg`).\n\n"
         "| segment | meaning |\n"
         "|---|---|\n"
         "| `ramp DURATION CONTROL=VALUE...` | change the named controls linearly over DURATION (> 0) "
         "to the values given; the others keep theirs |\n"
         "| `hold DURATION [min=DURATION]` | keep the controls constant for at most DURATION; the "
         "run ends the hold early at equilibrium, but not before `min` (default 0) |\n"
         "| `step CONTROL=VALUE...` | change the named controls instantaneously |\n\n"
         "| control | meaning | allowed |\n"
         "|---|---|---|\n"
         "| `p` | net mean stress (sigma1 + sigma2)/2 (pressure) | >= 0 |\n"
         "| `phi` | mobilised friction angle, sin phi = (sigma1 - sigma2)/(sigma1 + sigma2), eq 19 "
         "(angle) | -90deg < phi < 90deg |\n"
         "| `s` | suction imposed at the sample boundary (pressure) | >= 0 |\n"
         "| `mu` | contact friction coefficient (number) | >= 0 |\n\n"
         "Example (test 6.1, isotropic loading at s = 90 kPa):\n\n"
         "    [path]\n"
         "    segment = ramp 2ms p=10kPa\n"
         "    segment = hold 5ms min=0.5ms\n"
         "    segment = ramp 2ms p=2kPa\n"
         "    segment = hold 5ms\n";
}

const LoadingPath::Segment& LoadingPath::segment(int index) const {
  if (index < 0 || index >= segment_count()) {
    throw std::out_of_range("LoadingPath: no segment " + std::to_string(index) + " (there are " +
                            std::to_string(segment_count()) + ")");
  }
  return segments_[static_cast<std::size_t>(index)];
}

Controls LoadingPath::final_controls() const { return segments_.empty() ? initial_ : segments_.back().to; }

double LoadingPath::end_time() const { return segments_.empty() ? 0.0 : segments_.back().end; }

int LoadingPath::segment_at(double t) const {
  for (int i = 0; i < segment_count(); ++i) {
    const Segment& s = segments_[static_cast<std::size_t>(i)];
    if (t < s.end && (t >= s.start || i == 0)) return i;
  }
  return segment_count() - 1;
}

Controls LoadingPath::at(double t, int index) const {
  const Segment& s = segment(index);
  if (s.kind == Kind::step || t >= s.end) return s.to;
  if (t <= s.start) return s.from;
  // Only ramps change the controls over time, and a ramp is never shortened, so end > start.
  const double fraction = (t - s.start) / (s.end - s.start);
  auto blend = [fraction](double a, double b) { return a + (b - a) * fraction; };
  return Controls{blend(s.from.p, s.to.p), blend(s.from.phi_mob, s.to.phi_mob),
                  blend(s.from.suction, s.to.suction), blend(s.from.friction, s.to.friction)};
}

Controls LoadingPath::at(double t) const {
  if (segments_.empty() || t < 0.0) return initial_;
  if (t >= end_time()) return final_controls();
  return at(t, segment_at(t));
}

std::vector<double> LoadingPath::breakpoints() const {
  std::vector<double> times;
  times.reserve(segments_.size() + 1);
  for (const Segment& s : segments_) times.push_back(s.start);
  times.push_back(end_time());
  return times;
}

double LoadingPath::start_time(int index) const { return segment(index).start; }
double LoadingPath::end_time(int index) const { return segment(index).end; }
LoadingPath::Kind LoadingPath::kind(int index) const { return segment(index).kind; }
double LoadingPath::nominal_duration(int index) const { return segment(index).duration; }
double LoadingPath::hold_min_duration(int index) const { return segment(index).min_duration; }
const std::string& LoadingPath::text(int index) const { return segment(index).text; }

bool LoadingPath::ended_early(int index) const {
  const Segment& s = segment(index);
  return s.kind == Kind::hold && s.length < s.duration;
}

std::string LoadingPath::describe(int index) const {
  const Segment& s = segment(index);
  std::string out = "segment " + std::to_string(index + 1) + " (t = " + format_time(s.start);
  out += s.kind == Kind::step ? "): " : " to " + format_time(s.end) + "): ";
  if (s.kind == Kind::hold) {
    out += "hold up to " + format_time(s.duration);
    if (s.min_duration > 0.0) out += " (at least " + format_time(s.min_duration) + ")";
    if (ended_early(index)) out += ", ended at equilibrium after " + format_time(s.length);
    return out;
  }
  out += s.kind == Kind::ramp ? "ramp over " + format_time(s.duration) + " to " : "step to ";
  std::string targets;
  auto add = [&targets](const std::string& item) { targets += (targets.empty() ? "" : ", ") + item; };
  if (s.sets_p) add("p = " + format_number(s.target.p / 1e3) + " kPa");
  if (s.sets_phi) add("phi = " + format_number(s.target.phi_mob * 180.0 / constants::pi) + " deg");
  if (s.sets_suction) add("s = " + format_number(s.target.suction / 1e3) + " kPa");
  if (s.sets_friction) add("mu = " + format_number(s.target.friction));
  return out + targets;
}

void LoadingPath::end_hold_at(int index, double t) {
  const Segment& s = segment(index);
  if (s.kind != Kind::hold) {
    throw std::logic_error("LoadingPath::end_hold_at: " + describe(index) + " is not a hold");
  }
  if (!(t >= s.start + s.min_duration && t <= s.end)) {
    throw std::logic_error("LoadingPath::end_hold_at: t = " + format_time(t) + " is outside [" +
                           format_time(s.start + s.min_duration) + ", " + format_time(s.end) +
                           "] for " + describe(index));
  }
  if (t == s.end) return;
  // Lay the later segments out again from t rather than subtracting the time saved, so that each
  // start equals the previous end exactly and segment_at never falls into a rounding gap.
  Segment& ended = segments_[static_cast<std::size_t>(index)];
  ended.end = t;
  ended.length = t - ended.start;
  for (std::size_t i = static_cast<std::size_t>(index) + 1; i < segments_.size(); ++i) {
    segments_[i].start = segments_[i - 1].end;
    segments_[i].end = segments_[i].start + segments_[i].length;
  }
}

}  // namespace wetgrain
