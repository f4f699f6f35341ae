#pragma once
// Small helpers for the line-based text formats (TUM, KITTI poses/calib, PLY ascii).
#include <string>
#include <string_view>
#include <vector>

namespace sylva::io {

// Whitespace-separated tokens of one line.
std::vector<std::string_view> split_whitespace(std::string_view line);
// Same into `out` (cleared first), reusing its storage in per-line loops.
void split_whitespace(std::string_view line, std::vector<std::string_view>& out);
// Lines without their '\n' / "\r\n"; the last line may lack a newline.
std::vector<std::string_view> split_lines(std::string_view text);
// Parses the whole token as a number ("nan"/"inf" accepted); throws sylva::Error
// naming `what` and `where` (e.g. "file.txt:12").
double parse_double(std::string_view token, const std::string& what, const std::string& where);
long long parse_integer(std::string_view token, const std::string& what, const std::string& where);

}  // namespace sylva::io
