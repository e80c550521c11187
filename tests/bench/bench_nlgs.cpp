// NLGS throughput (contact updates per second) and the cost of a whole step on the paper's cell.
#include <benchmark/benchmark.h>

#include <array>
#include <map>
#include <memory>

#include "cell_scene.hpp"
#include "core/thermal.hpp"

using namespace tribo;

namespace {

// The loaded cell for a friction coefficient, built once per process (loading takes a few seconds).
const bench::Cell& loaded_cell(int mu10) {
  static std::map<int, std::unique_ptr<bench::Cell>> cells;
  auto& c = cells[mu10];
  if (!c) {
    c = std::make_unique<bench::Cell>();
    // mu10 < 0: the paper's laws (CZM, cohesion), -1 with bond_theta 0.5 (trapezoidal), -2 with 1 (implicit Euler)
    bench::make_cell(*c, mu10 < 0 ? 0.0 : static_cast<double>(mu10) / 10.0, 500, 6360, 3e-3, mu10 < 0,
                     mu10 == -2 ? 1.0 : 0.5);
  }
  return *c;
}

// Times `sweep(records, bodies)` on copies of the cell's records: items per second and ns per record.
template <class Record, class Sweep>
void time_sweep(benchmark::State& st, std::vector<Record> records, std::vector<core::SolverBody> bodies,
                const char* name, Sweep sweep) {
  for (auto _ : st) {
    sweep(records, bodies);
    benchmark::ClobberMemory();
  }
  const double n = static_cast<double>(records.size());
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * n));
  st.counters[std::string(name) + "s"] = n;
  st.counters[std::string("ns_per_") + name] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// One NLGS sweep over the loaded cell's contacts: ns per contact update.
void BM_nlgs_sweep(benchmark::State& st) {
  const bench::Cell& cell = loaded_cell(static_cast<int>(st.range(0)));
  time_sweep(st, cell.ws.contacts.hot, cell.ws.bodies, "contact",
             [](auto& contacts, auto& bodies) { core::nlgs_sweep(contacts, bodies); });
}

// One sweep over the bonds of the paper's cell (bond springs at theta 0.5), relaxation omega = arg / 100.
void BM_bond_sweep(benchmark::State& st) {
  const double omega = static_cast<double>(st.range(0)) / 100.0;
  const bench::Cell& cell = loaded_cell(-1);
  time_sweep(st, cell.ws.bonds.hot, cell.ws.bodies, "bond",
             [omega](auto& bonds, auto& bodies) { core::bond_sweep(bonds, bodies, omega); });
}

// One sweep over the bonds of the paper's cell tapped for Anderson (core/local.hpp's SweepTap), args: depth of the
// correction (0: none) and whether the new history column is written: the accelerator's cost inside a sweep.
void BM_bond_tapped(benchmark::State& st) {
  const bench::Cell& cell = loaded_cell(-1);
  const int depth = static_cast<int>(std::max<std::int64_t>(1, st.range(0)));
  std::vector<double> hist(cell.ws.bonds.hot.size() * 4 * static_cast<std::size_t>(depth), 1e-9);
  std::vector<float> f(cell.ws.bonds.hot.size() * 2, 0.0f);
  std::array<double, 8> gamma{};
  core::SweepTap tap;
  tap.hist = hist.data();
  tap.gamma = st.range(0) > 0 ? gamma.data() : nullptr;
  tap.f_prev = f.data();
  tap.depth = depth;
  tap.column = st.range(1) != 0;
  time_sweep(st, cell.ws.bonds.hot, cell.ws.bodies, "bond",
             [&tap](auto& bonds, auto& bodies) { core::bond_sweep(bonds, bodies, 1.0, tap); });
}

// The loaded cell's records packed as a step's solve packs them (core/pack.hpp), for a team of `members`, and
// its bodies with the padding lanes' at the end.
struct Packed {
  core::SweepPlan plan;
  std::vector<core::SolverBody> bodies;
  std::size_t records = 0, bonds = 0;
};
Packed packed_cell(const bench::Cell& cell, int members, bool with_bonds = true, bool with_contacts = true) {
  Packed p;
  const std::span<const core::Contact> contacts =
      with_contacts ? std::span<const core::Contact>(cell.ws.contacts.hot) : std::span<const core::Contact>();
  const std::span<const core::BondContact> bonds =
      with_bonds ? std::span<const core::BondContact>(cell.ws.bonds.hot) : std::span<const core::BondContact>();
  core::plan_sweeps(contacts, bonds, cell.scene.n_particles, cell.scene.n_bodies(), members, p.plan);
  p.bodies = cell.ws.bodies;
  p.bodies.resize(p.plan.bodies_needed());
  for (std::size_t b = static_cast<std::size_t>(cell.scene.n_bodies()); b < p.bodies.size(); ++b) p.bodies[b] = {};
  core::pack_records(contacts, bonds, p.plan);
  p.records = contacts.size() + bonds.size();
  p.bonds = bonds.size();
  return p;
}

