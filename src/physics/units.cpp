#include "wetgrain/physics/units.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <utility>
#include <vector>

#include "wetgrain/physics/constants.hpp"

namespace wetgrain::units {

namespace {

// value_SI = number * factor, or number / divisor for the sub-units, so that "20um" is exactly
// the double nearest 2e-5 (1e-6 is not representable; 1e6 is).
struct Suffix {
  const char* name;
  double factor;
  double divisor = 1.0;
  double apply(double number) const { return number * factor / divisor; }
};

const std::vector<Suffix>& suffixes(Dimension d) {
  static const std::vector<Suffix> none{};
  static const std::vector<Suffix> length{{"m", 1.0}, {"cm", 1.0, 1e2}, {"mm", 1.0, 1e3}, {"um", 1.0, 1e6},
                                          {"\xC2\xB5m", 1.0, 1e6}, {"nm", 1.0, 1e9}};
  static const std::vector<Suffix> pressure{{"Pa", 1.0}, {"kPa", 1e3}, {"MPa", 1e6}};
  static const std::vector<Suffix> volume{{"m3", 1.0}, {"mm3", 1.0, 1e9}, {"um3", 1.0, 1e18},
                                          {"\xC2\xB5m3", 1.0, 1e18}, {"L", 1.0, 1e3}};
  static const std::vector<Suffix> angle{{"rad", 1.0}, {"deg", constants::pi / 180.0}};
  static const std::vector<Suffix> time{{"s", 1.0}, {"ms", 1.0, 1e3}, {"us", 1.0, 1e6},
                                        {"\xC2\xB5s", 1.0, 1e6}, {"ns", 1.0, 1e9}};
  static const std::vector<Suffix> force{{"N", 1.0}, {"mN", 1.0, 1e3}, {"uN", 1.0, 1e6}, {"\xC2\xB5N", 1.0, 1e6},
                                         {"nN", 1.0, 1e9}};
  static const std::vector<Suffix> stiffness{{"N/m", 1.0}};
  static const std::vector<Suffix> viscosity{{"Pa.s", 1.0}, {"N.s/m", 1.0}};
  static const std::vector<Suffix> mass{{"kg", 1.0}, {"g", 1.0, 1e3}};
  static const std::vector<Suffix> density{{"kg/m3", 1.0}};
  switch (d) {
    case Dimension::length: return length;
    case Dimension::pressure: return pressure;
    case Dimension::volume: return volume;
    case Dimension::angle: return angle;
    case Dimension::time: return time;
    case Dimension::force: return force;
    case Dimension::stiffness: return stiffness;
    case Dimension::viscosity: return viscosity;
    case Dimension::mass: return mass;
    case Dimension::density: return density;
    case Dimension::dimensionless: return none;
  }
  return none;
}

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

}  // namespace

std::size_t decimal_prefix(const std::string& text) {
  auto digit = [&text](std::size_t k) { return k < text.size() && text[k] >= '0' && text[k] <= '9'; };
  std::size_t k = 0;
  if (k < text.size() && (text[k] == '+' || text[k] == '-')) ++k;
  std::size_t digits = 0;
  while (digit(k)) ++k, ++digits;
  if (k < text.size() && text[k] == '.') {
    ++k;
    while (digit(k)) ++k, ++digits;
  }
  if (digits == 0) return 0;
  // "0x..." is a hex float to strtod: a leading 0 followed by x is not a decimal number at all.
  if (k < text.size() && (text[k] == 'x' || text[k] == 'X')) return 0;
  if (k < text.size() && (text[k] == 'e' || text[k] == 'E')) {
    std::size_t e = k + 1;
    if (e < text.size() && (text[e] == '+' || text[e] == '-')) ++e;
    if (digit(e)) {
      while (digit(e)) ++e;
      k = e;
    }
  }
  return k;
}

bool parse_decimal(const std::string& text, double& value) {
  const std::size_t length = decimal_prefix(text);
  if (length == 0 || length != text.size()) return false;
  value = std::strtod(text.c_str(), nullptr);
  return std::isfinite(value);
}

std::string dimension_name(Dimension d) {
  switch (d) {
    case Dimension::dimensionless: return "number";
    case Dimension::length: return "length";
    case Dimension::pressure: return "pressure";
    case Dimension::volume: return "volume";
    case Dimension::angle: return "angle";
    case Dimension::time: return "time";
    case Dimension::force: return "force";
    case Dimension::stiffness: return "stiffness";
    case Dimension::viscosity: return "viscosity";
    case Dimension::mass: return "mass";
    case Dimension::density: return "density";
  }
  return "quantity";
}

std::string accepted_suffixes(Dimension d) {
  std::string out;
  for (const Suffix& s : suffixes(d)) {
    if (static_cast<unsigned char>(s.name[0]) >= 0x80) continue;  // list the ASCII spellings
    if (!out.empty()) out += ", ";
    out += s.name;
  }
  return out.empty() ? "no unit" : out;
}

double parse_quantity(const std::string& raw, Dimension dimension) {
  const std::string text = trim(raw);
  const std::string expected = "a " + dimension_name(dimension) +
                               (suffixes(dimension).empty()
                                    ? std::string(" (a plain number)")
                                    : " (a number, SI or with a unit: " + accepted_suffixes(dimension) + ")");
  if (text.empty()) throw UnitError("empty value; expected " + expected);
  const std::size_t length = decimal_prefix(text);
  if (length == 0) {
    std::string lower;
    for (char ch : text) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const std::size_t sign = lower[0] == '+' || lower[0] == '-' ? 1 : 0;
    if (lower.compare(sign, 3, "inf") == 0 || lower.compare(sign, 3, "nan") == 0) {
      throw UnitError("'" + raw + "' is not finite; expected " + expected);
    }
    if (lower.compare(sign, 2, "0x") == 0) {
      throw UnitError("'" + raw + "' is a hexadecimal number; expected a decimal number: " + expected);
    }
    throw UnitError("'" + raw + "' is not a number; expected " + expected);
  }
  const double number = std::strtod(text.substr(0, length).c_str(), nullptr);
  if (!std::isfinite(number)) throw UnitError("'" + raw + "' is not finite; expected " + expected);
  const std::string unit = trim(text.substr(length));
  if (unit.empty()) return number;
  for (const Suffix& s : suffixes(dimension)) {
    if (unit == s.name) return s.apply(number);
  }
  // Tell a unit of the wrong dimension from a unit nobody knows.
  for (Dimension other : {Dimension::length, Dimension::pressure, Dimension::volume, Dimension::angle,
                          Dimension::time, Dimension::force, Dimension::stiffness,
                          Dimension::viscosity, Dimension::mass, Dimension::density}) {
    for (const Suffix& s : suffixes(other)) {
      if (unit == s.name) {
        throw UnitError("'" + raw + "' is a " + dimension_name(other) + "; expected " + expected);
      }
    }
  }
  throw UnitError("'" + raw + "' has an unknown unit '" + unit + "'; expected " + expected);
}

}  // namespace wetgrain::units
