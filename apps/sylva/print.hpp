#pragma once
// The summary lines each command prints from its report.json.
#include <string>

#include <nlohmann/json.hpp>

#include "sylva/pipeline/system.hpp"

namespace sylva::app {

void print_summary(pipeline::Command command, const nlohmann::json& report, const std::string& out);
void print_label_transfer(const nlohmann::json& report, const std::string& out);

}  // namespace sylva::app
