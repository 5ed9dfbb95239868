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

#include "core/error.h"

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

// The keys a reader of one object or table was asked for, and the old names it accepts; the
// legacy-name rule and the unknown-key refusal shared by the JSON and TOML readers.
class KeyBook {
 public:
  // `quote` wraps key paths in messages ("\"" for JSON, "" for TOML, as each format's users write them).
  KeyBook(std::string source, std::string prefix, std::string quote)
      : source_(std::move(source)), prefix_(std::move(prefix)), quote_(std::move(quote)) {}

  // Records `key` and returns find(key), or find(opts.legacy) when only the old name is given, with
  // *path set to the key path found; throws lcagent::Error when both names are given.
  template <class Find>
  auto Lookup(const char* key, FieldOpts opts, Find find, std::string* path) -> decltype(find(key)) {
    known_.push_back(key);
    auto v = find(key);
    *path = prefix_ + key;
    if (!opts.legacy) return v;
    legacy_.push_back(opts.legacy);
    auto old = find(opts.legacy);
    if (old && v) {
      throw Error(source_ + ": both " + Quoted(key) + " and its old name " + Quoted(opts.legacy) +
                  " are given; keep " + Quoted(key));
    }
    if (!old) return v;
    *path = prefix_ + opts.legacy;
    return old;
  }

  // Throws lcagent::Error when no field asked for `key`.
  void CheckKnown(const std::string& key) const {
    if (Listed(known_, key) || Listed(legacy_, key)) return;
    throw Error(source_ + ": unknown key " + Quoted(key) + " (known" + (prefix_.empty() ? "" : " in " + Table()) +
                ": " + Joined(known_) + ")");
  }

  // The quoted key path of `key` in this object.
  std::string Quoted(const std::string& key) const { return quote_ + prefix_ + key + quote_; }
  // The key path of this object ("env"), "" at the top.
  std::string Table() const { return prefix_.empty() ? "" : prefix_.substr(0, prefix_.size() - 1); }
  // Where the object came from (a file name), for messages.
  const std::string& source() const { return source_; }

 private:
  std::string source_, prefix_, quote_;
  std::vector<std::string> known_, legacy_;  // keys of the fields; their old names (read, never listed)
};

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
