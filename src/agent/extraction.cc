#include "agent/extraction.h"

#include <chrono>
#include <cstring>
#include <memory>
#include <optional>

#include <torch/torch.h>

#include "agent/subgoal_rewards.h"
#include "core/config_json.h"
#include "core/error.h"
#include "core/files.h"
#include "core/task.h"
#include "env/annotator.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

using Clock = std::chrono::steady_clock;

// Embeds `views` (uint8 [N, cameras, H, W, 3]) into rows [N, dim].
std::vector<float> EmbedViews(const vlm::Detector& detector, std::vector<uint8_t>& views, int64_t n, const RenderConfig& r) {
  const torch::Tensor t = torch::from_blob(views.data(), {n, int64_t(r.cameras.size()), r.height, r.width, 3}, torch::kUInt8);
  const torch::Tensor emb = detector.Embed(t).contiguous();
  return std::vector<float>(emb.data_ptr<float>(), emb.data_ptr<float>() + emb.numel());
}

}  // namespace

store::StoreMeta StoreMetaFor(const StackEnvConfig& env, const RenderConfig& render, int physics_size, bool images) {
  store::StoreMeta m;
  nlohmann::json kwargs = FieldsToJson(env);
  kwargs["cameras"] = render.cameras;
  kwargs["camera_width"] = render.width;
  kwargs["camera_height"] = render.height;
  // robomimic's env_args: env_name, type (its EnvType enum: 1 is robosuite; ours is none of its
  // types, so a robomimic user reads the data but does not try to build the env), env_kwargs.
  m.env_args = {{"env_name", "lcagent-basket"}, {"env_version", "1"}, {"type", 0}, {"env_kwargs", kwargs}};
  m.physics_size = physics_size;
  if (images) {
    m.cameras = render.cameras;
    m.image_height = render.height;
    m.image_width = render.width;
  }
  return m;
}

store::StoredEpisode ToStoredEpisode(const Episode& e, const std::string& task, const std::string& run,
                                     const policy::ActionGrid& grid) {
  const std::size_t obs = e.states.size();
  if (e.physics_size <= 0 || e.physics.size() != obs * std::size_t(e.physics_size)) {
    throw Error("episode " + std::to_string(e.index) + " has no physics states to store (collect with record_physics)");
  }
  store::StoredEpisode s;
  s.task = task;
  s.seed = e.reset_seed;
  s.run = run;
  s.episode = e.index;
  s.reward_step = e.reward_step;
  for (int32_t cell : e.cells) {
    const auto xy = grid.CenterOf(cell);
    s.actions.push_back({float(xy[0]), float(xy[1])});
  }
  s.obs_state.assign(e.states.begin(), e.states.end());
  for (const CaptionTruth& t : e.truth) {
    std::array<uint8_t, kNumCaptions> row{};
    for (int c = 0; c < kNumCaptions; ++c) row[std::size_t(c)] = t[std::size_t(c)] ? 1 : 0;
    s.captions.push_back(row);
  }
  s.physics = e.physics;
  s.images = e.images;
  s.embeddings = e.embeddings;
  s.embed_dim = e.embed_dim;
  return s;
}

Episode FromStoredEpisode(const store::StoredEpisode& s, const policy::ActionGrid& grid) {
  Episode e;
  e.index = s.episode;
  e.reset_seed = s.seed;
  e.states.assign(s.obs_state.begin(), s.obs_state.end());
  for (const auto& row : s.captions) {
    CaptionTruth t{};
    for (int c = 0; c < kNumCaptions; ++c) t[std::size_t(c)] = row[std::size_t(c)] != 0;
    e.truth.push_back(t);
  }
  for (const auto& a : s.actions) e.cells.push_back(grid.CellOf(a[0], a[1]));
  e.physics = s.physics;
  e.physics_size = e.states.empty() ? 0 : int(s.physics.size() / e.states.size());
  e.images = s.images;
  e.embeddings = s.embeddings;
  e.embed_dim = s.embed_dim;
  return e;
}

int SolvedStep(const Episode& e, const Task& task, StackEnv& env) {
  const std::size_t p = std::size_t(e.physics_size);
  for (std::size_t t = 1; t < e.states.size(); ++t) {
    env.SetPhysicsState(std::vector<double>(e.physics.begin() + std::ptrdiff_t(t * p),
                                            e.physics.begin() + std::ptrdiff_t((t + 1) * p)));
    if (TaskSolved(task, env.state(), env.config().on_top)) return int(t);
  }
  return 0;
}

nlohmann::json ExtractionStats::ToJson() const {
  return {{"shards", shards}, {"unreadable_shards", unreadable_shards}, {"episodes", episodes}, {"observations", observations},
          {"embeddings", {{"from_cache", from_cache}, {"re_embedded_from_images", re_embedded},
                          {"re_rendered_from_states", re_rendered}}},
          {"prefixes", prefixes}, {"samples", samples}, {"env_rewards", env_rewards},
          {"subgoal_rewards", subgoal_rewards},
          {"seconds", {{"read", read_s}, {"embed", embed_s}, {"predicate", predicate_s}, {"relabel", relabel_s},
                       {"total", total_s}}}};
}

