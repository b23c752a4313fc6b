#include "wetgrain/io/vtk_writer.hpp"
#include "wetgrain/io/xml_escape.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "wetgrain/io/atomic_file.hpp"
#include "wetgrain/io/csv_writer.hpp"  // format_round_trip

namespace wetgrain::io {

namespace {


void open_array(std::string& out, const char* type, const char* name, int components) {
  out += "        <DataArray type=\"";
  out += type;
  out += "\" Name=\"";
  out += name;
  out += '"';
  if (components > 1) out += " NumberOfComponents=\"" + std::to_string(components) + '"';
  out += " format=\"ascii\">\n";
}

void close_array(std::string& out) { out += "        </DataArray>\n"; }

// One tuple per line keeps the ASCII files readable with a text editor.
template <class Item, class Get>
void real_array(std::string& out, const char* name, const std::vector<Item>& items, Get get) {
  open_array(out, "Float64", name, 1);
  for (const Item& item : items) {
    out += format_round_trip(get(item));
    out += '\n';
  }
  close_array(out);
}

// A plane vector as the 3-vector ParaView expects (z = 0).
template <class Item, class Get>
void vector_array(std::string& out, const char* name, const std::vector<Item>& items, Get get) {
  open_array(out, "Float64", name, 3);
  for (const Item& item : items) {
    const Vec2 v = get(item);
    out += format_round_trip(v.x);
    out += ' ';
    out += format_round_trip(v.y);
    out += " 0\n";
  }
  close_array(out);
}

template <class Item, class Get>
void flag_array(std::string& out, const char* name, const std::vector<Item>& items, Get get) {
  open_array(out, "UInt8", name, 1);
  for (const Item& item : items) out += get(item) ? "1\n" : "0\n";
  close_array(out);
}

void begin_document(std::string& out, double time) {
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <PolyData>\n";
  // ParaView reads TimeValue as the time of a file opened on its own, outside the .pvd.
  out += "    <FieldData>\n";
  out += "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
         "format=\"ascii\">\n";
  out += format_round_trip(time);
  out += "\n      </DataArray>\n";
  out += "    </FieldData>\n";
}

void end_document(std::string& out) {
  out += "    </Piece>\n";
  out += "  </PolyData>\n";
  out += "</VTKFile>\n";
}

void append_points(std::string& out, const std::vector<SnapshotGrain>& grains) {
  out += "      <Points>\n";
  vector_array(out, "position", grains, [](const SnapshotGrain& g) { return g.position; });
  out += "      </Points>\n";
}

// VTK cells as connectivity + offsets: every cell has `points_per_cell` point indices.
void append_cells(std::string& out, const char* section, const std::vector<long long>& connectivity,
                  std::size_t points_per_cell) {
  out += "      <";
  out += section;
  out += ">\n";
  open_array(out, "Int64", "connectivity", 1);
  for (std::size_t k = 0; k < connectivity.size(); ++k) {
    out += std::to_string(connectivity[k]);
    out += (k + 1) % points_per_cell == 0 ? '\n' : ' ';
  }
  close_array(out);
  open_array(out, "Int64", "offsets", 1);
  for (std::size_t end = points_per_cell; end <= connectivity.size(); end += points_per_cell) {
    out += std::to_string(end);
    out += '\n';
  }
  close_array(out);
  out += "      </";
  out += section;
  out += ">\n";
}

void check_grain_index(int index, const Snapshot& snapshot, const char* where) {
  if (index < 0 || static_cast<std::size_t>(index) >= snapshot.grains.size()) {
    throw std::invalid_argument(std::string("VTK writer: ") + where + " names grain " +
                                std::to_string(index) + " of " +
                                std::to_string(snapshot.grains.size()));
  }
}

}  // namespace

std::string grains_vtp(const Snapshot& snapshot) {
  const std::vector<SnapshotGrain>& grains = snapshot.grains;
  std::string out;
  out.reserve(256 + grains.size() * 160);
  begin_document(out, snapshot.time);
  const std::string count = std::to_string(grains.size());
  out += "    <Piece NumberOfPoints=\"" + count + "\" NumberOfVerts=\"" + count +
         "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  out += "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  open_array(out, "Int32", "id", 1);
  for (const SnapshotGrain& g : grains) out += std::to_string(g.id) + '\n';
  close_array(out);
  real_array(out, "radius", grains, [](const SnapshotGrain& g) { return g.radius; });
  vector_array(out, "velocity", grains, [](const SnapshotGrain& g) { return g.velocity; });
  real_array(out, "angle", grains, [](const SnapshotGrain& g) { return g.angle; });
  real_array(out, "spin", grains, [](const SnapshotGrain& g) { return g.spin; });
  flag_array(out, "on_boundary", grains, [](const SnapshotGrain& g) { return g.on_boundary; });
  out += "      </PointData>\n";
  append_points(out, grains);
  // Without cells ParaView shows nothing in its Surface representation: one vertex per grain.
  std::vector<long long> vertices(grains.size());
  for (std::size_t k = 0; k < vertices.size(); ++k) vertices[k] = static_cast<long long>(k);
  append_cells(out, "Verts", vertices, 1);
  end_document(out);
  return out;
}

std::string contacts_vtp(const Snapshot& snapshot) {
  const std::vector<SnapshotContact>& contacts = snapshot.contacts;
  std::vector<long long> lines;
  lines.reserve(2 * contacts.size());
  for (const SnapshotContact& c : contacts) {
    check_grain_index(c.i, snapshot, "a contact");
    check_grain_index(c.j, snapshot, "a contact");
    lines.push_back(c.i);
    lines.push_back(c.j);
  }
  std::string out;
  out.reserve(256 + snapshot.grains.size() * 60 + contacts.size() * 260);
  begin_document(out, snapshot.time);
  out += "    <Piece NumberOfPoints=\"" + std::to_string(snapshot.grains.size()) +
         "\" NumberOfVerts=\"0\" NumberOfLines=\"" + std::to_string(contacts.size()) +
         "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  out += "      <CellData Scalars=\"total_normal\" Vectors=\"normal\">\n";
  using C = SnapshotContact;
  vector_array(out, "normal", contacts, [](const C& c) { return c.normal; });
  real_array(out, "mechanical_normal", contacts, [](const C& c) { return c.mechanical_normal; });
  real_array(out, "capillary", contacts, [](const C& c) { return c.capillary; });
  real_array(out, "total_normal", contacts, [](const C& c) { return c.total_normal; });
  real_array(out, "tangential", contacts, [](const C& c) { return c.tangential; });
  real_array(out, "gap", contacts, [](const C& c) { return c.gap; });
  flag_array(out, "has_meniscus", contacts, [](const C& c) { return c.has_meniscus; });
  real_array(out, "suction", contacts, [](const C& c) { return c.suction; });
  real_array(out, "meniscus_volume", contacts, [](const C& c) { return c.meniscus_volume; });
  flag_array(out, "in_contact", contacts, [](const C& c) { return c.in_contact; });
  flag_array(out, "sliding", contacts, [](const C& c) { return c.sliding; });
  out += "      </CellData>\n";
  append_points(out, snapshot.grains);
  append_cells(out, "Lines", lines, 2);
  end_document(out);
  return out;
}

void write_grains_vtp(const std::string& path, const Snapshot& snapshot) {
  write_file_atomically(path, grains_vtp(snapshot));
}

void write_contacts_vtp(const std::string& path, const Snapshot& snapshot) {
  write_file_atomically(path, contacts_vtp(snapshot));
}

VtkSeriesWriter::VtkSeriesWriter(std::string directory, std::string basename)
    : directory_(std::move(directory)), basename_(std::move(basename)) {
  if (basename_.empty()) throw std::invalid_argument("VtkSeriesWriter: empty basename");
  if (directory_.empty()) directory_ = ".";
  std::filesystem::create_directories(directory_);
}

std::string VtkSeriesWriter::pvd_path() const {
  return (std::filesystem::path(directory_) / (basename_ + ".pvd")).string();
}

std::vector<double> VtkSeriesWriter::times() const {
  std::vector<double> out;
  for (const Entry& e : entries_) out.push_back(e.time);
  return out;
}

void VtkSeriesWriter::restore(const std::vector<double>& times) {
  entries_.clear();
  for (double time : times) {
    char index[24];
    std::snprintf(index, sizeof index, "%06zu", entries_.size());
    entries_.push_back({time, basename_ + "_grains_" + index + ".vtp", basename_ + "_contacts_" + index + ".vtp"});
  }
}

VtkSnapshotFiles VtkSeriesWriter::add(const Snapshot& snapshot) {
  char index[24];
  std::snprintf(index, sizeof index, "%06zu", entries_.size());
  Entry entry{snapshot.time, basename_ + "_grains_" + index + ".vtp",
              basename_ + "_contacts_" + index + ".vtp"};
  const std::filesystem::path directory(directory_);
  VtkSnapshotFiles files{(directory / entry.grains_file).string(),
                         (directory / entry.contacts_file).string()};
  write_grains_vtp(files.grains, snapshot);
  write_contacts_vtp(files.contacts, snapshot);
  // Listed only once both files are complete, so the collection never points at a missing file.
  entries_.push_back(std::move(entry));
  write_file_atomically(pvd_path(), collection());
  return files;
}

std::string VtkSeriesWriter::collection() const {
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <Collection>\n";
  for (const Entry& e : entries_) {
    const std::string time = format_round_trip(e.time);
    out += "    <DataSet timestep=\"" + time + "\" part=\"0\" name=\"grains\" file=\"" +
           xml_escape(e.grains_file) + "\"/>\n";
    out += "    <DataSet timestep=\"" + time + "\" part=\"1\" name=\"contacts\" file=\"" +
           xml_escape(e.contacts_file) + "\"/>\n";
  }
  out += "  </Collection>\n";
  out += "</VTKFile>\n";
  return out;
}

}  // namespace wetgrain::io
