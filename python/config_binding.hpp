#pragma once
/// \file config_binding.hpp
/// Python classes for strux's Config structs, built generically from each Config's VisitFields
/// (strux/geometry/config.hpp), never from a hand-written field list: one property per field
/// whose name is the YAML key, nested configs as nested objects (`cfg.detector.method`), enums as
/// their YAML names, lists as lists, Eigen::Vector3d as [x, y, z]. Every assignment is checked
/// (TypeError for a wrong type) and validated with the Config's own Validate() on a copy, so a
/// bad value raises ValueError with the C++ message and leaves the config unchanged.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <type_traits>
#include <vector>

#include "io/config_yaml.hpp"
#include "python/arrays.hpp"
#include "strux/geometry/config.hpp"

namespace strux::python {

namespace config_detail {

using io::yaml_detail::HasValidate;
using io::yaml_detail::IsVector;
using io::yaml_detail::Key;

/// The Python class name of config C: its C++ name without namespaces.
template <typename C>
std::string ConfigName() {
  const std::string full = py::type_id<C>();
  const size_t colon = full.rfind("::");
  return colon == std::string::npos ? full : full.substr(colon + 2);
}

/// The Python type of field type T, for docstrings and messages.
template <typename T>
std::string TypeName() {
  if constexpr (HasVisitFields<T>::value) {
    return ConfigName<T>();
  } else if constexpr (IsVector<T>::value) {
    return "list[" + TypeName<typename T::value_type>() + "]";
  } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
    return "[x, y, z]";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "str";
  } else if constexpr (std::is_same_v<T, bool>) {
    return "bool";
  } else if constexpr (std::is_enum_v<T>) {
    std::string names;
    for (const auto& entry : EnumNames<T>::kTable) {
      names += (names.empty() ? "'" : ", '") + std::string(entry.second) + "'";
    }
    return "str, one of " + names;
  } else if constexpr (std::is_floating_point_v<T>) {
    return "float";
  } else {
    static_assert(std::is_integral_v<T>, "unsupported config field type");
    return std::is_unsigned_v<T> ? "int >= 0" : "int";
  }
}

template <typename C>
py::dict ConfigToDict(const C& cfg);

/// A field's value as a new Python object (nested configs as dicts).
template <typename T>
py::object ToPython(const T& v) {
  if constexpr (HasVisitFields<T>::value) {
    return ConfigToDict(v);
  } else if constexpr (IsVector<T>::value || std::is_same_v<T, Eigen::Vector3d>) {
    py::list out;
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(v.size()); ++i) {
      out.append(ToPython(v[i]));
    }
    return std::move(out);
  } else if constexpr (std::is_enum_v<T>) {
    return py::str(ToString(v));
  } else {
    return py::cast(v);
  }
}

/// TypeError "KEY: expected TYPE, got WHAT".
[[noreturn]] void ThrowWrongType(const std::string& key, const std::string& expected,
                                 const py::handle& got);
/// `h` as a number (int or float, numpy scalars too; not bool, not str), else TypeError.
double NumberFromPython(const py::handle& h, const std::string& key);
/// `h` as an integer (int or numpy integer; not bool, not float), else TypeError.
long long IntegerFromPython(const py::handle& h, const std::string& key);
/// `h` as a list or tuple, else TypeError.
py::sequence SequenceFromPython(const py::handle& h, const std::string& key,
                                const std::string& expected);

/// A field's value from Python; TypeError for a wrong type, ValueError for a bad enum name or an
/// integer out of range. `key` is the field's path for messages.
template <typename T>
T FromPython(const py::handle& h, const std::string& key) {
  if constexpr (IsVector<T>::value) {
    T out;
    const py::sequence s = SequenceFromPython(h, key, TypeName<T>());
    for (size_t i = 0; i < s.size(); ++i) {
      out.push_back(FromPython<typename T::value_type>(s[i], key + "[" + std::to_string(i) + "]"));
    }
    return out;
  } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
    const py::sequence s = SequenceFromPython(h, key, "a list of 3 numbers");
    if (s.size() != 3) ThrowWrongType(key, "a list of 3 numbers", h);
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i)
      out[i] = NumberFromPython(s[i], key + "[" + std::to_string(i) + "]");
    return out;
  } else if constexpr (std::is_same_v<T, std::string> || std::is_enum_v<T>) {
    if (!py::isinstance<py::str>(h)) ThrowWrongType(key, TypeName<T>(), h);
    if constexpr (std::is_enum_v<T>) {
      try {
        return FromString<T>(h.cast<std::string>());
      } catch (const std::invalid_argument& e) {
        throw py::value_error(key + ": " + e.what());
      }
    } else {
      return h.cast<std::string>();
    }
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!py::isinstance<py::bool_>(h)) ThrowWrongType(key, "bool", h);
    return h.cast<bool>();
  } else if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(NumberFromPython(h, key));
  } else {
    const long long x = IntegerFromPython(h, key);
    if ((std::is_unsigned_v<T> && x < 0) || static_cast<long long>(static_cast<T>(x)) != x) {
      throw py::value_error(key + ": integer out of range for " + TypeName<T>() + ": " +
                            std::to_string(x));
    }
    return static_cast<T>(x);
  }
}

