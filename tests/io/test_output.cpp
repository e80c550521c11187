// Output files: atomic writes, series.csv, run.h5, snapshots with their XDMF index, run.json.
#include <array>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/series.hpp"
#include "io/snapshot.hpp"
#include "io/summary.hpp"

namespace fs = std::filesystem;
using namespace tribo::io;

namespace {

// A fresh, empty directory under the build tree for one test.
fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(TRIBO_BINARY_DIR) / "test_output" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<double> parse_row(const std::string& line) {
  std::vector<double> values;
  std::istringstream in(line);
  for (std::string field; std::getline(in, field, ',');) values.push_back(std::strtod(field.c_str(), nullptr));
  return values;
}

// No file with a .tmp name is left in `dir`.
bool no_temporaries(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".tmp") return false;
  return true;
}

int run_shell(const std::string& command) { return std::system(command.c_str()); }

// --- a minimal XML scanner for the XDMF checks ---
struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::string text;  // character data directly inside (DataItem paths)
};

// Scans `xml`, checking it is well formed (tags balanced and properly nested, attributes quoted, one
// root); returns every element in document order. Throws std::runtime_error on the first problem.
std::vector<XmlElement> scan_xml(const std::string& xml) {
  std::vector<XmlElement> elements;
  std::vector<std::size_t> open;  // indices into elements
  int roots = 0;
  std::size_t pos = 0;
  while (true) {
    const std::size_t lt = xml.find('<', pos);
    const std::string text = xml.substr(pos, lt == std::string::npos ? std::string::npos : lt - pos);
    if (!open.empty()) elements[open.back()].text += text;
    else if (text.find_first_not_of(" \t\r\n") != std::string::npos) throw std::runtime_error("text outside the root");
    if (lt == std::string::npos) break;
    const std::size_t gt = xml.find('>', lt);
    if (gt == std::string::npos) throw std::runtime_error("unterminated tag");
    std::string tag = xml.substr(lt + 1, gt - lt - 1);
    pos = gt + 1;
    if (tag.front() == '?') {
      if (tag.back() != '?' || !elements.empty()) throw std::runtime_error("bad declaration");
      continue;
    }
    if (tag.front() == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || elements[open.back()].name != name) throw std::runtime_error("mismatched </" + name + ">");
      open.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    if (self_closing) tag.pop_back();
    XmlElement e;
    const std::size_t name_end = tag.find_first_of(" \t\r\n");
    e.name = tag.substr(0, name_end);
    // Attributes: name="value", separated by white space.
    const std::string rest = name_end == std::string::npos ? "" : tag.substr(name_end);
    std::size_t at = 0;
    while ((at = rest.find_first_not_of(" \t\r\n", at)) != std::string::npos) {
      const std::size_t eq = rest.find('=', at);
      if (eq == std::string::npos || eq + 1 >= rest.size() || rest[eq + 1] != '"')
        throw std::runtime_error("bad attribute in <" + e.name + ">");
      const std::size_t close = rest.find('"', eq + 2);
      if (close == std::string::npos) throw std::runtime_error("unterminated attribute in <" + e.name + ">");
      const std::string key = rest.substr(at, eq - at);
      const std::string value = rest.substr(eq + 2, close - eq - 2);
      if (key.empty() || key.find_first_of(" \t<>\"") != std::string::npos || value.find('<') != std::string::npos)
        throw std::runtime_error("bad attribute in <" + e.name + ">");
      if (!e.attrs.emplace(key, value).second) throw std::runtime_error("duplicate attribute " + key);
      at = close + 1;
    }
    if (open.empty()) ++roots;
    elements.push_back(e);
    if (!self_closing) open.push_back(elements.size() - 1);
  }
  if (!open.empty()) throw std::runtime_error("unclosed <" + elements[open.back()].name + ">");
  if (roots != 1) throw std::runtime_error("expected one root element");
  return elements;
}

