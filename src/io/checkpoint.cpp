#include "wetgrain/io/checkpoint.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace wetgrain::io {

namespace {

std::string hex_of(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  char text[20];
  std::snprintf(text, sizeof text, "%016" PRIx64, bits);
  return text;
}

bool double_of(const std::string& text, double& value) {
  if (text.size() != 16 || text.find_first_not_of("0123456789abcdef") != std::string::npos) return false;
  const std::uint64_t bits = std::strtoull(text.c_str(), nullptr, 16);
  std::memcpy(&value, &bits, sizeof value);
  return true;
}

std::vector<double> flatten(const std::vector<Vec2>& v) {
  std::vector<double> out;
  out.reserve(2 * v.size());
  for (const Vec2& x : v) {
    out.push_back(x.x);
    out.push_back(x.y);
  }
  return out;
}

std::vector<Vec2> pairs_of(const std::vector<double>& flat) {
  std::vector<Vec2> out;
  for (std::size_t k = 0; k + 1 < flat.size(); k += 2) out.push_back({flat[k], flat[k + 1]});
  return out;
}

template <class T>
std::vector<long long> widen(const std::vector<T>& v) {
  return std::vector<long long>(v.begin(), v.end());
}

std::vector<int> narrow(const std::vector<long long>& v) { return std::vector<int>(v.begin(), v.end()); }

}  // namespace

void CheckpointData::put_text(const std::string& key, const std::string& value) {
  std::string hex;
  char byte[4];
  for (unsigned char c : value) {
    std::snprintf(byte, sizeof byte, "%02x", c);
    hex += byte;
  }
  index_[key] = records_.size();
  records_.push_back({key, 't', {hex}});
}

void CheckpointData::put_doubles(const std::string& key, const std::vector<double>& values) {
  Record r{key, 'd', {}};
  for (double v : values) r.fields.push_back(hex_of(v));
  index_[key] = records_.size();
  records_.push_back(std::move(r));
}

void CheckpointData::put_ints(const std::string& key, const std::vector<long long>& values) {
  Record r{key, 'i', {}};
  for (long long v : values) r.fields.push_back(std::to_string(v));
  index_[key] = records_.size();
  records_.push_back(std::move(r));
}

std::string CheckpointData::serialise() const {
  std::string out = "wetgrain-checkpoint " + std::to_string(checkpoint_format) + "\n";
  for (const Record& r : records_) {
    out += r.key;
    out += ' ';
    out += r.kind;
    if (r.kind != 't') out += ' ' + std::to_string(r.fields.size());
    for (const std::string& f : r.fields) {
      out += ' ';
      out += f;
    }
    out += '\n';
  }
  out += "end\n";
  return out;
}

