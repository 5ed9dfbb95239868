#include "store/lifelong_store.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "error_of.h"
#include "file_size_limit.h"
#include "io/hdf5_file.h"
#include "io/sha256.h"
#include "store/shard_layout.h"
#include "store/store_data.h"
#include "temp_dir.h"

namespace lcagent::store {
namespace {

namespace fs = std::filesystem;
using lcagent::testing::ErrorOf;
using lcagent::testing::ErrorUnderFileSizeLimit;
using lcagent::testing::ExpectSameEpisode;
using lcagent::testing::TestEpisode;
using lcagent::testing::TestMeta;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

const std::string kShaA = Sha256Hex("vlm weights A", 13);
const std::string kShaB = Sha256Hex("vlm weights B", 13);

class LifelongStoreTest : public ::testing::Test {
 protected:
  std::string Dir(const std::string& name = "store") const { return (root_ / name).string(); }
  // Names in shards/, sorted.
  std::vector<std::string> ShardFiles(const std::string& dir) const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(fs::path(dir) / "shards")) {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  // `n` episodes of 1..5 actions from seeds base, base + 1, ...
  static std::vector<StoredEpisode> Episodes(uint64_t base, int n, const StoreMeta& meta, int embed_dim = 0) {
    std::vector<StoredEpisode> eps;
    for (int i = 0; i < n; ++i) {
      eps.push_back(TestEpisode(base + i, 1 + static_cast<int>((base + i) % 5), meta, embed_dim));
    }
    return eps;
  }
  const lcagent::testing::TempDir tmp_;
  const fs::path root_ = tmp_.path();
};

TEST_F(LifelongStoreTest, EpisodesWithoutImagesRoundTripBitExact) {
  const StoreMeta meta = TestMeta(/*images=*/false);
  const std::vector<StoredEpisode> eps = Episodes(10, 4, meta);
  {
    LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
    EXPECT_TRUE(store.Append(eps, "run-a_r000000", ""));
  }
  const LifelongStore store = LifelongStore::OpenReadOnly(Dir());
  EXPECT_EQ(store.meta().env_args, meta.env_args);
  const std::vector<ShardInfo> shards = store.Shards();
  ASSERT_EQ(shards.size(), 1u);
  EXPECT_EQ(shards[0].path, (fs::path(Dir()) / "shards" / "000000_run-a_r000000.hdf5").string());
  EXPECT_EQ(shards[0].key, "run-a_r000000");
  EXPECT_EQ(shards[0].demos, 4);
  int64_t samples = 0;
  for (const StoredEpisode& e : eps) samples += e.actions_count();
  EXPECT_EQ(shards[0].samples, samples);
  EXPECT_EQ(shards[0].observations, samples + 4);
  EXPECT_FALSE(shards[0].has_images);
  EXPECT_EQ(shards[0].embedding_sha256, "");
  EXPECT_EQ(shards[0].bytes, static_cast<int64_t>(fs::file_size(shards[0].path)));
  EXPECT_EQ(shards[0].error, "");
  const std::vector<StoredEpisode> back = store.ReadShard(shards[0], /*with_images=*/true);
  ASSERT_EQ(back.size(), eps.size());
  for (size_t i = 0; i < eps.size(); ++i) {
    ExpectSameEpisode(back[i], eps[i], true, false, "episode " + std::to_string(i));
  }
  EXPECT_THAT(store.Verify(), IsEmpty());
  EXPECT_EQ(store.Embeddings(shards[0], kShaA), std::nullopt);
}

TEST_F(LifelongStoreTest, EpisodesWithImagesAndEmbeddingsRoundTripBitExact) {
  const StoreMeta meta = TestMeta(/*images=*/true);
  const std::vector<StoredEpisode> eps = Episodes(20, 3, meta, /*embed_dim=*/8);
  {
    LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
    EXPECT_TRUE(store.Append(eps, "k0", kShaA));
    // The writer reads its own shards too.
    ASSERT_EQ(store.Shards().size(), 1u);
  }
  const LifelongStore store = LifelongStore::OpenReadOnly(Dir());
  const ShardInfo shard = store.Shards().at(0);
  EXPECT_TRUE(shard.has_images);
  EXPECT_EQ(shard.embedding_sha256, kShaA);
  EXPECT_EQ(shard.embed_dim, 8);
  const std::vector<StoredEpisode> with = store.ReadShard(shard, /*with_images=*/true);
  const std::vector<StoredEpisode> without = store.ReadShard(shard, /*with_images=*/false);
  ASSERT_EQ(with.size(), 3u);
  ASSERT_EQ(without.size(), 3u);
  for (size_t i = 0; i < eps.size(); ++i) {
    ExpectSameEpisode(with[i], eps[i], true, true, "with images, episode " + std::to_string(i));
    ExpectSameEpisode(without[i], eps[i], false, true, "without images, episode " + std::to_string(i));
  }
  const std::optional<ShardEmbeddings> e = store.Embeddings(shard, kShaA);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->sha256, kShaA);
  EXPECT_EQ(e->dim, 8);
  std::vector<int64_t> offsets = {0};
  std::vector<float> rows;
  for (const StoredEpisode& ep : eps) {
    offsets.push_back(offsets.back() + ep.actions_count() + 1);
    rows.insert(rows.end(), ep.embeddings.begin(), ep.embeddings.end());
  }
  EXPECT_EQ(e->offsets, offsets);
  EXPECT_TRUE(lcagent::testing::SameBits(e->rows, rows));
  EXPECT_THAT(store.Verify(), IsEmpty());

