#include "planner/plan_cache.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"

namespace lcagent {
namespace {

constexpr const char* kFormat = "lcagent-plan-cache";
constexpr int kVersion = 1;

}  // namespace

PlanCache::PlanCache(std::string path) : path_(std::move(path)) {
  if (!path_.empty()) Load();
}

PlanCache::Key PlanCache::MakeKey(const std::string& backend, const std::string& model,
                                  const std::string& instruction) {
  return Key{backend, model, Join(SplitWords(instruction), " ")};
}

std::optional<PlanResult> PlanCache::Find(const std::string& backend, const std::string& model,
                                          const std::string& instruction) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = plans_.find(MakeKey(backend, model, instruction));
  if (it == plans_.end()) return std::nullopt;
  return it->second;
}

void PlanCache::Store(const std::string& backend, const std::string& model,
                      const std::string& instruction, const PlanResult& plan) {
  std::lock_guard<std::mutex> lock(mu_);
  plans_[MakeKey(backend, model, instruction)] = plan;
  if (!path_.empty()) SaveLocked();
}

size_t PlanCache::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return plans_.size();
}

void PlanCache::Load() {
  std::ifstream in(path_);
  if (!in) return;  // no file yet: an empty cache
  const std::string where = "plan cache '" + path_ + "'";
  const std::string fix = "; delete the file to start a fresh cache";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not valid JSON (" + e.what() + ")" + fix);
  }
  try {
    if (!j.is_object() || j.value("format", "") != kFormat) {
      throw Error(where + ": not a plan cache (missing \"format\": \"" + kFormat + "\")" + fix);
    }
    // is_number_integer first: get<int> of a float casts it, undefined behaviour out of range.
    const nlohmann::json& version = j.at("version");
    if (!version.is_number_integer() || version.get<int64_t>() != kVersion) {
      throw Error(where + ": version " + j.at("version").dump() + ", expected " +
                  std::to_string(kVersion) + fix);
    }
    for (const nlohmann::json& e : j.at("plans")) {
      PlanResult r;
      r.backend = e.at("backend").get<std::string>();
      r.model = e.at("model").get<std::string>();
      for (const nlohmann::json& s : e.at("subgoals")) r.subgoals.push_back(ParseCaption(s.get<std::string>()));
      r.raw_text = e.at("raw_text").get<std::string>();
      for (const nlohmann::json& u : e.at("unmapped")) r.unmapped.push_back(u.get<std::string>());
      plans_[MakeKey(r.backend, r.model, e.at("instruction").get<std::string>())] = std::move(r);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": malformed entry (" + e.what() + ")" + fix);
  } catch (const Error& e) {
    if (std::string(e.what()).rfind(where, 0) == 0) throw;
    throw Error(where + ": " + e.what() + fix);
  }
}

void PlanCache::SaveLocked() const {
  nlohmann::json plans = nlohmann::json::array();
  for (const auto& [key, r] : plans_) {
    const nlohmann::json subgoals = CaptionTexts(r.subgoals);
    plans.push_back({{"backend", key.backend},
                     {"model", key.model},
                     {"instruction", key.instruction},
                     {"subgoals", subgoals},
                     {"raw_text", r.raw_text},
                     {"unmapped", r.unmapped}});
  }
  const nlohmann::json j = {{"format", kFormat}, {"version", kVersion}, {"plans", plans}};
  // Write a sibling file and rename it over the old one, so a crash never leaves half a cache.
  try {
    WriteFileAtomically(path_, j.dump(2) + "\n");
  } catch (const Error& e) {
    throw Error(std::string("plan cache: ") + e.what() + "; check that the folder exists and is writable");
  }
}

CachedPlanner::CachedPlanner(std::unique_ptr<Planner> inner, std::shared_ptr<PlanCache> cache)
    : inner_(std::move(inner)), cache_(std::move(cache)) {
  if (!inner_ || !cache_) throw Error("CachedPlanner: needs a planner and a cache");
}

PlanResult CachedPlanner::Plan(const std::string& instruction) {
  CheckInstruction(instruction);
  const std::string backend = inner_->Backend(), model = inner_->Model();
  if (std::optional<PlanResult> hit = cache_->Find(backend, model, instruction)) {
    last_hit_ = true;
    return *hit;
  }
  last_hit_ = false;
  PlanResult r = inner_->Plan(instruction);
  cache_->Store(backend, model, instruction, r);
  return r;
}

}  // namespace lcagent
