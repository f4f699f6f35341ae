# The Python package `sylva` (issue 25): pybind11 bindings of the library (module sylva._sylva) and
# the pure-Python part in python/sylva. The build lays the package out in build/python/sylva, so
# PYTHONPATH=build/python imports it from the build tree (what the tests do); `make python` installs
# it into the interpreter's site-packages (cmake --install --component python).
file(GLOB SYLVA_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_sylva ${SYLVA_PYTHON_SOURCES})
target_link_libraries(_sylva PRIVATE sylva_pipeline sylva_sim sylva_learning sylva_map sylva_grid sylva_odometry sylva_io
  sylva_core nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(_sylva PRIVATE SYLVA_PROJECT_VERSION="${PROJECT_VERSION}")
set(SYLVA_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/sylva)
set_target_properties(_sylva PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SYLVA_PYTHON_PACKAGE_DIR})

# The pure-Python files beside the module, copied on every build where they changed.
set(SYLVA_PYTHON_FILES __init__.py __init__.pyi _sylva.pyi py.typed)
set(SYLVA_PYTHON_COPIED)
foreach(f ${SYLVA_PYTHON_FILES})
  add_custom_command(OUTPUT ${SYLVA_PYTHON_PACKAGE_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/sylva/${f} ${SYLVA_PYTHON_PACKAGE_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sylva/${f})
  list(APPEND SYLVA_PYTHON_COPIED ${SYLVA_PYTHON_PACKAGE_DIR}/${f})
endforeach()
add_custom_target(sylva_python_files ALL DEPENDS ${SYLVA_PYTHON_COPIED})
add_dependencies(_sylva sylva_python_files)

# Where `make python` installs: the interpreter's purelib (Debian's /usr/bin/python3:
# /usr/local/lib/python3.11/dist-packages; a venv's python: its site-packages).
set(SYLVA_PYTHON_INSTALL_DIR "" CACHE PATH "site-packages the sylva package installs into (empty: the interpreter's)")
set(_sylva_site "${SYLVA_PYTHON_INSTALL_DIR}")
if(NOT _sylva_site)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
    OUTPUT_VARIABLE _sylva_site OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
install(TARGETS _sylva LIBRARY DESTINATION ${_sylva_site}/sylva COMPONENT python)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/sylva/ DESTINATION ${_sylva_site}/sylva COMPONENT python
  FILES_MATCHING PATTERN "*.py" PATTERN "*.pyi" PATTERN "py.typed" PATTERN "__pycache__" EXCLUDE)

# The pytest suite against the build's module and CLI (make test shows its "N passed" line).
if(SYLVA_BUILD_TESTS)
  add_test(NAME python_tests
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SYLVA_CLI=$<TARGET_FILE:sylva>;SYLVA_SHARED_DATA=${SYLVA_SHARED_DATA};PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 1200 RUN_SERIAL ON)
endif()
