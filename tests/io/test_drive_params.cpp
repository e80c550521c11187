// The wall drives' table (io/drive_params.hpp) is what the deck reads, what `check` enforces and describes, and
// what the schema lists: each declaration is tested through the deck, not against itself.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "io/deck.hpp"
#include "io/describe.hpp"
#include "io/drive_params.hpp"
#include "io/schema.hpp"

using namespace tribo;
using io::drive_kinds;
using io::drive_params;

namespace {

// A random cell between two walls held still; the drives under test are set by --set on the upper wall.
constexpr const char* cell = R"(
packing: {kind: random, count: 40, r_mean: 0.019 mm, width: 0.3 mm, height: 0.3 mm, seed: 7}
walls:
  lower: {}
  upper: {}
time: {h: 1e-8 s, steps: 10}
)";
constexpr double width = 0.3e-3, depth = 1e-3;  // m, the cell's (depth: the default slice)

// `key=v unit`, v in SI: the dimension's SI unit, or `symbol` when the key has one (a frequency's Hz).
std::string set_line(const std::string& key, double v, io::Dimension dim, std::string_view symbol = {}) {
  std::string line = key + "=" + io::format_g(v, 17);
  if (!dim.dimensionless()) {
    line += " ";
    line += symbol.empty() ? io::si_unit(dim) : std::string(symbol);
  }
  return line;
}

// The --set lines of a drive `kind` of dof d under `q` at `value`, with the modifiers its mode needs.
std::vector<std::string> drive_sets(const std::string& q, const io::DriveKind& kind, std::size_t d, double value) {
  std::vector<std::string> sets{set_line(q + "." + std::string(kind.key), value, kind.unit.of(d))};
  for (const io::DriveParam& p : drive_params) {
    if (p.required_by & io::mode_bit(kind.mode)) {
      sets.push_back(set_line(q + "." + std::string(p.key), 250.0, p.unit.of(d), p.symbol));
    }
  }
  return sets;
}

std::string errors_of(const std::vector<std::string>& sets) {
  std::string out;
  try {
    io::load_deck_text(cell, "cell.yaml", sets);
  } catch (const io::DeckErrors& e) {
    for (const auto& x : e.errors) out += x.str() + "\n";
  }
  return out;
}

std::string warnings_of(const io::RunConfig& c) {
  std::string out;
  for (const auto& w : c.warnings) out += w.str() + "\n";
  return out;
}

}  // namespace

TEST_CASE("drives: each declared drive is a key of every dof it drives, read into the dof's mode and value",
          "[deck][drives]") {
  for (const io::DriveKind& kind : drive_kinds) {
    for (std::size_t d = 0; d < io::dof_keys.size(); ++d) {
      const std::string q = "walls.upper." + std::string(io::dof_keys[d]);
      const io::KeySpec* spec = io::find_key(q + "." + std::string(kind.key));
      INFO(q << "." << kind.key);
      if (!(kind.dofs & io::dof_bit(d))) {
        CHECK(spec == nullptr);
        continue;
      }
      REQUIRE(spec != nullptr);
      CHECK(spec->dim == kind.unit.of(d));
      const double v = 3.7e-3;
      const io::RunConfig c = io::load_deck_text(cell, "cell.yaml", drive_sets(q, kind, d, v));
      const core::WallDof& dof = c.scene.walls[1].dof[d];
      CHECK(dof.mode == kind.mode);
      // a pressure P is the force P width depth towards the sample: downwards on the upper wall
      CHECK(dof.value == Approx(kind.pressure ? -v * width * depth : v).epsilon(1e-15));
      // a free dof has the wall's inverse mass, a held one none; its velocity at t = 0 is the imposed one
      const auto b = static_cast<std::size_t>(c.scene.n_particles + 1);
      const double inv[3] = {c.scene.inv_mx[b], c.scene.inv_my[b], c.scene.inv_I[b]};
      const double v0[3] = {c.state.v[b].vx, c.state.v[b].vy, c.state.v[b].omega};
      CHECK((inv[d] > 0.0) == dof.free());
      CHECK(v0[d] == (dof.free() ? 0.0 : dof.velocity_at(0.0)));
      // the other dofs keep their default: held at velocity 0
      for (std::size_t o = 0; o < 3; ++o) {
        if (o == d) continue;
        CHECK(c.scene.walls[1].dof[o].mode == core::DofMode::velocity);
        CHECK(c.scene.walls[1].dof[o].value == 0.0);
      }
      // check names the mode and its value
      const std::string text = io::describe_scene(c);
      CHECK(text.find(std::string(io::dof_keys[d]) + ": " + std::string(kind.what) + " ") != std::string::npos);
    }
  }
  // the preparation's y drives are the kinds that say so
  for (const io::DriveKind& kind : drive_kinds) {
    INFO(kind.key);
    CHECK((io::find_key("preparation.walls.upper.y." + std::string(kind.key)) != nullptr) == kind.preparation);
  }
}

