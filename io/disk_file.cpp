// Reading and writing packings (x, y, r per disk) as CSV with units in the header, or HDF5.
#include "io/disk_file.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/utf8.hpp"
#include "io/units.hpp"

namespace tribo::io {

namespace {

constexpr std::array<const char*, 3> required_columns = {"x", "y", "r"};

std::string_view trim(std::string_view s) {
  const std::size_t begin = s.find_first_not_of(" \t");
  if (begin == std::string_view::npos) return {};
  const std::size_t end = s.find_last_not_of(" \t");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

// Metres per unit of a length unit text ("mm" -> 1e-3), or an error message in `error`.
double length_scale(const std::string& unit, std::string& error) {
  try {
    const Quantity q = parse_quantity("1 " + unit);
    if (!(q.dim == dim::length)) {
      error = "unit '" + printable(unit) + "' is not a length";
      return 0.0;
    }
    return q.value_si;
  } catch (const UnitError& e) {
    error = "bad unit '" + printable(unit) + "': " + printable(e.what(), 200);
    return 0.0;
  }
}

// A finite number filling the whole field, or an error message.
bool parse_number(std::string_view field, double& value, std::string& error) {
  const std::string text(field);
  if (text.empty()) {
    error = "empty value";
    return false;
  }
  char* end = nullptr;
  errno = 0;
  value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) {
    error = "'" + text + "' is not a number";
    return false;
  }
  if (!std::isfinite(value)) {
    error = "'" + text + "' is not a finite number";
    return false;
  }
  if (errno == ERANGE) {
    // Finite but out of the double's normal range: an overflow is infinite (above), so this is an
    // underflow: a value too small to compute with (a subnormal, or rounded to 0).
    error = "'" + text + "' is too small to compute with (below the smallest normal double, 2.2e-308)";
    return false;
  }
  return true;
}

// --- CSV ---
core::DiskSet read_csv(const std::filesystem::path& path, std::size_t max_disks) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the packing file");
  const std::string file = path.string();
  const auto fail = [&file](int line, const std::string& what) {
    throw std::runtime_error(file + ":" + std::to_string(line) + ": " + what);
  };

  std::array<int, 3> column{-1, -1, -1};  // index of x, y, r in the rows
  std::array<double, 3> scale{};          // m per file unit, for x, y, r
  std::size_t n_fields = 0;
  bool have_header = false;
  core::DiskSet disks;

  std::string raw;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    // Skip blank and comment lines; accept CRLF.
    std::string_view line(raw);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const std::vector<std::string_view> fields = split_commas(line);

    // The header: name[unit] per column.
    if (!have_header) {
      have_header = true;
      n_fields = fields.size();
      for (std::size_t k = 0; k < fields.size(); ++k) {
        const std::size_t open = fields[k].find('[');
        const std::string name(trim(fields[k].substr(0, open)));
        for (std::size_t c = 0; c < required_columns.size(); ++c) {
          if (name != required_columns[c]) continue;
          if (column[c] >= 0) fail(line_no, "duplicate column '" + name + "'");
          if (open == std::string_view::npos || fields[k].back() != ']')
            fail(line_no, "column '" + name + "' needs a length unit in brackets, e.g. " + name + "[mm]");
          const std::string unit(trim(fields[k].substr(open + 1, fields[k].size() - open - 2)));
          std::string error;
          scale[c] = length_scale(unit, error);
          if (!error.empty()) fail(line_no, "column '" + name + "': " + error);
          column[c] = static_cast<int>(k);
        }
      }
      for (std::size_t c = 0; c < required_columns.size(); ++c)
        if (column[c] < 0)
          fail(line_no, std::string("missing column '") + required_columns[c] +
                            "' (the header names x, y and r with units, e.g. x[mm],y[mm],r[mm])");
      continue;
    }

