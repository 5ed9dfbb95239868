// CLI11 flags derived from a config struct's field list (core/config_fields.h): one option per
// field, named after the key ("max_new_tokens" -> --max-new-tokens) or the field's FieldOpts::flag,
// with the list's help text.
#pragma once

#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/config_fields.h"
#include "core/error.h"

namespace lcagent::cli {

// The flag (with dashes) of a field: "--" + opts.flag, or "--" + the dashed key.
inline std::string FieldFlagName(const char* key, FieldOpts opts) {
  return "--" + (opts.flag ? std::string(opts.flag) : DashedKey(key));
}

// The options that FieldFlags added, by key.
class FieldFlags {
 public:
  // Adds one option per field of `c` to `app`, bound to c's fields (scalars and strings only).
  template <class T>
  FieldFlags(CLI::App& app, T& c) {
    Adder a{app, options_};
    VisitFields(c, a);
  }

  // The option of the field `key` (to add checks); throws lcagent::Error when there is none.
  CLI::Option* operator[](const std::string& key) const {
    for (const auto& [k, o] : options_) {
      if (k == key) return o;
    }
    throw Error("no flag for config key '" + key + "'");
  }

  // Writes the values of the flags given on the command line into `into`, leaving the other fields:
  // a config file's values with the flags winning.
  template <class T>
  void ApplyGiven(T& into) const {
    Copier copier{*this};
    VisitFields(into, copier);
  }

 private:
  using Options = std::vector<std::pair<std::string, CLI::Option*>>;

  struct Adder {
    CLI::App& app;
    Options& options;
    template <class F>
    void operator()(const char* key, F& field, const char* help, FieldOpts opts = {}) {
      static_assert(!kHasFields<F> && !std::is_enum_v<F>, "FieldFlags takes scalar and string fields only");
      options.emplace_back(key, app.add_option(FieldFlagName(key, opts), field, help));
    }
  };

  struct Copier {
    const FieldFlags& flags;
    template <class F>
    void operator()(const char* key, F& field, const char*, FieldOpts = {}) {
      const CLI::Option* o = flags[key];
      if (o->count()) o->results(field);
    }
  };

  Options options_;
};

// Adds one option named `flag` for the field `key` of `c`, with the list's help; throws
// lcagent::Error when `c` has no such field. For commands that expose a few fields of a struct.
template <class T>
CLI::Option* AddFieldFlag(CLI::App& app, T& c, const char* key, const std::string& flag) {
  CLI::Option* added = nullptr;
  auto adder = [&](const char* k, auto& field, const char* help, FieldOpts = {}) {
    using F = std::remove_reference_t<decltype(field)>;
    if constexpr (!kHasFields<F> && !std::is_enum_v<F>) {
      if (std::string(k) == key) added = app.add_option(flag, field, help);
    }
  };
  VisitFields(c, adder);
  if (!added) throw Error(std::string("no config field '") + key + "' for flag " + flag);
  return added;
}

}  // namespace lcagent::cli
