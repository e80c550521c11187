// Small decks as text for the deck tests.
#pragma once

namespace tribo::test {

// A random cell of 40 disks between a sliding lower wall and an upper wall under 10 MPa (so that eta is
// meaningful, and the boundary domains have their walls); its laws and sections set by --set or appended.
inline constexpr const char* pressed_cell_deck = R"(
packing: {kind: random, count: 40, r_mean: 0.019 mm, width: 0.3 mm, height: 0.3 mm, seed: 7}
walls:
  lower: {x: {velocity: 1 m/s}}
  upper: {y: {pressure: 10 MPa}}
time: {h: 1e-8 s, steps: 10}
)";

}  // namespace tribo::test
