#!/usr/bin/env python3
"""Tracking bodies that are not the library's (issue 12), as one command.

    python3 bench/track_foreign.py [--build DIR] [--library LIB] [--bodies N] [--jobs J]
                                   [--all-library] [--write docs/tracking-foreign.md]

It runs silo-track in three settings:
  * "before": the documented second-order settings of the synthetic experiment, without the body
    pass (--no-calibrate --no-fit --second-order --hits 40 --lambda 0.5 --lambda2 0.5): what main
    tracked before the body pass existed;
  * "old default": the first-order chain without the body pass (--no-calibrate --no-fit
    --first-order --lambda 1), the default before;
  * "default": silo-track without options (the body pass: calibration, a second pass laid on with
    the performer's body, calibration again, every frame fitted);
and scores the 20 points with silo-eval --mirror --root-depth (the figures of
../shared/tools/points20-rms.py, tested to be the same), raw and --unbiased, on:
  1. every clip of ../shared/data/synth-foreign (an independent renderer: three.js capsules and
     spheres around the performer's own BVH skeleton), also with --refine;
  2. N random bodies of silo-render's generator (--body random:SEED: proportions and girths drawn
     within the anthropometric ranges; capsule parts for odd seeds; girth 0.85-1.15; dilation 0-2 px,
     the mask grown as loose clothes do) on the walk and the dance kept out of the library
     (data/eval: 16_15 and 05_03), side view, 100 frames, figure 150 px tall;
  3. silo-render's own body (normal, thin, heavy, noisy) on the walk: the no-regression check,
     with --landmarks model (the convention of silo-render's truth);
  4. the recovered body against the truth (generator bodies: truth.json's; shared clips: the
     performer's skeleton, silo-mocap body);
  5. the CASIA-B walks (real video): fitted-against-observed IoU per frame, before and after;
  6. with --all-library: a library packed from every shared trial against the default library.
The shared data is found through $SILO_SHARED_DIR, else ../shared beside the checkout.
Needs python3 and ffmpeg (CASIA-B).  Runs --jobs tracks at a time (default 2), so its
frames/s figures are those of a busy machine: speed lives in BENCHMARKS.md.
"""
import argparse
import concurrent.futures
import json
import os
import statistics
import subprocess
import sys
import tempfile

from bench_common import ROOT, add_tool_arguments, run, tools_and_library

SETTINGS = {
    "before": ["--no-calibrate", "--no-fit", "--second-order", "--hits", "40", "--lambda", "0.5", "--lambda2", "0.5"],
    "old default": ["--no-calibrate", "--no-fit", "--first-order", "--lambda", "1"],
    "default": [],
}
CLIPS = ["walk-16_15-normal", "walk-16_15-thin", "walk-16_15-heavy", "walk-16_15-az45", "hop-131_03-az45"]
# The shared clips of other performers and motions (issue 18, 19).  The default library holds subjects 05
# and 09, so their rows are not leave-one-subject-out (marked).
MORE_CLIPS = ["walk-08_02-side", "run-09_03-side", "jump-13_11-az60", "dance-05_20-az30", "basketball-06_05-az45"]
IN_LIBRARY = {"run-09_03-side", "dance-05_20-az30"}
ONLINE = ["--online", "--online-out", os.devnull]
CLIP_SOURCE = {"walk": "data/eval/mocap/asf-amc/16/16_15.amc", "hop": None}  # hop: ../shared BVH, below
PAPER = {"normal": (1.5, 1.0, 1.9), "thin": (1.2, 1.4, 1.9), "heavy": (3.4, 1.2, 3.4), "noisy": (1.1, 0.9, 1.7)}
TARGET_WALK = (2.5, 2.0, 2.5)
LENGTHS = ["trunk", "head_neck", "upper_arm", "lower_arm", "hand", "upper_leg", "lower_leg", "foot",
           "shoulder_width", "hip_width", "torso_top"]
