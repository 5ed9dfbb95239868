#!/usr/bin/python3
"""A full disk while checkpointing, appending to the store and writing a video: is the error clear,
is everything finished before it kept, and is nothing half-written left?

usage: scripts/full_disk.py [--bin LCAGENT] [--only CASE,...] OUT_DIR

Needs root: each case mounts a small tmpfs (a real file system that runs out of space, ENOSPC)
under OUT_DIR, runs a command that fills it, and unmounts it at the end. Cases (CASES below):
- checkpoint: `lcagent train` with its run directory on a 5 MiB file system; the checkpoints
  (policy, Adam, the growing buffer) fill it mid-run;
- store: `lcagent train --store` with the store on a file system of a third of what the run
  stores;
- video: `lcagent demo-video` into a file system of half the video's size.
Checked for each: the command exits non-zero with one `lcagent <command>: error:` line that names a
file on the full file system and says "No space left on device"; no file is left under a
temporary name (*.tmp*); for the runs, the latest checkpoint still loads: after the file system
is grown (remount), `train --resume` finishes and its metrics (timing columns aside) equal those of
an uninterrupted run on an ordinary disk, and `lcagent store verify` passes; for the video,
nothing is left under its name. Prints one table and exits 1 if a check fails.
"""
import argparse
import glob
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from faults import metrics_rows  # noqa: E402  (one reading of metrics.csv for both harnesses)

TASK = "Stack the red object on the blue object"
SMALL = ["--rewards", "oracle", "--episodes-per-round", "40", "--eval-episodes", "8", "--bc-steps", "8", "--quiet"]
MIB = 1 << 20

