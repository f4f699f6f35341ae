find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
add_library(sylva_ros
  bag.cpp
  ouster_find.cpp
  ouster_metadata.cpp
  ouster_packets.cpp
  ouster_pcap.cpp
  ouster_scans.cpp
  pcap.cpp
  recording_info.cpp
  result_bag.cpp
  cdr.cpp
  mcap_reader.cpp
  mcap_writer.cpp
  messages.cpp
  pointcloud2.cpp
  rosbag2_sqlite.cpp
  schemas.cpp
  sequence_bag.cpp
)
target_link_libraries(sylva_ros PUBLIC sylva_io sylva_core nlohmann_json::nlohmann_json
                      PRIVATE SQLite::SQLite3 ZLIB::ZLIB PkgConfig::ZSTD PkgConfig::LZ4 yaml-cpp)
