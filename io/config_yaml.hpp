#pragma once
/// \file config_yaml.hpp
/// YAML reading and writing for any Config that follows strux's VisitFields convention
/// (strux/geometry/config.hpp): YAML keys are exactly the field names, nested configs are nested
/// maps. Supported field types: double, float, int, size_t (and other integers), bool,
/// std::string, enums with EnumNames, nested configs, std::vector of supported types, and
/// Eigen::Vector3d (written as [x, y, z]). Unknown keys, wrong types and invalid enum names are
/// errors (InputError naming the file, the key path and the problem); missing keys keep defaults.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "io/errors.hpp"
#include "strux/geometry/config.hpp"

namespace strux::io {

/// Parses the YAML file at `path` (an empty file gives a null node). Throws InputError naming
/// the file for a missing, unreadable or non-regular file (a FIFO is refused without being
/// opened), a syntax error (with line and column) or a duplicate key (CheckNoDuplicateKeys).
YAML::Node LoadYamlFile(const std::string& path);

/// Parses YAML `text` like LoadYamlFile; `source` names it in errors.
YAML::Node ParseYamlText(const std::string& text, const std::string& source);

/// Throws InputError naming `source` and the line of the second occurrence when a map anywhere
/// in `node` has the same key twice (yaml-cpp keeps both and lookups silently see the first).
void CheckNoDuplicateKeys(const YAML::Node& node, const std::string& source);

namespace yaml_detail {

// Scalar conversions shared by all instantiations (config_yaml.cpp).
bool ParseDouble(const std::string& s, double& out);  ///< Also .inf/.nan and nan/inf.
bool ParseInt(const std::string& s, long long& out);  ///< Decimal integers only.
bool ParseBool(const std::string& s, bool& out);      ///< true/false/yes/no/on/off.
std::string FormatDouble(double v);                   ///< Shortest text that reads back exactly.
std::string FormatFloat(float v);           ///< Shortest text that reads back exactly as a float.
std::string Describe(const YAML::Node& n);  ///< "'abc'", "a map", "a list"...
std::string Key(const std::string& prefix, const std::string& name);

template <typename T>
struct IsVector : std::false_type {};
template <typename T, typename A>
struct IsVector<std::vector<T, A>> : std::true_type {};

template <typename C, typename = void>
struct HasValidate : std::false_type {};
template <typename C>
struct HasValidate<C, std::void_t<decltype(std::declval<const C&>().Validate())>> : std::true_type {
};

template <typename T>
struct AlwaysFalse : std::false_type {};

[[noreturn]] inline void Fail(const std::string& where, const std::string& key,
                              const std::string& problem) {
  throw InputError(where,
                   (key.empty() ? std::string("top level") : "key '" + key + "'") + ": " + problem);
}

template <typename C>
void ValidateConfig(const C& c, const std::string& where, const std::string& key) {
  if constexpr (HasValidate<C>::value) {
    try {
      c.Validate();
    } catch (const std::exception& e) {
      Fail(where, key, std::string("invalid value: ") + e.what());
    }
  }
}

template <typename T>
void ReadValue(const YAML::Node& n, T& out, const std::string& where, const std::string& key);

/// Visitor that reads each field from a YAML map and records the names it knows.
struct FieldReader {
  const YAML::Node& node;
  const std::string& where;
  const std::string& prefix;
  std::vector<std::string> names;
  template <typename F>
  void operator()(const char* name, F& field) {
    names.emplace_back(name);
    const YAML::Node child = node[name];
    if (child) ReadValue(child, field, where, Key(prefix, name));
  }
};

template <typename C>
void ReadConfig(const YAML::Node& node, C& cfg, const std::string& where,
                const std::string& prefix) {
  if (!node || node.IsNull()) {  // Nothing given: defaults.
    ValidateConfig(cfg, where, prefix);
    return;
  }
  if (!node.IsMap()) Fail(where, prefix, "expected a map of fields, got " + Describe(node));
  FieldReader reader{node, where, prefix, {}};
  C::VisitFields(cfg, reader);
  for (const auto& kv : node) {
    const std::string k = kv.first.Scalar();
    bool known = false;
    for (const auto& n : reader.names) known = known || n == k;
    if (!known) {
      std::string valid;
      for (const auto& n : reader.names) valid += (valid.empty() ? "" : ", ") + n;
      Fail(where, Key(prefix, k), "unknown key (valid here: " + valid + ")");
    }
  }
  ValidateConfig(cfg, where, prefix);
}

template <typename T>
void ReadValue(const YAML::Node& n, T& out, const std::string& where, const std::string& key) {
  if constexpr (HasVisitFields<T>::value) {
    ReadConfig(n, out, where, key);
  } else if constexpr (IsVector<T>::value) {
    if (!n.IsSequence()) Fail(where, key, "expected a list, got " + Describe(n));
    T v;
    for (size_t i = 0; i < n.size(); ++i) {
      typename T::value_type x{};
      ReadValue(n[i], x, where, key + "[" + std::to_string(i) + "]");
      v.push_back(std::move(x));
    }
    out = std::move(v);
  } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
    if (!n.IsSequence() || n.size() != 3) {
      Fail(where, key, "expected a list of 3 numbers, got " + Describe(n));
    }
    for (int i = 0; i < 3; ++i) ReadValue(n[i], out[i], where, key + "[" + std::to_string(i) + "]");
  } else {
    if (!n.IsScalar()) Fail(where, key, "expected a single value, got " + Describe(n));
    const std::string& s = n.Scalar();
    if constexpr (std::is_same_v<T, std::string>) {
      out = s;
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!ParseBool(s, out)) Fail(where, key, "expected true or false, got '" + s + "'");
    } else if constexpr (std::is_enum_v<T>) {
      static_assert(HasEnumNames<T>::value, "config enum needs an EnumNames<E> specialization");
      try {
        out = FromString<T>(s);
      } catch (const std::invalid_argument& e) {
        Fail(where, key, e.what());
      }
    } else if constexpr (std::is_floating_point_v<T>) {
      double x = 0.0;
      if (!ParseDouble(s, x)) Fail(where, key, "expected a number, got '" + s + "'");
      out = static_cast<T>(x);
    } else if constexpr (std::is_integral_v<T>) {
      long long x = 0;
      if (!ParseInt(s, x)) Fail(where, key, "expected an integer, got '" + s + "'");
      if constexpr (std::is_unsigned_v<T>) {
        if (x < 0) Fail(where, key, "expected a non-negative integer, got '" + s + "'");
      }
      if (static_cast<long long>(static_cast<T>(x)) != x) {
        Fail(where, key, "integer out of range: '" + s + "'");
      }
      out = static_cast<T>(x);
    } else {
      static_assert(AlwaysFalse<T>::value, "unsupported config field type for YAML");
    }
  }
}

