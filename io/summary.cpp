// run.h5 (provenance, resolved deck, time series) and run.json (summary), both written atomically.
#include "io/summary.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>

#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/hash.hpp"
#include "io/utf8.hpp"

namespace tribo::io {

// --- run.h5 ---
void write_run_h5(const std::filesystem::path& dir, const RunInfo& info, const SeriesWriter* series) {
  replace_file_atomic(dir / "run.h5", [&](const std::filesystem::path& tmp) {
    h5::File file = h5::File::create(tmp);

    // Provenance on the root group.
    file.set_attr("version", info.version);
    file.set_attr("deck", info.deck_path);
    file.set_attr("command_line", info.command_line);

    // The resolved deck: one attribute per key, "value unit".
    h5::Group deck = file.create_group("deck");
    for (const ResolvedValue& entry : info.resolved)
      deck.set_attr(entry.path, entry.unit.empty() ? entry.value : entry.value + " " + entry.unit);

    // The time series, one dataset per column, streamed from series.csv in blocks (the series is never
    // whole in memory).
    if (series != nullptr) {
      h5::Group group = file.create_group("series");
      std::vector<h5::Dataset> sets;
      // Chunks of up to 4096 rows, no larger than the series (a chunk is allocated whole).
      const hsize_t chunk = std::clamp<hsize_t>(series->rows(), 1, 4096);
      for (const Column& c : series->columns()) {
        sets.push_back(group.create_growing(c.name, chunk));
        sets.back().set_attr("unit", c.unit);
      }
      if (series->rows() > 0) {
        std::vector<Column> columns;
        read_series_blocks(series->csv_path(), 4096, columns, [&](const std::vector<std::vector<double>>& values) {
          if (values.size() != sets.size())
            throw std::runtime_error(series->csv_path().string() + ": not the run's columns");
          for (std::size_t k = 0; k < sets.size(); ++k) sets[k].append(values[k]);
        });
      }
    }
    file.close();
  });
}

// --- JSON ---
std::string new_run_id() {
  std::random_device device;
  std::uint64_t v = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  v ^= static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  v ^= static_cast<std::uint64_t>(getpid()) << 17;
  return hex16(v);
}

std::string run_json_value(const std::filesystem::path& dir, std::string_view key) {
  std::ifstream in(dir / "run.json", std::ios::binary);
  if (!in) return {};
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // (the summary's own keys come first, before the segments' and the resolved deck's)
  std::string quoted = "\"";
  quoted += key;
  quoted += "\": ";
  const std::size_t at = text.find(quoted);
  if (at == std::string::npos) return {};
  std::size_t begin = at + quoted.size();
  if (begin < text.size() && text[begin] == '"') {
    const std::size_t end = text.find('"', ++begin);
    return end == std::string::npos ? std::string() : text.substr(begin, end - begin);
  }
  const std::size_t end = text.find_first_of(",}\n", begin);
  return end == std::string::npos ? std::string() : text.substr(begin, end - begin);
}

std::string run_json_id(const std::filesystem::path& dir) { return run_json_value(dir, "run_id"); }

std::string_view to_string(RunStatus status) {
  switch (status) {
    case RunStatus::completed: return "completed";
    case RunStatus::interrupted: return "interrupted";
    case RunStatus::numerical_failure: return "numerical_failure";
    case RunStatus::preparation_failed: return "preparation_failed";
    case RunStatus::output_failure: return "output_failure";
    case RunStatus::running: return "running";
  }
  return "unknown";
}

std::string json_string(std::string_view text) {
  // Escape quotes, backslashes and control characters; valid UTF-8 passes through, and a byte that is not
  // (a deck title or a command line is whatever bytes the user gave) becomes U+FFFD, so the file stays JSON.
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x80) {
      const std::size_t n = utf8_sequence_at(text, i);
      if (n == 0) {
        out += "\\ufffd";
      } else {
        out.append(text.substr(i, n));
        i += n - 1;
      }
      continue;
    }
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
  return out;
}

std::string json_number(double value) {
  if (!std::isfinite(value)) return "null";
  // Shortest text that reads back to the same double.
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

namespace {

// True when `text` follows JSON's number grammar: -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?
bool is_json_number(std::string_view text) {
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t start = i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i;
    return i > start;
  };
  if (i < text.size() && text[i] == '-') ++i;
  if (i < text.size() && text[i] == '0') {
    ++i;
  } else if (!digits()) {
    return false;
  }
  if (i < text.size() && text[i] == '.') {
    ++i;
    if (!digits()) return false;
  }
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    if (!digits()) return false;
  }
  return i == text.size();
}

std::string json_value(const std::string& text) {
  if (is_json_number(text)) return text;
  if (text == "true" || text == "false") return text;
  return json_string(text);
}

std::string json_int(std::int64_t value) { return std::to_string(value); }

}  // namespace

double Performance::solve_s() const {
  for (const auto& [name, t] : phase_s) {
    if (name == "solve") return t;
  }
  return 0.0;
}

double Performance::step_s() const {
  double t = 0.0;
  for (const auto& p : phase_s) t += p.second;
  return t;
}

