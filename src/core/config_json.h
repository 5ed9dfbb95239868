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
template <class T>
void FieldsFromJson(const nlohmann::json& j, T& c, const std::string& source);

namespace config_detail {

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

// Reads each visited field from an object and remembers the keys it knows, to refuse the others.
class JsonReader {
 public:
  // `prefix` is the key path of the object ("" at the top, "env." inside "env").
  JsonReader(const nlohmann::json& j, std::string source, std::string prefix)
      : j_(j), source_(std::move(source)), prefix_(std::move(prefix)) {
    if (!j_.is_object()) {
      throw Error(source_ + ": " + (prefix_.empty() ? "the config" : "\"" + Trimmed(prefix_) + "\"") +
                  " must be a JSON object, got " + j_.dump());
    }
  }

  template <class T>
  void operator()(const char* key, T& field, const char*, FieldOpts opts = {}) {
    known_.push_back(key);
    const nlohmann::json* v = Find(key);
    if (opts.legacy) {
      legacy_.push_back(opts.legacy);
      const nlohmann::json* old = Find(opts.legacy);
      if (old && v) {
        throw Error(source_ + ": both \"" + prefix_ + key + "\" and its old name \"" + prefix_ + opts.legacy +
                    "\" are given; keep \"" + prefix_ + key + "\"");
      }
      if (old) {
        v = old;
        key = opts.legacy;
      }
    }
    if (v) Read(*v, field, prefix_ + key);
  }

  // Throws for the first key no field asked for.
  void Finish() const {
    for (const auto& item : j_.items()) {
      if (Listed(known_, item.key()) || Listed(legacy_, item.key())) continue;
      throw Error(source_ + ": unknown key \"" + prefix_ + item.key() + "\" (known" +
                  (prefix_.empty() ? "" : " in " + Trimmed(prefix_)) + ": " + Joined(known_) + ")");
    }
  }

 private:
  static std::string Trimmed(const std::string& prefix) { return prefix.substr(0, prefix.size() - 1); }

  const nlohmann::json* Find(const char* key) const {
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }

  [[noreturn]] void WrongType(const std::string& path, const nlohmann::json& v, const std::string& kind) const {
    throw Error(source_ + ": \"" + path + "\" must be " + kind + ", got " + v.dump());
  }

  template <class T>
  void Read(const nlohmann::json& v, T& field, const std::string& path) const {
    const std::string kind = ExpectedKind<T>("a JSON object");
    if constexpr (kHasFields<T>) {
      FieldsFromJsonAt(v, field, path + ".");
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
        throw Error(source_ + ": \"" + path + "\": " + e.what());
      }
    } else {
      static_assert(std::is_same_v<T, std::string>, "a config field is a bool, number, string, enum or struct");
      if (!v.is_string()) WrongType(path, v, kind);
      field = v.get<std::string>();
    }
  }

  template <class T>
  void FieldsFromJsonAt(const nlohmann::json& j, T& c, const std::string& prefix) const {
    JsonReader r(j, source_, prefix);
    VisitFields(c, r);
    r.Finish();
  }

  const nlohmann::json& j_;
  std::string source_, prefix_;
  std::vector<std::string> known_, legacy_;  // keys of the fields; their old names (read, not listed)
};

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
  config_detail::JsonReader r(j, source, "");
  VisitFields(c, r);
  r.Finish();
}

}  // namespace lcagent
