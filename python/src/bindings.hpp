#pragma once
// The binding files' entry points, called in this order by module.cpp.
#include <pybind11/pybind11.h>

namespace sylva::python {
void bind_errors(pybind11::module_& m);
void bind_config(pybind11::module_& m);
void bind_io(pybind11::module_& m);          // Cloud, read, open (Source, Frame), pose helpers
void bind_modules(pybind11::module_& m);     // Odometry, Classifier, VdbMap, SemanticGrid
void bind_system(pybind11::module_& m);      // run, simulate
}  // namespace sylva::python
