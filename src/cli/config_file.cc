#include "cli/config_file.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"

namespace lcagent::cli {
namespace {

// The flags a file never sets: where a run writes (a reused file would aim a second run at the
// first one's directory), how it prints, and the file options themselves.
constexpr const char* kCommandLineOnly[] = {"--out", "--resume", "--json", "--config", "--print-config"};

// The key of an option in a config file: its first long name, or a positional's name.
std::string KeyOf(const CLI::Option& o) {
  if (!o.get_lnames().empty()) return o.get_lnames().front();
  return o.nonpositional() ? std::string() : o.get_name();
}

bool IsFlag(const CLI::Option& o) { return o.get_expected_max() == 0; }

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// A TOML basic string.
std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += fmt::format("\\u{:04X}", static_cast<unsigned char>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// One value as a TOML literal, typed by the option's kind so that a file reads as a person wrote it.
std::string Literal(const CLI::Option& o, const std::string& value) {
  const std::string type = o.get_type_name();
  if (IsFlag(o) || StartsWith(type, "BOOLEAN")) {
    if (value == "true" || value == "1" || value == "on" || value == "yes") return "true";
    if (value == "false" || value == "0" || value == "off" || value == "no") return "false";
  }
  static const std::regex number(R"([+-]?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?)");
  if (std::regex_match(value, number)) {
    if (StartsWith(type, "INT") || StartsWith(type, "UINT")) return value;
    if (StartsWith(type, "FLOAT") || StartsWith(type, "NUMBER")) {
      // As the reader will give it back ("221e30" is read as 2.21e+32), and always a TOML float
      // ("2.0", "-0.0": an integer literal would lose the sign of a zero): the file is stable.
      std::string shortest = fmt::format("{}", std::strtod(value.c_str(), nullptr));
      if (shortest.find_first_of(".e") == std::string::npos) shortest += ".0";
      if (std::regex_match(shortest, number)) return shortest;
    }
  }
  return Quoted(value);
}

// The values a TOML value gives a flag, as the strings a command line would hold.
std::vector<std::string> Strings(const toml::node& v, const std::string& where) {
  if (const auto* s = v.as_string()) return {s->get()};
  if (const auto* i = v.as_integer()) return {std::to_string(i->get())};
  if (const auto* f = v.as_floating_point()) return {fmt::format("{}", f->get())};
  if (const auto* b = v.as_boolean()) return {b->get() ? "true" : "false"};
  if (const auto* a = v.as_array()) {
    std::vector<std::string> all;
    for (const toml::node& e : *a) {
      if (e.is_array() || e.is_table()) throw Error(where + " holds a nested array or table; give a list of values");
      const std::vector<std::string> one = Strings(e, where);
      all.insert(all.end(), one.begin(), one.end());
    }
    return all;
  }
  if (v.is_table()) {
    throw Error(where + " is a table: a config file holds the command's flags as key = value lines, no tables");
  }
  throw Error(where + " is a date or time, which no flag takes");
}

// Sets `sub`'s flags from the file; the ones already given on the command line keep their values,
// and the ones given after --config win (the last value of a single-valued flag is taken).
void ApplyConfigFile(CLI::App& sub, const std::string& path) {
  const std::string command = "lcagent " + sub.get_name();
  toml::table table;
  try {
    table = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("{}:{}:{}: {} (a config file is TOML: key = value lines; `{} --print-config` writes one)",
                            path, e.source().begin.line, e.source().begin.column, e.description(), command));
  }
  std::vector<std::string> keys;
  for (const CLI::Option* o : sub.get_options()) {
    if (o->get_configurable() && !KeyOf(*o).empty()) keys.push_back(KeyOf(*o));
  }
  for (auto&& [k, node] : table) {
    const std::string raw(k.str());
    std::string key = raw;
    std::replace(key.begin(), key.end(), '_', '-');
    if (node.is_table()) {
      throw Error(path + ": [" + raw + "] is a table: a config file holds " + command +
                  "'s flags as key = value lines, no tables");
    }
    CLI::Option* o = nullptr;
    for (CLI::Option* candidate : sub.get_options()) {
      if (KeyOf(*candidate) == key) o = candidate;
    }
    if (o == nullptr) {
      const std::string near = ClosestName(key, keys);
      throw Error(path + ": unknown key '" + raw + "': " + command + " has no --" + key +
                  (near.empty() ? "" : "; did you mean '" + near + "'?") + " (" + command + " --help lists the flags)");
    }
    if (!o->get_configurable()) {
      throw Error(path + ": '" + raw + "' cannot come from a config file: give --" + key + " on the command line");
    }
    const std::vector<std::string> values = Strings(node, path + ": '" + raw + "'");
    if (o->count() > 0) continue;  // given on the command line before --config: the command line wins
    if (values.size() > 1 && o->get_expected_max() == 1) {
      throw Error(path + ": '" + raw + "' takes one value, the file gives " + std::to_string(values.size()));
    }
    for (const std::string& v : values) o->add_result(IsFlag(*o) ? o->get_flag_value(key, v) : v);
    if (o->get_expected_max() <= 1) o->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  }
}

}  // namespace

void AddConfigFileOptions(CLI::App& sub) {
  for (const char* name : kCommandLineOnly) {
    if (CLI::Option* o = sub.get_option_no_throw(name)) o->configurable(false);
  }
  sub.add_option_function<std::string>(
         "--config", [&sub](const std::string& path) { ApplyConfigFile(sub, path); },
         "TOML file of flags, key = value, the keys the long flags without dashes (--print-config writes one); "
         "flags given on the command line win")
      ->check(CLI::ExistingFile)
      ->trigger_on_parse()
      ->configurable(false);
  auto print = std::make_shared<bool>(false);
  sub.add_flag_callback(
         "--print-config",
         [&sub, print] {
           *print = true;
           // Printing needs no complete command: the flags it would still miss are not required.
           for (CLI::Option* o : sub.get_options()) o->required(false);
         },
         "Print the flags as a config file (given values, the rest at their defaults) and exit")
      ->trigger_on_parse()
      ->configurable(false);
  sub.parse_complete_callback([&sub, print] {
    if (!*print) return;
    std::cout << ConfigFileText(sub) << std::flush;
    throw CLI::Success();
  });
}

std::string ConfigFileText(const CLI::App& sub) {
  std::string text = fmt::format(
      "# lcagent {0}: flags as TOML, the keys the long flags without their dashes.\n"
      "#   lcagent {0} --config FILE [flags, which win over the file]\n"
      "# A commented-out key has no default; --out and --resume stay on the command line.\n",
      sub.get_name());
  for (const CLI::Option* o : sub.get_options()) {
    const std::string key = KeyOf(*o);
    if (key.empty() || !o->get_configurable() || key == "help") continue;
    std::vector<std::string> values;
    if (o->count() > 0) {
      values = o->results();
      if (o->get_expected_max() <= 1) values = {values.back()};  // the one a repeated flag ends with
    } else if (!o->get_default_str().empty()) {
      values = {o->get_default_str()};
    } else if (IsFlag(*o)) {
      values = {"false"};
    }
    std::string description = o->get_description();
    std::replace(description.begin(), description.end(), '\n', ' ');
    text += "\n# " + description + "\n";
    if (values.empty()) {
      text += "# " + key + " =\n";
    } else if (values.size() == 1 && o->get_expected_max() <= 1) {
      text += key + " = " + Literal(*o, values.front()) + "\n";
    } else {
      std::vector<std::string> literals;
      for (const std::string& v : values) literals.push_back(Literal(*o, v));
      text += key + " = [" + Join(literals, ", ") + "]\n";
    }
  }
  return text;
}

void WriteCommandConfig(const CLI::App& sub, const std::string& dir) {
  WriteFileAtomically(dir + "/command.toml", ConfigFileText(sub));
}

}  // namespace lcagent::cli
