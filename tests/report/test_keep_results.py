"""scripts/keep_results.py on a small hand-made report directory: what `save` keeps of a finished
job, what it leaves out, what it keeps whole, its size limit, and `restore` into a new directory
(no lcagent binary needed)."""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
KEEP = os.path.join(ROOT, "scripts", "keep_results.py")


def keep(*args, check=True):
    r = subprocess.run([sys.executable, KEEP, *args], capture_output=True, text=True, timeout=60)
    if check:
        assert r.returncode == 0, r.stderr
    return r


def write(path, data="x"):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)


def job(report, job_id, args, files, finished=True):
    """A job of the runner's layout: REPORT/<id>.job.json, REPORT/<id>/ and, when finished, <id>.json."""
    write(os.path.join(report, job_id + ".job.json"), json.dumps({"args": args, "revision": "r1"}))
    for name, data in files.items():
        write(os.path.join(report, job_id, name), data)
    if finished:
        write(os.path.join(report, job_id + ".json"), json.dumps({"ok": True}))


def report_dir(tmp_path):
    report = str(tmp_path / "report")
    plan = {"stages": [{"name": "explore-grid", "jobs": [
        {"id": "explore/grid/stack/vlm_seed0", "args": ["train", "--out", "{dir}"]},
        {"id": "explore/grid/stack/env_seed0", "args": ["train", "--out", "{dir}"]}]},
        {"name": "skills", "jobs": [
            {"id": "skills/train/seed0", "args": ["train-skills", "--out", "{dir}"]},
            {"id": "skills/run/seed0/00_open", "args": ["run", "--skills", "{report}/skills/train/seed0"]},
            {"id": "skills/run/seed0/01_open", "args": ["run", "--skills", "{report}/skills/train/seed0"]}]}]}
    write(os.path.join(report, "reproduction.json"), json.dumps(plan))
    write(os.path.join(report, "reproduce.toml"), "scale = \"full\"\n")
    write(os.path.join(report, "machine.json"), "{}")
    write(os.path.join(report, "bin", "REVISION"), "r1\n")
    write(os.path.join(report, "bin", "lcagent"), b"\x7fELF")
    run = {"config.json": "{}", "metrics.csv": "round,env_steps\n0,0\n", "run_id": "abc", "policy.safetensors": b"w",
           "checkpoints/round_000001/policy.safetensors": b"w", "checkpoints/round_000001/buffer.bin": b"b",
           "curve.png": b"png"}
    job(report, "explore/grid/stack/vlm_seed0", plan["stages"][0]["jobs"][0]["args"], run)
    job(report, "explore/grid/stack/env_seed0", plan["stages"][0]["jobs"][1]["args"], run, finished=False)
    job(report, "skills/train/seed0", ["train-skills"], {"skills.json": "{}", "policy.safetensors": b"w",
                                                         "checkpoints/x.bin": b"c"})
    job(report, "skills/run/seed0/00_open", ["run"], {"episodes.mp4": b"mp4"})
    write(os.path.join(report, "jobs.csv"), "ended,id,stage,state,wall_s,attempts,revision\n"
          "t1,explore/grid/stack/vlm_seed0,explore-grid,ran,10.0,1,r1\n")
    return report


def files_under(root):
    return sorted(os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs)


def test_save_keeps_what_the_report_reads_and_leaves_the_checkpoints_and_the_binary(tmp_path):
    report, kept = report_dir(tmp_path), str(tmp_path / "kept")
    keep("save", report, kept)
    got = files_under(kept)
    for f in ["reproduction.json", "reproduce.toml", "machine.json", "jobs.csv", "bin/REVISION",
              "explore/grid/stack/vlm_seed0.json", "explore/grid/stack/vlm_seed0.job.json",
              "explore/grid/stack/vlm_seed0/config.json", "explore/grid/stack/vlm_seed0/metrics.csv",
              "explore/grid/stack/vlm_seed0/run_id", "explore/grid/stack/vlm_seed0/curve.png",
              "skills/run/seed0/00_open/episodes.mp4"]:
        assert f in got, f
    assert "explore/grid/stack/vlm_seed0/policy.safetensors" not in got, "weights only where a job reads them"
    assert not any("checkpoints" in f for f in got), got
    assert "bin/lcagent" not in got
    assert not any(f.startswith("explore/grid/stack/env_seed0") for f in got), "an unfinished job is not kept"
    # 01_open is not finished and reads the skills: they are kept whole (their checkpoints aside)
    assert "skills/train/seed0/policy.safetensors" in got