void per_record(benchmark::State& st, double n, const char* name) {
  st.SetItemsProcessed(static_cast<std::int64_t>(static_cast<double>(st.iterations()) * n));
  st.counters[std::string(name) + "s"] = n;
  st.counters[std::string("ns_per_") + name] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// One packed sweep (the step's kernel, `lanes` records at a time) over the bonds of the paper's cell (arg 0,
// bond springs at theta 0.5) or over the contacts of the loaded cell at 10 mu = arg (0, 3), one thread: ns per
// record update. arg 1: 1 tapped for Anderson (depth 3, the history column written), 0 plain.
void BM_packed_sweep(benchmark::State& st) {
  const bool bonds = st.range(0) < 0;
  const bench::Cell& cell = loaded_cell(bonds ? -1 : static_cast<int>(st.range(0)));
  Packed p = packed_cell(cell, 1, bonds, !bonds);
  const bool tapped = st.range(1) != 0;
  const std::size_t blocks = p.plan.blocks.size();
  std::vector<double> hist(blocks * 4 * 3 * core::lanes, 1e-12);
  std::vector<float> f(blocks * 2 * core::lanes, 0.0f);
  std::array<double, 8> gamma{0.1, 0.05, 0.02};
  core::LaneTap tap;
  tap.hist = hist.data();
  tap.gamma = gamma.data();
  tap.f_prev = f.data();
  tap.depth = 3;
  tap.column = true;
  for (auto _ : st) {
    if (bonds) {
      if (tapped) {
        core::sweep_blocks(std::span<core::BondLanes>(p.plan.bond_blocks), p.bodies.data(), 1.0, tap);
      } else {
        core::sweep_blocks(std::span<core::BondLanes>(p.plan.bond_blocks), p.bodies.data(), 1.0);
      }
    } else if (tapped) {
      core::sweep_blocks(std::span<core::ContactLanes>(p.plan.contact_blocks), p.bodies.data(), 1.0, tap);
    } else {
      core::sweep_blocks(std::span<core::ContactLanes>(p.plan.contact_blocks), p.bodies.data(), 1.0);
    }
    benchmark::ClobberMemory();
  }
  per_record(st, static_cast<double>(p.records), bonds ? "bond" : "contact");
  st.counters["lanes"] = core::lanes;
  st.counters["fill"] = static_cast<double>(p.records) / static_cast<double>(blocks * core::lanes);
}

// One check pass (the Quad sums) over the packed bonds and contacts of the paper's cell, one thread: ns per
// record, to compare with a sweep's (BM_team_sweep/1).
void BM_packed_check(benchmark::State& st) {
  const bench::Cell& cell = loaded_cell(-1);
  Packed p = packed_cell(cell, 1);
  for (auto _ : st) {
    core::QuadSums q;
    core::check_blocks(std::span<const core::BondLanes>(p.plan.bond_blocks), p.bodies.data(), q);
    core::check_blocks(std::span<const core::ContactLanes>(p.plan.contact_blocks), p.bodies.data(), q);
    benchmark::DoNotOptimize(q);
  }
  per_record(st, static_cast<double>(p.records), "record");
}

// One packed sweep over the bonds and contacts of the paper's cell (the paper's laws) split over a team of arg
// threads as a step's solve splits it (core/pack.hpp: bands, groups, one wait at the interface): real time, ns per
// record update. The sweep's result is the same for any team.
void BM_team_sweep(benchmark::State& st) {
  const int threads = static_cast<int>(st.range(0));
  const bench::Cell& cell = loaded_cell(-1);
  Packed p = packed_cell(cell, threads);
  core::Team team(threads);
  for (auto _ : st) {
    core::nlgs_sweeps(p.bodies, 1.0, 1, p.plan, threads > 1 ? &team : nullptr);
    benchmark::ClobberMemory();
  }
  per_record(st, static_cast<double>(p.records), "record");
  st.counters["groups"] = static_cast<double>(p.plan.group_count);
  st.counters["bands"] = p.plan.bands;
  std::size_t waits = 0;
  for (const auto& g : p.plan.groups()) waits += g.before.size() + g.after.size();
  st.counters["waits"] = static_cast<double>(waits);
}

// A whole step; reports sweeps per step and everything but the solve in units of one sweep.
void BM_step(benchmark::State& st) {
  // -3: the paper's laws (-1) with heat (docs/model.md §5, a thermal step every 100 steps and boundary domains, as
  // decks/paper/cell.yaml)
  bench::Cell cell = loaded_cell(st.range(0) == -3 ? -1 : static_cast<int>(st.range(0)));
  cell.scene.solver.relaxation = static_cast<double>(st.range(1)) / 100.0;
  cell.scene.solver.acceleration = static_cast<core::Acceleration>(st.range(2));
  if (st.range(0) == -3) {
    cell.scene.thermal.enabled = true;
    cell.scene.thermal.every = 100;
    cell.scene.thermal.domains = true;  // 10 h deep, rows growing by 1.1 (decks/paper/cell.yaml)
    cell.scene.thermal.domain_height = 30e-3;
    cell.scene.thermal.domain_growth = 1.1;
    core::init_thermal(cell.scene, cell.state);
  }
  cell.ws.times = {};
  double sweeps = 0.0, checks = 0.0, passes = 0.0;
  std::int64_t steps = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(core::step(cell.scene, cell.state, cell.ws));
    sweeps += cell.ws.stats.sweeps;
    checks += cell.ws.stats.checks;
    passes += cell.ws.stats.damage_passes;
    ++steps;
  }
  const auto& t = cell.ws.times.seconds;
  const double solve = t[static_cast<int>(core::Phase::solve)];
  const double total = cell.ws.times.total();
  const double per_sweep = solve / sweeps;
  st.counters["contacts"] = static_cast<double>(cell.ws.contacts.hot.size() + cell.ws.bonds.hot.size());
  st.counters["bonds"] = static_cast<double>(cell.ws.bonds.hot.size());
  st.counters["candidates"] = static_cast<double>(cell.state.contacts.cand_a.size());
  st.counters["sweeps_per_step"] = sweeps / static_cast<double>(steps);
  st.counters["checks_per_step"] = checks / static_cast<double>(steps);
  st.counters["damage_passes_per_step"] = passes / static_cast<double>(steps);
  st.counters["ns_per_contact_sweep"] =
      1e9 * per_sweep / static_cast<double>(cell.ws.contacts.hot.size() + cell.ws.bonds.hot.size());
  // Projected wall time of the paper's 10 ms run (1e6 steps of 1e-8 s) at this rate.
  st.counters["projected_10ms_run_h"] = 1e6 * total / static_cast<double>(steps) / 3600.0;
  st.counters["rest_in_sweeps"] = (total - solve) / static_cast<double>(steps) / per_sweep;
  st.counters["steps_per_s"] = static_cast<double>(steps) / total;
  if (cell.state.heat.enabled()) {
    st.counters["thermal_substeps_per_thermal_step"] = static_cast<double>(cell.state.heat.substeps) / std::max<std::int64_t>(1, cell.state.heat.thermal_steps);
    st.counters["thermal_bound_s"] = cell.state.heat.dt_bound;
  }
  for (int p = 0; p < static_cast<int>(core::Phase::count); ++p) {
    st.counters[std::string("ms_") + std::string(core::phase_names[p])] = 1e3 * t[p] / static_cast<double>(steps);
  }
}

}  // namespace

