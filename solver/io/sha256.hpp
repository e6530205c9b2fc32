#pragma once
// SHA-256 of a file's bytes (OpenSSL libcrypto), for provenance.
#include <filesystem>
#include <string>

namespace plantdem::io {

/// Lower-case hex digest. Throws InputError naming the file if it cannot be read.
std::string sha256_file(const std::filesystem::path& file);

}  // namespace plantdem::io
