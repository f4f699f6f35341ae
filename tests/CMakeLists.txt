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
# Map tests compare against OctoMap (the peer of bench/bench_map.cpp) on small cases.
find_package(octomap REQUIRED)
file(GLOB SYLVA_MAP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/map/test_*.cpp)
foreach(t ${SYLVA_MAP_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_map sylva_sim sylva_io TBB::tbb octomap octomath nlohmann_json::nlohmann_json)
  add_dependencies(${name} sylva)  # test_map_cli runs the binary
endforeach()
file(GLOB SYLVA_ROS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros/test_*.cpp)
foreach(t ${SYLVA_ROS_TESTS})
  get_filename_component(name ${t} NAME_WE)
  sylva_add_test(${name} ${t} sylva_ros sylva_io)
  add_dependencies(${name} sylva)  # some run the CLI
endforeach()
# The independent check's npm packages, installed once into the build tree (tests/ros/js).
set(SYLVA_ROS_JS_DIR ${CMAKE_BINARY_DIR}/ros-js)
add_test(NAME ros_js_setup COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/js/setup.sh
                                   ${CMAKE_CURRENT_SOURCE_DIR}/ros/js ${SYLVA_ROS_JS_DIR})
set_tests_properties(ros_js_setup PROPERTIES FIXTURES_SETUP ros_js TIMEOUT 300)
target_compile_definitions(test_js_interop PRIVATE SYLVA_ROS_JS_DIR="${SYLVA_ROS_JS_DIR}")
set_tests_properties(test_js_interop PROPERTIES FIXTURES_REQUIRED ros_js)
