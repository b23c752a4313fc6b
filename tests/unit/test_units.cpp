// Unit suffixes (physics/units.hpp): conversions to SI and the errors users see.
#include <catch2/catch.hpp>

#include "wetgrain/physics/units.hpp"

using namespace wetgrain::units;

TEST_CASE("quantities convert to SI exactly where decimal", "[units]") {
  CHECK(parse_quantity("20um", Dimension::length) == 2e-5);  // exact: divided by 1e6
  CHECK(parse_quantity("0.2 um", Dimension::length) == 0.2 / 1e6);
  CHECK(parse_quantity("2e-5", Dimension::length) == 2e-5);  // bare number is SI
  CHECK(parse_quantity("90kPa", Dimension::pressure) == 90e3);
  CHECK(parse_quantity("1e-17m3", Dimension::volume) == 1e-17);
  CHECK(parse_quantity("40um3", Dimension::volume) == 40.0 / 1e18);
  CHECK(parse_quantity("10deg", Dimension::angle) == Approx(0.174532925199432957).epsilon(1e-15));
  CHECK(parse_quantity("-0.3um", Dimension::length) == -0.3 / 1e6);
  CHECK(parse_quantity("5ms", Dimension::time) == 5.0 / 1e3);
}

TEST_CASE("unit errors say what was wrong and what was expected", "[units]") {
  auto message = [](const std::string& text, Dimension d) {
    try {
      parse_quantity(text, d);
    } catch (const UnitError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(message("90kPsi", Dimension::pressure).find("unknown unit 'kPsi'") != std::string::npos);
  CHECK(message("90um", Dimension::pressure).find("is a length") != std::string::npos);
  CHECK(message("abc", Dimension::length).find("not a number") != std::string::npos);
  CHECK(message("", Dimension::length).find("empty") != std::string::npos);
  CHECK(message("inf", Dimension::length).find("not finite") != std::string::npos);
  CHECK(message("3kPa", Dimension::length).find("um") != std::string::npos);  // lists accepted units
  // strtod reads these; a user's number is decimal only.
  CHECK(message("0x1p-1", Dimension::dimensionless).find("hexadecimal") != std::string::npos);
  CHECK(message("0X10um", Dimension::length).find("hexadecimal") != std::string::npos);
  CHECK(message("nan", Dimension::length).find("not finite") != std::string::npos);
  CHECK(message("-infinity", Dimension::length).find("not finite") != std::string::npos);
  CHECK(message("1e999", Dimension::length).find("not finite") != std::string::npos);
  CHECK(message(".", Dimension::length).find("not a number") != std::string::npos);
  CHECK(parse_quantity("0.5", Dimension::dimensionless) == 0.5);
  CHECK(parse_quantity("-.5e-1um", Dimension::length) == -0.05 / 1e6);
}