  // The layout itself, as robomimic and h5py see it.
  const H5File f = H5File::Open(shard.path);
  EXPECT_THAT(f.GroupMembers("/"), ElementsAre("data", "vlm"));
  EXPECT_THAT(f.GroupMembers("data"), ElementsAre("demo_0", "demo_1", "demo_2"));
  EXPECT_THAT(f.GroupMembers("data/demo_0/obs"),
              ElementsAre("captions", "front_left_image", "front_right_image", "state"));
  const int64_t t = eps[0].actions_count();
  EXPECT_EQ(f.GetIntAttribute("data/demo_0", "num_samples"), t);
  EXPECT_EQ(f.GetUIntAttribute("data/demo_0", "seed"), eps[0].seed);
  EXPECT_EQ(f.Info("data/demo_0/states").type, H5Type::kFloat64);
  EXPECT_THAT(f.Info("data/demo_0/states").shape, ElementsAre(t, lcagent::testing::kTestPhysicsSize));
  EXPECT_THAT(f.Info("data/demo_0/next_obs/front_left_image").shape, ElementsAre(t, 16, 16, 3));
  EXPECT_THAT(f.Read<int64_t>("data/demo_0/dones").data.back(), 1);
  const nlohmann::json env_args = nlohmann::json::parse(f.GetStringAttribute("data", "env_args"));
  EXPECT_EQ(env_args["env_name"], "lcagent-basket");
  EXPECT_EQ(env_args["lcagent_store"]["format"], kStoreFormat);
  EXPECT_EQ(env_args["lcagent_store"]["version"], kStoreVersion);
}

TEST_F(LifelongStoreTest, AppendIsIdempotentByKeyAcrossReopens) {
  const StoreMeta meta = TestMeta(false);
  {
    LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
    EXPECT_TRUE(store.Append(Episodes(1, 2, meta), "run_r000000", ""));
    EXPECT_FALSE(store.Append(Episodes(50, 3, meta), "run_r000000", ""));  // other episodes, same key: no-op
    EXPECT_TRUE(store.Append(Episodes(3, 1, meta), "run_r000001", ""));
  }
  {
    LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);  // a resumed run
    EXPECT_FALSE(store.Append(Episodes(1, 2, meta), "run_r000001", ""));
    EXPECT_TRUE(store.Append(Episodes(4, 2, meta), "run_r000002", ""));
  }
  EXPECT_THAT(ShardFiles(Dir()),
              ElementsAre("000000_run_r000000.hdf5", "000001_run_r000001.hdf5", "000002_run_r000002.hdf5"));
  const LifelongStore store = LifelongStore::OpenReadOnly(Dir());
  const std::vector<ShardInfo> shards = store.Shards();
  ASSERT_EQ(shards.size(), 3u);
  EXPECT_EQ(shards[0].demos, 2);  // the first write of the key, not the refused one
  ExpectSameEpisode(store.ReadShard(shards[0], false)[1], Episodes(1, 2, meta)[1], false, false, "first shard");
}

