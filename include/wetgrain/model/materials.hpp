#pragma once
// Contact parameters of the grains: Table III of the paper (MODEL.md section 5).
#include <string>

namespace wetgrain {

struct ContactParameters {
  std::string name;                  // "stiff", "soft" or "custom"
  double normal_stiffness = 0.0;     // K_N, virgin loading [N/m]
  double unloading_stiffness = 0.0;  // K_D, unloading/reloading [N/m]
  double tangential_stiffness = 0.0; // K_S [N/m]
  double normal_damping = 0.0;       // eta_N [N s/m]
  double tangential_damping = 0.0;   // eta_S [N s/m]
  double global_damping = 0.0;       // eta_GL on velocity [N s/m]
  double global_rotational_damping = 0.0;  // eta_Gtheta on spin [N m s]
  double friction = 0.0;             // mu (eq 15)
  double paper_time_step = 0.0;      // the paper's explicit step [s]
  double density = 2650.0;           // solid density [kg/m^3] (MODEL.md decision: quartz)

  static ContactParameters stiff();
  static ContactParameters soft();
  // "stiff" or "soft"; throws std::invalid_argument naming the choices otherwise.
  static ContactParameters by_name(const std::string& name);
};

}  // namespace wetgrain
