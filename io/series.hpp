// The run's time series: series.csv, streamed to disk row by row (nothing kept in memory); run.h5's
// /series group is built from the file (read_series_blocks).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "io/hash.hpp"

namespace tribo::io {

// One time-series column: `name` is [A-Za-z0-9_]+ (a CSV header, an HDF5 dataset name, a Python
// identifier); `unit` is the SI unit text, "-" for dimensionless. The CSV header reads `name[unit]`.
struct Column {
  std::string name;
  std::string unit;
};

class SeriesWriter {
 public:
  // Checks the columns (valid names, unique, a unit each; std::invalid_argument otherwise). Touches no
  // file: series.csv is created when the first row comes (the directory must exist).
  SeriesWriter(std::filesystem::path dir, std::vector<Column> columns);
  ~SeriesWriter();
  SeriesWriter(const SeriesWriter&) = delete;
  SeriesWriter& operator=(const SeriesWriter&) = delete;

  // Appends one row (one value per column, `%.17g`, exact) with one write(2), so the row is in the file
  // (the kernel's) before this returns and survives the process. A row is all or nothing: when the write
  // fails (a full disk), the file is cut back to its last whole row and std::runtime_error says why.
  // Throws std::invalid_argument on a size mismatch. The file is created new: an existing series.csv,
  // or a link of that name, is replaced, never written through.
  void append(std::span<const double> row);

  // Continues the series.csv of a restarted run: cut back to its first `bytes` bytes (`rows` rows, the
  // checkpoint's), then appended to; with no rows at the checkpoint (the run had no series), a new file. Throws std::runtime_error when the file is shorter or its header
  // is not these columns'.
  // With `hash` (the checkpoint's hash()), the first `bytes` bytes must hash to it: otherwise another run
  // wrote them, and std::runtime_error says so before anything is changed.
  void resume(std::size_t rows, std::int64_t bytes, std::optional<std::uint64_t> hash = std::nullopt);

  const std::vector<Column>& columns() const { return columns_; }
  std::size_t rows() const { return rows_; }
  std::int64_t bytes() const { return size_; }  // whole lines in the file
  std::uint64_t hash() const { return hash_; }  // FNV-1a (64 bits) of those bytes
  std::filesystem::path csv_path() const { return dir_ / "series.csv"; }

 private:
  void open();
  std::string header() const;  // "name[unit],...\n"
  void write_whole(const std::string& text);

  std::filesystem::path dir_;
  std::vector<Column> columns_;
  std::size_t rows_ = 0;
  int fd_ = -1;
  std::int64_t size_ = 0;  // bytes of whole lines in the file
  std::uint64_t hash_ = fnv_offset;
  std::string line_;       // the row being formatted (its capacity reused)
};

// Reads a series.csv written by SeriesWriter in blocks of at most `block_rows` rows: `columns` gets the
// header's names and units, then `block(values)` is called per block with values[k] the block's values
// of column k. Memory: one block. Throws std::runtime_error naming the file and line on a malformed file.
void read_series_blocks(const std::filesystem::path& csv, std::size_t block_rows, std::vector<Column>& columns,
                        const std::function<void(const std::vector<std::vector<double>>& values)>& block);

}  // namespace tribo::io
