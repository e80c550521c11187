// A user's packing on disk: CSV or HDF5 files of disk centres and radii (x, y, r), read into a core::DiskSet.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "core/packing.hpp"

namespace tribo::io {

// Reads a packing. HDF5 files (recognised by their signature, whatever the extension) hold root datasets
// x, y, r, 1D and of equal length, in metres, or in the length unit of their optional string attribute
// `unit` ("mm"). Anything else is read as CSV: blank lines and lines starting with '#' are skipped; the
// first other line is the header, naming columns x, y, r each with a length unit in brackets
// (`x[mm],y[mm],r[mm]`, any unit io::parse_quantity knows), in any order; other columns are ignored.
// Every row has as many values as the header. Values are converted to metres.
// Errors (unreadable file, missing or duplicate column, bad unit, ragged row, non-number, NaN or
// infinity, r <= 0, no disks) throw std::runtime_error "file:line: what is wrong" (HDF5: "file: r[3]: ...").
//
// The cell a packing was made for, when its file says so: a prepared sample (docs/model.md §6) is an HDF5
// packing file with root attributes `width` and `height` (m): the period and the distance between the
// centre lines of the two wall rows it was compacted between. 0 when the file does not say.
//
// A prepared sample also holds its walls' disks as compacted (rough walls reload as they were): groups
// `walls/lower` and `walls/upper`, each with datasets x, y, r in metres, in the sample's frame.
struct PackingGeometry {
  double width = 0.0;   // m
  double height = 0.0;  // m
  std::string source;   // root attribute `source`: what made the file (written; read back as found)
  std::array<core::DiskSet, 2> walls;  // m, lower then upper; empty when the file has none
};
// At most `max_disks` disks (a file declaring more is refused before its values are allocated, so that the
// deck's limits.memory holds); a path that is not a regular file (a FIFO, a device) is refused unopened.
core::DiskSet read_disk_file(const std::filesystem::path& path, PackingGeometry* geometry = nullptr,
                             std::size_t max_disks = static_cast<std::size_t>(-1));

// Writes a packing atomically: a ".csv" path as CSV `x[m],y[m],r[m]` with %.17g values (exact round
// trip); any other path as HDF5 with datasets x, y, r (attribute unit = "m") and, with `geometry`, the root
// attributes width, height and source (a CSV path with a geometry is refused: std::invalid_argument).
void write_disk_file(const std::filesystem::path& path, const core::DiskSet& disks,
                     const PackingGeometry* geometry = nullptr);

}  // namespace tribo::io
