// RAII wrapper over the HDF5 C API: every negative return becomes a std::runtime_error naming call and object.
#include "io/h5.hpp"

#include <algorithm>

#include <cfenv>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace tribo::io::h5 {

namespace {

// Description of the deepest entry of HDF5's error stack (the root cause), then the stack is cleared.
std::string take_error_text() {
  std::string text;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* out) -> herr_t {
        if (e->desc != nullptr && e->desc[0] != '\0') *static_cast<std::string*>(out) = e->desc;
        return 0;
      },
      &text);
  H5Eclear2(H5E_DEFAULT);
  return text;
}

[[noreturn]] void fail(std::string_view call, std::string_view where) {
  std::string message = "HDF5 " + std::string(call) + " failed on " + std::string(where);
  const std::string cause = take_error_text();
  if (!cause.empty()) message += ": " + cause;
  throw std::runtime_error(message);
}

// Checks an id-returning call.
hid_t check_id(hid_t id, std::string_view call, std::string_view where) {
  if (id < 0) fail(call, where);
  return id;
}

// Checks a status-returning call.
void check(herr_t status, std::string_view call, std::string_view where) {
  if (status < 0) fail(call, where);
}

std::string child_name(const std::string& parent, const std::string& key) {
  if (!parent.empty() && parent.back() == '/') return parent + key;
  return parent + "/" + key;
}

// An attribute opened for reading, with its dataspace checked to hold one element.
Handle open_single_attr(hid_t object, const std::string& key, const std::string& where) {
  Handle attr(check_id(H5Aopen(object, key.c_str(), H5P_DEFAULT), "H5Aopen", where), H5Aclose);
  Handle space(check_id(H5Aget_space(attr.id()), "H5Aget_space", where), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.id()) != 1)
    throw std::runtime_error("HDF5 attribute " + where + " does not hold exactly one value");
  return attr;
}

// Creates (replacing any previous one) a scalar attribute and writes one value of `mem_type`.
void write_scalar_attr(hid_t object, const std::string& key, hid_t file_type, hid_t mem_type,
                       const void* value, const std::string& where) {
  const htri_t exists = H5Aexists(object, key.c_str());
  if (exists < 0) fail("H5Aexists", where);
  if (exists > 0) check(H5Adelete(object, key.c_str()), "H5Adelete", where);
  Handle space = make_scalar_space();
  Handle attr(check_id(H5Acreate2(object, key.c_str(), file_type, space.id(), H5P_DEFAULT, H5P_DEFAULT),
                       "H5Acreate2", where),
              H5Aclose);
  check(H5Awrite(attr.id(), mem_type, value), "H5Awrite", where);
}

// Creates a dataset of `mem_type` elements over `dims` and writes `data` (skipped when empty).
Handle write_dataset(hid_t parent, const std::string& key, hid_t mem_type, std::span<const hsize_t> dims,
                     const void* data, bool empty, const std::string& where) {
  Handle space = make_simple_space(dims);
  Handle set(check_id(H5Dcreate2(parent, key.c_str(), mem_type, space.id(), H5P_DEFAULT, H5P_DEFAULT,
                                 H5P_DEFAULT),
                      "H5Dcreate2", where),
             H5Dclose);
  if (!empty) check(H5Dwrite(set.id(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite", where);
  return set;
}

}  // namespace

// --- library start-up ---
void init() {
  static const bool started = [] {
    // HDF5 computes floating-point limits at start-up, which trips FE_INVALID/FE_OVERFLOW traps when a
    // caller (the tests) enabled them: mask every trap around H5open, then restore the caller's set.
    const int saved = fegetexcept();
    fedisableexcept(FE_ALL_EXCEPT);
    // No HDF5 clean-up at exit: after a failed close (a full disk) HDF5 keeps the broken file in its tables
    // and its exit handler then crashes on it (H5F__close_cb, HDF5 1.10). Every file is closed explicitly
    // (strong close degree), so there is nothing for the handler to do.
    H5dont_atexit();
    const herr_t status = H5open();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    feclearexcept(FE_ALL_EXCEPT);
    if (saved > 0) feenableexcept(saved);
    if (status < 0) throw std::runtime_error("HDF5 H5open failed");
    return true;
  }();
  (void)started;
}

// --- handles ---
Handle::Handle(Handle&& other) noexcept
    : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    if (valid() && closer_ != nullptr) closer_(id_);
    id_ = std::exchange(other.id_, H5I_INVALID_HID);
    closer_ = other.closer_;
  }
  return *this;
}

Handle::~Handle() {
  if (valid() && closer_ != nullptr) {
    closer_(id_);
    H5Eclear2(H5E_DEFAULT);
  }
}