std::vector<hsize_t> parse_dims(const std::string& text) {
  std::vector<hsize_t> dims;
  std::istringstream in(text);
  for (hsize_t d; in >> d;) dims.push_back(d);
  return dims;
}

std::string trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t\r\n");
  const std::size_t e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// Every HDF DataItem of the xdmf points at an existing dataset (path relative to the xdmf) whose shape
// equals Dimensions and whose type matches NumberType / Precision. Returns the number of DataItems.
std::size_t check_data_items(const fs::path& xdmf, const std::vector<XmlElement>& elements) {
  std::size_t checked = 0;
  for (const XmlElement& e : elements) {
    if (e.name != "DataItem") continue;
    INFO("DataItem " << e.text);
    REQUIRE(e.attrs.at("Format") == "HDF");
    const std::string ref = trim(e.text);
    const std::size_t colon = ref.find(':');
    REQUIRE(colon != std::string::npos);
    const fs::path file = xdmf.parent_path() / ref.substr(0, colon);
    const std::string dataset = ref.substr(colon + 1);
    REQUIRE(fs::exists(file));
    const h5::File h5file = h5::File::open_read(file);
    const h5::Dataset set = h5file.open_dataset(dataset);
    CHECK(set.dims() == parse_dims(e.attrs.at("Dimensions")));
    CHECK(set.type_class() == (e.attrs.at("NumberType") == "Int" ? H5T_INTEGER : H5T_FLOAT));
    CHECK(std::to_string(set.element_size()) == e.attrs.at("Precision"));
    ++checked;
  }
  return checked;
}

}  // namespace

TEST_CASE("write_file_atomic replaces the whole file and leaves no temporary", "[output]") {
  const fs::path dir = fresh_dir("atomic");
  const fs::path path = dir / "a.txt";

  // A new file, then a shorter replacement: nothing of the old contents remains.
  write_file_atomic(path, std::string(1000, 'x') + "\n");
  CHECK(read_text(path) == std::string(1000, 'x') + "\n");
  write_file_atomic(path, "short\n");
  CHECK(read_text(path) == "short\n");
  CHECK_FALSE(fs::exists(temp_path(path)));
  CHECK(temp_path(path) == dir / "a.txt.tmp");

  // A writer that fails half-way: the old file is intact, the temporary is removed.
  CHECK_THROWS_AS(replace_file_atomic(path,
                                      [](const fs::path& tmp) {
                                        std::ofstream(tmp) << "half";
                                        throw std::runtime_error("disk full");
                                      }),
                  std::runtime_error);
  CHECK(read_text(path) == "short\n");
  CHECK(no_temporaries(dir));

  // A directory that does not exist: an error naming the file.
  CHECK_THROWS_WITH(write_file_atomic(dir / "missing" / "b.txt", "x"), Catch::Contains("missing/b.txt.tmp"));
}

