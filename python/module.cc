// The C++ half of the Python module `lcagent` (pybind11): the env with its cameras and the
// annotator, and the planner. The Gymnasium-style API (spaces, seeding, the step tuple) is the
// Python half, python/lcagent/, which keeps this layer to the calls that do the work. The GIL is
// released around every call that steps physics, renders or runs a model, and images reach numpy
// without a copy (the array owns the C++ buffer).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "core/assets.h"
#include "core/caption.h"
#include "core/config_json.h"
#include "core/error.h"
#include "core/memory.h"
#include "core/task.h"
#include "env/annotator.h"
#include "env/renderer.h"
#include "env/stack_env.h"
#include "env/world_state.h"
#include <nlohmann/json.hpp>

#include "agent/collect_infer.h"
#include "core/rng.h"
#include "planner/planner_registry.h"
#include "policy/policy_actor.h"
#include "skills/command_plan.h"
#include "skills/imitation.h"
#include "skills/scheduler.h"
#include "store/lifelong_store.h"
#include "vlm/detector.h"

namespace py = pybind11;

namespace lcagent::python {
namespace {

// A numpy array over a vector's buffer, owning it (moved in, no copy of the elements).
template <class T>
py::array_t<T> OwningArray(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule free_it(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(std::move(shape), owned->data(), free_it);
}

// "(2, 64, 64, 3)": an array's shape as numpy prints it, for errors.
std::string ShapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

py::array_t<float> StateArray(const WorldState& s) {
  const std::array<float, kStateSize> v = StateVector(s);
  return OwningArray(std::vector<float>(v.begin(), v.end()), {kStateSize});
}

const char* PrimitiveName(Primitive p) {
  switch (p) {
    case Primitive::kPick: return "pick";
    case Primitive::kPlace: return "place";
    case Primitive::kPickNothing: break;
  }
  return "pick_nothing";
}

// One env and, when cameras are on, its renderer. Used from one Python thread at a time (the
// Python side says so); the renderer's EGL context is released after each frame, so that thread
// may change between calls.
class Env {
 public:
  // `cameras`: a renderer exists (render() works); `images`: observations hold the views too.
  // `env_kwargs`, when not empty, is a lifelong store's env_args["env_kwargs"] as JSON text: the
  // env's settings and camera size then come from it (width, height and horizon are ignored).
  Env(const std::string& task, bool cameras, bool images, int width, int height, int horizon, int slot,
      const std::string& env_kwargs)
      : images_(cameras && images) {
    StackEnvConfig config;
    config.horizon = horizon;
    RenderConfig r;
    r.width = width;
    r.height = height;
    if (!env_kwargs.empty()) FromEnvKwargs(env_kwargs, config, r);
    env_ = std::make_unique<StackEnv>(config, ParseTask(task));
    if (cameras) {
      renderer_ = std::make_unique<Renderer>(env_->model(), r, slot);
      renderer_->Release();  // created current on this thread; the env may step on another
    }
  }

  // Starts an episode from `seed`; returns the observation.
  py::dict Reset(uint64_t seed) {
    std::vector<RgbImage> images;
    {
      py::gil_scoped_release free;
      env_->Reset(seed);
      if (images_) images = Render();
    }
    return Observation(std::move(images));
  }

  // One pick or place; returns (observation, reward, solved, done, primitive, physics_steps).
  py::tuple Step(double x, double y) {
    StepResult r;
    std::vector<RgbImage> images;
    {
      py::gil_scoped_release free;
      r = env_->Step({x, y});
      if (images_) images = Render();
    }
    return py::make_tuple(Observation(std::move(images)), r.reward, r.solved, r.done, PrimitiveName(r.primitive),
                          r.physics_steps);
  }

  // Both views tiled left to right, [H, 2W, 3] (render()).
  py::array_t<uint8_t> Frame() {
    if (!renderer_) throw Error("this env has no cameras: create it with cameras=True to render");
    std::vector<RgbImage> images;
    {
      py::gil_scoped_release free;
      images = Render();
    }
    const int w = images[0].width, h = images[0].height, n = int(images.size());
    std::vector<uint8_t> tiled(size_t(h) * w * n * 3);
    for (int y = 0; y < h; ++y) {
      for (int k = 0; k < n; ++k) std::copy_n(images[k].at(0, y), size_t(w) * 3, tiled.data() + (size_t(y) * w * n + size_t(k) * w) * 3);
    }
    return OwningArray(std::move(tiled), {h, w * n, 3});
  }

  // The captions the annotator finds true in the current state (AllCaptions() order).
  std::vector<std::string> Captions() const {
    return CaptionTexts(TrueCaptions(env_->state(), env_->config().on_top));
  }

  void SetTask(const std::string& task) { env_->set_task(ParseTask(task)); }
  std::string Task() const { return TaskText(env_->task()); }
  double WorkspaceHalf() const { return env_->config().workspace_half; }
  int Horizon() const { return env_->config().horizon; }
  int Steps() const { return env_->steps(); }
  bool Done() const { return env_->done(); }
  std::vector<std::string> Cameras() const { return renderer_ ? renderer_->config().cameras : std::vector<std::string>{}; }
  int Width() const { return renderer_ ? renderer_->config().width : 0; }
  int Height() const { return renderer_ ? renderer_->config().height : 0; }
  py::array_t<float> State() const { return StateArray(env_->state()); }
  std::vector<double> PhysicsState() const { return env_->PhysicsState(); }

 private:
  static void FromEnvKwargs(const std::string& text, StackEnvConfig& config, RenderConfig& render) {
    const std::string source = "the store's env_kwargs";
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw Error(source + " are not JSON: " + e.what());
    }
    if (!j.is_object()) throw Error(source + " must be an object");
    try {
      if (j.contains("cameras")) render.cameras = j["cameras"].get<std::vector<std::string>>();
      if (j.contains("camera_width")) render.width = j["camera_width"].get<int>();
      if (j.contains("camera_height")) render.height = j["camera_height"].get<int>();
    } catch (const nlohmann::json::exception& e) {
      throw Error(source + ": cameras, camera_width, camera_height: " + e.what());
    }
    for (const char* k : {"cameras", "camera_width", "camera_height"}) j.erase(k);
    FieldsFromJson(j, config, source);
  }

  std::vector<RgbImage> Render() {
    if (!renderer_) return {};
    std::vector<RgbImage> images = renderer_->Render(env_->model(), env_->data());
    renderer_->Release();  // the next call may come from another thread
    return images;
  }

  py::dict Observation(std::vector<RgbImage>&& images) const {
    py::dict obs;
    obs["state"] = StateArray(env_->state());
    const std::vector<std::string> cameras = Cameras();
    for (size_t k = 0; k < images.size(); ++k) {
      RgbImage& im = images[k];
      obs[py::str(cameras[k])] = OwningArray(std::move(im.pixels), {im.height, im.width, 3});
    }
    return obs;
  }

  bool images_;
  std::unique_ptr<StackEnv> env_;
  std::unique_ptr<Renderer> renderer_;
};

// A float32 numpy array of a 2-D tensor (copied: the embeddings and scores are small).
py::array_t<float> FloatArray(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kFloat32).contiguous();
  py::array_t<float> out({c.size(0), c.size(1)});
  std::copy_n(c.data_ptr<float>(), c.numel(), out.mutable_data());
  return out;
}

// The VLM: images and captions embedded, scored and detected at gamma.
class PyDetector {
 public:
  explicit PyDetector(const std::string& dir)
      : detector_(vlm::Detector::Load(dir)) {}  // "" the embedded model, or a shipped name (vlm/shipped_vlms.h)