void Handle::close(std::string_view what) {
  if (!valid()) return;
  const hid_t id = std::exchange(id_, H5I_INVALID_HID);
  if (closer_ != nullptr) check(closer_(id), "close", what);
}

Handle make_scalar_space() {
  init();
  return Handle(check_id(H5Screate(H5S_SCALAR), "H5Screate", "scalar dataspace"), H5Sclose);
}

Handle make_simple_space(std::span<const hsize_t> dims) {
  init();
  return Handle(check_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                         "H5Screate_simple", "dataspace"),
                H5Sclose);
}

Handle make_string_type(std::size_t length) {
  init();
  Handle type(check_id(H5Tcopy(H5T_C_S1), "H5Tcopy", "string type"), H5Tclose);
  check(H5Tset_size(type.id(), length == 0 ? 1 : length), "H5Tset_size", "string type");
  check(H5Tset_strpad(type.id(), H5T_STR_NULLTERM), "H5Tset_strpad", "string type");
  check(H5Tset_cset(type.id(), H5T_CSET_UTF8), "H5Tset_cset", "string type");
  return type;
}

// --- attributes ---
void Object::set_attr(const std::string& key, std::string_view value) {
  // Variable-length UTF-8 string (h5py reads it as str, fixed-length ones as bytes).
  const std::string where = name_ + "@" + key;
  const std::string text(value);
  const char* data = text.c_str();
  Handle type(check_id(H5Tcopy(H5T_C_S1), "H5Tcopy", where), H5Tclose);
  check(H5Tset_size(type.id(), H5T_VARIABLE), "H5Tset_size", where);
  check(H5Tset_cset(type.id(), H5T_CSET_UTF8), "H5Tset_cset", where);
  write_scalar_attr(id(), key, type.id(), type.id(), &data, where);
}

void Object::set_attr(const std::string& key, double value) {
  write_scalar_attr(id(), key, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, name_ + "@" + key);
}

void Object::set_attr(const std::string& key, std::int64_t value) {
  write_scalar_attr(id(), key, H5T_STD_I64LE, H5T_NATIVE_INT64, &value, name_ + "@" + key);
}

bool Object::has_attr(const std::string& key) const {
  const htri_t exists = H5Aexists(id(), key.c_str());
  if (exists < 0) fail("H5Aexists", name_ + "@" + key);
  return exists > 0;
}

std::string Object::attr_string(const std::string& key) const {
  const std::string where = name_ + "@" + key;
  Handle attr = open_single_attr(id(), key, where);
  Handle file_type(check_id(H5Aget_type(attr.id()), "H5Aget_type", where), H5Tclose);
  if (H5Tget_class(file_type.id()) != H5T_STRING)
    throw std::runtime_error("HDF5 attribute " + where + " is not a string");
  const htri_t variable = H5Tis_variable_str(file_type.id());
  if (variable < 0) fail("H5Tis_variable_str", where);

  // Variable-length: HDF5 allocates the text, we copy and free it.
  if (variable > 0) {
    Handle mem_type(check_id(H5Tcopy(H5T_C_S1), "H5Tcopy", where), H5Tclose);
    check(H5Tset_size(mem_type.id(), H5T_VARIABLE), "H5Tset_size", where);
    check(H5Tset_cset(mem_type.id(), H5Tget_cset(file_type.id())), "H5Tset_cset", where);
    char* text = nullptr;
    check(H5Aread(attr.id(), mem_type.id(), &text), "H5Aread", where);
    std::string value = text != nullptr ? text : "";
    H5free_memory(text);
    return value;
  }

  // Fixed-length: read the bytes as stored, then drop the padding.
  const std::size_t size = H5Tget_size(file_type.id());
  if (size == 0) fail("H5Tget_size", where);
  std::string value(size, '\0');
  check(H5Aread(attr.id(), file_type.id(), value.data()), "H5Aread", where);
  const H5T_str_t pad = H5Tget_strpad(file_type.id());
  const std::size_t end = value.find('\0');
  if (end != std::string::npos) value.resize(end);
  if (pad == H5T_STR_SPACEPAD) value.erase(value.find_last_not_of(' ') + 1);
  return value;
}

double Object::attr_double(const std::string& key) const {
  const std::string where = name_ + "@" + key;
  Handle attr = open_single_attr(id(), key, where);
  double value = 0.0;
  check(H5Aread(attr.id(), H5T_NATIVE_DOUBLE, &value), "H5Aread", where);
  return value;
}

std::int64_t Object::attr_int64(const std::string& key) const {
  const std::string where = name_ + "@" + key;
  Handle attr = open_single_attr(id(), key, where);
  std::int64_t value = 0;
  check(H5Aread(attr.id(), H5T_NATIVE_INT64, &value), "H5Aread", where);
  return value;
}

