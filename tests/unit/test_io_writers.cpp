// Output writers: atomic files, CSV timeseries, VTK PolyData snapshots, SVG force chains.
#include <catch2/catch.hpp>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "wetgrain/io/atomic_file.hpp"
#include "wetgrain/io/csv_writer.hpp"
#include "wetgrain/io/svg_force_chains.hpp"
#include "wetgrain/io/vtk_writer.hpp"

using namespace wetgrain;
using namespace wetgrain::io;
namespace fs = std::filesystem;

namespace {

// A fresh directory per test case, so concurrent runs and leftovers cannot interfere.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "wetgrain_io_test_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed: " + std::string(std::strerror(errno)));
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Names of the entries that are temporaries of AtomicFile.
  std::vector<std::string> temporaries() const {
    std::vector<std::string> out;
    for (const auto& entry : fs::directory_iterator(path_)) {
      const std::string name = entry.path().filename().string();
      if (name.find(".tmp-") != std::string::npos) out.push_back(name);
    }
    return out;
  }

 private:
  fs::path path_;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, separator)) out.push_back(item);
  return out;
}

std::uint64_t bits(double value) {
  std::uint64_t out = 0;
  std::memcpy(&out, &value, sizeof out);
  return out;
}

// Checks that every start tag has its end tag, properly nested (the XML the writers produce has
// no comments or CDATA, so this is all well-formedness needs beyond escaping).
bool tags_balance(const std::string& xml) {
  std::vector<std::string> open;
  std::size_t at = 0;
  while ((at = xml.find('<', at)) != std::string::npos) {
    const std::size_t end = xml.find('>', at);
    if (end == std::string::npos) return false;
    const std::string tag = xml.substr(at + 1, end - at - 1);
    at = end + 1;
    if (tag.empty() || tag[0] == '?') continue;
    if (tag.back() == '/') continue;
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return false;
      open.pop_back();
    } else {
      open.push_back(tag.substr(0, tag.find(' ')));
    }
  }
  return open.empty();
}

std::string attribute(const std::string& element, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t begin = element.find(key);
  if (begin == std::string::npos) return {};
  const std::size_t value = begin + key.size();
  return element.substr(value, element.find('"', value) - value);
}

// The text between <tag ...> and </tag> (first occurrence), empty if absent.
std::string section(const std::string& xml, const std::string& tag) {
  const std::size_t open = xml.find("<" + tag + ">") != std::string::npos
                               ? xml.find("<" + tag + ">")
                               : xml.find("<" + tag + " ");
  if (open == std::string::npos) return {};
  const std::size_t close = xml.find("</" + tag + ">", open);
  return close == std::string::npos ? std::string() : xml.substr(open, close - open);
}

struct ParsedArray {
  std::string type;
  int components = 1;
  std::vector<std::string> values;
};

// Every DataArray of one section, by Name, with its whitespace-separated values.
std::map<std::string, ParsedArray> data_arrays(const std::string& text) {
  std::map<std::string, ParsedArray> out;
  std::size_t at = 0;
  while ((at = text.find("<DataArray", at)) != std::string::npos) {
    const std::size_t head_end = text.find('>', at);
    const std::size_t close = text.find("</DataArray>", head_end);
    const std::string head = text.substr(at, head_end - at);
    ParsedArray array;
    array.type = attribute(head, "type");
    const std::string components = attribute(head, "NumberOfComponents");
    if (!components.empty()) array.components = std::stoi(components);
    std::istringstream values(text.substr(head_end + 1, close - head_end - 1));
    for (std::string value; values >> value;) array.values.push_back(value);
    out[attribute(head, "Name")] = array;
    at = close;
  }
  return out;
}

