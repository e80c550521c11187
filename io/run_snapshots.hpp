// A run's snapshots: what a snapshot of the scene holds (disks, kinds, beta_i, T, the contact network),
// assembled from the scene, the state and the last step's records, and written by io::SnapshotWriter.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/measure.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"
#include "core/step.hpp"
#include "io/snapshot.hpp"

namespace tribo::io {

// Kind flag of each disk in snapshots: 0 first body (a sample particle, bonded or never bonded), 1 third
// body (a particle whose bonds are all broken, core::DamageMeter), 2 wall.
enum DiskKind : std::int32_t { first_body = 0, third_body = 1, wall_disk = 2 };

// Law code of each interaction in the snapshots' contact network.
enum LawCode : std::int32_t { law_coulomb = 0, law_cohesive = 1, law_bond = 2 };
inline constexpr const char* law_codes =
    "0 coulomb (docs/model.md 4.1), 1 cohesive (4.2; also czm pairs not bonded or broken), 2 intact czm bond (4.3)";

// Snapshot of every disk: centres, radii, velocities of the disk centres, kind; with bonds, beta_i
// (eq. 18; NaN for wall disks, which have no damage); with heat, T; with `contacts`, the contact network.
class SnapshotTaker {
 public:
  SnapshotTaker(const core::Scene& scene, core::DamageMeter& meter, std::filesystem::path dir, bool contacts);

  // Writes the snapshot of `state` (the contact network from `ws`, the records of the step that led to it).
  void take(const core::Scene& scene, const core::State& state, const core::Workspace& ws);
  std::size_t count() const { return writer_.count(); }
  const std::vector<SnapshotWriter::Entry>& entries() const { return writer_.entries(); }
  void resume(std::vector<SnapshotWriter::Entry> entries) { writer_.resume(std::move(entries)); }

 private:
  // The contact network of the last step: the contacts of the local problem (pairs within the alert
  // distance, bonded pairs excluded while intact) and every intact bond (whatever its opening), with their
  // mean forces over the step (impulse / h; 0 before the first step), their beta (intact bond: its beta;
  // broken bond or never bonded: 0) and law code (law_codes).
  void fill_network(const core::Scene& scene, const core::State& state, const core::Workspace& ws);

  SnapshotWriter writer_;
  core::DamageMeter& meter_;
  bool bonds_, contacts_;
  std::vector<double> vx_, vy_, omega_, beta_i_;
  std::vector<std::int32_t> kind_;
  std::vector<std::int32_t> c_i_, c_j_, c_law_;
  std::vector<double> c_Rn_, c_Rt_, c_beta_;
};

}  // namespace tribo::io