TEST_CASE("drives: a modifier is read by the modes that declare it, needed by some, ignored with a warning by others",
          "[deck][drives]") {
  for (const io::DriveParam& p : drive_params) {
    for (const io::DriveKind& kind : drive_kinds) {
      if (!(kind.dofs & io::dof_bit(0))) continue;
      INFO(p.key << " with " << kind.key);
      const std::string q = "walls.upper.x";
      std::vector<std::string> sets = drive_sets(q, kind, 0, 2e-3);
      const bool reads = (p.read_by & io::mode_bit(kind.mode)) != 0;
      if ((p.required_by & io::mode_bit(kind.mode)) != 0) {
        // needed: without it the deck is refused, naming it and the drive
        std::vector<std::string> without;
        for (const std::string& s : sets) {
          if (s.rfind(q + "." + std::string(p.key) + "=", 0) != 0) without.push_back(s);
        }
        const std::string message = errors_of(without);
        CHECK(message.find(q + "." + std::string(p.key) + ": required with " + q + "." + std::string(kind.key)) !=
              std::string::npos);
      } else {
        sets.push_back(set_line(q + "." + std::string(p.key), 1e-4, p.unit.of(0), p.symbol));
      }
      const io::RunConfig c = io::load_deck_text(cell, "cell.yaml", sets);
      const double field = c.scene.walls[1].dof[0].*p.field;
      const std::string warned = warnings_of(c);
      const bool named = warned.find(q + "." + std::string(p.key) + ": ignored") != std::string::npos;
      CHECK(named == !reads);
      if (reads) CHECK(field == Approx((p.required_by & io::mode_bit(kind.mode)) ? 250.0 : 1e-4).epsilon(1e-15));
      if (!reads) CHECK(field == 0.0);
    }
  }
}

TEST_CASE("drives: one drive per dof, the refusal listing the dof's drives", "[deck][drives]") {
  CHECK(errors_of({"walls.upper.x.velocity=1 m/s", "walls.upper.x.force=1 N"}).find(
            "walls.upper.x: give only one of velocity, force, amplitude") != std::string::npos);
  CHECK(errors_of({"walls.upper.y.amplitude=1 um", "walls.upper.y.frequency=1 kHz", "walls.upper.y.pressure=1 MPa"})
            .find("walls.upper.y: give only one of velocity, force, pressure, amplitude") != std::string::npos);
}

TEST_CASE("drives: a frequency is given in Hz and an angular velocity in rad/s, not one for the other",
          "[deck][drives][units]") {
  // (the two share the dimension 1/s: read as each other they would be 2 pi off)
  CHECK(errors_of({"walls.upper.x.amplitude=1 um", "walls.upper.x.frequency=12566 rad/s"})
            .find("walls.upper.x.frequency: a frequency, in cycles per second: give it in Hz") != std::string::npos);
  CHECK(errors_of({"walls.upper.rotation.velocity=2 Hz"})
            .find("walls.upper.rotation.velocity: an angular velocity: give it in rad/s") != std::string::npos);
  const io::RunConfig c =
      io::load_deck_text(cell, "cell.yaml", {"walls.upper.x.amplitude=1 um", "walls.upper.x.frequency=2 kHz",
                                             "walls.lower.rotation.velocity=3 rad/s"});
  CHECK(c.scene.walls[1].dof[0].frequency == 2000.0);
  CHECK(c.scene.walls[0].dof[2].value == 3.0);
}

TEST_CASE("drives: check describes an oscillation by its amplitude and frequency, a force by its ramp",
          "[deck][drives]") {
  const io::RunConfig c = io::load_deck_text(
      cell, "cell.yaml", {"walls.lower.x.amplitude=10 um", "walls.lower.x.frequency=2 kHz", "walls.upper.y.force=-3 N",
                          "walls.upper.y.ramp=0.1 ms"});
  const core::WallDof& x = c.scene.walls[0].dof[0];
  CHECK(x.mode == core::DofMode::oscillation);
  CHECK(x.value == Approx(1e-5).epsilon(1e-15));
  CHECK(x.frequency == 2000.0);
  // the imposed velocity at t = 0 is the amplitude times 2 pi f
  CHECK(c.state.v[static_cast<std::size_t>(c.scene.n_particles)].vx ==
        Approx(1e-5 * 2.0 * std::numbers::pi * 2000.0).epsilon(1e-15));
  const std::string text = io::describe_scene(c);
  CHECK(text.find("x: oscillation of amplitude 1e-05 m (frequency 2000 ") != std::string::npos);
  CHECK(text.find("y: force -3 N (ramp 0.0001 s)") != std::string::npos);
}
