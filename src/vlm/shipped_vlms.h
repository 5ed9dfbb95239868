// The VLMs shipped under assets/models/, by name: `--vlm NAME` (or `--model NAME`) takes one of
// these names wherever it takes a model directory. One row per shipped model.
#pragma once

#include <string>
#include <vector>

namespace lcagent::vlm {

struct ShippedVlm {
  const char* name;         // flag value, e.g. "embedded"
  const char* dir;          // directory under assets/models/
  const char* description;  // one line: how it was trained, what it is for
};

// Every shipped VLM; the first is the default.
const std::vector<ShippedVlm>& ShippedVlms();

// The model directory a flag value means: "" is the default (the first row); a shipped name is
// its directory under the asset directory, unless a directory of that name exists (a path always
// wins); anything else is a path, returned as given.
std::string ResolveVlmDir(const std::string& given);

// "embedded (the default: ...), holders (...)": the names for --help.
std::string ShippedVlmNames();

}  // namespace lcagent::vlm
