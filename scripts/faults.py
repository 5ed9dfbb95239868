#!/usr/bin/python3
"""Kill -9 at random moments, then resume: does a run continue the same curve and lose nothing?

usage: scripts/faults.py [--kills N] [--seed S] [--bin LCAGENT] [--only KIND,...] OUT_DIR

For each kind of long-running command (KINDS below: `train`, `train-skills`, `curriculum`,
`vlm-train`), a small
run goes once without interruption (the reference), then once more killed with SIGKILL N times
(default 20: kills that landed while it ran; continues that finished first do not count) at random
moments, each time continued the way a user continues it (`--resume DIR`, or
the same command again for a curriculum; a run killed before it wrote its config starts afresh),
and finally left to finish. Checked:
- the finished run's metrics (every metrics.csv, timing columns left out) and its listed output
  files (vlm-train's model, byte for byte) equal the reference's;
- every row a killed run had written is still there, the same, in the finished run (nothing
  finished before a kill is lost or changed);
- no file is left under a temporary name (*.tmp*) in the run directory.
Prints a table per kind and exits 1 if any check fails. The same --seed gives the same kill times.
"""
import argparse
import glob
import hashlib
import os
import random
import shutil
import signal
import subprocess
import sys
import time

TASK = "Stack the red object on the blue object"
SMALL = ["--rewards", "oracle", "--episodes-per-round", "40", "--eval-episodes", "8", "--bc-steps", "8", "--quiet"]

# name -> how to run it: `start` (argv; DIR is the run directory, OUT the harness's directory),
# `cont` (the argv that continues it; None: the same command again), `marker` (a path under DIR,
# glob allowed, whose presence means there is something to continue), `files` (outputs compared
# byte for byte besides every metrics.csv) and `prepare` (argv run once before, or None). Budgets
# are small: a reference run takes ~10-40 s on 2 cores.
KINDS = {
    "train": dict(start=["train", "--task", TASK, "--steps", "20000", "--seed", "4", *SMALL, "--out", "DIR"],
                  cont=["train", "--resume", "DIR", "--steps", "20000", "--quiet"], marker="config.json",
                  files=[], prepare=None),
    "train-skills": dict(start=["train-skills", "--steps", "1500", "--seed", "2", *SMALL, "--out", "DIR"],
                         cont=["train-skills", "--resume", "DIR", "--steps", "1500", "--quiet"], marker="config.json",
                         files=[], prepare=None),
    "curriculum": dict(start=["curriculum", "--tasks", TASK + ";Stack the blue object on the green object", "--steps",
                              "2000", "--seed", "3", *SMALL, "--store", "DIR.store", "--out", "DIR"],
                       cont=None, marker="*/config.json", files=[], prepare=None),
    # vlm-train's resume takes the same options again; its output is the model, compared byte for byte.
    "vlm-train": dict(start=["vlm-train", "--data", "OUT/faults_vlm.h5", "--epochs", "40", "--threads", "1", "--quiet",
                             "--out", "DIR"],
                      cont=["vlm-train", "--data", "OUT/faults_vlm.h5", "--epochs", "40", "--threads", "1", "--quiet",
                            "--out", "DIR", "--resume", "DIR"],
                      marker="checkpoint", files=["model.safetensors"],
                      prepare=["vlm-data", "--pairs", "300", "--seed", "1", "--quiet", "--out", "OUT/faults_vlm.h5"]),
}


def argv_for(template, d, out):
    return [a.replace("DIR", d).replace("OUT", out) for a in template]


def metrics_rows(d):
    """{relative path: [row without timing cells]} for every metrics.csv under d."""
    out = {}
    for path in sorted(glob.glob(os.path.join(d, "**", "metrics.csv"), recursive=True)):
        with open(path) as f:
            lines = [ln.rstrip("\n") for ln in f if ln.strip()]
        if not lines:
            continue
        header = lines[0].split(",")
        keep = [i for i, name in enumerate(header) if not name.endswith("_s")]
        rows = []
        for ln in lines[1:]:
            cells = ln.split(",")
            if len(cells) != len(header):
                continue  # a row being appended when the process died: not finished
            rows.append(",".join(cells[i] for i in keep))
        out[os.path.relpath(path, d)] = rows
    return out


def finished(d, want, files):
    """Whether the run in d has written every metrics row the reference has, and its output files."""
    got = metrics_rows(d)
    return (all(len(got.get(path, [])) >= len(rows) for path, rows in want.items()) and
            all(os.path.exists(os.path.join(d, f)) for f in files))


def started(kind, d):
    """Whether a run directory exists far enough to be continued."""
    return bool(glob.glob(os.path.join(d, kind["marker"])))


def digests(d, files):
    out = {}
    for name in files:
        path = os.path.join(d, name)
        out[name] = hashlib.sha256(open(path, "rb").read()).hexdigest() if os.path.exists(path) else None
    return out


def continue_argv(kind, victim, out):
    """The argv that carries the killed run on, as a user would, and whether it starts afresh: the
    continue command where there is something to continue, else the start command on a clean
    directory (a partial one removed)."""
    if started(kind, victim):
        return argv_for(kind["cont"] or kind["start"], victim, out), False
    shutil.rmtree(victim, ignore_errors=True)
    shutil.rmtree(victim + ".store", ignore_errors=True)
    return argv_for(kind["start"], victim, out), True


