// Physical quantities with units: parse "3 mm", "1e5 MPa/mm", "10 W/(m K)" into SI values and dimensions.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace tribo::io {

// Exponents of the SI base dimensions length (m), mass (kg), time (s) and temperature (K).
struct Dimension {
  std::int8_t m = 0, kg = 0, s = 0, K = 0;

  bool dimensionless() const { return m == 0 && kg == 0 && s == 0 && K == 0; }
  friend bool operator==(const Dimension&, const Dimension&) = default;
};

// The dimensions the deck uses, by name.
namespace dim {
inline constexpr Dimension none{};
inline constexpr Dimension length{1, 0, 0, 0};
inline constexpr Dimension mass{0, 1, 0, 0};
inline constexpr Dimension time{0, 0, 1, 0};
inline constexpr Dimension temperature{0, 0, 0, 1};
inline constexpr Dimension velocity{1, 0, -1, 0};
inline constexpr Dimension angular_velocity{0, 0, -1, 0};
inline constexpr Dimension acceleration{1, 0, -2, 0};
inline constexpr Dimension force{1, 1, -2, 0};
inline constexpr Dimension torque{2, 1, -2, 0};  // also energy
inline constexpr Dimension pressure{-1, 1, -2, 0};
inline constexpr Dimension density{-3, 1, 0, 0};
inline constexpr Dimension stiffness_per_area{-2, 1, -2, 0};  // Pa/m
inline constexpr Dimension energy_per_area{0, 1, -2, 0};      // J/m^2
inline constexpr Dimension viscosity{-1, 1, -1, 0};           // Pa s
inline constexpr Dimension damage_viscosity{0, 1, -1, 0};     // N s/m = J s/m^2 (CZM b, docs/model.md §4.3)
inline constexpr Dimension conductivity{1, 1, -3, -1};        // W/(m K)
inline constexpr Dimension specific_heat{2, 0, -2, -1};       // J/(kg K)
}  // namespace dim

// SI base form, e.g. "kg m^-1 s^-2"; "1" when dimensionless.
std::string to_string(Dimension d);

// The SI unit symbol tribosim prints for a dimension ("Pa", "m/s", "W/(m K)", "-"), else the base form.
std::string si_unit(Dimension d);

// A friendly name with its SI unit for common dimensions ("pressure (Pa)"), else "quantity in <base form>".
std::string dimension_name(Dimension d);

// dimension_name with an indefinite article: "a length (m)", "an acceleration (m/s^2)".
std::string dimension_phrase(Dimension d);

struct Quantity {
  double value_si = 0.0;  // value in SI base units
  Dimension dim;          // its dimension (none for a bare number)
};

// A malformed quantity; `offset` is the 0-based byte offset of the problem in the parsed text.
class UnitError : public std::runtime_error {
 public:
  UnitError(const std::string& message, std::size_t offset)
      : std::runtime_error(message), offset(offset) {}
  std::size_t offset;
};

// Parse "number [unit expression]". Units: m g s K N Pa J W Hz rad with prefixes p n u µ m c k M G;
// factors separated by spaces or '*', one '/' per group (everything after it is the denominator), parentheses,
// integer powers '^N'. A bare number has no dimension. Throws UnitError.
Quantity parse_quantity(std::string_view text);

}  // namespace tribo::io
