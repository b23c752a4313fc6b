#pragma once
// The paper's picture of contact forces (Gili & Alonso 2002, Figures 10 and 13) as SVG.
//
// Every contact is a rectangle along the segment joining the two grain centres, its width
// proportional to the total contact force |F| = hypot(total_normal, tangential): filled when the
// total normal force is >= 0, dotted outline only when it is negative (the capillary attraction
// exceeds the mechanical force). Grains are thin grey circles at their true radius, the y axis
// points up, and the caption gives time, label and the largest force. The same snapshot and
// options always give the same bytes.
#include <string>

#include "wetgrain/model/snapshot.hpp"

namespace wetgrain::io {

struct ForceChainOptions {
  // Draw only forces with |F| > threshold_fraction * max |F|; 0 draws every contact.
  // Figure 13 of the paper uses 0.15.
  double threshold_fraction = 0.0;
  // Draw only the contacts whose total normal force is negative (the left half of Figure 31);
  // widths stay relative to the largest force of all contacts.
  bool negative_only = false;
  double max_force_width_px = 10.0;  // rectangle width of the largest force
  int image_width_px = 800;
  int image_height_px = 800;
  double margin_px = 20.0;
  bool draw_grains = true;
  bool draw_boundary = true;  // closed outline through the centres of Snapshot::boundary
  bool draw_caption = true;
  std::string title;          // first part of the caption; Snapshot::label when empty
};

// The document. Throws std::invalid_argument for inadmissible options (threshold outside [0, 1),
// non-positive sizes) or a contact or boundary entry naming a grain outside Snapshot::grains.
std::string force_chains_svg(const Snapshot& snapshot, const ForceChainOptions& options = {});

// force_chains_svg written through AtomicFile.
void write_force_chains_svg(const std::string& path, const Snapshot& snapshot,
                            const ForceChainOptions& options = {});

}  // namespace wetgrain::io
