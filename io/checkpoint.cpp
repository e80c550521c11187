// Checkpoints: write, find, restore (layout in checkpoint.hpp's comments, docs in docs/running.md).
#include "io/checkpoint.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <string_view>
#include <vector>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/hash.hpp"

namespace tribo::io {

namespace {

// The prepared sample's walls in a checkpoint (prepared/<name>), lower then upper.
constexpr const char* prepared_wall_groups[2] = {"wall_lower", "wall_upper"};

// A group's scalar attributes: one table that writing and reading share, so that the two cannot drift apart.
template <class S>
struct Scalar {
  const char* name;
  double S::*real = nullptr;
  std::int64_t S::*integer = nullptr;
};

template <class S, std::size_t N>
void write_scalars(h5::Group& g, const S& s, const std::array<Scalar<S>, N>& fields) {
  for (const Scalar<S>& f : fields) {
    if (f.real != nullptr) {
      g.set_attr(f.name, s.*f.real);
    } else {
      g.set_attr(f.name, s.*f.integer);
    }
  }
}

template <class S, std::size_t N>
void read_scalars(const h5::Group& g, S& s, const std::array<Scalar<S>, N>& fields) {
  for (const Scalar<S>& f : fields) {
    if (f.real != nullptr) {
      s.*f.real = g.attr_double(f.name);
    } else {
      s.*f.integer = g.attr_int64(f.name);
    }
  }
}

using core::EnergyBudget;
using core::ThermalState;
constexpr std::array<Scalar<EnergyBudget>, 5> energy_scalars{{
    {"W_walls", &EnergyBudget::W_walls},
    {"W_gravity", &EnergyBudget::W_gravity},
    {"D_contact", &EnergyBudget::D_contact},
    {"E_kin0", &EnergyBudget::E_kin0},
    {"E_stored0", &EnergyBudget::E_stored0},
}};
constexpr std::array<Scalar<ThermalState>, 6> heat_scalars{{
    {"Q_gen", &ThermalState::Q_gen},
    {"Q_out", &ThermalState::Q_out},
    {"E_internal0", &ThermalState::E_internal0},
    {"dt_bound", &ThermalState::dt_bound},
    {"thermal_steps", nullptr, &ThermalState::thermal_steps},
    {"substeps", nullptr, &ThermalState::substeps},
}};
constexpr std::array<Scalar<RunProgress>, 8> progress_scalars{{
    {"series_rows", nullptr, &RunProgress::series_rows},
    {"series_bytes", nullptr, &RunProgress::series_bytes},
    {"last_series", nullptr, &RunProgress::last_series},
    {"last_snap", nullptr, &RunProgress::last_snap},
    {"sweeps_total", nullptr, &RunProgress::sweeps_total},
    {"max_sweeps", nullptr, &RunProgress::max_sweeps},
    {"capped_steps", nullptr, &RunProgress::capped_steps},
    {"wall_s", &RunProgress::wall_s},
}};

constexpr const char* format_name = "tribosim checkpoint";

std::vector<std::int32_t> as_int32(std::span<const std::uint8_t> v) { return {v.begin(), v.end()}; }

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A dataset read back with the size it must have.
std::vector<double> doubles(const h5::Group& g, const std::string& key, std::size_t n) {
  std::vector<double> v = g.open_dataset(key).read_doubles();
  if (v.size() != n) {
    throw std::runtime_error("checkpoint " + g.name() + "/" + key + ": " + std::to_string(v.size()) +
                             " values, the scene has " + std::to_string(n) + ": not this deck's checkpoint");
  }
  return v;
}
std::vector<std::int32_t> ints(const h5::Group& g, const std::string& key, std::size_t n) {
  std::vector<std::int32_t> v = g.open_dataset(key).read_int32();
  if (n != static_cast<std::size_t>(-1) && v.size() != n) {
    throw std::runtime_error("checkpoint " + g.name() + "/" + key + ": " + std::to_string(v.size()) +
                             " values, the scene has " + std::to_string(n) + ": not this deck's checkpoint");
  }
  return v;
}
constexpr std::size_t any_size = static_cast<std::size_t>(-1);

// The deck identity's hash (its seed, one digit short of FNV's offset basis, is kept: it is in every
// checkpoint written so far).
std::uint64_t deck_hash(const std::string& text) { return io::fnv1a(1469598103934665603ULL, text.data(), text.size()); }

// The seal (format version 3): the first seal_block bytes of the file are HDF5's user block, which holds
// seal_tag, then the FNV-1a hash (16 hex digits) of every byte after the block, then a newline. Every byte
// of the data, attributes and HDF5's own metadata is so covered: a damaged checkpoint is found before it
// is read, and the one before is used instead.
constexpr std::size_t seal_block = 512;
constexpr std::string_view seal_tag = "tribosim checkpoint seal fnv1a64 ";

std::uint64_t hash_after_seal(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(seal_block));
  std::uint64_t h = io::fnv_offset;
  std::vector<char> block(1 << 16);
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    h = io::fnv1a(h, block.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error("cannot read " + path.string());
  return h;
}

void seal(const std::filesystem::path& path) {
  const std::string text = std::string(seal_tag) + hex16(hash_after_seal(path)) + "\n";
  std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(0);
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  f.close();
  if (!f) throw std::runtime_error("cannot seal " + path.string());
}

// Whether `path` carries a seal; throws when the seal does not match the bytes.
bool check_seal(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(seal_tag.size() + 17, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (!in || head.compare(0, seal_tag.size(), seal_tag) != 0) return false;
  const std::string want = head.substr(seal_tag.size(), 16), got = hex16(hash_after_seal(path));
  if (want != got) {
    throw std::runtime_error(path.string() + " is damaged: its seal says " + want + ", its bytes hash to " + got);
  }
  return true;
}

}  // namespace

DeckIdentity deck_identity(const RunConfig& config) {
  DeckIdentity id;
  for (const auto& e : config.resolved) {
    const std::string& p = e.path;
    if (p == "time.duration" || p == "time.steps" || p.rfind("output.", 0) == 0 || p.rfind("limits.", 0) == 0) continue;
    // A disk file counts by its disks (below), not by how its path is spelt.
    if (std::any_of(config.file_hashes.begin(), config.file_hashes.end(), [&](const auto& f) { return f.first == p; })) {
      continue;
    }
    id.text += p + " = " + e.value_si + (e.unit_si.empty() ? "" : " " + e.unit_si) + "\n";
  }
  // The disks the deck's files gave (a file edited between two segments is another deck, whatever its name).
  for (const auto& [key, h] : config.file_hashes) id.text += key + " disks = " + hex16(h) + "\n";
  id.hash = deck_hash(id.text);
  return id;
}

void write_checkpoint(const std::filesystem::path& dir, const core::State& state, const CheckpointInfo& info) {
  const std::filesystem::path path = dir / "checkpoint.h5", prev = dir / "checkpoint.prev.h5";
  const std::filesystem::path tmp_final = dir / "checkpoint.h5.new";
  // Write the new one beside the current, then: current -> prev, new -> current (each a rename).
  replace_file_atomic(tmp_final, [&](const std::filesystem::path& tmp) {
    h5::File f = h5::File::create(tmp, seal_block);
    f.set_attr("format", std::string_view(format_name));
    f.set_attr("format_version", checkpoint_format_version);
    f.set_attr("version", info.version);
    f.set_attr("deck_hash", std::to_string(info.deck.hash));
    f.set_attr("deck", info.deck.text);
    f.set_attr("t", state.t);
    f.set_attr("step", state.step);

    h5::Group b = f.create_group("bodies");
    std::vector<double> vx, vy, om;
    for (const auto& v : state.v) {
      vx.push_back(v.vx);
      vy.push_back(v.vy);
      om.push_back(v.omega);
    }
    b.write("x", state.x);
    b.write("y", state.y);
    b.write("phi", state.phi);
    b.write("vx", vx);
    b.write("vy", vy);
    b.write("omega", om);
    b.write("disk_x", state.disk_x);
    b.write("disk_y", state.disk_y);

    h5::Group e = f.create_group("energy");
    write_scalars(e, state.energy, energy_scalars);

    // The Verlet list as it stands (its order is the sweep order: a rebuilt list would differ bitwise).
    const core::ContactSet& cs = state.contacts;
    h5::Group c = f.create_group("contacts");
    c.set_attr("valid", static_cast<std::int64_t>(cs.valid ? 1 : 0));
    c.write("cand_a", std::span<const std::int32_t>(cs.cand_a));
    c.write("cand_b", std::span<const std::int32_t>(cs.cand_b));
    c.write("cand_R_n", cs.cand_R_n);
    c.write("cand_R_t", cs.cand_R_t);
    c.write("cand_bond", std::span<const std::int32_t>(cs.cand_bond));
    c.write("ref_x", cs.ref_x);
    c.write("ref_y", cs.ref_y);

    if (!state.bonds.empty()) {
      const core::BondSet& bs = state.bonds;
      h5::Group g = f.create_group("bonds");
      g.write("disk_a", std::span<const std::int32_t>(bs.disk_a));
      g.write("disk_b", std::span<const std::int32_t>(bs.disk_b));
      g.write("beta", bs.beta);
      g.write("u_t", bs.u_t);
      g.write("open_n", bs.open_n);
      g.write("open_t", bs.open_t);
      g.write("broken", std::span<const std::int32_t>(as_int32(bs.broken)));
      g.write("R_n", bs.R_n);  // the warm start
      g.write("R_t", bs.R_t);
      g.set_attr("n_broken", static_cast<std::int64_t>(bs.n_broken));
      g.set_attr("damage_dissipated", bs.damage_dissipated);
      g.set_attr("regap_energy", bs.regap_energy);
      g.set_attr("theta_dissipated", bs.theta_dissipated);
    }
    if (state.heat.enabled()) {
      const core::ThermalState& th = state.heat;
      h5::Group g = f.create_group("heat");
      g.write("T", th.T);
      g.write("pending", th.pending);
      g.set_attr("since", static_cast<std::int64_t>(th.since));
      write_scalars(g, th, heat_scalars);
    }
    if (info.prepared) {
      h5::Group g = f.create_group("prepared");
      g.write("x", info.prepared->particles.x);
      g.write("y", info.prepared->particles.y);
      g.write("r", info.prepared->particles.r);
      g.set_attr("width", info.prepared->width);
      g.set_attr("height", info.prepared->height);
      for (std::size_t w = 0; w < 2; ++w) {
        const core::DiskSet& d = info.prepared->walls[w];
        if (d.size() == 0) continue;
        h5::Group gw = g.create_group(prepared_wall_groups[w]);
        gw.write("x", d.x);
        gw.write("y", d.y);
        gw.write("r", d.r);
      }
    }

    const RunProgress& p = info.progress;
    h5::Group g = f.create_group("progress");
    write_scalars(g, p, progress_scalars);
    g.set_attr("run_id", p.run_id);
    g.set_attr("series_hash", std::to_string(p.series_hash));
    g.set_attr("segments", joined(p.segments));
    std::vector<double> snap_t;
    std::vector<std::string> snap_lines;
    for (const auto& s : p.snapshots) {
      snap_t.push_back(s.t);
      std::string line = std::to_string(s.n);
      for (const auto& [name, is_int] : s.fields) line += " " + name + (is_int ? ":i" : ":d");
      // (the contact lines in the index: "| M field:type ...")
      if (s.contacts) {
        line += " | " + std::to_string(s.m);
        for (const auto& [name, is_int] : s.contact_fields) line += " " + name + (is_int ? ":i" : ":d");
      }
      snap_lines.push_back(line);
    }
    g.write("snapshot_t", snap_t);
    g.set_attr("snapshot_fields", joined(snap_lines));
    f.close();
    seal(tmp);
  });
  std::error_code ec;
  if (std::filesystem::exists(path)) {
    std::filesystem::rename(path, prev, ec);
    if (ec) throw std::runtime_error("cannot rename " + path.string() + " to " + prev.string() + ": " + ec.message());
  }
  std::filesystem::rename(tmp_final, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp_final.string() + " to " + path.string() + ": " + ec.message());
}

namespace {

LoadedCheckpoint read_info(const std::filesystem::path& path) {
  const bool sealed = check_seal(path);  // (before HDF5 reads a byte of it)
  const h5::File f = h5::File::open_read(path);
  if (!f.has_attr("format") || f.attr_string("format") != format_name)
    throw std::runtime_error(path.string() + " is not a tribosim checkpoint");
  const std::int64_t version = f.attr_int64("format_version");
  if (version != checkpoint_format_version && version != 2) {
    throw std::runtime_error(path.string() + " is a checkpoint of format version " + std::to_string(version) +
                             " (tribosim " + f.attr_string("version") + "); this tribosim reads version " +
                             std::to_string(checkpoint_format_version));
  }
  if (version >= 3 && !sealed) throw std::runtime_error(path.string() + " is damaged: its seal is missing");
  LoadedCheckpoint c;
  c.path = path;
  c.step = f.attr_int64("step");
  c.info.version = f.attr_string("version");
  c.info.deck.hash = std::stoull(f.attr_string("deck_hash"));
  c.info.deck.text = f.attr_string("deck");
  if (f.has("prepared")) {
    const h5::Group g = f.open_group("prepared");
    core::PreparedSample s;
    s.particles.x = g.open_dataset("x").read_doubles();
    s.particles.y = g.open_dataset("y").read_doubles();
    s.particles.r = g.open_dataset("r").read_doubles();
    s.width = g.attr_double("width");
    s.height = g.attr_double("height");
    for (std::size_t w = 0; w < 2; ++w) {
      if (!g.has(prepared_wall_groups[w])) continue;
      const h5::Group gw = g.open_group(prepared_wall_groups[w]);
      core::DiskSet& d = s.walls[w];
      d.x = gw.open_dataset("x").read_doubles();
      d.y = gw.open_dataset("y").read_doubles();
      d.r = gw.open_dataset("r").read_doubles();
      if (d.x.size() != d.r.size() || d.y.size() != d.r.size()) {
        throw std::runtime_error(path.string() + ": prepared/" + prepared_wall_groups[w] + ": x, y, r differ in length");
      }
    }
    c.info.prepared = std::move(s);
  }
  const h5::Group g = f.open_group("progress");
  RunProgress& p = c.info.progress;
  read_scalars(g, p, progress_scalars);
  // (a checkpoint of an earlier build has neither: its series prefix is then checked by length only)
  if (g.has_attr("run_id")) p.run_id = g.attr_string("run_id");
  if (g.has_attr("series_hash")) {
    const std::string h = g.attr_string("series_hash");
    try {
      std::size_t used = 0;
      p.series_hash = std::stoull(h, &used);
      if (used != h.size()) throw std::invalid_argument(h);
    } catch (const std::exception&) {
      throw std::runtime_error(path.string() + ": progress/series_hash is not a number");
    }
  }
  p.segments = split_lines(g.attr_string("segments"));
  const std::vector<double> snap_t = g.open_dataset("snapshot_t").read_doubles();
  const std::vector<std::string> snap_lines = split_lines(g.attr_string("snapshot_fields"));
  if (snap_lines.size() != snap_t.size()) throw std::runtime_error(path.string() + ": inconsistent snapshot list");
  for (std::size_t k = 0; k < snap_t.size(); ++k) {
    std::istringstream in(snap_lines[k]);
    SnapshotWriter::Entry e;
    e.t = snap_t[k];
    in >> e.n;
    auto* fields = &e.fields;
    for (std::string field; in >> field;) {
      if (field == "|") {
        e.contacts = true;
        in >> e.m;
        fields = &e.contact_fields;
        continue;
      }
      if (field.size() < 3) throw std::runtime_error(path.string() + ": progress/snapshot_fields: '" + field + "'");
      fields->emplace_back(field.substr(0, field.size() - 2), field.back() == 'i');
    }
    p.snapshots.push_back(std::move(e));
  }
  return c;
}

}  // namespace

LoadedCheckpoint read_checkpoint(const std::filesystem::path& path) {
  // (a FIFO or a device would hang or flood the reader; a link is not a checkpoint this run wrote)
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::symlink_status(path, ec);
  if (ec || !std::filesystem::exists(st)) throw std::runtime_error(path.string() + ": no such file");
  if (!std::filesystem::is_regular_file(st)) throw std::runtime_error(path.string() + " is not a regular file");
  return read_info(path);
}

std::optional<LoadedCheckpoint> find_checkpoint(const std::filesystem::path& dir) {
  std::string first_error;
  for (const char* name : {"checkpoint.h5", "checkpoint.prev.h5"}) {
    const std::filesystem::path path = dir / name;
    std::error_code ec;
    if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec)) || ec) continue;
    try {
      LoadedCheckpoint c = read_checkpoint(path);
      c.skipped = first_error;
      return c;
    } catch (const std::exception& e) {
      // A version mismatch is an answer, not damage: say so. A damaged file: try the one before.
      if (std::string(e.what()).find("format version") != std::string::npos) throw;
      if (first_error.empty()) first_error = e.what();
    }
  }
  if (!first_error.empty()) throw std::runtime_error("no readable checkpoint: " + first_error);
  return std::nullopt;
}

