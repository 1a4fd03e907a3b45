#pragma once
// valvesim::io — checksums of written files, so that a damaged file (truncated, bytes
// flipped on disk, overwritten by hand) is recognised before it is used. Used for
// checkpoints: the solver writes a manifest beside each checkpoint pair, and a restart
// verifies it (docs/fluid-case-format.md, "Restart").
//
// The checksum is 64-bit FNV-1a over the file's bytes: it detects accidental damage, it is
// not a cryptographic hash.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace valvesim::io {

/// FNV-1a (64 bit) of a text's bytes (e.g. a stage's input description).
std::uint64_t text_checksum(const std::string& text);
/// FNV-1a (64 bit) of the file's bytes. @throws valvesim::Error when it cannot be read.
std::uint64_t file_checksum(const std::filesystem::path& file);

/// Writes `manifest` atomically: a line "fnv1a64 <16 hex digits> <bytes> <file name>" per
/// file (the files must be in the manifest's folder). @throws valvesim::Error.
void write_checksums(const std::filesystem::path& manifest,
                     const std::vector<std::filesystem::path>& files);

/// Checks every file a manifest lists. Returns "" when each exists with its size and
/// checksum, else what is wrong ("checkpoint.h5: 1048576 bytes, the manifest says 2097152";
/// also a malformed or empty manifest). @throws valvesim::Error when the manifest cannot be
/// opened.
std::string verify_checksums(const std::filesystem::path& manifest);

}  // namespace valvesim::io