// The cost of one iteration of the solve, plain or accelerated (args: 0 none, 1 anderson, 2 nncg; depth), on the paper's
// cell (its laws, theta 0.5), one thread: 40 iterations from the same state with no check before the last
// (tol 0), so that ns per record-iteration compares the accelerator's passes with a plain sweep's cost.
void BM_iteration(benchmark::State& st) {
  const bench::Cell& cell = loaded_cell(-1);
  core::SolverSettings settings = cell.scene.solver;
  settings.acceleration = static_cast<core::Acceleration>(st.range(0));
  settings.depth = static_cast<int>(st.range(1));
  settings.relaxation = 1.0;
  settings.tol = 0.0;
  settings.max_sweeps = static_cast<int>(st.range(2));
  settings.check_every = 1000;
  settings.predict_checks = false;
  std::vector<core::Contact> contacts = cell.ws.contacts.hot;
  std::vector<core::BondContact> bonds = cell.ws.bonds.hot;
  core::SweepPlan plan;
  core::plan_sweeps(contacts, bonds, cell.scene.n_particles, cell.scene.n_bodies(), 1, plan);
  // The free velocities the step's solve started from: its end velocities less its impulses (the solve applies
  // them again as its warm start).
  std::vector<core::SolverBody> free = cell.ws.bodies;
  free.resize(plan.bodies_needed());
  for (std::size_t b = static_cast<std::size_t>(cell.scene.n_bodies()); b < free.size(); ++b) free[b] = {};
  {
    std::vector<core::Contact> minus_c = contacts;
    std::vector<core::BondContact> minus_b = bonds;
    for (auto& c : minus_c) c.R_n = -c.R_n, c.R_t = -c.R_t;
    for (auto& c : minus_b) c.R_n = -c.R_n, c.R_t = -c.R_t;
    core::apply_impulses(std::span<const core::Contact>(minus_c), std::span<core::SolverBody>(free));
    core::apply_impulses(std::span<const core::BondContact>(minus_b), std::span<core::SolverBody>(free));
  }
  std::vector<core::SolverBody> bodies = free;
  core::SolveWork work;
  for (auto _ : st) {
    st.PauseTiming();
    contacts = cell.ws.contacts.hot;
    bonds = cell.ws.bonds.hot;
    bodies = free;
    st.ResumeTiming();
    benchmark::DoNotOptimize(core::nlgs_solve(contacts, bonds, bodies, settings, plan, nullptr, nullptr, &work));
  }
  const double n = static_cast<double>(contacts.size() + bonds.size()) * settings.max_sweeps;
  st.counters["ns_per_record_iteration"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Argument: 10 mu (0: frictionless; 3: mu = 0.3 everywhere), or the paper's laws (CZM bonds, cohesion) with
// bond springs at theta 0.5 (-1) or 1 (-2); BM_step's second argument is 100 x the relaxation omega, its third
// the acceleration (0 none, 1 anderson).
BENCHMARK(BM_nlgs_sweep)->Arg(0)->Arg(3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_bond_sweep)->Arg(100)->Arg(160)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_bond_tapped)->Args({0, 0})->Args({0, 1})->Args({3, 0})->Args({3, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_team_sweep)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_packed_sweep)->Args({-1, 0})->Args({-1, 1})->Args({0, 0})->Args({3, 0})->Args({3, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_packed_check)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_iteration)->ArgsProduct({{0, 1, 2}, {3}, {10, 40}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_step)
    ->ArgsProduct({{0, 3, -1, -2}, {100}, {0, 1}})
    ->ArgsProduct({{0, 3, -1}, {130, 160}, {0}})
    ->ArgsProduct({{-3}, {160}, {0}})
    ->ArgsProduct({{-3}, {100}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(200);

namespace {
// One sweep over the first arg bonds of the paper's cell (omega 1.6): the ns per bond does not depend on how
// many (1000 bonds, 184 kB, fit in L2; 12,000 do not), so the bond kernel is bound by its arithmetic and
// latency, not by memory.
void BM_bond_subset(benchmark::State& st) {
  const bench::Cell& cell = loaded_cell(-1);
  std::vector<core::BondContact> b(cell.ws.bonds.hot.begin(), cell.ws.bonds.hot.begin() + st.range(0));
  time_sweep(st, b, cell.ws.bodies, "bond", [](auto& bonds, auto& bodies) { core::bond_sweep(bonds, bodies, 1.6); });
}
}  // namespace
BENCHMARK(BM_bond_subset)->Arg(1000)->Arg(3000)->Arg(6000)->Arg(12000)->Unit(benchmark::kMicrosecond);

namespace {
// One packed sweep over the first arg blocks of the paper's cell's bonds, plain (arg 1 = 0) or tapped: is the
// kernel bound by its instructions (the same ns at any size) or by memory (faster once it fits in L2)?
void BM_packed_subset(benchmark::State& st) {
  const bench::Cell& cell = loaded_cell(-1);
  Packed p = packed_cell(cell, 1, true, false);
  const std::size_t blocks = std::min<std::size_t>(static_cast<std::size_t>(st.range(0)), p.plan.bond_blocks.size());
  std::span<core::BondLanes> b(p.plan.bond_blocks.data(), blocks);
  std::vector<double> hist(blocks * 4 * 3 * core::lanes, 1e-12);
  std::vector<float> f(blocks * 2 * core::lanes, 0.0f);
  std::array<double, 8> gamma{0.1, 0.05, 0.02};
  core::LaneTap tap;
  tap.hist = hist.data();
  tap.gamma = gamma.data();
  tap.f_prev = f.data();
  tap.depth = 3;
  tap.column = true;
  for (auto _ : st) {
    if (st.range(1) != 0) {
      core::sweep_blocks(b, p.bodies.data(), 1.0, tap);
    } else {
      core::sweep_blocks(b, p.bodies.data(), 1.0);
    }
    benchmark::ClobberMemory();
  }
  per_record(st, static_cast<double>(blocks * core::lanes), "bond");
}
}  // namespace
BENCHMARK(BM_packed_subset)->ArgsProduct({{100, 400, 1600}, {0, 1}})->Unit(benchmark::kMicrosecond);
