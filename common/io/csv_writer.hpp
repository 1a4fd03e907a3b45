#pragma once
// valvesim::io::CsvWriter — tables (probe histories, per-step statistics) as CSV.
//
// The first line names the columns; put the unit in the name ("t [s]", "dp [Pa]").
// Values are printed with 17 significant digits (exact double round trip; NaN and
// infinity as nan, inf, -inf, which numpy and pandas read). Rows go to
// "<path>.partial", flushed after every row, so a running or killed job leaves a
// readable ".partial" file; close() renames it to `path`. A file at `path` thus
// always is a complete table. An existing file at `path` is only replaced by close().
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace valvesim::io {

class CsvWriter {
 public:
  /// Creates "<path>.partial" (and missing parent folders) and writes the header.
  /// Column names containing ',', '"' or a line break are quoted (RFC 4180).
  /// @throws valvesim::Error if the file cannot be written; std::invalid_argument
  ///         if there are no columns.
  CsvWriter(std::filesystem::path path, std::vector<std::string> columns);
  CsvWriter(CsvWriter&& other) noexcept;
  CsvWriter& operator=(CsvWriter&& other) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  /// Without close(), the ".partial" file stays (the table of an interrupted run).
  ~CsvWriter();

  /// Writes one row and flushes it.
  /// @throws std::invalid_argument if values.size() differs from the column count;
  ///         valvesim::Error if writing fails; std::logic_error after close().
  void row(const std::vector<double>& values);

  /// Closes the file and renames "<path>.partial" to `path`. Idempotent.
  /// @throws valvesim::Error if closing or renaming fails.
  void close();

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& partial_path() const { return partial_; }
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows_written() const { return rows_; }
  bool is_open() const { return file_ != nullptr; }

 private:
  std::filesystem::path path_;
  std::filesystem::path partial_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
  std::size_t rows_ = 0;
};

/// A CSV field as written: quoted (RFC 4180, inner quotes doubled) when it contains ',',
/// '"' or a line break, else unchanged.
std::string csv_field(const std::string& text);

/// The rows of an earlier run's table at `path` (its ".partial" file when there is one, else
/// the file) whose column `time_column` is <= `until` (plus 1e-12 relative), for a restarted
/// run to write again before its own rows, so that the table stays whole. Rows that are
/// not numbers or not `columns` long, and a header that is not `columns`, give nothing
/// (a table of another case). No file: nothing.
std::vector<std::vector<double>> rows_until(const std::filesystem::path& path,
                                            const std::vector<std::string>& columns,
                                            std::size_t time_column, double until);

}  // namespace valvesim::io
