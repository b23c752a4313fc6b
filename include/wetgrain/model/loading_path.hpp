#pragma once
// The loading path of an experiment: a piecewise-linear program in time of the four controls the
// paper varies (docs/theory/model.md §6; docs/theory/mechanics.md, "The boundary and the applied stress"): net mean stress p, mobilised friction angle phi_mob
// (eq 19), boundary suction s and contact friction mu. Each segment is one line of text, the
// value of a `path.segment` key in a scene file:
//
//   ramp 2ms p=10kPa           linear change over 2 ms to the new targets; unnamed controls keep
//                              their value
//   hold 5ms                   controls constant for at most 5 ms; the runner may end it early at
//                              equilibrium (end_hold_at)
//   hold 5ms min=0.5ms         a hold that lasts at least 0.5 ms
//   step p=10kPa               an instantaneous change (a segment of zero duration)
//
// Time starts at 0. Everything is SI inside (Pa, rad, s).
#include <stdexcept>
#include <string>
#include <vector>

namespace wetgrain {

// The controls at one instant. Stresses are net stresses (sigma - p_a) [Pa].
struct Controls {
  double p = 0.0;        // net mean stress (sigma1 + sigma2) / 2 [Pa]
  double phi_mob = 0.0;  // mobilised friction angle [rad]; sin(phi_mob) = (s1 - s2) / (s1 + s2)
  double suction = 0.0;  // suction imposed at the sample boundary [Pa]
  double friction = 0.0; // Coulomb coefficient mu of every contact [-]

  // Eq 19: sigma1 = p (1 + sin phi_mob) acts vertically, sigma2 = p (1 - sin phi_mob)
  // horizontally (docs/theory/mechanics.md, "The boundary and the applied stress").
  double vertical_stress() const;
  double horizontal_stress() const;
};

// A segment that does not parse, or a path that does not make sense. what() is one line naming
// the segment (its number when known, and its text) and what was expected; detail() is the part
// after the segment, for callers that name the segment their own way (the scene reader adds the
// file and line).
class LoadingPathError : public std::runtime_error {
 public:
  // About one segment: "path segment [N] 'TEXT': DETAIL" (N when segment_number > 0).
  LoadingPathError(const std::string& segment_text, const std::string& detail, int segment_number = 0);
  // About the whole path: "loading path: DETAIL".
  explicit LoadingPathError(const std::string& detail);
  const std::string& segment_text() const { return segment_text_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string segment_text_;
  std::string detail_;
};

class LoadingPath {
 public:
  enum class Kind { ramp, hold, step };

  // Parses the segments in order, starting from `initial` at t = 0 (the scene's path.initial_*
  // values and the material's friction). Throws LoadingPathError on the first bad segment, or if
  // there are none.
  static LoadingPath parse(const Controls& initial, const std::vector<std::string>& segments);

  // Checks one segment's syntax and values without building a path; throws LoadingPathError
  // (segment number 0). The scene reader calls it for each `path.segment` line.
  static void check_segment(const std::string& text);

  // The grammar of a segment, as Markdown, for the generated key documentation.
  static std::string syntax_help();

  // The controls at time t. Right-continuous: at a step's time the value after the step. Before 0
  // the initial controls, after end_time() the final ones.
  Controls at(double t) const;
  // The controls of one segment's own law at t, clamped to that segment's interval; at its end
  // time this is the value the segment reaches, even when a step follows at the same instant.
  Controls at(double t, int segment) const;

  Controls initial() const { return initial_; }
  Controls final_controls() const;
  double end_time() const;
  int segment_count() const { return static_cast<int>(segments_.size()); }

  // The segment in force at t: the one with start <= t < end (a step, of zero length, is never
  // in force; at its time the following segment is). Before 0, segment 0; from end_time() on, the
  // last segment.
  int segment_at(double t) const;
  // Segment boundaries: element i is the start of segment i, the last element is end_time(), so
  // there are segment_count() + 1 of them. A step makes two neighbours equal.
  std::vector<double> breakpoints() const;
  double start_time(int segment) const;
  double end_time(int segment) const;

  Kind kind(int segment) const;
  bool is_hold(int segment) const { return kind(segment) == Kind::hold; }
  // The longest a segment can last as written (a hold's maximum; 0 for a step).
  double nominal_duration(int segment) const;
  // A hold's guaranteed duration before equilibrium may end it (0 when not given).
  double hold_min_duration(int segment) const;
  // True once end_hold_at has ended this hold before its nominal duration.
  bool ended_early(int segment) const;
  // The segment as written in the scene file.
  const std::string& text(int segment) const;
  // One line for logs and snapshot labels, e.g.
  // "segment 2 (t = 2 ms to 7 ms): hold up to 5 ms (at least 0.5 ms)".
  std::string describe(int segment) const;

  // Ends hold `segment` at time t (equilibrium reached) and moves every later segment earlier by
  // the time saved, so the rest of the path keeps its durations. t must lie in
  // [start + min duration, current end]; anything else is a bug in the caller (std::logic_error).
  void end_hold_at(int segment, double t);

 private:
  struct Segment {
    Kind kind = Kind::hold;
    std::string text;
    double duration = 0.0;        // nominal [s]; 0 for a step
    double length = 0.0;          // as laid out [s]: the duration, or less for a hold ended early
    double min_duration = 0.0;    // holds only [s]
    // Which controls the segment sets, and to what (ramp and step).
    bool sets_p = false, sets_phi = false, sets_suction = false, sets_friction = false;
    Controls target;
    // Filled in when the path is laid out in time.
    double start = 0.0, end = 0.0;
    Controls from, to;
  };

  static Segment parse_one(const std::string& text);
  const Segment& segment(int index) const;

  Controls initial_;
  std::vector<Segment> segments_;
};

}  // namespace wetgrain
