// One field list per config struct (DESIGN.md rule 11). Beside its definition a config struct
// declares its fields once, as a visitor:
//   template <class V> void VisitFields(PlannerOptions& o, V&& v) {
//     v("backend", o.backend, "registry name: template, t5, http", {"planner"});
//     v("url", o.url, "http: base URL of an OpenAI-compatible server");
//   }
// and JSON (core/config_json.h), TOML (core/config_toml.h) and CLI flags (cli/config_flags.h)
// are derived from that list, so a field cannot be written but not read, or read but not flagged.
//
// A field is a bool, an integer, a floating-point number, a std::string, an enum with ADL
// overloads `std::string EnumName(E)` / `void ParseEnum(std::string_view, E*)` (the family's own
// name/parse functions), or a nested struct with its own VisitFields (a JSON object, a TOML table).
// This header includes nothing heavy: struct headers include it to spell FieldOpts.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace lcagent {

// What a field says besides its key, value and help.
struct FieldOpts {
  const char* flag = nullptr;    // CLI flag name (no dashes) where it differs from the key with '_' -> '-'
  const char* legacy = nullptr;  // an older key still read (never written), for files written before a rename
};

namespace config_detail {

// A visitor that does nothing, to detect VisitFields overloads and count fields.
struct CountingVisitor {
  std::size_t count = 0;
  template <class T>
  void operator()(const char*, T&, const char*, FieldOpts = {}) { ++count; }
};

template <class T, class = void>
struct HasFields : std::false_type {};
template <class T>
struct HasFields<T, std::void_t<decltype(VisitFields(std::declval<T&>(), std::declval<CountingVisitor&>()))>>
    : std::true_type {};

// What a value of T must be, for "must be ..." errors; `table` names a nested struct's form.
template <class T>
std::string ExpectedKind(const char* table) {
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  else if constexpr (std::is_integral_v<T>) return "an integer";
  else if constexpr (std::is_floating_point_v<T>) return "a number";
  else if constexpr (std::is_enum_v<T>) return "a name (string)";
  else if constexpr (std::is_same_v<T, std::string>) return "a string";
  else return table;
}

// True when `key` is one of `keys`.
inline bool Listed(const std::vector<std::string>& keys, const std::string& key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

// "a, b, c": the keys a reader knows, for its unknown-key error.
inline std::string Joined(const std::vector<std::string>& keys) {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

}  // namespace config_detail

// True when T declares a field list (a VisitFields overload found by ADL).
template <class T>
inline constexpr bool kHasFields = config_detail::HasFields<T>::value;

// Visits the fields of a const struct. The adapters that write only read through the references;
// VisitFields takes a non-const struct so that each struct needs one list, not two.
template <class T, class V>
void VisitConstFields(const T& c, V&& v) {
  VisitFields(const_cast<T&>(c), std::forward<V>(v));
}

// Number of fields T lists (nested structs count as one field each).
template <class T>
std::size_t FieldCount() {
  T c{};
  config_detail::CountingVisitor v;
  VisitFields(c, v);
  return v.count;
}

// "max_new_tokens" -> "max-new-tokens": the flag spelling of a key.
inline std::string DashedKey(const char* key) {
  std::string s(key);
  for (char& ch : s) {
    if (ch == '_') ch = '-';
  }
  return s;
}

}  // namespace lcagent
