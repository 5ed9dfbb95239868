# The GoogleTest cases that are slow (seconds each: they train, render many frames or run the
# lcagent binary), per test binary: LCAGENT_SLOW_TESTS_<layer> is a list of GoogleTest filter
# patterns. CMakeLists.txt registers them as sharded CTest entries labelled `slow`; every other
# case runs in the binary's one `fast` entry. Measured per case with
# `ctest -DLCAGENT_TEST_PER_CASE=ON` timings (see README, "Tests").
#
# LCAGENT_SLOW_SHARDS_<layer> overrides LCAGENT_TEST_SHARDS for a binary whose slow cases are
# many or uneven (more shards: ctest -j spreads them over the cores with less idle time at the end).
# LCAGENT_SLOW_COST_<layer>: seconds one of its shards takes (measured, `ctest -j2`), the CTest COST
# that starts the longest entries first (default 5).

# Collect & Infer runs that train, resume and compare curves.
set(LCAGENT_SLOW_TESTS_agent "CollectInferTest.*" "ThreadCollector.*" "ExtractionTest.Extracting*" "ExtractionTest.ACache*" "ExtractionTest.ACurriculum*" "ExtractionTest.AStoreOf*")
set(LCAGENT_SLOW_SHARDS_agent 3)
set(LCAGENT_SLOW_COST_agent 15)
# Skill runs that train and resume; imitation of a recorded video.
set(LCAGENT_SLOW_TESTS_skills "ImitationVideoTest.*" "SkillRunTest.*")
set(LCAGENT_SLOW_COST_skills 10)
# Every CLI test runs the lcagent binary (libtorch start-up each time), several of them train.
set(LCAGENT_SLOW_TESTS_cli "*")
set(LCAGENT_SLOW_SHARDS_cli 4)
set(LCAGENT_SLOW_COST_cli 30)
# The plan command tests run the binary.
set(LCAGENT_SLOW_TESTS_planner "PlanCommandTest.*")
# VLM training to a threshold, the state loss, rendering a labelled set.
set(LCAGENT_SLOW_TESTS_vlm "TrainerTest.LearnsSyntheticSquaresAboveThreshold"
    "TrainerTest.StateLossLearnsTheStatesAndNeedsThem" "RenderDatasetTest.*")
# BC learning to pick the named object.
set(LCAGENT_SLOW_TESTS_policy "BcTrainerTest.LearnsToPickTheNamedObject" "BcTrainerTest.GridHeadLearnsToPickTheNamedObject")
set(LCAGENT_SLOW_SHARDS_policy 1)
set(LCAGENT_SLOW_COST_policy 7)
# Sparseness estimates over thousands of random env steps.
set(LCAGENT_SLOW_TESTS_env "SplittingTest.*" "SparsenessTest.*")
# The store's kill -9 loop (24 writers killed, ~3 s) and the robomimic check (a Python process).
set(LCAGENT_SLOW_TESTS_store "LifelongStoreTest.KillNineAtAnyMomentLosesNoReturnedShard"
    "LifelongStoreTest.RobomimicReadsTheExportAndTheShards")
set(LCAGENT_SLOW_SHARDS_store 1)
