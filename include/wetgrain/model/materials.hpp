#pragma once
// Contact parameters of the grains: Table III of the paper (docs/theory/mechanics.md, "Table III: the two materials").
#include <string>

namespace wetgrain {

// The radius of the decided rotational damping rule [m]: the mean grain radius of the paper's silt.
inline constexpr double kRotationalDampingRadius = 20e-6;
// eta_Gtheta = (2/5) R^2 eta_GL: a sphere of radius R (inertia (2/5) m R^2) then loses spin at the
// rate eta_GL / m at which it loses velocity.
double same_rate_rotational_damping(double global_damping);

struct ContactParameters {
  std::string name;                  // "stiff", "soft" or "custom"
  double normal_stiffness = 0.0;     // K_N, virgin loading [N/m]
  double unloading_stiffness = 0.0;  // K_D, unloading/reloading [N/m]
  double tangential_stiffness = 0.0; // K_S [N/m]
  double normal_damping = 0.0;       // eta_N [N s/m]
  double tangential_damping = 0.0;   // eta_S [N s/m]
  double global_damping = 0.0;       // eta_GL on velocity [N s/m]
  // eta_Gtheta on spin [N m s]. Default: the same damping rate for spin as for translation,
  // (2/5) R^2 eta_GL with R = 20 um (docs/develop/decisions.md, "Rotational damping").
  double global_rotational_damping = 0.0;
  // Table III's eta_Gtheta as printed [N m s] (a garbled entry: it freezes rolling; an option).
  double printed_rotational_damping = 0.0;
  double friction = 0.0;             // mu (eq 15)
  double paper_time_step = 0.0;      // the paper's explicit step [s]
  // The explicit scheme's default step [s]: stable and converged with rolling free (the paper's
  // steps chatter then: the contact dashpots acting on the spin bound the step; measured in
  // docs/develop/decisions.md, "The explicit step").
  double explicit_time_step = 0.0;
  double density = 2650.0;           // solid density [kg/m^3] (quartz: docs/theory/mechanics.md, "Grains")

  static ContactParameters stiff();
  static ContactParameters soft();
  // "stiff" or "soft"; throws std::invalid_argument naming the choices otherwise.
  static ContactParameters by_name(const std::string& name);
};

}  // namespace wetgrain