TEST_CASE("series.csv: exact header, exact values, each row on disk while the writer lives", "[output]") {
  const fs::path dir = fresh_dir("series");
  SeriesWriter series(dir, {{"t", "s"}, {"mu", "-"}, {"E_kin", "J"}});
  CHECK_FALSE(fs::exists(series.csv_path()));  // nothing before the first row

  const std::vector<std::vector<double>> rows = {
      {0.0, 1.0 / 3.0, 1.0e-300},
      {1.0e-8, -0.1, 6.02214076e23},
      {2.0e-8, 0.30000000000000004, std::numeric_limits<double>::denorm_min()},
  };
  for (std::size_t k = 0; k < rows.size(); ++k) {
    series.append(rows[k]);
    // Read the file while the writer is still open: the header and every row so far are there.
    const std::vector<std::string> lines = lines_of(read_text(series.csv_path()));
    REQUIRE(lines.size() == k + 2);
    CHECK(lines[0] == "t[s],mu[-],E_kin[J]");
    for (std::size_t row = 0; row <= k; ++row) CHECK(parse_row(lines[row + 1]) == rows[row]);  // bit-exact
  }
  CHECK(series.rows() == 3);
  // Read back in blocks of 2 rows (what run.h5 is built from): the same doubles, bit for bit.
  std::vector<Column> columns;
  std::vector<std::vector<double>> back(3);
  std::vector<std::size_t> block_sizes;
  read_series_blocks(series.csv_path(), 2, columns, [&](const std::vector<std::vector<double>>& values) {
    block_sizes.push_back(values[0].size());
    for (std::size_t c = 0; c < 3; ++c) back[c].insert(back[c].end(), values[c].begin(), values[c].end());
  });
  CHECK(block_sizes == std::vector<std::size_t>{2, 1});
  REQUIRE(columns.size() == 3);
  CHECK(columns[2].name == "E_kin");
  CHECK(columns[2].unit == "J");
  for (std::size_t row = 0; row < 3; ++row)
    for (std::size_t c = 0; c < 3; ++c) CHECK(back[c][row] == rows[row][c]);

  // Rows of the wrong size, bad column sets.
  const std::vector<double> short_row = {1.0};
  CHECK_THROWS_AS(series.append(short_row), std::invalid_argument);
  CHECK(series.rows() == 3);
  CHECK_THROWS_AS(SeriesWriter(dir, {{"t", "s"}, {"t", "s"}}), std::invalid_argument);
  CHECK_THROWS_AS(SeriesWriter(dir, {{"E kin", "J"}}), std::invalid_argument);
  CHECK_THROWS_AS(SeriesWriter(dir, {{"t", ""}}), std::invalid_argument);
  CHECK_THROWS_AS(SeriesWriter(dir, {{"t", "s,"}}), std::invalid_argument);
}

TEST_CASE("run.h5: provenance, resolved deck and /series read back through the wrapper", "[output]") {
  const fs::path dir = fresh_dir("run_h5");
  SeriesWriter series(dir, {{"t", "s"}, {"mu", "-"}});
  const std::vector<double> r0 = {0.0, 0.25}, r1 = {1.0e-8, 0.125}, r2 = {2.0e-8, 1.0 / 3.0};
  series.append(r0);
  series.append(r1);
  const RunInfo info{"0.1.0", "decks/quickstart.yaml", "tribosim run decks/quickstart.yaml -o out",
                     {{"time.h", "1e-08", "s"}, {"packing.kind", "random", ""}, {"material.E", "3000000000", "Pa"}}};
  write_run_h5(dir, info, &series);

  // Rewritten after a new row: the file holds all three rows (rewritten whole, never appended).
  series.append(r2);
  write_run_h5(dir, info, &series);
  CHECK(no_temporaries(dir));

  const h5::File file = h5::File::open_read(dir / "run.h5");
  CHECK(file.attr_string("version") == "0.1.0");
  CHECK(file.attr_string("deck") == "decks/quickstart.yaml");
  CHECK(file.attr_string("command_line") == "tribosim run decks/quickstart.yaml -o out");
  const h5::Group deck = file.open_group("deck");
  CHECK(deck.attr_string("time.h") == "1e-08 s");
  CHECK(deck.attr_string("packing.kind") == "random");
  CHECK(deck.attr_string("material.E") == "3000000000 Pa");

  const h5::Group group = file.open_group("series");
  const h5::Dataset t = group.open_dataset("t");
  CHECK(t.read_doubles() == std::vector<double>{0.0, 1.0e-8, 2.0e-8});
  CHECK(t.attr_string("unit") == "s");
  CHECK(group.open_dataset("mu").read_doubles() == std::vector<double>{0.25, 0.125, 1.0 / 3.0});
  CHECK(group.open_dataset("mu").attr_string("unit") == "-");

  // Without a series there is no /series group.
  const fs::path bare = fresh_dir("run_h5_bare");
  write_run_h5(bare, info, nullptr);
  CHECK_FALSE(h5::File::open_read(bare / "run.h5").has("series"));

  // h5dump (Debian hdf5-tools) reads the file.
  CHECK(run_shell("h5dump -H " + (dir / "run.h5").string() + " > /dev/null 2>&1") == 0);
}

