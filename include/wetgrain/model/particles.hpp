#pragma once
// The grains: spheres whose centres move in the x-y plane and which rotate about z
// (docs/theory/model.md §1). Structure of arrays; index = grain id.
#include <cstddef>
#include <vector>

#include "wetgrain/geometry/vec2.hpp"
#include "wetgrain/physics/constants.hpp"

namespace wetgrain {

struct Particles {
  std::vector<double> radius;   // [m]
  std::vector<double> mass;     // [kg], sphere of the solid density
  std::vector<double> inertia;  // moment of inertia about z [kg m^2], 2/5 m R^2
  std::vector<Vec2> position;   // centre [m]
  std::vector<Vec2> velocity;   // [m/s]
  std::vector<double> angle;    // rotation about z [rad]
  std::vector<double> spin;     // angular velocity about z [rad/s]

  std::size_t size() const { return radius.size(); }
  int count() const { return static_cast<int>(radius.size()); }

  int add(Vec2 centre, double r, double density) {
    const double m = density * 4.0 / 3.0 * constants::pi * r * r * r;
    radius.push_back(r);
    mass.push_back(m);
    inertia.push_back(0.4 * m * r * r);
    position.push_back(centre);
    velocity.push_back({});
    angle.push_back(0.0);
    spin.push_back(0.0);
    return count() - 1;
  }

  double max_radius() const {
    double r = 0.0;
    for (double x : radius) r = x > r ? x : r;
    return r;
  }
  double mean_diameter() const {
    double sum = 0.0;
    for (double x : radius) sum += 2.0 * x;
    return radius.empty() ? 0.0 : sum / static_cast<double>(radius.size());
  }
};

}  // namespace wetgrain
