// JSON form of a config struct, derived from its field list (core/config_fields.h): an object
// with one key per field, nested structs as nested objects, enums by name.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config_fields.h"
#include "core/error.h"

namespace lcagent {

template <class T>
nlohmann::json FieldsToJson(const T& c);

namespace config_detail {

template <class T>
void FieldsFromJsonAt(const nlohmann::json& j, T& c, const std::string& source, const std::string& prefix);

// Writes each visited field into an object.
struct JsonWriter {
  nlohmann::json& out;
  template <class T>
  void operator()(const char* key, T& value, const char*, FieldOpts = {}) {
    if constexpr (kHasFields<T>) out[key] = FieldsToJson(value);
    else if constexpr (std::is_enum_v<T>) out[key] = EnumName(value);
    else out[key] = value;
  }
};

// Reads each visited field from an object and refuses the keys no field asked for.
class JsonReader {
 public:
  // `prefix` is the key path of the object ("" at the top, "env." inside "env").
  JsonReader(const nlohmann::json& j, const std::string& source, const std::string& prefix)
      : j_(j), book_(source, prefix, "\"") {
    if (!j_.is_object()) {
      throw Error(source + ": " + (prefix.empty() ? "the config" : "\"" + book_.Table() + "\"") +
                  " must be a JSON object, got " + j_.dump());
    }
  }

  template <class T>
  void operator()(const char* key, T& field, const char*, FieldOpts opts = {}) {
    std::string path;
    auto find = [this](const char* k) -> const nlohmann::json* {
      auto it = j_.find(k);
      return it == j_.end() ? nullptr : &*it;
    };
    if (const nlohmann::json* v = book_.Lookup(key, opts, find, &path)) Read(*v, field, path);
  }

  // Throws for the first key no field asked for.
  void Finish() const {
    for (const auto& item : j_.items()) book_.CheckKnown(item.key());
  }

 private:
  [[noreturn]] void WrongType(const std::string& path, const nlohmann::json& v, const std::string& kind) const {
    throw Error(book_.source() + ": \"" + path + "\" must be " + kind + ", got " + v.dump());
  }

  template <class T>
  void Read(const nlohmann::json& v, T& field, const std::string& path) const {
    const std::string kind = ExpectedKind<T>("a JSON object");
    if constexpr (kHasFields<T>) {
      FieldsFromJsonAt(v, field, book_.source(), path + ".");
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!v.is_boolean()) WrongType(path, v, kind);
      field = v.get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!v.is_number_integer()) WrongType(path, v, kind);
      const bool fits = v.is_number_unsigned()
                            ? v.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<T>::max())
                            : v.get<int64_t>() >= static_cast<int64_t>(std::numeric_limits<T>::min()) &&
                                  (std::is_unsigned_v<T> ||
                                   v.get<int64_t>() <= static_cast<int64_t>(std::numeric_limits<T>::max()));
      if (!fits) WrongType(path, v, kind + " in the range of its type");
      field = v.get<T>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!v.is_number()) WrongType(path, v, kind);
      field = v.get<T>();
    } else if constexpr (std::is_enum_v<T>) {
      if (!v.is_string()) WrongType(path, v, kind);
      try {
        ParseEnum(v.get<std::string>(), &field);
      } catch (const Error& e) {
        throw Error(book_.source() + ": \"" + path + "\": " + e.what());
      }
    } else {
      static_assert(std::is_same_v<T, std::string>, "a config field is a bool, number, string, enum or struct");
      if (!v.is_string()) WrongType(path, v, kind);
      field = v.get<std::string>();
    }
  }

  const nlohmann::json& j_;
  KeyBook book_;
};

// FieldsFromJson for the object at key path `prefix`.
template <class T>
void FieldsFromJsonAt(const nlohmann::json& j, T& c, const std::string& source, const std::string& prefix) {
  JsonReader r(j, source, prefix);
  VisitFields(c, r);
  r.Finish();
}

}  // namespace config_detail

// The JSON object of every field of `c` (legacy names are never written).
template <class T>
nlohmann::json FieldsToJson(const T& c) {
  nlohmann::json j = nlohmann::json::object();
  VisitConstFields(c, config_detail::JsonWriter{j});
  return j;
}

// Reads `j` into `c`: absent keys keep c's values; an unknown key, a wrongly typed value or an
// unknown enum name throws lcagent::Error naming `source` and the key path ("env.horizon").
template <class T>
void FieldsFromJson(const nlohmann::json& j, T& c, const std::string& source) {
  config_detail::FieldsFromJsonAt(j, c, source, "");
}

}  // namespace lcagent
