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
#include <type_traits>
#include <span>

#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/hash.hpp"

namespace tribo::io {

namespace {

// The prepared sample's walls in a checkpoint (prepared/<name>), lower then upper.
constexpr const char* prepared_wall_groups[2] = {"wall_lower", "wall_upper"};

// The persistent fields of the state, each described once, in tables that writing and reading share (so
// that the two cannot drift apart; tests/io/test_checkpoint.cpp holds the round trip to every field of
// core::State): every field of the state but a cache key (ContactSet::generation). What t = 0 fixes (the
// bonds' pairs and surfaces, the heat network) is the scene's, rebuilt from the deck by core::assemble.

// A scalar attribute of the group of S's fields: a double, an int64 or an int member.
template <class S>
struct Scalar {
  const char* name;
  double S::*real = nullptr;
  std::int64_t S::*integer = nullptr;
  int S::*small = nullptr;  // (an Index or an int, stored as int64)
};

template <class S, std::size_t N>
void write_scalars(h5::Group& g, const S& s, const std::array<Scalar<S>, N>& fields) {
  for (const Scalar<S>& f : fields) {
    if (f.real != nullptr) {
      g.set_attr(f.name, s.*f.real);
    } else if (f.integer != nullptr) {
      g.set_attr(f.name, s.*f.integer);
    } else {
      g.set_attr(f.name, static_cast<std::int64_t>(s.*f.small));
    }
  }
}

template <class S, std::size_t N>
void read_scalars(const h5::Group& g, S& s, const std::array<Scalar<S>, N>& fields) {
  for (const Scalar<S>& f : fields) {
    if (f.real != nullptr) {
      s.*f.real = g.attr_double(f.name);
    } else if (f.integer != nullptr) {
      s.*f.integer = g.attr_int64(f.name);
    } else {
      s.*f.small = static_cast<int>(g.attr_int64(f.name));
    }
  }
}

// How many values an array of the state has in its scene.
enum class Extent {
  bodies,      // particles then walls
  disks,       // every disk
  candidates,  // the Verlet list's pairs: as many as the checkpoint's cand_a (read first)
  cand_bonds,  // a candidate's bond: the candidates when the scene has bonds, else none
  cand_heat,   // a candidate's heat deficit: the candidates when the scene has heat, else none
  bond_heat,   // a bond's heat deficit: the bonds when the scene has heat, else none
  list_disks,  // the list's reference centres: the disks when the list is valid, else none
  bonds,
  nodes,       // thermal nodes
};
struct Extents {
  std::size_t bodies = 0, disks = 0, candidates = static_cast<std::size_t>(-1), cand_bonds = 0, cand_heat = 0,
              list_disks = 0, bonds = 0, bond_heat = 0, nodes = 0;
  std::size_t& of(Extent e) {
    switch (e) {
      case Extent::bodies: return bodies;
      case Extent::disks: return disks;
      case Extent::candidates: return candidates;
      case Extent::cand_bonds: return cand_bonds;
      case Extent::cand_heat: return cand_heat;
      case Extent::bond_heat: return bond_heat;
      case Extent::list_disks: return list_disks;
      case Extent::bonds: return bonds;
      case Extent::nodes: break;
    }
    return nodes;
  }
};

// An array (dataset) of the group of S's fields: a double, Index or flag (stored as int32) vector member, or a
// component of the bodies' velocities (S = State).
template <class S>
struct Array {
  const char* name;
  Extent extent;
  std::vector<double> S::*real = nullptr;
  std::vector<core::Index> S::*index = nullptr;
  std::vector<std::uint8_t> S::*flag = nullptr;
  double core::BodyVelocity::*velocity = nullptr;
};

template <class S>
void write_arrays(h5::Group& g, const S& s, std::type_identity_t<std::span<const Array<S>>> arrays) {
  for (const Array<S>& a : arrays) {
    if (a.real != nullptr) {
      g.write(a.name, s.*a.real);
    } else if (a.index != nullptr) {
      g.write(a.name, std::span<const std::int32_t>(s.*a.index));
    } else if (a.flag != nullptr) {
      const std::vector<std::int32_t> wide((s.*a.flag).begin(), (s.*a.flag).end());
      g.write(a.name, std::span<const std::int32_t>(wide));
    } else if constexpr (std::is_same_v<S, core::State>) {
      std::vector<double> component;
      component.reserve(s.v.size());
      for (const core::BodyVelocity& v : s.v) component.push_back(v.*a.velocity);
      g.write(a.name, component);
    }
  }
}

std::vector<double> doubles(const h5::Group& g, const std::string& key, std::size_t n);
std::vector<std::int32_t> ints(const h5::Group& g, const std::string& key, std::size_t n);

// Reads the arrays into `s`, each of the size its extent gives (the candidates': the first read's).
template <class S>
void read_arrays(const h5::Group& g, S& s, std::type_identity_t<std::span<const Array<S>>> arrays, Extents& n) {
  for (const Array<S>& a : arrays) {
    std::size_t& size = n.of(a.extent);
    if (a.real != nullptr || a.velocity != nullptr) {
      std::vector<double> v = doubles(g, a.name, size);
      if (a.real != nullptr) {
        s.*a.real = std::move(v);
      } else if constexpr (std::is_same_v<S, core::State>) {
        for (std::size_t k = 0; k < v.size(); ++k) s.v[k].*a.velocity = v[k];
      }
    } else {
      std::vector<std::int32_t> v = ints(g, a.name, size);
      size = v.size();  // (the candidates: as many as the file has)
      if (a.index != nullptr) {
        s.*a.index = std::move(v);
      } else {
        (s.*a.flag).assign(v.begin(), v.end());
      }
    }
  }
}

using core::BodyVelocity;
using core::BondSet;
using core::ContactSet;
using core::EnergyBudget;
using core::State;
using core::ThermalState;
constexpr std::array<Array<State>, 8> body_arrays{{
    {"x", Extent::bodies, &State::x},
    {"y", Extent::bodies, &State::y},
    {"phi", Extent::bodies, &State::phi},
    {"vx", Extent::bodies, nullptr, nullptr, nullptr, &BodyVelocity::vx},
    {"vy", Extent::bodies, nullptr, nullptr, nullptr, &BodyVelocity::vy},
    {"omega", Extent::bodies, nullptr, nullptr, nullptr, &BodyVelocity::omega},
    {"disk_x", Extent::disks, &State::disk_x},
    {"disk_y", Extent::disks, &State::disk_y},
}};
// The Verlet list as it stands (its order is the sweep order: a rebuilt list would differ bitwise); `valid`
// is the group's attribute, read first (it gives the reference centres' extent).
constexpr std::array<Array<ContactSet>, 8> contact_arrays{{
    {"cand_a", Extent::candidates, nullptr, &ContactSet::cand_a},
    {"cand_b", Extent::candidates, nullptr, &ContactSet::cand_b},
    {"cand_R_n", Extent::candidates, &ContactSet::cand_R_n},
    {"cand_R_t", Extent::candidates, &ContactSet::cand_R_t},
    {"cand_bond", Extent::cand_bonds, nullptr, &ContactSet::cand_bond},
    {"cand_deficit", Extent::cand_heat, &ContactSet::cand_deficit},
    {"ref_x", Extent::list_disks, &ContactSet::ref_x},
    {"ref_y", Extent::list_disks, &ContactSet::ref_y},
}};
// The bonds' pairs: the scene's (core::assemble bonds the deck's sample at t = 0), written so that a restart
// checks them against the deck's (their law, surface, gap and keys are the scene's too).
constexpr std::array<Array<core::BondTopology>, 2> bond_pairs{{
    {"disk_a", Extent::bonds, nullptr, &core::BondTopology::disk_a},
    {"disk_b", Extent::bonds, nullptr, &core::BondTopology::disk_b},
}};
// The bonds' evolving part.
constexpr std::array<Array<BondSet>, 8> bond_arrays{{
    {"beta", Extent::bonds, &BondSet::beta},
    {"u_t", Extent::bonds, &BondSet::u_t},
    {"open_n", Extent::bonds, &BondSet::open_n},
    {"open_t", Extent::bonds, &BondSet::open_t},
    {"broken", Extent::bonds, nullptr, nullptr, &BondSet::broken},
    {"R_n", Extent::bonds, &BondSet::R_n},  // the warm start
    {"R_t", Extent::bonds, &BondSet::R_t},
    {"deficit", Extent::bond_heat, &BondSet::deficit},
}};
constexpr std::array<Scalar<BondSet>, 4> bond_scalars{{
    {"n_broken", nullptr, nullptr, &BondSet::n_broken},
    {"damage_dissipated", &BondSet::damage_dissipated},
    {"regap_energy", &BondSet::regap_energy},
    {"theta_dissipated", &BondSet::theta_dissipated},
}};
constexpr std::array<Array<ThermalState>, 2> heat_arrays{{
    {"T", Extent::nodes, &ThermalState::T},
    {"pending", Extent::nodes, &ThermalState::pending},
}};
constexpr std::array<Scalar<EnergyBudget>, 6> energy_scalars{{
    {"W_walls", &EnergyBudget::W_walls},
    {"W_gravity", &EnergyBudget::W_gravity},
    {"D_contact", &EnergyBudget::D_contact},
    {"E_coh", &EnergyBudget::E_coh},
    {"E_kin0", &EnergyBudget::E_kin0},
    {"E_stored0", &EnergyBudget::E_stored0},
}};
constexpr std::array<Scalar<ThermalState>, 8> heat_scalars{{
    {"since", nullptr, nullptr, &ThermalState::since},
    {"Q_gen", &ThermalState::Q_gen},
    {"Q_out", &ThermalState::Q_out},
    {"deficit_lost", &ThermalState::deficit_lost},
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

// progress/preparation: the run's PreparationSummary (its two flags as 0/1 besides).
constexpr std::array<Scalar<PreparationSummary>, 13> preparation_scalars{{
    {"steps", nullptr, &PreparationSummary::steps},
    {"t_end", &PreparationSummary::t_end},
    {"h", &PreparationSummary::h},
    {"E_kin", &PreparationSummary::E_kin},
    {"E_ref", &PreparationSummary::E_ref},
    {"rest_fraction", &PreparationSummary::rest_fraction},
    {"height_before", &PreparationSummary::height_before},
    {"height_after", &PreparationSummary::height_after},
    {"mean_sweeps", &PreparationSummary::mean_sweeps},
    {"capped_steps", nullptr, &PreparationSummary::capped_steps},
    {"wall_s", &PreparationSummary::wall_s},
    {"glued_lower", nullptr, &PreparationSummary::glued_lower},
    {"glued_upper", nullptr, &PreparationSummary::glued_upper},
}};

constexpr const char* format_name = "tribosim checkpoint";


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

void write_checkpoint(const std::filesystem::path& dir, const core::Scene& scene, const core::State& state,
                      const CheckpointInfo& info) {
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
    write_arrays(b, state, body_arrays);
    h5::Group e = f.create_group("energy");
    write_scalars(e, state.energy, energy_scalars);
    h5::Group c = f.create_group("contacts");
    c.set_attr("valid", static_cast<std::int64_t>(state.contacts.valid ? 1 : 0));
    write_arrays(c, state.contacts, contact_arrays);
    if (!state.bonds.empty()) {
      h5::Group g = f.create_group("bonds");
      write_arrays(g, scene.bonds, bond_pairs);
      write_arrays(g, state.bonds, bond_arrays);
      write_scalars(g, state.bonds, bond_scalars);
    }
    if (state.heat.enabled()) {
      h5::Group g = f.create_group("heat");
      write_arrays(g, state.heat, heat_arrays);
      write_scalars(g, state.heat, heat_scalars);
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
    if (p.preparation) {
      h5::Group gp = g.create_group("preparation");
      write_scalars(gp, *p.preparation, preparation_scalars);
      gp.set_attr("done", std::int64_t{p.preparation->done ? 1 : 0});
      gp.set_attr("at_rest", std::int64_t{p.preparation->at_rest ? 1 : 0});
    }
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
  if (version != checkpoint_format_version) {
    throw std::runtime_error(path.string() + " is a checkpoint of format version " + std::to_string(version) +
                             " (tribosim " + f.attr_string("version") + "); this tribosim reads version " +
                             std::to_string(checkpoint_format_version));
  }
  if (!sealed) throw std::runtime_error(path.string() + " is damaged: its seal is missing");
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
  if (g.has("preparation")) {
    const h5::Group gp = g.open_group("preparation");
    PreparationSummary prep;
    read_scalars(gp, prep, preparation_scalars);
    prep.done = gp.attr_int64("done") != 0;
    prep.at_rest = gp.attr_int64("at_rest") != 0;
    p.preparation = prep;
  }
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
  if (f.has("bonds") != !state.bonds.empty())
    throw std::runtime_error(checkpoint.string() + ": bonds differ from the deck's: not this deck's checkpoint");
  if (f.has("heat") != state.heat.enabled())
    throw std::runtime_error(checkpoint.string() + ": heat differs from the deck's: not this deck's checkpoint");
  const std::string file = checkpoint.string();
  const h5::Group c = f.open_group("contacts");
  const bool valid = c.attr_int64("valid") != 0;
  Extents n;
  n.bodies = nb;
  n.disks = nd;
  n.list_disks = valid ? nd : 0;
  n.bonds = state.bonds.size();
  n.bond_heat = state.heat.enabled() ? n.bonds : 0;
  n.nodes = state.heat.T.size();
  read_arrays(f.open_group("bodies"), state, body_arrays, n);
  read_scalars(f.open_group("energy"), state.energy, energy_scalars);
  core::ContactSet& cs = state.contacts;
  cs.valid = valid;
  // (the candidates' bonds are there when the scene has bonds: cand_a's size, known once it is read)
  Extents m = n;
  const std::span<const Array<ContactSet>> list(contact_arrays);
  read_arrays(c, cs, list.first(4), m);
  m.cand_bonds = state.bonds.empty() ? 0 : m.candidates;
  m.cand_heat = state.heat.enabled() ? m.candidates : 0;
  read_arrays(c, cs, list.last(4), m);
  // Indices, range-checked (a damaged or crafted file must not index past the bodies or the bonds).
  const std::size_t nc = cs.cand_a.size();
  for (std::size_t k = 0; k < nc; ++k) {
    if (cs.cand_a[k] < 0 || cs.cand_b[k] <= cs.cand_a[k] || static_cast<std::size_t>(cs.cand_b[k]) >= nd)
      throw std::runtime_error(file + ": contacts/cand_a, cand_b[" + std::to_string(k) +
                               "] is not a pair of this scene's disks: not a checkpoint of this run");
    if (!cs.cand_bond.empty() && (cs.cand_bond[k] < -1 || cs.cand_bond[k] >= static_cast<core::Index>(state.bonds.size())))
      throw std::runtime_error(file + ": contacts/cand_bond[" + std::to_string(k) +
                               "] is not a bond of this scene: not a checkpoint of this run");
  }
  if (!state.bonds.empty()) {
    const h5::Group g = f.open_group("bonds");
    core::BondTopology pairs;
    read_arrays(g, pairs, bond_pairs, n);
    if (pairs.disk_a != scene.bonds.disk_a || pairs.disk_b != scene.bonds.disk_b)
      throw std::runtime_error(file + ": bonds/disk_a, disk_b differ from the deck's: not this deck's checkpoint");
    read_arrays(g, state.bonds, bond_arrays, n);
    read_scalars(g, state.bonds, bond_scalars);
  }
  if (state.heat.enabled()) {
    const h5::Group g = f.open_group("heat");
    read_arrays(g, state.heat, heat_arrays, n);
    read_scalars(g, state.heat, heat_scalars);
  }
}

}  // namespace tribo::io
