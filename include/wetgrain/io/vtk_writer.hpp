#pragma once
// Snapshots as VTK XML PolyData (.vtp, ASCII) for ParaView, plus a .pvd time collection.
//
// Grains file: one point per grain centre (z = 0) with a vertex cell each; point data id (Int32),
// radius, velocity (3 components, z = 0), angle, spin, on_boundary (UInt8). In ParaView a Glyph
// filter (Sphere, scale by "radius", factor 2) draws the grains.
// Contacts file: the same points, one line cell per contact from grain i to grain j; cell data
// normal (3 components), mechanical_normal, capillary, total_normal, tangential, gap,
// has_meniscus, suction, meniscus_volume, in_contact, sliding. Tube or colour by total_normal.
// Numbers are written so that they read back as the identical doubles. Every file goes through
// AtomicFile, so ParaView never opens a half-written snapshot or collection.
#include <cstddef>
#include <string>
#include <vector>

#include "wetgrain/model/snapshot.hpp"

namespace wetgrain::io {

// The documents themselves. contacts_vtp throws std::invalid_argument when a contact names a
// grain index outside Snapshot::grains (ParaView would crash on such a file).
std::string grains_vtp(const Snapshot& snapshot);
std::string contacts_vtp(const Snapshot& snapshot);

void write_grains_vtp(const std::string& path, const Snapshot& snapshot);
void write_contacts_vtp(const std::string& path, const Snapshot& snapshot);

struct VtkSnapshotFiles {
  std::string grains;    // full paths of the two files written for one snapshot
  std::string contacts;
};

// A time series in one directory:
//   <basename>_grains_000000.vtp, <basename>_contacts_000000.vtp, ... and <basename>.pvd,
// the collection (part 0 = grains, part 1 = contacts at every timestep), rewritten atomically
// after each snapshot so that it always lists exactly the snapshots that are complete on disk.
class VtkSeriesWriter {
 public:
  // Creates the directory if needed (std::filesystem errors propagate).
  explicit VtkSeriesWriter(std::string directory, std::string basename = "snapshot");

  VtkSnapshotFiles add(const Snapshot& snapshot);

  std::string pvd_path() const;
  std::size_t size() const { return entries_.size(); }
  // For checkpoints: the times of the snapshots so far, and a writer resumed with them (their
  // files, named by index, are already in the directory).
  std::vector<double> times() const;
  void restore(const std::vector<double>& times);

 private:
  struct Entry {
    double time;
    std::string grains_file;    // relative to the directory, as the .pvd refers to them
    std::string contacts_file;
  };
  std::string collection() const;

  std::string directory_;
  std::string basename_;
  std::vector<Entry> entries_;
};

}  // namespace wetgrain::io