def test_a_job_whose_readers_are_all_done_keeps_its_small_files_only(tmp_path):
    report, kept = report_dir(tmp_path), str(tmp_path / "kept")
    keep("save", report, kept)  # 01_open unfinished: the skills kept whole
    job(report, "skills/run/seed0/01_open", ["run"], {})
    keep("save", report, kept)  # now finished: the weights go from what is kept
    got = files_under(kept)
    assert "skills/train/seed0/skills.json" in got
    assert "skills/train/seed0/policy.safetensors" not in got


def test_restore_makes_the_finished_jobs_done_and_merges_jobs_csv(tmp_path):
    report, kept, again = report_dir(tmp_path), str(tmp_path / "kept"), str(tmp_path / "again")
    keep("save", report, kept)
    # REPORT2 has a line of its own and the grid run in flight: the finished copy replaces it
    write(os.path.join(again, "jobs.csv"), "ended,id,stage,state,wall_s,attempts,revision\nt9,other,x,ran,1.0,1,r2\n")
    write(os.path.join(again, "explore/grid/stack/vlm_seed0/metrics.csv"), "round,env_steps\n")
    keep("restore", kept, again)
    assert os.path.isfile(os.path.join(again, "explore/grid/stack/vlm_seed0.json"))
    with open(os.path.join(again, "explore/grid/stack/vlm_seed0/metrics.csv")) as f:
        assert f.read() == "round,env_steps\n0,0\n"
    assert not os.path.exists(os.path.join(again, "bin")), "REPORT2 pins its own binary"
    with open(os.path.join(again, "jobs.csv")) as f:
        lines = f.read().splitlines()
    assert lines[0].startswith("ended,") and lines.count(lines[0]) == 1
    assert "t9,other,x,ran,1.0,1,r2" in lines and "t1,explore/grid/stack/vlm_seed0,explore-grid,ran,10.0,1,r1" in lines
    keep("restore", kept, again)  # a second restore changes nothing
    with open(os.path.join(again, "jobs.csv")) as f:
        assert f.read().splitlines() == lines


def test_bad_input_is_refused_with_the_fix(tmp_path):
    r = keep("save", str(tmp_path), str(tmp_path / "kept"), check=False)
    assert r.returncode != 0 and "not a reproduction" in r.stderr
    r = keep("restore", str(tmp_path), str(tmp_path / "x"), check=False)
    assert r.returncode != 0 and "no kept reproduction" in r.stderr
    r = keep("copy", "a", "b", check=False)
    assert r.returncode != 0 and "usage" in r.stderr
    report = report_dir(tmp_path)
    write(os.path.join(report, "explore/grid/stack/vlm_seed0/big.csv"), "0" * (9 << 20))
    r = keep("save", report, str(tmp_path / "kept"), check=False)
    assert r.returncode != 0 and "big.csv" in r.stderr and "MiB" in r.stderr


def test_a_second_save_from_another_plan_keeps_the_first_ones_stages_and_jobs(tmp_path):
    report, kept = report_dir(tmp_path), str(tmp_path / "kept")
    keep("save", report, kept)
    other = str(tmp_path / "other")  # a later call with --only sparseness, elsewhere
    write(os.path.join(other, "reproduction.json"), json.dumps({"stages": [
        {"name": "sparseness", "jobs": [{"id": "sparseness/grasp", "args": ["sparseness"]}]}]}))
    job(other, "sparseness/grasp", ["sparseness"], {})
    write(os.path.join(other, "jobs.csv"), "ended,id,stage,state,wall_s,attempts,revision\n"
          "t5,sparseness/grasp,sparseness,ran,3.0,1,r2\n")
    keep("save", other, kept)
    with open(os.path.join(kept, "reproduction.json")) as f:
        assert [s["name"] for s in json.load(f)["stages"]] == ["explore-grid", "skills", "sparseness"]
    with open(os.path.join(kept, "jobs.csv")) as f:
        lines = f.read().splitlines()
    assert len(lines) == 3 and lines[1].startswith("t1,") and lines[2].startswith("t5,")
    assert os.path.isfile(os.path.join(kept, "explore/grid/stack/vlm_seed0.json"))