ExtractionStats ExtractFromStore(store::LifelongStore& store, const Task& task, const SubgoalSet& subgoals,
                                 const InferSettings& settings, const ExtractionContext& ctx,
                                 const ExtractedShard& on_shard) {
  const auto start = Clock::now();
  if (!ctx.env) throw Error("extraction needs an env (for the task's predicate and re-rendering)");
  const bool vlm = NeedsImages(settings.rewards);
  if (vlm && !ctx.detector) throw Error("extraction with VLM rewards needs the VLM");
  const store::StoreMeta& meta = store.meta();
  if (meta.physics_size != ctx.env->PhysicsStateSize()) {
    throw Error("the store " + store.dir() + " holds physics states of " + std::to_string(meta.physics_size) +
                " doubles, this scene's are " + std::to_string(ctx.env->PhysicsStateSize()) +
                ": it was made with another scene; use another --store");
  }
  std::unique_ptr<Renderer> renderer;  // made on first use (a store without images, an unmatched cache)
  ExtractionStats st;
  for (const store::ShardInfo& shard : store.Shards()) {
    if (!shard.error.empty()) {
      ++st.unreadable_shards;
      continue;
    }
    ++st.shards;
    auto t0 = Clock::now();
    std::optional<store::ShardEmbeddings> cached;
    if (vlm) cached = store.Embeddings(shard, ctx.vlm_sha256);
    const bool need_images = vlm && !cached && shard.has_images;
    const std::vector<store::StoredEpisode> stored = store.ReadShard(shard, need_images);
    std::vector<Episode> episodes;
    episodes.reserve(stored.size());
    for (const auto& s : stored) episodes.push_back(FromStoredEpisode(s, ctx.grid));
    st.read_s += SecondsSince(t0);
    if (vlm) {
      t0 = Clock::now();
      const int dim = ctx.detector->config().embed_dim;
      store::ShardEmbeddings fresh;
      fresh.dim = dim;
      fresh.sha256 = ctx.vlm_sha256;
      fresh.offsets.push_back(0);
      for (std::size_t i = 0; i < episodes.size(); ++i) {
        Episode& e = episodes[i];
        const int64_t obs = int64_t(e.states.size());
        if (cached) {
          if (cached->dim != dim || cached->offsets.size() != episodes.size() + 1 ||
              cached->offsets[i + 1] - cached->offsets[i] != obs) {
            throw Error("the embedding cache of " + shard.path + " does not match its demos (verify the store)");
          }
          e.embed_dim = dim;
          e.embeddings.assign(cached->rows.begin() + cached->offsets[i] * dim, cached->rows.begin() + cached->offsets[i + 1] * dim);
          st.from_cache += obs;
          continue;
        }
        std::vector<uint8_t> views;
        if (!e.images.empty()) {
          views = e.images;
          st.re_embedded += obs;
        } else {
          if (!renderer) renderer = std::make_unique<Renderer>(ctx.env->model(), ctx.render);
          for (int64_t t = 0; t < obs; ++t) {
            ctx.env->SetPhysicsState(std::vector<double>(e.physics.begin() + t * e.physics_size,
                                                         e.physics.begin() + (t + 1) * e.physics_size));
            for (const RgbImage& im : renderer->Render(ctx.env->model(), ctx.env->data())) {
              views.insert(views.end(), im.pixels.begin(), im.pixels.end());
            }
          }
          st.re_rendered += obs;
        }
        e.embeddings = EmbedViews(*ctx.detector, views, obs, ctx.render);
        e.embed_dim = dim;
        fresh.rows.insert(fresh.rows.end(), e.embeddings.begin(), e.embeddings.end());
        fresh.offsets.push_back(fresh.offsets.back() + obs);
      }
      if (!cached && ctx.write_cache) store.WriteEmbeddings(shard, fresh);
      st.embed_s += SecondsSince(t0);
    }
    t0 = Clock::now();
    for (Episode& e : episodes) e.reward_step = SolvedStep(e, task, *ctx.env);
    st.predicate_s += SecondsSince(t0);
    t0 = Clock::now();
    const InferOutcome outcome = InferRewards(episodes, subgoals, settings);
    st.episodes += outcome.episodes;
    for (const Episode& e : episodes) st.observations += int64_t(e.states.size());
    st.env_rewards += outcome.env_rewards;
    st.subgoal_rewards += outcome.subgoal_rewards;
    st.prefixes += int64_t(outcome.prefixes.size());
    for (const PrefixToAdd& p : outcome.prefixes) st.samples += p.length;
    on_shard(episodes, outcome);
    st.relabel_s += SecondsSince(t0);
  }
  if (renderer) renderer->Release();
  st.total_s = SecondsSince(start);
  return st;
}

}  // namespace lcagent::agent