// A small hexagonal patch, r = 20 um: six grains, nine contacts with a spread of total forces,
// two of them negative (capillary-dominated).
Snapshot sample_snapshot() {
  const double r = 20e-6;
  const double h = std::sqrt(3.0) * r;
  Snapshot s;
  s.time = 1.25e-3;
  s.label = "breakpoint 2 (p = 10 kPa) & <test>";
  s.applied_p = 10e3;
  s.suction = 90e3;
  const Vec2 centres[] = {{0, 0}, {2 * r, 0}, {4 * r, 0}, {r, h}, {3 * r, h}, {2 * r, 2 * h}};
  for (int k = 0; k < 6; ++k) {
    SnapshotGrain g;
    g.id = k;
    g.position = centres[k];
    g.radius = r * (1.0 + 0.01 * k);
    g.velocity = {1e-4 * k, -2e-5 * k};
    g.angle = 0.1 * k;
    g.spin = -0.5 * k;
    g.on_boundary = k != 4;
    s.grains.push_back(g);
  }
  const int pairs[][2] = {{0, 1}, {1, 2}, {0, 3}, {1, 3}, {1, 4}, {2, 4}, {3, 4}, {3, 5}, {4, 5}};
  const double total_normal[] = {5e-5, 3e-5, -1e-5, 2e-6, 6.72e-5, -4e-6, 1.2e-5, 8e-6, 4e-5};
  const double tangential[] = {1e-5, -2e-6, 3e-6, 0.0, 5e-6, 1e-6, -7e-6, 0.0, 2e-6};
  for (int k = 0; k < 9; ++k) {
    SnapshotContact c;
    c.i = pairs[k][0];
    c.j = pairs[k][1];
    const Vec2 d = s.grains[c.j].position - s.grains[c.i].position;
    c.normal = (1.0 / norm(d)) * d;
    c.gap = 1e-8 * (k - 4);
    c.capillary = 1e-5;
    c.total_normal = total_normal[k];
    c.mechanical_normal = c.total_normal + c.capillary;
    c.tangential = tangential[k];
    c.in_contact = c.gap <= 0;
    c.has_meniscus = k % 2 == 0;
    c.suction = c.has_meniscus ? 9e4 + k : 0.0;
    c.meniscus_volume = c.has_meniscus ? 1e-18 * k : 0.0;
    c.sliding = k == 4;
    s.contacts.push_back(c);
  }
  s.boundary = {0, 1, 2, 5, 3};
  return s;
}

double total_force(const SnapshotContact& c) { return std::hypot(c.total_normal, c.tangential); }

std::vector<std::string> elements(const std::string& xml, const std::string& start) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while ((at = xml.find(start, at)) != std::string::npos) {
    const std::size_t end = xml.find('>', at);
    out.push_back(xml.substr(at, end - at + 1));
    at = end;
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// AtomicFile

TEST_CASE("AtomicFile without commit leaves neither the file nor its temporary", "[io][atomic]") {
  TempDir dir;
  const std::string path = dir.file("result.txt");
  {
    AtomicFile file(path);
    file.write("half a result");
    CHECK(fs::exists(file.temporary_path()));
    CHECK_FALSE(fs::exists(path));
  }
  CHECK_FALSE(fs::exists(path));
  CHECK(dir.temporaries().empty());

  // The same when the writing code throws.
  try {
    AtomicFile file(path);
    file.write("doomed");
    throw std::runtime_error("simulated failure");
  } catch (const std::runtime_error&) {
  }
  CHECK_FALSE(fs::exists(path));
  CHECK(dir.temporaries().empty());
}

TEST_CASE("AtomicFile commit renames the complete file and leaves no temporary", "[io][atomic]") {
  TempDir dir;
  const std::string path = dir.file("result.txt");
  write_file_atomically(path, "old content\n");
  // Larger than the internal buffer, so several writes happen before the rename.
  std::string big;
  for (int k = 0; k < 20000; ++k) big += "line " + std::to_string(k) + '\n';
  {
    AtomicFile file(path);
    CHECK(file.temporary_path().rfind(path + ".tmp-", 0) == 0);
    file.write(big.substr(0, 1000));
    file.write(big.substr(1000));
    CHECK(read_text(path) == "old content\n");  // the old result stays until commit
    file.commit();
    CHECK(file.committed());
    CHECK_THROWS_AS(file.write("more"), std::logic_error);
    CHECK_THROWS_AS(file.commit(), std::logic_error);
  }
  CHECK(read_text(path) == big);
  CHECK(dir.temporaries().empty());
}

TEST_CASE("AtomicFile can keep the temporary of an abandoned file", "[io][atomic]") {
  TempDir dir;
  const std::string path = dir.file("partial.txt");
  std::string temporary;
  {
    AtomicFile file(path, OnAbandon::keep_temporary);
    temporary = file.temporary_path();
    file.write("rows so far\n");
  }
  CHECK_FALSE(fs::exists(path));
  CHECK(read_text(temporary) == "rows so far\n");
}

TEST_CASE("AtomicFile errors name the path and the system's reason", "[io][atomic]") {
  TempDir dir;
  SECTION("cannot open") {
    const std::string path = dir.file("no/such/directory/result.txt");
    try {
      AtomicFile file(path);
      FAIL("no exception");
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      CHECK(what.find(path) != std::string::npos);
      CHECK(what.find(std::strerror(ENOENT)) != std::string::npos);
    }
  }
  SECTION("cannot rename onto a non-empty directory") {
    const std::string path = dir.file("occupied");
    fs::create_directory(path);
    write_file_atomically(path + "/inside", "x");
    {
      AtomicFile file(path);
      file.write("content");
      try {
        file.commit();
        FAIL("no exception");
      } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        CHECK(what.find(path) != std::string::npos);
        CHECK(what.find("rename") != std::string::npos);
      }
      CHECK_FALSE(file.committed());
    }
    CHECK(dir.temporaries().empty());
    CHECK(fs::is_directory(path));
  }
}

