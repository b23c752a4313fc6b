#pragma once
// Quantities with unit suffixes, as users write them on the command line and in scene files:
// "20um", "0.2 um", "90kPa", "1e-17m3", "10deg". A bare number is SI. Everything inside wetgrain is
// SI; conversion happens once, here.
#include <cstddef>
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

// The length of the decimal number at the start of `text`: [+-] digits [. digits] [(e|E) [+-] digits],
// with at least one digit before the exponent; 0 when there is none. Hex floats ("0x1p-1"), "inf" and
// "nan", which strtod also reads, are not decimal numbers: every reader of user text goes through here.
std::size_t decimal_prefix(const std::string& text);
// `text` whole as a finite decimal number (decimal_prefix covering all of it), else false.
bool parse_decimal(const std::string& text, double& value);

}  // namespace wetgrain::units
