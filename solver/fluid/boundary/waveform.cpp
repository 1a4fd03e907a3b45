#include "solver/fluid/boundary/waveform.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>

namespace valvesim::fluid {

namespace detail {
namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(trim(std::string_view(line).substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

/// A finite number written in full (no trailing characters), or false.
bool parse_number(const std::string& text, double& out) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  const auto result = std::from_chars(first, last, out);
  return result.ec == std::errc() && result.ptr == last && first != last && std::isfinite(out);
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

}  // namespace

std::string referred_by(const ErrorContext& where) {
  if (where.field.empty() && where.file.empty()) return {};
  std::string place = where.file;
  if (!place.empty() && where.line > 0) place += fmt::format(":{}", where.line);
  if (where.field.empty()) return fmt::format(" (the table given in {})", place);
  if (place.empty()) return fmt::format(" (the table of field '{}')", where.field);
  return fmt::format(" (the table of field '{}' in {})", where.field, place);
}

std::vector<CsvRow> read_numeric_csv(const std::filesystem::path& file,
                                     const std::vector<std::string>& columns,
                                     const ErrorContext& where) {
  const std::string expected = std::to_string(columns.size()) + " columns (" + join(columns) + ")";
  std::ifstream in(file);
  if (!in) {
    throw Error("cannot open the table" + referred_by(where), file_context(file, {}, {}, 0),
                "check the path and that the file is readable; it should be a CSV file with a "
                "header line and " +
                    expected);
  }
  std::vector<CsvRow> rows;
  bool header_seen = false;
  std::string raw;
  for (int line_number = 1; std::getline(in, raw); ++line_number) {
    if (const auto hash = raw.find('#'); hash != std::string::npos) raw.erase(hash);
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    const std::string line = trim(raw);
    if (line.empty()) continue;
    const auto cells = split_commas(line);
    if (cells.size() != columns.size()) {
      throw Error((header_seen ? "this row has " : "the header line has ") +
                      std::to_string(cells.size()) + " comma-separated values, the table needs " +
                      expected + referred_by(where),
                  file_context(file, {}, line, line_number),
                  "write " + std::to_string(columns.size()) +
                      " values separated by commas on each line, e.g. '" + join(columns) + "'");
    }
    if (!header_seen) {
      header_seen = true;
      double ignored = 0;
      const bool all_numbers = std::all_of(cells.begin(), cells.end(), [&](const std::string& c) {
        return parse_number(c, ignored);
      });
      if (all_numbers) {
        throw Error("the first line holds numbers, but it must be the header" + referred_by(where),
                    file_context(file, {}, line, line_number),
                    "add a header line naming the columns, e.g. '" + join(columns) +
                        "', above the first row of numbers");
      }
      continue;
    }
    CsvRow row;
    row.line = line_number;
    row.values.resize(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (!parse_number(cells[c], row.values[c])) {
        throw Error("this is not a finite number" + referred_by(where),
                    file_context(file, "column " + std::to_string(c + 1) + " (" + columns[c] + ")",
                                 "'" + cells[c] + "'", line_number),
                    "write a plain number in SI units, such as 0.25 or 4.5e-4, with '.' as the "
                    "decimal point and no unit text");
      }
    }
    rows.push_back(std::move(row));
  }
  if (!header_seen) {
    throw Error("the table is empty" + referred_by(where), file_context(file, {}, {}, 0),
                "write a header line naming the " + expected + ", then one row per line");
  }
  return rows;
}

}  // namespace detail

Waveform Waveform::constant(double value) {
  if (!std::isfinite(value)) {
    ErrorContext where;
    where.field = "constant";
    where.value = fmt::format("{}", value);
    throw Error("a constant waveform needs a finite value", where, "give a finite number");
  }
  return Waveform(Constant{value});
}

Waveform Waveform::formula(const std::string& text, const ErrorContext& where) {
  Expression expression(text, where);
  if (expression.depends_on_position()) {
    ErrorContext w = where;
    if (w.value.empty()) w.value = "'" + text + "'";
    throw Error("the formula uses x, y or z, but a waveform is a function of time t only", w,
                "write a formula of t only, e.g. '4.5e-4*sin(pi*t/0.3)*(t < 0.3)'; a spatial "
                "profile belongs in the inflow profile, not the waveform");
  }
  return Waveform(Formula{std::move(expression)});
}

Waveform Waveform::table(const std::filesystem::path& csv, bool periodic,
                         const ErrorContext& where) {
  const auto rows = detail::read_numeric_csv(csv, {"time [s]", "value"}, where);
  if (rows.size() < 2) {
    ErrorContext w;
    w.file = csv.string();
    throw Error("the table has " + std::to_string(rows.size()) +
                    " data row(s), a waveform table needs at least 2" + detail::referred_by(where),
                w,
                "give at least two rows 'time, value' below the header so that the waveform can "
                "be interpolated; for a value that does not change use a constant waveform");
  }
  Table table;
  table.file = csv.string();
  table.periodic = periodic;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double t = rows[k].values[0];
    if (k > 0 && !(t > table.times.back())) {
      ErrorContext w;
      w.file = csv.string();
      w.line = rows[k].line;
      w.field = "column 1 (time [s])";
      w.value = fmt::format("{}", t);
      throw Error(fmt::format("time {} is not greater than time {} on line {}; times must be "
                              "strictly increasing",
                              t, table.times.back(), rows[k - 1].line) +
                      detail::referred_by(where),
                  w, "sort the rows by time and remove repeated times");
    }
    table.times.push_back(t);
    table.values.push_back(rows[k].values[1]);
  }
  return Waveform(std::move(table));
}

Waveform Waveform::half_sine(double peak, double period_s) {
  if (!std::isfinite(peak)) {
    ErrorContext where;
    where.field = "half_sine.peak";
    where.value = fmt::format("{}", peak);
    throw Error("the peak of a half-sine waveform must be finite", where,
                "give the peak flow in m^3/s, e.g. 4.5e-4 for 450 ml/s");
  }
  if (!(period_s > 0) || !std::isfinite(period_s)) {
    ErrorContext where;
    where.field = "half_sine.period";
    where.value = fmt::format("{}", period_s);
    throw Error("the duration of a half-sine waveform must be positive and finite", where,
                "give the ejection time in seconds, e.g. 0.3");
  }
  return Waveform(HalfSine{peak, period_s});
}

double Waveform::operator()(double t) const {
  struct Evaluate {
    double t;
    double operator()(const Constant& c) const { return c.value; }
    double operator()(const Formula& f) const { return f.expression(0, 0, 0, t); }
    double operator()(const HalfSine& h) const {
      if (t < 0 || t > h.period) return 0;
      return h.peak * std::sin(std::numbers::pi * t / h.period);
    }
    double operator()(const Table& table) const {
      const auto& ts = table.times;
      double s = t;
      if (table.periodic) {
        const double period = ts.back() - ts.front();
        s = std::fmod(t - ts.front(), period);
        if (s < 0) s += period;
        s += ts.front();
      }
      if (s <= ts.front()) return table.values.front();
      if (s >= ts.back()) return table.values.back();
      const auto k = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), s) -
                                              ts.begin());  // ts[k-1] <= s < ts[k]
      const double w = (s - ts[k - 1]) / (ts[k] - ts[k - 1]);
      return (1 - w) * table.values[k - 1] + w * table.values[k];
    }
  };
  return std::visit(Evaluate{t}, kind_);
}

std::string Waveform::describe() const {
  struct Describe {
    std::string operator()(const Constant& c) const { return fmt::format("constant {}", c.value); }
    std::string operator()(const Formula& f) const {
      return "formula '" + f.expression.text() + "' of t";
    }
    std::string operator()(const HalfSine& h) const {
      return fmt::format("half-sine: peak {}, duration {} s, zero after", h.peak, h.period);
    }
    std::string operator()(const Table& table) const {
      const std::string outside =
          table.periodic
              ? fmt::format("periodic with period {} s", table.times.back() - table.times.front())
              : std::string("end values held outside");
      return fmt::format("table '{}': {} rows, t in [{}, {}] s, linear, {}", table.file,
                         table.times.size(), table.times.front(), table.times.back(), outside);
    }
  };
  return std::visit(Describe{}, kind_);
}

}  // namespace valvesim::fluid
