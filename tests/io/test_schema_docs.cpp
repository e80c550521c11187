// docs/deck.md is generated from the schema: this test fails when they differ, and the schema is sane.
#include <catch2/catch.hpp>

#include <fstream>
#include <set>
#include <sstream>

#include "io/columns.hpp"
#include "io/describe.hpp"
#include "io/schema.hpp"
#include "io/units.hpp"

TEST_CASE("schema: docs/deck.md equals schema_markdown()", "[deck]") {
  const std::string path = std::string(TRIBO_SOURCE_DIR) + "/docs/deck.md";
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  INFO("docs/deck.md is out of date: regenerate it with `tribosim schema --markdown > docs/deck.md`");
  CHECK(text.str() == tribo::io::schema_markdown());
}

TEST_CASE("columns: docs/series.md equals columns_markdown(), names unique and valid", "[deck]") {
  const std::string path = std::string(TRIBO_SOURCE_DIR) + "/docs/series.md";
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  INFO("docs/series.md is out of date: regenerate it with `tribosim schema --series > docs/series.md`");
  CHECK(text.str() == tribo::io::columns_markdown());
  std::set<std::string> names;
  for (const auto& c : tribo::io::column_table()) {
    INFO(c.name);
    CHECK(names.insert(c.name).second);
    CHECK(std::string(c.unit).size() > 0);
    CHECK(std::string(c.doc).size() > 10);
  }
  CHECK(names.size() == 37);
  // The scene features select: everything with bonds, walls, heat and cohesion; 13 without any of them.
  tribo::io::SceneFeatures all{true, true, true, true, true, true, true}, none{};
  CHECK(tribo::io::series_columns(all).size() == 37);
  CHECK(tribo::io::series_columns(none).size() == 13);
}

TEST_CASE("schema: keys are unique, typed, and their defaults parse", "[deck]") {
  using tribo::io::Type;
  std::set<std::string> seen;
  for (const auto& k : tribo::io::schema()) {
    INFO(k.path);
    CHECK(seen.insert(k.path).second);
    CHECK_FALSE(k.doc.empty());
    CHECK_FALSE(tribo::io::is_section(k.path));
    if (k.type == Type::choice) CHECK_FALSE(k.choices.empty());
    if (k.type == Type::real && !k.dim.dimensionless()) CHECK_FALSE(k.unit_hint.empty());
    // fixed defaults of reals carry a unit of the key's dimension; "1 <hint>" has the key's dimension
    if (k.type == Type::real && k.default_text && !k.derived) {
      CHECK(tribo::io::parse_quantity(*k.default_text).dim == k.dim);
    }
    if (k.type == Type::real && !k.dim.dimensionless()) {
      CHECK(tribo::io::parse_quantity("1 " + k.unit_hint).dim == k.dim);
    }
  }
  CHECK(tribo::io::find_key("time.h") != nullptr);
  CHECK(tribo::io::is_section("walls.lower.law"));
  CHECK(tribo::io::children_of("time") == std::vector<std::string>{"h", "duration", "steps", "theta", "bond_theta", "mechanics"});
  CHECK(tribo::io::range_text(*tribo::io::find_key("time.theta")) == "[0.5, 1]");
  CHECK(tribo::io::range_text(*tribo::io::find_key("material.nu")) == "[0, 0.5)");
  CHECK(tribo::io::range_text(*tribo::io::find_key("depth")) == "> 0");
}

TEST_CASE("schema: the schema text lists every key", "[deck]") {
  const std::string text = tribo::io::schema_text();
  for (const auto& k : tribo::io::schema()) {
    INFO(k.path);
    CHECK(text.find("\n" + k.path + " ") != std::string::npos);
  }
}
