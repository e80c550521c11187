// Thin RAII wrapper over the HDF5 C API: handles that close themselves, 1D datasets, scalar attributes.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tribo::io::h5 {

// Initializes the library once per process (idempotent, thread-safe): H5open with floating-point traps
// masked (HDF5 probes float limits when it starts) and the automatic error-stack printing switched off,
// since every failure becomes a std::runtime_error instead. Every wrapper entry point calls it.
void init();

// An owned hid_t, closed with the matching H5*close when the handle dies. Move-only.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle();

  hid_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports a failure (the destructor closes silently).
  void close(std::string_view what);

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Dataspace and datatype handles.
Handle make_scalar_space();
Handle make_simple_space(std::span<const hsize_t> dims);
Handle make_string_type(std::size_t length);  // fixed-length, null-terminated, UTF-8

// Something attributes can hang on: a file (its root group), a group or a dataset.
class Object {
 public:
  hid_t id() const { return handle_.id(); }
  const std::string& name() const { return name_; }  // file and path, for error messages

  void set_attr(const std::string& key, std::string_view value);
  void set_attr(const std::string& key, double value);
  void set_attr(const std::string& key, std::int64_t value);
  bool has_attr(const std::string& key) const;
  // Reads fixed- or variable-length string attributes (h5py writes the latter).
  std::string attr_string(const std::string& key) const;
  double attr_double(const std::string& key) const;
  std::int64_t attr_int64(const std::string& key) const;

 protected:
  Object(Handle handle, std::string name) : handle_(std::move(handle)), name_(std::move(name)) {}
  Handle handle_;
  std::string name_;
};

class Dataset : public Object {
 public:
  std::vector<hsize_t> dims() const;
  // Stored element type: its class (H5T_FLOAT, H5T_INTEGER, ...) and size in bytes.
  H5T_class_t type_class() const;
  std::size_t element_size() const;
  // Whether its values are stored in other files (HDF5's external storage): they could be a FIFO or a device.
  bool stored_outside() const;
  // The whole dataset converted to double / int32 (HDF5 converts from the stored type).
  std::vector<double> read_doubles() const;
  std::vector<std::int32_t> read_int32() const;
  // Appends to a 1D dataset made by Group::create_growing.
  void append(std::span<const double> values);

 private:
  friend class Group;
  Dataset(Handle handle, std::string name) : Object(std::move(handle), std::move(name)) {}
};

class Group : public Object {
 public:
  Group create_group(const std::string& key);
  Group open_group(const std::string& key) const;
  // True when a link of that name exists directly in this group.
  bool has(const std::string& key) const;
  // Whether `key` is a hard link in this file, not a link to another file or a path (H5L_TYPE_SOFT,
  // H5L_TYPE_EXTERNAL): what a reader may follow without opening anything else.
  bool is_hard_link(const std::string& key) const;
  Dataset open_dataset(const std::string& key) const;

  // 1D datasets (length may be 0) and row-major rows x cols datasets.
  Dataset write(const std::string& key, std::span<const double> values);
  Dataset write(const std::string& key, std::span<const std::int32_t> values);
  Dataset write_2d(const std::string& key, std::span<const double> values, hsize_t rows, hsize_t cols);
  Dataset write_2d(const std::string& key, std::span<const std::int32_t> values, hsize_t rows, hsize_t cols);
  // An empty 1D double dataset that grows by Dataset::append, stored in chunks of `chunk` values.
  Dataset create_growing(const std::string& key, hsize_t chunk);

 protected:
  Group(Handle handle, std::string name) : Object(std::move(handle), std::move(name)) {}
};

// A file is also its root group ("/"): groups, datasets and attributes can be created on it directly.
class File : public Group {
 public:
  static File create(const std::filesystem::path& path);  // a new file: fails if `path` exists (or is a link)
  // The same, with the first `userblock` bytes (a power of 2, at least 512) left to the caller (HDF5's user
  // block: the library skips them on open).
  static File create(const std::filesystem::path& path, std::size_t userblock);
  static File open_read(const std::filesystem::path& path);
  // Closes the file now, reporting failure; use before renaming a file just written.
  void close();

 private:
  File(Handle handle, std::string name) : Group(std::move(handle), std::move(name)) {}
};

// True when the file starts with the HDF5 signature.
bool is_hdf5(const std::filesystem::path& path);

}  // namespace tribo::io::h5
