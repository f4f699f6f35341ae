#pragma once
// What a file or sequence holds, for `sylva info`: format, counts, fields,
// bounds, class histogram, header facts. The CLI prints it as text or JSON.
#include <string>

#include <nlohmann/json.hpp>

namespace sylva::io {

struct InfoOptions {
  // SemanticKITTI .label for a KITTI .bin. When empty, `<seq>/labels/<stem>.label`
  // beside `<seq>/velodyne/<stem>.bin` is used if it exists.
  std::string labels;
};

nlohmann::json describe(const std::string& path, const InfoOptions& options = {});

// Human-readable multi-line rendering of describe()'s result.
std::string format_info_text(const nlohmann::json& info);

}  // namespace sylva::io