    // A data row: as many values as the header, x, y, r finite, r > 0.
    if (fields.size() != n_fields)
      fail(line_no, "expected " + std::to_string(n_fields) + " values, got " + std::to_string(fields.size()));
    std::array<double, 3> value{};
    for (std::size_t c = 0; c < required_columns.size(); ++c) {
      std::string error;
      if (!parse_number(fields[static_cast<std::size_t>(column[c])], value[c], error))
        fail(line_no, std::string("column '") + required_columns[c] + "': " + error);
      value[c] *= scale[c];
    }
    if (!(value[2] > 0.0))
      fail(line_no, "r must be > 0, got '" + std::string(fields[static_cast<std::size_t>(column[2])]) + "'");
    if (disks.x.size() >= max_disks)
      fail(line_no, "more than " + std::to_string(max_disks) + " disks, more than limits.memory allows");
    disks.x.push_back(value[0]);
    disks.y.push_back(value[1]);
    disks.r.push_back(value[2]);
  }
  if (in.bad()) throw std::runtime_error(file + ": read error");
  if (!have_header) throw std::runtime_error(file + ": empty packing file (expected a header x[mm],y[mm],r[mm])");
  if (disks.size() == 0) throw std::runtime_error(file + ":" + std::to_string(line_no) + ": no disks after the header");
  return disks;
}

// --- HDF5 ---
// The disks of one group (the root, or a prepared sample's walls/<name>): datasets x, y, r, 1D, of equal
// length, finite, r > 0, in metres unless a dataset's `unit` attribute says otherwise. `where` names the
// group in messages ("" for the root).
core::DiskSet read_h5_disks(const h5::Group& group, const std::string& file, const std::string& where,
                            std::size_t max_disks) {
  std::array<std::vector<double>, 3> values;
  for (std::size_t c = 0; c < required_columns.size(); ++c) {
    const std::string name = required_columns[c];
    const std::string label = where + name;
    // A 1D dataset, in metres unless its `unit` attribute says otherwise.
    if (!group.has(name)) throw std::runtime_error(file + ": missing dataset '" + label + "'");
    // (a link to another file, or values stored outside the file, could open a FIFO or a device)
    if (!group.is_hard_link(name)) {
      throw std::runtime_error(file + ": dataset '" + label + "' is a link to elsewhere: a packing file holds its own data");
    }
    const h5::Dataset set = group.open_dataset(name);
    if (set.stored_outside()) {
      throw std::runtime_error(file + ": dataset '" + label + "' is stored in other files: a packing file holds its own data");
    }
    if (set.dims().size() != 1) throw std::runtime_error(file + ": dataset '" + label + "' must be 1D");
    if (set.dims()[0] > max_disks) {
      throw std::runtime_error(file + ": dataset '" + label + "' declares " + std::to_string(set.dims()[0]) +
                               " disks, more than limits.memory allows (" + std::to_string(max_disks) + ")");
    }
    values[c] = set.read_doubles();
    double scale = 1.0;
    if (set.has_attr("unit")) {
      std::string error;
      scale = length_scale(set.attr_string("unit"), error);
      if (!error.empty()) throw std::runtime_error(file + ": dataset '" + label + "': " + error);
    }
    // Finite values, positive radii.
    for (std::size_t k = 0; k < values[c].size(); ++k) {
      const double v = values[c][k];
      const std::string at = file + ": " + label + "[" + std::to_string(k) + "]: ";
      if (!std::isfinite(v)) throw std::runtime_error(at + "not a finite number");
      if (c == 2 && !(v > 0.0)) throw std::runtime_error(at + "r must be > 0, got " + std::to_string(v));
      values[c][k] = v * scale;
    }
  }
  if (values[0].size() != values[1].size() || values[0].size() != values[2].size())
    throw std::runtime_error(file + ": datasets " + where + "x, y, r differ in length (" +
                             std::to_string(values[0].size()) + ", " + std::to_string(values[1].size()) + ", " +
                             std::to_string(values[2].size()) + ")");
  if (values[0].empty()) throw std::runtime_error(file + ": no disks" + (where.empty() ? "" : " in " + where));
  return core::DiskSet{std::move(values[0]), std::move(values[1]), std::move(values[2])};
}

