#!/usr/bin/env python3
"""Two builds of silo-track side by side, in one run, on every shared foreign clip (batch and
--online) and on silo-render's own body (walk 16_15: normal, thin, heavy, noisy; --landmarks model),
scored by the shared references themselves: ../shared/tools/points20-rms.py --mirror --root-depth
(horizontal / vertical / line of sight px) and swaps.py (leg / arm label changes, share of frames
off the majority).

    python3 bench/before_after.py --before OLD_BUILD [--build NEW_BUILD] [--library LIB] [--work DIR]

OLD_BUILD is the CMake build folder of the other checkout, e.g.
    git worktree add /tmp/main-before c25c350
    cmake -S /tmp/main-before -B /tmp/main-before/build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSILO_BUILD_TESTS=OFF
    cmake --build /tmp/main-before/build --target silo-track
Both track with the same library (the default, built by this checkout) and the same renders.
The shared data is found through $SILO_SHARED_DIR, else ../shared beside the checkout.
Prints a Markdown table.
"""
import argparse
import concurrent.futures
import os
import re
import sys
import tempfile

from bench_common import ROOT, add_tool_arguments, run, tools_and_library

OWN = {"normal": [], "thin": ["--shape", "thin"], "heavy": ["--shape", "heavy"], "noisy": ["--noise", "0.02"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_tool_arguments(ap)
    ap.add_argument("--before", required=True, help="the other build folder (its tools/silo-track)")
    ap.add_argument("--work", default=None, help="keep the tracks here (default: a temporary folder)")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    tools, _ = tools_and_library(a, ["silo-track", "silo-render"])
    bins = {"before": os.path.join(a.before, "tools", "silo-track"), "after": os.path.join(tools, "silo-track")}
    if not os.path.exists(bins["before"]):
        sys.exit("%s not found" % bins["before"])
    shared = os.environ.get("SILO_SHARED_DIR") or os.path.join(os.path.dirname(ROOT), "shared")
    sf = os.path.join(shared, "data", "synth-foreign")
    if not os.path.isdir(sf):
        print("no shared data at %s (set SILO_SHARED_DIR): nothing to measure" % shared)
        return 0
    tmp = tempfile.TemporaryDirectory(prefix="silo-before-after-") if a.work is None else None
    work = a.work or tmp.name
    os.makedirs(work, exist_ok=True)
    rows = []
    for c in sorted(c for c in os.listdir(sf) if os.path.isdir(os.path.join(sf, c))):
        for mode, o in (("batch", []), ("online", ["--online", "--online-out", os.devnull])):
            rows.append((c, mode, os.path.join(sf, c, "mask_*.png"), os.path.join(sf, c, "points20.json"), o))
    for c, o in OWN.items():
        d = os.path.join(work, "own-" + c)
        run([os.path.join(tools, "silo-render"), os.path.join(ROOT, "data/eval/mocap/asf-amc/16/16_15.amc"), "-o", d,
             "--frames", "100", "--size", "480x240", "--quiet"] + o)
        rows.append(("own renderer, " + c, "batch", d, os.path.join(d, "truth.json"), ["--landmarks", "model"]))

    def score(job):
        ver, i = job
        name, mode, inp, truth, opts = rows[i]
        out = os.path.join(work, "%s-%d" % (ver, i))
        run([bins[ver], inp, "-l", a.library, "-o", out, "--quiet", "--no-overlays"] + opts)
        pts = os.path.join(out, "points20.json")
        m = re.search(r"RMS horizontal ([\d.]+) vertical ([\d.]+) line-of-sight ([\d.]+)",
                      run(["python3", os.path.join(shared, "tools", "points20-rms.py"), pts, truth, "--mirror", "--root-depth"]))
        lab = re.findall(r"(\d+) changes, (\d+)%", run(["python3", os.path.join(shared, "tools", "swaps.py"), pts, truth]))
        return "%s / %s / %s; legs %s (%s%%), arms %s (%s%%)" % (m.group(1), m.group(2), m.group(3),
                                                               lab[0][0], lab[0][1], lab[1][0], lab[1][1])

    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        res = list(ex.map(score, [(v, i) for i in range(len(rows)) for v in ("before", "after")]))
    print("| clip | mode | before | after |")
    print("|---|---|---|---|")
    for i, r in enumerate(rows):
        print("| %s | %s | %s | %s |" % (r[0], r[1], res[2 * i], res[2 * i + 1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
