#pragma once
// The FrameSource of each INPUT kind (frame_source.cpp picks one by io::detect_kind).
#include <memory>
#include <string>

#include "sylva/pipeline/frame_source.hpp"

namespace sylva::pipeline {

std::unique_ptr<FrameSource> open_sequence_source(const std::string& dir);
std::unique_ptr<FrameSource> open_kitti_source(const std::string& dir);
std::unique_ptr<FrameSource> open_bag_source(const std::string& path, const SourceOptions& options);
std::unique_ptr<FrameSource> open_ouster_source(const std::string& pcap, const SourceOptions& options);
std::unique_ptr<FrameSource> open_scan_file_source(const std::string& path, const SourceOptions& options);

}  // namespace sylva::pipeline