  py::array_t<float> EmbedImages(const py::array& images) const {
    const ImageBatch batch = Images(images);
    torch::Tensor e;
    {
      py::gil_scoped_release free;
      e = detector_.Embed(batch.tensor);
    }
    return FloatArray(e);
  }
  py::array_t<float> EmbedTexts(const std::vector<std::string>& texts) const {
    torch::Tensor e;
    {
      py::gil_scoped_release free;
      e = detector_.Embed(texts);
    }
    return FloatArray(e);
  }
  py::array_t<float> Scores(const py::array& images, const std::vector<std::string>& texts) const {
    const ImageBatch batch = Images(images);
    torch::Tensor s;
    {
      py::gil_scoped_release free;
      s = detector_.Scores(batch.tensor, texts);
    }
    return FloatArray(s);
  }
  double Gamma() const { return detector_.gamma(); }
  int Views() const { return detector_.config().num_views; }
  int Resolution() const { return detector_.config().image_resolution; }
  int EmbedDim() const { return detector_.config().embed_dim; }

 private:
  // A tensor over an array's memory and the array that holds that memory.
  struct ImageBatch {
    py::array_t<uint8_t> holder;
    torch::Tensor tensor;
  };

  // uint8 [B, V, S, S, 3] as a tensor over the array's memory (over a C-contiguous copy when it is
  // not contiguous); TypeError / ValueError naming the expected dtype and shape otherwise.
  ImageBatch Images(const py::array& images) const {
    const int v = Views(), side = Resolution();
    const std::string want = "uint8 [B, " + std::to_string(v) + ", " + std::to_string(side) + ", " +
                             std::to_string(side) + ", 3]";
    if (images.dtype().kind() != 'u' || images.dtype().itemsize() != 1) {
      throw py::type_error("images must be " + want + ", got dtype " + std::string(py::str(images.dtype())));
    }
    const bool ok = images.ndim() == 5 && images.shape(1) == v && images.shape(2) == side && images.shape(3) == side &&
                    images.shape(4) == 3;
    if (!ok) throw py::value_error("images must be " + want + ", got shape " + ShapeOf(images));
    ImageBatch b;
    b.holder = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(images);
    b.tensor = torch::from_blob(const_cast<uint8_t*>(b.holder.data()), {images.shape(0), v, side, side, 3}, torch::kUInt8);
    return b;
  }

