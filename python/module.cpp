// cohex._cohex: the extension module behind the Python package cohex (python/cohex). It holds
// no implementation of its own: each function calls the library the CLI calls, and most pass
// JSON text, which the package turns into dicts and lists.

#include <pybind11/pybind11.h>

#include "core/error.h"
#include "core/interrupt.h"
#include "python/bindings.h"

#ifndef COHEX_VERSION
#define COHEX_VERSION "unknown"
#endif

PYBIND11_MODULE(_cohex, m) {
  namespace py = pybind11;
  m.doc() = "cohex's C++ libraries; use the package cohex, not this module";
  m.attr("__version__") = COHEX_VERSION;
  // Bad input: the message is the one the CLI prints before exiting 2.
  py::register_exception<cohex::UserError>(m, "UserError", PyExc_ValueError);
  py::register_exception<cohex::Interrupted>(m, "Interrupted", PyExc_KeyboardInterrupt);
  cohex::python::add_data(m);
  cohex::python::add_rules(m);
  cohex::python::add_eval(m);
  cohex::python::add_model(m);
  cohex::python::add_datagen(m);
  cohex::python::add_explain(m);
}
