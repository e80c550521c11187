// Settings sections that declare themselves (io/settings.hpp): each row of a table is a key of the schema, is
// read by the deck into its field, and is shown by check, tested through the deck rather than against itself.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "io/deck.hpp"
#include "io/describe.hpp"
#include "io/schema.hpp"
#include "io/settings.hpp"
#include "support/decks.hpp"

using namespace tribo;

namespace {

const std::string lattice = std::string(TRIBO_SOURCE_DIR) + "/tests/io/lattice_good.yaml";

// A cell with walls (for the boundary domains), and heat.
const std::string cell = std::string(test::pressed_cell_deck) + "thermal: {domains: {height: 1 mm}}\n";

// A value other than the default for a setting, as --set text, and what the field must then hold.
struct Case {
  std::string set;
  double expect;  // the field's value (a choice: its index; a boolean: 0 or 1)
};
template <class R>
Case case_for(const std::string& section, const io::Setting<R>& s) {
  Case c{section, 0.0};
  c.set += ".";
  c.set += s.key;
  c.set += "=";
  switch (s.type) {
    case io::Type::real:
      c.expect = s.max < io::no_limit ? 0.5 * s.max + 0.25 : s.min >= 1.0 ? 1.5 : 3.5e-5;
      c.set += io::format_g(c.expect, 17);
      if (!s.dim.dimensionless()) {
        c.set += " ";
        c.set += io::si_unit(s.dim);
      }
      break;
    case io::Type::integer:
      c.set += "7";
      c.expect = 7.0;
      break;
    case io::Type::boolean: c.set += "false"; break;
    case io::Type::choice:
      c.set += s.choices.back();
      c.expect = static_cast<double>(s.choices.size() - 1);
      break;
    default: break;
  }
  return c;
}
template <class R>
double field_of(const R& r, const io::Setting<R>& s) {
  switch (s.type) {
    case io::Type::real: return r.*s.real;
    case io::Type::integer: return r.*s.integer;
    case io::Type::boolean: return r.*s.boolean ? 1.0 : 0.0;
    case io::Type::choice: return static_cast<double>(s.get_choice(r));
    default: return 0.0;
  }
}

// Every row of `table` is a key of the schema with its type and doc, and, set alone to another value (with its
// companion, for keys in `together` that go in pairs), changes its own field of the record `of` picks from the
// scene and no other but the companion.
template <class R, std::size_t N, class Load, class Of>
void check_table(const std::string& section, const std::array<io::Setting<R>, N>& table, Load load, Of of,
                 const std::vector<std::string>& together = {}) {
  const auto paired = [&](std::string_view key) {
    return std::find(together.begin(), together.end(), key) != together.end();
  };
  const io::RunConfig plain = load(std::vector<std::string>{});
  for (const auto& s : table) {
    INFO(section << "." << s.key);
    const io::KeySpec* spec = io::find_key(section + "." + std::string(s.key));
    REQUIRE(spec != nullptr);
    CHECK(spec->type == s.type);
    CHECK(spec->doc == s.doc);
    // its lower bound is the deck's: a value just outside it is refused, naming the key
    if ((s.type == io::Type::real || s.type == io::Type::integer) && s.min > -io::no_limit) {
      std::string below = section + "." + std::string(s.key) + "=";
      below += io::format_g(s.min_exclusive ? s.min : s.min - 1.0, 17);
      if (s.type == io::Type::real && !s.dim.dimensionless()) {
        below += " ";
        below += io::si_unit(s.dim);
      }
      std::string refused;
      try {
        load(std::vector<std::string>{below});
      } catch (const io::DeckErrors& e) {
        for (const auto& x : e.errors) refused += x.str() + "\n";
      }
      INFO(below << " gave: " << refused);
      CHECK(refused.find(section + "." + std::string(s.key) + ": ") != std::string::npos);
    }
    const Case c = case_for(section, s);
    INFO(c.set);
    const io::RunConfig set = load(std::vector<std::string>{c.set});
    CHECK(field_of(of(set), s) == Approx(c.expect).epsilon(1e-15));
    for (const auto& other : table) {
      if (other.key != s.key && !(paired(s.key) && paired(other.key)))
        CHECK(field_of(of(set), other) == field_of(of(plain), other));
    }
  }
}

}  // namespace

TEST_CASE("settings: every solver setting is a key, read into its field, its default the core's", "[deck][settings]") {
  const auto load = [](const std::vector<std::string>& sets) {
    std::vector<std::string> all(sets);
    all.emplace_back(std::string_view("time.steps=1"));
    return io::load_deck(lattice, all);
  };
  check_table("solver", io::solver_settings, load, [](const io::RunConfig& c) { return c.scene.solver; });
  // the deck's defaults are the core record's (one value, said twice only here)
  const core::SolverSettings core_defaults{};
  for (const auto& s : io::solver_settings) CHECK(field_of(load({}).scene.solver, s) == field_of(core_defaults, s));
}

TEST_CASE("settings: every thermal setting is a key, read into its field", "[deck][settings][heat]") {
  // (hold_below and hold_T go together: each is given with the other)
  const auto load = [](std::vector<std::string> sets) {
    for (const std::string& s : std::vector<std::string>(sets)) {
      if (s.rfind("thermal.hold_below=", 0) == 0) sets.push_back("thermal.hold_T=310 K");
      if (s.rfind("thermal.hold_T=", 0) == 0) sets.push_back("thermal.hold_below=-1 m");
    }
    return io::load_deck_text(cell, "cell.yaml", sets);
  };
  const auto of = [](const io::RunConfig& c) { return c.scene.thermal; };
  check_table("thermal", io::thermal_settings, load, of, {"hold_below", "hold_T"});
  check_table("thermal", io::thermal_domain_settings, load, of);
  const core::ThermalSettings t = load({}).scene.thermal;
  CHECK(t.enabled);
  CHECK(t.domains);
  CHECK(t.T0 == 300.0);
  CHECK(t.integrator_auto);
  CHECK(t.domain_growth == 1.1);
}

