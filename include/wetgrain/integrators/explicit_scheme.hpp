#pragma once
// The paper's explicit scheme (MODEL.md section 7): central differences (leapfrog) at a fixed
// mechanical step, the incremental tangential spring truncated at mu N. Velocities live at half
// steps: v(n+1/2) = v(n-1/2) + dt F(x(n), v(n-1/2)) / m, x(n+1) = x(n) + dt v(n+1/2).
#include <stdexcept>
#include <string>

#include "wetgrain/model/granular_model.hpp"

namespace wetgrain {

// The stable step of central differences, 2 / omega_max, with omega_max bounded (Gershgorin) by
// the stiffest springs a grain can feel: K_D + K_S on each of its solid contacts (at least one, so
// an unloaded sample still gets the step of its first impact), for translation and rotation.
double critical_time_step(const Particles& particles, const std::vector<Contact>& contacts,
                          const ContactParameters& law);

// A step that diverged: named time, grain and state, never a NaN in the output.
class BlowUp : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ExplicitScheme {
 public:
  ExplicitScheme(GranularModel& model, double time_step) : model_(model), dt_(time_step) {}
  // Advances one step from time t. Throws BlowUp when a grain moves more than 5 % of the smallest
  // radius in one step or any state is not finite (a stable run moves ~1e-6 of that).
  void step(double t);
  double time_step() const { return dt_; }
  long steps() const { return steps_; }
  long force_evaluations() const { return steps_; }
  // Boundary topology is refreshed every this many steps (and at every neighbour rebuild).
  int boundary_refresh_interval = 50;

 private:
  GranularModel& model_;
  double dt_;
  long steps_ = 0;
};

}  // namespace wetgrain
