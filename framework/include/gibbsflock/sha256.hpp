// SHA-256 (FIPS 180-4) of bytes and of files: the provenance of a run names
// each plugin library by its hash (results.md, "provenance"). Self-contained,
// so that the host needs no crypto library for it.
#pragma once
#include <string>
#include <string_view>

namespace gibbsflock {

// The digest of `bytes` as 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);
// The digest of a whole file; throws std::runtime_error if it cannot be read.
std::string sha256_file_hex(const std::string& path);

}  // namespace gibbsflock
