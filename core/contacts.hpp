// Contacts: the persistent pair set (warm start) and the plain arrays the NLGS solver works on (docs/model.md §3).
#pragma once

#include <cstdint>
#include <vector>

#include "core/scene.hpp"

namespace tribo::core {

// One contact as the NLGS sweep sees it (hot data). Directions: n from body i to body j, t = (-n_y, n_x).
// For each body, c*_ = cross(lever arm, direction), so that U_d = d.(v_j - v_i) + c_dj w_j - c_di w_i.
struct Contact {
  Index i = 0, j = 0;          // bodies
  double nx = 0.0, ny = 0.0;   // -, unit normal
  double cni = 0.0, cti = 0.0; // m, cross(l_i, n), cross(l_i, t)
  double cnj = 0.0, ctj = 0.0; // m
  double W_nn = 0.0, W_nt = 0.0, W_tt = 0.0;  // 1/kg, Delassus block W_aa = H^T M^-1 H
  double inv_W_nn = 0.0;       // kg, 1 / W_nn
  double gap_rate = 0.0;       // m/s, max(0, g_TT) / h
  double R_n = 0.0, R_t = 0.0; // N s, impulses over the step
  double mu = 0.0;             // -, friction coefficient
  double shift = 0.0;          // N s, cohesive shift gamma h (0 when not cohesive)
};

// Figures of the last step's solve.
struct StepStats {
  int sweeps = 0;              // NLGS sweeps done
  int checks = 0;              // Quad check passes done
  int damage_passes = 0;       // check passes at which the damage update changed a bond (CZM bonds)
  int first_converged = 0;     // sweeps done at the first check that met tol (0: none did); the sweeps after it
                               // are the damage's re-convergence
  double residual = 0.0;       // -, max over the Quad criteria of (value / tolerance-scaled bound) * tol
  bool converged = true;
  bool hit_cap = false;
  bool refresh_limited = false;  // converged with the damage refreshed max_refreshes times: the last refresh
                                 // changed bonds, so beta may be off by more than solver.damage_tol
  bool quad_unmet = false;     // ended below the cap on a state that fails Quad on its final operators (a
                               // refresh applied after the last check; neither DamageScheme returns one)
  int restarts = 0;            // accelerated: times the history was dropped (residual grew, singular, refresh)
  Index n_contacts = 0;        // contacts in the local problem
  Index n_active = 0;          // contacts with R != 0
  bool rebuilt = false;        // the Verlet list was rebuilt this step
  int bonds_broken = 0;        // CZM bonds broken this step
};

// Persistent set: Verlet candidate pairs (disk pairs within alert + skin) with their warm starts.
//
// Layout. At each rebuild the candidates are ordered by colour: a greedy colouring of the pairs such that
// no two pairs of a colour share a body (particle or wall), so the contacts of one colour are independent.
// A sweep in that order has no read-after-write chain between neighbouring contacts (the CPU overlaps
// them), and a two-thread sweep can split each colour without locks. Pairs with a wall body come last,
// in one group (every one of them touches the same wall). The narrow phase keeps the candidate order,
// so contacts come in the same colour groups. Warm start: each candidate slot keeps the impulse of its
// contact of the last step (zero when it was not in contact); a rebuild carries them over by pair key.
struct ContactSet {
  std::vector<Index> cand_a, cand_b;     // disk pairs, a < b, in colour order
  std::vector<double> cand_R_n, cand_R_t;  // N s, last step's impulse of each candidate (warm start)
  std::vector<Index> cand_bond;          // bond of each candidate pair, -1 if none (empty: no bonds)
  std::vector<double> cand_deficit;      // J, each candidate's carried heat deficit (<= 0; docs/model.md §5), carried
                                         // over a rebuild as the warm start is (empty without heat)
  std::vector<double> ref_x, ref_y;      // m, disk centres when the list was built
  bool valid = false;
  std::uint64_t generation = 0;          // bumped by every build (caches of the list are keyed on it; not saved)
  friend bool operator==(const ContactSet&, const ContactSet&) = default;
};

// This step's contacts: a per-step cache (core::Workspace::contacts), rebuilt every step by the narrow phase
// from the candidates, never saved.
struct ContactRecords {
  std::vector<Contact> hot;              // the contacts (hot data), in colour order
  std::vector<Index> cand;               // candidate slot of each contact
  std::vector<Index> disk_a, disk_b;     // disks of each contact

  std::size_t size() const { return hot.size(); }
  void clear() {
    hot.clear();
    cand.clear();
    disk_a.clear();
    disk_b.clear();
  }
};

}  // namespace tribo::core
