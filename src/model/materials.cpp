#include "wetgrain/model/materials.hpp"

#include <stdexcept>

namespace wetgrain {

double same_rate_rotational_damping(double global_damping) {
  return 0.4 * kRotationalDampingRadius * kRotationalDampingRadius * global_damping;
}

ContactParameters ContactParameters::stiff() {
  ContactParameters p;
  p.name = "stiff";
  p.normal_stiffness = 9800.0;
  p.unloading_stiffness = 19600.0;
  p.tangential_stiffness = 2450.0;
  p.normal_damping = 1.96e-3;
  p.tangential_damping = 0.98e-3;
  p.global_damping = 1.96e-4;
  p.printed_rotational_damping = 2.35e-10;
  p.global_rotational_damping = same_rate_rotational_damping(p.global_damping);
  p.friction = 0.5;
  p.paper_time_step = 5e-9;
  p.explicit_time_step = 2.5e-9;
  return p;
}

ContactParameters ContactParameters::soft() {
  ContactParameters p;
  p.name = "soft";
  p.normal_stiffness = 15.68;
  p.unloading_stiffness = 31.36;
  p.tangential_stiffness = 3.92;
  p.normal_damping = 7.84e-5;
  p.tangential_damping = 3.92e-5;
  p.global_damping = 7.84e-6;
  p.printed_rotational_damping = 9.40e-12;
  p.global_rotational_damping = same_rate_rotational_damping(p.global_damping);
  p.friction = 0.5;
  p.paper_time_step = 1.25e-7;
  p.explicit_time_step = 5e-8;
  return p;
}

ContactParameters ContactParameters::by_name(const std::string& name) {
  if (name == "stiff") return stiff();
  if (name == "soft") return soft();
  throw std::invalid_argument("material '" + name + "': expected stiff or soft (Table III)");
}

}  // namespace wetgrain
