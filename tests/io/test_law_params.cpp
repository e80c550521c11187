// The laws' parameter table (io/law_params.hpp) is what the deck reads, what `check` enforces and describes,
// and what the schema lists: each declaration is tested through the deck, not against itself.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "io/deck.hpp"
#include "io/describe.hpp"
#include "io/law_params.hpp"
#include "io/schema.hpp"
#include "support/decks.hpp"

using namespace tribo;
using io::law_params;

namespace {

// A cell with a pressure on its upper wall, its sample law set by --set.
const char* const cell = test::pressed_cell_deck;

// A value for each parameter within its range, distinct from every default, in SI with its unit.
double value_for(std::size_t k, const io::LawParam& q) {
  return q.max < HUGE_VAL ? 0.37 * q.max : 1e-7 * static_cast<double>(k + 2);
}
std::string set_line(const std::string& prefix, const io::LawParam& q, double v) {
  std::string line = prefix;
  line += ".";
  line += q.key;
  line += "=";
  line += io::format_g(v, 17);
  if (!q.dim.dimensionless()) {
    line += " ";
    line += io::si_unit(q.dim);
  }
  return line;
}

std::vector<std::string> warnings_of(const io::RunConfig& c) {
  std::vector<std::string> out;
  for (const auto& w : c.warnings) out.push_back(w.str());
  return out;
}

// The kinds' required parameters, given (so that a deck of that kind loads).
std::vector<std::string> required_of(io::LawKinds bit) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < law_params.size(); ++k) {
    if ((law_params[k].required_by & bit) != 0) out.push_back(set_line("laws.sample", law_params[k], value_for(k, law_params[k])));
  }
  return out;
}

}  // namespace

TEST_CASE("laws: each declared parameter is a key of every law section, read into its field", "[deck][laws]") {
  for (const std::string prefix : {"laws.sample", "walls.lower.law", "walls.upper.law"}) {
    INFO(prefix);
    const io::KeySpec* kind = io::find_key(prefix + ".kind");
    REQUIRE(kind != nullptr);
    CHECK(kind->choices == std::vector<std::string>{"coulomb", "cohesive", "czm"});
    std::vector<std::string> sets{prefix + ".kind=czm"};
    for (std::size_t k = 0; k < law_params.size(); ++k) {
      const io::LawParam& q = law_params[k];
      const io::KeySpec* spec = io::find_key(prefix + "." + std::string(q.key));
      REQUIRE(spec != nullptr);
      CHECK(spec->dim == q.dim);
      CHECK(spec->min == q.min);
      // its lower bound is the deck's: a value just outside it is refused, naming the key
      std::vector<std::string> below{prefix + ".kind=czm",
                                     set_line(prefix, q, q.min_exclusive ? q.min : q.min - 1e-9)};
      std::string refused;
      try {
        io::load_deck_text(cell, "cell.yaml", below);
      } catch (const io::DeckErrors& e) {
        for (const auto& x : e.errors) refused += x.str() + "\n";
      }
      CHECK(refused.find(prefix + "." + std::string(q.key) + ": ") != std::string::npos);
      if (q.field != nullptr) sets.push_back(set_line(prefix, q, value_for(k, q)));
    }
    const io::RunConfig c = io::load_deck_text(cell, "cell.yaml", sets);
    const core::Law& law = c.scene.laws[prefix == "laws.sample" ? 0 : prefix == "walls.lower.law" ? 1 : 2];
    CHECK(law.kind == core::LawKind::czm);
    for (std::size_t k = 0; k < law_params.size(); ++k) {
      const io::LawParam& q = law_params[k];
      if (q.field == nullptr) continue;
      INFO(q.key);
      CHECK(law.*q.field == Approx(value_for(k, q)).epsilon(1e-15));
    }
  }
}

