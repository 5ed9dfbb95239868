#!/usr/bin/env python3
"""Tables of an imitation experiment (scripts/imitation_results.sh): for each embodiment the
fraction of demonstrations whose sub-goal sequence was read exactly (against the plan the expert
carried out), the fraction reproduced from a new start (the reproduction's final "on top"
relations, by the annotator, equal the demonstration's, by its annotator), per command, and the
VLM's per-caption precision and recall on the demonstration frames against the annotator's truth.
With RANGE (FIRST:END) only demonstrations FIRST .. END-1 count. Every embodiment with readings
under OUT/read/LABEL/ is reported (hand, tool, gripper). Writes OUT/report_LABEL[_FIRST-END].md
and .json and prints the markdown.
usage: imitation_report.py OUT LABEL [RANGE]"""
import glob
import json
import os
import sys

out, label = sys.argv[1], sys.argv[2]
first, end = (int(v) for v in sys.argv[3].split(":")) if len(sys.argv) > 3 else (0, 1 << 30)
suffix = f"_{first}-{end}" if len(sys.argv) > 3 else ""
report = {"label": label, "range": [first, end] if suffix else None}
ORDER = ("hand", "tool", "gripper")
present = [e for e in ORDER if os.path.isdir(os.path.join(out, "read", label, e))]
md = [f"## Imitation: {label}\n"]
summary = ["| embodiment | demos | expert solved | read exactly | reproduced (annotator) | reproduced (CLI: VLM's last frame) | refused |",
           "| --- | --- | --- | --- | --- | --- | --- |"]
per_caption_md = []
per_command = {}
for emb in present:
    demos = sorted(glob.glob(os.path.join(out, "demos", emb, "demo*.json")))
    demos = [d for d in demos if first <= int(os.path.basename(d)[4:-5]) < end]
    rows = []
    tp = fp = fn = None
    captions = None
    for d in demos:
        r = os.path.join(out, "read", label, emb, os.path.basename(d))
        if not os.path.exists(r):
            continue
        demo, read = json.load(open(d)), json.load(open(r))
        captions = demo["captions"]
        if tp is None:
            tp, fp, fn = [0] * len(captions), [0] * len(captions), [0] * len(captions)
        row = {"demo": os.path.basename(d), "command": demo["command"], "solved": demo["solved"],
               "error": read.get("error")}
        if "error" in read:
            row.update(read_exactly=False, reproduced=False, matched=False, sequence=None)
        else:
            rep = read["reproductions"][0]
            row.update(read_exactly=read["sequence"] == demo["plan"], sequence=read["sequence"],
                       reproduced=sorted(rep["final_on_top"]) == sorted(demo["final_on_top"]),
                       matched=bool(rep["matches"]))
            gamma = read["gamma"]
            scores, truth = read["frame_scores"], demo["truth"]
            if len(scores) != len(truth):
                print(f"{r}: {len(scores)} frames read, {len(truth)} written", file=sys.stderr)
            for s, t in zip(scores, truth):
                for c in range(len(captions)):
                    p, y = s[c] > gamma, c in t
                    tp[c] += p and y
                    fp[c] += p and not y
                    fn[c] += (not p) and y
        rows.append(row)
        pc = per_command.setdefault(demo["command"], {}).setdefault(emb, [0, 0, 0])
        pc[0] += 1
        pc[1] += row["read_exactly"]
        pc[2] += row["reproduced"]
    n = len(rows)
    if n == 0:
        continue
    frac = lambda key: sum(r[key] for r in rows) / n
    refused = sum(r["error"] is not None for r in rows)
    summary.append(f"| {emb} | {n} | {frac('solved'):.2f} | {frac('read_exactly'):.2f} | {frac('reproduced'):.2f} | "
                   f"{frac('matched'):.2f} | {refused} |")
    prec = {}
    if captions:
        per_caption_md.append(f"\nPer caption on the {emb} demonstrations' frames (VLM cosine > gamma against the annotator):\n")
        per_caption_md.append("| caption | precision | recall | true frames |")
        per_caption_md.append("| --- | --- | --- | --- |")
        for c, name in enumerate(captions):
            p = tp[c] / (tp[c] + fp[c]) if tp[c] + fp[c] else float("nan")
            rc = tp[c] / (tp[c] + fn[c]) if tp[c] + fn[c] else float("nan")
            prec[name] = {"precision": p, "recall": rc, "true_frames": tp[c] + fn[c]}
            per_caption_md.append(f"| {name} | {p:.2f} | {rc:.2f} | {tp[c] + fn[c]} |")
        P, R = sum(tp) / max(1, sum(tp) + sum(fp)), sum(tp) / max(1, sum(tp) + sum(fn))
        per_caption_md.append(f"| pooled | {P:.3f} | {R:.3f} | {sum(tp) + sum(fn)} |")
    wrong = [r for r in rows if not r["read_exactly"]]
    report[emb] = {"demos": n, "solved": frac("solved"), "read_exactly": frac("read_exactly"),
                   "reproduced": frac("reproduced"), "matched": frac("matched"), "refused": refused,
                   "per_caption": prec, "misread": wrong}
md += summary
md.append("\nPer command (read exactly / reproduced, of demos):\n")
md.append("| command | " + " | ".join(present) + " |")
md.append("| --- |" + " --- |" * len(present))
for cmd, e in sorted(per_command.items()):
    cell = lambda v: f"{v[1]}/{v[0]} / {v[2]}/{v[0]}" if v else "-"
    md.append(f"| {cmd} | " + " | ".join(cell(e.get(emb)) for emb in present) + " |")
md += per_caption_md
text = "\n".join(md) + "\n"
open(os.path.join(out, f"report_{label}{suffix}.md"), "w").write(text)
json.dump(report, open(os.path.join(out, f"report_{label}{suffix}.json"), "w"), indent=1)
print(text)