TEST_F(LifelongStoreTest, MetaMismatchIsRefusedNamingTheField) {
  LifelongStore::OpenForAppend(Dir(), TestMeta(true, 128));
  StoreMeta narrow = TestMeta(true, 128);
  narrow.env_args["env_kwargs"]["camera_width"] = 64;
  narrow.image_width = 64;
  std::string msg = ErrorOf([&] { LifelongStore::OpenForAppend(Dir(), narrow); });
  EXPECT_THAT(msg, HasSubstr("camera_width 128 in the store, 64 here"));
  EXPECT_THAT(msg, HasSubstr("use another --store"));
  EXPECT_THAT(msg, HasSubstr(Dir()));
  StoreMeta other = TestMeta(true, 128);
  other.physics_size = 9;
  EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenForAppend(Dir(), other); }),
              HasSubstr("physics_size 7 in the store, 9 here"));
  other = TestMeta(true, 128);
  other.env_args["env_kwargs"]["horizon"] = 20;
  EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenForAppend(Dir(), other); }),
              HasSubstr("env_args.env_kwargs.horizon 10 in the store, 20 here"));
  other = TestMeta(false, 128);  // images off: no cameras
  EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenForAppend(Dir(), other); }),
              HasSubstr("cameras [\"front_left\",\"front_right\"] in the store, [] here"));
  EXPECT_EQ(ErrorOf([&] { LifelongStore::OpenForAppend(Dir(), TestMeta(true, 128)); }), "");  // the same setup
}

TEST_F(LifelongStoreTest, AnotherVersionOrNoStoreIsAClearError) {
  LifelongStore::OpenForAppend(Dir(), TestMeta(false));
  const std::string meta_path = Dir() + "/store.json";
  std::ifstream in(meta_path);
  nlohmann::json j = nlohmann::json::parse(in);
  j["version"] = 2;
  std::ofstream(meta_path) << j.dump();
  std::string msg = ErrorOf([&] { LifelongStore::OpenReadOnly(Dir()); });
  EXPECT_THAT(msg, HasSubstr("format version 2"));
  EXPECT_THAT(msg, HasSubstr("reads version 1"));
  EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenForAppend(Dir(), TestMeta(false)); }), HasSubstr("format version 2"));

  EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenReadOnly(Dir("absent")); }), HasSubstr("does not exist"));
  fs::create_directories(Dir("other"));
  std::ofstream(Dir("other") + "/notes.txt") << "not a store";
  EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenReadOnly(Dir("other")); }), HasSubstr("holds no store.json"));
  msg = ErrorOf([&] { LifelongStore::OpenForAppend(Dir("other"), TestMeta(false)); });
  EXPECT_THAT(msg, HasSubstr("holds 'notes.txt' but no store.json"));
  EXPECT_THAT(msg, HasSubstr("empty or new directory"));
  StoreMeta bad = TestMeta(false);
  bad.env_args.erase("env_kwargs");
  EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenForAppend(Dir("new"), bad); }), HasSubstr("env_kwargs (object)"));
}

TEST_F(LifelongStoreTest, SecondWriterIsRefusedNamingThePid) {
  const StoreMeta meta = TestMeta(false);
  {
    LifelongStore first = LifelongStore::OpenForAppend(Dir(), meta);
    // A second open file description of LOCK conflicts even in this process.
    const std::string msg = ErrorOf([&] { LifelongStore::OpenForAppend(Dir(), meta); });
    EXPECT_THAT(msg, HasSubstr("is being written by pid " + std::to_string(::getpid())));
    EXPECT_THAT(msg, HasSubstr("wait for it or use another store"));
    // Readers need no lock.
    EXPECT_EQ(ErrorOf([&] { LifelongStore::OpenReadOnly(Dir()).Shards(); }), "");
  }
  // Another process holds it; killed, the kernel releases its lock.
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(ready[0]);
    try {
      LifelongStore held = LifelongStore::OpenForAppend(Dir(), meta);
      const char ok = 1;
      if (write(ready[1], &ok, 1) != 1) _exit(2);
      pause();  // until killed
    } catch (...) {
    }
    _exit(1);
  }
  close(ready[1]);
  char ok = 0;
  ASSERT_EQ(read(ready[0], &ok, 1), 1);
  close(ready[0]);
  EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenForAppend(Dir(), meta); }),
              HasSubstr("is being written by pid " + std::to_string(child) + ";"));
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  LifelongStore after = LifelongStore::OpenForAppend(Dir(), meta);
  EXPECT_TRUE(after.Append(Episodes(1, 1, meta), "after", ""));
  // A read-only store does not write.
  LifelongStore reader = LifelongStore::OpenReadOnly(Dir());
  EXPECT_THAT(ErrorOf([&] { reader.Append(Episodes(1, 1, meta), "x", ""); }),
              HasSubstr("needs the store open for appending"));
}

