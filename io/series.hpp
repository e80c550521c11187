// The run's time series: series.csv written and flushed row by row, values kept for run.h5's /series group.
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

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
  // file: series.csv (and `dir` if missing) is created when the first row comes.
  SeriesWriter(std::filesystem::path dir, std::vector<Column> columns);

  // Appends one row (one value per column): written as `%.17g` and flushed (fflush) before returning, so
  // the row survives an interrupted run. Throws std::invalid_argument on a size mismatch,
  // std::runtime_error when the file cannot be written.
  void append(std::span<const double> row);

  const std::vector<Column>& columns() const { return columns_; }
  std::size_t rows() const { return rows_; }
  std::span<const double> column(std::size_t k) const { return values_.at(k); }  // values so far
  std::filesystem::path csv_path() const { return dir_ / "series.csv"; }

 private:
  void open();

  std::filesystem::path dir_;
  std::vector<Column> columns_;
  std::vector<std::vector<double>> values_;  // per column, one value per row
  std::size_t rows_ = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_{nullptr, std::fclose};
};

}  // namespace tribo::io
