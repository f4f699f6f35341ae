# The CLI: argument parsing and printing only; the system is src/pipeline.
add_executable(sylva main.cpp tools.cpp pipeline_cli.cpp print.cpp interrupt.cpp view_command.cpp navigate_command.cpp)
target_link_libraries(sylva PRIVATE sylva_pipeline sylva_navigation sylva_sim sylva_viz CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(sylva PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