template <typename T>
YAML::Node WriteValue(const T& v);

struct FieldWriter {
  YAML::Node node{YAML::NodeType::Map};
  template <typename F>
  void operator()(const char* name, const F& field) {
    node[name] = WriteValue(field);
  }
};

template <typename T>
YAML::Node WriteValue(const T& v) {
  if constexpr (HasVisitFields<T>::value) {
    FieldWriter w;
    T::VisitFields(v, w);
    return w.node;
  } else if constexpr (IsVector<T>::value || std::is_same_v<T, Eigen::Vector3d>) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(v.size()); ++i) {
      seq.push_back(WriteValue(v[i]));
    }
    seq.SetStyle(YAML::EmitterStyle::Flow);
    return seq;
  } else if constexpr (std::is_same_v<T, std::string>) {
    return YAML::Node(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    return YAML::Node(v ? "true" : "false");
  } else if constexpr (std::is_enum_v<T>) {
    return YAML::Node(ToString(v));
  } else if constexpr (std::is_same_v<T, float>) {
    return YAML::Node(FormatFloat(v));
  } else if constexpr (std::is_floating_point_v<T>) {
    return YAML::Node(FormatDouble(static_cast<double>(v)));
  } else if constexpr (std::is_integral_v<T>) {
    return YAML::Node(std::to_string(v));
  } else {
    static_assert(AlwaysFalse<T>::value, "unsupported config field type for YAML");
  }
}

std::string Emit(const YAML::Node& node);

}  // namespace yaml_detail

/// Reads config `C` from `node` (a map of field names; null gives the defaults), then calls
/// C::Validate(). `where` names the source in messages (the file); `key_prefix` is the key path
/// of `node` inside that file ("" at the top). Throws InputError naming `where`, the key path and
/// the problem (unknown key, wrong type, invalid enum name, failed validation).
template <typename C>
C ConfigFromYaml(const YAML::Node& node, const std::string& where,
                 const std::string& key_prefix = "") {
  static_assert(HasVisitFields<C>::value, "ConfigFromYaml needs a Config with VisitFields");
  C cfg;
  yaml_detail::ReadConfig(node, cfg, where, key_prefix);  // Validates each level.
  return cfg;
}

/// Loads config `C` from the YAML file at `path`. When `section` is non-empty and the file's top
/// level is a map with key `section`, the config is read from under that key (a larger config that
/// nests this one, e.g. `detector:` in a pipeline config); otherwise from the top level.
/// Throws InputError naming the file, the key path and the problem.
template <typename C>
C LoadConfigYaml(const std::string& path, const std::string& section = "") {
  const YAML::Node root = LoadYamlFile(path);
  if (!section.empty() && root.IsMap() && root[section]) {
    return ConfigFromYaml<C>(root[section], path, section);
  }
  return ConfigFromYaml<C>(root, path);
}

/// `cfg` as a YAML document (block maps, lists in flow style, numbers that read back exactly).
/// With a non-empty `section` the config is nested under that key (as LoadConfigYaml reads it).
template <typename C>
std::string ConfigToYaml(const C& cfg, const std::string& section = "") {
  static_assert(HasVisitFields<C>::value, "ConfigToYaml needs a Config with VisitFields");
  if (section.empty()) return yaml_detail::Emit(yaml_detail::WriteValue(cfg));
  YAML::Node root(YAML::NodeType::Map);
  root[section] = yaml_detail::WriteValue(cfg);
  return yaml_detail::Emit(root);
}

}  // namespace strux::io