def run(binary, argv):
    return subprocess.run([binary, *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def one_kind(name, binary, out, kills, rng):
    kind = KINDS[name]
    start = kind["start"]
    if kind["prepare"] and run(binary, argv_for(kind["prepare"], "", out)).returncode != 0:
        sys.exit(f"faults.py: preparing {name} failed: {' '.join(kind['prepare'])}")
    ref, victim = os.path.join(out, name + "_reference"), os.path.join(out, name + "_killed")
    for d in (ref, victim, ref + ".store", victim + ".store"):
        shutil.rmtree(d, ignore_errors=True)
    t0 = time.time()
    r = run(binary, argv_for(start, ref, out))
    ref_s = time.time() - t0
    if r.returncode != 0:
        sys.exit(f"faults.py: the reference run of {name} failed: {r.stderr.strip()}")
    want = metrics_rows(ref)
    want_files = digests(ref, kind["files"])
    seen = {}  # rows each killed process had written, to be found unchanged at the end
    landed = restarts = errors = 0
    first_error = ""
    attempts = 0
    # Delays of up to twice a process's start-up (~1 s) plus half the reference run's time per kill,
    # so the kills spread over about half of the run and nearly all land while it works; a continue
    # that finishes before its kill does not count, and the loop goes on until `kills` have landed.
    top = 2.0 * (1.0 + ref_s / (2 * kills))
    while landed < kills and attempts < 4 * kills:
        if started(kind, victim) and finished(victim, want, kind["files"]):
            break  # done before every kill landed: report what landed
        attempts += 1
        argv, fresh = continue_argv(kind, victim, out)
        restarts += fresh
        p = subprocess.Popen([binary, *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        time.sleep(rng.uniform(0.3, top))
        if p.poll() is None:
            p.send_signal(signal.SIGKILL)
            landed += 1
        _, err = p.communicate()
        if p.returncode not in (0, -signal.SIGKILL):
            errors += 1
            if not first_error and err.strip():
                first_error = err.strip().splitlines()[-1]
        for path, rows in metrics_rows(victim).items():
            seen.setdefault(path, set()).update(enumerate(rows))
    # Finish without interruption.
    argv, _ = continue_argv(kind, victim, out)
    r = run(binary, argv)
    got = metrics_rows(victim)
    same = r.returncode == 0 and got == want and digests(victim, kind["files"]) == want_files
    lost = sum(1 for path, rows in seen.items() for i, row in rows
               if path not in got or i >= len(got[path]) or got[path][i] != row)
    temps = [p for p in glob.glob(os.path.join(victim, "**", "*.tmp*"), recursive=True)]
    ok = same and lost == 0 and not temps and errors == 0
    return {"kind": name, "reference_s": ref_s, "kills": attempts, "landed": landed, "restarts": restarts,
            "rows": sum(len(v) for v in want.values()), "same_curve": same, "rows_lost_or_changed": lost,
            "temp_files": len(temps), "failed_continues": errors, "first_error": first_error, "ok": ok,
            "final_error": "" if r.returncode == 0 else r.stderr.strip()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--bin", default=os.environ.get("LCAGENT_BIN", "build/lcagent"))
    ap.add_argument("--only", default=",".join(KINDS))
    a = ap.parse_args()
    kinds = [k for k in a.only.split(",") if k]
    bad = [k for k in kinds if k not in KINDS]
    if bad:
        sys.exit(f"faults.py: unknown kind {bad[0]!r}; the kinds: {', '.join(KINDS)}")
    if not os.access(a.bin, os.X_OK):
        sys.exit(f"faults.py: no lcagent binary at {a.bin} (build it, or pass --bin)")
    os.makedirs(a.out, exist_ok=True)
    os.environ.setdefault("EGL_PLATFORM", "surfaceless")
    rng = random.Random(a.seed)
    results = []
    for k in kinds:
        print(f"faults.py: {k}: reference run, then {a.kills} kills ...", file=sys.stderr, flush=True)
        results.append(one_kind(k, a.bin, a.out, a.kills, rng))
        r = results[-1]
        print(f"faults.py: {k}: {'ok' if r['ok'] else 'FAILED'}", file=sys.stderr, flush=True)
    print("| command | reference run s | processes started | killed while running | fresh restarts | metrics rows | "
          "same curve | rows lost or changed | temp files left | failed continues |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in results:
        print(f"| {r['kind']} | {r['reference_s']:.0f} | {r['kills']} | {r['landed']} | {r['restarts']} | {r['rows']} | "
              f"{'yes' if r['same_curve'] else 'NO'} | {r['rows_lost_or_changed']} | {r['temp_files']} | "
              f"{r['failed_continues']}{' (' + r['first_error'] + ')' if r['first_error'] else ''} |")
        if r["final_error"]:
            print(f"\n{r['kind']}: the final continue failed: {r['final_error']}")
    sys.exit(0 if all(r["ok"] for r in results) else 1)


if __name__ == "__main__":
    main()