TEST_F(LifelongStoreTest, MismatchedEpisodesAreRefusedWritingNothing) {
  const StoreMeta meta = TestMeta(true);
  LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
  auto refused = [&](const std::function<void(std::vector<StoredEpisode>&)>& spoil, const std::string& sha = "") {
    std::vector<StoredEpisode> eps = Episodes(1, 3, meta);
    spoil(eps);
    return ErrorOf([&] { store.Append(eps, "bad", sha); });
  };
  EXPECT_THAT(refused([](auto& e) { e[1].obs_state.pop_back(); }), HasSubstr("episode 1: obs_state has"));
  EXPECT_THAT(refused([](auto& e) { e[2].physics.push_back(0); }), HasSubstr("episode 2: physics has"));
  EXPECT_THAT(refused([](auto& e) { e[0].images.clear(); }), HasSubstr("episode 0: images has 0 bytes"));
  EXPECT_THAT(refused([](auto& e) { e[0].captions[0][3] = 2; }), HasSubstr("expected 0 or 1"));
  EXPECT_THAT(refused([](auto& e) { e[1].reward_step = 99; }), HasSubstr("reward_step 99 outside"));
  auto no_actions = [](auto& e) {
    e[0].actions.clear();
    e[0].obs_state.resize(1);
  };
  EXPECT_THAT(refused(no_actions), HasSubstr("no actions"));
  EXPECT_THAT(refused([&](auto& e) { e[1] = TestEpisode(9, 2, meta, 4); }, kShaA),
              HasSubstr("episode 1: embeddings of dim 4, episode 0 has none"));
  auto all_embedded = [&](auto& e) {
    for (auto& x : e) x = TestEpisode(9, 2, meta, 4);
  };
  EXPECT_THAT(refused(all_embedded, "abc"), HasSubstr("not a SHA-256"));
  EXPECT_THAT(ErrorOf([&] { store.Append(Episodes(1, 1, meta), "a/b", ""); }), HasSubstr("the key holds '/'"));
  EXPECT_THAT(ErrorOf([&] { store.Append({}, "empty", ""); }), HasSubstr("no episodes"));
  EXPECT_THAT(ShardFiles(Dir()), IsEmpty());
}

