// The Moreau-Jean theta-method step (docs/model.md §3): predict, detect, build local problems, solve, update.
#include "core/step.hpp"

#include <chrono>
#include <cmath>
#include <utility>

namespace tribo::core {
namespace {

using Clock = std::chrono::steady_clock;

// Times one phase into ws.times under its name.
class PhaseTimer {
 public:
  PhaseTimer(PhaseTimes& times, Phase phase) : times_(times), phase_(phase), start_(Clock::now()) {}
  ~PhaseTimer() {
    times_.seconds[static_cast<int>(phase_)] += std::chrono::duration<double>(Clock::now() - start_).count();
  }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  PhaseTimes& times_;
  Phase phase_;
  Clock::time_point start_;
};

// Predicted configuration q_TT = q^n + (1 - theta) h v^n, for bodies and then for every disk centre.
void predict(const Scene& scene, const State& state, Workspace& ws) {
  const Index nb = scene.n_bodies();
  const double a = (1.0 - scene.theta) * scene.h;
  ws.v_begin.assign(state.v.begin(), state.v.end());
  ws.pred_phi.resize(nb);
  for (Index b = 0; b < nb; ++b) ws.pred_phi[b] = state.phi[b] + a * state.v[b].omega;
  ws.pred_x.resize(scene.r.size());
  ws.pred_y.resize(scene.r.size());
  ws.off_x.resize(scene.r.size());
  ws.off_y.resize(scene.r.size());
  for (Index i = 0; i < scene.n_particles; ++i) {
    ws.pred_x[i] = state.x[i] + a * state.v[i].vx;
    ws.pred_y[i] = state.y[i] + a * state.v[i].vy;
    ws.off_x[i] = 0.0;
    ws.off_y[i] = 0.0;
  }
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const Wall& wall = scene.walls[w];
    const Index b = scene.n_particles + static_cast<Index>(w);
    const double bx = state.x[b] + a * state.v[b].vx, by = state.y[b] + a * state.v[b].vy;
    const double c = std::cos(ws.pred_phi[b]), s = std::sin(ws.pred_phi[b]);
    for (Index d = wall.first_disk; d < wall.first_disk + wall.disk_count; ++d) {
      ws.off_x[d] = c * scene.offset_x[d] - s * scene.offset_y[d];
      ws.off_y[d] = s * scene.offset_x[d] + c * scene.offset_y[d];
      ws.pred_x[d] = bx + ws.off_x[d];
      ws.pred_y[d] = by + ws.off_y[d];
    }
  }
}

// The candidates that are not intact bonds, for the narrow phase (Workspace::open_candidates). An intact
// bond's candidate slot holds no warm start (the bond keeps its own impulse): it is zeroed here.
void open_candidates(const ContactSet& set, const State& state, Workspace& ws) {
  if (ws.open_generation == set.generation && ws.open_broken == state.bonds.n_broken) return;
  ws.open_candidates.clear();
  for (std::size_t k = 0; k < set.cand_a.size(); ++k) {
    const Index b = set.cand_bond[k];
    if (b >= 0 && !state.bonds.broken[static_cast<std::size_t>(b)]) {
      ws.cleared.push_back(static_cast<Index>(k));  // (an intact bond's pair keeps no contact warm start)
      continue;
    }
    ws.open_candidates.push_back(static_cast<Index>(k));
  }
  ws.open_generation = set.generation;
  ws.open_broken = state.bonds.n_broken;
}

// Narrow phase: candidate pairs with predicted gap g_TT < alert become contacts, with normal, lever
// arms, Delassus block W_aa and the previous step's impulses for the same pair (warm start). With bonds, only
// the candidates that are not intact bonds are visited.
// Reads the candidate list `set` (state.contacts, or this step's rebuilt list) and writes only the workspace:
// the candidates whose warm start ends here are listed in ws.cleared, for commit_contacts.
void narrow_phase(const Scene& scene, const ContactSet& set, const State& state, Workspace& ws) {
  ContactRecords& rec = ws.contacts;
  // Built in place; the capacity stays from step to step, so nothing is allocated once it has grown.
  rec.clear();
  ws.cleared.clear();

  const double L = scene.period_x, inv_L = L > 0.0 ? 1.0 / L : 0.0, inv_h = 1.0 / scene.h;
  const double h = scene.h, alert = scene.alert;
  auto visit = [&](std::size_t k) {
    const Index a = set.cand_a[k], b = set.cand_b[k];
    const double dx = min_image(ws.pred_x[b] - ws.pred_x[a], L, inv_L);
    const double dy = ws.pred_y[b] - ws.pred_y[a];
    const double reach = scene.r[a] + scene.r[b] + alert;
    const double d2 = dx * dx + dy * dy;
    if (d2 >= reach * reach) {
      // not a contact this step: no warm start next step
      ws.cleared.push_back(static_cast<Index>(k));
      return;
    }
    const double dist = std::sqrt(d2);
    const double g = dist - scene.r[a] - scene.r[b];

    Contact& c = rec.hot.emplace_back();
    const double inv_dist = 1.0 / dist;
    c.nx = dx * inv_dist;
    c.ny = dy * inv_dist;
    const Index wa = scene.wall_of[a], wb = scene.wall_of[b];
    if (wa == sample_group && wb == sample_group) {
      // Two particles (the common case; wall pairs come last in the list, so this branch predicts well):
      // lever arms r n, W_nn = 1/m_a + 1/m_b, W_nt = 0, W_tt = W_nn + r_a^2/I_a + r_b^2/I_b.
      c.i = a;
      c.j = b;
      c.cti = scene.r[a];
      c.ctj = -scene.r[b];
      const double im = scene.inv_mx[a] + scene.inv_mx[b];
      c.W_nn = im;
      c.W_tt = im + scene.inv_I[a] * c.cti * c.cti + scene.inv_I[b] * c.ctj * c.ctj;
    } else {
      c.i = scene.body_of(a);
      c.j = scene.body_of(b);
      // Lever arms from each body's reference point to the contact point: l_i = o_a + r_a n,
      // l_j = o_b - r_b n; cross(o, n) = o_x n_y - o_y n_x, cross(o, t) = o_x n_x + o_y n_y, cross(n, t) = 1.
      c.cni = ws.off_x[a] * c.ny - ws.off_y[a] * c.nx;
      c.cti = ws.off_x[a] * c.nx + ws.off_y[a] * c.ny + scene.r[a];
      c.cnj = ws.off_x[b] * c.ny - ws.off_y[b] * c.nx;
      c.ctj = ws.off_x[b] * c.nx + ws.off_y[b] * c.ny - scene.r[b];
      // W_aa = sum over the two bodies of H^T M^-1 H.
      add_delassus(scene.inv_mx[c.i], scene.inv_my[c.i], scene.inv_I[c.i], c.nx, c.ny, c.cni, c.cti, c.W_nn,
                   c.W_nt, c.W_tt);
      add_delassus(scene.inv_mx[c.j], scene.inv_my[c.j], scene.inv_I[c.j], c.nx, c.ny, c.cnj, c.ctj, c.W_nn,
                   c.W_nt, c.W_tt);
      if (!(c.W_nn > 0.0)) {  // two immovable bodies: nothing to solve
        ws.cleared.push_back(static_cast<Index>(k));
        rec.hot.pop_back();
        return;
      }
    }
    c.inv_W_nn = 1.0 / c.W_nn;
    c.gap_rate = std::max(0.0, g) * inv_h;

    // Law: Coulomb friction, plus the cohesive shift gamma h when within d_w (docs/model.md §4.2).
    const Law& law = scene.laws[static_cast<std::size_t>(scene.law_between(a, b))];
    if (law.e > 0.0) {
      // Newton's impact law (docs/model.md §4.1, LMGC90's RST_CLB): active only where the predicted gap is
      // closed, then U_n^n+1 >= -e U_n^n, U_n^n the pair's normal velocity at t_n.
      if (g > 0.0) {
        ws.cleared.push_back(static_cast<Index>(k));
        rec.hot.pop_back();
        return;
      }
      const BodyVelocity& vi = state.v[static_cast<std::size_t>(c.i)];
      const BodyVelocity& vj = state.v[static_cast<std::size_t>(c.j)];
      const double U0 = c.nx * (vj.vx - vi.vx) + c.ny * (vj.vy - vi.vy) + c.cnj * vj.omega - c.cni * vi.omega;
      c.gap_rate = law.e * std::min(0.0, U0);
    }
    c.mu = law.mu;
    // (a czm pair that is not, or no longer, bonded follows the cohesive law with the czm law's gamma.)
    c.shift = (law.kind != LawKind::coulomb && g <= law.d_w) ? law.gamma * h : 0.0;

    // Warm start from the previous step's impulse of the same pair.
    c.R_n = set.cand_R_n[k];
    c.R_t = set.cand_R_t[k];
    rec.cand.push_back(static_cast<Index>(k));
    rec.disk_a.push_back(a);
    rec.disk_b.push_back(b);
  };
  if (set.cand_bond.empty()) {
    for (std::size_t k = 0; k < set.cand_a.size(); ++k) visit(k);
    return;
  }
  open_candidates(set, state, ws);
  for (const Index k : ws.open_candidates) visit(static_cast<std::size_t>(k));
}

// Members of the step's team (1: this thread alone).
int team_size(const Team* team) { return team != nullptr ? team->size() : 1; }

// The step's candidate list into the state (a rebuilt one replaces the old), with each contact's impulse in
// its candidate slot for the next step's warm start and none for the candidates that are no contact.
void commit_contacts(State& state, Workspace& ws, bool rebuilt) {
  if (rebuilt) std::swap(state.contacts, ws.next_list);
  ContactSet& set = state.contacts;
  for (const Index k : ws.cleared) set.cand_R_n[k] = set.cand_R_t[k] = 0.0;
  // A pair's heat deficit stays in its candidate slot while it is a candidate (out of contact for a while, it
  // is repaid when the contact returns); a pair the rebuild dropped takes its deficit out of the carry.
  if (rebuilt && !set.cand_deficit.empty()) state.heat.deficit_lost += ws.grid.dropped_deficit;
  const ContactRecords& rec = ws.contacts;
  for (std::size_t k = 0; k < rec.size(); ++k) {
    set.cand_R_n[rec.cand[k]] = rec.hot[k].R_n;
    set.cand_R_t[rec.cand[k]] = rec.hot[k].R_t;
  }
}

// Free velocity v_free = v^n + h M^-1 F_ext (constant external forces, so theta drops out); driven
// degrees of freedom take their imposed velocity.
void free_velocity(const Scene& scene, const State& state, Workspace& ws) {
  const Index np = scene.n_particles, nb = scene.n_bodies();
  const double h = scene.h;
  ws.bodies.resize(nb);
  for (Index i = 0; i < np; ++i) {
    const BodyVelocity& v = state.v[i];
    ws.bodies[i] = {v.vx + h * scene.gravity_x, v.vy + h * scene.gravity_y, v.omega,
                    scene.inv_mx[i], scene.inv_my[i], scene.inv_I[i]};
  }
  for (Index w = 0; w < static_cast<Index>(scene.walls.size()); ++w) {
    const Wall& wall = scene.walls[w];
    const Index b = np + w;
    const BodyVelocity& v = state.v[b];
    const double g[3] = {scene.gravity_x, scene.gravity_y, 0.0};
    const double inertia[3] = {wall.mass, wall.mass, wall.inertia};
    const double vel[3] = {v.vx, v.vy, v.omega};
    double out[3];
    for (int k = 0; k < 3; ++k) out[k] = wall.dof[k].free_velocity(vel[k], state.t, h, scene.theta, inertia[k], g[k]);
    ws.bodies[b] = {out[0], out[1], out[2], scene.inv_mx[b], scene.inv_my[b], scene.inv_I[b]};
  }
  // The padding lanes' bodies (core/pack.hpp), at rest and immovable. (The solve applies the warm starts.)
  ws.bodies.resize(ws.plan.bodies_needed());
  for (std::size_t b = static_cast<std::size_t>(nb); b < ws.bodies.size(); ++b) ws.bodies[b] = SolverBody{};
}

// Bond of each candidate pair (after a rebuild), so the narrow phase leaves intact bonds to the bond kernel.
void mark_bonded_candidates(const Scene& scene, ContactSet& set) {
  if (scene.bonds.empty()) {
    set.cand_bond.clear();
    return;
  }
  set.cand_bond.resize(set.cand_a.size());
  for (std::size_t k = 0; k < set.cand_a.size(); ++k) set.cand_bond[k] = scene.bonds.find(set.cand_a[k], set.cand_b[k]);
}

// The new velocities: finite, and no particle moving more than half its radius in the step.
StepStatus check_velocities(const Scene& scene, const Workspace& ws) {
  const Index np = scene.n_particles, nb = scene.n_bodies();
  for (Index b = 0; b < nb; ++b) {
    const SolverBody& s = ws.bodies[b];
    if (!std::isfinite(s.vx) || !std::isfinite(s.vy) || !std::isfinite(s.omega)) return StepStatus::non_finite;
    if (b < np) {
      const double lim = 0.5 * scene.r[b] / scene.h;
      if (s.vx * s.vx + s.vy * s.vy > lim * lim) return StepStatus::runaway;
    }
  }
  return StepStatus::ok;
}

// q^n+1 = q^n + h [(1 - theta) v^n + theta v^n+1] (the velocities checked).
void update(const Scene& scene, State& state, Workspace& ws) {
  const Index np = scene.n_particles, nb = scene.n_bodies();
  const double h = scene.h, th = scene.theta;
  const double L = scene.period_x;
  for (Index b = 0; b < nb; ++b) {
    const SolverBody& s = ws.bodies[b];
    const BodyVelocity& v0 = ws.v_begin[b];
    state.x[b] += h * ((1.0 - th) * v0.vx + th * s.vx);
    state.y[b] += h * ((1.0 - th) * v0.vy + th * s.vy);
    state.phi[b] += h * ((1.0 - th) * v0.omega + th * s.omega);
    state.v[b] = {s.vx, s.vy, s.omega};
    if (L > 0.0 && b < np) state.x[b] -= L * std::floor(state.x[b] / L);
  }
  update_disk_positions(scene, state);
  state.t = static_cast<double>(state.step + 1) * h;
  ++state.step;
}

// Energy of the step (docs/model.md §8), from v_mid = (v^n + v^n+1)/2: the exact identity
// Delta E_kin = v_mid . M Delta v = W_gravity + sum over contacts of the impulses' power on the particles
// splits into the walls' work and the contacts' R . U_mid (the bonds' spring part goes to stored energy and
// damage, whose change the balance compares it with).
template <class C>
inline void impulse_powers(const C& c, const SolverBody& vi, const SolverBody& vj, double Rn, double Rt,
                           double& P_i, double& P_j) {
  const double tx = -c.ny, ty = c.nx;
  P_i = Rn * (c.nx * vi.vx + c.ny * vi.vy + c.cni * vi.omega) + Rt * (tx * vi.vx + ty * vi.vy + c.cti * vi.omega);
  P_j = Rn * (c.nx * vj.vx + c.ny * vj.vy + c.cnj * vj.omega) + Rt * (tx * vj.vx + ty * vj.vy + c.ctj * vj.omega);
}

// The per-record part of step_energy, in parts that can run in parallel (each value alone; one compiled body,
// whatever the split): v_mid of the bodies of a range, then each record's powers at it: a contact's (P_i, P_j)
// and, inside d_w, its dissipation -rho . U_mid and its cohesive shift's power gamma h U_mid,n into ws.contact_power, a bond's whole impulse's and its unilateral part's (P_i, P_j, Q_i, Q_j) into
// ws.bond_power.
[[gnu::noinline]] void mid_velocities(Workspace& ws, RecordRange bodies) {
  for (std::size_t b = bodies.begin; b < bodies.end; ++b) {
    const BodyVelocity& v0 = ws.v_begin[b];
    const SolverBody& v1 = ws.bodies[b];
    ws.v_mid[b] = {0.5 * (v0.vx + v1.vx), 0.5 * (v0.vy + v1.vy), 0.5 * (v0.omega + v1.omega), 0.0, 0.0, 0.0};
  }
}
[[gnu::noinline]] void contact_powers(Workspace& ws, RecordRange contacts, RecordRange bonds) {
  for (std::size_t k = contacts.begin; k < contacts.end; ++k) {
    const Contact& c = ws.contacts.hot[k];
    double* P = &ws.contact_power[4 * k];
    impulse_powers(c, ws.v_mid[c.i], ws.v_mid[c.j], c.R_n, c.R_t, P[0], P[1]);
    if (c.shift == 0.0) {
      P[2] = P[0] - P[1];
      P[3] = 0.0;
      continue;
    }
    // (-rho . U_mid from rho itself: 0 exactly while the pull alone acts, rho = 0)
    double A_i, A_j, C_i, C_j;
    impulse_powers(c, ws.v_mid[c.i], ws.v_mid[c.j], c.R_n + c.shift, c.R_t, A_i, A_j);
    impulse_powers(c, ws.v_mid[c.i], ws.v_mid[c.j], c.shift, 0.0, C_i, C_j);
    P[2] = A_i - A_j;
    P[3] = C_j - C_i;
  }
  for (std::size_t q = bonds.begin; q < bonds.end; ++q) {
    const BondContact& c = ws.bonds.hot[q];
    double* P = &ws.bond_power[4 * q];
    impulse_powers(c, ws.v_mid[c.i], ws.v_mid[c.j], c.R_n, c.R_t, P[0], P[1]);
    const Impulse ru = bond_contact_part(c, relative_velocity(c, ws.bodies[c.i], ws.bodies[c.j]));
    impulse_powers(c, ws.v_mid[c.i], ws.v_mid[c.j], ru.n, ru.t, P[2], P[3]);
  }
}

// A bond broken with a heat deficit (rare: its stored energy is released at the break) hands it to its pair's
// candidate slot, whose contact repays it; a pair that is no candidate (opened past the list's reach) ends it.
void hand_over_deficit(ContactSet& set, Index bond, double c, ThermalState& heat) {
  const auto it = std::find(set.cand_bond.begin(), set.cand_bond.end(), bond);
  if (it == set.cand_bond.end()) {
    heat.deficit_lost += c;
    return;
  }
  set.cand_deficit[static_cast<std::size_t>(it - set.cand_bond.begin())] += c;
}

// A contact's impulse R = rho - gamma h e_n (its cohesive shift inside d_w) dissipates -rho . U_mid; the
// shift's part gamma h U_mid,n is the change of the cohesion's potential, stored (E_coh). With `heat`, each
// interaction's dissipation (a bond's: its unilateral part and the energy its damage released) is deposited
// on its two disks with the interaction's carried deficit (deposit_heat; docs/model.md §5); a bond broken in
// this step hands its deficit to its pair's candidate slot. After mid_velocities and contact_powers (all
// parts) and settle_bonds: adds up in record order.
EnergyBudget step_energy(const Scene& scene, State& state, Workspace& ws, ThermalState* heat) {
  const Index np = scene.n_particles;
  double W_walls = 0.0, D_contact = 0.0, W_gravity = 0.0, E_coh = 0.0;
  // The walls' work is that of the whole impulse on the wall bodies.
  auto add_wall_work = [&](const auto& c, double P_i, double P_j) {
    if (c.i >= np) W_walls += P_i;
    if (c.j >= np) W_walls -= P_j;
  };
  const ContactRecords& rec = ws.contacts;
  ContactSet& set = state.contacts;
  for (std::size_t k = 0; k < rec.size(); ++k) {
    const double* P = &ws.contact_power[4 * k];
    add_wall_work(rec.hot[k], P[0], P[1]);
    const double d = P[2];
    D_contact += d;
    E_coh += P[3];
    if (heat != nullptr) {
      deposit_heat(scene, *heat, rec.disk_a[k], rec.disk_b[k], d, set.cand_deficit[static_cast<std::size_t>(rec.cand[k])]);
    }
  }
  // A bond's impulse works on the walls whole; only its unilateral part counts as contact dissipation
  // (the spring part goes to stored energy and damage).
  for (std::size_t q = 0; q < ws.bonds.size(); ++q) {
    const double* P = &ws.bond_power[4 * q];
    add_wall_work(ws.bonds.hot[q], P[0], P[1]);
    const double d = P[2] - P[3];
    D_contact += d;
    if (heat != nullptr) {
      const std::size_t b = static_cast<std::size_t>(ws.bonds.bond[q]);
      double& c = state.bonds.deficit[b];
      deposit_heat(scene, *heat, scene.bonds.disk_a[b], scene.bonds.disk_b[b], d + ws.bonds.released[q], c);
      if (state.bonds.broken[b] && c != 0.0) hand_over_deficit(set, static_cast<Index>(b), std::exchange(c, 0.0), *heat);
    }
  }
  if (scene.gravity_x != 0.0 || scene.gravity_y != 0.0) {
    for (Index i = 0; i < np; ++i) {
      W_gravity += scene.h * scene.mass[i] * (scene.gravity_x * ws.v_mid[i].vx + scene.gravity_y * ws.v_mid[i].vy);
    }
  }
  EnergyBudget e;
  e.W_walls = W_walls;
  e.D_contact = D_contact;
  e.W_gravity = W_gravity;
  e.E_coh = E_coh;
  return e;
}

}  // namespace

