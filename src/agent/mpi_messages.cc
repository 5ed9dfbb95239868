#include "agent/mpi_messages.h"

#include <cmath>
#include <cstring>
#include <string>

#include "core/byte_stream.h"
#include "core/error.h"
#include "core/task.h"

namespace lcagent::agent {
namespace {

constexpr uint32_t kRequestMagic = 0x4c435251;  // "LCRQ"
constexpr uint32_t kStatsMagic = 0x4c435354;    // "LCST"

}  // namespace

std::vector<uint8_t> SerializeCollectRequest(const CollectRequest& q) {
  ByteWriter w;
  w.Put(kRequestMagic);
  w.PutString(TaskText(q.task));  // the task travels as its text: ParseTask reads every kind
  w.PutBytes(reinterpret_cast<const uint8_t*>(q.goal.data()), q.goal.size() * sizeof(float));
  w.Put<double>(q.act.temperature);
  w.Put<double>(q.act.epsilon);
  w.Put<uint8_t>(q.act.greedy);
  w.Put<uint64_t>(q.stream_seed);
  w.Put<int64_t>(q.first_episode);
  w.Put<int32_t>(q.episodes);
  w.Put<uint8_t>(q.embed);
  w.Put<uint8_t>(q.record_physics);
  w.Put<uint8_t>(q.record_images);
  return std::move(w.out);
}

CollectRequest DeserializeCollectRequest(const uint8_t* bytes, size_t size) {
  ByteReader r(bytes, size, "collect request");
  if (r.Get<uint32_t>() != kRequestMagic) r.Fail("bad magic");
  CollectRequest q;
  const std::string task = r.GetString();
  try {
    q.task = ParseTask(task);
  } catch (const Error& e) {
    r.Fail(std::string("the task: ") + e.what());
  }
  const auto [goal, goal_bytes] = r.GetBytes();
  if (goal_bytes % sizeof(float)) r.Fail("a goal of " + std::to_string(goal_bytes) + " bytes");
  q.goal.resize(goal_bytes / sizeof(float));
  if (goal_bytes) std::memcpy(q.goal.data(), goal, goal_bytes);
  q.act.temperature = r.Get<double>();
  q.act.epsilon = r.Get<double>();
  q.act.greedy = r.Get<uint8_t>() != 0;
  q.stream_seed = r.Get<uint64_t>();
  q.first_episode = r.Get<int64_t>();
  q.episodes = r.Get<int32_t>();
  q.embed = r.Get<uint8_t>() != 0;
  q.record_physics = r.Get<uint8_t>() != 0;
  q.record_images = r.Get<uint8_t>() != 0;
  r.ExpectEnd();
  if (q.episodes < 0 || q.first_episode < 0) {
    r.Fail("episodes " + std::to_string(q.episodes) + " from index " + std::to_string(q.first_episode));
  }
  if (!(std::isfinite(q.act.temperature) && q.act.temperature > 0)) r.Fail("a temperature of " + std::to_string(q.act.temperature));
  if (!(q.act.epsilon >= 0 && q.act.epsilon <= 1)) r.Fail("an epsilon of " + std::to_string(q.act.epsilon));
  for (float g : q.goal) {
    if (!std::isfinite(g)) r.Fail("a goal with a non-finite value");
  }
  return q;
}

std::vector<uint8_t> SerializeCollectStats(const CollectStats& s) {
  ByteWriter w;
  w.Put(kStatsMagic);
  w.Put<int64_t>(s.env_steps);
  w.Put<int64_t>(s.frames_embedded);
  for (double v : {s.wall_s, s.env_s, s.policy_s, s.render_s, s.embed_s}) w.Put<double>(v);
  return std::move(w.out);
}

CollectStats DeserializeCollectStats(const uint8_t* bytes, size_t size) {
  ByteReader r(bytes, size, "collect stats");
  if (r.Get<uint32_t>() != kStatsMagic) r.Fail("bad magic");
  CollectStats s;
  s.env_steps = r.Get<int64_t>();
  s.frames_embedded = r.Get<int64_t>();
  for (double* v : {&s.wall_s, &s.env_s, &s.policy_s, &s.render_s, &s.embed_s}) *v = r.Get<double>();
  r.ExpectEnd();
  if (s.env_steps < 0 || s.frames_embedded < 0) r.Fail("negative counts");
  for (double v : {s.wall_s, s.env_s, s.policy_s, s.render_s, s.embed_s}) {
    if (!(std::isfinite(v) && v >= 0)) r.Fail("a time of " + std::to_string(v) + " s");
  }
  return s;
}

}  // namespace lcagent::agent