// --- datasets ---
std::vector<hsize_t> Dataset::dims() const {
  Handle space(check_id(H5Dget_space(id()), "H5Dget_space", name_), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 0) fail("H5Sget_simple_extent_ndims", name_);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) check(H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr), "H5Sget_simple_extent_dims", name_);
  return dims;
}

H5T_class_t Dataset::type_class() const {
  Handle type(check_id(H5Dget_type(id()), "H5Dget_type", name_), H5Tclose);
  const H5T_class_t type_class = H5Tget_class(type.id());
  if (type_class == H5T_NO_CLASS) fail("H5Tget_class", name_);
  return type_class;
}

std::size_t Dataset::element_size() const {
  Handle type(check_id(H5Dget_type(id()), "H5Dget_type", name_), H5Tclose);
  const std::size_t size = H5Tget_size(type.id());
  if (size == 0) fail("H5Tget_size", name_);
  return size;
}

namespace {
// Number of elements of a dataset of any rank.
std::size_t element_count(const std::vector<hsize_t>& dims) {
  std::size_t n = 1;
  for (const hsize_t d : dims) n *= static_cast<std::size_t>(d);
  return n;
}
}  // namespace

std::vector<double> Dataset::read_doubles() const {
  std::vector<double> values(element_count(dims()));
  if (!values.empty())
    check(H5Dread(id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "H5Dread", name_);
  return values;
}

std::vector<std::int32_t> Dataset::read_int32() const {
  std::vector<std::int32_t> values(element_count(dims()));
  if (!values.empty())
    check(H5Dread(id(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "H5Dread", name_);
  return values;
}

// --- groups ---
Group Group::create_group(const std::string& key) {
  const std::string where = child_name(name_, key);
  return Group(Handle(check_id(H5Gcreate2(id(), key.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                               "H5Gcreate2", where),
                      H5Gclose),
               where);
}

Group Group::open_group(const std::string& key) const {
  const std::string where = child_name(name_, key);
  return Group(Handle(check_id(H5Gopen2(id(), key.c_str(), H5P_DEFAULT), "H5Gopen2", where), H5Gclose), where);
}

bool Group::has(const std::string& key) const {
  if (key.empty() || key.find('/') != std::string::npos)
    throw std::invalid_argument("h5::Group::has takes a plain name, got '" + key + "'");
  const htri_t exists = H5Lexists(id(), key.c_str(), H5P_DEFAULT);
  if (exists < 0) fail("H5Lexists", child_name(name_, key));
  return exists > 0;
}

bool Group::is_hard_link(const std::string& key) const {
  H5L_info_t info;
  if (H5Lget_info(id(), key.c_str(), &info, H5P_DEFAULT) < 0) fail("H5Lget_info", child_name(name_, key));
  return info.type == H5L_TYPE_HARD;
}

bool Dataset::stored_outside() const {
  Handle dcpl(check_id(H5Dget_create_plist(id()), "H5Dget_create_plist", name()), H5Pclose);
  const int count = H5Pget_external_count(dcpl.id());
  if (count < 0) fail("H5Pget_external_count", name());
  return count > 0;
}

Dataset Group::open_dataset(const std::string& key) const {
  const std::string where = child_name(name_, key);
  return Dataset(Handle(check_id(H5Dopen2(id(), key.c_str(), H5P_DEFAULT), "H5Dopen2", where), H5Dclose), where);
}

Dataset Group::write(const std::string& key, std::span<const double> values) {
  const std::string where = child_name(name_, key);
  const hsize_t dims[1] = {values.size()};
  return Dataset(write_dataset(id(), key, H5T_NATIVE_DOUBLE, dims, values.data(), values.empty(), where), where);
}

Dataset Group::write(const std::string& key, std::span<const std::int32_t> values) {
  const std::string where = child_name(name_, key);
  const hsize_t dims[1] = {values.size()};
  return Dataset(write_dataset(id(), key, H5T_NATIVE_INT32, dims, values.data(), values.empty(), where), where);
}

namespace {

template <class T>
Handle write_2d_of(hid_t group, const std::string& where, const std::string& key, std::span<const T> values,
                   hid_t type, hsize_t rows, hsize_t cols) {
  if (values.size() != rows * cols)
    throw std::invalid_argument("h5 write_2d " + where + ": " + std::to_string(values.size()) +
                                " values for " + std::to_string(rows) + " x " + std::to_string(cols));
  const hsize_t dims[2] = {rows, cols};
  return write_dataset(group, key, type, dims, values.data(), values.empty(), where);
}

}  // namespace

Dataset Group::write_2d(const std::string& key, std::span<const double> values, hsize_t rows, hsize_t cols) {
  const std::string where = child_name(name_, key);
  return Dataset(write_2d_of(id(), where, key, values, H5T_NATIVE_DOUBLE, rows, cols), where);
}

Dataset Group::write_2d(const std::string& key, std::span<const std::int32_t> values, hsize_t rows, hsize_t cols) {
  const std::string where = child_name(name_, key);
  return Dataset(write_2d_of(id(), where, key, values, H5T_NATIVE_INT32, rows, cols), where);
}

Dataset Group::create_growing(const std::string& key, hsize_t chunk) {
  const std::string where = child_name(name_, key);
  const hsize_t dims[1] = {0}, max_dims[1] = {H5S_UNLIMITED}, chunk_dims[1] = {std::max<hsize_t>(1, chunk)};
  Handle space(check_id(H5Screate_simple(1, dims, max_dims), "H5Screate_simple", where), H5Sclose);
  Handle dcpl(check_id(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate", where), H5Pclose);
  check(H5Pset_chunk(dcpl.id(), 1, chunk_dims), "H5Pset_chunk", where);
  // A chunk cache of two chunks (HDF5's default is 1 MiB per dataset): appending only touches the last.
  Handle dapl(check_id(H5Pcreate(H5P_DATASET_ACCESS), "H5Pcreate", where), H5Pclose);
  check(H5Pset_chunk_cache(dapl.id(), 101, 2 * chunk_dims[0] * sizeof(double), 1.0), "H5Pset_chunk_cache", where);
  return Dataset(Handle(check_id(H5Dcreate2(id(), key.c_str(), H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT, dcpl.id(),
                                            dapl.id()),
                                 "H5Dcreate2", where),
                        H5Dclose),
                 where);
}

void Dataset::append(std::span<const double> values) {
  if (values.empty()) return;
  const std::vector<hsize_t> old = dims();
  if (old.size() != 1) throw std::invalid_argument("h5 append " + name_ + ": not a 1D dataset");
  const hsize_t size[1] = {old[0] + values.size()}, start[1] = {old[0]}, count[1] = {values.size()};
  check(H5Dset_extent(id(), size), "H5Dset_extent", name_);
  Handle file_space(check_id(H5Dget_space(id()), "H5Dget_space", name_), H5Sclose);
  check(H5Sselect_hyperslab(file_space.id(), H5S_SELECT_SET, start, nullptr, count, nullptr), "H5Sselect_hyperslab",
        name_);
  Handle mem_space(check_id(H5Screate_simple(1, count, nullptr), "H5Screate_simple", name_), H5Sclose);
  check(H5Dwrite(id(), H5T_NATIVE_DOUBLE, mem_space.id(), file_space.id(), H5P_DEFAULT, values.data()), "H5Dwrite",
        name_);
}

// --- files ---
namespace {
// File access with the "strong" close degree: closing the file closes whatever is still open in it, so
// the file is complete on disk when File::close returns and no id outlives it.
Handle strong_close_access() {
  Handle fapl(check_id(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate", "file access list"), H5Pclose);
  check(H5Pset_fclose_degree(fapl.id(), H5F_CLOSE_STRONG), "H5Pset_fclose_degree", "file access list");
  return fapl;
}
}  // namespace

File File::create(const std::filesystem::path& path) {
  init();
  Handle fapl = strong_close_access();
  const std::string where = path.string() + ":/";
  return File(Handle(check_id(H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl.id()), "H5Fcreate",
                              where),
                     H5Fclose),
              where);
}

File File::create(const std::filesystem::path& path, std::size_t userblock) {
  init();
  Handle fapl = strong_close_access();
  const std::string where = path.string() + ":/";
  Handle fcpl(check_id(H5Pcreate(H5P_FILE_CREATE), "H5Pcreate", "file creation list"), H5Pclose);
  check(H5Pset_userblock(fcpl.id(), static_cast<hsize_t>(userblock)), "H5Pset_userblock", where);
  return File(Handle(check_id(H5Fcreate(path.c_str(), H5F_ACC_EXCL, fcpl.id(), fapl.id()), "H5Fcreate", where),
                     H5Fclose),
              where);
}

File File::open_read(const std::filesystem::path& path) {
  init();
  Handle fapl = strong_close_access();
  const std::string where = path.string() + ":/";
  return File(Handle(check_id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.id()), "H5Fopen", where), H5Fclose),
              where);
}

void File::close() { handle_.close(name_); }

bool is_hdf5(const std::filesystem::path& path) {
  init();
#if H5_VERSION_GE(1, 12, 0)
  const htri_t result = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
  const htri_t result = H5Fis_hdf5(path.c_str());
#endif
  H5Eclear2(H5E_DEFAULT);
  return result > 0;
}

}  // namespace tribo::io::h5
