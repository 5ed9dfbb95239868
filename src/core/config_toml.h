// TOML form of a config struct, derived from its field list (core/config_fields.h): a table with
// one key per field, nested structs as sub-tables, enums by name. The same keys as the JSON form.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/config_fields.h"
#include "core/error.h"

namespace lcagent {

template <class T>
toml::table FieldsToToml(const T& c);
template <class T>
void FieldsFromToml(const toml::table& t, T& c, const std::string& source, const std::string& prefix = "");

namespace config_detail {

// Writes each visited field into a table.
struct TomlWriter {
  toml::table& out;
  template <class T>
  void operator()(const char* key, T& value, const char*, FieldOpts = {}) {
    if constexpr (kHasFields<T>) {
      out.insert_or_assign(key, FieldsToToml(value));
    } else if constexpr (std::is_enum_v<T>) {
      out.insert_or_assign(key, std::string(EnumName(value)));
    } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
      out.insert_or_assign(key, value);
    } else if constexpr (std::is_integral_v<T>) {
      // TOML integers are 64-bit signed.
      if (std::is_unsigned_v<T> && static_cast<uint64_t>(value) > uint64_t(std::numeric_limits<int64_t>::max())) {
        throw Error(std::string("TOML: \"") + key + "\" = " + std::to_string(value) + " exceeds TOML's 64-bit integers");
      }
      out.insert_or_assign(key, static_cast<int64_t>(value));
    } else {
      out.insert_or_assign(key, static_cast<double>(value));
    }
  }
};

// Reads each visited field from a table and refuses the keys no field asked for.
class TomlReader {
 public:
  // `prefix` is the key path of the table ("planner." for the [planner] table).
  TomlReader(const toml::table& t, const std::string& source, const std::string& prefix)
      : t_(t), book_(source, prefix, "") {}

  template <class T>
  void operator()(const char* key, T& field, const char*, FieldOpts opts = {}) {
    std::string path;
    auto find = [this](const char* k) { return t_.get(k); };
    if (const toml::node* v = book_.Lookup(key, opts, find, &path)) Read(*v, field, path);
  }

  // Throws for the first key no field asked for.
  void Finish() const {
    for (const auto& [k, v] : t_) book_.CheckKnown(std::string(k.str()));
  }

 private:
  [[noreturn]] void WrongType(const std::string& path, const std::string& kind) const {
    throw Error(book_.source() + ": " + path + " must be " + kind);
  }

  template <class T>
  void Read(const toml::node& v, T& field, const std::string& path) const {
    const std::string kind = ExpectedKind<T>("a table");
    if constexpr (kHasFields<T>) {
      if (!v.is_table()) WrongType(path, kind);
      FieldsFromToml(*v.as_table(), field, book_.source(), path + ".");
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!v.is_boolean()) WrongType(path, kind);
      field = v.as_boolean()->get();
    } else if constexpr (std::is_integral_v<T>) {
      if (!v.is_integer()) WrongType(path, kind);
      const int64_t x = v.as_integer()->get();
      const bool fits = x >= static_cast<int64_t>(std::numeric_limits<T>::min()) &&
                        (sizeof(T) >= sizeof(int64_t) || x <= static_cast<int64_t>(std::numeric_limits<T>::max()));
      if (!fits) WrongType(path, kind + " in the range of its type");
      field = static_cast<T>(x);
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!v.is_number()) WrongType(path, kind);
      field = static_cast<T>(v.is_integer() ? static_cast<double>(v.as_integer()->get()) : v.as_floating_point()->get());
    } else if constexpr (std::is_enum_v<T>) {
      if (!v.is_string()) WrongType(path, kind);
      try {
        ParseEnum(v.as_string()->get(), &field);
      } catch (const Error& e) {
        throw Error(book_.source() + ": " + path + ": " + e.what());
      }
    } else {
      static_assert(std::is_same_v<T, std::string>, "a config field is a bool, number, string, enum or struct");
      if (!v.is_string()) WrongType(path, kind);
      field = v.as_string()->get();
    }
  }

  const toml::table& t_;
  KeyBook book_;
};

}  // namespace config_detail

// The TOML table of every field of `c` (legacy names are never written).
template <class T>
toml::table FieldsToToml(const T& c) {
  toml::table t;
  VisitConstFields(c, config_detail::TomlWriter{t});
  return t;
}

// Reads table `t` into `c`: absent keys keep c's values; an unknown key, a wrongly typed value or an
// unknown enum name throws lcagent::Error naming `source` and the key path (`prefix` + key).
template <class T>
void FieldsFromToml(const toml::table& t, T& c, const std::string& source, const std::string& prefix) {
  config_detail::TomlReader r(t, source, prefix);
  VisitFields(c, r);
  r.Finish();
}

}  // namespace lcagent