template <typename C>
void AssignFields(C& cfg, const py::dict& values, const std::string& prefix);

/// Assigns `value` to `field` without validation: a nested config from an object of its class
/// or a dict of its fields, any other field through FromPython.
template <typename F>
void AssignField(F& field, const py::handle& value, const std::string& key) {
  if constexpr (HasVisitFields<F>::value) {
    if (py::isinstance<F>(value)) {
      field = value.cast<const F&>();
    } else if (py::isinstance<py::dict>(value)) {
      AssignFields(field, py::reinterpret_borrow<py::dict>(value), key);
    } else {
      ThrowWrongType(key, ConfigName<F>() + " or a dict of its fields", value);
    }
  } else {
    field = FromPython<F>(value, key);
  }
}

/// The field names of C, comma-separated (for "unknown field" messages).
template <typename C>
std::string FieldNames() {
  C probe;
  std::string names;
  auto collect = [&names](const char* name, auto&) {
    names += (names.empty() ? "" : ", ") + std::string(name);
  };
  C::VisitFields(probe, collect);
  return names;
}

/// Assigns every entry of `values` (field name -> value, nested dicts for nested configs) to
/// `cfg` without validation; ValueError for an unknown field (listing the valid ones).
template <typename C>
void AssignFields(C& cfg, const py::dict& values, const std::string& prefix) {
  for (const auto& item : values) {
    if (!py::isinstance<py::str>(item.first)) ThrowWrongType(prefix, "str field names", item.first);
    const std::string name = item.first.cast<std::string>();
    bool found = false;
    auto assign = [&](const char* field_name, auto& field) {
      if (name != field_name) return;
      found = true;
      AssignField(field, item.second, Key(prefix, name));
    };
    C::VisitFields(cfg, assign);
    if (!found) {
      throw py::value_error(Key(prefix, name) + ": unknown field of " + ConfigName<C>() +
                            " (valid: " + FieldNames<C>() + ")");
    }
  }
}

/// Assigns `values` to a copy of `cfg`, validates the copy (C::Validate's std::invalid_argument
/// becomes ValueError with its message), and only then stores it in `cfg`.
template <typename C>
void UpdateConfig(C& cfg, const py::dict& values) {
  C updated = cfg;
  AssignFields(updated, values, "");
  if constexpr (HasValidate<C>::value) updated.Validate();
  cfg = std::move(updated);
}

template <typename C>
py::dict ConfigToDict(const C& cfg) {
  py::dict out;
  auto put = [&out](const char* name, const auto& field) { out[name] = ToPython(field); };
  C::VisitFields(cfg, put);
  return out;
}