TEST_CASE("settings: check prints every solver setting as its key and value", "[deck][settings]") {
  const std::string text = io::describe_scene(io::load_deck(lattice, {"time.steps=1", "solver.on_cap=error",
                                                                     "solver.acceleration=nncg", "solver.depth=5"}));
  CHECK(text.find("\nsolver: tol 0.0001666, max_sweeps 1000, check_every 10, relaxation 1, damage_tol 1e-06, damage_scheme recheck, "
                  "acceleration nncg, depth 5, predict_checks true, stall_after 0, stall_relaxation 1.5, on_cap error\n") != std::string::npos);
}

TEST_CASE("settings: every output and checks setting is a key, read into its field", "[deck][settings][output]") {
  const auto of = [](const io::RunConfig& c) { return c.output; };
  const auto load = [](const std::vector<std::string>& sets) { return io::load_deck_text(cell, "cell.yaml", sets); };
  check_table("output", io::output_settings, load, of);
  // (the checks read the series: each with one)
  const auto with_series = [](const std::vector<std::string>& sets) {
    std::vector<std::string> all(sets);
    all.emplace_back(std::string_view("output.series.interval=1e-7 s"));
    return io::load_deck_text(cell, "cell.yaml", all);
  };
  check_table("checks", io::checks_settings, with_series, of);
  const io::OutputConfig none = load({}).output;
  CHECK(none.series_interval == 0.0);
  CHECK(none.max_energy_error == 0.0);
  CHECK_FALSE(none.checkpoint);
  CHECK(load({"output.checkpoint.wall_interval=10 min"}).output.checkpoint);
}

TEST_CASE("settings: every preparation setting is a key, read into its field and used by the compaction",
          "[deck][settings][prepare]") {
  const std::string deck = std::string(test::pressed_cell_deck) + "preparation: {}\n";
  const auto load = [&](const std::vector<std::string>& sets) { return io::load_deck_text(deck, "cell.yaml", sets); };
  const io::RunConfig plain = load({});
  REQUIRE(plain.preparation);
  // (switched off, the deck has no preparation to read the others from: they are the plain deck's)
  const auto of = [&](const io::RunConfig& c) {
    core::PreparationSettings s = c.preparation ? c.preparation->settings : plain.preparation->settings;
    s.enabled = c.preparation.has_value();
    return s;
  };
  check_table("preparation", io::preparation_settings, load, of);
  for (const auto& s : io::preparation_settings) CHECK(io::find_key("preparation." + std::string(s.key))->kinds ==
                                                       std::vector<std::string>{"random", "file"});
  // the defaults are the core record's, the time step's the shear's
  const core::PreparationSettings core_defaults;
  CHECK(plain.preparation->settings.max_time == core_defaults.max_time);
  CHECK(plain.preparation->settings.rest == core_defaults.rest);
  CHECK(plain.preparation->scene.h == plain.scene.h);
  // what the compaction takes from them: its step, its friction per group, its rest criterion and length
  const io::RunConfig set = load({"preparation.h=2e-8 s", "preparation.max_time=0.1 ms", "preparation.rest=1e-9",
                                  "preparation.laws.sample.mu=0.1", "preparation.laws.lower.mu=0.2",
                                  "preparation.laws.upper.mu=0.3"});
  const io::PreparationConfig& p = *set.preparation;
  CHECK(p.scene.h == 2e-8);
  CHECK(p.rest.fraction == 1e-9);
  CHECK(p.rest.max_steps == 5000);
  CHECK(p.scene.laws[static_cast<std::size_t>(p.scene.sample_law)].mu == 0.1);
  CHECK(p.scene.laws[static_cast<std::size_t>(p.scene.walls[0].law)].mu == 0.2);
  CHECK(p.scene.laws[static_cast<std::size_t>(p.scene.walls[1].law)].mu == 0.3);
}

TEST_CASE("settings: every time setting is a key, read into its field, and time.h is required", "[deck][settings]") {
  const auto load = [](const std::vector<std::string>& sets) { return io::load_deck_text(cell, "cell.yaml", sets); };
  const auto of = [](const io::RunConfig& c) {
    core::SceneInput in;  // (the scene's copies of the time settings, in their SceneInput fields)
    in.h = c.scene.h;
    in.theta = c.scene.theta;
    in.bond_theta = c.scene.bond_theta;
    in.mechanics = c.scene.mechanics;
    return in;
  };
  check_table("time", io::time_step_settings, load, of);
  check_table("time", io::time_settings, load, of);
  REQUIRE(io::find_key("time.h") != nullptr);
  CHECK(io::find_key("time.h")->required);
  std::string deck = cell;
  deck.replace(deck.find("h: 1e-8 s, "), 11, "");
  std::string message;
  try {
    io::load_deck_text(deck, "cell.yaml", {});
  } catch (const io::DeckErrors& e) {
    for (const auto& x : e.errors) message += x.str() + "\n";
  }
  CHECK(message.find("time.h") != std::string::npos);
}
