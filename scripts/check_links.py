#!/usr/bin/python3
"""Checks the relative links of the README, the manual and the kept results' READMEs: each names a file of the repository,
and a `#anchor` names a heading of that file (GitHub's slug: lower case, punctuation dropped,
spaces as hyphens). Links out (http, mailto) are not followed.

    usage: scripts/check_links.py [ROOT]      (ROOT: the repository, default the script's parent)

Prints each broken link as FILE:LINE: TARGET (why) and exits 1 when there is one.
"""
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from runs import heading_anchor  # noqa: E402

LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^\s*(```|~~~)")


def anchors(path):
    """The anchors of a Markdown file's headings, with GitHub's -1, -2 for repeated ones."""
    seen, out, fenced = {}, set(), False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if FENCE.match(line):
                fenced = not fenced
            elif not fenced and line.startswith("#"):
                base = heading_anchor(line.lstrip("#"))
                n = seen.get(base, 0)
                seen[base] = n + 1
                out.add(base if n == 0 else f"{base}-{n}")
    return out


def pages(root):
    yield os.path.join(root, "README.md")
    results = os.path.join(root, "results")  # the kept results' READMEs (scripts/keep_results.py)
    for name in sorted(os.listdir(results)) if os.path.isdir(results) else []:
        if os.path.isfile(os.path.join(results, name, "README.md")):
            yield os.path.join(results, name, "README.md")
    for folder, dirs, files in os.walk(os.path.join(root, "docs")):
        dirs.sort()
        for name in sorted(files):
            if name.endswith(".md"):
                yield os.path.join(folder, name)


def broken_links(root):
    cache, out = {}, []
    for page in pages(root):
        fenced = False
        with open(page, encoding="utf-8") as f:
            lines = f.readlines()
        for number, line in enumerate(lines, 1):
            if FENCE.match(line):
                fenced = not fenced
                continue
            if fenced:
                continue
            for target in LINK.findall(re.sub(r"`[^`]*`", "", line)):
                if re.match(r"^[a-z]+:", target):
                    continue
                path, _, anchor = target.partition("#")
                file = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
                where = f"{os.path.relpath(page, root)}:{number}: {target}"
                if not os.path.exists(file):
                    out.append(f"{where} (no such file)")
                elif anchor and file.endswith(".md"):
                    if file not in cache:
                        cache[file] = anchors(file)
                    if anchor not in cache[file]:
                        out.append(f"{where} (no heading with this anchor in {os.path.relpath(file, root)})")
    return out


def main(argv):
    root = argv[1] if len(argv) > 1 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    bad = broken_links(root)
    for b in bad:
        print(b)
    if bad:
        print(f"check_links: {len(bad)} broken link(s)", file=sys.stderr)
        return 1
    print("check_links: every relative link of README.md and docs/ resolves", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
