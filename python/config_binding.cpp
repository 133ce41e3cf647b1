/// \file config_binding.cpp
/// The scalar checks of the config classes and their registration (see config_binding.hpp).
#include "python/config_binding.hpp"

#include "backends/labels/class_map_yaml.hpp"
#include "strux/pipeline/pipeline.hpp"

namespace strux::python {
namespace config_detail {
namespace {

bool IsBoolOrText(const py::handle& h) {
  return py::isinstance<py::bool_>(h) || py::isinstance<py::str>(h) || py::isinstance<py::bytes>(h);
}

}  // namespace

void ThrowWrongType(const std::string& key, const std::string& expected, const py::handle& got) {
  throw py::type_error((key.empty() ? std::string("value") : key) + ": expected " + expected +
                       ", got " + DescribeObject(got));
}

double NumberFromPython(const py::handle& h, const std::string& key) {
  // Python and numpy numbers; not bool (True is no distance) and not text.
  if (IsBoolOrText(h) || !(PyFloat_Check(h.ptr()) || PyIndex_Check(h.ptr()) ||
                           PyObject_HasAttrString(h.ptr(), "__float__"))) {
    ThrowWrongType(key, "a number", h);
  }
  return py::float_(py::reinterpret_borrow<py::object>(h)).cast<double>();
}

long long IntegerFromPython(const py::handle& h, const std::string& key) {
  if (IsBoolOrText(h) || !PyIndex_Check(h.ptr())) ThrowWrongType(key, "an int", h);
  const py::int_ i(py::reinterpret_borrow<py::object>(h));
  int overflow = 0;
  const long long x = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  if (overflow != 0) throw py::value_error(key + ": integer out of range");
  return x;
}

py::sequence SequenceFromPython(const py::handle& h, const std::string& key,
                                const std::string& expected) {
  if (!py::isinstance<py::list>(h) && !py::isinstance<py::tuple>(h)) {
    ThrowWrongType(key, expected, h);
  }
  return py::reinterpret_borrow<py::sequence>(h);
}

}  // namespace config_detail

void BindConfigs(py::module_& m) {
  BindConfig<pipeline::PipelineConfig>(m).doc() =
      "All stage configurations of the pipeline, as in the YAML file of `strux detect --config` "
      "(sections sensor, detector, semantic, fusion, validation, floor_tracker, completion, "
      "free_top_memory, gravity, keyframes, map). Attributes are the YAML keys; nested sections "
      "are objects (cfg.detector.method = 'ransac'). Assignments are type-checked and "
      "validated: a bad value raises ValueError with the C++ message and changes nothing.";
  BindConfig<semantics::ClassMap>(m)
      .def_static("preset", &semantics::ClassMap::Preset, py::arg("name"),
                  "A built-in class map: 'ade20k', 'coco-panoptic', 'nyu40', 'scannet-raw'.")
      .def_static("presets", &semantics::ClassMap::PresetNames, "Names accepted by preset().")
      .def_static("from_file", &io::LoadClassMap, py::arg("preset_or_path"),
                  "A preset name or a YAML class map file (docs/segmentation.md).")
      .doc() =
      "Which class ids of a label set mean wall, floor, ceiling or 'no label' (fields as in a "
      "class-map YAML file). ClassMap.preset('nyu40') gives a built-in one.";
}

}  // namespace strux::python