// ---------------------------------------------------------------------------------------------
// CSV

TEST_CASE("format_round_trip is the shortest of %.15g/%.16g/%.17g that reads back", "[io][csv]") {
  CHECK(format_round_trip(0.1) == "0.1");
  CHECK(format_round_trip(1.0) == "1");
  CHECK(format_round_trip(-2.5e-300) == "-2.5e-300");
  CHECK(format_round_trip(0.1 + 0.2) == "0.30000000000000004");  // needs all 17 digits
  CHECK(format_round_trip(-0.0) == "-0");
  CHECK(format_round_trip(std::numeric_limits<double>::quiet_NaN()) == "nan");
  CHECK(format_round_trip(-std::numeric_limits<double>::infinity()) == "-inf");
  std::mt19937_64 random(20020101);
  for (int k = 0; k < 20000; ++k) {
    const std::uint64_t pattern = random();
    double value = 0.0;
    std::memcpy(&value, &pattern, sizeof value);
    if (!std::isfinite(value)) continue;
    const std::string text = format_round_trip(value);
    REQUIRE(bits(std::strtod(text.c_str(), nullptr)) == bits(value));
  }
  // A decimal of at most 15 significant digits survives decimal -> double -> %.15g (DBL_DIG),
  // so it comes back as those digits, not as a 17-digit neighbour.
  std::uniform_int_distribution<long long> mantissa(1, 999999999999999LL);
  for (int k = 0; k < 20000; ++k) {
    char decimal[40];
    std::snprintf(decimal, sizeof decimal, "%llde%d", mantissa(random), k % 40 - 25);
    const double value = std::strtod(decimal, nullptr);
    char fifteen[40];
    std::snprintf(fifteen, sizeof fifteen, "%.15g", value);
    REQUIRE(format_round_trip(value) == fifteen);
  }
}