  vlm::Detector detector_;
};

// A lifelong store read as a dataset: its shards, and each shard's demos in robomimic's keys.
class PyStore {
 public:
  explicit PyStore(const std::string& dir)
      : store_(store::LifelongStore::OpenReadOnly(dir)), shards_(store_.Shards()) {}

  std::string EnvArgs() const { return store_.meta().env_args.dump(); }
  std::string Dir() const { return store_.dir(); }

  // Lists the shards again (a run may have appended some) and keeps the listing for Demos.
  py::list Shards() {
    shards_ = store_.Shards();
    py::list out;
    for (const store::ShardInfo& s : shards_) {
      py::dict d;
      d["path"] = s.path;
      d["key"] = s.key;
      d["demos"] = s.demos;
      d["samples"] = s.samples;
      d["images"] = s.has_images;
      d["error"] = s.error;
      out.append(d);
    }
    return out;
  }

  // The demos of shard `index` of the last listing (Shards(), or the one made at opening), each a
  // dict of numpy arrays in robomimic's keys. Not listed again here: a listing reads every shard's
  // counts, and reading the whole store shard by shard would list it once per shard.
  py::list Demos(size_t index, bool images) const {
    if (index >= shards_.size()) {
      throw py::index_error("shard " + std::to_string(index) + " of a store listing " + std::to_string(shards_.size()));
    }
    std::vector<store::StoredEpisode> episodes;
    {
      py::gil_scoped_release free;
      episodes = store_.ReadShard(shards_[index], images);
    }
    const store::StoreMeta& meta = store_.meta();
    py::list out;
    for (store::StoredEpisode& e : episodes) out.append(Demo(e, meta));
    return out;
  }

