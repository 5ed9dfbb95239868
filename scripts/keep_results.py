#!/usr/bin/python3
"""Keeps what the report of a reproduction reads, without its checkpoints, stores and data sets,
so that the results can be committed, shared, reported on (`lcagent report KEEP`) and continued on
another machine. A page written from KEEP has every table and figure, but not the episodes the
report films with a run's policy: `lcagent eval` needs the run's checkpoint.

    usage: scripts/keep_results.py save REPORT KEEP
           scripts/keep_results.py restore KEEP REPORT

save copies into KEEP, for each finished job of REPORT (REPORT/<id>.job.json and REPORT/<id>.json):
  - <id>.json and <id>.job.json;
  - the small files of REPORT/<id>/ (KEPT_SUFFIXES, at any depth, not under checkpoints/): its
    config, metrics, plan, skills, study table;
  - its pictures and videos, unless another job reads the job (then they were that job's input,
    such as a demonstration video, not a result);
  - everything, checkpoints/ aside, of a job that a job not yet finished reads ("{report}/<id>" in its
    flags: the skills a scheduling job runs, the VLM the imitation skills train with);
and REPORT's reproduce.toml, machine.json and bin/REVISION. KEEP's plan (reproduction.json) gets
REPORT's stages, its other stages kept (a call with --only plans its own stages only), and KEEP's
jobs.csv the lines it lacks. A job REPORT has finished is kept as it is kept now (what an earlier
save kept of it whole, while another job still read it, goes); jobs of KEEP that REPORT lacks stay. A file over MAX_FILE_BYTES is refused, with its name.

restore copies KEEP's jobs into REPORT where REPORT has not finished them (a job in flight there is
replaced by KEEP's finished one), and adds KEEP's lines of jobs.csv that REPORT lacks. The next
`lcagent reproduce --out REPORT` with the same plan then finds them done and runs the rest. KEEP's
bin/REVISION is not copied: REPORT pins its own binary, and each job keeps the revision that ran it.
"""
import json
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402

KEPT_SUFFIXES = (".json", ".csv", ".toml", ".txt", ".md")
MEDIA_SUFFIXES = (".png", ".mp4")
KEPT_NAMES = ("run_id",)
MAX_FILE_BYTES = 8 << 20
TOP_FILES = ("reproduction.json", "reproduce.toml", "machine.json")


def fail(message):
    sys.exit(f"keep_results: {message}")


def copy_file(src, dest):
    """DEST holds SRC's bytes or what it held before (copied beside it, then renamed)."""
    if os.path.getsize(src) > MAX_FILE_BYTES:
        fail(f"{src} is {os.path.getsize(src) / 2**20:.1f} MiB, over the {MAX_FILE_BYTES >> 20} MiB a kept file "
             "may have; finish the jobs that read it first (then it is not kept), or leave it out of KEEP")
    os.makedirs(os.path.dirname(dest), exist_ok=True)
    tmp = dest + ".tmp"
    shutil.copy2(src, tmp)
    os.replace(tmp, dest)


def finished_jobs(report):
    """The ids of REPORT's finished jobs: those with both <id>.job.json and <id>.json."""
    ids = []
    for root, _, files in os.walk(report):
        for name in files:
            if name.endswith(".job.json"):
                job = os.path.relpath(os.path.join(root, name[:-len(".job.json")]), report)
                if os.path.isfile(os.path.join(report, job + ".json")):
                    ids.append(job)
    return sorted(ids)


def plan_jobs(report):
    """{id: flags} of REPORT/reproduction.json's plan ({} without one)."""
    path = os.path.join(report, "reproduction.json")
    if not os.path.isfile(path):
        return {}
    with open(path) as f:
        plan = json.load(f)
    return {j["id"]: j.get("args", []) for s in plan.get("stages", []) for j in s.get("jobs", [])}


def readers(job, plan):
    """The ids of the plan's jobs whose flags read JOB's directory ("{report}/<job>" then "/" or the end)."""
    pattern = re.compile(re.escape("{report}/" + job) + r"(/|$)")
    return [other for other, args in plan.items() if any(pattern.search(a) for a in args)]


def kept_files(run, whole, media):
    """The paths, relative to RUN, of what is kept of a job's directory."""
    kept = []
    for root, dirs, files in os.walk(run):
        dirs[:] = sorted(d for d in dirs if d != "checkpoints")
        for name in sorted(files):
            rel = os.path.relpath(os.path.join(root, name), run)
            if (whole or name.endswith(KEPT_SUFFIXES) or name in KEPT_NAMES or
                    (media and name.endswith(MEDIA_SUFFIXES))):
                if not name.endswith(".tmp"):
                    kept.append(rel)
    return kept


def drop_others(kept_run, names):
    """Removes what KEPT_RUN holds besides NAMES (paths relative to it): what an earlier save kept of
    a job that another job read then, such as a demonstration video before its reading ended."""
    for root, dirs, files in os.walk(kept_run, topdown=False):
        for name in files:
            path = os.path.join(root, name)
            if os.path.relpath(path, kept_run) not in names:
                os.remove(path)
        if root != kept_run and not os.listdir(root):
            os.rmdir(root)


