// Snapshot files (one HDF5 file and group per snapshot) and their XDMF 3 temporal index for ParaView.
#include "io/snapshot.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/h5.hpp"

namespace tribo::io {

namespace {

// Names the snapshot group uses itself; extra fields may not take them.
const std::set<std::string>& reserved_names() {
  static const std::set<std::string> names = {"x", "y", "r", "vx", "vy", "omega", "kind", "v", "xyz", "connectivity",
                                              "contacts"};
  return names;
}

bool valid_name(const std::string& name) {
  if (name.empty()) return false;
  for (const char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

void require_size(std::size_t size, std::size_t n, const std::string& what) {
  if (size != n)
    throw std::invalid_argument("snapshot: " + what + " has " + std::to_string(size) + " values, expected " +
                                std::to_string(n));
}

// Extra fields: valid, unique names not taken by `taken`, and n values each.
void check_fields(std::span<const SnapshotField> fields, std::size_t n, std::set<std::string> taken,
                  const std::string& where) {
  for (const SnapshotField& f : fields) {
    if (!valid_name(f.name))
      throw std::invalid_argument("snapshot: " + where + "field name '" + f.name + "' must be [A-Za-z0-9_]+");
    if (!taken.insert(f.name).second)
      throw std::invalid_argument("snapshot: " + where + "field name '" + f.name + "' is already used");
    require_size(f.values.size(), n, where + "field '" + f.name + "'");
  }
}

void check_contacts(const SnapshotContacts& c, std::size_t n) {
  const std::size_t m = c.i.size();
  require_size(c.j.size(), m, "contacts.j");
  require_size(c.R_n.size(), m, "contacts.R_n");
  require_size(c.R_t.size(), m, "contacts.R_t");
  if (!c.law.empty()) require_size(c.law.size(), m, "contacts.law");
  for (std::size_t k = 0; k < m; ++k) {
    if (c.i[k] < 0 || static_cast<std::size_t>(c.i[k]) >= n || c.j[k] < 0 || static_cast<std::size_t>(c.j[k]) >= n)
      throw std::invalid_argument("snapshot: contact " + std::to_string(k) + " refers to disk " +
                                  std::to_string(c.i[k]) + " - " + std::to_string(c.j[k]) + ", outside [0, " +
                                  std::to_string(n) + ")");
  }
  check_fields(c.extra, m, {"i", "j", "R_n", "R_t", "law", "xyz", "connectivity"}, "contacts ");
}

void write_double(h5::Group& group, const std::string& name, std::span<const double> values, const std::string& unit) {
  group.write(name, values).set_attr("unit", unit);
}

// Shortest text that reads back to the same double.
std::string format_double(double value) {
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

}  // namespace

SnapshotWriter::SnapshotWriter(std::filesystem::path dir) : dir_(std::move(dir)) {}

std::string SnapshotWriter::snapshot_name(std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "snap_%06zu", k);
  return buf;
}

void SnapshotWriter::write(double t, std::int64_t step, const SnapshotDisks& disks,
                           std::span<const SnapshotField> extra, const SnapshotContacts* contacts) {
  // Check everything before touching the disk.
  const std::size_t n = disks.x.size();
  if (n == 0) throw std::invalid_argument("snapshot: no disks");
  if (n > static_cast<std::size_t>(INT32_MAX)) throw std::invalid_argument("snapshot: too many disks");
  require_size(disks.y.size(), n, "y");
  require_size(disks.r.size(), n, "r");
  require_size(disks.vx.size(), n, "vx");
  require_size(disks.vy.size(), n, "vy");
  require_size(disks.omega.size(), n, "omega");
  require_size(disks.kind.size(), n, "kind");
  check_fields(extra, n, reserved_names(), "");
  if (contacts != nullptr) check_contacts(*contacts, n);

  // Derived arrays: the XYZ geometry (z = 0), the velocity vector and the Polyvertex connectivity 0..N-1.
  std::vector<double> xyz(3 * n, 0.0), v(3 * n, 0.0);
  std::vector<std::int32_t> connectivity(n);
  for (std::size_t k = 0; k < n; ++k) {
    xyz[3 * k] = disks.x[k];
    xyz[3 * k + 1] = disks.y[k];
    v[3 * k] = disks.vx[k];
    v[3 * k + 1] = disks.vy[k];
    connectivity[k] = static_cast<std::int32_t>(k);
  }
  // The contacts' lines: i's centre to the nearest image of j's (across the period), z = 0.
  const std::size_t m = contacts != nullptr ? contacts->i.size() : 0;
  std::vector<double> ends(6 * m, 0.0);
  std::vector<std::int32_t> lines(2 * m);
  for (std::size_t k = 0; k < m; ++k) {
    const auto i = static_cast<std::size_t>(contacts->i[k]), j = static_cast<std::size_t>(contacts->j[k]);
    double xj = disks.x[j];
    if (contacts->period_x > 0.0) xj -= contacts->period_x * std::round((xj - disks.x[i]) / contacts->period_x);
    ends[6 * k] = disks.x[i];
    ends[6 * k + 1] = disks.y[i];
    ends[6 * k + 3] = xj;
    ends[6 * k + 4] = disks.y[j];
    lines[2 * k] = static_cast<std::int32_t>(2 * k);
    lines[2 * k + 1] = static_cast<std::int32_t>(2 * k + 1);
  }

  // The snapshot file, written atomically.
  const std::string name = snapshot_name(entries_.size());
  replace_file_atomic(dir_ / (name + ".h5"), [&](const std::filesystem::path& tmp) {
    h5::File file = h5::File::create(tmp);
    h5::Group group = file.create_group(name);
    group.set_attr("t", t);
    group.set_attr("step", step);
    write_double(group, "x", disks.x, "m");
    write_double(group, "y", disks.y, "m");
    write_double(group, "r", disks.r, "m");
    write_double(group, "vx", disks.vx, "m/s");
    write_double(group, "vy", disks.vy, "m/s");
    write_double(group, "omega", disks.omega, "rad/s");
    group.write("kind", disks.kind).set_attr("unit", std::string_view("-"));
    for (const SnapshotField& f : extra) write_double(group, f.name, f.values, f.unit);
    group.write_2d("v", v, n, 3).set_attr("unit", std::string_view("m/s"));
    group.write_2d("xyz", xyz, n, 3).set_attr("unit", std::string_view("m"));
    group.write("connectivity", std::span<const std::int32_t>(connectivity));

    // The contact network, when asked for.
    if (contacts != nullptr) {
      h5::Group net = file.create_group(name + "/contacts");
      net.write("i", contacts->i);
      net.write("j", contacts->j);
      write_double(net, "R_n", contacts->R_n, "N");
      write_double(net, "R_t", contacts->R_t, "N");
      if (!contacts->law.empty()) {
        h5::Dataset law = net.write("law", contacts->law);
        if (!contacts->law_codes.empty()) law.set_attr("codes", std::string_view(contacts->law_codes));
      }
      for (const SnapshotField& f : contacts->extra) write_double(net, f.name, f.values, f.unit);
      net.write_2d("xyz", ends, 2 * m, 3).set_attr("unit", std::string_view("m"));
      net.write_2d("connectivity", std::span<const std::int32_t>(lines), m, 2);
    }
    file.close();
  });

  // Record it, then publish the index listing it.
  Entry entry{t, n, {}, contacts != nullptr, 0, {}};
  for (const char* builtin : {"x", "y", "r", "vx", "vy", "omega"}) entry.fields.emplace_back(builtin, false);
  entry.fields.emplace_back("kind", true);
  for (const SnapshotField& f : extra) entry.fields.emplace_back(f.name, false);
  entry.m = m;
  if (contacts != nullptr) {
    entry.contact_fields = {{"R_n", false}, {"R_t", false}};
    if (!contacts->law.empty()) entry.contact_fields.emplace_back("law", true);
    for (const SnapshotField& f : contacts->extra) entry.contact_fields.emplace_back(f.name, false);
  }
  entries_.push_back(std::move(entry));
  write_xdmf();
}

void SnapshotWriter::resume(std::vector<Entry> entries) {
  entries_ = std::move(entries);
  for (std::size_t k = entries_.size();; ++k) {
    std::error_code ec;
    if (!std::filesystem::remove(dir_ / (snapshot_name(k) + ".h5"), ec)) break;
  }
  if (!entries_.empty()) write_xdmf();
}

namespace {

// One DataItem of dataset `path`, `dims` its exact shape.
std::string data_item(const std::string& dims, bool is_int, const std::string& path) {
  return std::string("<DataItem Dimensions=\"") + dims + "\" NumberType=\"" + (is_int ? "Int" : "Float") +
         "\" Precision=\"" + (is_int ? "4" : "8") + "\" Format=\"HDF\">" + path + "</DataItem>";
}

// A Uniform grid: its topology (`cells` of `per_cell` nodes each, `topology` its type), geometry `nodes` x 3,
// and one attribute per field, scalars of `n_values` centred at `center`; `vectors` name N x 3 datasets.
std::string uniform_grid(const std::string& indent, const std::string& name, const std::string& time, const std::string& prefix,
                         const char* topology, std::size_t cells, std::size_t per_cell, std::size_t nodes,
                         const std::vector<std::pair<std::string, bool>>& fields, const char* center,
                         const std::vector<std::string>& vectors) {
  const std::string n = std::to_string(cells);
  const std::string cell_dims = per_cell == 1 ? n : n + " " + std::to_string(per_cell);
  std::string xml = indent + "<Grid Name=\"" + name + "\" GridType=\"Uniform\">\n";
  xml += time;
  xml += indent + "  <Topology TopologyType=\"" + topology + "\" NumberOfElements=\"" + n + "\" NodesPerElement=\"" +
         std::to_string(per_cell) + "\">\n";
  xml += indent + "    " + data_item(cell_dims, true, prefix + "connectivity") + "\n";
  xml += indent + "  </Topology>\n";
  xml += indent + "  <Geometry GeometryType=\"XYZ\">\n";
  xml += indent + "    " + data_item(std::to_string(nodes) + " 3", false, prefix + "xyz") + "\n";
  xml += indent + "  </Geometry>\n";
  for (const std::string& vector : vectors) {
    xml += indent + "  <Attribute Name=\"" + vector + "\" AttributeType=\"Vector\" Center=\"" + center + "\">\n";
    xml += indent + "    " + data_item(n + " 3", false, prefix + vector) + "\n";
    xml += indent + "  </Attribute>\n";
  }
  for (const auto& [field, is_int] : fields) {
    xml += indent + "  <Attribute Name=\"" + field + "\" AttributeType=\"Scalar\" Center=\"" + center + "\">\n";
    xml += indent + "    " + data_item(n, is_int, prefix + field) + "\n";
    xml += indent + "  </Attribute>\n";
  }
  xml += indent + "</Grid>\n";
  return xml;
}

}  // namespace

void SnapshotWriter::write_xdmf() const {
  // Two indexes, each a temporal collection of Uniform grids (one structure from one step to the next, which
  // ParaView's readers need): the disks of every snapshot, and the contacts of the snapshots that have them
  // (a grid of no cells where a snapshot has none). Every DataItem's Dimensions is exactly the dataset's
  // shape (ParaView's Xdmf3 reader crashes otherwise).
  const std::string head = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n";
  const std::string tail = "    </Grid>\n  </Domain>\n</Xdmf>\n";
  std::string disks = head + "    <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  std::string contacts = head + "    <Grid Name=\"contacts\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  bool any_contacts = false;
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    const Entry& e = entries_[k];
    const std::string name = snapshot_name(k);
    const std::string prefix = name + ".h5:/" + name + "/";
    const std::string time = "        <Time Value=\"" + format_double(e.t) + "\"/>\n";
    disks += uniform_grid("      ", name, time, prefix, "Polyvertex", e.n, 1, e.n, e.fields, "Node", {"v"});
    if (!e.contacts) continue;
    any_contacts = true;
    contacts += uniform_grid("      ", name, time, prefix + "contacts/", "Polyline", e.m, 2, 2 * e.m, e.contact_fields,
                             "Cell", {});
  }
  write_file_atomic(xdmf_path(), disks + tail);
  if (any_contacts) write_file_atomic(contacts_xdmf_path(), contacts + tail);
}

}  // namespace tribo::io