TEST_CASE("CSV table reads back every double exactly", "[io][csv]") {
  TempDir dir;
  const std::string path = dir.file("timeseries.csv");
  const std::vector<std::string> columns = {"time", "porosity", "stress, xx", "q\"uoted"};
  std::vector<std::vector<double>> rows = {
      {0.0, -0.0, 1.0 / 3.0, 0.1 + 0.2},
      {std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(),
       std::numeric_limits<double>::max(), -std::numeric_limits<double>::max()},
      {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 1e-9,
       std::numeric_limits<double>::quiet_NaN()},
  };
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int k = 0; k < 500; ++k) {
    rows.push_back({k * 5e-9, 0.3 + 0.01 * uniform(random), uniform(random) * 1e4,
                    std::ldexp(uniform(random), static_cast<int>(k % 200) - 100)});
  }
  {
    CsvWriter writer(path, columns, {"wetgrain timeseries", "two\nlines"});
    for (const auto& row : rows) writer.write_row(row);
    CHECK_THROWS_AS(writer.write_row({1.0, 2.0}), std::invalid_argument);
    CHECK(writer.rows_written() == rows.size());
    CHECK_FALSE(fs::exists(path));  // still running: only the temporary exists
    writer.finish();
    CHECK(writer.finished());
  }
  CHECK(dir.temporaries().empty());

  const std::vector<std::string> lines = split(read_text(path), '\n');
  REQUIRE(lines.size() == 4 + rows.size());
  CHECK(lines[0] == "# wetgrain timeseries");
  CHECK(lines[1] == "# two");
  CHECK(lines[2] == "# lines");
  CHECK(lines[3] == "time,porosity,\"stress, xx\",\"q\"\"uoted\"");
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::vector<std::string> fields = split(lines[4 + r], ',');
    REQUIRE(fields.size() == columns.size());
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const double back = std::strtod(fields[c].c_str(), nullptr);
      if (std::isnan(rows[r][c])) {
        CHECK(std::isnan(back));
      } else {
        CHECK(bits(back) == bits(rows[r][c]));
      }
    }
  }
}

TEST_CASE("CSV writer destroyed before finish leaves no final file", "[io][csv]") {
  TempDir dir;
  const std::string path = dir.file("timeseries.csv");
  std::string temporary;
  try {
    CsvWriter writer(path, {"time", "energy"});
    temporary = writer.temporary_path();
    writer.write_row({0.0, 1.5});
    writer.write_row({1e-6, 1.25});
    throw std::runtime_error("simulated divergence");
  } catch (const std::runtime_error&) {
  }
  CHECK_FALSE(fs::exists(path));
  // What the run managed to write stays, under the temporary's name, for diagnosis.
  CHECK(read_text(temporary) == "time,energy\n0,1.5\n1e-06,1.25\n");
}

TEST_CASE("units side-table", "[io][csv]") {
  TempDir dir;
  const std::string path = dir.file("timeseries_units.csv");
  write_units_csv(path, {{"time", "s"}, {"p", "Pa"}, {"stress, xx", "Pa"}});
  CHECK(read_text(path) == "column,unit\ntime,s\np,Pa\n\"stress, xx\",Pa\n");
  CHECK(dir.temporaries().empty());
}

// ---------------------------------------------------------------------------------------------
// VTK