void restore_state(const std::filesystem::path& checkpoint, const core::Scene& scene, core::State& state) {
  const h5::File f = h5::File::open_read(checkpoint);
  state.t = f.attr_double("t");
  state.step = f.attr_int64("step");
  const auto nb = static_cast<std::size_t>(scene.n_bodies()), nd = static_cast<std::size_t>(scene.n_disks());
  const h5::Group b = f.open_group("bodies");
  state.x = doubles(b, "x", nb);
  state.y = doubles(b, "y", nb);
  state.phi = doubles(b, "phi", nb);
  const std::vector<double> vx = doubles(b, "vx", nb), vy = doubles(b, "vy", nb), om = doubles(b, "omega", nb);
  for (std::size_t k = 0; k < nb; ++k) state.v[k] = core::BodyVelocity{vx[k], vy[k], om[k]};
  state.disk_x = doubles(b, "disk_x", nd);
  state.disk_y = doubles(b, "disk_y", nd);

  const h5::Group e = f.open_group("energy");
  read_scalars(e, state.energy, energy_scalars);

  core::ContactSet& cs = state.contacts;
  const h5::Group c = f.open_group("contacts");
  cs.valid = c.attr_int64("valid") != 0;
  cs.cand_a = ints(c, "cand_a", any_size);
  const std::size_t nc = cs.cand_a.size();
  cs.cand_b = ints(c, "cand_b", nc);
  cs.cand_R_n = doubles(c, "cand_R_n", nc);
  cs.cand_R_t = doubles(c, "cand_R_t", nc);
  cs.cand_bond = ints(c, "cand_bond", state.bonds.empty() ? 0 : nc);
  // Indices, range-checked (a damaged or crafted file must not index past the bodies or the bonds).
  for (std::size_t k = 0; k < nc; ++k) {
    if (cs.cand_a[k] < 0 || cs.cand_b[k] <= cs.cand_a[k] || static_cast<std::size_t>(cs.cand_b[k]) >= nd)
      throw std::runtime_error(checkpoint.string() + ": contacts/cand_a, cand_b[" + std::to_string(k) +
                               "] is not a pair of this scene's disks: not a checkpoint of this run");
    if (!cs.cand_bond.empty() && (cs.cand_bond[k] < -1 || cs.cand_bond[k] >= static_cast<core::Index>(state.bonds.size())))
      throw std::runtime_error(checkpoint.string() + ": contacts/cand_bond[" + std::to_string(k) +
                               "] is not a bond of this scene: not a checkpoint of this run");
  }
  cs.ref_x = doubles(c, "ref_x", cs.valid ? nd : 0);
  cs.ref_y = doubles(c, "ref_y", cs.valid ? nd : 0);

  if (f.has("bonds") != !state.bonds.empty())
    throw std::runtime_error(checkpoint.string() + ": bonds differ from the deck's: not this deck's checkpoint");
  if (!state.bonds.empty()) {
    core::BondSet& bs = state.bonds;
    const h5::Group g = f.open_group("bonds");
    const std::size_t n = bs.size();
    if (ints(g, "disk_a", n) != bs.disk_a || ints(g, "disk_b", n) != bs.disk_b)
      throw std::runtime_error(checkpoint.string() + ": its bonds join other disks: not this deck's checkpoint");
    bs.beta = doubles(g, "beta", n);
    bs.u_t = doubles(g, "u_t", n);
    bs.open_n = doubles(g, "open_n", n);
    bs.open_t = doubles(g, "open_t", n);
    const std::vector<std::int32_t> broken = ints(g, "broken", n);
    bs.broken.assign(broken.begin(), broken.end());
    bs.R_n = doubles(g, "R_n", n);
    bs.R_t = doubles(g, "R_t", n);
    bs.n_broken = static_cast<core::Index>(g.attr_int64("n_broken"));
    bs.damage_dissipated = g.attr_double("damage_dissipated");
    bs.regap_energy = g.attr_double("regap_energy");
    bs.theta_dissipated = g.attr_double("theta_dissipated");
  }
  if (f.has("heat") != state.heat.enabled())
    throw std::runtime_error(checkpoint.string() + ": heat differs from the deck's: not this deck's checkpoint");
  if (state.heat.enabled()) {
    core::ThermalState& th = state.heat;
    const h5::Group g = f.open_group("heat");
    th.T = doubles(g, "T", th.T.size());
    th.pending = doubles(g, "pending", th.pending.size());
    th.since = static_cast<int>(g.attr_int64("since"));
    read_scalars(g, th, heat_scalars);
  }
}

}  // namespace tribo::io
