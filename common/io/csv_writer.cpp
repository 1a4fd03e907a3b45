#include "common/io/csv_writer.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"

namespace valvesim::io {
namespace {

const char* const kWriteFix = "check that the folder is writable and the disk is not full";

void append_value(std::string& line, double v) {
  if (std::isnan(v)) {
    line += "nan";
  } else if (std::isinf(v)) {
    line += v > 0 ? "inf" : "-inf";
  } else {
    fmt::format_to(std::back_inserter(line), "{:.17g}", v);
  }
}

}  // namespace

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

CsvWriter::CsvWriter(std::filesystem::path path, std::vector<std::string> columns)
    : path_(std::move(path)), columns_(std::move(columns)) {
  if (columns_.empty()) {
    throw std::invalid_argument("CsvWriter('" + path_.string() + "'): no columns given");
  }
  partial_ = path_;
  partial_ += ".partial";
  create_parent_folder(path_);
  file_ = std::fopen(partial_.c_str(), "wb");
  if (file_ == nullptr) {
    const int err = errno;
    throw Error("cannot create '" + partial_.string() + "': " + std::strerror(err),
                file_context(path_), kWriteFix);
  }
  std::string header;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i > 0) header += ',';
    header += csv_field(columns_[i]);
  }
  header += '\n';
  if (std::fputs(header.c_str(), file_) == EOF || std::fflush(file_) != 0) {
    const int err = errno;
    std::fclose(file_);
    file_ = nullptr;
    throw Error("cannot write '" + partial_.string() + "': " + std::strerror(err),
                file_context(path_), kWriteFix);
  }
}

CsvWriter::CsvWriter(CsvWriter&& other) noexcept
    : path_(std::move(other.path_)),
      partial_(std::move(other.partial_)),
      columns_(std::move(other.columns_)),
      file_(std::exchange(other.file_, nullptr)),
      rows_(other.rows_) {}

CsvWriter& CsvWriter::operator=(CsvWriter&& other) noexcept {
  if (this != &other) {
    if (file_ != nullptr) std::fclose(file_);
    path_ = std::move(other.path_);
    partial_ = std::move(other.partial_);
    columns_ = std::move(other.columns_);
    file_ = std::exchange(other.file_, nullptr);
    rows_ = other.rows_;
  }
  return *this;
}

CsvWriter::~CsvWriter() {
  if (file_ != nullptr) std::fclose(file_);  // the .partial file stays
}

void CsvWriter::row(const std::vector<double>& values) {
  if (file_ == nullptr) {
    throw std::logic_error("CsvWriter('" + path_.string() + "'): row() after close()");
  }
  if (values.size() != columns_.size()) {
    throw std::invalid_argument("CsvWriter('" + path_.string() + "'): row has " +
                                std::to_string(values.size()) + " values, the table has " +
                                std::to_string(columns_.size()) + " columns");
  }
  std::string line;
  line.reserve(values.size() * 24);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) line += ',';
    append_value(line, values[i]);
  }
  line += '\n';
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0) {
    const int err = errno;
    throw Error("cannot write row " + std::to_string(rows_ + 1) + " to '" + partial_.string() +
                    "': " + std::strerror(err),
                file_context(path_), kWriteFix);
  }
  ++rows_;
}

void CsvWriter::close() {
  if (file_ == nullptr) return;
  std::FILE* f = std::exchange(file_, nullptr);
  if (std::fclose(f) != 0) {
    const int err = errno;
    throw Error("cannot finish writing '" + partial_.string() + "': " + std::strerror(err) +
                    "; the rows written so far are in that file",
                file_context(path_), kWriteFix);
  }
  if (std::rename(partial_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    throw Error("cannot rename '" + partial_.string() + "' onto this file: " + std::strerror(err) +
                    "; the table is complete in the .partial file",
                file_context(path_), kWriteFix);
  }
}

std::vector<std::vector<double>> rows_until(const std::filesystem::path& path,
                                            const std::vector<std::string>& columns,
                                            std::size_t time_column, double until) {
  std::filesystem::path file = path;
  file += ".partial";
  if (!std::filesystem::exists(file)) file = path;
  std::vector<std::vector<double>> out;
  std::ifstream in(file);
  std::string line;
  if (!in || !std::getline(in, line)) return out;
  std::string header;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (c > 0) header += ',';
    header += csv_field(columns[c]);
  }
  if (line != header) return out;
  const double limit = until + 1e-12 * std::abs(until);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::size_t start = 0;
    bool ok = true;
    while (ok && start <= line.size()) {
      const std::size_t comma = std::min(line.find(',', start), line.size());
      const std::string cell = line.substr(start, comma - start);
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      ok = !cell.empty() && end == cell.c_str() + cell.size();
      row.push_back(v);
      start = comma + 1;
    }
    if (!ok || row.size() != columns.size() || time_column >= row.size()) return {};
    if (row[time_column] > limit) break;
    out.push_back(std::move(row));
  }
  return out;
}

}  // namespace valvesim::io