# name -> `argv` (DIR: the run directory, STORE: the store, FS: the small file system, REF: the
# ordinary-disk directory of the uninterrupted run), `cont` (the argv that continues the run once
# the file system has room again; None for a command with nothing to continue), `fs_bytes` (the
# file system's size, given the uninterrupted run's bytes on it), and what lies on it (`on_fs`).
CASES = {
    "checkpoint": dict(argv=["train", "--task", TASK, "--steps", "20000", "--seed", "4", *SMALL, "--out", "DIR"],
                       cont=["train", "--resume", "DIR", "--steps", "20000", "--quiet"], on_fs="run",
                       fs_bytes=lambda used: 5 * MIB),
    "store": dict(argv=["train", "--task", TASK, "--steps", "6000", "--seed", "5", *SMALL, "--store", "STORE",
                        "--out", "DIR"],
                  cont=["train", "--resume", "DIR", "--steps", "6000", "--quiet"], on_fs="store",
                  fs_bytes=lambda used: used // 3),
    "video": dict(argv=["demo-video", "--command", TASK, "--embodiment", "hand", "--seed", "1", "--out", "DIR.mp4"],
                  cont=None, on_fs="run", fs_bytes=lambda used: used // 2),
}


def sh(argv):
    return subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def mount(fs, size):
    os.makedirs(fs, exist_ok=True)
    # tmpfs sizes are whole pages.
    r = sh(["mount", "-t", "tmpfs", "-o", f"size={max(size, 4096)}", "tmpfs", fs])
    if r.returncode != 0:
        sys.exit(f"full_disk.py: cannot mount a tmpfs at {fs} ({r.stderr.strip()}): run it as root")


def used_bytes(path):
    if os.path.isfile(path):
        return os.path.getsize(path)
    return sum(os.path.getsize(p) for p in glob.glob(os.path.join(path, "**"), recursive=True) if os.path.isfile(p))


def paths(case, base):
    """{DIR, STORE} of one layout: the small file system holds the run directory or the store."""
    fs = os.path.join(base, "fs")
    on_fs = os.path.join(fs, case["on_fs"])
    off_fs = os.path.join(base, "run" if case["on_fs"] == "store" else "store")
    return {"DIR": on_fs if case["on_fs"] == "run" else off_fs,
            "STORE": on_fs if case["on_fs"] == "store" else off_fs, "FS": fs}


def fill(argv, p):
    return [a.replace("DIR", p["DIR"]).replace("STORE", p["STORE"]) for a in argv]


def one_case(name, binary, out):
    case = CASES[name]
    ref_base, base = os.path.join(out, name + "_reference"), os.path.join(out, name + "_full")
    for d in (ref_base, base):
        if os.path.ismount(os.path.join(d, "fs")):
            sh(["umount", os.path.join(d, "fs")])
        shutil.rmtree(d, ignore_errors=True)
    ref = paths(case, ref_base)
    os.makedirs(ref["FS"])
    r = sh([binary, *fill(case["argv"], ref)])
    if r.returncode != 0:
        sys.exit(f"full_disk.py: the uninterrupted {name} run failed: {r.stderr.strip()}")
    target = ref["DIR"] + ".mp4" if name == "video" else ref[{"run": "DIR", "store": "STORE"}[case["on_fs"]]]
    used = used_bytes(target)

    p = paths(case, base)
    size = case["fs_bytes"](used)
    mount(p["FS"], size)
    try:
        r = sh([binary, *fill(case["argv"], p)])
        last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
        command = case["argv"][0]
        clear = (r.returncode == 1 and last.startswith(f"lcagent {command}: error:") and
                 "No space left on device" in last and p["FS"] in last)
        temps = glob.glob(os.path.join(p["FS"], "**", "*.tmp*"), recursive=True)
        row = {"case": name, "fs_mib": size / MIB, "uninterrupted_mib": used / MIB, "exit": r.returncode,
               "clear_error": clear, "error": last, "temp_files": len(temps)}
        if case["cont"] is None:  # the video: nothing may be left under its name
            video = p["DIR"] + ".mp4"
            row["kept"] = not os.path.exists(video) and not os.path.exists(p["DIR"] + ".json")
            row["same_curve"] = None
        else:
            latest = os.path.join(p["DIR"], "checkpoints", "LATEST")
            before = metrics_rows(p["DIR"])
            # Room again: the same file system grown, the run continued from its latest checkpoint.
            sh(["mount", "-o", f"remount,size={max(used * 4, 64 * MIB)}", p["FS"]])
            c = sh([binary, *fill(case["cont"], p)])
            got, want = metrics_rows(p["DIR"]), metrics_rows(ref["DIR"])
            row["had_checkpoint"] = os.path.exists(latest)
            row["same_curve"] = c.returncode == 0 and got == want
            row["kept"] = all(got.get(k, [])[:len(v)] == v[:len(got.get(k, []))] for k, v in before.items())
            if c.returncode != 0:
                row["error_after"] = c.stderr.strip()
            if case["on_fs"] == "store" or "--store" in case["argv"]:
                v = sh([binary, "store", "verify", p["STORE"]])
                row["store_verifies"] = v.returncode == 0
        row["ok"] = (row["clear_error"] and row["temp_files"] == 0 and row["kept"] and
                     row["same_curve"] in (None, True) and row.get("store_verifies", True))
        return row
    finally:
        sh(["umount", p["FS"]])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--bin", default=os.environ.get("LCAGENT_BIN", "build/lcagent"))
    ap.add_argument("--only", default=",".join(CASES))
    a = ap.parse_args()
    if os.geteuid() != 0:
        sys.exit("full_disk.py: needs root to mount the small file systems (tmpfs)")
    binary = os.path.abspath(a.bin)
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    names = [n for n in a.only.split(",") if n]
    for n in names:
        if n not in CASES:
            sys.exit(f"full_disk.py: unknown case '{n}' (cases: {', '.join(CASES)})")
    rows = []
    for n in names:
        row = one_case(n, binary, out)
        rows.append(row)
        print(f"{n}: {'ok' if row['ok'] else 'FAILED'}  {row}", file=sys.stderr, flush=True)
    print("| case | file system MiB | uninterrupted MiB | exit | clear error | temp files | kept | same curve after | store verifies |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        yn = lambda v: "-" if v is None else ("yes" if v else "no")  # noqa: E731
        print(f"| {r['case']} | {r['fs_mib']:.2f} | {r['uninterrupted_mib']:.2f} | {r['exit']} | {yn(r['clear_error'])} | "
              f"{r['temp_files']} | {yn(r['kept'])} | {yn(r['same_curve'])} | {yn(r.get('store_verifies'))} |")
    for r in rows:
        print(f"\n{r['case']}: {r['error']}")
    sys.exit(0 if all(r["ok"] for r in rows) else 1)


if __name__ == "__main__":
    main()
