#!/usr/bin/env python3
"""Where a build's time went, from ninja's own log (BUILD/.ninja_log): the time of each build step (its last run),
summed by kind and folder, and the slowest steps. After a clean build with -jN on N cores and nothing beside it,
a step's wall time is close to its CPU time.

    python3 scripts/build_profile.py [BUILD_DIR] [--top N]
"""
import argparse
import collections
import os
import sys


def kind_of(output):
    if output.endswith(".o"):
        top = output.split("/")[0]
        if top == "tests":
            return "compile: tests/" + output.split("/")[1]
        return "compile: " + top + "/"
    if output.endswith(".a"):
        return "archive (.a)"
    if output.endswith((".cxx", ".h", ".hpp")):
        return "generate (fastddsgen)"
    if output.endswith((".gch", ".pch")):
        return "precompiled header"
    if "/" in output and not os.path.splitext(output)[1]:
        return "link: " + output.split("/")[0] + "/"
    return "other"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("build_dir", nargs="?", default="build")
    ap.add_argument("--top", type=int, default=20, help="how many of the slowest steps to list (default 20)")
    a = ap.parse_args()
    path = os.path.join(a.build_dir, ".ninja_log")
    try:
        lines = open(path).read().splitlines()
    except OSError as e:
        sys.exit(f"build_profile: {path}: {e.strerror}")
    if not lines or not lines[0].startswith("# ninja log v"):
        sys.exit(f"build_profile: {path}: expected a ninja log (first line '# ninja log v5'), got {lines[:1]}")
    last = {}
    for n, line in enumerate(lines[1:], start=2):
        fields = line.split("\t")
        if len(fields) != 5:
            sys.exit(f"build_profile: {path}:{n}: expected 5 tab-separated fields, got {len(fields)}")
        start, end, _, output, _ = fields
        last[output] = (int(end) - int(start)) / 1000.0  # a step built again replaces its earlier time
    total = sum(last.values())
    by_kind = collections.Counter()
    count = collections.Counter()
    for output, seconds in last.items():
        by_kind[kind_of(output)] += seconds
        count[kind_of(output)] += 1
    print(f"{path}: {len(last)} steps, {total:.1f} s in all")
    print(f"{'seconds':>9} {'share':>6} {'steps':>6}  kind")
    for kind, seconds in by_kind.most_common():
        print(f"{seconds:9.1f} {100 * seconds / total:5.1f}% {count[kind]:6d}  {kind}")
    print(f"\nthe {a.top} slowest steps:")
    for output, seconds in sorted(last.items(), key=lambda x: -x[1])[:a.top]:
        print(f"{seconds:9.1f}  {output}")


if __name__ == "__main__":
    main()
