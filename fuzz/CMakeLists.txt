# libFuzzer targets, one per reader (issue 12). `make fuzz` runs each FUZZ_SECONDS
# (fuzz/run_fuzz.sh); the seed corpora are cut from ../shared/data by make_seeds.
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE sylva_ros sylva_io)

set(SYLVA_FUZZ_TARGETS kitti ply pcd las mcap rosbag2 cdr ouster ouster_meta yaml text)
foreach(t ${SYLVA_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE sylva_ros sylva_io sylva_core)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${t} PRIVATE SYLVA_SHARED_DATA="${SYLVA_SHARED_DATA}")
endforeach()

# Seeds are regenerated when make_seeds changes; corpora grown by fuzzing live beside them.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/seeds.stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/seeds
  COMMAND make_seeds ${SYLVA_SHARED_DATA} ${CMAKE_CURRENT_BINARY_DIR}/seeds
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/seeds.stamp
  DEPENDS make_seeds)
add_custom_target(fuzz_seeds ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/seeds.stamp)
list(TRANSFORM SYLVA_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE SYLVA_FUZZ_EXECUTABLES)
add_custom_target(fuzzers DEPENDS ${SYLVA_FUZZ_EXECUTABLES} fuzz_seeds)

# Smoke run in ctest (make test): a few seconds per target from the seeds.
if(SYLVA_BUILD_TESTS)
  foreach(t ${SYLVA_FUZZ_TARGETS})
    add_test(NAME fuzz_smoke_${t}
             COMMAND ${CMAKE_COMMAND} -E env SMOKE=1 ${PROJECT_SOURCE_DIR}/fuzz/run_fuzz.sh ${CMAKE_BINARY_DIR} 3 ${t})
    set_tests_properties(fuzz_smoke_${t} PROPERTIES TIMEOUT 120 LABELS fuzz)
  endforeach()
endif()
