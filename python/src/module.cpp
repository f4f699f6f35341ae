// sylva._sylva: the library's Python bindings (issue 25). The package python/sylva re-exports them
// with docstrings and type stubs; see python/README section in the top README.
#include <string>

#include "bindings.hpp"
#include "common.hpp"

namespace sylva::python {
namespace {
PyObject* g_error = nullptr;
PyObject* g_file_error = nullptr;

// The library has one error type; the ones a missing or unwritable file causes are also OSError.
bool is_file_error(const std::string& what) {
  for (const char* p : {"no such file", "cannot open", "cannot read", "cannot create", "cannot write to", "write failed",
                        "model file not found", "is a directory", "storage file named in metadata.yaml is missing"})
    if (what.rfind(p, 0) == 0) return true;
  return false;
}
}  // namespace

void bind_errors(py::module_& m) {
  g_error = PyErr_NewExceptionWithDoc("sylva.Error",
                                      "The library's sylva::Error: bad input, file or option. str(e) is the one-line "
                                      "message the CLI prints after 'sylva: error: '.",
                                      PyExc_ValueError, nullptr);
  py::tuple bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_OSError));
  g_file_error = PyErr_NewExceptionWithDoc("sylva.FileError", "A sylva.Error about a file (missing, unreadable): also an OSError.",
                                           bases.ptr(), nullptr);
  m.attr("Error") = py::handle(g_error);
  m.attr("FileError") = py::handle(g_file_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(is_file_error(e.what()) ? g_file_error : g_error, e.message().c_str());
    }
  });
}

}  // namespace sylva::python

PYBIND11_MODULE(_sylva, m) {
  m.doc() = "sylva's C++ library: readers, odometry, classifier, VDB map, semantic grid, the system runner.";
  m.attr("__version__") = SYLVA_PROJECT_VERSION;
  sylva::python::bind_errors(m);
  sylva::python::bind_config(m);
  sylva::python::bind_io(m);
  sylva::python::bind_modules(m);
  sylva::python::bind_system(m);
}
