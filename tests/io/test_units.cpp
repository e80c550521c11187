// Tests of the unit parser: SI values and dimensions of the deck's units, and located errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "io/units.hpp"

using tribo::io::Dimension;
using tribo::io::parse_quantity;
using tribo::io::UnitError;
namespace dim = tribo::io::dim;

namespace {

// Relative closeness at 1e-12 (exact zero for zero).
bool close(double a, double b) {
  if (b == 0.0) return a == 0.0;
  return std::fabs(a - b) <= 1e-12 * std::fabs(b);
}

// The offset and message of the UnitError `text` throws.
std::pair<std::size_t, std::string> unit_error(const std::string& text) {
  try {
    parse_quantity(text);
  } catch (const UnitError& e) {
    return {e.offset, e.what()};
  }
  FAIL("no UnitError for '" << text << "'");
  return {0, ""};
}

}  // namespace

TEST_CASE("units: the deck's examples convert to SI", "[units]") {
  struct Case {
    const char* text;
    double si;
    Dimension d;
  };
  const Case cases[] = {
      {"3 mm", 3e-3, dim::length},
      {"10 MPa", 1e7, dim::pressure},
      {"1e-8 s", 1e-8, dim::time},
      {"1e5 MPa/mm", 1e14, dim::stiffness_per_area},
      {"0.1 mJ/mm^2", 100.0, dim::energy_per_area},
      {"10 W/(m K)", 10.0, dim::conductivity},
      {"1750 kg/m^3", 1750.0, dim::density},
      {"9.81 m/s^2", 9.81, dim::acceleration},
      {"1500 J/(kg K)", 1500.0, dim::specific_heat},
      {"0 rad/s", 0.0, dim::angular_velocity},
      {"-30 N", -30.0, dim::force},
      {"1 m/s", 1.0, dim::velocity},
      {"0.038 N", 0.038, dim::force},
      {"2 um", 2e-6, dim::length},
      {"2 \xC2\xB5m", 2e-6, dim::length},  // µm, micro sign
      {"2 \xCE\xBCm", 2e-6, dim::length},  // μm, Greek mu
      {"1750 kg m^-3", 1750.0, dim::density},
      {"3 ms", 3e-3, dim::time},
      {"3 m", 3.0, dim::length},
      {"2 g/cm^3", 2000.0, dim::density},
      {"5 kPa", 5e3, dim::pressure},
      {"1 GPa", 1e9, dim::pressure},
      {"4 pm", 4e-12, dim::length},
      {"7 ns", 7e-9, dim::time},
      {"3 N*m", 3.0, dim::torque},
      {"1 J/kg K", 1.0, dim::specific_heat},  // everything after '/' is the denominator
      {"2 (m/s)^2", 2.0, Dimension{2, 0, -2, 0}},
      {"+.5e1 Hz", 5.0, dim::angular_velocity},
      {"  3mm  ", 3e-3, dim::length},
      {"0.25", 0.25, dim::none},
      {"3 mrad", 3e-3, dim::none},
      {"300 K", 300.0, dim::temperature},
      {"10 min", 600.0, dim::time},
      {"1.5 h", 5400.0, dim::time},
      {"2 m/min", 2.0 / 60.0, dim::velocity},
      {"36 km/h", 10.0, dim::velocity},
      {"100 bar", 1e7, dim::pressure},
      {"3 mbar", 300.0, dim::pressure},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    const auto q = parse_quantity(c.text);
    CHECK(close(q.value_si, c.si));
    CHECK(q.dim == c.d);
  }
  // "3 mm" is exactly 3/1000, not 3 * 0.001; minutes and hours are exact too
  CHECK(parse_quantity("3 mm").value_si == 0.003);
  CHECK(parse_quantity("10 min").value_si == 600.0);
  CHECK(parse_quantity("2 h").value_si == 7200.0);
}

TEST_CASE("units: bad units are rejected at the right offset", "[units]") {
  CHECK(unit_error("3 mmm") == std::pair<std::size_t, std::string>{2, "unknown unit 'mmm'"});
  CHECK(unit_error("3 MPa/") == std::pair<std::size_t, std::string>{6, "expected a unit after '/'"});
  CHECK(unit_error("3 (m") == std::pair<std::size_t, std::string>{4, "expected ')'"});
  CHECK(unit_error("3 m^x") == std::pair<std::size_t, std::string>{4, "expected an integer power after '^'"});
  CHECK(unit_error("3 furlong") == std::pair<std::size_t, std::string>{2, "unknown unit 'furlong'"});
  CHECK(unit_error("fast") == std::pair<std::size_t, std::string>{0, "expected a number"});
  CHECK(unit_error("") == std::pair<std::size_t, std::string>{0, "expected a number"});
  CHECK(unit_error("3 m)") == std::pair<std::size_t, std::string>{3, "unmatched ')'"});
  CHECK(unit_error("3 m/s/s").second == "a second '/' is ambiguous: use parentheses, e.g. 'W/(m K)'");
  CHECK(unit_error("3 m *") == std::pair<std::size_t, std::string>{5, "expected a unit after '*'"});
  CHECK(unit_error("3 m, s") == std::pair<std::size_t, std::string>{3, "unexpected character ','"});
  CHECK(unit_error("1e999 m") == std::pair<std::size_t, std::string>{0, "number out of range"});
  CHECK(unit_error("1e300 GPa^2") == std::pair<std::size_t, std::string>{0, "value out of range"});
  CHECK(unit_error("nan m").first == 0);
  CHECK(unit_error("inf").first == 0);
  CHECK(unit_error("3 Pm").second == "unknown unit 'Pm'");  // no peta
  CHECK(unit_error("2 mmin").second == "unknown unit 'mmin'");  // min and h take no prefix
  CHECK(unit_error("2 kh").second == "unknown unit 'kh'");
  CHECK(unit_error("2 min^9").second == "unit power out of range");
  CHECK(unit_error("20 degC") == std::pair<std::size_t, std::string>{3, "unknown unit 'degC' (temperatures are in K)"});
}

TEST_CASE("units: dimension names and SI forms", "[units]") {
  using tribo::io::dimension_name;
  using tribo::io::dimension_phrase;
  using tribo::io::si_unit;
  using tribo::io::to_string;
  CHECK(to_string(dim::pressure) == "kg m^-1 s^-2");
  CHECK(to_string(dim::none) == "1");
  CHECK(to_string(Dimension{1, 2, 0, 0}) == "kg^2 m");
  CHECK(dimension_name(dim::pressure) == "pressure (Pa)");
  CHECK(dimension_name(dim::conductivity) == "thermal conductivity (W/(m K))");
  CHECK(dimension_name(Dimension{5, 0, 0, 0}) == "quantity in m^5");
  CHECK(dimension_phrase(dim::length) == "a length (m)");
  CHECK(dimension_phrase(dim::acceleration) == "an acceleration (m/s^2)");
  CHECK(si_unit(dim::stiffness_per_area) == "Pa/m");
  CHECK(si_unit(dim::none) == "-");
}