double PhaseTimes::total() const {
  double s = 0.0;
  for (double x : seconds) s += x;
  return s;
}

std::string_view describe(StepStatus s) {
  switch (s) {
    case StepStatus::ok: return "ok";
    case StepStatus::non_finite: return "a velocity became NaN or infinite";
    case StepStatus::runaway: return "a particle moved more than half its radius in one step (unstable)";
    case StepStatus::sweep_cap: return "the NLGS solver reached its sweep cap (solver.on_cap = error)";
    case StepStatus::thermal_bound:
      return "an explicit thermal step would need more than thermal.max_substeps sub-steps to stay stable "
             "(use thermal.integrator: implicit, or a smaller thermal.every)";
  }
  return "unknown";
}

StepStatus step(const Scene& scene, State& state, Workspace& ws) {
  if (!scene.mechanics) {
    PhaseTimer timer(ws.times, Phase::thermal);
    if (state.heat.enabled() && !thermal_step(scene, state, ws.contacts, ws.bonds, ws.conduction)) return StepStatus::thermal_bound;
    ++state.step;
    state.t = static_cast<double>(state.step) * scene.h;
    return StepStatus::ok;
  }
  Team* team = nullptr;  // this step's: ws.team when the step is large enough
  {
    PhaseTimer timer(ws.times, Phase::predict);
    predict(scene, state, ws);
  }
  {
    PhaseTimer timer(ws.times, Phase::broad_phase);
    // (a rebuilt list is built in the workspace, from a copy of the state's, and replaces it only when the
    // step succeeds: a failed step leaves the state at t_n)
    ws.stats.rebuilt = verlet_list_stale(scene, ws.pred_x, ws.pred_y, state.contacts);
    if (ws.stats.rebuilt) {
      ws.next_list = state.contacts;
      build_verlet_list(scene, ws.pred_x, ws.pred_y, ws.next_list, ws.grid);
      mark_bonded_candidates(scene, ws.next_list);
    }
  }
  {
    PhaseTimer timer(ws.times, Phase::narrow_phase);
    narrow_phase(scene, ws.stats.rebuilt ? ws.next_list : state.contacts, state, ws);
    const bool bonds = !state.bonds.empty();
    if (bonds) list_bond_records(scene, state.bonds, ws.bonds);
    // The team when there is enough to split (the result is the same either way), and the solve's plan.
    const int members = solve_members(ws.team, ws.contacts.size() + ws.bonds.size(),
                                      static_cast<std::size_t>(std::max<Index>(0, ws.parallel_from)));
    team = members > 1 ? ws.team : nullptr;
    ws.immovable.resize(static_cast<std::size_t>(scene.n_bodies()));
    for (Index b = 0; b < scene.n_bodies(); ++b) {
      ws.immovable[static_cast<std::size_t>(b)] = scene.inv_mx[b] == 0.0 && scene.inv_my[b] == 0.0 && scene.inv_I[b] == 0.0;
    }
    plan_sweeps(ws.contacts.hot, ws.bonds.hot, scene.n_particles, scene.n_bodies(), members, ws.plan,
                state.bonds.n_broken, ws.immovable);
    // The bond records, split over the team.
    if (bonds) {
      on_team(team, [&](int rank) {
        const RecordRange r = member_records(ws.bonds.size(), rank, team_size(team));
        build_bond_contacts(scene, state.bonds, ws.bonds, state.v, state.disk_x, state.disk_y, ws.pred_x, ws.pred_y,
                            ws.off_x, ws.off_y, r.begin, r.end);
      });
    }
  }
  {
    PhaseTimer timer(ws.times, Phase::free_velocity);
    free_velocity(scene, state, ws);
  }
  {
    PhaseTimer timer(ws.times, Phase::solve);
    const bool rebuilt = ws.stats.rebuilt;
    BondRecords& bonds = ws.bonds;
    // Damage is implicit (docs/model.md §4.3): a converged check re-evaluates beta at that iterate, each member
    // for its share of the bonds, applying the moves larger than solver.damage_tol of beta; the solve ends when
    // Quad holds on the latest beta (solver.damage_scheme).
    auto update = [&](int rank, int size) {
      const RecordRange r = member_records(bonds.size(), rank, size);
      return update_damage(scene, state.bonds, bonds, ws.bodies, scene.solver.damage_tol, r.begin, r.end);
    };
    const Refresh damage(update);
    ws.stats = nlgs_solve(ws.contacts.hot, bonds.hot, ws.bodies, scene.solver, ws.plan, team,
                          bonds.empty() ? nullptr : &damage, &ws.solve);
    ws.stats.rebuilt = rebuilt;
  }
  // Every failure is known before the state is written: the state is still t_n when one returns.
  if (ws.stats.hit_cap && scene.solver.cap_is_error) return StepStatus::sweep_cap;
  if (const StepStatus status = check_velocities(scene, ws); status != StepStatus::ok) return status;
  ThermalState* heat = state.heat.enabled() ? &state.heat : nullptr;
  {
    PhaseTimer timer(ws.times, Phase::update);
    commit_contacts(state, ws, ws.stats.rebuilt);
    // The step's energy terms (before update(), which keeps the velocities in ws.bodies and ws.v_begin) and the
    // end of the bonds' step, split over the team; then added up in record order on this thread.
    const bool energy = ws.track_energy || heat != nullptr;
    if (energy) {
      ws.v_mid.resize(static_cast<std::size_t>(scene.n_bodies()));
      ws.contact_power.resize(4 * ws.contacts.size());
      ws.bond_power.resize(4 * ws.bonds.size());
    }
    if (energy || !ws.bonds.empty()) {
      on_team(team, [&](int rank) {
        const int size = team_size(team);
        if (energy) {
          mid_velocities(ws, member_records(static_cast<std::size_t>(scene.n_bodies()), rank, size));
          if (size > 1) team->barrier();
          contact_powers(ws, member_records(ws.contacts.size(), rank, size), member_records(ws.bonds.size(), rank, size));
        }
        const RecordRange r = member_records(ws.bonds.size(), rank, size);
        if (!ws.bonds.empty()) settle_bonds(scene, state.bonds, ws.bonds, ws.bodies, r.begin, r.end);
      });
    }
    const EnergyBudget de = energy ? step_energy(scene, state, ws, heat) : EnergyBudget{};
    update(scene, state, ws);
    state.energy.W_walls += de.W_walls;
    state.energy.D_contact += de.D_contact;
    state.energy.W_gravity += de.W_gravity;
    state.energy.E_coh += de.E_coh;
    if (!ws.bonds.empty()) ws.stats.bonds_broken = collect_bonds(state.bonds, ws.bonds);
  }
  if (heat != nullptr) {
    PhaseTimer timer(ws.times, Phase::thermal);
    if (!thermal_step(scene, state, ws.contacts, ws.bonds, ws.conduction)) return StepStatus::thermal_bound;
  }
  return StepStatus::ok;
}

}  // namespace tribo::core
