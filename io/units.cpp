// Unit parser: a small recursive-descent reader of "number unit-expression" into SI value and dimension.
#include "io/units.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace tribo::io {

namespace {

// Common dimensions: SI symbol and friendly name.
struct NamedDimension {
  Dimension dim;
  const char* symbol;
  const char* name;
};
constexpr std::array named_dimensions{
    NamedDimension{dim::none, "-", "dimensionless number"},
    NamedDimension{dim::length, "m", "length"},
    NamedDimension{dim::mass, "kg", "mass"},
    NamedDimension{dim::time, "s", "time"},
    NamedDimension{dim::temperature, "K", "temperature"},
    NamedDimension{dim::velocity, "m/s", "velocity"},
    NamedDimension{dim::angular_velocity, "rad/s", "angular velocity"},
    NamedDimension{dim::acceleration, "m/s^2", "acceleration"},
    NamedDimension{dim::force, "N", "force"},
    NamedDimension{dim::torque, "N m", "torque or energy"},
    NamedDimension{dim::pressure, "Pa", "pressure"},
    NamedDimension{dim::density, "kg/m^3", "density"},
    NamedDimension{dim::stiffness_per_area, "Pa/m", "stiffness per area"},
    NamedDimension{dim::energy_per_area, "J/m^2", "energy per area"},
    NamedDimension{dim::viscosity, "Pa s", "viscosity"},
    NamedDimension{dim::damage_viscosity, "N s/m", "damage viscosity"},
    NamedDimension{dim::conductivity, "W/(m K)", "thermal conductivity"},
    NamedDimension{dim::specific_heat, "J/(kg K)", "specific heat"},
    NamedDimension{Dimension{2, 1, -3, 0}, "W", "power"},
    NamedDimension{Dimension{2, 0, 0, 0}, "m^2", "area"},
};

const NamedDimension* find_named(Dimension d) {
  for (const auto& n : named_dimensions) {
    if (n.dim == d) return &n;
  }
  return nullptr;
}

// Units and prefixes; every scale factor is a power of ten or of sixty (min, h), kept as exponents so
// conversions are exact.
struct UnitDef {
  std::string_view symbol;
  Dimension dim;
  int scale10;     // the unit is 10^scale10 60^scale60 SI base units (g = 1e-3 kg, h = 60^2 s)
  int scale60 = 0;
  bool prefixable = true;  // "ms" is a millisecond; "min" and "h" take no prefix
};
constexpr std::array units{
    UnitDef{"m", dim::length, 0},          UnitDef{"g", dim::mass, -3},
    UnitDef{"s", dim::time, 0},            UnitDef{"K", dim::temperature, 0},
    UnitDef{"N", dim::force, 0},           UnitDef{"Pa", dim::pressure, 0},
    UnitDef{"J", dim::torque, 0},          UnitDef{"W", Dimension{2, 1, -3, 0}, 0},
    UnitDef{"Hz", dim::angular_velocity, 0}, UnitDef{"rad", dim::none, 0},
    UnitDef{"min", dim::time, 0, 1, false},  UnitDef{"h", dim::time, 0, 2, false},
    UnitDef{"bar", dim::pressure, 5},
};
struct PrefixDef {
  std::string_view symbol;
  int scale10;
};
constexpr std::array prefixes{
    PrefixDef{"p", -12}, PrefixDef{"n", -9},       PrefixDef{"u", -6},
    PrefixDef{"\xC2\xB5", -6},  // U+00B5 micro sign
    PrefixDef{"\xCE\xBC", -6},  // U+03BC Greek small letter mu
    PrefixDef{"m", -3},  PrefixDef{"c", -2},       PrefixDef{"k", 3},
    PrefixDef{"M", 6},   PrefixDef{"G", 9},
};

const UnitDef* find_unit(std::string_view s) {
  for (const auto& u : units) {
    if (u.symbol == s) return &u;
  }
  return nullptr;
}

// A unit expression being accumulated: dimension exponents (wide, range-checked at the end) and scale.
struct Acc {
  int m = 0, kg = 0, s = 0, K = 0;
  long scale10 = 0, scale60 = 0;

  void add(const Acc& o, int sign) {
    m += sign * o.m;
    kg += sign * o.kg;
    s += sign * o.s;
    K += sign * o.K;
    scale10 += sign * o.scale10;
    scale60 += sign * o.scale60;
  }
  void power(int p) {
    m *= p;
    kg *= p;
    s *= p;
    K *= p;
    scale10 *= p;
    scale60 *= p;
  }
};

bool is_token_char(char c) {
  const auto u = static_cast<unsigned char>(c);
  return (u >= 'a' && u <= 'z') || (u >= 'A' && u <= 'Z') || u >= 0x80;
}
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_space(char c) { return c == ' ' || c == '\t'; }

// Recursive-descent parser over the text; positions are byte offsets.
class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  Quantity parse() {
    skip_space();
    // the number
    const double value = parse_number();
    // the unit expression, if any
    skip_space();
    Acc acc;
    if (!at_end()) {
      acc = parse_expr(0);
      skip_space();
      if (!at_end()) {
        if (peek() == ')') fail("unmatched ')'");
        fail(std::string("unexpected character '") + peek() + "'");
      }
    }
    return finish(value, acc);
  }