 private:
  static py::dict Demo(store::StoredEpisode& e, const store::StoreMeta& meta) {
    const py::ssize_t t = e.actions_count(), p = meta.physics_size;
    std::vector<float> actions(size_t(t) * 2), rewards(size_t(t), 0.f);
    for (py::ssize_t i = 0; i < t; ++i) actions[2 * i] = e.actions[i][0], actions[2 * i + 1] = e.actions[i][1];
    if (e.reward_step > 0) rewards[size_t(e.reward_step - 1)] = 1.f;
    std::vector<int64_t> dones(size_t(t), 0);
    if (t > 0) dones.back() = 1;
    // Observation rows o_0 .. o_T; obs holds rows 0 .. T-1, next_obs rows 1 .. T.
    auto rows = [](const auto* data, py::ssize_t width, py::ssize_t first, py::ssize_t count, auto tag) {
      using T = decltype(tag);
      std::vector<T> v(data + first * width, data + (first + count) * width);
      return v;
    };
    const float* state = e.obs_state.empty() ? nullptr : e.obs_state[0].data();
    const uint8_t* captions = e.captions.empty() ? nullptr : e.captions[0].data();
    auto observations = [&](py::ssize_t first) {
      py::dict o;
      o["state"] = OwningArray(rows(state, kObsStateSizeP, first, t, float{}), {t, kObsStateSizeP});
      o["captions"] = OwningArray(rows(captions, kCaptionsP, first, t, uint8_t{}), {t, kCaptionsP});
      if (!e.images.empty()) {
        const py::ssize_t c = py::ssize_t(meta.cameras.size()), h = meta.image_height, w = meta.image_width;
        for (py::ssize_t k = 0; k < c; ++k) {
          std::vector<uint8_t> im(size_t(t * h * w * 3));
          for (py::ssize_t i = 0; i < t; ++i) {
            std::copy_n(e.images.data() + (((first + i) * c + k) * h * w * 3), h * w * 3, im.data() + i * h * w * 3);
          }
          o[py::str(meta.cameras[size_t(k)] + "_image")] = OwningArray(std::move(im), {t, h, w, 3});
        }
      }
      return o;
    };
    py::dict d;
    d["actions"] = OwningArray(std::move(actions), {t, 2});
    d["rewards"] = OwningArray(std::move(rewards), {t});
    d["dones"] = OwningArray(std::move(dones), {t});
    d["states"] = OwningArray(rows(e.physics.data(), p, 0, t, double{}), {t, p});
    d["final_state"] = OwningArray(rows(e.physics.data(), p, t, 1, double{}), {p});
    d["obs"] = observations(0);
    d["next_obs"] = observations(1);
    py::dict attrs;
    attrs["num_samples"] = t;
    attrs["task"] = e.task;
    attrs["seed"] = e.seed;
    attrs["run"] = e.run;
    attrs["episode"] = e.episode;
    attrs["reward_step"] = e.reward_step;
    d["attrs"] = attrs;
    return d;
  }

  static constexpr py::ssize_t kObsStateSizeP = store::kObsStateSize;
  static constexpr py::ssize_t kCaptionsP = kNumCaptions;
  store::LifelongStore store_;
  std::vector<store::ShardInfo> shards_;  // the last listing
};

// A trained task run's policy (its newest checkpoint), acting on states; "" the shipped stack policy.
class PyPolicy {
 public:
  explicit PyPolicy(const std::string& run_dir) {
    py::gil_scoped_release free;
    run_ = agent::CollectInferRun::Open(run_dir);
    actor_ = run_->Snapshot();
    grid_ = run_->grid();
  }

  // The (x, y) action for `state` (float32 [15]) and `goal` (float32 [goal_dim]; empty: the run's).
  py::array_t<float> Act(const py::array& state, const py::array& goal, bool greedy, double temperature,
                         double epsilon, uint64_t seed) const {
    const std::vector<float> s = Floats(state, "state", policy::kPolicyStateSize);
    std::vector<float> g = goal.size() == 0 ? run_->goal() : Floats(goal, "goal", int(run_->goal().size()));
    std::array<float, policy::kPolicyStateSize> st{};
    std::copy(s.begin(), s.end(), st.begin());
    policy::ActConfig act;
    act.greedy = greedy;
    act.temperature = temperature;
    act.epsilon = epsilon;
    std::mt19937_64 rng(seed);
    int cell = 0;
    {
      py::gil_scoped_release free;
      cell = actor_->Act(torch::from_blob(g.data(), {int64_t(g.size())}, torch::kFloat32), st, act, rng);
    }
    const std::array<double, 2> xy = grid_.CenterOf(cell);
    return OwningArray(std::vector<float>{float(xy[0]), float(xy[1])}, {2});
  }

  py::array_t<float> Goal() const {
    return OwningArray(std::vector<float>(run_->goal()), {py::ssize_t(run_->goal().size())});
  }
  std::string Task() const { return run_->config().task; }
  int Grid() const { return grid_.k; }
  int Round() const { return run_->history().empty() ? 0 : run_->history().back().round; }
  std::vector<std::string> Subgoals() const { return CaptionTexts(run_->subgoals().captions); }

