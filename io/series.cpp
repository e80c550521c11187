// Time-series writer: CSV with units in the header, one flushed row per output.
#include "io/series.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <cstring>
#include <set>
#include <stdexcept>
#include <vector>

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
    : dir_(std::move(dir)), columns_(std::move(columns)) {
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

std::string SeriesWriter::header() const {
  std::string text;
  for (std::size_t k = 0; k < columns_.size(); ++k) text += (k > 0 ? "," : "") + columns_[k].name + "[" + columns_[k].unit + "]";
  return text + '\n';
}

SeriesWriter::~SeriesWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void SeriesWriter::write_whole(const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      // Keep the file whole: cut a partial line.
      if (done > 0 && ::ftruncate(fd_, static_cast<off_t>(size_)) == 0) ::lseek(fd_, size_, SEEK_SET);
      throw std::runtime_error("cannot write " + csv_path().string() + ": " + std::strerror(err));
    }
    done += static_cast<std::size_t>(n);
  }
  size_ += static_cast<std::int64_t>(text.size());
  hash_ = fnv1a(hash_, text.data(), text.size());
}

void SeriesWriter::open() {
  // A new file: whatever is at the path (an old series, a link) is removed first, and O_EXCL|O_NOFOLLOW
  // make sure the file opened is the one created here.
  const std::filesystem::path path = csv_path();
  if (::unlink(path.c_str()) != 0 && errno != ENOENT)
    throw std::runtime_error("cannot replace " + path.string() + ": " + std::strerror(errno));
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC | O_APPEND, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create " + path.string() + ": " + std::strerror(errno));
  write_whole(header());
}

void SeriesWriter::resume(std::size_t rows, std::int64_t bytes, std::optional<std::uint64_t> hash) {
  if (rows == 0 && bytes == 0) return;  // no series before the checkpoint: a new one from the first row
  const std::filesystem::path path = csv_path();
  fd_ = ::open(path.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC | O_APPEND);
  if (fd_ < 0) throw std::runtime_error("cannot reopen " + path.string() + " to continue it: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || st.st_size < bytes) {
    throw std::runtime_error(path.string() + " is shorter than at the checkpoint (" + std::to_string(bytes) +
                             " bytes): it cannot be continued");
  }
  const std::string expected = header();
  std::string head(expected.size(), '\0');
  if (::pread(fd_, head.data(), head.size(), 0) != static_cast<ssize_t>(head.size()) || head != expected)
    throw std::runtime_error(path.string() + ": its columns are not this run's: it cannot be continued");
  // The prefix the checkpoint covers, byte for byte (by its hash): another run's rows are not cut or continued.
  std::uint64_t h = fnv_offset;
  std::vector<char> block(1 << 16);
  for (std::int64_t at = 0; at < bytes;) {
    const std::size_t want = static_cast<std::size_t>(std::min<std::int64_t>(bytes - at, static_cast<std::int64_t>(block.size())));
    const ssize_t n = ::pread(fd_, block.data(), want, at);
    if (n <= 0) throw std::runtime_error("cannot read " + path.string() + ": " + std::strerror(n < 0 ? errno : EIO));
    h = fnv1a(h, block.data(), static_cast<std::size_t>(n));
    at += n;
  }
  if (hash && h != *hash) {
    throw std::runtime_error(path.string() + ": its first " + std::to_string(bytes) + " bytes (" + std::to_string(rows) +
                             " rows) are not the rows the checkpoint covers (another run wrote them): it cannot be continued");
  }
  if (::ftruncate(fd_, bytes) != 0)
    throw std::runtime_error("cannot cut " + path.string() + " back to the checkpoint: " + std::strerror(errno));
  size_ = bytes;
  rows_ = rows;
  hash_ = h;
}

void SeriesWriter::append(std::span<const double> row) {
  if (row.size() != columns_.size())
    throw std::invalid_argument("time series: row of " + std::to_string(row.size()) + " values for " +
                                std::to_string(columns_.size()) + " columns");
  if (fd_ < 0) open();
  // %.17g round-trips every double exactly.
  line_.clear();
  char buf[40];
  for (std::size_t k = 0; k < row.size(); ++k) {
    const int n = std::snprintf(buf, sizeof buf, k == 0 ? "%.17g" : ",%.17g", row[k]);
    line_.append(buf, static_cast<std::size_t>(n));
  }
  line_ += '\n';
  write_whole(line_);
  ++rows_;
}

void read_series_blocks(const std::filesystem::path& csv, std::size_t block_rows, std::vector<Column>& columns,
                        const std::function<void(const std::vector<std::vector<double>>& values)>& block) {
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + csv.string());
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(csv.string() + ": no header");
  columns.clear();
  for (std::size_t start = 0; start <= line.size();) {
    const std::size_t comma = std::min(line.find(',', start), line.size());
    const std::string field = line.substr(start, comma - start);
    const std::size_t open = field.find('[');
    if (open == std::string::npos || field.back() != ']')
      throw std::runtime_error(csv.string() + ":1: header field '" + field + "' is not name[unit]");
    columns.push_back({field.substr(0, open), field.substr(open + 1, field.size() - open - 2)});
    start = comma + 1;
  }
  std::vector<std::vector<double>> values(columns.size());
  for (auto& v : values) v.reserve(std::min<std::size_t>(block_rows, 4096));
  auto flush = [&] {
    if (!values.front().empty()) block(values);
    for (auto& v : values) v.clear();
  };
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    const char* p = line.data();
    const char* end = line.data() + line.size();
    for (std::size_t k = 0; k < columns.size(); ++k) {
      double v = 0.0;
      auto r = std::from_chars(p, end, v);
      if (r.ec == std::errc::result_out_of_range) {
        // A subnormal (%.17g writes them exactly): from_chars leaves v alone, strtod gives it.
        const std::string token(p, r.ptr);
        v = std::strtod(token.c_str(), nullptr);
        r.ec = std::errc();
      }
      if (r.ec != std::errc() || (k + 1 < columns.size() ? (r.ptr == end || *r.ptr != ',') : r.ptr != end))
        throw std::runtime_error(csv.string() + ":" + std::to_string(line_no) + ": malformed row");
      values[k].push_back(v);
      p = r.ptr + 1;
    }
    if (values.front().size() >= block_rows) flush();
  }
  flush();
}

}  // namespace tribo::io
