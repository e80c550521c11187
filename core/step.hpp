// One Moreau-Jean time step as a list of named phases (docs/model.md §3), and the buffers it reuses.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "core/detection.hpp"
#include "core/nlgs.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

namespace tribo::core {

// The phases of a step, each timed under its name.
enum class Phase : int { predict, broad_phase, narrow_phase, free_velocity, solve, update, thermal, count };
inline constexpr std::array<std::string_view, static_cast<int>(Phase::count)> phase_names = {
    "predict", "broad_phase", "narrow_phase", "free_velocity", "solve", "update", "thermal"};

// Wall-clock seconds spent in each phase, accumulated over steps.
struct PhaseTimes {
  std::array<double, static_cast<int>(Phase::count)> seconds{};  // s
  double total() const;
};

// Per-step temporaries: sized on the first step, then cleared and reused, never freed. Nothing here is
// needed to take the next step from a State (a checkpoint does not save it); after a step it holds that
// step's records, which the measures of the step read (wall forces, conductances, solver figures).
struct Workspace {
  std::vector<double> pred_x, pred_y;        // m, disk centres at the predicted configuration q_TT
  std::vector<double> pred_phi;              // rad, bodies' predicted rotation
  std::vector<double> off_x, off_y;          // m, disk centre minus its body's reference point (rotated)
  std::vector<BodyVelocity> v_begin;         // velocities at t_n
  std::vector<SolverBody> bodies;            // solver view of the bodies
  CellGrid grid;
  PhaseTimes times;
  bool track_energy = false;                 // accumulate State::energy (one extra pass per step)
  std::vector<SolverBody> v_mid;             // (v^n + v^n+1)/2 per body, for the energy terms
  std::vector<double> contact_power, bond_power;  // J, the work of each record's impulse at v_mid (step_energy;
                                                  // a contact's 4: P_i, P_j, -rho . U_mid, its shift's; a bond's 4)
  ContactRecords contacts;                   // this step's contacts
  // The candidates the narrow phase visits when there are bonds: those that are not intact bonds (an intact
  // bond is solved by the bond kernel), in list order. Made again when the list is rebuilt or a bond breaks.
  ContactSet next_list;                      // a Verlet list rebuilt this step, state.contacts once it succeeds
  std::vector<Index> cleared;                // candidates whose warm start ends this step (set at its commit)
  std::vector<Index> open_candidates;
  std::uint64_t open_generation = 0;         // ContactSet::generation it was made from
  Index open_broken = -1;                    // BondSet::n_broken it was made with (-1: not made)
  BondRecords bonds;                         // this step's intact bonds
  ConductionWork conduction;                 // this thermal step's conductances and integrator buffers
  StepStats stats;                           // figures of the last step's solve
  Team* team = nullptr;                      // threads the solve splits over (nullptr: this thread alone);
                                             // the results are the same whatever the team (core/nlgs.hpp)
  SweepPlan plan;                            // this step's records packed for the solve, and their schedule
  std::vector<std::uint8_t> immovable;       // per body: every dof held at its velocity (no impulse moves it)
  SolveWork solve;                           // the accelerated solver's history (core/nlgs.hpp)
  Index parallel_from = 4096;                // contacts + bonds from which the team is used (below, the
                                             // barriers cost more than the split saves: cell-medium's 2,235
                                             // records took 2.67 ms a step on two threads, 2.26 on one)
};

// How a step ended. Anything but ok and thermal_bound leaves the state at t_n (the last good state): every
// failure is found before the state is written. thermal_bound comes after the mechanics: the state has
// moved to t_n+1 but its temperatures are not conducted over the step.
enum class StepStatus : std::uint8_t {
  ok,
  non_finite,      // a velocity became NaN or infinite
  runaway,         // a body moved more than half the smallest radius in one step
  sweep_cap,       // the solver hit its sweep cap and the scene says that is an error
  thermal_bound,   // an explicit thermal step would need more than thermal.max_substeps sub-steps
};

std::string_view describe(StepStatus s);

// Advance state from t_n to t_n+1 = t_n + h.
// With scene.mechanics false the bodies stay put and the step is one thermal step of h.
StepStatus step(const Scene& scene, State& state, Workspace& ws);

}  // namespace tribo::core