// kill -9 at random moments of a writer that appends in a loop: the store holds every shard whose
// Append returned, each complete, Verify finds nothing, and the next writer clears the .tmp left.
TEST_F(LifelongStoreTest, KillNineAtAnyMomentLosesNoReturnedShard) {
  const StoreMeta meta = TestMeta(true);
  auto episodes_of = [&](int k) { return Episodes(100 + 7 * k, 2 + k % 3, meta, k % 2 ? 4 : 0); };
  auto key_of = [](int k) { return "run_r" + std::to_string(100000 + k); };
  std::mt19937 rng(12345);
  int returned = -1;  // highest k whose Append returned in some child
  int kills_during_write = 0;
  // At least 24 kills; more (with longer delays) while fewer than 4 shards returned, since how many
  // shards a child gets through in 40 ms depends on the disk's fsync time and the machine's load.
  const int kKills = 24;
  int round = 0;
  for (; round < kKills || (returned < 3 && round < 80); ++round) {
    int pipefd[2];
    ASSERT_EQ(pipe(pipefd), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(pipefd[0]);
      try {
        LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
        // From key 0 each time: keys already stored are no-ops, as when a run resumes.
        for (int k = 0;; ++k) {
          store.Append(episodes_of(k), key_of(k), k % 2 ? kShaA : "");
          if (write(pipefd[1], &k, sizeof(k)) != sizeof(k)) _exit(3);
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "child: %s\n", e.what());
        _exit(2);
      }
    }
    close(pipefd[1]);
    // Delays from 0 to 40 ms (later 200 ms): before the open, inside an Append, between two.
    const int max_us = round < kKills ? 40000 : 200000;
    std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, max_us)(rng)));
    kill(child, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer exited by itself (status " << status << ")";
    int k = 0;
    while (read(pipefd[0], &k, sizeof(k)) == sizeof(k)) returned = std::max(returned, k);
    close(pipefd[0]);
    for (const std::string& name : ShardFiles(Dir())) {
      kills_during_write += name.size() > 4 && name.substr(name.size() - 4) == ".tmp";
    }

    // A writer killed before it made the store leaves nothing to read (the next one makes it from
    // the leftovers); with slow start-ups (a sanitizer build) the first kills can land there.
    if (!std::filesystem::exists(Dir() + "/store.json")) continue;
    const LifelongStore reader = LifelongStore::OpenReadOnly(Dir());
    EXPECT_THAT(reader.Verify(), IsEmpty()) << "after kill " << round;
  }
  std::printf("[ info     ] %d kills, %d of them left a write in flight (.tmp); shards up to key %d returned\n", round,
              kills_during_write, returned);
  EXPECT_GE(returned, 3) << "the writers should get past the first shards";
  EXPECT_GE(kills_during_write, 1) << "no kill hit a write in flight: the test did not test what it says";

  const LifelongStore reader = LifelongStore::OpenReadOnly(Dir());
  const std::vector<ShardInfo> shards = reader.Shards();
  std::set<std::string> keys;
  for (size_t i = 0; i < shards.size(); ++i) {
    ASSERT_TRUE(keys.insert(shards[i].key).second) << "key stored twice: " << shards[i].key;
    const int k = std::stoi(shards[i].key.substr(5)) - 100000;
    EXPECT_EQ(shards[i].key, key_of(static_cast<int>(i))) << "shards are in key order, without gaps";
    const std::vector<StoredEpisode> want = episodes_of(k);
    const std::vector<StoredEpisode> got = reader.ReadShard(shards[i], true);
    ASSERT_EQ(got.size(), want.size());
    for (size_t j = 0; j < got.size(); ++j) {
      ExpectSameEpisode(got[j], want[j], true, k % 2 == 1, shards[i].key + " episode " + std::to_string(j));
    }
  }
  EXPECT_GE(static_cast<int>(shards.size()), returned + 1);
  // The next writer removes what the last kill left.
  LifelongStore::OpenForAppend(Dir(), meta);
  for (const std::string& name : ShardFiles(Dir())) EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
}

TEST_F(LifelongStoreTest, StaleTmpIsIgnoredByReadersAndRemovedByTheNextWriter) {
  const StoreMeta meta = TestMeta(false);
  LifelongStore::OpenForAppend(Dir(), meta).Append(Episodes(1, 2, meta), "k0", "");
  std::ofstream(Dir() + "/shards/000001_k1.hdf5.tmp") << "half a shard";
  std::ofstream(Dir() + "/shards/000000_k0.vlm-0123abcd.hdf5.tmp") << "half a sidecar";
  {
    const LifelongStore reader = LifelongStore::OpenReadOnly(Dir());
    EXPECT_EQ(reader.Shards().size(), 1u);
    EXPECT_THAT(reader.Verify(), IsEmpty());  // a write in flight is not damage
  }
  LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
  EXPECT_THAT(ShardFiles(Dir()), ElementsAre("000000_k0.hdf5"));
  EXPECT_TRUE(store.Append(Episodes(2, 1, meta), "k1", ""));
  EXPECT_THAT(ShardFiles(Dir()), ElementsAre("000000_k0.hdf5", "000001_k1.hdf5"));
}