CheckpointData CheckpointData::parse(const std::string& text, const std::string& name) {
  CheckpointData data;
  data.name_ = name;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool ended = false;
  auto bad = [&](const std::string& what) {
    return CheckpointError(name + ":" + std::to_string(number) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++number;
    if (number == 1) {
      if (line.compare(0, 20, "wetgrain-checkpoint ") != 0) {
        throw bad("expected 'wetgrain-checkpoint " + std::to_string(checkpoint_format) + "' (is this a checkpoint?)");
      }
      if (line != "wetgrain-checkpoint " + std::to_string(checkpoint_format)) {
        throw bad("checkpoint format '" + line.substr(20) + "'; expected format " + std::to_string(checkpoint_format) +
                  " (written by another version of wetgrain)");
      }
      continue;
    }
    if (ended) throw bad("text after 'end'; expected the end of the file");
    if (line == "end") {
      ended = true;
      continue;
    }
    std::istringstream fields(line);
    Record r;
    std::string kind;
    if (!(fields >> r.key >> kind) || kind.size() != 1 || (kind[0] != 'd' && kind[0] != 'i' && kind[0] != 't')) {
      throw bad("expected 'key d|i|t ...'");
    }
    r.kind = kind[0];
    if (r.kind == 't') {
      std::string hex;
      fields >> hex;
      r.fields.push_back(hex);
    } else {
      long count = -1;
      if (!(fields >> count) || count < 0) throw bad(r.key + ": expected a count");
      std::string f;
      while (fields >> f) r.fields.push_back(f);
      if (static_cast<long>(r.fields.size()) != count) {
        throw bad(r.key + ": " + std::to_string(r.fields.size()) + " values for a count of " + std::to_string(count));
      }
    }
    if (data.index_.count(r.key)) throw bad(r.key + ": a record given twice");
    data.index_[r.key] = data.records_.size();
    data.records_.push_back(std::move(r));
  }
  if (number == 0) throw bad("empty file; expected a checkpoint");
  if (!ended) throw bad("no 'end' line: the checkpoint is truncated");
  return data;
}

const CheckpointData::Record& CheckpointData::record(const std::string& key, char kind) const {
  const auto found = index_.find(key);
  if (found == index_.end()) throw CheckpointError(name_ + ": no record '" + key + "'");
  const Record& r = records_[found->second];
  if (r.kind != kind) throw CheckpointError(name_ + ": record '" + key + "' is of the wrong kind");
  return r;
}

std::string CheckpointData::text(const std::string& key) const {
  const Record& r = record(key, 't');
  const std::string& hex = r.fields.empty() ? std::string() : r.fields[0];
  if (hex.size() % 2 || hex.find_first_not_of("0123456789abcdef") != std::string::npos) {
    throw CheckpointError(name_ + ": record '" + key + "' is not hex text");
  }
  std::string out;
  for (std::size_t k = 0; k < hex.size(); k += 2) out += static_cast<char>(std::strtoul(hex.substr(k, 2).c_str(), nullptr, 16));
  return out;
}

std::vector<double> CheckpointData::doubles(const std::string& key, long expected_size) const {
  const Record& r = record(key, 'd');
  if (expected_size >= 0 && static_cast<long>(r.fields.size()) != expected_size) {
    throw CheckpointError(name_ + ": record '" + key + "' has " + std::to_string(r.fields.size()) + " values; expected " +
                          std::to_string(expected_size));
  }
  std::vector<double> out(r.fields.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (!double_of(r.fields[k], out[k])) throw CheckpointError(name_ + ": record '" + key + "': a malformed number");
  }
  return out;
}

std::vector<long long> CheckpointData::ints(const std::string& key, long expected_size) const {
  const Record& r = record(key, 'i');
  if (expected_size >= 0 && static_cast<long>(r.fields.size()) != expected_size) {
    throw CheckpointError(name_ + ": record '" + key + "' has " + std::to_string(r.fields.size()) + " values; expected " +
                          std::to_string(expected_size));
  }
  std::vector<long long> out(r.fields.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    char* end = nullptr;
    out[k] = std::strtoll(r.fields[k].c_str(), &end, 10);
    if (end == r.fields[k].c_str() || *end != '\0') {
      throw CheckpointError(name_ + ": record '" + key + "': a malformed integer");
    }
  }
  return out;
}

std::string fnv1a_hex(const std::string& text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char out[20];
  std::snprintf(out, sizeof out, "%016" PRIx64, h);
  return out;
}

void save_model(CheckpointData& d, const GranularModel& m) {
  const Particles& p = m.particles;
  d.put_doubles("particles.radius", p.radius);
  d.put_doubles("particles.mass", p.mass);
  d.put_doubles("particles.inertia", p.inertia);
  d.put_doubles("particles.position", flatten(p.position));
  d.put_doubles("particles.velocity", flatten(p.velocity));
  d.put_doubles("particles.angle", p.angle);
  d.put_doubles("particles.spin", p.spin);
  std::vector<long long> ci, cj, slip, flags;
  std::vector<double> values;
  for (const Contact& c : m.contacts) {
    ci.push_back(c.i);
    cj.push_back(c.j);
    slip.push_back(c.slip_sign);
    flags.push_back((c.has_meniscus ? 1 : 0) | (c.sliding ? 2 : 0) | (c.contact_mode ? 4 : 0) | (c.unloading ? 8 : 0) |
                    (c.submerged ? 16 : 0));
    for (double v : {c.tangential_displacement, c.max_overlap, c.normal.x, c.normal.y, c.gap, c.spring_force,
                     c.damping_force, c.capillary_force, c.tangential_force, c.meniscus_volume, c.suction, c.psi_hint,
                     c.dissolved_air}) {
      values.push_back(v);
    }
  }
  d.put_ints("contacts.i", ci);
  d.put_ints("contacts.j", cj);
  d.put_ints("contacts.slip_sign", slip);
  d.put_ints("contacts.flags", flags);
  d.put_doubles("contacts.values", values);
  std::vector<long long> pairs;
  for (const auto& [a, b] : m.neighbours.pairs()) {
    pairs.push_back(a);
    pairs.push_back(b);
  }
  d.put_ints("neighbours.pairs", pairs);
  d.put_doubles("neighbours.reference", flatten(m.neighbours.reference()));
  d.put_doubles("neighbours.reach_skin", {m.neighbours.reach(), m.neighbours.skin()});
  d.put_int("neighbours.builds", m.neighbours.builds());
  d.put_ints("boundary.walk", widen(m.boundary.walk));
  d.put_ints("boundary.component", widen(m.boundary.component));
  d.put_doubles("settings", {m.settings.suction, m.settings.friction, m.stress.p, m.stress.phi_mob, m.thickness, m.skin});
  d.put_ints("events", {m.events.contacts_made, m.events.contacts_lost, m.events.menisci_formed,
                        m.events.menisci_ruptured, m.events.slips});
  d.put_doubles("force", flatten(m.force));
  d.put_doubles("torque", m.torque);
  d.put_doubles("grain_water", m.grain_water);
  d.put_doubles("grain_air", m.grain_air);
  d.put_doubles("water", {m.boundary_inflow, m.initial_water, m.air_boundary_inflow, m.initial_air});
  d.put_ints("pore_events", {m.pore_events.rebuilds, m.pore_events.floods, m.pore_events.drains, m.pore_events.submerged});
  // The pore field: network, bonds and contents, as they are (pore indices are not stable
  // between builds, so the field is saved, not rebuilt).
  const water::PoreField& f = m.pore_field;
  const PoreNetwork& n = f.network;
  d.put_int("pores.built", f.built() ? 1 : 0);
  d.put_int("pores.count", static_cast<long long>(n.pores.size()));
  for (std::size_t k = 0; k < n.pores.size(); ++k) {
    const Pore& q = n.pores[k];
    const std::string key = "pore." + std::to_string(k) + ".";
    d.put_ints(key + "id_open_islands", {q.id, q.open ? 1 : 0, static_cast<long long>(q.island_walks.size())});
    d.put_ints(key + "walk", widen(q.walk));
    for (std::size_t w = 0; w < q.island_walks.size(); ++w) d.put_ints(key + "island." + std::to_string(w), widen(q.island_walks[w]));
    d.put_ints(key + "rattlers", widen(q.rattlers));
    d.put_doubles(key + "values", {q.polygon_area, q.solid_area, q.meniscus_area, q.free_area, q.centroid.x, q.centroid.y,
                                   q.equivalent_diameter});
  }
  d.put_ints("pores.exterior_planar", {n.exterior, n.planar ? 1 : 0});
  d.put_ints("pores.particle_bonds.offsets", widen(n.particle_bonds.offsets));
  d.put_ints("pores.particle_bonds.entries", widen(n.particle_bonds.entries));
  d.put_ints("pores.pore_bonds.offsets", widen(n.pore_bonds.offsets));
  d.put_ints("pores.pore_bonds.entries", widen(n.pore_bonds.entries));
  std::vector<long long> sides, bonds, flooded;
  for (const auto& s : n.bond_pores) {
    sides.push_back(s[0]);
    sides.push_back(s[1]);
  }
  for (const auto& [a, b] : f.bonds) {
    bonds.push_back(a);
    bonds.push_back(b);
  }
  std::vector<double> contents;
  for (const water::PoreContent& c : f.content) {
    contents.push_back(c.vapour_mass);
    contents.push_back(c.air_mass);
    contents.push_back(c.water_volume);
    flooded.push_back(c.flooded ? 1 : 0);
  }
  d.put_ints("pores.bond_pores", sides);
  d.put_ints("pores.bonds", bonds);
  d.put_doubles("pores.content", contents);
  d.put_ints("pores.flooded", flooded);
  d.put_doubles("pores.gas_volume", f.gas_volume);
  d.put_doubles("pores.free_area", f.free_area);
  d.put_double("pores.volume_floor_fraction", f.volume_floor_fraction);
}

void restore_model(const CheckpointData& d, GranularModel& m) {
  Particles& p = m.particles;
  const long n = static_cast<long>(p.size());  // the scene's sample: the same grains
  p.radius = d.doubles("particles.radius", n);
  p.mass = d.doubles("particles.mass", n);
  p.inertia = d.doubles("particles.inertia", n);
  p.position = pairs_of(d.doubles("particles.position", 2 * n));
  p.velocity = pairs_of(d.doubles("particles.velocity", 2 * n));
  p.angle = d.doubles("particles.angle", n);
  p.spin = d.doubles("particles.spin", n);
  const std::vector<long long> ci = d.ints("contacts.i");
  const long nc = static_cast<long>(ci.size());
  const std::vector<long long> cj = d.ints("contacts.j", nc), slip = d.ints("contacts.slip_sign", nc),
                               flags = d.ints("contacts.flags", nc);
  const std::vector<double> values = d.doubles("contacts.values", 13 * nc);
  m.contacts.assign(static_cast<std::size_t>(nc), Contact{});
  for (long k = 0; k < nc; ++k) {
    Contact& c = m.contacts[static_cast<std::size_t>(k)];
    if (ci[k] < 0 || cj[k] <= ci[k] || cj[k] >= n) throw CheckpointError(d.name() + ": contacts.i/j: a pair out of range");
    c.i = static_cast<int>(ci[k]);
    c.j = static_cast<int>(cj[k]);
    c.slip_sign = static_cast<int>(slip[k]);
    c.has_meniscus = flags[k] & 1;
    c.sliding = flags[k] & 2;
    c.contact_mode = flags[k] & 4;
    c.unloading = flags[k] & 8;
    c.submerged = flags[k] & 16;
    const double* v = values.data() + 13 * k;
    c.tangential_displacement = v[0];
    c.max_overlap = v[1];
    c.normal = {v[2], v[3]};
    c.gap = v[4];
    c.spring_force = v[5];
    c.damping_force = v[6];
    c.capillary_force = v[7];
    c.tangential_force = v[8];
    c.meniscus_volume = v[9];
    c.suction = v[10];
    c.psi_hint = v[11];
    c.dissolved_air = v[12];
  }
  const std::vector<long long> pair_ints = d.ints("neighbours.pairs");
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t k = 0; k + 1 < pair_ints.size(); k += 2) {
    pairs.emplace_back(static_cast<int>(pair_ints[k]), static_cast<int>(pair_ints[k + 1]));
  }
  const std::vector<double> reach_skin = d.doubles("neighbours.reach_skin", 2);
  m.neighbours.restore(std::move(pairs), pairs_of(d.doubles("neighbours.reference")), reach_skin[0], reach_skin[1],
                       static_cast<int>(d.integer("neighbours.builds")));
  m.boundary.walk = narrow(d.ints("boundary.walk"));
  m.boundary.component = narrow(d.ints("boundary.component"));
  const std::vector<double> s = d.doubles("settings", 6);
  m.settings.suction = s[0];
  m.settings.friction = s[1];
  m.stress.p = s[2];
  m.stress.phi_mob = s[3];
  m.thickness = s[4];
  m.skin = s[5];
  const std::vector<long long> e = d.ints("events", 5);
  m.events.contacts_made = e[0];
  m.events.contacts_lost = e[1];
  m.events.menisci_formed = e[2];
  m.events.menisci_ruptured = e[3];
  m.events.slips = e[4];
  m.force = pairs_of(d.doubles("force"));
  m.torque = d.doubles("torque");
  m.grain_water = d.doubles("grain_water");
  m.grain_air = d.doubles("grain_air");
  const std::vector<double> w = d.doubles("water", 4);
  m.boundary_inflow = w[0];
  m.initial_water = w[1];
  m.air_boundary_inflow = w[2];
  m.initial_air = w[3];
  const std::vector<long long> pe = d.ints("pore_events", 4);
  m.pore_events.rebuilds = pe[0];
  m.pore_events.floods = pe[1];
  m.pore_events.drains = pe[2];
  m.pore_events.submerged = pe[3];
  water::PoreField& f = m.pore_field;
  PoreNetwork& net = f.network;
  const long pores = static_cast<long>(d.integer("pores.count"));
  net.pores.assign(static_cast<std::size_t>(pores), Pore{});
  for (long k = 0; k < pores; ++k) {
    Pore& q = net.pores[static_cast<std::size_t>(k)];
    const std::string key = "pore." + std::to_string(k) + ".";
    const std::vector<long long> head = d.ints(key + "id_open_islands", 3);
    q.id = static_cast<int>(head[0]);
    q.open = head[1] != 0;
    q.walk = narrow(d.ints(key + "walk"));
    for (long long w2 = 0; w2 < head[2]; ++w2) q.island_walks.push_back(narrow(d.ints(key + "island." + std::to_string(w2))));
    q.rattlers = narrow(d.ints(key + "rattlers"));
    const std::vector<double> v = d.doubles(key + "values", 7);
    q.polygon_area = v[0];
    q.solid_area = v[1];
    q.meniscus_area = v[2];
    q.free_area = v[3];
    q.centroid = {v[4], v[5]};
    q.equivalent_diameter = v[6];
  }
  const std::vector<long long> ep = d.ints("pores.exterior_planar", 2);
  net.exterior = static_cast<int>(ep[0]);
  net.planar = ep[1] != 0;
  net.particle_bonds.offsets = narrow(d.ints("pores.particle_bonds.offsets"));
  net.particle_bonds.entries = narrow(d.ints("pores.particle_bonds.entries"));
  net.pore_bonds.offsets = narrow(d.ints("pores.pore_bonds.offsets"));
  net.pore_bonds.entries = narrow(d.ints("pores.pore_bonds.entries"));
  const std::vector<long long> sides = d.ints("pores.bond_pores");
  net.bond_pores.clear();
  for (std::size_t k = 0; k + 1 < sides.size(); k += 2) {
    net.bond_pores.push_back({static_cast<int>(sides[k]), static_cast<int>(sides[k + 1])});
  }
  const std::vector<long long> bonds = d.ints("pores.bonds");
  f.bonds.clear();
  for (std::size_t k = 0; k + 1 < bonds.size(); k += 2) f.bonds.emplace_back(static_cast<int>(bonds[k]), static_cast<int>(bonds[k + 1]));
  const std::vector<long long> flooded = d.ints("pores.flooded");
  const std::vector<double> contents = d.doubles("pores.content", 3 * static_cast<long>(flooded.size()));
  f.content.assign(flooded.size(), water::PoreContent{});
  for (std::size_t k = 0; k < flooded.size(); ++k) {
    f.content[k] = {contents[3 * k], contents[3 * k + 1], contents[3 * k + 2], flooded[k] != 0};
  }
  f.gas_volume = d.doubles("pores.gas_volume");
  f.free_area = d.doubles("pores.free_area");
  f.volume_floor_fraction = d.real("pores.volume_floor_fraction");
  f.mark_restored(d.integer("pores.built") != 0);
}

}  // namespace wetgrain::io