 private:
  [[noreturn]] void fail(const std::string& message) const { throw UnitError(message, pos_); }
  [[noreturn]] void fail_at(const std::string& message, std::size_t at) const {
    throw UnitError(message, at);
  }
  bool at_end() const { return pos_ >= text_.size(); }
  char peek() const { return at_end() ? '\0' : text_[pos_]; }
  void skip_space() {
    while (!at_end() && is_space(text_[pos_])) ++pos_;
  }

  // number := [+-]? (digits [. digits*] | . digits) ([eE] [+-]? digits)?
  double parse_number() {
    const std::size_t start = pos_;
    std::size_t p = pos_;
    bool negative = false;
    if (p < text_.size() && (text_[p] == '+' || text_[p] == '-')) {
      negative = text_[p] == '-';
      ++p;
    }
    const std::size_t body = p;
    std::size_t digits = 0;
    while (p < text_.size() && is_digit(text_[p])) ++p, ++digits;
    if (p < text_.size() && text_[p] == '.') {
      ++p;
      while (p < text_.size() && is_digit(text_[p])) ++p, ++digits;
    }
    if (digits == 0) fail_at("expected a number", start);
    // the exponent only if digits follow (so "3 e" is not swallowed)
    if (p < text_.size() && (text_[p] == 'e' || text_[p] == 'E')) {
      std::size_t q = p + 1;
      if (q < text_.size() && (text_[q] == '+' || text_[q] == '-')) ++q;
      if (q < text_.size() && is_digit(text_[q])) {
        while (q < text_.size() && is_digit(text_[q])) ++q;
        p = q;
      }
    }
    double value = 0.0;
    const auto res = std::from_chars(text_.data() + body, text_.data() + p, value);
    if (res.ec == std::errc::result_out_of_range) fail_at("number out of range", start);
    if (res.ec != std::errc() || res.ptr != text_.data() + p) fail_at("expected a number", start);
    pos_ = p;
    return negative ? -value : value;
  }

  // expr := terms ('/' terms)?   (everything after '/' is the denominator)
  Acc parse_expr(int depth) {
    if (depth > 16) fail("parentheses nested too deeply");
    Acc acc = parse_terms(depth);
    skip_space();
    if (peek() == '/') {
      ++pos_;
      skip_space();
      if (at_end() || peek() == ')') fail("expected a unit after '/'");
      acc.add(parse_terms(depth), -1);
      skip_space();
      if (peek() == '/') fail("a second '/' is ambiguous: use parentheses, e.g. 'W/(m K)'");
    }
    return acc;
  }

  // terms := factor ((space | '*') factor)*
  Acc parse_terms(int depth) {
    Acc acc = parse_factor(depth);
    for (;;) {
      const std::size_t save = pos_;
      skip_space();
      bool star = false;
      if (peek() == '*') {
        star = true;
        ++pos_;
        skip_space();
      }
      if (!at_end() && (is_token_char(peek()) || peek() == '(')) {
        acc.add(parse_factor(depth), +1);
      } else if (star) {
        fail("expected a unit after '*'");
      } else {
        pos_ = save;
        return acc;
      }
    }
  }

  // factor := (unit | '(' expr ')') ('^' integer)?
  Acc parse_factor(int depth) {
    Acc acc;
    if (peek() == '(') {
      ++pos_;
      skip_space();
      acc = parse_expr(depth + 1);
      skip_space();
      if (peek() != ')') fail("expected ')'");
      ++pos_;
    } else if (!at_end() && is_token_char(peek())) {
      acc = parse_unit_token();
    } else {
      fail("expected a unit");
    }
    if (peek() == '^') {
      ++pos_;
      acc.power(parse_power());
    }
    return acc;
  }

