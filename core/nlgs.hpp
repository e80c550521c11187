// Nonlinear Gauss-Seidel solver of the contact problem of one time step (docs/model.md §3, §4.1-4.2).
//
// Design note. The solver sees a plain view: an array of SolverBody records (velocity and inverse mass of
// every body, 48 bytes each) and an array of Contact records (geometry, Delassus block W_aa, impulses).
// One sweep visits the contacts in array order; for each it rebuilds the local relative velocity from
// the two bodies, solves the 2x2 Signorini-Coulomb problem exactly with the other contacts frozen, and
// applies the impulse increment to both bodies at once. Nothing is allocated and nothing is dispatched per
// contact: every contact carries its friction coefficient and cohesive shift, so one projection serves
// the Coulomb and cohesive laws. The contacts come in the colour order of the Verlet list (ContactSet),
// no two neighbours sharing a body.
//
// Convergence uses LMGC90's `Quad` criterion (docs/model.md §3) in a check pass every `check_every` sweeps:
// each contact is solved once more without updating; r_b is the stored impulse, r_a the new one.
#pragma once

#include <span>

#include "core/bonds.hpp"
#include "core/contacts.hpp"
#include "core/local.hpp"
#include "core/scene.hpp"

namespace tribo::core {

// Quad criterion sums of one check pass, and the residual they give.
struct QuadCheck {
  int n_active = 0;        // contacts with r != 0
  double residual = 0.0;   // -, max of the three criteria scaled so that converged <=> residual < tol
};

// One Gauss-Seidel sweep over `contacts`, updating impulses and body velocities in place. With relaxation
// omega != 1 each impulse moves omega of the way from its stored value to the local solution and is
// projected back onto the admissible set (omega < 1 damps, 1 < omega < 2 over-relaxes).
void nlgs_sweep(std::span<Contact> contacts, std::span<SolverBody> bodies, double omega = 1.0);

// Check pass: solve each contact (and bond) once more without updating; return the Quad residual.
QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const BondContact> bonds,
                     std::span<const SolverBody> bodies);
QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const SolverBody> bodies);

// Sweeps until the Quad residual is below settings.tol (checked every check_every sweeps) or the cap.
// The bodies must already hold the free velocities plus the warm-start impulses' contribution.
// Each sweep visits the bonds first, then the contacts.
StepStats nlgs_solve(std::span<Contact> contacts, std::span<BondContact> bonds, std::span<SolverBody> bodies,
                     const SolverSettings& settings);

// Apply the impulses stored in `contacts` to the bodies (warm start: v = v_free + M^-1 H R).
void apply_impulses(std::span<const Contact> contacts, std::span<SolverBody> bodies);
void apply_impulses(std::span<const BondContact> bonds, std::span<SolverBody> bodies);

}  // namespace tribo::core
