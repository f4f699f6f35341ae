add_executable(sylva_bench bench_main.cpp bench_core.cpp bench_io.cpp)
target_link_libraries(sylva_bench PRIVATE sylva_io benchmark::benchmark)
target_compile_definitions(sylva_bench PRIVATE SYLVA_SHARED_DATA="${SYLVA_SHARED_DATA}")