TEST_CASE("laws: absent parameters take their declared default, the r_mean rule or the absent value",
          "[deck][laws]") {
  const io::RunConfig c = io::load_deck_text(cell, "cell.yaml", {"laws.sample.kind=czm", "laws.sample.C_n=1e14 Pa/m",
                                                                  "laws.sample.C_t=1e14 Pa/m", "laws.sample.w=100 J/m^2"});
  const core::Law& law = c.scene.laws[0];
  const double r_mean = 0.019e-3;  // m, the deck's packing.r_mean (what the r_mean rules scale)
  CHECK(law.mu == 0.0);
  CHECK(law.gamma == 0.0);
  CHECK(law.b == 0.0);
  CHECK(law.beta_break == 0.01);
  CHECK(law.d_w == Approx(core::d_w_per_r_mean * r_mean).epsilon(1e-12));
  CHECK(law.bond_distance == Approx(core::bond_distance_per_r_mean * r_mean).epsilon(1e-12));
  CHECK(law.loss_gap == HUGE_VAL);  // bonds persist
}

TEST_CASE("laws: a kind needs what it declares needed and warns of what it does not read", "[deck][laws]") {
  for (const io::LawKindSpec& kind : io::law_kinds) {
    INFO(kind.name);
    const io::LawKinds bit = io::kind_bit(kind.kind);
    for (std::size_t k = 0; k < law_params.size(); ++k) {
      const io::LawParam& q = law_params[k];
      if ((q.read_by & bit) != 0) continue;
      INFO(q.key);
      std::vector<std::string> sets = required_of(bit);
      sets.push_back("laws.sample.kind=" + std::string(kind.name));
      sets.push_back(set_line("laws.sample", q, value_for(k, q)));
      const io::RunConfig c = io::load_deck_text(cell, "cell.yaml", sets);
      int named = 0;
      for (const std::string& w : warnings_of(c)) {
        named += w.find("laws.sample." + std::string(q.key) + ": ignored by a " + std::string(kind.name) + " law") !=
                 std::string::npos;
      }
      CHECK(named == 1);
    }
    for (std::size_t k = 0; k < law_params.size(); ++k) {
      const io::LawParam& q = law_params[k];
      if ((q.required_by & bit) == 0) continue;
      INFO("without " << q.key);
      std::vector<std::string> sets{"laws.sample.kind=" + std::string(kind.name)};
      for (const std::string& s : required_of(bit)) {
        if (s.rfind("laws.sample." + std::string(q.key) + "=", 0) != 0) sets.push_back(s);
      }
      std::string message;
      try {
        io::load_deck_text(cell, "cell.yaml", sets);
      } catch (const io::DeckErrors& e) {
        for (const auto& x : e.errors) message += x.str() + "\n";
      }
      CHECK(message.find("laws.sample." + std::string(q.key) + ": ") != std::string::npos);
      CHECK(message.find("a " + std::string(kind.name) + " law needs it") != std::string::npos);
    }
  }
}

TEST_CASE("laws: check describes every parameter a law reads, loss_gap when set", "[deck][laws]") {
  const std::vector<std::string> czm{"laws.sample.kind=czm", "laws.sample.C_n=1e14 Pa/m", "laws.sample.C_t=1e14 Pa/m",
                                     "laws.sample.w=100 J/m^2"};
  const auto sample_line = [](const std::string& text) {
    const std::size_t at = text.find("0 (sample-sample): ");
    REQUIRE(at != std::string::npos);
    return text.substr(at, text.find('\n', at) - at);
  };
  const std::string plain = sample_line(io::describe_scene(io::load_deck_text(cell, "cell.yaml", czm)));
  for (const io::LawParam& q : law_params) {
    if (q.field == nullptr) continue;
    INFO(q.key);
    const bool read = (q.read_by & io::czm_only) != 0;
    CHECK((plain.find(", " + std::string(q.key) + " ") != std::string::npos) == (read && q.key != "loss_gap"));
  }
  std::vector<std::string> with_gap = czm;
  with_gap.push_back("laws.sample.loss_gap=2 um");
  CHECK(sample_line(io::describe_scene(io::load_deck_text(cell, "cell.yaml", with_gap))).find(", loss_gap 2e-06 m") !=
        std::string::npos);
  const std::string coulomb = sample_line(io::describe_scene(io::load_deck_text(cell, "cell.yaml", {"laws.sample.mu=0.3"})));
  CHECK(coulomb.rfind("0 (sample-sample): coulomb, mu 0.3, e 0", 0) == 0);
  CHECK(coulomb.find("gamma") == std::string::npos);
}
