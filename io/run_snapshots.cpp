// A run's snapshots, assembled from the scene, the state and the last step's records.
#include "io/run_snapshots.hpp"

#include <cmath>

namespace tribo::io {

SnapshotTaker::SnapshotTaker(const core::Scene& scene, core::DamageMeter& meter, std::filesystem::path dir,
                             bool contacts)
    : writer_(std::move(dir)), meter_(meter), bonds_(!scene.bonds.empty()), contacts_(contacts) {
  const auto n = static_cast<std::size_t>(scene.n_disks());
  vx_.resize(n);
  vy_.resize(n);
  omega_.resize(n);
  kind_.resize(n);
  for (core::Index d = 0; d < scene.n_disks(); ++d) {
    kind_[d] = scene.wall_of[d] == core::sample_group ? first_body : wall_disk;
  }
  if (bonds_) beta_i_.assign(n, std::nan(""));
}

void SnapshotTaker::take(const core::Scene& scene, const core::State& state, const core::Workspace& ws) {
  // Velocity of a wall disk's centre: v_w + omega_w x (x_d - x_w).
  for (core::Index d = 0; d < scene.n_disks(); ++d) {
    const core::Index b = scene.body_of(d);
    const core::BodyVelocity& v = state.v[b];
    double ox = 0.0, oy = 0.0;
    if (b >= scene.n_particles) {
      const double c = std::cos(state.phi[b]), s = std::sin(state.phi[b]);
      ox = c * scene.offset_x[d] - s * scene.offset_y[d];
      oy = s * scene.offset_x[d] + c * scene.offset_y[d];
    }
    vx_[d] = v.vx - v.omega * oy;
    vy_[d] = v.vy + v.omega * ox;
    omega_[d] = v.omega;
  }
  // Damage per particle and the first/third body flag.
  std::vector<SnapshotField> extra;
  if (bonds_) {
    meter_.measure(scene, state);
    const auto beta_i = meter_.beta_i();
    const auto third = meter_.third_body();
    for (core::Index i = 0; i < scene.n_particles; ++i) {
      beta_i_[i] = beta_i[i];
      kind_[i] = third[i] ? third_body : first_body;
    }
    extra.push_back({"beta_i", "-", beta_i_});
  }
  if (state.heat.enabled()) {
    extra.push_back({"T", "K", std::span<const double>(state.heat.T).first(static_cast<std::size_t>(scene.heat.n_disks))});
  }
  SnapshotDisks disks{state.disk_x, state.disk_y, scene.r, vx_, vy_, omega_, kind_};
  if (!contacts_) {
    writer_.write(state.t, state.step, disks, extra);
    return;
  }
  fill_network(scene, state, ws);
  const std::vector<SnapshotField> net_extra = {{"beta", "-", c_beta_}};
  const SnapshotContacts net{c_i_, c_j_, c_Rn_, c_Rt_, c_law_, net_extra, law_codes, scene.period_x};
  writer_.write(state.t, state.step, disks, extra, &net);
}

void SnapshotTaker::fill_network(const core::Scene& scene, const core::State& state, const core::Workspace& ws) {
  c_i_.clear();
  c_j_.clear();
  c_Rn_.clear();
  c_Rt_.clear();
  c_law_.clear();
  c_beta_.clear();
  const core::ContactRecords& cs = ws.contacts;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const core::Contact& c = cs.hot[k];
    const core::Index a = cs.disk_a[k], b = cs.disk_b[k];
    c_i_.push_back(a);
    c_j_.push_back(b);
    c_Rn_.push_back(c.R_n / scene.h);
    c_Rt_.push_back(c.R_t / scene.h);
    c_beta_.push_back(0.0);
    const core::LawKind kind = scene.laws[static_cast<std::size_t>(scene.law_between(a, b))].kind;
    c_law_.push_back(kind == core::LawKind::coulomb ? law_coulomb : law_cohesive);
  }
  // Intact bonds, in bond order; the last step's records (also in bond order) give their forces, none
  // before the first step.
  const core::BondSet& bonds = state.bonds;
  const core::BondRecords& rec = ws.bonds;
  std::size_t q = 0;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (bonds.broken[k]) continue;
    while (q < rec.size() && static_cast<std::size_t>(rec.bond[q]) < k) ++q;
    const bool solved = q < rec.size() && static_cast<std::size_t>(rec.bond[q]) == k;
    c_i_.push_back(scene.bonds.disk_a[k]);
    c_j_.push_back(scene.bonds.disk_b[k]);
    c_Rn_.push_back(solved ? rec.hot[q].R_n / scene.h : 0.0);
    c_Rt_.push_back(solved ? rec.hot[q].R_t / scene.h : 0.0);
    c_beta_.push_back(bonds.beta[k]);
    c_law_.push_back(law_bond);
  }
}

}  // namespace tribo::io
