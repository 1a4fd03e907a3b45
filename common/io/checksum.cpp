#include "common/io/checksum.hpp"

#include <fmt/format.h>

#include <array>
#include <fstream>
#include <sstream>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"

namespace valvesim::io {

namespace {
constexpr std::uint64_t kFnvOffsetBasis = 0xcbf29ce484222325ULL;  // FNV-1a 64-bit

std::uint64_t fnv1a64(const char* data, std::size_t size, std::uint64_t hash) {
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 0x100000001b3ULL;  // FNV 64-bit prime
  }
  return hash;
}
}  // namespace

std::uint64_t text_checksum(const std::string& text) {
  return fnv1a64(text.data(), text.size(), kFnvOffsetBasis);
}

std::uint64_t file_checksum(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw Error("cannot open the file to compute its checksum", file_context(file),
                "check that the file exists and is readable");
  }
  std::uint64_t hash = kFnvOffsetBasis;
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hash = fnv1a64(buffer.data(), static_cast<std::size_t>(in.gcount()), hash);
  }
  if (in.bad()) throw Error("reading the file failed", file_context(file), "check the disk");
  return hash;
}

void write_checksums(const std::filesystem::path& manifest,
                     const std::vector<std::filesystem::path>& files) {
  std::string text;
  for (const auto& f : files) {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(f, ec);
    if (ec) throw Error("cannot read the file's size: " + ec.message(), file_context(f));
    text += fmt::format("fnv1a64 {:016x} {} {}\n", file_checksum(f), bytes, f.filename().string());
  }
  write_text_atomic(manifest, text);
}

std::string verify_checksums(const std::filesystem::path& manifest) {
  std::ifstream in(manifest);
  if (!in) throw Error("cannot open the checksum manifest", file_context(manifest));
  std::string line;
  int line_number = 0;
  int files = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    std::istringstream words(line);
    std::string kind, hex, name;
    unsigned long long bytes = 0;
    if (!(words >> kind >> hex >> bytes >> name) || kind != "fnv1a64" || hex.size() != 16) {
      return fmt::format("{}:{}: not a checksum line '{}'", manifest.filename().string(),
                         line_number, line);
    }
    ++files;
    const std::filesystem::path file = manifest.parent_path() / name;
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (ec) return name + ": missing";
    if (size != bytes) {
      return fmt::format("{}: {} bytes, the manifest says {}", name, size, bytes);
    }
    const std::string actual = fmt::format("{:016x}", file_checksum(file));
    if (actual != hex)
      return fmt::format("{}: checksum {}, the manifest says {}", name, actual, hex);
  }
  if (files == 0) return manifest.filename().string() + ": lists no files";
  return {};
}

}  // namespace valvesim::io