TEST_F(LifelongStoreTest, CorruptShardsAreReportedNotThrown) {
  const StoreMeta meta = TestMeta(true);
  const std::vector<StoredEpisode> flipped_eps = Episodes(5, 3, meta);
  {
    LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
    store.Append(Episodes(1, 3, meta), "good", "");
    store.Append(flipped_eps, "flipped", "");
  }
  const std::string good = Dir() + "/shards/000000_good.hdf5";
  const std::string cut = Dir() + "/shards/000002_cut.hdf5";
  fs::copy_file(good, cut);
  fs::resize_file(cut, fs::file_size(good) / 2);
  // Garbage inside an image chunk of the second shard. The test images are random bytes, which
  // deflate keeps as they are, so the frame's bytes can be found in the file (a blind offset may
  // land in free space of a metadata block, which no reader looks at).
  const std::string flipped = Dir() + "/shards/000001_flipped.hdf5";
  {
    std::ifstream in(flipped, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string needle(flipped_eps[1].images.begin() + 100, flipped_eps[1].images.begin() + 132);
    const size_t at = bytes.find(needle);
    ASSERT_NE(at, std::string::npos) << "the frame's bytes are not stored as they are";
    std::fstream io(flipped, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(at));
    const std::string junk(32, '\x5a');
    io.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  std::ofstream(Dir() + "/shards/notes.txt") << "someone's file";

  const LifelongStore store = LifelongStore::OpenReadOnly(Dir());
  const std::vector<ShardInfo> shards = store.Shards();
  ASSERT_EQ(shards.size(), 3u);
  EXPECT_EQ(shards[0].error, "");
  EXPECT_THAT(shards[2].error, HasSubstr("truncated"));
  EXPECT_EQ(shards[2].demos, 0);
  const std::string msg = ErrorOf([&] { store.ReadShard(shards[2], false); });
  EXPECT_THAT(msg, HasSubstr("cannot read shard '" + cut + "'"));
  EXPECT_THAT(msg, HasSubstr("lcagent store verify"));
  EXPECT_THAT(ErrorOf([&] { store.ReadShard(shards[1], true); }), HasSubstr(flipped));

  const std::vector<std::string> problems = store.Verify();
  for (const std::string& p : problems) std::printf("[ problem  ] %s\n", p.c_str());
  auto names = [&](const std::string& path) {
    return std::count_if(problems.begin(), problems.end(),
                         [&](const std::string& p) { return p.find(path) != std::string::npos; });
  };
  EXPECT_EQ(names(good), 0);
  EXPECT_GE(names(flipped), 1);
  EXPECT_GE(names(cut), 1);
  EXPECT_GE(names("notes.txt"), 1);

  const StoreSummary sum = store.Summarize();
  EXPECT_EQ(sum.shards, 3);
  EXPECT_GE(sum.unreadable_shards, 1);  // the cut one; the flipped one too if the junk hit what Summarize reads
  EXPECT_LE(sum.unreadable_shards, 2);
  EXPECT_GE(sum.demos, 3);
}

// Verify looks at the contents too: a shard whose next_obs is not obs shifted by one, or whose
// total disagrees with its demos, is reported.
TEST_F(LifelongStoreTest, VerifyFindsInconsistentContents) {
  const StoreMeta meta = TestMeta(false);
  LifelongStore::OpenForAppend(Dir(), meta).Append(Episodes(3, 2, meta), "k", "");
  const std::string path = Dir() + "/shards/000000_k.hdf5";
  {
    H5File f = H5File::OpenReadWrite(path);
    H5Array<float> next = f.Read<float>("data/demo_1/next_obs/state");
    ASSERT_GE(next.shape[0], 2);  // episode 4 has 5 actions
    next.data[0] += 1.0f;
    f.Write<float>("data/demo_1/next_obs/state", next.shape, next.data.data());
    f.SetIntAttribute("data", "total", 1000);
  }
  const std::vector<std::string> problems = LifelongStore::OpenReadOnly(Dir()).Verify();
  EXPECT_THAT(problems, ::testing::Contains(HasSubstr("next_obs/state' row 0 differs from obs/state row 1")));
  EXPECT_THAT(problems, ::testing::Contains(HasSubstr("total is 1000")));
}

TEST_F(LifelongStoreTest, SidecarsCacheOtherVlmsAndNeverServeAnotherSha) {
  const StoreMeta meta = TestMeta(false);
  const std::vector<StoredEpisode> eps = Episodes(30, 3, meta, 4);
  LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
  store.Append(eps, "k", kShaA);
  const ShardInfo shard = store.Shards().at(0);
  EXPECT_EQ(store.Embeddings(shard, kShaB), std::nullopt);

  ShardEmbeddings b = *store.Embeddings(shard, kShaA);
  for (float& x : b.rows) x = -x * 0.5f;
  b.sha256 = kShaB;
  b.dim = 4;
  store.WriteEmbeddings(shard, b);
  EXPECT_THAT(ShardFiles(Dir()), ElementsAre("000000_k.hdf5", "000000_k.vlm-" + kShaB.substr(0, 8) + ".hdf5"));
  const std::optional<ShardEmbeddings> got_b = store.Embeddings(shard, kShaB);
  ASSERT_TRUE(got_b.has_value());
  EXPECT_EQ(got_b->sha256, kShaB);
  EXPECT_TRUE(lcagent::testing::SameBits(got_b->rows, b.rows));
  EXPECT_EQ(got_b->offsets, b.offsets);
  EXPECT_EQ(store.Embeddings(shard, kShaA)->sha256, kShaA);  // the shard's own still
  // A VLM whose sum shares the first 8 hex digits finds B's file and must not get B's rows.
  std::string sha_c = kShaB;
  sha_c[63] = sha_c[63] == '0' ? '1' : '0';
  EXPECT_EQ(store.Embeddings(shard, sha_c), std::nullopt);
  ShardEmbeddings c = b;
  c.sha256 = sha_c;
  EXPECT_THAT(ErrorOf([&] { store.WriteEmbeddings(shard, c); }), HasSubstr("shares its first 8 hex digits"));
  // Offsets that do not match the shard's demos are refused.
  ShardEmbeddings wrong = b;
  wrong.offsets[1] += 1;
  EXPECT_THAT(ErrorOf([&] { store.WriteEmbeddings(shard, wrong); }), HasSubstr("offsets[1] is"));
  EXPECT_THAT(LifelongStore::OpenReadOnly(Dir()).Verify(), IsEmpty());

  LifelongStore reader = LifelongStore::OpenReadOnly(Dir());
  EXPECT_EQ(reader.Embeddings(shard, kShaB)->sha256, kShaB);
  EXPECT_THAT(ErrorOf([&] { reader.WriteEmbeddings(shard, b); }), HasSubstr("needs the store open for appending"));
}

TEST_F(LifelongStoreTest, SummarizeCountsTasksSolvedAndCaptions) {
  const StoreMeta meta = TestMeta(false);
  std::vector<StoredEpisode> all;
  {
    LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
    for (int s = 0; s < 3; ++s) {
      const std::vector<StoredEpisode> eps = Episodes(40 + 10 * s, 4, meta);
      store.Append(eps, "k" + std::to_string(s), "");
      all.insert(all.end(), eps.begin(), eps.end());
    }
  }
  StoreSummary want;
  for (const StoredEpisode& e : all) {
    ++want.demos;
    want.samples += e.actions_count();
    want.observations += e.actions_count() + 1;
    ++want.demos_per_task[e.task];
    if (e.reward_step > 0) ++want.solved_per_task[e.task];
    for (const auto& row : e.captions) {
      for (int c = 0; c < kNumCaptions; ++c) want.caption_observations[c] += row[c];
    }
  }
  const StoreSummary sum = LifelongStore::OpenReadOnly(Dir()).Summarize();
  EXPECT_EQ(sum.shards, 3);
  EXPECT_EQ(sum.unreadable_shards, 0);
  EXPECT_EQ(sum.demos, 12);
  EXPECT_EQ(sum.samples, want.samples);
  EXPECT_EQ(sum.observations, want.observations);
  EXPECT_EQ(sum.demos_per_task, want.demos_per_task);
  EXPECT_EQ(sum.solved_per_task, want.solved_per_task);
  EXPECT_EQ(sum.caption_observations, want.caption_observations);
  EXPECT_GT(want.demos_per_task.size(), 1u);
  int64_t bytes = 0;
  for (const auto& e : fs::directory_iterator(Dir() + "/shards")) bytes += static_cast<int64_t>(e.file_size());
  EXPECT_EQ(sum.bytes, bytes);
}

TEST_F(LifelongStoreTest, ExportWritesEveryDemoInWriteOrderWithoutTheCaches) {
  const StoreMeta meta = TestMeta(true);
  std::vector<StoredEpisode> all;
  {
    LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
    for (int s = 0; s < 3; ++s) {
      const std::vector<StoredEpisode> eps = Episodes(60 + 10 * s, 2 + s, meta, 4);
      store.Append(eps, "k" + std::to_string(s), kShaA);
      all.insert(all.end(), eps.begin(), eps.end());
    }
  }
  const std::string out = (root_ / "export.hdf5").string();
  LifelongStore::OpenReadOnly(Dir()).Export(out);
  EXPECT_FALSE(fs::exists(out + ".tmp"));
  const H5File f = H5File::Open(out);
  EXPECT_THAT(f.GroupMembers("/"), ElementsAre("data"));  // no vlm/
  EXPECT_EQ(CountDemos(f), 9);
  int64_t total = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    ExpectSameEpisode(ReadDemo(f, static_cast<int64_t>(i), meta, true), all[i], true, false,
                      "demo_" + std::to_string(i));
    total += all[i].actions_count();
  }
  EXPECT_EQ(f.GetIntAttribute("data", "total"), total);
  EXPECT_EQ(nlohmann::json::parse(f.GetStringAttribute("data", "env_args"))["env_kwargs"], meta.env_args["env_kwargs"]);
  EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenReadOnly(Dir()).Export(Dir("no/such/dir") + "/x.hdf5"); }),
              HasSubstr("cannot export"));
}