def save(report, keep):
    if not os.path.isfile(os.path.join(report, "reproduction.json")):
        fail(f"{report} is not a reproduction (no reproduction.json); give the --out of `lcagent reproduce`")
    plan = plan_jobs(report)
    finished = set(finished_jobs(report))
    counts = {"jobs": 0, "files": 0, "bytes": 0}
    for job in sorted(finished):
        read_by = readers(job, plan)
        whole = any(r not in finished for r in read_by)
        files = [job + ".json", job + ".job.json"]
        run = os.path.join(report, job)
        if os.path.isdir(run):
            files += [os.path.join(job, f) for f in kept_files(run, whole, not read_by)]
        for rel in files:
            copy_file(os.path.join(report, rel), os.path.join(keep, rel))
            counts["files"] += 1
            counts["bytes"] += os.path.getsize(os.path.join(report, rel))
        drop_others(os.path.join(keep, job), {os.path.relpath(f, job) for f in files[2:]})
        counts["jobs"] += 1
    for name in TOP_FILES[1:] + (os.path.join("bin", "REVISION"),):
        if os.path.isfile(os.path.join(report, name)):
            copy_file(os.path.join(report, name), os.path.join(keep, name))
    merge_jobs_csv(os.path.join(report, "jobs.csv"), os.path.join(keep, "jobs.csv"))
    merge_plans(os.path.join(report, "reproduction.json"), os.path.join(keep, "reproduction.json"))
    print(f"keep_results: {counts['jobs']} finished jobs of {report} kept in {keep} ({counts['files']} files, "
          f"{counts['bytes'] / 2**20:.1f} MiB)", file=sys.stderr)


def restore(keep, report):
    if not os.path.isfile(os.path.join(keep, "reproduction.json")):
        fail(f"{keep} holds no kept reproduction (no reproduction.json); give the KEEP of `keep_results.py save`")
    os.makedirs(report, exist_ok=True)
    restored = 0
    for job in finished_jobs(keep):
        if os.path.isfile(os.path.join(report, job + ".json")):
            continue  # finished here too: REPORT's own stays
        shutil.rmtree(os.path.join(report, job), ignore_errors=True)  # a job in flight here
        src = os.path.join(keep, job)
        if os.path.isdir(src):
            for root, _, files in os.walk(src):
                for name in files:
                    path = os.path.join(root, name)
                    copy_file(path, os.path.join(report, os.path.relpath(path, keep)))
        copy_file(os.path.join(keep, job + ".job.json"), os.path.join(report, job + ".job.json"))
        copy_file(os.path.join(keep, job + ".json"), os.path.join(report, job + ".json"))  # last: the job is done
        restored += 1
    for name in TOP_FILES:
        if not os.path.isfile(os.path.join(report, name)) and os.path.isfile(os.path.join(keep, name)):
            copy_file(os.path.join(keep, name), os.path.join(report, name))
    merge_jobs_csv(os.path.join(keep, "jobs.csv"), os.path.join(report, "jobs.csv"))
    print(f"keep_results: {restored} finished jobs of {keep} restored into {report}", file=sys.stderr)


def merge_plans(src, dest):
    """DEST's plan (reproduction.json) gets SRC's: SRC's stages replace DEST's of the same name, and
    DEST's other stages stay, where they stood among the shared ones. A call with --only plans its
    stages only; what earlier calls kept of the others stays in the plan the report reads."""
    with open(src) as f:
        plan = json.load(f)
    if os.path.isfile(dest):
        with open(dest) as f:
            old = json.load(f)
        mine = {s["name"]: s for s in plan.get("stages", [])}
        theirs = old.get("stages", [])
        a, b, merged = [s["name"] for s in theirs], [s["name"] for s in plan.get("stages", [])], []
        i = j = 0
        while i < len(a) or j < len(b):
            if i < len(a) and a[i] in merged:
                i += 1
            elif j < len(b) and b[j] in merged:
                j += 1
            elif i < len(a) and (j >= len(b) or a[i] not in b):
                merged.append(a[i])
                i += 1
            else:
                merged.append(b[j])
                j += 1
        by_name = {s["name"]: s for s in theirs}
        by_name.update(mine)
        plan["stages"] = [by_name[n] for n in merged]
    os.makedirs(os.path.dirname(dest), exist_ok=True)
    runs.write_text_atomically(dest, json.dumps(plan, indent=2) + "\n")


def merge_jobs_csv(src, dest):
    """DEST gets SRC's lines it lacks, appended in SRC's order (SRC's header first when DEST is new)."""
    if not os.path.isfile(src):
        return
    with open(src) as f:
        lines = f.read().splitlines()
    have = []
    if os.path.isfile(dest):
        with open(dest) as f:
            have = f.read().splitlines()
    seen = set(have)
    merged = have + [line for line in lines if line not in seen]
    runs.write_text_atomically(dest, "\n".join(merged) + "\n")


def main(argv):
    if len(argv) != 3 or argv[0] not in ("save", "restore"):
        sys.exit(__doc__.split("\n\n")[1])
    if argv[0] == "save":
        save(os.path.abspath(argv[1]), os.path.abspath(argv[2]))
    else:
        restore(os.path.abspath(argv[1]), os.path.abspath(argv[2]))


if __name__ == "__main__":
    main(sys.argv[1:])