CASIA = ["001-nm-01", "001-bg-01", "001-cl-01", "002-nm-01"]
COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]


def shared_dir():
    env = os.environ.get("SILO_SHARED_DIR")
    return env if env else os.path.join(os.path.dirname(ROOT), "shared")


class Bench:
    def __init__(self, args, tools, work):
        self.a, self.tools, self.work = args, tools, work
        self.pool = concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs)

    def tool(self, name):
        return os.path.join(self.tools, name)

    def track(self, inp, out, opts, library=None):
        if not (self.a.reuse and os.path.exists(os.path.join(out, "report.json"))):
            run([self.tool("silo-track"), inp, "-l", library or self.a.library, "-o", out, "--quiet", "--no-overlays"] + opts)
        return json.load(open(os.path.join(out, "report.json")))

    def score(self, tracked, truth, unbiased=False, labels=None):
        cmd = [self.tool("silo-eval"), tracked, truth, "--mirror", "--root-depth", "--json"] + (["--unbiased"] if unbiased else [])
        e = json.loads(run(cmd))
        m = e["mean_over_points"]
        if labels is not None:
            labels.update(e.get("label_changes", {}))
        return (m["horizontal"], m["vertical"], m["line_of_sight"])

    def tracked(self, inp, truth, name, opts, library=None):
        """(raw, unbiased, report, label changes) of one track."""
        out = os.path.join(self.work, name)
        rep = self.track(inp, out, opts, library)
        pts = os.path.join(out, "points20.json")
        labels = {}
        raw = self.score(pts, truth, labels=labels)
        return raw, self.score(pts, truth, True), rep, labels

    def many(self, jobs):
        return list(self.pool.map(lambda j: self.tracked(*j), jobs))


def fmt(t):
    return "%.2f / %.2f / %.2f" % t


def fmt_labels(lab):
    """Leg and arm label changes (share of frames off the clip's majority labelling), swaps.py's figures."""
    if not lab:
        return "-"
    return "%d (%.0f%%) / %d (%.0f%%)" % (lab["legs"]["changes"], 100 * lab["legs"]["share_off_majority"],
                                          lab["arms"]["changes"], 100 * lab["arms"]["share_off_majority"])


def mean3(rows):
    return tuple(statistics.mean(r[i] for r in rows) for i in range(3))


def body_errors(fitted, truth):
    """Per length: relative error and error in % of K."""
    return {k: ((fitted[k] - truth[k]) / truth[k], 100 * (fitted[k] - truth[k])) for k in LENGTHS if k in fitted and k in truth}


