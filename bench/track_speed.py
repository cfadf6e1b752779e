#!/usr/bin/env python3
"""End-to-end tracking speed of silo-track's settings at 320x240 on one core, in one run.

    python3 bench/track_speed.py [--build DIR] [--library LIB] [--repeat N] [--instructions]

Renders the walk kept out of the library (16_15, 100 frames, side view, figure 150 px tall) at
320x240 (the walker stays in view for most frames and leaves at the edge, as on real video) and
tracks the masks with each setting, --repeat times, in turn (so a busy machine slows every
setting alike); prints the best frames/s of each (report.json "tracking_fps": chain, body pass,
smoothing; reading the masks and the exports excluded) and its ratio to the default, and the body
pass's parts (calibration, second pass, frame fit) as shares of the tracking time.  With
--instructions, each setting's instruction count under callgrind too: the same on a busy machine,
so two builds compare to the percent (the ratio there is "the default costs x times this setting").
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

from bench_common import ROOT, add_tool_arguments, run, tools_and_library

SETTINGS = [
    ("default (body pass)", []),
    ("default, no relabelling", ["--no-relabel"]),
    ("default, online", ["--online", "--online-out", os.devnull]),
    ("no body pass, first order (the default before)", ["--no-calibrate", "--no-fit", "--first-order", "--lambda", "1"]),
    ("no body pass, second order, 40 hits", ["--no-calibrate", "--no-fit", "--second-order", "--hits", "40", "--lambda", "0.5", "--lambda2", "0.5"]),
    ("calibration only (no second pass, no frame fit)", ["--no-fit", "--body-hits", "0"]),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_tool_arguments(ap)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--instructions", action="store_true",
                    help="also count each setting's instructions once under valgrind --tool=callgrind (the same count on "
                         "a busy machine; about a minute per setting)")
    a = ap.parse_args()
    tools, lib = tools_and_library(a, ["silo-track", "silo-render"])
    with tempfile.TemporaryDirectory(prefix="silo-speed-") as work:
        masks = os.path.join(work, "walk")
        run([os.path.join(tools, "silo-render"), os.path.join(ROOT, "data/eval/mocap/asf-amc/16/16_15.amc"), "-o", masks,
             "--frames", "100", "--size", "320x240", "--quiet"])
        best = {}
        parts = {}
        for _ in range(a.repeat):
            for name, opts in SETTINGS:
                out = os.path.join(work, "t")
                run([os.path.join(tools, "silo-track"), masks, "-l", a.library, "-o", out, "--quiet", "--no-overlays"] + opts)
                rep = json.load(open(os.path.join(out, "report.json")))
                fps = rep["tracking_fps"]
                if fps > best.get(name, 0):
                    best[name] = fps
                    s = rep["seconds"]
                    core = s["track"] + s["decode"] + s.get("fit", 0) + s["smooth"] + s["refine"]
                    f = rep.get("fit", {})
                    parts[name] = (s["track"] / core, f.get("seconds_calibration", 0) / core, f.get("seconds_second_pass", 0) / core,
                                   f.get("seconds_frames", 0) / core)
        instr = {}
        if a.instructions:
            if not shutil.which("valgrind"):
                print("valgrind not found (Debian: apt-get install valgrind): no instruction counts", file=sys.stderr)
            else:
                for name, opts in SETTINGS:
                    cg = os.path.join(work, "callgrind.out")
                    r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + cg,
                                        os.path.join(tools, "silo-track"), masks, "-l", a.library, "-o", os.path.join(work, "t"),
                                        "--quiet", "--no-overlays"] + opts, capture_output=True, text=True)
                    m = re.search(r"Collected\s*:\s*(\d+)", r.stderr) or re.search(r"refs:\s*([\d,]+)", r.stderr)
                    if m:
                        instr[name] = int(m.group(1).replace(",", ""))
    base = best[SETTINGS[0][0]]
    print("silo-track at 320x240, 100 frames of masks, one core, best of %d (library: %d views)" % (a.repeat, lib["views"]))
    print("%-52s %9s %7s   %s" % ("setting", "frames/s", "ratio", "shares: chain+lookup / calibration / second pass / frame fit"))
    for name, _ in SETTINGS:
        p = parts[name]
        print("%-52s %9.1f %7.2f   %.2f / %.2f / %.2f / %.2f" % (name, best[name], best[name] / base, *p))
    if instr:
        # The whole run (reading the masks and writing the files included): deterministic, so a
        # change's effect shows without the machine's noise.
        print("\ninstructions of the whole run (valgrind --tool=callgrind, once each; reading and exports included)")
        b = instr.get(SETTINGS[0][0])
        for name, _ in SETTINGS:
            if name in instr:
                print("%-52s %12.3f G   ratio to the default %.2f" % (name, instr[name] / 1e9, b / instr[name] if b else 0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
