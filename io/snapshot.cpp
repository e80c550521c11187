// Snapshot files (one HDF5 file and group per snapshot) and their XDMF 3 temporal index for ParaView.
#include "io/snapshot.hpp"

#include <charconv>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/h5.hpp"

namespace tribo::io {

namespace {

// Names the snapshot group uses itself; extra fields may not take them.
const std::set<std::string>& reserved_names() {
  static const std::set<std::string> names = {"x", "y", "r", "vx", "vy", "omega", "kind", "xyz", "connectivity",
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
  check_fields(c.extra, m, {"i", "j", "R_n", "R_t", "law"}, "contacts ");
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

  // Derived arrays: the XYZ geometry (z = 0) and the Polyvertex connectivity 0..N-1.
  std::vector<double> xyz(3 * n, 0.0);
  std::vector<std::int32_t> connectivity(n);
  for (std::size_t k = 0; k < n; ++k) {
    xyz[3 * k] = disks.x[k];
    xyz[3 * k + 1] = disks.y[k];
    connectivity[k] = static_cast<std::int32_t>(k);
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
    }
    file.close();
  });

  // Record it, then publish the index listing it.
  Entry entry{t, n, {}};
  for (const char* builtin : {"x", "y", "r", "vx", "vy", "omega"}) entry.fields.emplace_back(builtin, false);
  entry.fields.emplace_back("kind", true);
  for (const SnapshotField& f : extra) entry.fields.emplace_back(f.name, false);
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

void SnapshotWriter::write_xdmf() const {
  // One Uniform grid per snapshot in a temporal collection; every DataItem's Dimensions is exactly the
  // dataset's shape (ParaView's Xdmf3 reader crashes otherwise).
  std::string xml =
      "<?xml version=\"1.0\" ?>\n"
      "<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n"
      "    <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    const Entry& e = entries_[k];
    const std::string name = snapshot_name(k);
    const std::string n = std::to_string(e.n);
    const std::string prefix = name + ".h5:/" + name + "/";
    xml += "      <Grid Name=\"" + name + "\" GridType=\"Uniform\">\n";
    xml += "        <Time Value=\"" + format_double(e.t) + "\"/>\n";
    xml += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + n + "\" NodesPerElement=\"1\">\n";
    xml += "          <DataItem Dimensions=\"" + n + "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" + prefix +
           "connectivity</DataItem>\n";
    xml += "        </Topology>\n";
    xml += "        <Geometry GeometryType=\"XYZ\">\n";
    xml += "          <DataItem Dimensions=\"" + n + " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" +
           prefix + "xyz</DataItem>\n";
    xml += "        </Geometry>\n";
    for (const auto& [field, is_int] : e.fields) {
      xml += "        <Attribute Name=\"" + field + "\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      xml += "          <DataItem Dimensions=\"" + n + "\" NumberType=\"" + (is_int ? "Int" : "Float") +
             "\" Precision=\"" + (is_int ? "4" : "8") + "\" Format=\"HDF\">" + prefix + field + "</DataItem>\n";
      xml += "        </Attribute>\n";
    }
    xml += "      </Grid>\n";
  }
  xml +=
      "    </Grid>\n"
      "  </Domain>\n"
      "</Xdmf>\n";
  write_file_atomic(xdmf_path(), xml);
}

}  // namespace tribo::io
