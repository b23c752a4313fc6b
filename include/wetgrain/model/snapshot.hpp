#pragma once
// A plain picture of the sample at one instant, for the writers (VTK, SVG, CSV): no physics here.
// Everything SI. Forces on a contact are those acting on grain j from grain i... see fields.
#include <string>
#include <vector>

#include "wetgrain/geometry/vec2.hpp"

namespace wetgrain {

struct SnapshotGrain {
  int id = 0;
  Vec2 position;        // centre [m]
  double radius = 0.0;  // [m]
  Vec2 velocity;        // [m/s]
  double angle = 0.0;   // rotation about z [rad]
  double spin = 0.0;    // angular velocity about z [rad/s]
  bool on_boundary = false;
};

struct SnapshotContact {
  int i = 0, j = 0;          // grain ids (indices into Snapshot::grains), i < j
  Vec2 normal;               // unit vector from grain i to grain j
  double gap = 0.0;          // surface separation D [m]; negative = overlap
  // Normal forces are positive when they push the grains apart (repulsive).
  double mechanical_normal = 0.0;  // spring + dashpot N [N] (>= 0 unless the dashpot pulls)
  double capillary = 0.0;          // capillary attraction F_w [N] (>= 0; attracts)
  double total_normal = 0.0;       // mechanical_normal - capillary [N]; < 0: "negative" contact
  double tangential = 0.0;         // tangential force T along perp(normal) on grain j [N]
  bool in_contact = false;         // solids touch (gap <= 0)
  bool has_meniscus = false;
  double suction = 0.0;            // meniscus suction [Pa] (0 without meniscus)
  double meniscus_volume = 0.0;    // [m^3]
  bool sliding = false;            // at the Coulomb limit
};

struct Snapshot {
  double time = 0.0;                 // [s]
  std::string label;                 // e.g. "breakpoint 2 (p = 10 kPa)"
  std::vector<SnapshotGrain> grains;
  std::vector<SnapshotContact> contacts;
  std::vector<int> boundary;         // grain ids around the outer face, counter-clockwise
  double applied_p = 0.0;            // [Pa]
  double suction = 0.0;              // imposed (boundary) suction [Pa]
};

}  // namespace wetgrain