TEST_CASE("h5 wrapper: attributes of each type, errors name the call and the object", "[output]") {
  const fs::path dir = fresh_dir("h5_wrapper");
  {
    h5::File file = h5::File::create(dir / "a.h5");
    h5::Group g = file.create_group("g");
    g.set_attr("name", std::string_view("first"));
    g.set_attr("name", std::string_view("replaced"));  // an existing attribute is replaced
    g.set_attr("empty", std::string_view(""));
    g.set_attr("pi", 3.141592653589793);
    g.set_attr("big", std::int64_t{1} << 40);
    const std::vector<std::int32_t> ints = {3, -1, 7};
    g.write("ints", std::span<const std::int32_t>(ints));
    const std::vector<double> grid = {1, 2, 3, 4, 5, 6};
    g.write_2d("grid", grid, 2, 3);
    g.write("none", std::span<const double>());
    CHECK_THROWS_AS(g.write_2d("bad", grid, 4, 4), std::invalid_argument);

    // A fixed-length string attribute (as other tools write them) through the raw C API.
    h5::Handle type = h5::make_string_type(5);
    h5::Handle space = h5::make_scalar_space();
    h5::Handle attr(H5Acreate2(g.id(), "fixed", type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    REQUIRE(H5Awrite(attr.id(), type.id(), "abcd") >= 0);
    file.close();
  }
  const h5::File file = h5::File::open_read(dir / "a.h5");
  const h5::Group g = file.open_group("g");
  CHECK(g.attr_string("name") == "replaced");
  CHECK(g.attr_string("empty").empty());
  CHECK(g.attr_string("fixed") == "abcd");
  CHECK(g.attr_double("pi") == 3.141592653589793);
  CHECK(g.attr_int64("big") == (std::int64_t{1} << 40));
  CHECK(g.has_attr("pi"));
  CHECK_FALSE(g.has_attr("nope"));
  CHECK(g.open_dataset("ints").read_int32() == std::vector<std::int32_t>{3, -1, 7});
  CHECK(g.open_dataset("grid").dims() == std::vector<hsize_t>{2, 3});
  CHECK(g.open_dataset("none").dims() == std::vector<hsize_t>{0});
  CHECK(g.open_dataset("none").read_doubles().empty());

  // Failures become exceptions that name the call and where.
  CHECK_THROWS_WITH(g.open_dataset("missing"), Catch::Contains("H5Dopen2") && Catch::Contains("a.h5:/g/missing"));
  CHECK_THROWS_WITH(g.attr_double("missing"), Catch::Contains("H5Aopen") && Catch::Contains("a.h5:/g@missing"));
  CHECK_THROWS_WITH(h5::File::open_read(dir / "none.h5"), Catch::Contains("H5Fopen") && Catch::Contains("none.h5"));
  CHECK(h5::is_hdf5(dir / "a.h5"));
  write_file_atomic(dir / "text.h5", "not hdf5");
  CHECK_FALSE(h5::is_hdf5(dir / "text.h5"));
  CHECK_FALSE(h5::is_hdf5(dir / "absent.h5"));
}

TEST_CASE("snapshots: two snapshots of 5 disks read back - the XDMF index matches the datasets", "[output]") {
  const fs::path dir = fresh_dir("snapshots");
  SnapshotWriter writer(dir);

  // Five disks; the second snapshot also carries an extra field and a contact network.
  const std::vector<double> x = {0.1e-3, 0.2e-3, 0.3e-3, 0.4e-3, 0.5e-3}, y = {1e-5, 2e-5, 3e-5, 4e-5, 5e-5};
  const std::vector<double> r = {19e-6, 20e-6, 21e-6, 18e-6, 19.5e-6};
  const std::vector<double> vx = {1, 0.5, 0, -0.5, -1}, vy = {0, 0, 0.1, 0, 0}, omega = {10, 20, 30, 40, 50};
  const std::vector<std::int32_t> kind = {0, 0, 1, 2, 2};
  const std::vector<double> beta_i = {1.0, 0.9, 0.5, 1.0, 1.0};
  const SnapshotDisks disks{x, y, r, vx, vy, omega, kind};

  writer.write(0.0, 0, disks);
  {
    // After one snapshot the index lists exactly one grid.
    const std::vector<XmlElement> elements = scan_xml(read_text(writer.xdmf_path()));
    CHECK(std::count_if(elements.begin(), elements.end(),
                        [](const XmlElement& e) { return e.name == "Grid" && e.attrs.count("GridType") && e.attrs.at("GridType") == "Uniform"; }) == 1);
  }
  // Three contacts in a cell of period 0.5 mm: 0-4 (x 0.1 and 0.5 mm) touch across the period.
  const std::vector<std::int32_t> ci = {0, 1, 0}, cj = {1, 2, 4};
  const std::vector<double> R_n = {0.1, 0.2, 0.05}, R_t = {0.0, -0.01, 0.0}, beta = {1.0, 0.25, 0.0};  // N
  const std::vector<SnapshotField> contact_extra = {{"beta", "-", beta}};
  const SnapshotContacts contacts{ci, cj, R_n, R_t, {}, contact_extra, {}, 0.5e-3};
  const std::vector<SnapshotField> extra = {{"beta_i", "-", beta_i}};
  writer.write(2.5e-5, 2500, disks, extra, &contacts);
  CHECK(writer.count() == 2);
  CHECK(no_temporaries(dir));

  // Snapshot files: one group each, with t, step and the datasets.
  for (std::size_t k = 0; k < 2; ++k) {
    const std::string name = SnapshotWriter::snapshot_name(k);
    const h5::File file = h5::File::open_read(dir / (name + ".h5"));
    const h5::Group g = file.open_group(name);
    CHECK(g.attr_double("t") == (k == 0 ? 0.0 : 2.5e-5));
    CHECK(g.attr_int64("step") == (k == 0 ? 0 : 2500));
    CHECK(g.open_dataset("x").read_doubles() == x);
    CHECK(g.open_dataset("y").read_doubles() == y);
    CHECK(g.open_dataset("r").read_doubles() == r);
    CHECK(g.open_dataset("vx").read_doubles() == vx);
    CHECK(g.open_dataset("vy").read_doubles() == vy);
    CHECK(g.open_dataset("omega").read_doubles() == omega);
    CHECK(g.open_dataset("omega").attr_string("unit") == "rad/s");
    CHECK(g.open_dataset("kind").read_int32() == kind);
    CHECK(g.open_dataset("connectivity").read_int32() == std::vector<std::int32_t>{0, 1, 2, 3, 4});
    const std::vector<double> xyz = g.open_dataset("xyz").read_doubles();
    REQUIRE(xyz.size() == 15);
    for (std::size_t d = 0; d < 5; ++d) CHECK((xyz[3 * d] == x[d] && xyz[3 * d + 1] == y[d] && xyz[3 * d + 2] == 0.0));
    const std::vector<double> v = g.open_dataset("v").read_doubles();
    REQUIRE(v.size() == 15);
    for (std::size_t d = 0; d < 5; ++d) CHECK((v[3 * d] == vx[d] && v[3 * d + 1] == vy[d] && v[3 * d + 2] == 0.0));
    CHECK(g.has("beta_i") == (k == 1));
    CHECK(g.has("contacts") == (k == 1));
  }
  {
    const h5::File file = h5::File::open_read(dir / "snap_000001.h5");
    const h5::Group net = file.open_group("snap_000001").open_group("contacts");
    CHECK(net.open_dataset("i").read_int32() == ci);
    CHECK(net.open_dataset("j").read_int32() == cj);
    CHECK(net.open_dataset("R_n").read_doubles() == R_n);
    CHECK(net.open_dataset("R_t").read_doubles() == R_t);
    CHECK(net.open_dataset("R_t").attr_string("unit") == "N");
    CHECK(net.open_dataset("beta").read_doubles() == beta);
    CHECK_FALSE(net.has("law"));
    // The lines ParaView draws: centre to centre, the pair across the period to j's image (x 0.5 - 0.5 mm).
    const std::vector<double> ends = net.open_dataset("xyz").read_doubles();
    const std::vector<double> want = {x[0], y[0], 0, x[1], y[1], 0, x[1], y[1], 0, x[2], y[2], 0,
                                      x[0], y[0], 0, x[4] - 0.5e-3, y[4], 0};
    REQUIRE(ends.size() == want.size());
    for (std::size_t k = 0; k < want.size(); ++k) CHECK(ends[k] == Approx(want[k]).margin(1e-18));
    CHECK(net.open_dataset("connectivity").read_int32() == std::vector<std::int32_t>{0, 1, 2, 3, 4, 5});
    CHECK(file.open_group("snap_000001").open_dataset("beta_i").read_doubles() == beta_i);
  }

  // The XDMF: well formed, XDMF 3 temporal collection, two grids with their times, every DataItem
  // pointing at a dataset of exactly the stated shape and type.
  const std::string xml = read_text(writer.xdmf_path());
  std::vector<XmlElement> elements;
  REQUIRE_NOTHROW(elements = scan_xml(xml));
  CHECK(elements.front().name == "Xdmf");
  CHECK(elements.front().attrs.at("Version") == "3.0");
  // snapshots.xdmf: a grid of the disks per snapshot; contacts.xdmf: a grid of the contacts per snapshot
  // that has them (snapshot 1).
  const auto index = [](const std::vector<XmlElement>& elements) {
    std::vector<std::string> grids, times, topologies, attributes;
    for (const XmlElement& e : elements) {
      if (e.name == "Grid" && e.attrs.at("GridType") == "Collection") CHECK(e.attrs.at("CollectionType") == "Temporal");
      if (e.name == "Grid" && e.attrs.at("GridType") == "Uniform") grids.push_back(e.attrs.at("Name"));
      if (e.name == "Time") times.push_back(e.attrs.at("Value"));
      if (e.name == "Topology") {
        topologies.push_back(e.attrs.at("TopologyType") + " " + e.attrs.at("NumberOfElements") + " x " +
                             e.attrs.at("NodesPerElement"));
      }
      if (e.name == "Geometry") CHECK(e.attrs.at("GeometryType") == "XYZ");
      if (e.name == "Attribute") {
        attributes.push_back(e.attrs.at("Name") + ":" + e.attrs.at("AttributeType") + ":" + e.attrs.at("Center"));
      }
    }
    return std::array<std::vector<std::string>, 4>{grids, times, topologies, attributes};
  };
  const auto [grids, times, topologies, attributes] = index(elements);
  CHECK(grids == std::vector<std::string>{"snap_000000", "snap_000001"});
  CHECK(times == std::vector<std::string>{"0", "2.5e-05"});
  CHECK(topologies == std::vector<std::string>{"Polyvertex 5 x 1", "Polyvertex 5 x 1"});
  const std::vector<std::string> disk_attributes = {"v:Vector:Node",  "x:Scalar:Node",  "y:Scalar:Node",
                                                    "r:Scalar:Node",  "vx:Scalar:Node", "vy:Scalar:Node",
                                                    "omega:Scalar:Node", "kind:Scalar:Node"};
  std::vector<std::string> want_attributes = disk_attributes;
  want_attributes.insert(want_attributes.end(), disk_attributes.begin(), disk_attributes.end());
  want_attributes.push_back("beta_i:Scalar:Node");
  CHECK(attributes == want_attributes);
  CHECK(check_data_items(writer.xdmf_path(), elements) == 10 + 11);
  std::vector<XmlElement> net_elements;
  REQUIRE_NOTHROW(net_elements = scan_xml(read_text(writer.contacts_xdmf_path())));
  const auto [net_grids, net_times, net_topologies, net_attributes] = index(net_elements);
  CHECK(net_grids == std::vector<std::string>{"snap_000001"});
  CHECK(net_times == std::vector<std::string>{"2.5e-05"});
  CHECK(net_topologies == std::vector<std::string>{"Polyline 3 x 2"});
  CHECK(net_attributes == std::vector<std::string>{"R_n:Scalar:Cell", "R_t:Scalar:Cell", "beta:Scalar:Cell"});
  CHECK(check_data_items(writer.contacts_xdmf_path(), net_elements) == 5);

  // Inconsistent input is refused before anything is written.
  const std::vector<double> four = {1, 2, 3, 4};
  CHECK_THROWS_AS(writer.write(1.0, 1, SnapshotDisks{x, y, four, vx, vy, omega, kind}), std::invalid_argument);
  const std::vector<SnapshotField> clash = {{"kind", "-", beta_i}};
  CHECK_THROWS_AS(writer.write(1.0, 1, disks, clash), std::invalid_argument);
  const std::vector<std::int32_t> out_of_range = {0, 5, 1};
  const SnapshotContacts bad{ci, out_of_range, R_n, R_t, {}, {}, {}};
  CHECK_THROWS_AS(writer.write(1.0, 1, disks, {}, &bad), std::invalid_argument);
  CHECK(writer.count() == 2);
  CHECK_FALSE(fs::exists(dir / "snap_000002.h5"));

  // h5dump reads a snapshot.
  CHECK(run_shell("h5dump -H " + (dir / "snap_000001.h5").string() + " > /dev/null 2>&1") == 0);
}

TEST_CASE("snapshots: a snapshot with no contact is a contact grid of no cells, its datasets empty", "[output]") {
  const fs::path dir = fresh_dir("snapshots_no_contact");
  SnapshotWriter writer(dir);
  const std::vector<double> x = {1e-4, 2e-4}, y = {0.0, 0.0}, r = {5e-5, 5e-5}, zero = {0.0, 0.0};
  const std::vector<std::int32_t> kind = {0, 0}, none;
  const std::vector<double> no_force;
  const SnapshotDisks disks{x, y, r, zero, zero, zero, kind};
  const SnapshotContacts empty{none, none, no_force, no_force, {}, {}, {}, 1e-3};
  writer.write(0.0, 0, disks, {}, &empty);
  const std::string xml = read_text(writer.contacts_xdmf_path());
  CHECK(xml.find("TopologyType=\"Polyline\" NumberOfElements=\"0\" NodesPerElement=\"2\"") != std::string::npos);
  CHECK(check_data_items(writer.contacts_xdmf_path(), scan_xml(xml)) == 4);  // connectivity, xyz, R_n, R_t
  const h5::File file = h5::File::open_read(dir / "snap_000000.h5");
  CHECK(file.open_dataset("snap_000000/contacts/xyz").dims() == std::vector<hsize_t>{0, 3});
  CHECK(file.open_dataset("snap_000000/contacts/connectivity").dims() == std::vector<hsize_t>{0, 2});
}

TEST_CASE("run.json: every field, string escaping, non-finite numbers", "[output]") {
  const fs::path dir = fresh_dir("run_json");
  const RunInfo info{"0.1.0", "decks/a \"b\".yaml", "tribosim run x\\y",
                     {{"time.h", "1e-08", "s"}, {"title", "cell\ttest", ""}, {"output.contacts", "false", ""},
                      {"solver.max_sweeps", "1000", "-"}}};
  RunSummary summary;
  summary.status = RunStatus::interrupted;
  summary.message = "interrupted by signal 2";
  summary.wall_s = 12.5;
  summary.steps_done = 1500;
  summary.steps_planned = 20000;
  summary.t_end = 1.5e-5;
  summary.mean_sweeps = 42.25;
  summary.max_sweeps = 1000;
  summary.capped_steps = 3;
  summary.series_rows = 151;
  summary.snapshots = 1;
  summary.warnings = {"laws.sample.w: ignored for kind coulomb"};
  Performance& perf = summary.performance;
  perf.threads = 2;
  perf.steps = 1500;
  perf.phase_s = {{"predict", 0.25}, {"broad_phase", 0.25}, {"narrow_phase", 1.0}, {"free_velocity", 0.25},
                  {"solve", 12.0},   {"update", 0.5},       {"thermal", 0.75}};
  perf.sweeps = 63375.0;  // 42.25 per step
  perf.contact_sweeps = 6.3375e7;
  perf.first_converged = 45000.0;  // 30 per step
  perf.checks = 7500.0;         // 5 per step
  perf.damage_passes = 3000.0;  // 2 per step
  summary.run_id = "0123456789abcdef";
  write_run_json(dir, info, summary);
  CHECK(no_temporaries(dir));

  const std::string expected = R"({
  "status": "interrupted",
  "run_id": "0123456789abcdef",
  "message": "interrupted by signal 2",
  "version": "0.1.0",
  "command_line": "tribosim run x\\y",
  "deck": "decks/a \"b\".yaml",
  "wall_time_s": 12.5,
  "steps_done": 1500,
  "steps_planned": 20000,
  "simulated_time_s": 1.5e-05,
  "nlgs": {"mean_sweeps": 42.25, "max_sweeps": 1000, "capped_steps": 3},
  "series_rows": 151,
  "snapshots": 1,
  "warnings": ["laws.sample.w: ignored for kind coulomb"],
  "checkpoint": false,
  "segments": [],
  "performance": {"threads": 2, "steps": 1500, "ms_per_step": 10, "sweeps_per_step": 42.25, "ns_per_contact_sweep": 189.3491124260355, "rest_in_sweeps": 10.5625, "sweeps_to_first_converged": 30, "checks_per_step": 5, "damage_passes_per_step": 2, "refresh_limited_steps": 0, "quad_unmet_steps": 0, "restarts_per_step": 0, "phase_s": {"predict": 0.25, "broad_phase": 0.25, "narrow_phase": 1, "free_velocity": 0.25, "solve": 12, "update": 0.5, "thermal": 0.75}},
  "resolved": {
    "time.h": {"value": 1e-08, "unit": "s"},
    "title": {"value": "cell\ttest", "unit": ""},
    "output.contacts": {"value": false, "unit": ""},
    "solver.max_sweeps": {"value": 1000, "unit": "-"}
  }
}
)";
  CHECK(read_text(dir / "run.json") == expected);

  // Python's json module (Debian python3) parses it.
  if (fs::exists("/usr/bin/python3"))
    CHECK(run_shell("/usr/bin/python3 -c 'import json,sys; json.load(open(sys.argv[1]))' " +
                    (dir / "run.json").string()) == 0);

  // Escaping and numbers.
  CHECK(json_string("a\"b\\c\n\r\t\b\f\x01\x1f") == R"("a\"b\\c\n\r\t\b\f\u0001\u001f")");
  CHECK(json_string("\xc2\xb5m") == "\"\xc2\xb5m\"");  // UTF-8 passes through
  CHECK(json_number(std::numeric_limits<double>::quiet_NaN()) == "null");
  CHECK(json_number(std::numeric_limits<double>::infinity()) == "null");
  CHECK(json_number(0.1) == "0.1");
  CHECK(json_number(1.0 / 3.0) == "0.3333333333333333");
  CHECK(json_number(-2.5e-300) == "-2.5e-300");
  CHECK(to_string(RunStatus::numerical_failure) == "numerical_failure");
  CHECK(to_string(RunStatus::completed) == "completed");
  CHECK(to_string(RunStatus::running) == "running");
  CHECK(run_json_id(dir) == "0123456789abcdef");
  CHECK(new_run_id().size() == 16);
  CHECK(new_run_id() != new_run_id());

  // An empty resolved list still gives valid JSON.
  write_run_json(dir, RunInfo{"v", "d", "c", {}}, RunSummary{});
  CHECK(read_text(dir / "run.json").find("\"resolved\": {}\n}\n") != std::string::npos);
}
