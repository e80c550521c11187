// Time-series writer: CSV with units in the header, one flushed row per output.
#include "io/series.hpp"

#include <cerrno>
#include <cstring>
#include <set>
#include <stdexcept>

namespace tribo::io {

namespace {

bool valid_name(const std::string& name) {
  if (name.empty()) return false;
  for (const char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

bool valid_unit(const std::string& unit) {
  if (unit.empty()) return false;
  for (const char c : unit)
    if (c == ',' || c == '[' || c == ']' || c == '\n' || c == '\r' || c == '"') return false;
  return true;
}

}  // namespace

SeriesWriter::SeriesWriter(std::filesystem::path dir, std::vector<Column> columns)
    : dir_(std::move(dir)), columns_(std::move(columns)), values_(columns_.size()) {
  // Every column must be usable as a CSV header entry and an HDF5 dataset name.
  if (columns_.empty()) throw std::invalid_argument("time series: no columns");
  std::set<std::string> seen;
  for (const Column& c : columns_) {
    if (!valid_name(c.name))
      throw std::invalid_argument("time series: column name '" + c.name + "' must be [A-Za-z0-9_]+");
    if (!valid_unit(c.unit))
      throw std::invalid_argument("time series: column '" + c.name + "' needs a unit without , [ ] or quotes ('-' if dimensionless)");
    if (!seen.insert(c.name).second)
      throw std::invalid_argument("time series: duplicate column '" + c.name + "'");
  }
}

void SeriesWriter::open() {
  // Create the file and write the header `name[unit],...`.
  std::filesystem::create_directories(dir_);
  const std::filesystem::path path = csv_path();
  file_.reset(std::fopen(path.c_str(), "w"));
  if (!file_) throw std::runtime_error("cannot create " + path.string() + ": " + std::strerror(errno));
  std::string header;
  for (std::size_t k = 0; k < columns_.size(); ++k) {
    if (k > 0) header += ',';
    header += columns_[k].name + "[" + columns_[k].unit + "]";
  }
  header += '\n';
  if (std::fputs(header.c_str(), file_.get()) < 0)
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
}

void SeriesWriter::append(std::span<const double> row) {
  if (row.size() != columns_.size())
    throw std::invalid_argument("time series: row of " + std::to_string(row.size()) + " values for " +
                                std::to_string(columns_.size()) + " columns");
  if (!file_) open();

  // Write the row, %.17g round-trips every double exactly; then flush so it is on disk already.
  for (std::size_t k = 0; k < row.size(); ++k) {
    if (std::fprintf(file_.get(), k == 0 ? "%.17g" : ",%.17g", row[k]) < 0)
      throw std::runtime_error("cannot write " + csv_path().string() + ": " + std::strerror(errno));
  }
  if (std::fputc('\n', file_.get()) == EOF || std::fflush(file_.get()) != 0)
    throw std::runtime_error("cannot write " + csv_path().string() + ": " + std::strerror(errno));

  // Keep the values for run.h5.
  for (std::size_t k = 0; k < row.size(); ++k) values_[k].push_back(row[k]);
  ++rows_;
}

}  // namespace tribo::io