// A full disk, simulated with RLIMIT_FSIZE in a child (it holds for root too): Append fails naming
// the shard and the reason, removes its .tmp, and the shards before are intact.
TEST_F(LifelongStoreTest, FailedWriteNamesThePathAndReasonAndLeavesEarlierShards) {
  const StoreMeta meta = TestMeta(true);
  const std::vector<StoredEpisode> first = Episodes(1, 2, meta);
  LifelongStore::OpenForAppend(Dir(), meta).Append(first, "k0", "");
  std::optional<LifelongStore> writer;
  const std::string msg = ErrorUnderFileSizeLimit(
      20000,  // bytes per file: well below the shard
      [&] { writer->Append(Episodes(10, 6, meta), "k1", ""); },
      [&] { writer.emplace(LifelongStore::OpenForAppend(Dir(), meta)); });
  std::printf("[ message  ] %s\n", msg.c_str());
  EXPECT_THAT(msg, HasSubstr("cannot write shard '" + Dir() + "/shards/000001_k1.hdf5'"));
  EXPECT_THAT(msg, HasSubstr("File too large"));
  EXPECT_THAT(msg, HasSubstr("earlier shards are as they were"));
  EXPECT_THAT(ShardFiles(Dir()), ElementsAre("000000_k0.hdf5"));
  const LifelongStore store = LifelongStore::OpenReadOnly(Dir());
  EXPECT_THAT(store.Verify(), IsEmpty());
  const std::vector<StoredEpisode> back = store.ReadShard(store.Shards().at(0), true);
  ASSERT_EQ(back.size(), 2u);
  ExpectSameEpisode(back[1], first[1], true, false, "earlier shard");
}

