#pragma once
// Constant controls (p, s, mu) for the system tests that drive a MechanicsSystem without a path.
#include "wetgrain/model/loading_path.hpp"

namespace wetgrain::testing {

inline Controls constant(double p, double suction, double friction) {
  Controls c;
  c.p = p;
  c.suction = suction;
  c.friction = friction;
  return c;
}

}  // namespace wetgrain::testing
