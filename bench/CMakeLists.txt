add_executable(sylva_bench bench_main.cpp bench_core.cpp bench_io.cpp bench_sim.cpp)
target_link_libraries(sylva_bench PRIVATE sylva_io sylva_sim benchmark::benchmark)
target_compile_definitions(sylva_bench PRIVATE SYLVA_SHARED_DATA="${SYLVA_SHARED_DATA}")

# Side-by-side figures of a simulated scan and the real RELLIS-3D scan (docs/RESULTS.md).
add_executable(sylva_compare_real compare_real.cpp)
target_link_libraries(sylva_compare_real PRIVATE sylva_io)
target_compile_definitions(sylva_compare_real PRIVATE SYLVA_SHARED_DATA="${SYLVA_SHARED_DATA}"
                                                      SYLVA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# sylva's VDB map against OctoMap, the peer to beat (issue 6, docs/RESULTS.md "Map").
find_package(octomap REQUIRED)
add_executable(sylva_bench_map bench_map.cpp)
target_link_libraries(sylva_bench_map PRIVATE sylva_map sylva_odometry sylva_sim sylva_io TBB::tbb octomap octomath)

# ROS 2 bag reading/writing throughput (issue 10, docs/RESULTS.md "ROS 2 recordings").
add_executable(sylva_bench_ros bench_ros.cpp)
target_link_libraries(sylva_bench_ros PRIVATE sylva_ros benchmark::benchmark)
target_compile_definitions(sylva_bench_ros PRIVATE SYLVA_SHARED_DATA="${SYLVA_SHARED_DATA}")

# Image-LiDAR fusion speed (issue 8, docs/RESULTS.md "Camera fusion").
add_executable(sylva_bench_fusion bench_fusion.cpp)
target_link_libraries(sylva_bench_fusion PRIVATE sylva_fusion sylva_sim sylva_io benchmark::benchmark)
target_compile_definitions(sylva_bench_fusion PRIVATE SYLVA_SHARED_DATA="${SYLVA_SHARED_DATA}")

# Semantic grid merged-map update rate (issue 9, docs/RESULTS.md "Semantic grid").
add_executable(sylva_bench_grid bench_grid.cpp)
target_link_libraries(sylva_bench_grid PRIVATE sylva_grid sylva_odometry sylva_io)

# Traversability network inference per scan by phase, peak RSS, KITTI IoU (issue 5, docs/RESULTS.md).
add_executable(sylva_bench_learning bench_learning.cpp)
target_link_libraries(sylva_bench_learning PRIVATE sylva_learning sylva_sim sylva_io TBB::tbb)
target_compile_definitions(sylva_bench_learning PRIVATE SYLVA_SHARED_DATA="${SYLVA_SHARED_DATA}"
                                                        SYLVA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The full system's rate, CPU per frame and rate with one core busy (issue 22): the `pipeline` line of make bench.
add_executable(sylva_bench_pipeline bench_pipeline.cpp)
target_link_libraries(sylva_bench_pipeline PRIVATE sylva_pipeline sylva_sim)
target_compile_definitions(sylva_bench_pipeline PRIVATE SYLVA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The odometry alone on a sequence with truth: ATE/RPE, per-frame error, IMU gaps, config overrides
# (issues 24, 26; docs/RESULTS.md "Odometry").
add_executable(sylva_bench_odometry bench_odometry.cpp)
target_link_libraries(sylva_bench_odometry PRIVATE sylva_odometry sylva_eval sylva_io)

# Two maps voxel for voxel: a windowed run's tiles against an unbounded run's map.vdb (issue 22).
add_executable(sylva_compare_maps compare_maps.cpp)
target_link_libraries(sylva_compare_maps PRIVATE sylva_map)
