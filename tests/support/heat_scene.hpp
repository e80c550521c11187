// A small scene with heat for the thermal tests: the paper's material at disks of 1 mm, T0 = 300 K, one
// thermal step per mechanical step.
#pragma once

#include <catch2/catch.hpp>

#include "core/step.hpp"
#include "core/thermal.hpp"
#include "support/scene_builder.hpp"

namespace tribo::test {

inline constexpr double heat_r = 1e-3, heat_depth = 1e-3, heat_rho = 1750.0, heat_c = 1500.0, heat_k = 10.0;

inline core::ThermalSettings heat_settings(core::ThermalIntegrator integrator, double nu = 0.0) {
  core::ThermalSettings t;
  t.enabled = true;
  t.T0 = 300.0;
  t.integrator = integrator;
  t.nu = nu;
  t.every = 1;
  return t;
}

struct HeatScene {
  core::Scene scene;
  core::State state;
  core::Workspace ws;
  void build(SceneSpec& spec, const core::ThermalSettings& t, bool mechanics = false) {
    spec.rho = heat_rho;
    spec.depth = heat_depth;
    test::build(spec, scene, state);
    scene.material.c = heat_c;
    scene.material.k_th = heat_k;
    scene.mechanics = mechanics;
    scene.thermal = t;
    core::init_thermal(scene, state);
  }
  void run(int steps) {
    for (int k = 0; k < steps; ++k) REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
  }
};

}  // namespace tribo::test