/// The field `name` of type F of `cfg` (found through VisitFields; the name is known to exist).
template <typename F, typename C>
F& FieldByName(C& cfg, const std::string& name) {
  F* found = nullptr;
  auto find = [&](const char* field_name, auto& field) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, F>) {
      if (name == field_name) found = &field;
    }
  };
  C::VisitFields(cfg, find);
  return *found;
}

}  // namespace config_detail
template <typename C>
py::class_<C> BindConfig(py::module_& m);
namespace config_detail {

/// Adds one property per field of C to `cls`, registering nested config classes first.
template <typename C>
void AddFieldProperties(py::module_& m, py::class_<C>& cls) {
  C defaults;
  auto add = [&](const char* field_name, auto& default_value) {
    using F = std::decay_t<decltype(default_value)>;
    const std::string name = field_name;
    auto set = [name](C& self, const py::object& value) {
      py::dict one;
      one[py::str(name)] = value;
      UpdateConfig(self, one);
    };
    if constexpr (HasVisitFields<F>::value) {
      BindConfig<F>(m);
      const std::string doc = ConfigName<F>() + " (YAML section '" + name + "').";
      cls.def_property(
          field_name, [name](C& self) -> F& { return FieldByName<F>(self, name); }, set,
          py::return_value_policy::reference_internal, doc.c_str());
    } else {
      const std::string doc = TypeName<F>() + "; default " +
                              py::repr(ToPython(default_value)).template cast<std::string>() + ".";
      cls.def_property(
          field_name, [name](C& self) { return ToPython(FieldByName<F>(self, name)); }, set,
          doc.c_str());
    }
  };
  C::VisitFields(defaults, add);
}

/// YAML text -> C (io::ConfigFromYaml: unknown keys, wrong types and failed validation raise
/// strux.InputError, a ValueError, naming `where` and the key path).
template <typename C>
C ConfigFromYamlText(const std::string& text, const std::string& where) {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw io::InputError(where, std::string("YAML syntax error: ") + e.what());
  }
  return io::ConfigFromYaml<C>(node, where);
}

/// Adds construction, dict and YAML conversion, copying, comparison and pickling to `cls`.
template <typename C>
void AddConfigMethods(py::class_<C>& cls) {
  cls.def(py::init([](const py::kwargs& fields) {
            C cfg;
            UpdateConfig(cfg, fields);
            return cfg;
          }),
          "Defaults, with any fields given as keywords (nested configs as dicts); validated.")
      .def(
          "update", [](C& self, const py::dict& fields) { UpdateConfig(self, fields); },
          py::arg("fields"),
          "Sets several fields at once (nested dicts for nested configs) and validates once, so "
          "fields that constrain each other can change together. On error nothing changes.")
      .def("to_dict", &ConfigToDict<C>, "All fields as a nested dict (YAML key -> value).")
      .def(
          "to_yaml", [](const C& self) { return io::ConfigToYaml(self); },
          "The config as YAML, as `strux ... --config` reads it.")
      .def_static(
          "from_yaml",
          [](const std::string& text) { return ConfigFromYamlText<C>(text, "<string>"); },
          py::arg("text"), "Reads YAML text (missing keys keep their defaults).")
      .def_static("load", &io::LoadConfigYaml<C>, py::arg("path"), py::arg("section") = "",
                  "Reads a YAML file; with `section`, from under that top-level key when present.")
      .def(
          "validate",
          [](const C& self) {
            if constexpr (HasValidate<C>::value) self.Validate();
          },
          "Raises ValueError naming the bad field (assignments already validate).")
      .def(
          "copy", [](const C& self) { return C(self); }, "An independent copy.")
      .def("__copy__", [](const C& self) { return C(self); })
      .def("__deepcopy__", [](const C& self, const py::object&) { return C(self); })
      .def(
          "__eq__",
          [](const C& a, const C& b) { return io::ConfigToYaml(a) == io::ConfigToYaml(b); },
          py::is_operator())
      .def("__repr__",
           [](const C& self) {
             return ConfigName<C>() + "(" +
                    py::repr(ConfigToDict(self)).template cast<std::string>() + ")";
           })
      .def(py::pickle(
          [](const C& self) { return io::ConfigToYaml(self); },
          [](const std::string& text) { return ConfigFromYamlText<C>(text, "<pickle>"); }));
}

}  // namespace config_detail

/// Registers config C (and, first, every config nested in it) as a Python class of `m` named
/// after the C++ struct; a class already registered is left alone. Returns the class.
template <typename C>
py::class_<C> BindConfig(py::module_& m) {
  if (py::detail::get_type_info(typeid(C))) {
    return py::reinterpret_borrow<py::class_<C>>(py::type::of<C>());
  }
  const std::string name = config_detail::ConfigName<C>();
  const std::string doc = name +
                          ": attributes are the YAML keys of this section (strux/ C++ struct "
                          "of the same name documents each field). Assignments are type-checked "
                          "and validated; a bad value raises ValueError and changes nothing.";
  py::class_<C> cls(m, name.c_str(), doc.c_str());
  config_detail::AddFieldProperties(m, cls);
  config_detail::AddConfigMethods(cls);
  return cls;
}

/// Registers strux.PipelineConfig with all its sections and strux.ClassMap.
void BindConfigs(py::module_& m);

}  // namespace strux::python