// The exported file (and a shard as it is) open the way robomimic's SequenceDataset opens them,
// checked by tests/store/robomimic_check.py under Debian's python3 with h5py.
TEST_F(LifelongStoreTest, RobomimicReadsTheExportAndTheShards) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 cannot import h5py (apt-get install python3-h5py)";
  }
  const StoreMeta meta = TestMeta(true);
  {
    LifelongStore store = LifelongStore::OpenForAppend(Dir(), meta);
    store.Append(Episodes(70, 3, meta, 4), "k0", kShaA);
    store.Append(Episodes(80, 2, meta), "k1", "");
  }
  const std::string out = (root_ / "export.hdf5").string();
  LifelongStore::OpenReadOnly(Dir()).Export(out);
  const std::string script = std::string(LCAGENT_ASSET_DIR) + "/../tests/store/robomimic_check.py";
  const std::string obs = "--image-keys front_left_image,front_right_image --image-size 16";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " " + out + " --demos 5 " + obs).c_str()), 0);
  EXPECT_EQ(
      std::system(("/usr/bin/python3 " + script + " " + Dir() + "/shards/000000_k0.hdf5 --demos 3 " + obs).c_str()), 0);
  // And it can fail: a file whose num_samples is text is refused.
  {
    H5File f = H5File::OpenReadWrite(out);
    f.SetStringAttribute("data/demo_1", "num_samples", "4");
  }
  EXPECT_NE(std::system(("/usr/bin/python3 " + script + " " + out + " --demos 5 " + obs + " 2>/dev/null").c_str()), 0);
}

}  // namespace
}  // namespace lcagent::store
