#pragma once
/// \file config.hpp
/// Conventions shared by every stage's Config struct.
///
/// Each Config has its defaults in-class, a one-line doc comment per field with the unit in the
/// field name, a `Validate()` that throws std::invalid_argument, and a static
///   template <class Self, class V> static void VisitFields(Self& self, V& v)
/// that calls v("field_name", self.field_name) for every field (nested configs included). The
/// YAML loader in io/ and the round-trip tests walk configs through VisitFields, so YAML keys are
/// exactly the field names. Enums used in configs provide an EnumTable for string conversion.

#include <array>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace strux {

/// Detects `T::VisitFields(self, visitor)`.
template <typename T, typename = void>
struct HasVisitFields : std::false_type {};
struct NullFieldVisitor {
  template <typename F>
  void operator()(const char*, F&) {}
};
template <typename T>
struct HasVisitFields<
    T, std::void_t<decltype(T::VisitFields(std::declval<T&>(), std::declval<NullFieldVisitor&>()))>>
    : std::true_type {};

/// A name table for an enum: pairs of value and name. Specialize `EnumNames<E>` with
/// `static constexpr std::array<std::pair<E, const char*>, N> kTable`.
template <typename E>
struct EnumNames;

/// True when EnumNames<E> is specialized.
template <typename E, typename = void>
struct HasEnumNames : std::false_type {};
template <typename E>
struct HasEnumNames<E, std::void_t<decltype(EnumNames<E>::kTable)>> : std::true_type {};

/// The name of `value`; throws std::invalid_argument for a value not in the table.
template <typename E>
std::string ToString(E value) {
  for (const auto& [v, name] : EnumNames<E>::kTable) {
    if (v == value) return name;
  }
  throw std::invalid_argument("enum value " + std::to_string(static_cast<int>(value)) +
                              " has no name");
}

/// The value named `name`; throws std::invalid_argument listing the valid names otherwise.
template <typename E>
E FromString(const std::string& name) {
  std::string valid;
  for (const auto& [v, n] : EnumNames<E>::kTable) {
    if (name == n) return v;
    valid += valid.empty() ? n : std::string(", ") + n;
  }
  throw std::invalid_argument("unknown value '" + name + "' (valid: " + valid + ")");
}

}  // namespace strux
