#pragma once
// Whole-file reads and atomic writes. Every output sylva writes goes through
// write_file_atomic: a temp file beside the target, fsync'ed, then renamed, so
// an interrupted run leaves either the old file or the new one, never half.
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace sylva {

// The file's bytes; throws sylva::Error("cannot open file", path) and the like.
std::string read_file(const std::string& path);

// Calls write(stream) on a temp file next to `path`, then renames it over `path`.
// If write throws or the stream fails, the temp file is removed and `path` is untouched.
void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write);
void write_file_atomic(const std::string& path, std::string_view bytes);

}  // namespace sylva