 private:
  // A float vector of `n` values from any real array of that many elements; TypeError / ValueError
  // naming `what` otherwise.
  static std::vector<float> Floats(const py::array& a, const std::string& what, int n) {
    if (a.dtype().kind() != 'f' && a.dtype().kind() != 'i' && a.dtype().kind() != 'u') {
      throw py::type_error(what + " must be real numbers, got dtype " + std::string(py::str(a.dtype())));
    }
    if (a.ndim() != 1 || a.shape(0) != n) {
      throw py::value_error(what + " must have shape (" + std::to_string(n) + ",), got shape " + ShapeOf(a));
    }
    const auto c = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
    return std::vector<float>(c.data(), c.data() + n);
  }

  std::unique_ptr<agent::CollectInferRun> run_;
  std::unique_ptr<policy::PolicyActor> actor_;
  policy::ActionGrid grid_;
};

// A trained skills directory and the scheduler over it.
class PySkills {
 public:
  PySkills(const std::string& dir, const std::string& vlm)
      : library_(std::make_shared<skills::SkillLibrary>(skills::LoadSkillLibrary(dir, vlm))) {}

  // Runs `episodes` scheduled episodes of `command` (episode k from reset seed DeriveSeed(seed,
  // first_episode + k), as `lcagent run`); returns CommandRun::ToJson as text (the Python side
  // parses it).
  std::string Run(const std::string& command, int episodes, uint64_t seed, int first_episode, bool recover,
                  int skill_steps, int retries, const std::string& planner, bool with_steps) const {
    if (episodes <= 0) throw py::value_error("episodes must be positive, not " + std::to_string(episodes));
    if (first_episode < 0) throw py::value_error("first_episode must be >= 0, not " + std::to_string(first_episode));
    std::string out;
    {
      py::gil_scoped_release free;
      PlannerOptions p;
      p.backend = planner;
      const skills::CommandPlan plan = skills::PlanCommand(command, p);
      skills::SchedulerConfig config;
      config.recover = recover;
      config.skill_step_limit = skill_steps;
      config.max_retries = retries;
      skills::Scheduler scheduler(*library_, config);
      scheduler.CheckPlan(plan.subgoals);
      const skills::CommandRun run =
          skills::ScheduleCommand(scheduler, command, plan.task, plan.subgoals, seed, first_episode, episodes);
      nlohmann::json j = run.ToJson(with_steps);
      j["mode"] = recover ? "closed-loop" : "open-loop";
      j["seed"] = seed;
      j["first_episode"] = first_episode;
      out = j.dump();
    }
    return out;
  }

  // Reads a demonstration video and reproduces it `episodes` times (as `lcagent imitate`); returns
  // Imitation::ToJson as text.
  std::string Imitate(const std::string& video, int episodes, uint64_t seed, bool recover, int k, double gamma,
                      bool with_frames) const {
    if (episodes <= 0) throw py::value_error("episodes must be positive, not " + std::to_string(episodes));
    if (k <= 0) throw py::value_error("k must be positive, not " + std::to_string(k));
    std::string out;
    {
      py::gil_scoped_release free;
      skills::ImitationConfig config;
      config.k = k;
      config.gamma = gamma;
      config.scheduler.recover = recover;
      config.seed = seed;
      config.episodes = episodes;
      skills::Imitation im = skills::ReadImitation(*library_, video, config);
      skills::Scheduler scheduler(*library_, config.scheduler);
      skills::Reproduce(scheduler, im, config);
      out = im.ToJson(with_frames).dump();
    }
    return out;
  }

  std::vector<std::string> Skills() const { return CaptionTexts(library_->skills); }
  std::string Dir() const { return library_->dir; }
  int Round() const { return library_->round; }

 private:
  std::shared_ptr<const skills::SkillLibrary> library_;  // the scheduler keeps a reference to it
};

py::dict Plan(const std::string& instruction, const std::string& backend, const std::string& model_dir) {
  PlannerOptions o;
  o.backend = backend;
  o.model_dir = model_dir;
  PlanResult r;
  {
    py::gil_scoped_release free;
    r = MakePlanner(o)->Plan(instruction);
  }
  py::dict d;
  d["subgoals"] = CaptionTexts(r.subgoals);
  d["raw_text"] = r.raw_text;
  d["unmapped"] = r.unmapped;
  d["backend"] = r.backend;
  d["model"] = r.model;
  return d;
}

}  // namespace
}  // namespace lcagent::python