namespace {

std::string performance_json(const Performance& p) {
  const double steps = static_cast<double>(p.steps);
  const double per_sweep = p.sweeps > 0.0 ? p.solve_s() / p.sweeps : 0.0;
  std::string phases = "{";
  for (std::size_t k = 0; k < p.phase_s.size(); ++k) {
    phases += (k > 0 ? ", " : "") + json_string(p.phase_s[k].first) + ": " + json_number(p.phase_s[k].second);
  }
  phases += "}";
  const auto ratio = [](double a, double b) { return b > 0.0 ? a / b : std::nan(""); };
  return "{\"threads\": " + json_int(p.threads) + ", \"steps\": " + json_int(p.steps) +
         ", \"ms_per_step\": " + json_number(1e3 * ratio(p.step_s(), steps)) +
         ", \"sweeps_per_step\": " + json_number(ratio(p.sweeps, steps)) +
         ", \"ns_per_contact_sweep\": " + json_number(1e9 * ratio(p.solve_s(), p.contact_sweeps)) +
         ", \"rest_in_sweeps\": " + json_number(ratio(ratio(p.step_s() - p.solve_s(), steps), per_sweep)) +
         ", \"sweeps_to_first_converged\": " + json_number(ratio(p.first_converged, steps)) +
         ", \"checks_per_step\": " + json_number(ratio(p.checks, steps)) +
         ", \"damage_passes_per_step\": " + json_number(ratio(p.damage_passes, steps)) +
         ", \"refresh_limited_steps\": " + json_int(p.refresh_limited) +
         ", \"quad_unmet_steps\": " + json_int(p.quad_unmet) +
         ", \"restarts_per_step\": " + json_number(ratio(p.restarts, steps)) +
         ", \"phase_s\": " + phases + "}";
}

}  // namespace

void write_run_json(const std::filesystem::path& dir, const RunInfo& info, const RunSummary& summary) {
  // Scalars, one per line.
  std::string out = "{\n";
  const auto field = [&out](std::string_view key, const std::string& value) {
    out += "  " + json_string(key) + ": " + value + ",\n";
  };
  field("status", json_string(to_string(summary.status)));
  field("run_id", json_string(summary.run_id));
  if (summary.status == RunStatus::running) {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
    field("pid", std::to_string(static_cast<long long>(getpid())));
    field("host", json_string(host));
  }
  field("message", json_string(summary.message));
  field("version", json_string(info.version));
  field("command_line", json_string(info.command_line));
  field("deck", json_string(info.deck_path));
  field("wall_time_s", json_number(summary.wall_s));
  field("steps_done", json_int(summary.steps_done));
  field("steps_planned", json_int(summary.steps_planned));
  field("simulated_time_s", json_number(summary.t_end));
  field("nlgs", "{\"mean_sweeps\": " + json_number(summary.mean_sweeps) +
                    ", \"max_sweeps\": " + json_int(summary.max_sweeps) +
                    ", \"capped_steps\": " + json_int(summary.capped_steps) + "}");
  field("series_rows", json_int(summary.series_rows));
  field("snapshots", json_int(summary.snapshots));

  if (summary.preparation.done) {
    const PreparationSummary& p = summary.preparation;
    field("preparation", std::string("{\"at_rest\": ") + (p.at_rest ? "true" : "false") +
                             ", \"steps\": " + json_int(p.steps) + ", \"simulated_time_s\": " + json_number(p.t_end) +
                             ", \"h_s\": " + json_number(p.h) + ", \"E_kin_J\": " + json_number(p.E_kin) +
                             ", \"E_ref_J\": " + json_number(p.E_ref) + ", \"rest_fraction\": " +
                             json_number(p.rest_fraction) + ", \"height_before_m\": " + json_number(p.height_before) +
                             ", \"height_after_m\": " + json_number(p.height_after) +
                             ", \"mean_sweeps\": " + json_number(p.mean_sweeps) +
                             ", \"capped_steps\": " + json_int(p.capped_steps) +
                             ", \"glued_into_lower_wall\": " + json_int(p.glued_lower) +
                             ", \"glued_into_upper_wall\": " + json_int(p.glued_upper) +
                             ", \"wall_time_s\": " + json_number(p.wall_s) + "}");
  }

  // Warnings as an array of strings.
  std::string warnings = "[";
  for (std::size_t k = 0; k < summary.warnings.size(); ++k)
    warnings += (k > 0 ? ", " : "") + json_string(summary.warnings[k]);
  field("warnings", warnings + "]");
  field("checkpoint", summary.checkpoint ? "true" : "false");
  std::string segments = "[";
  for (std::size_t k = 0; k < summary.segments.size(); ++k) segments += (k > 0 ? ", " : "") + summary.segments[k];
  field("segments", segments + "]");
  field("performance", performance_json(summary.performance));

  // The resolved deck, one key per line.
  out += "  \"resolved\": {";
  for (std::size_t k = 0; k < info.resolved.size(); ++k) {
    const ResolvedValue& entry = info.resolved[k];
    out += (k > 0 ? ",\n    " : "\n    ") + json_string(entry.path) + ": {\"value\": " + json_value(entry.value) +
           ", \"unit\": " + json_string(entry.unit) + "}";
  }
  out += info.resolved.empty() ? "}\n}\n" : "\n  }\n}\n";

  write_file_atomic(dir / "run.json", out);
}

}  // namespace tribo::io
