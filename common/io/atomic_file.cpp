#include "common/io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <system_error>
#include <utility>

#include "common/core/error.hpp"

namespace valvesim::io {
namespace {

const char* const kSpaceFix = "check that the folder is writable and the disk is not full";

std::filesystem::path make_temp_name(const std::filesystem::path& target) {
  // A process-wide counter only makes temporary names unique; it carries no state.
  static std::atomic<std::uint64_t> counter{0};
  const std::uint64_t n = counter.fetch_add(1);
  std::filesystem::path temp = target;
  temp += ".tmp." + std::to_string(static_cast<long long>(::getpid())) + "." + std::to_string(n);
  return temp;
}

}  // namespace

void create_parent_folder(const std::filesystem::path& path) {
  const std::filesystem::path folder = path.parent_path();
  if (!folder.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec || !std::filesystem::is_directory(folder)) {
      const std::string why = ec ? ec.message() : std::strerror(ENOTDIR);
      throw Error("cannot create output folder '" + folder.string() + "': " + why,
                  file_context(path),
                  "check that the path is not under a regular file and that you have write "
                  "permission there");
    }
  }
}

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  if (target_.empty() || !target_.has_filename()) {
    throw Error("output path '" + target_.string() + "' does not name a file",
                file_context(target_), "give a file name, not a folder");
  }
  create_parent_folder(target_);
  temp_ = make_temp_name(target_);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)),
      temp_(std::move(other.temp_)),
      committed_(other.committed_) {
  other.temp_.clear();
  other.committed_ = true;  // the moved-from object owns nothing
}

AtomicFile& AtomicFile::operator=(AtomicFile&& other) noexcept {
  if (this != &other) {
    if (!committed_) discard();
    target_ = std::move(other.target_);
    temp_ = std::move(other.temp_);
    committed_ = other.committed_;
    other.temp_.clear();
    other.committed_ = true;
  }
  return *this;
}

void AtomicFile::commit() {
  if (committed_) return;
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    const int err = errno;
    throw Error("cannot rename the temporary file '" + temp_.string() +
                    "' onto this file: " + std::strerror(err),
                file_context(target_), kSpaceFix);
  }
  committed_ = true;
}

void AtomicFile::discard() noexcept {
  if (temp_.empty()) return;
  std::error_code ec;
  std::filesystem::remove(temp_, ec);  // best effort; nothing to report from a destructor
}

void write_text_atomic(const std::filesystem::path& path, const std::string& content) {
  AtomicFile file(path);
  std::FILE* out = std::fopen(file.temp_path().c_str(), "wb");
  if (out == nullptr) {
    const int err = errno;
    throw Error("cannot create file '" + file.temp_path().string() + "': " + std::strerror(err),
                file_context(path), kSpaceFix);
  }
  const std::size_t written = std::fwrite(content.data(), 1, content.size(), out);
  const int write_err = written == content.size() ? 0 : errno;
  const bool close_failed = std::fclose(out) != 0;
  const int close_err = close_failed ? errno : 0;
  if (written != content.size() || close_failed) {
    const int err = write_err != 0 ? write_err : close_err;
    throw Error("cannot write file '" + file.temp_path().string() +
                    "': " + std::strerror(err != 0 ? err : EIO),
                file_context(path), kSpaceFix);
  }
  file.commit();
}

}  // namespace valvesim::io
