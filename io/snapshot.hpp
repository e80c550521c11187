// Snapshots: one HDF5 file per snapshot (snap_NNNNNN.h5, group /snap_NNNNNN) and the XDMF index ParaView opens.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace tribo::io {

// The per-disk fields every snapshot holds; all spans have the same length N >= 1 (disks).
struct SnapshotDisks {
  std::span<const double> x, y;        // m, centres
  std::span<const double> r;           // m, radii
  std::span<const double> vx, vy;      // m/s
  std::span<const double> omega;       // rad/s
  std::span<const std::int32_t> kind;  // -, kind flag (first body, third body, wall...), chosen by the run
};

// An extra per-disk (or per-contact) double field, e.g. {"beta_i", "-", values} or {"T", "K", values}.
// `name` is [A-Za-z0-9_]+ and must not clash with the built-in datasets.
struct SnapshotField {
  std::string name;
  std::string unit;  // SI unit text, "-" if dimensionless
  std::span<const double> values;
};

// The contact network: M contacts, disk indices i, j in [0, N); the mean forces of the last step.
struct SnapshotContacts {
  std::span<const std::int32_t> i, j;  // -, disk indices
  std::span<const double> R_n, R_t;    // N, normal and tangential mean forces over the step (impulse / h)
  std::span<const std::int32_t> law;   // -, law code per contact; empty = not written
  std::span<const SnapshotField> extra;  // e.g. {"beta", "-", ...}; each of length M
  std::string law_codes;               // what the law codes mean (attribute `codes` of `law`), may be empty
  double period_x = 0.0;               // m, the cell's period in x (0: none): a contact across it is drawn
                                       // to the image of j nearest to i
};

// Writes snapshots into `dir`: snap_000000.h5 holds group /snap_000000 with attributes `t` (double, s)
// and `step` (int64), datasets x, y, r, vx, vy, omega (double, attribute `unit`), kind (int32), the extra
// fields, `v` (N x 3: vx, vy, 0, the XDMF velocity vector), `xyz` (N x 3, z = 0, the XDMF geometry),
// `connectivity` (int32 0..N-1, the Polyvertex topology) and, when given, group `contacts` (i, j, R_n, R_t[,
// law, extras]; R_n and R_t in N, with attribute `unit`; and for the XDMF `xyz`, 2M x 3, each contact's
// two ends, j's the image nearest to i across the period, and `connectivity`, M x 2, its line). Each file
// is written atomically; then the XDMF 3 indexes (temporal collections of every snapshot written so far,
// paths relative to them) are rewritten atomically: `snapshots.xdmf`, a Polyvertex grid of the disks per
// snapshot (an Attribute per disk field, `v` a Vector), and, when snapshots have contacts,
// `contacts.xdmf`, a Polyline grid of the contacts per such snapshot (R_n, R_t, law and the extras as
// cell attributes; no cells where a snapshot has no contact).
class SnapshotWriter {
 public:
  explicit SnapshotWriter(std::filesystem::path dir);  // touches no file until the first write

  // Throws std::invalid_argument on inconsistent input (sizes, names, contact indices) before writing
  // anything, std::runtime_error when a file cannot be written.
  void write(double t, std::int64_t step, const SnapshotDisks& disks, std::span<const SnapshotField> extra = {},
             const SnapshotContacts* contacts = nullptr);

  std::size_t count() const { return entries_.size(); }

  // What the XDMF index knows of a written snapshot.
  struct Entry {
    double t = 0.0;  // s
    std::size_t n = 0;
    std::vector<std::pair<std::string, bool>> fields;  // name, is int32
    bool contacts = false;                              // the snapshot has a contact network
    std::size_t m = 0;                                  // of m contacts
    std::vector<std::pair<std::string, bool>> contact_fields;
    friend bool operator==(const Entry&, const Entry&) = default;
  };
  const std::vector<Entry>& entries() const { return entries_; }
  // Continues a writer whose first `entries.size()` snapshots are on disk (a restart): the next write is
  // snapshot entries.size(); snapshot files of higher numbers (of the run after its checkpoint) are removed.
  void resume(std::vector<Entry> entries);
  std::filesystem::path xdmf_path() const { return dir_ / "snapshots.xdmf"; }
  std::filesystem::path contacts_xdmf_path() const { return dir_ / "contacts.xdmf"; }
  // Snapshot k's file name and group name: "snap_000007.h5", "snap_000007".
  static std::string snapshot_name(std::size_t k);

 private:
  void write_xdmf() const;

  std::filesystem::path dir_;
  std::vector<Entry> entries_;
};

}  // namespace tribo::io
