#pragma once
// SHA-256 of a file's bytes (OpenSSL libcrypto), for provenance.
#include <filesystem>
#include <string>
#include <string_view>

namespace plantdem::io {

/// Lower-case hex digest. Throws InputError naming the file if it cannot be read.
std::string sha256_file(const std::filesystem::path& file);

/// Lower-case hex digest of `bytes` (cache keys of inputs that are not files).
std::string sha256_text(std::string_view bytes);

}  // namespace plantdem::io