  // A unit symbol: the whole token as a unit first, then prefix + unit (so "m" is metre, "mm" millimetre).
  Acc parse_unit_token() {
    const std::size_t start = pos_;
    while (!at_end() && is_token_char(peek())) ++pos_;
    const std::string_view token = text_.substr(start, pos_ - start);
    const UnitDef* unit = find_unit(token);
    int scale10 = 0;
    if (unit == nullptr) {
      for (const auto& prefix : prefixes) {
        if (token.size() > prefix.symbol.size() && token.substr(0, prefix.symbol.size()) == prefix.symbol) {
          unit = find_unit(token.substr(prefix.symbol.size()));
          if (unit != nullptr && !unit->prefixable) unit = nullptr;
          if (unit != nullptr) {
            scale10 = prefix.scale10;
            break;
          }
        }
      }
    }
    if (unit == nullptr) {
      const bool celsius = token == "degC" || token == "C" || token == "\xC2\xB0" || token == "\xC2\xB0" "C";
      fail_at("unknown unit '" + std::string(token) + "'" + (celsius ? " (temperatures are in K)" : ""), start);
    }
    Acc acc;
    acc.m = unit->dim.m;
    acc.kg = unit->dim.kg;
    acc.s = unit->dim.s;
    acc.K = unit->dim.K;
    acc.scale10 = unit->scale10 + scale10;
    acc.scale60 = unit->scale60;
    return acc;
  }

  // power := [+-]? digits, at most two digits
  int parse_power() {
    const std::size_t start = pos_;
    int sign = 1;
    if (peek() == '-' || peek() == '+') {
      sign = peek() == '-' ? -1 : 1;
      ++pos_;
    }
    int value = 0;
    int digits = 0;
    while (!at_end() && is_digit(peek())) {
      value = value * 10 + (peek() - '0');
      ++pos_;
      if (++digits > 2) fail_at("power too large", start);
    }
    if (digits == 0) fail_at("expected an integer power after '^'", start);
    return sign * value;
  }

  // Check the exponents fit and scale the value by 10^scale10 without overflow.
  Quantity finish(double value, const Acc& acc) const {
    for (int e : {acc.m, acc.kg, acc.s, acc.K}) {
      if (e < std::numeric_limits<std::int8_t>::min() || e > std::numeric_limits<std::int8_t>::max()) {
        fail_at("unit power out of range", 0);
      }
    }
    Quantity q;
    q.dim = Dimension{static_cast<std::int8_t>(acc.m), static_cast<std::int8_t>(acc.kg),
                      static_cast<std::int8_t>(acc.s), static_cast<std::int8_t>(acc.K)};
    if (value == 0.0) {
      q.value_si = value;
      return q;
    }
    // powers of sixty (min, h): exact integer factors up to 60^8, then the power of ten as below
    if (acc.scale60 < -8 || acc.scale60 > 8) fail_at("unit power out of range", 0);
    const double sixty = std::pow(60.0, static_cast<double>(std::labs(acc.scale60)));
    value = acc.scale60 >= 0 ? value * sixty : value / sixty;
    if (!std::isfinite(value)) fail_at("value out of range", 0);
    if (std::log10(std::fabs(value)) + static_cast<double>(acc.scale10) > 308.0) {
      fail_at("value out of range", 0);
    }
    // exact powers of ten up to 1e22: multiply or divide so "3 mm" gives exactly 0.003
    const long e = acc.scale10;
    if (e >= 0 && e <= 22) {
      q.value_si = value * std::pow(10.0, static_cast<double>(e));
    } else if (e < 0 && e >= -22) {
      q.value_si = value / std::pow(10.0, static_cast<double>(-e));
    } else if (e < -300) {
      q.value_si = value / 1e300 / std::pow(10.0, static_cast<double>(-e - 300));
    } else {
      q.value_si = value * std::pow(10.0, static_cast<double>(e));
    }
    return q;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string to_string(Dimension d) {
  if (d.dimensionless()) return "1";
  std::string out;
  // kg m s K, each with its power when not 1
  const std::array<std::pair<const char*, int>, 4> parts{
      {{"kg", d.kg}, {"m", d.m}, {"s", d.s}, {"K", d.K}}};
  for (const auto& [symbol, power] : parts) {
    if (power == 0) continue;
    if (!out.empty()) out += ' ';
    out += symbol;
    if (power != 1) out += '^' + std::to_string(power);
  }
  return out;
}

std::string si_unit(Dimension d) {
  const NamedDimension* n = find_named(d);
  return n != nullptr ? n->symbol : to_string(d);
}

std::string dimension_name(Dimension d) {
  const NamedDimension* n = find_named(d);
  if (n == nullptr) return "quantity in " + to_string(d);
  if (d.dimensionless()) return n->name;
  return std::string(n->name) + " (" + n->symbol + ")";
}

std::string dimension_phrase(Dimension d) {
  const std::string name = dimension_name(d);
  const char c = name.empty() ? 'x' : name[0];
  const bool vowel = c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u';
  return (vowel ? "an " : "a ") + name;
}

Quantity parse_quantity(std::string_view text) { return Parser(text).parse(); }

}  // namespace tribo::io
