// Packing files: CSV with units in the header and HDF5, read into metres; every error names file and line.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/disk_file.hpp"
#include "io/h5.hpp"
#include "io/utf8.hpp"

namespace fs = std::filesystem;
using namespace tribo::io;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(TRIBO_BINARY_DIR) / "test_disk_file" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The message read_disk_file throws for `path` ("" if it does not throw).
std::string error_of(const fs::path& path) {
  try {
    read_disk_file(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// An HDF5 file with root datasets x, y, r (and r's unit attribute when given).
fs::path write_h5(const fs::path& path, const std::vector<double>& x, const std::vector<double>& y,
                  const std::vector<double>& r, const std::string& r_unit = "") {
  h5::File file = h5::File::create(path);
  file.write("x", x);
  file.write("y", y);
  h5::Dataset rs = file.write("r", r);
  if (!r_unit.empty()) rs.set_attr("unit", r_unit);
  file.close();
  return path;
}

}  // namespace

TEST_CASE("disk file: CSV in mm or um converts to metres - column order, comments, CRLF", "[output][disk_file]") {
  const fs::path dir = fresh_dir("csv");

  // Millimetres, a comment, a blank line and spaces around values.
  const fs::path mm = write_text(dir / "mm.csv", "# a packing\nx[mm], y[mm], r[mm]\n1, 2, 0.5\n\n3.5, 4 ,0.019\n");
  const tribo::core::DiskSet a = read_disk_file(mm);
  REQUIRE(a.size() == 2);
  CHECK(a.x[0] == Approx(1.0e-3).epsilon(1e-15));
  CHECK(a.y[0] == Approx(2.0e-3).epsilon(1e-15));
  CHECK(a.r[0] == Approx(0.5e-3).epsilon(1e-15));
  CHECK(a.x[1] == Approx(3.5e-3).epsilon(1e-15));
  CHECK(a.y[1] == Approx(4.0e-3).epsilon(1e-15));
  CHECK(a.r[1] == Approx(0.019e-3).epsilon(1e-15));

  // Columns in any order, each its own unit, extra columns ignored, CRLF line ends.
  const fs::path mixed = write_text(dir / "mixed.csv", "r[um],id,x[m],y[cm]\r\n19,7,0.1,2\r\n");
  const tribo::core::DiskSet b = read_disk_file(mixed);
  REQUIRE(b.size() == 1);
  CHECK(b.r[0] == Approx(19e-6).epsilon(1e-15));
  CHECK(b.x[0] == 0.1);
  CHECK(b.y[0] == Approx(0.02).epsilon(1e-15));
}

TEST_CASE("disk file: CSV and HDF5 round trips are exact - HDF5 unit attribute honoured", "[output][disk_file]") {
  const fs::path dir = fresh_dir("round_trip");
  const tribo::core::DiskSet disks{{0.1, 1.0 / 3.0, 2.5e-4}, {0.0, -1.0e-5, 7.0 / 9.0}, {1.9e-5, 2.1e-5, 1.0 / 7.0}};

  // Written by write_disk_file, read back bit for bit in both formats.
  write_disk_file(dir / "p.csv", disks);
  write_disk_file(dir / "p.h5", disks);
  for (const char* name : {"p.csv", "p.h5"}) {
    INFO(name);
    const tribo::core::DiskSet back = read_disk_file(dir / name);
    CHECK(back.x == disks.x);
    CHECK(back.y == disks.y);
    CHECK(back.r == disks.r);
  }
  CHECK_FALSE(fs::exists(dir / "p.h5.tmp"));

  // An HDF5 file is recognised by its signature, whatever its extension; r given in mm.
  write_h5(dir / "packing.dat", {1.0}, {2.0}, {0.019}, "mm");
  const tribo::core::DiskSet c = read_disk_file(dir / "packing.dat");
  REQUIRE(c.size() == 1);
  CHECK(c.x[0] == 1.0);
  CHECK(c.r[0] == Approx(1.9e-5).epsilon(1e-15));
}

TEST_CASE("disk file: HDF5 as h5py writes it (float32 data, variable-length unit string)", "[output][disk_file]") {
  const fs::path dir = fresh_dir("h5py_style");
  const fs::path path = dir / "packing.h5";

  // Written through the raw C API the way h5py does: float32 datasets, a variable-length UTF-8 string.
  {
    h5::File file = h5::File::create(path);
    const std::vector<float> values = {1.5f, 2.0f};
    const hsize_t dims[1] = {2};
    h5::Handle space = h5::make_simple_space(dims);
    for (const char* name : {"x", "y", "r"}) {
      h5::Handle set(H5Dcreate2(file.id(), name, H5T_IEEE_F32LE, space.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                     H5Dclose);
      REQUIRE(set.valid());
      REQUIRE(H5Dwrite(set.id(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
      h5::Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
      REQUIRE(H5Tset_size(type.id(), H5T_VARIABLE) >= 0);
      REQUIRE(H5Tset_cset(type.id(), H5T_CSET_UTF8) >= 0);
      h5::Handle scalar = h5::make_scalar_space();
      h5::Handle attr(H5Acreate2(set.id(), "unit", type.id(), scalar.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
      const char* unit = "mm";
      REQUIRE(H5Awrite(attr.id(), type.id(), &unit) >= 0);
    }
    file.close();
  }
  const tribo::core::DiskSet disks = read_disk_file(path);
  REQUIRE(disks.size() == 2);
  CHECK(disks.x[0] == Approx(1.5e-3).epsilon(1e-15));
  CHECK(disks.r[1] == Approx(2.0e-3).epsilon(1e-15));
}

TEST_CASE("disk file: each CSV error names the file, the line and what is wrong", "[output][disk_file]") {
  const fs::path dir = fresh_dir("csv_errors");
  const auto err = [&dir](const std::string& name, const std::string& text) {
    return error_of(write_text(dir / name, text));
  };
  const std::string d = dir.string() + "/";

  CHECK(err("missing.csv", "x[mm],y[mm]\n1,2\n") ==
        d + "missing.csv:1: missing column 'r' (the header names x, y and r with units, e.g. x[mm],y[mm],r[mm])");
  CHECK(err("ragged.csv", "x[mm],y[mm],r[mm]\n1,2,3\n1,2\n") == d + "ragged.csv:3: expected 3 values, got 2");
  CHECK(err("zero_r.csv", "# c\nx[mm],y[mm],r[mm]\n1,2,0\n") == d + "zero_r.csv:3: r must be > 0, got '0'");
  CHECK(err("negative_r.csv", "x[mm],y[mm],r[mm]\n1,2,-0.5\n") == d + "negative_r.csv:2: r must be > 0, got '-0.5'");
  CHECK(err("nan.csv", "x[mm],y[mm],r[mm]\n1,nan,1\n") == d + "nan.csv:2: column 'y': 'nan' is not a finite number");
  CHECK(err("inf.csv", "x[mm],y[mm],r[mm]\ninf,1,1\n") == d + "inf.csv:2: column 'x': 'inf' is not a finite number");
  CHECK(err("text.csv", "x[mm],y[mm],r[mm]\n1,2,abc\n") == d + "text.csv:2: column 'r': 'abc' is not a number");
  CHECK(err("blank_value.csv", "x[mm],y[mm],r[mm]\n1,,1\n") == d + "blank_value.csv:2: column 'y': empty value");
  CHECK(err("no_unit.csv", "x,y,r\n1,2,3\n") == d + "no_unit.csv:1: column 'x' needs a length unit in brackets, e.g. x[mm]");
  CHECK(err("time_unit.csv", "x[mm],y[ms],r[mm]\n1,2,3\n") == d + "time_unit.csv:1: column 'y': unit 'ms' is not a length");
  CHECK_THAT(err("bad_unit.csv", "x[furlong],y[mm],r[mm]\n1,2,3\n"),
             Catch::StartsWith(d + "bad_unit.csv:1: column 'x': bad unit 'furlong': "));
  CHECK(err("duplicate.csv", "x[mm],y[mm],x[mm],r[mm]\n") == d + "duplicate.csv:1: duplicate column 'x'");
  CHECK(err("empty.csv", "\n# only a comment\n") == d + "empty.csv: empty packing file (expected a header x[mm],y[mm],r[mm])");
  CHECK(err("header_only.csv", "x[mm],y[mm],r[mm]\n") == d + "header_only.csv:1: no disks after the header");
  CHECK(error_of(dir / "absent.csv") == d + "absent.csv: cannot open the packing file");
}

TEST_CASE("disk file: each HDF5 error names the file, the dataset and the index", "[output][disk_file]") {
  const fs::path dir = fresh_dir("h5_errors");
  const std::string d = dir.string() + "/";

  // A missing dataset.
  {
    h5::File file = h5::File::create(dir / "no_r.h5");
    file.write("x", std::vector<double>{1.0});
    file.write("y", std::vector<double>{1.0});
    file.close();
  }
  CHECK(error_of(dir / "no_r.h5") == d + "no_r.h5: missing dataset 'r'");

  // Bad values, mismatched lengths, a 2D dataset, a non-length unit, no disks.
  CHECK(error_of(write_h5(dir / "neg.h5", {0, 1, 2, 3}, {0, 1, 2, 3}, {1, 1, 1, -1})) ==
        d + "neg.h5: r[3]: r must be > 0, got -1.000000");
  CHECK(error_of(write_h5(dir / "lengths.h5", {0, 1}, {0, 1}, {1})) ==
        d + "lengths.h5: datasets x, y, r differ in length (2, 2, 1)");
  CHECK(error_of(write_h5(dir / "unit.h5", {0}, {0}, {1}, "s")) == d + "unit.h5: dataset 'r': unit 's' is not a length");
  CHECK(error_of(write_h5(dir / "empty.h5", {}, {}, {})) == d + "empty.h5: no disks");
  {
    h5::File file = h5::File::create(dir / "two_d.h5");
    file.write_2d("x", std::vector<double>{1, 2}, 1, 2);
    file.close();
  }
  CHECK(error_of(dir / "two_d.h5") == d + "two_d.h5: dataset 'x' must be 1D");
}

TEST_CASE("disk file: declared sizes are bounded before reading, and only regular files are read",
          "[output][disk_file][faults]") {
  const fs::path dir = fresh_dir("disk_file_bounds");
  // Three chunked datasets of 2e8 declared, unwritten elements: a few kB on disk, 4.8 GB if read.
  const fs::path big = dir / "big.h5";
  {
    h5::File file = h5::File::create(big);
    const hsize_t dims[1] = {200000000}, chunk[1] = {4096};
    h5::Handle space = h5::make_simple_space(dims);
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    REQUIRE(H5Pset_chunk(dcpl.id(), 1, chunk) >= 0);
    for (const char* name : {"x", "y", "r"}) {
      h5::Handle set(H5Dcreate2(file.id(), name, H5T_IEEE_F64LE, space.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT),
                     H5Dclose);
      REQUIRE(set.valid());
    }
    file.close();
  }
  REQUIRE(fs::file_size(big) < 100000);
  try {
    read_disk_file(big, nullptr, 1000000);
    FAIL("a file declaring 2e8 disks was read");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == big.string() + ": dataset 'x' declares 200000000 disks, more than limits.memory allows (1000000)");
  }
  // A CSV longer than the bound stops at the first row past it.
  {
    std::ofstream csv(dir / "long.csv");
    csv << "x[m],y[m],r[m]\n";
    for (int k = 0; k < 5; ++k) csv << k << ",0,0.1\n";
  }
  try {
    read_disk_file(dir / "long.csv", nullptr, 3);
    FAIL("a CSV of 5 disks was read with a bound of 3");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == (dir / "long.csv").string() + ":5: more than 3 disks, more than limits.memory allows");
  }
  // A FIFO (it would block the reader) and a device (it would stream for ever) are refused unopened.
  const fs::path fifo = dir / "packing.fifo";
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  for (const fs::path& p : {fifo, fs::path("/dev/zero")}) {
    INFO(p);
    try {
      read_disk_file(p);
      FAIL("read a non-regular file");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()).find("not a regular file") != std::string::npos);
    }
  }
}

TEST_CASE("disk file: what a file says is echoed printable and short (no ANSI escapes, no megabytes)",
          "[output][disk_file][faults]") {
  CHECK(tribo::io::printable("ok \xc2\xb5m") == "ok \xc2\xb5m");
  CHECK(tribo::io::printable("\x1b[31mred\n\xff") == "?[31mred??");
  CHECK(tribo::io::printable(std::string(1000, 'x'), 10) == "xxxxxxxxxx... (1000 bytes)");
  // A unit attribute of an escape and a megabyte of text: the error names it in a line.
  const fs::path dir = fresh_dir("disk_file_echo");
  const fs::path path = dir / "packing.h5";
  {
    h5::File file = h5::File::create(path);
    for (const char* name : {"x", "y", "r"}) {
      file.write(name, std::vector<double>{1.0, 2.0}).set_attr("unit", std::string_view("\x1b[2J" + std::string(1 << 20, 'm')));
    }
    file.close();
  }
  try {
    read_disk_file(path);
    FAIL("a megabyte unit was accepted");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CHECK(what.find('\x1b') == std::string::npos);
    CHECK(what.size() < 600);
    CHECK(what.find("bad unit '?[2Jmmm") != std::string::npos);
  }
}

TEST_CASE("disk file: a dataset linked to another file or stored outside it is refused unread", "[output][disk_file][faults]") {
  const fs::path dir = fresh_dir("disk_file_links");
  const fs::path fifo = dir / "values.fifo";
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  // x an external link (to a file that need not exist); y, r plain.
  const fs::path linked = dir / "linked.h5";
  {
    h5::File file = h5::File::create(linked);
    REQUIRE(H5Lcreate_external(fifo.c_str(), "/x", file.id(), "x", H5P_DEFAULT, H5P_DEFAULT) >= 0);
    file.write("y", std::vector<double>{1.0});
    file.write("r", std::vector<double>{1.0});
    file.close();
  }
  CHECK_THROWS_WITH(read_disk_file(linked),
                    linked.string() + ": dataset 'x' is a link to elsewhere: a packing file holds its own data");
  // x with its values in external storage: the FIFO (reading it would block).
  const fs::path outside = dir / "outside.h5";
  {
    h5::File file = h5::File::create(outside);
    const hsize_t dims[1] = {1};
    h5::Handle space = h5::make_simple_space(dims);
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    REQUIRE(H5Pset_external(dcpl.id(), fifo.c_str(), 0, H5F_UNLIMITED) >= 0);
    h5::Handle set(H5Dcreate2(file.id(), "x", H5T_IEEE_F64LE, space.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT), H5Dclose);
    REQUIRE(set.valid());
    file.write("y", std::vector<double>{1.0});
    file.write("r", std::vector<double>{1.0});
    file.close();
  }
  CHECK_THROWS_WITH(read_disk_file(outside),
                    outside.string() + ": dataset 'x' is stored in other files: a packing file holds its own data");
}