TEST_CASE("grains .vtp parses back with the right counts and exact values", "[io][vtk]") {
  TempDir dir;
  const Snapshot s = sample_snapshot();
  const std::string path = dir.file("grains.vtp");
  write_grains_vtp(path, s);
  const std::string xml = read_text(path);
  CHECK(xml == grains_vtp(s));
  CHECK(tags_balance(xml));
  CHECK(xml.find("<VTKFile type=\"PolyData\"") != std::string::npos);

  const std::string piece = elements(xml, "<Piece")[0];
  const std::size_t n = s.grains.size();
  REQUIRE(std::stoul(attribute(piece, "NumberOfPoints")) == n);
  REQUIRE(std::stoul(attribute(piece, "NumberOfVerts")) == n);
  CHECK(attribute(piece, "NumberOfLines") == "0");

  const auto point_data = data_arrays(section(xml, "PointData"));
  const std::map<std::string, std::pair<std::string, int>> expected = {
      {"id", {"Int32", 1}},         {"radius", {"Float64", 1}}, {"velocity", {"Float64", 3}},
      {"angle", {"Float64", 1}},    {"spin", {"Float64", 1}},   {"on_boundary", {"UInt8", 1}}};
  REQUIRE(point_data.size() == expected.size());
  for (const auto& [name, type_components] : expected) {
    INFO(name);
    REQUIRE(point_data.count(name) == 1);
    const ParsedArray& array = point_data.at(name);
    CHECK(array.type == type_components.first);
    CHECK(array.components == type_components.second);
    CHECK(array.values.size() == n * static_cast<std::size_t>(array.components));
  }
  const auto points = data_arrays(section(xml, "Points"));
  REQUIRE(points.size() == 1);
  const ParsedArray& positions = points.begin()->second;
  REQUIRE(positions.components == 3);
  REQUIRE(positions.values.size() == 3 * n);
  const auto verts = data_arrays(section(xml, "Verts"));
  CHECK(verts.at("connectivity").values.size() == n);
  CHECK(verts.at("offsets").values.back() == std::to_string(n));

  for (std::size_t k = 0; k < n; ++k) {
    const SnapshotGrain& g = s.grains[k];
    CHECK(std::stoi(point_data.at("id").values[k]) == g.id);
    CHECK(std::strtod(point_data.at("radius").values[k].c_str(), nullptr) == g.radius);
    CHECK(std::strtod(point_data.at("velocity").values[3 * k + 1].c_str(), nullptr) ==
          g.velocity.y);
    CHECK(std::strtod(point_data.at("spin").values[k].c_str(), nullptr) == g.spin);
    CHECK(point_data.at("on_boundary").values[k] == (g.on_boundary ? "1" : "0"));
    CHECK(std::strtod(positions.values[3 * k].c_str(), nullptr) == g.position.x);
    CHECK(std::strtod(positions.values[3 * k + 1].c_str(), nullptr) == g.position.y);
    CHECK(positions.values[3 * k + 2] == "0");
  }
  const auto field_data = data_arrays(section(xml, "FieldData"));
  CHECK(std::strtod(field_data.at("TimeValue").values.at(0).c_str(), nullptr) == s.time);
  CHECK(dir.temporaries().empty());
}

TEST_CASE("contacts .vtp: one line cell per contact, cell data of the right length", "[io][vtk]") {
  TempDir dir;
  const Snapshot s = sample_snapshot();
  const std::string path = dir.file("contacts.vtp");
  write_contacts_vtp(path, s);
  const std::string xml = read_text(path);
  CHECK(tags_balance(xml));

  const std::string piece = elements(xml, "<Piece")[0];
  const std::size_t m = s.contacts.size();
  REQUIRE(std::stoul(attribute(piece, "NumberOfPoints")) == s.grains.size());
  REQUIRE(std::stoul(attribute(piece, "NumberOfLines")) == m);
  CHECK(attribute(piece, "NumberOfVerts") == "0");

  const auto cell_data = data_arrays(section(xml, "CellData"));
  const std::vector<std::string> scalars = {"mechanical_normal", "capillary", "total_normal",
                                            "tangential", "gap", "suction", "meniscus_volume"};
  const std::vector<std::string> flags = {"has_meniscus", "in_contact", "sliding"};
  REQUIRE(cell_data.size() == 1 + scalars.size() + flags.size());
  REQUIRE(cell_data.count("normal") == 1);
  CHECK(cell_data.at("normal").components == 3);
  CHECK(cell_data.at("normal").values.size() == 3 * m);
  for (const auto& name : scalars) {
    INFO(name);
    REQUIRE(cell_data.count(name) == 1);
    CHECK(cell_data.at(name).type == "Float64");
    CHECK(cell_data.at(name).values.size() == m);
  }
  for (const auto& name : flags) {
    INFO(name);
    REQUIRE(cell_data.count(name) == 1);
    CHECK(cell_data.at(name).type == "UInt8");
    CHECK(cell_data.at(name).values.size() == m);
  }
  const auto lines = data_arrays(section(xml, "Lines"));
  REQUIRE(lines.at("connectivity").values.size() == 2 * m);
  REQUIRE(lines.at("offsets").values.size() == m);
  for (std::size_t k = 0; k < m; ++k) {
    const SnapshotContact& c = s.contacts[k];
    CHECK(std::stoi(lines.at("connectivity").values[2 * k]) == c.i);
    CHECK(std::stoi(lines.at("connectivity").values[2 * k + 1]) == c.j);
    CHECK(std::stoul(lines.at("offsets").values[k]) == 2 * (k + 1));
    CHECK(std::strtod(cell_data.at("total_normal").values[k].c_str(), nullptr) == c.total_normal);
    CHECK(std::strtod(cell_data.at("normal").values[3 * k].c_str(), nullptr) == c.normal.x);
    CHECK(cell_data.at("sliding").values[k] == (c.sliding ? "1" : "0"));
  }

  Snapshot broken = s;
  broken.contacts[0].j = 99;
  CHECK_THROWS_AS(contacts_vtp(broken), std::invalid_argument);
}

