#pragma once
// Nothing half-written: every output is produced under a temporary name in the target's folder and
// renamed over the target only once complete (rename is atomic on POSIX file systems). If the writer
// throws, the temporary is removed and any earlier file at the target is left untouched.
#include <filesystem>
#include <functional>
#include <string>

namespace plantdem {

/// Calls write(tmp) with a temporary path beside `target`, then renames tmp -> target.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// Writes `text` to `target` atomically.
void write_text_atomically(const std::filesystem::path& target, const std::string& text);

}  // namespace plantdem
