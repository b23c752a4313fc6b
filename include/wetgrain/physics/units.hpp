#pragma once
// Quantities with unit suffixes, as users write them on the command line and in scene files:
// "20um", "0.2 um", "90kPa", "1e-17m3", "10deg". A bare number is SI. Everything inside wetgrain is
// SI; conversion happens once, here.
#include <stdexcept>
#include <string>

namespace wetgrain::units {

enum class Dimension { dimensionless, length, pressure, volume, angle, time, force, stiffness,
                       viscosity, mass, density };

// The accepted suffixes of a dimension, for error messages: e.g. "m, mm, um, nm" for length.
std::string accepted_suffixes(Dimension dimension);
// "length", "pressure", ...
std::string dimension_name(Dimension dimension);

class UnitError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Parses `text` as a number with an optional unit suffix of `dimension` and returns it in SI.
// Throws UnitError saying what was wrong (not a number, unknown unit, unit of another dimension)
// and what was expected; the caller adds which argument or key it was.
double parse_quantity(const std::string& text, Dimension dimension);

}  // namespace wetgrain::units
