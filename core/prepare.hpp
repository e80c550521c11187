// The preparation stage (docs/model.md §6): the sample is compacted under its walls' load with bonds off
// until it is at rest, and the sample it leaves becomes the packing that the shear stage bonds at t = 0.
//
// Design note. A preparation is a scene of its own (io builds it from the deck: the same disks and walls,
// the stage's laws and wall drives, no bonds, no heat), stepped by the ordinary core::step until the
// kinetic energy of every moving body falls below a fraction of the load's energy scale. What it leaves is
// a PreparedSample: the particles relative to the lower wall's centre line and the distance between the
// two wall rows, the same thing a prepared-sample file holds. The shear stage is then built from it
// exactly as from a packing file, so a run that prepares its sample and a run that reads the prepared file
// start from bit-identical states. Velocities are not carried over: the prepared sample is at rest.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>

#include "core/packing.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"
#include "core/step.hpp"

namespace tribo::core {

// When the compaction ends.
// The preparation stage's settings (docs/model.md §6): the deck's preparation section (io/settings.hpp).
struct PreparationSettings {
  bool enabled = true;
  double h = 0.0;          // s, the compaction's time step (0: the shear's)
  double max_time = 1e-3;  // s, simulated time within which it must come to rest
  double rest = 1e-10;     // -, RestCriterion::fraction
  double mu_sample = 0.0, mu_lower = 0.0, mu_upper = 0.0;  // -, Coulomb friction of the contacts while compacting
};

struct RestCriterion {
  double fraction = 1e-10;  // -, at rest when E_kin < fraction E_ref (moving_kinetic_energy, load_energy_scale)
  double not_before = 0.0;  // s, never before this time (the end of a load ramp)
  std::int64_t max_steps = 0;  // steps allowed; not at rest by then: CompactionResult::at_rest is false
};

// Kinetic energy of every body that moves: the particles and the force-driven degrees of freedom of the
// walls, J.
double moving_kinetic_energy(const Scene& scene, const State& state);

// The load's energy scale E_ref = d_mean sum |F| over the force-driven translational wall dofs (the work the
// load does if its wall moves by one mean particle diameter), J; 0 without a force-driven wall.
double load_energy_scale(const Scene& scene);

struct CompactionResult {
  StepStatus status = StepStatus::ok;  // not ok: a step failed (state at t_n, as core::step leaves it)
  bool at_rest = false;
  bool stopped = false;                // the stop flag was raised
  std::int64_t steps = 0;
  double E_kin = 0.0;                  // J, at the end
  double E_ref = 0.0;                  // J, load_energy_scale
  std::int64_t sweeps = 0;             // NLGS sweeps, all steps
  std::int64_t capped_steps = 0;       // steps at the sweep cap
};

// Steps `state` (core::drive) until the criterion holds, a step fails, max_steps is reached or *stop becomes
// non-zero. `progress` (if set) is called every 64 steps.
CompactionResult compact(const Scene& scene, State& state, Workspace& ws, const RestCriterion& rest,
                         const std::atomic<int>* stop = nullptr,
                         const std::function<void(const State&, double E_kin)>& progress = {});

// A sample ready to be bonded: what a prepared-sample file holds.
struct PreparedSample {
  DiskSet particles;   // m, centres relative to the lower wall's base line (y = 0), x in [0, width)
  double width = 0.0;  // m, the period
  double height = 0.0; // m, distance between the base lines (row centre lines) of the lower and upper walls
  // The walls' disks as compacted, in the same frame, lower then upper (cell_walls' order): rough walls
  // reload as they were. Empty (a file of an older tribosim): the deck's rows are rebuilt.
  std::array<DiskSet, 2> walls;
};

// The sample of a state whose walls `lower` and `upper` (wall indices) have only translated in y since
// they were built (the preparation holds their x and rotation), with the walls' disks.
PreparedSample prepared_sample(const Scene& scene, const State& state, Index lower, Index upper);

// Cuts rough walls from a prepared sample (docs/model.md §2): per wall (lower, upper), the particles whose
// centre lies within depth[w] of the wall's base line are glued into it (core::glue_into_wall; 0: none).
// Returns the particles glued, per wall.
std::array<std::size_t, 2> cut_walls(PreparedSample& sample, const std::array<double, 2>& depth);

}  // namespace tribo::core
