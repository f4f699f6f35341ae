# One GoogleTest executable per module test file; CTest runs each as one test
# (gtest_discover_tests would add a configure-time step per binary for little gain).
add_library(sylva_testing INTERFACE)
target_include_directories(sylva_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/testing)
target_compile_definitions(sylva_testing INTERFACE
  SYLVA_SHARED_DATA="${SYLVA_SHARED_DATA}"
  SYLVA_BINARY="$<TARGET_FILE:sylva>")
target_link_libraries(sylva_testing INTERFACE GTest::gtest GTest::gtest_main)

function(sylva_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sylva_testing ${ARGN})
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  # A test whose shared data is absent reports "Skipped", not "Passed".
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

sylva_add_test(test_lie core/test_lie.cpp sylva_core)
sylva_add_test(test_point_cloud core/test_point_cloud.cpp sylva_core)
sylva_add_test(test_config core/test_config.cpp sylva_core)
sylva_add_test(test_file_util core/test_file_util.cpp sylva_core)
sylva_add_test(test_allocator core/test_allocator.cpp sylva_core)
sylva_add_test(test_kitti io/test_kitti.cpp sylva_io)
sylva_add_test(test_ply io/test_ply.cpp sylva_io)
sylva_add_test(test_las io/test_las.cpp sylva_io)
sylva_add_test(test_pcd io/test_pcd.cpp sylva_io)
sylva_add_test(test_trajectory io/test_trajectory.cpp sylva_io)
sylva_add_test(test_cli apps/test_cli.cpp sylva_core nlohmann_json::nlohmann_json)
add_dependencies(test_cli sylva)
sylva_add_test(test_world sim/test_world.cpp sylva_sim)
sylva_add_test(test_imu sim/test_imu.cpp sylva_sim)
sylva_add_test(test_lidar sim/test_lidar.cpp sylva_sim)
sylva_add_test(test_sequence sim/test_sequence.cpp sylva_sim)
file(GLOB SYLVA_EVAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eval/test_*.cpp)
foreach(t ${SYLVA_EVAL_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_eval)
endforeach()
file(GLOB SYLVA_ODOMETRY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/odometry/test_*.cpp)
foreach(t ${SYLVA_ODOMETRY_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_odometry sylva_sim sylva_io)
endforeach()
if(TARGET test_odometry_imu_gap)  # ATE as `sylva odometry` reports it
  target_link_libraries(test_odometry_imu_gap PRIVATE sylva_eval)
endif()
file(GLOB SYLVA_NAVIGATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/navigation/test_*.cpp)
foreach(t ${SYLVA_NAVIGATION_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_navigation)
endforeach()
file(GLOB SYLVA_PIPELINE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_*.cpp)
foreach(t ${SYLVA_PIPELINE_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_pipeline sylva_io nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE SYLVA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} sylva)  # test_run_cli runs the binary
endforeach()
if(TARGET test_fault_injection)  # rewrites bags (a topic that stops)
  target_link_libraries(test_fault_injection PRIVATE sylva_ros)
endif()
if(TARGET test_runner)  # simulates its sequence through the library
  target_link_libraries(test_runner PRIVATE sylva_sim)
endif()
if(TARGET test_source_matrix)  # writes a rosbag2 sqlite file of its own
  find_package(SQLite3 REQUIRED)
  target_link_libraries(test_source_matrix PRIVATE sylva_ros SQLite::SQLite3)
endif()
file(GLOB SYLVA_GRID_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/grid/test_*.cpp)
foreach(t ${SYLVA_GRID_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_grid nlohmann_json::nlohmann_json)
  add_dependencies(${name} sylva)  # test_grid_cli runs the binary
endforeach()
# Map tests compare against OctoMap (the peer of bench/bench_map.cpp) on small cases.
find_package(octomap REQUIRED)
file(GLOB SYLVA_MAP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/map/test_*.cpp)
foreach(t ${SYLVA_MAP_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_map sylva_sim sylva_io TBB::tbb octomap octomath nlohmann_json::nlohmann_json)
  add_dependencies(${name} sylva)  # test_map_cli runs the binary
endforeach()
# The AVX-512 comparison as an entry of its own: a skip message marks a whole CTest entry skipped,
# failures included, so on a CPU without AVX-512 the AVX2 comparison must not share its entry.
set_tests_properties(test_map_simd PROPERTIES ENVIRONMENT "GTEST_FILTER=-*avx512")
add_test(NAME test_map_simd_avx512 COMMAND test_map_simd --gtest_brief=1 --gtest_filter=*avx512)
set_tests_properties(test_map_simd_avx512 PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
file(GLOB SYLVA_FUSION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fusion/test_*.cpp)
foreach(t ${SYLVA_FUSION_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_fusion sylva_sim sylva_io opencv_core opencv_calib3d opencv_dnn)
  target_compile_definitions(${name} PRIVATE SYLVA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(${name} sylva)  # test_fuse_cli runs the binary
endforeach()
file(GLOB SYLVA_ROS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros/test_*.cpp)
foreach(t ${SYLVA_ROS_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_ros sylva_io)
  add_dependencies(${name} sylva)  # some run the CLI
endforeach()
# The synthetic Ouster packet tests, with the packet writer they share (from the user manual).
target_sources(test_ouster PRIVATE ros/ouster_writer.cpp ros/ouster_profiles_test.cpp ros/ouster_capture_test.cpp)
# The independent check's npm packages, installed once into the build tree (tests/ros/js).
set(SYLVA_ROS_JS_DIR ${CMAKE_BINARY_DIR}/ros-js)
add_test(NAME ros_js_setup COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testing/npm_fixture.sh ros_js_setup
                                   ${CMAKE_CURRENT_SOURCE_DIR}/ros/js ${SYLVA_ROS_JS_DIR} check.mjs)
set_tests_properties(ros_js_setup PROPERTIES FIXTURES_SETUP ros_js TIMEOUT 300)
target_compile_definitions(test_js_interop PRIVATE SYLVA_ROS_JS_DIR="${SYLVA_ROS_JS_DIR}")
set_tests_properties(test_js_interop PROPERTIES FIXTURES_REQUIRED ros_js)
file(GLOB SYLVA_LEARNING_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/learning/test_*.cpp)
foreach(t ${SYLVA_LEARNING_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_learning sylva_io sylva_sim sylva_odometry ${TORCH_LIBRARIES} TBB::tbb nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/learning)
  add_dependencies(${name} sylva)  # test_learning_cli runs the binary
endforeach()
# Figures, report.html and the 3D viewer (issue 11); test_viz_browser drives Debian chromium with
# playwright-core (tests/viz/js, installed once into the build tree by the fixture viz_js_setup).
file(GLOB SYLVA_VIZ_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viz/test_*.cpp)
foreach(t ${SYLVA_VIZ_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_viz sylva_io nlohmann_json::nlohmann_json)
  add_dependencies(${name} sylva sylva_web)  # the CLI and browser tests run the binary and its page
endforeach()
set(SYLVA_VIZ_JS_DIR ${CMAKE_BINARY_DIR}/viz-js)
add_test(NAME viz_js_setup COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testing/npm_fixture.sh viz_js_setup
                                   ${CMAKE_CURRENT_SOURCE_DIR}/viz/js ${SYLVA_VIZ_JS_DIR} browser.mjs)
set_tests_properties(viz_js_setup PROPERTIES FIXTURES_SETUP viz_js TIMEOUT 300)
target_compile_definitions(test_viz_browser PRIVATE SYLVA_VIZ_JS_DIR="${SYLVA_VIZ_JS_DIR}")
set_tests_properties(test_viz_browser PROPERTIES FIXTURES_REQUIRED viz_js)

# Functions that read in one screen (issue 19): none in src/ or apps/ over 100 lines unless a
# 'long-function:' comment above it says why.
add_test(NAME function_length COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_function_length.py --limit 100
                                      ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/apps)