PYBIND11_MODULE(_lcagent, m) {
  using namespace lcagent;
  using lcagent::python::Env;
  m.doc() = "lcagent's C++ core (use the lcagent package, not this module)";
  // As the binary does: the VLM's batched forwards reuse freed memory (core/memory.h).
  KeepFreedMemoryForReuse();
  py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  m.attr("state_size") = kStateSize;
  m.def("asset_dir", &AssetDir, "The asset directory in use (LCAGENT_ASSETS, an install's, or the source tree's)");
  m.attr("all_captions") = AllCaptionTexts();

  py::class_<Env>(m, "Env")
      .def(py::init<const std::string&, bool, bool, int, int, int, int, const std::string&>(), py::arg("task"),
           py::arg("cameras"), py::arg("images"), py::arg("width"), py::arg("height"), py::arg("horizon"),
           py::arg("slot"), py::arg("env_kwargs") = "")
      .def("reset", &Env::Reset, py::arg("seed"))
      .def("step", &Env::Step, py::arg("x"), py::arg("y"))
      .def("frame", &Env::Frame)
      .def("captions", &Env::Captions)
      .def("set_task", &Env::SetTask, py::arg("task"))
      .def("state", &Env::State)
      .def("physics_state", &Env::PhysicsState)
      .def_property_readonly("task", &Env::Task)
      .def_property_readonly("workspace_half", &Env::WorkspaceHalf)
      .def_property_readonly("horizon", &Env::Horizon)
      .def_property_readonly("steps", &Env::Steps)
      .def_property_readonly("done", &Env::Done)
      .def_property_readonly("cameras", &Env::Cameras)
      .def_property_readonly("width", &Env::Width)
      .def_property_readonly("height", &Env::Height);

  using lcagent::python::PyDetector;
  py::class_<PyDetector>(m, "Detector")
      .def(py::init<const std::string&>(), py::arg("dir") = "")
      .def("embed_images", &PyDetector::EmbedImages, py::arg("images"))
      .def("embed_texts", &PyDetector::EmbedTexts, py::arg("texts"))
      .def("scores", &PyDetector::Scores, py::arg("images"), py::arg("texts"))
      .def_property_readonly("gamma", &PyDetector::Gamma)
      .def_property_readonly("views", &PyDetector::Views)
      .def_property_readonly("resolution", &PyDetector::Resolution)
      .def_property_readonly("embed_dim", &PyDetector::EmbedDim);

  using lcagent::python::PyStore;
  py::class_<PyStore>(m, "Store")
      .def(py::init<const std::string&>(), py::arg("dir"))
      .def("env_args", &PyStore::EnvArgs)
      .def("shards", &PyStore::Shards)
      .def("demos", &PyStore::Demos, py::arg("shard"), py::arg("images"))
      .def_property_readonly("dir", &PyStore::Dir);

  using lcagent::python::PyPolicy;
  py::class_<PyPolicy>(m, "Policy")
      .def(py::init<const std::string&>(), py::arg("run_dir"))
      .def("act", &PyPolicy::Act, py::arg("state"), py::arg("goal"), py::arg("greedy"), py::arg("temperature"),
           py::arg("epsilon"), py::arg("seed"))
      .def_property_readonly("goal", &PyPolicy::Goal)
      .def_property_readonly("task", &PyPolicy::Task)
      .def_property_readonly("grid", &PyPolicy::Grid)
      .def_property_readonly("round", &PyPolicy::Round)
      .def_property_readonly("subgoals", &PyPolicy::Subgoals);

  using lcagent::python::PySkills;
  py::class_<PySkills>(m, "Skills")
      .def(py::init<const std::string&, const std::string&>(), py::arg("dir"), py::arg("vlm") = "")
      .def("run", &PySkills::Run, py::arg("command"), py::arg("episodes"), py::arg("seed"), py::arg("first_episode"),
           py::arg("recover"), py::arg("skill_steps"), py::arg("retries"), py::arg("planner"), py::arg("with_steps"))
      .def("imitate", &PySkills::Imitate, py::arg("video"), py::arg("episodes"), py::arg("seed"), py::arg("recover"),
           py::arg("k"), py::arg("gamma"), py::arg("with_frames"))
      .def_property_readonly("skills", &PySkills::Skills)
      .def_property_readonly("dir", &PySkills::Dir)
      .def_property_readonly("round", &PySkills::Round);

  m.def("plan", &lcagent::python::Plan, py::arg("instruction"), py::arg("backend") = "template",
        py::arg("model_dir") = "");
}