def iou_svg(series, path, title):
    """Per-frame IoU curves: series = [(label, colour, [iou or None per frame])]."""
    w, h, left, bottom, top = 900, 330, 50, 40, 30
    n = max(len(s[2]) for s in series)
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="11">' % (w, h),
           '<rect width="100%" height="100%" fill="white"/>', '<text x="%d" y="18" font-size="13">%s</text>' % (left, title)]
    y0 = h - bottom
    sy = (y0 - top) / 1.0
    sx = (w - left - 160) / max(1, n - 1)
    for v in (0.0, 0.2, 0.4, 0.6, 0.8, 1.0):
        y = y0 - v * sy
        out.append('<line x1="%d" x2="%d" y1="%.1f" y2="%.1f" stroke="%s"/>' % (left, w - 160, y, y, "#999" if v == 0.8 else "#e5e5e5"))
        out.append('<text x="%d" y="%.1f" text-anchor="end">%.1f</text>' % (left - 4, y + 4, v))
    for k, (label, colour, vals) in enumerate(series):
        dash = ' stroke-dasharray="4 3"' if "before" in label else ""
        pts = ["%.1f,%.1f" % (left + i * sx, y0 - v * sy) for i, v in enumerate(vals) if v is not None]
        if pts:
            out.append('<polyline fill="none" stroke="%s" stroke-width="1.4"%s points="%s"/>' % (colour, dash, " ".join(pts)))
        out.append('<line x1="%d" x2="%d" y1="%d" y2="%d" stroke="%s"%s/><text x="%d" y="%d">%s</text>' % (
            w - 150, w - 130, 40 + 14 * k, 40 + 14 * k, colour, dash, w - 125, 44 + 14 * k, label))
    out.append('<text x="%d" y="%d">frame (tracked frames whose silhouette is clear of the image edge)</text>' % (left, h - 8))
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_tool_arguments(ap)
    ap.add_argument("--bodies", type=int, default=20, help="random generator bodies per motion (default 20)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", default=None, help="keep the renders and tracks in this folder (default: a temporary one)")
    ap.add_argument("--reuse", action="store_true", help="with --work: keep tracks already there")
    ap.add_argument("--all-library", action="store_true", help="also pack every shared trial into a library and compare")
    ap.add_argument("--no-refine", action="store_true", help="skip the --refine rows (about 3 minutes)")
    ap.add_argument("--write", default=None, help="write the Markdown here (and its SVG beside it)")
    a = ap.parse_args()
    tools, lib = tools_and_library(a, ["silo-track", "silo-eval", "silo-render", "silo-mocap"])
    shared = shared_dir()
    if not os.path.isdir(os.path.join(shared, "data", "synth-foreign")):
        print("no shared data at %s (set SILO_SHARED_DIR): nothing to measure" % shared)
        return 0
    tmp = None
    if a.work is None:
        tmp = tempfile.TemporaryDirectory(prefix="silo-foreign-")
        a.work = tmp.name
    os.makedirs(a.work, exist_ok=True)
    b = Bench(a, tools, a.work)
    md = []
    sf = os.path.join(shared, "data", "synth-foreign")

    # 1. The shared foreign clips.
    rows = {}
    settings = list(SETTINGS.items()) + [("default, no relabelling", ["--no-relabel"]), ("default online", ONLINE)] + \
        ([] if a.no_refine else [("default + refine", ["--refine"])])
    more_settings = [("default", []), ("default, no relabelling", ["--no-relabel"]), ("default online", ONLINE)]
    all_clips = [(c, settings) for c in CLIPS] + [(c, more_settings) for c in MORE_CLIPS if os.path.isdir(os.path.join(sf, c))]
    jobs = [(os.path.join(sf, c, "mask_*.png"), os.path.join(sf, c, "points20.json"),
             "sf-%s-%s" % (c, s.replace(" ", "_").replace("+", "").replace(",", "")), o) for c, ss in all_clips for s, o in ss]
    res = b.many(jobs)
    k = 0
    for c, ss in all_clips:
        for s, _ in ss:
            rows[(c, s)] = res[k]
            k += 1
    md.append("## 1. The shared foreign-body clips\n")
    md.append("20-point RMS in pixels, horizontal / vertical / line of sight (silo-eval --mirror --root-depth; "
              "`--unbiased` removes each point's mean offset over the clip first).  Labels: left/right label changes of "
              "the legs / the arms through the clip against the truth, and the share of frames off the clip's majority "
              "labelling (silo-eval's figures, those of ../shared/tools/swaps.py; tested equal).  \"no relabelling\": "
              "`--no-relabel` (the chain's own left and right, include/silo/track/limb_labels.hpp); \"online\": "
              "`--online` at the default delay.  Clips marked * are of a subject the default library holds.\n")
    md.append("| clip | setting | raw | unbiased | labels: legs / arms | frames/s | mean IoU |")
    md.append("|---|---|---|---|---|---|---|")
    for c, ss in all_clips:
        for s, _ in ss:
            raw, unb, rep, lab = rows[(c, s)]
            md.append("| %s%s | %s | %s | %s | %s | %.0f | %.3f |" % (c, " *" if c in IN_LIBRARY else "", s, fmt(raw), fmt(unb),
                                                                  fmt_labels(lab), rep["tracking_fps"], rep["mean_iou"]))
    md.append("")
    md.append("Targets (issue 18): 0 leg label changes on every walk, batch and online; arms at most 1 change and at most "
              "10% of frames off the majority; online within 10% of batch on every axis.\n")
    md.append("Targets (issue 12): foreign side walks %.1f / %.1f / %.1f raw, and at or below the paper's Fig. 8 with "
              "--unbiased (normal 1.5 / 1.0 / 1.9, thin 1.2 / 1.4 / 1.9, heavy 3.4 / 1.2 / 3.4); clips at 45 degrees at "
              "most twice those.\n" % TARGET_WALK)

    # 2. Generator bodies on the walk and the dance.
    motions = [("walk 16_15", "data/eval/mocap/asf-amc/16/16_15.amc"), ("dance 05_03", "data/eval/mocap/asf-amc/05/05_03.amc")]
    gen = {}
    body_err = {m: [] for m, _ in motions}
    renders = []
    for m, src in motions:
        for seed in range(1, a.bodies + 1):
            d = os.path.join(a.work, "gen-%s-%d" % (m.split()[0], seed))
            opts = ["--body", "random:%d" % seed, "--parts", "capsule" if seed % 2 else "ellipsoid",
                    "--girth", "%.3f" % (0.85 + 0.3 * ((seed * 7) % 5) / 4.0), "--dilate", str(seed % 3)]
            renders.append((m, seed, d, [b.tool("silo-render"), os.path.join(ROOT, src), "-o", d, "--frames", "100", "--size",
                                         "480x240", "--azimuth", "90", "--figure-height", "150", "--quiet"] + opts))
    list(b.pool.map(lambda r: None if (a.reuse and os.path.exists(os.path.join(r[2], "truth.json"))) else run(r[3]), renders))
    jobs = []
    for m, seed, d, _ in renders:
        for s in ("before", "default"):
            jobs.append((d, os.path.join(d, "truth.json"), "gt-%s-%d-%s" % (m.split()[0], seed, s), SETTINGS[s]))
    res = b.many(jobs)
    for (m, seed, d, _), i in zip(renders, range(0, len(res), 2)):
        gen.setdefault((m, "before"), []).append(res[i])
        gen.setdefault((m, "default"), []).append(res[i + 1])
        truth_body = json.load(open(os.path.join(d, "truth.json")))["body"]
        body_err[m].append(body_errors(res[i + 1][2]["body"], truth_body))
    md.append("## 2. %d random bodies of the generator, on the walk and the dance kept out of the library\n" % a.bodies)
    md.append("`silo-render --body random:SEED` (every length, width and girth drawn within the anthropometric ranges, "
              "+-2 spreads; the joint conventions at their means), capsule parts for odd seeds, girth 0.85-1.15, the mask "
              "dilated by 0-2 px; side view, 100 frames, figure 150 px tall.  Mean over the bodies (worst body in brackets).\n")
    md.append("| motion | setting | raw | unbiased | worst raw horizontal |")
    md.append("|---|---|---|---|---|")
    for m, _ in motions:
        for s in ("before", "default"):
            r = gen[(m, s)]
            md.append("| %s | %s | %s | %s | %.2f |" % (m, s, fmt(mean3([x[0] for x in r])), fmt(mean3([x[1] for x in r])),
                                                    max(x[0][0] for x in r)))
    md.append("")

    # 3. silo-render's own body (no regressions).
    own = os.path.join(a.work, "own")
    conds = {"normal": [], "thin": ["--shape", "thin"], "heavy": ["--shape", "heavy"], "noisy": ["--noise", "0.02"]}
    for c, o in conds.items():
        d = os.path.join(own, c)
        if not (a.reuse and os.path.exists(os.path.join(d, "truth.json"))):
            run([b.tool("silo-render"), os.path.join(ROOT, "data/eval/mocap/asf-amc/16/16_15.amc"), "-o", d, "--frames", "100",
                 "--size", "480x240", "--quiet"] + o)
    md.append("## 3. silo-render's own body (the no-regression check)\n")
    md.append("Walk 16_15, side view (the synthetic experiment of docs/tracking-synthetic.md).  Here in silo-eval's "
              "*overall* figures without options, the metric of the issue's no-regression target (3.09 / 2.54 / 4.18), "
              "and the default with `--landmarks model` (silo-render's truth puts the joints where the standard figure "
              "has them; the default's capture convention differs by design, shown too).\n")
    md.append("| condition | before | default, --landmarks model | default | paper |")
    md.append("|---|---|---|---|---|")
    own_jobs = []
    for c in conds:
        d = os.path.join(own, c)
        for s, o in (("before", SETTINGS["before"]), ("model", ["--landmarks", "model"]), ("default", [])):
            own_jobs.append((c, s, d, os.path.join(a.work, "own-%s-%s" % (c, s)), o))
    list(b.pool.map(lambda j: b.track(j[2], j[3], j[4]), own_jobs))
    for c in conds:
        cells = []
        for s in ("before", "model", "default"):
            out = os.path.join(a.work, "own-%s-%s" % (c, s))
            o = json.loads(run([b.tool("silo-eval"), os.path.join(out, "points20.json"), os.path.join(own, c, "truth.json"), "--json"]))["overall"]
            cells.append(fmt((o["horizontal"], o["vertical"], o["line_of_sight"])))
        md.append("| %s | %s | %s | %s | %s |" % (c, cells[0], cells[1], cells[2], fmt(PAPER[c])))
    md.append("")

    # 4. The recovered body.
    md.append("## 4. The recovered body against the truth\n")
    md.append("Stature-relative lengths (fractions of the kinematic height K: legs + trunk + head and neck).  For the "
              "generator bodies: the mean absolute error over the bodies, relative to the true length and in percent "
              "of K.  Target (issue 12): within 3% of the truth.\n")
    md.append("| length | walk: relative | walk: % of K | dance: relative | dance: % of K |")
    md.append("|---|---|---|---|---|")
    for k in LENGTHS:
        cells = []
        for m, _ in motions:
            e = [x[k] for x in body_err[m] if k in x]
            cells += ["%.1f%%" % (100 * statistics.mean(abs(v[0]) for v in e)), "%.2f" % statistics.mean(abs(v[1]) for v in e)]
        md.append("| %s | %s |" % (k, " | ".join(cells)))
    md.append("")
    truth_bodies = {"walk": json.loads(run([b.tool("silo-mocap"), "body", os.path.join(ROOT, CLIP_SOURCE["walk"])])),
                    "hop": json.loads(run([b.tool("silo-mocap"), "body", os.path.join(shared, "data/mocap/bvh/cgspeed-max/131_03.bvh")]))}
    md.append("The shared clips' performers (truth: `silo-mocap body` of the clip's source skeleton; the independent "
              "renderer's own surface around it is unknown, so only the lengths compare):\n")
    md.append("| clip | " + " | ".join(LENGTHS) + " |")
    md.append("|---|" + "---|" * len(LENGTHS))
    for c in CLIPS:
        fitted = rows[(c, "default")][2]["body"]
        t = truth_bodies["hop" if c.startswith("hop") else "walk"]
        md.append("| %s | %s |" % (c, " | ".join("%+.0f%%" % (100 * (fitted[k] - t[k]) / t[k]) for k in LENGTHS)))
    md.append("")

    # 5. CASIA-B.
    casia = os.path.join(shared, "data", "video", "casia-b")
    if os.path.isdir(casia):
        md.append("## 5. Real walks: CASIA-B, fitted against observed silhouette\n")
        md.append("`silo-track CLIP.avi --background plate:001-bkgrd-090.avi` (segmented in the same run).  IoU of the "
                  "fitted silhouette with the observed mask, over the tracked frames clear of the image edge.  Target: "
                  ">= 0.80 on >= 90% of them.\n")
        md.append("| clip | setting | clear frames | mean IoU | frames >= 0.80 |")
        md.append("|---|---|---|---|---|")
        casia_settings = {"old default": SETTINGS["old default"], "default": [],
                          "default, --no-stride-labels": ["--no-stride-labels"]}
        jobs = [(c, s, os.path.join(casia, c + "-090.avi"),
                 os.path.join(a.work, "casia-%s-%s" % (c, s.replace(" ", "_").replace(",", "").replace("-", ""))),
                 o + ["--background", "plate:" + os.path.join(casia, "001-bkgrd-090.avi")]) for c in CASIA
                for s, o in casia_settings.items()]
        reps = list(b.pool.map(lambda j: b.track(j[2], j[3], j[4]), jobs))
        series = []
        for (c, s, _, _, _), rep in zip(jobs, reps):
            clear = [f for f in rep["per_frame"] if f["status"] == "ok" and not f["at_border"]]
            ious = [f["iou"] for f in clear]
            md.append("| %s | %s | %d | %.3f | %.0f%% |" % (c, s, len(ious), statistics.mean(ious) if ious else 0,
                                                           100 * sum(1 for v in ious if v >= 0.8) / max(1, len(ious))))
            if s in ("old default", "default"):  # the plot: before and after
                series.append(("%s %s" % (c, "before" if s != "default" else "after"), COLOURS[CASIA.index(c)],
                               [f["iou"] if (f["status"] == "ok" and not f["at_border"]) else None for f in rep["per_frame"]]))
        md.append("")
        if a.write:
            svg = os.path.splitext(a.write)[0] + "-casia-iou.svg"
            iou_svg(series, svg, "CASIA-B: fitted vs observed IoU per frame (dashed: before, solid: the default)")
            md.append("![per-frame IoU](%s)\n" % os.path.basename(svg))

    # 6. A library of every shared trial.
    if a.all_library:
        biglib = os.path.join(a.work, "all-trials.silo")
        if not (a.reuse and os.path.exists(biglib)):
            run([b.tool("silo-pack"), os.path.join(shared, "data", "mocap"), os.path.join(ROOT, "data", "mocap"), "-o", biglib, "--quiet"])
        info = json.loads(run([b.tool("silo-pack"), "--inspect", biglib]))
        jobs = [(os.path.join(sf, c, "mask_*.png"), os.path.join(sf, c, "points20.json"), "big-%s" % c, [], biglib) for c in CLIPS]
        big = b.many(jobs)
        md.append("## 6. A library of every shared trial against the default library\n")
        md.append("All %d poses (%d views) of the shared and bundled trials, which include 16_15 itself, against the "
                  "default library (%d poses); default settings, raw.  Target: no worse.\n" % (info["poses"], info["views"], lib["poses"]))
        md.append("| clip | default library | all trials |")
        md.append("|---|---|---|")
        for c, r in zip(CLIPS, big):
            md.append("| %s | %s | %s |" % (c, fmt(rows[(c, "default")][0]), fmt(r[0])))
        md.append("")

    head = ["# Tracking bodies that are not the library's\n",
            "Made by `python3 bench/track_foreign.py%s --write docs/tracking-foreign.md`; every figure below is from that one "
            "run%s.  Library: the default (`silo-pack data/mocap`: %d poses, %d views, standard body).\n" %
            (" --all-library" if a.all_library else "",
             " (with `--reuse`: tracks already in the `--work` folder were kept from an earlier run of the same command)" if a.reuse else "",
             lib["poses"], lib["views"])]
    text = "\n".join(head + md) + "\n"
    if a.write:
        with open(a.write, "w") as f:
            f.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