core::DiskSet read_h5(const std::filesystem::path& path, PackingGeometry* geometry, std::size_t max_disks) {
  const std::string file = path.string();
  const h5::File h5file = h5::File::open_read(path);
  if (geometry != nullptr) {
    *geometry = PackingGeometry{};
    for (const char* key : {"width", "height"}) {
      if (!h5file.has_attr(key)) continue;
      const double v = h5file.attr_double(key);
      if (!(std::isfinite(v) && v > 0.0)) {
        throw std::runtime_error(file + ": attribute '" + key + "' must be a length > 0 in m, got " + std::to_string(v));
      }
      (std::string_view(key) == "width" ? geometry->width : geometry->height) = v;
    }
    if (h5file.has_attr("source")) geometry->source = h5file.attr_string("source");
  }
  if (geometry != nullptr && h5file.has("walls")) {
    const h5::Group walls = h5file.open_group("walls");
    const char* names[2] = {"lower", "upper"};
    for (std::size_t w = 0; w < 2; ++w) {
      if (walls.has(names[w])) {
        geometry->walls[w] =
            read_h5_disks(walls.open_group(names[w]), file, std::string("walls/") + names[w] + "/", max_disks);
      }
    }
  }
  return read_h5_disks(h5file, file, "", max_disks);
}

}  // namespace

core::DiskSet read_disk_file(const std::filesystem::path& path, PackingGeometry* geometry, std::size_t max_disks) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
    throw std::runtime_error(path.string() + ": not a regular file (a FIFO, a device or a folder): not a packing file");
  }
  if (h5::is_hdf5(path)) return read_h5(path, geometry, max_disks);
  if (geometry != nullptr) *geometry = PackingGeometry{};
  return read_csv(path, max_disks);
}

void write_disk_file(const std::filesystem::path& path, const core::DiskSet& disks, const PackingGeometry* geometry) {
  if (disks.x.size() != disks.size() || disks.y.size() != disks.size())
    throw std::invalid_argument("write_disk_file: x, y, r differ in length");
  if (geometry != nullptr && path.extension() == ".csv")
    throw std::invalid_argument("write_disk_file: a packing with its cell geometry is written as HDF5, not CSV");

  // CSV in metres, %.17g.
  if (path.extension() == ".csv") {
    std::string text = "x[m],y[m],r[m]\n";
    char buf[96];
    for (std::size_t k = 0; k < disks.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g\n", disks.x[k], disks.y[k], disks.r[k]);
      text += buf;
    }
    write_file_atomic(path, text);
    return;
  }

  // HDF5: root datasets with their unit.
  replace_file_atomic(path, [&disks, geometry](const std::filesystem::path& tmp) {
    h5::File file = h5::File::create(tmp);
    file.write("x", disks.x).set_attr("unit", std::string_view("m"));
    file.write("y", disks.y).set_attr("unit", std::string_view("m"));
    file.write("r", disks.r).set_attr("unit", std::string_view("m"));
    if (geometry != nullptr) {
      file.set_attr("width", geometry->width);
      file.set_attr("height", geometry->height);
      file.set_attr("source", std::string_view(geometry->source));
      const char* names[2] = {"lower", "upper"};
      if (geometry->walls[0].size() > 0 || geometry->walls[1].size() > 0) {
        h5::Group walls = file.create_group("walls");
        for (std::size_t w = 0; w < 2; ++w) {
          const core::DiskSet& d = geometry->walls[w];
          if (d.size() == 0) continue;
          h5::Group g = walls.create_group(names[w]);
          g.write("x", d.x).set_attr("unit", std::string_view("m"));
          g.write("y", d.y).set_attr("unit", std::string_view("m"));
          g.write("r", d.r).set_attr("unit", std::string_view("m"));
        }
      }
    }
    file.close();
  });
}

}  // namespace tribo::io
