/// \file module.cpp
/// The strux Python module (strux._strux; the package strux/__init__.py re-exports it).
#include <pybind11/pybind11.h>

#include "io/errors.hpp"
#include "python/config_binding.hpp"
#include "python/results.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_strux, m) {
  m.doc() =
      "strux: walls and floors in RGB-D frames (plane detection, semantic validation, fusion, "
      "structural checks), the building map and its 3D scene graph. numpy in, numpy out.";
  // Bad input names the file and the problem; all of it is a ValueError to Python.
  auto input_error =
      py::register_exception<strux::io::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<strux::io::BadFrameError>(m, "BadFrameError", input_error.ptr());
  py::register_exception<strux::io::BadDatasetError>(m, "BadDatasetError", input_error.ptr());
  strux::python::BindConfigs(m);
  strux::python::BindResults(m);
  strux::python::BindDataset(m);
  strux::python::BindPipeline(m);
  strux::python::BindMap(m);
#ifdef STRUX_VERSION
  m.attr("__version__") = STRUX_VERSION;
#endif
}