TEST_CASE("VTK series: .pvd lists every snapshot with its time, files all present", "[io][vtk]") {
  TempDir dir;
  const std::string directory = dir.file("vtk");  // created by the writer
  VtkSeriesWriter series(directory, "run");
  Snapshot s = sample_snapshot();
  const std::vector<double> times = {0.0, 2.5e-7, 1.0 / 3.0};
  for (std::size_t k = 0; k < times.size(); ++k) {
    s.time = times[k];
    const VtkSnapshotFiles files = series.add(s);
    CHECK(fs::exists(files.grains));
    CHECK(fs::exists(files.contacts));
    const std::string pvd = read_text(series.pvd_path());
    CHECK(tags_balance(pvd));
    CHECK(elements(pvd, "<DataSet").size() == 2 * (k + 1));
  }
  CHECK(series.size() == times.size());
  CHECK(series.pvd_path() == directory + "/run.pvd");

  const std::vector<std::string> datasets = elements(read_text(series.pvd_path()), "<DataSet");
  for (std::size_t k = 0; k < datasets.size(); ++k) {
    const std::string& d = datasets[k];
    CHECK(std::strtod(attribute(d, "timestep").c_str(), nullptr) == times[k / 2]);
    CHECK(attribute(d, "part") == (k % 2 == 0 ? "0" : "1"));
    CHECK(fs::exists(fs::path(directory) / attribute(d, "file")));
  }
  CHECK(attribute(datasets[2], "file") == "run_grains_000001.vtp");
  for (const auto& entry : fs::directory_iterator(directory)) {
    CHECK(entry.path().filename().string().find(".tmp-") == std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------
// SVG force chains

TEST_CASE("SVG: one rectangle per contact above threshold, dotted when negative", "[io][svg]") {
  const Snapshot s = sample_snapshot();
  double max_force = 0.0;
  for (const auto& c : s.contacts) max_force = std::max(max_force, total_force(c));

  for (const double threshold : {0.0, 0.15, 0.5}) {
    INFO("threshold " << threshold);
    ForceChainOptions options;
    options.threshold_fraction = threshold;
    const std::string svg = force_chains_svg(s, options);
    CHECK(tags_balance(svg));
    std::vector<const SnapshotContact*> shown;
    for (const auto& c : s.contacts) {
      if (threshold == 0.0 || total_force(c) > threshold * max_force) shown.push_back(&c);
    }
    const std::vector<std::string> rects = elements(svg, "<rect class=\"force-");
    REQUIRE(rects.size() == shown.size());
    CHECK(elements(svg, "<rect").size() == shown.size() + 1);  // + the background
    for (std::size_t k = 0; k < rects.size(); ++k) {
      const bool negative = shown[k]->total_normal < 0.0;
      CHECK(attribute(rects[k], "class") == (negative ? "force-negative" : "force-positive"));
      CHECK((rects[k].find("stroke-dasharray") != std::string::npos) == negative);
      CHECK(attribute(rects[k], "fill") == (negative ? "none" : "black"));
    }
    std::size_t negatives = 0;
    for (const auto* c : shown) negatives += c->total_normal < 0.0 ? 1 : 0;
    CHECK(elements(svg, "<rect class=\"force-negative\"").size() == negatives);
    if (threshold == 0.0) CHECK(negatives > 0);  // the sample has negative contacts to draw
    CHECK(elements(svg, "<circle").size() == s.grains.size());
    CHECK(elements(svg, "<polygon class=\"boundary\"").size() == 1);
    // Negative forces only (Figure 31, left): exactly the dotted rectangles of the full picture,
    // with the same widths (scaled to the largest force of all contacts).
    options.negative_only = true;
    const std::string only = force_chains_svg(s, options);
    CHECK(tags_balance(only));
    const std::vector<std::string> dotted = elements(svg, "<rect class=\"force-negative\"");
    CHECK(elements(only, "<rect class=\"force-").size() == negatives);
    CHECK(elements(only, "<rect class=\"force-negative\"") == dotted);
    CHECK(only.find("negative total normal forces only") != std::string::npos);
  }
}

TEST_CASE("SVG: rectangle widths are proportional to the total contact force", "[io][svg]") {
  const Snapshot s = sample_snapshot();
  ForceChainOptions options;
  options.max_force_width_px = 12.0;
  const std::vector<std::string> rects =
      elements(force_chains_svg(s, options), "<rect class=\"force-");
  REQUIRE(rects.size() == s.contacts.size());
  double max_force = 0.0;
  for (const auto& c : s.contacts) max_force = std::max(max_force, total_force(c));
  const auto width_of = [&](std::size_t k) { return std::stod(attribute(rects[k], "height")); };
  const std::size_t largest = 4;  // contact 4 carries the largest force
  CHECK(width_of(largest) == Approx(12.0).epsilon(1e-9));
  for (std::size_t k = 0; k < rects.size(); ++k) {
    INFO("contact " << k);
    // Widths carry six significant digits: each within 5e-6, a ratio within 1e-5.
    CHECK(width_of(k) / width_of(largest) ==
          Approx(total_force(s.contacts[k]) / max_force).epsilon(1.1e-5));
    CHECK(width_of(k) / width_of(0) ==
          Approx(total_force(s.contacts[k]) / total_force(s.contacts[0])).epsilon(1.1e-5));
  }
  // Rectangles span centre to centre: all nine contacts join grains 2r apart.
  const double first_length = std::stod(attribute(rects[0], "width"));
  for (const auto& rect : rects) {
    CHECK(std::stod(attribute(rect, "width")) == Approx(first_length).epsilon(1e-3));
  }
}

TEST_CASE("SVG: y axis up, caption with the largest force", "[io][svg]") {
  const Snapshot s = sample_snapshot();
  ForceChainOptions options;
  options.threshold_fraction = 0.15;
  const std::string svg = force_chains_svg(s, options);
  const std::vector<std::string> circles = elements(svg, "<circle");
  REQUIRE(circles.size() == 6);
  // Grain 5 is the highest in the model, so it is nearest the top of the image.
  CHECK(std::stod(attribute(circles[5], "cy")) < std::stod(attribute(circles[3], "cy")));
  CHECK(std::stod(attribute(circles[3], "cy")) < std::stod(attribute(circles[0], "cy")));
  CHECK(std::stod(attribute(circles[2], "cx")) > std::stod(attribute(circles[0], "cx")));
  CHECK(svg.find("Maximum force: 6.74e-05 N") != std::string::npos);
  CHECK(svg.find("breakpoint 2 (p = 10 kPa) &amp; &lt;test&gt;") != std::string::npos);
  CHECK(svg.find("t = 0.00125 s") != std::string::npos);

  options.draw_boundary = false;
  options.draw_grains = false;
  options.draw_caption = false;
  const std::string bare = force_chains_svg(s, options);
  CHECK(elements(bare, "<circle").empty());
  CHECK(elements(bare, "<polygon").empty());
  CHECK(elements(bare, "<text").empty());

  options.threshold_fraction = 1.0;
  CHECK_THROWS_AS(force_chains_svg(s, options), std::invalid_argument);
}

TEST_CASE("SVG: the same snapshot gives byte-identical files", "[io][svg]") {
  TempDir dir;
  const Snapshot s = sample_snapshot();
  ForceChainOptions options;
  options.threshold_fraction = 0.15;
  write_force_chains_svg(dir.file("a.svg"), s, options);
  write_force_chains_svg(dir.file("b.svg"), sample_snapshot(), options);
  const std::string a = read_text(dir.file("a.svg"));
  CHECK(a == read_text(dir.file("b.svg")));
  CHECK(a == force_chains_svg(s, options));
  CHECK(dir.temporaries().empty());
}
