#!/usr/bin/env python3
"""MediaPipe Pose (BlazePose, full and lite) as a bench peer of silo-track on the CASIA-B walks.

    python3 bench/mediapipe_peer.py [--build DIR | --tools DIR] [--library LIB] [--data DIR]
                                    [--clips 001-nm-01,...] [--work DIR] [--write docs/mediapipe-peer.md]
                                    [--silo-args "OPTIONS"] [--reuse-landmarks]

(--work DIR --reuse-landmarks: MediaPipe's landmarks of an earlier run in DIR are taken again, so
a silo-track setting given by --silo-args compares against the same peer in a few minutes.)

For each CASIA-B clip of the shared data (001-nm-01, 001-bg-01, 001-cl-01,
002-nm-01, view 090) it runs

    silo-track CLIP.avi -l LIB -o OUT --background plate:001-bkgrd-090.avi --no-overlays

(the default settings, as bench/casia_eval.py) and, on the same frames
(decoded by ffmpeg into a temporary folder, removed afterwards), MediaPipe
Pose with the full (modelComplexity 1) and the lite (modelComplexity 0) model
through bench/mediapipe/run.mjs (headless Chromium, software WebGL).  It then
compares silo's 2-D joints (points20.json: x, y in image pixels) with
MediaPipe's landmarks (BlazePose 23/24 hips, 25/26 knees, 27/28 ankles,
11/12 shoulders, 13/14 elbows, 15/16 wrists), counting only the frames where
silo and both MediaPipe models have a pose:

* per joint: the median and RMS distance as they come, and with the joint's
  fixed offset in the clip (its mean difference) removed; the same figures
  for MediaPipe full against lite, the peer's own spread (its noise floor);
* arm phase: the swing of the near arm (wrist minus shoulder along the walking
  direction; near = the shoulder nearer the camera by each tracker's own
  depth), the share of frames where silo's and MediaPipe's have the same sign,
  and their correlation;
* leg labels: how often the assignment of silo's legs to MediaPipe's
  (left-left or left-right, decided on knees and ankles in frames where the
  legs are apart) changes, and MediaPipe's own one-frame flips;
* frames/s of each.

Left and right are the performer's own in both (silo: points_of_interest.hpp;
BlazePose: the person's left with selfieMode off); the script checks this
on the data (the side each tracker puts nearer the camera against the
walking direction) and reports it.

MediaPipe is optional: without node, Chromium (/usr/bin/chromium, Debian's
chromium package) or the npm packages (npm install in bench/mediapipe) the
script says so and exits 0, as it does without the shared data or ffmpeg.
The shared data is found through $SILO_SHARED_DIR, else ../shared beside the
checkout.  The library defaults to the quick start's (built if missing).
MediaPipe is a peer, not the truth: CASIA-B has no ground truth.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

from bench_common import ROOT, add_tool_arguments, run

CLIPS = [("001-nm-01", "subject 001, normal walk"), ("001-bg-01", "subject 001, carrying a bag"),
         ("001-cl-01", "subject 001, in a coat"), ("002-nm-01", "subject 002, normal walk")]
PLATE = "001-bkgrd-090.avi"
MP_DIR = os.path.join(ROOT, "bench", "mediapipe")
CHROMIUM = "/usr/bin/chromium"
# (joint, silo points20 names, BlazePose landmark indices) for the left and the right side
JOINTS = [("hip", ("l_hip", "r_hip"), (23, 24)), ("knee", ("l_knee", "r_knee"), (25, 26)),
          ("ankle", ("l_ankle", "r_ankle"), (27, 28)), ("shoulder", ("l_shoulder", "r_shoulder"), (11, 12)),
          ("elbow", ("l_elbow", "r_elbow"), (13, 14)), ("wrist", ("l_wrist", "r_wrist"), (15, 16))]
LEG_JOINTS = ("knee", "ankle")
APART_PX = 10.0  # legs decide a label only when both trackers' ankles (or knees) are this far apart


def shared_dir():
    env = os.environ.get("SILO_SHARED_DIR")
    return env if env else os.path.join(os.path.dirname(ROOT), "shared")


def skip(msg):
    print("mediapipe_peer: %s: skipping" % msg)
    return 0


# --- statistics --------------------------------------------------------------------------------------------

def median(v):
    s = sorted(v)
    n = len(s)
    if not n:
        return float("nan")
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def rms(v):
    return math.sqrt(sum(x * x for x in v) / len(v)) if v else float("nan")


def corr(a, b):
    n = len(a)
    if n < 3:
        return float("nan")
    ma, mb = sum(a) / n, sum(b) / n
    sab = sum((x - ma) * (y - mb) for x, y in zip(a, b))
    saa = sum((x - ma) ** 2 for x in a)
    sbb = sum((y - mb) ** 2 for y in b)
    return sab / math.sqrt(saa * sbb) if saa > 0 and sbb > 0 else float("nan")


def dist(p, q):
    return math.hypot(p[0] - q[0], p[1] - q[1])


def agreement(a, b):
    """Distances between two 2-D series, raw and with the fixed offset (mean of a - b) removed."""
    n = len(a)
    ox = sum(p[0] - q[0] for p, q in zip(a, b)) / n
    oy = sum(p[1] - q[1] for p, q in zip(a, b)) / n
    raw = [dist(p, q) for p, q in zip(a, b)]
    fixed = [math.hypot(p[0] - q[0] - ox, p[1] - q[1] - oy) for p, q in zip(a, b)]
    return {"median": median(raw), "rms": rms(raw), "median_fixed": median(fixed), "rms_fixed": rms(fixed),
            "offset": [ox, oy], "raw": raw, "fixed": fixed}


# --- the trackers' poses, as {joint: (left xy, right xy)} plus depths ----------------------------------------

def silo_poses(points, report):
    names = points["names"]
    idx = {n: names.index(n) for j in JOINTS for n in j[1]}
    head = names.index("head")
    out, heads = {}, {}
    for fr, pf in zip(points["frames"], report["per_frame"]):
        if pf["status"] != "ok":
            continue
        p = fr["points"]
        out[pf["index"]] = {j: tuple(p[idx[n]] for n in sides) for j, sides, _ in JOINTS}
        heads[pf["index"]] = p[head][1]
    return out, heads


def mp_poses(model):
    out = {}
    for i, fr in enumerate(model["frames"]):
        lm = fr["landmarks"]
        if lm:
            out[i] = {j: tuple(lm[k] for k in ids) for j, _, ids in JOINTS}
    return out


def near_side(pose):
    """0 (left) or 1 (right): the side whose shoulder is nearer the camera by the tracker's own depth
    (silo: depth, + away; MediaPipe: z, smaller nearer: both the third coordinate)."""
    s = pose["shoulder"]
    return 0 if s[0][2] < s[1][2] else 1


def near_hip(pose):
    h = pose["hip"]
    return 0 if h[0][2] < h[1][2] else 1


def leg_cost(a, b, crossed):
    c = 0.0
    for j in LEG_JOINTS:
        l, r = a[j]
        bl, br = b[j]
        c += dist(l, br) + dist(r, bl) if crossed else dist(l, bl) + dist(r, br)
    return c


def legs_apart(pose):
    return max(dist(pose[j][0], pose[j][1]) for j in LEG_JOINTS) >= APART_PX


def leg_assignment(a, b, frames):
    """Per frame (where both have their legs apart): False = left with left, True = crossed."""
    out = []
    for f in frames:
        if legs_apart(a[f]) and legs_apart(b[f]):
            out.append((f, leg_cost(a[f], b[f], True) < leg_cost(a[f], b[f], False)))
    return out


def changes(assign):
    return sum(1 for x, y in zip(assign, assign[1:]) if x[1] != y[1])


def one_frame_flips(poses, frames):
    """Frames whose legs fit both neighbouring frames (of those in `frames`, consecutive in the video)
    better with left and right exchanged: a label that flips for one frame and back."""
    fs = set(frames)
    n = 0
    for f in frames:
        if f - 1 in fs and f + 1 in fs and legs_apart(poses[f]):
            if all(leg_cost(poses[f], poses[g], True) < leg_cost(poses[f], poses[g], False) for g in (f - 1, f + 1)):
                n += 1
    return n


GROUPS = (("legs", ("hip", "knee", "ankle")), ("arms", ("shoulder", "elbow", "wrist")))


def crossed_groups(a, b, frames):
    """Per frame and limb group: True where b's left and right fit a's better exchanged."""
    out = {}
    for f in frames:
        out[f] = {}
        for g, js in GROUPS:
            same = sum(dist(a[f][j][s], b[f][j][s]) for j in js for s in (0, 1))
            cross = sum(dist(a[f][j][s], b[f][j][1 - s]) for j in js for s in (0, 1))
            out[f][g] = cross < same
    return out


def pair_stats(a, b, frames, matched):
    """Per joint and side, a against b over frames, as labelled or with the sides matched per frame and
    limb group; and the same pooled over left and right."""
    cross = crossed_groups(a, b, frames) if matched else None
    group_of = {j: g for g, js in GROUPS for j in js}
    joints, pooled = {}, {}
    for j, names, ids in JOINTS:
        raw, fixed = [], []
        for side in (0, 1):
            sa = [a[f][j][side] for f in frames]
            sb = [b[f][j][1 - side if matched and cross[f][group_of[j]] else side] for f in frames]
            st = agreement(sa, sb)
            st["mp"] = ids[side]
            joints[names[side]] = st
            raw += st["raw"]
            fixed += st["fixed"]
        pooled[j] = {"median": median(raw), "rms": rms(raw), "median_fixed": median(fixed), "rms_fixed": rms(fixed)}
    crossed = {g: sum(1 for f in frames if cross[f][g]) / len(frames) for g, _ in GROUPS} if matched else None
    return {"joints": joints, "pooled": pooled, "crossed": crossed}


def compare(silo, full, lite, heads):
    frames = sorted(set(silo) & set(full) & set(lite))
    res = {"frames": len(frames)}
    if len(frames) < 3:
        return res
    res["height_px"] = median([max(p[1] for p in silo[f]["ankle"]) - heads[f] for f in frames])
    res["silo_full"] = {"labelled": pair_stats(silo, full, frames, False), "matched": pair_stats(silo, full, frames, True)}
    res["full_lite"] = {"labelled": pair_stats(full, lite, frames, False), "matched": pair_stats(full, lite, frames, True)}
    res["silo_lite"] = {"matched": pair_stats(silo, lite, frames, True)}

    # walking direction: the MediaPipe hips' midpoint from the first to the last common frame
    mid = lambda p: 0.5 * (p["hip"][0][0] + p["hip"][1][0])
    direction = 1.0 if mid(full[frames[-1]]) > mid(full[frames[0]]) else -1.0
    res["direction"] = "right" if direction > 0 else "left"
    # walking left (image -x), the performer's own left side faces the camera; walking right, the right side
    expect = 0 if direction < 0 else 1
    res["near_expected"] = {name: {"shoulder": sum(near_side(p[f]) == expect for f in frames) / len(frames),
                                   "hip": sum(near_hip(p[f]) == expect for f in frames) / len(frames)}
                            for name, p in (("silo", silo), ("full", full), ("lite", lite))}

    # arm phase: the near arm's swing, wrist minus shoulder along the walking direction
    def swing(p):
        k = near_side(p)
        return direction * (p["wrist"][k][0] - p["shoulder"][k][0])
    arms = {}
    for name, other in (("silo_full", (silo, full)), ("silo_lite", (silo, lite)), ("full_lite", (full, lite))):
        a = [swing(other[0][f]) for f in frames]
        b = [swing(other[1][f]) for f in frames]
        same = sum(1 for x, y in zip(a, b) if (x > 0) == (y > 0))
        arms[name] = {"same_sign": same / len(frames), "corr": corr(a, b)}
    res["arms"] = arms

    # each tracker's own gait: the near arm against the near leg (ankle minus hip along the walking
    # direction, the side whose hip is nearer); in a normal walk they swing in counter-phase (negative)
    def leg_swing(p):
        k = near_hip(p)
        return direction * (p["ankle"][k][0] - p["hip"][k][0])
    res["arm_leg"] = {name: corr([swing(p[f]) for f in frames], [leg_swing(p[f]) for f in frames])
                      for name, p in (("silo", silo), ("full", full), ("lite", lite))}

    # leg labels
    legs = {}
    for name, (a, b) in (("silo_full", (silo, full)), ("silo_lite", (silo, lite)), ("full_lite", (full, lite))):
        asg = leg_assignment(a, b, frames)
        legs[name] = {"decided": len(asg), "changes": changes(asg),
                      "crossed": sum(1 for _, c in asg if c) / len(asg) if asg else float("nan")}
    res["legs"] = legs
    res["one_frame_flips"] = {name: one_frame_flips(p, frames) for name, p in (("silo", silo), ("full", full),
                                                                               ("lite", lite))}
    return res


# --- running the trackers ------------------------------------------------------------------------------------

def mediapipe_missing():
    """Why the MediaPipe peer cannot run here, or None."""
    if not shutil.which("node"):
        return "no node (Debian: apt-get install nodejs npm)"
    if not os.path.exists(CHROMIUM):
        return "no Chromium at %s (Debian: apt-get install chromium)" % CHROMIUM
    for pkg in ("@mediapipe/pose", "playwright-core"):
        if not os.path.exists(os.path.join(MP_DIR, "node_modules", pkg, "package.json")):
            return "npm package %s is not installed (cd bench/mediapipe && npm install)" % pkg
    return None


def git_describe():
    r = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], stdout=subprocess.PIPE,
                       stderr=subprocess.DEVNULL, text=True)
    return r.stdout.strip() if r.returncode == 0 else "unknown"


def f1(x):
    return "n/a" if x != x else "%.1f" % x


def f2(x):
    return "n/a" if x != x else "%.2f" % x


def pct(x):
    return "n/a" if x != x else "%.0f%%" % (100 * x)


def write_doc(path, rows, meta):
    L = []
    w = L.append
    w("# MediaPipe Pose as a peer of silo-track on real walks (CASIA-B)")
    w("")
    w("Made by `%s` (%s); every number below is from that one run.  The script finds the shared data through "
      "`$SILO_SHARED_DIR` (else `../shared` beside the checkout) and skips with a message when it, ffmpeg, "
      "node, Chromium or the npm packages are missing." % (meta["command"], meta["date"]))
    w("")
    w("**MediaPipe is not the truth.**  CASIA-B has no ground truth; MediaPipe Pose (BlazePose) is a learned "
      "2-D/3-D keypoint detector that sees the video's colours, where silo sees only the silhouette.  Where they "
      "agree, both may be wrong in the same way; where they differ, either may be.  The spread between "
      "MediaPipe's own full and lite models is given beside each figure as the peer's noise floor: a difference "
      "from silo no larger than that is within what MediaPipe itself cannot settle.")
    w("")
    w("## What was run")
    w("")
    w("- **Input:** the four CASIA-B clips of the shared data, view 090 (side view, 320×240, 25 frames/s), "
      "decoded by ffmpeg into PNG frames in a temporary folder (removed afterwards; no frame or image of CASIA-B "
      "is in this repository: research use only).")
    w("- **silo:** `silo-track CLIP.avi -l default.silo -o OUT --background plate:%s --no-overlays` "
      "(default settings, as [casia-b.md](casia-b.md)); library `%s` (%d poses, %d views); the tools built "
      "from commit `%s` (the checkout's when the run started).  "
      "silo's joints are `points20.json`'s x, y (image pixels, origin at the image's top-left corner)." % (
          PLATE, meta["library"], meta["poses"], meta["views"], meta["git"]))
    w("- **MediaPipe:** `@mediapipe/pose` %s (the legacy Pose solution: BlazePose GHUM 3D), full "
      "(modelComplexity 1) and lite (modelComplexity 0), video mode (landmark smoothing on, the frames "
      "time-stamped at 25 frames/s), selfieMode off, detection and tracking confidence 0.5; run by "
      "`bench/mediapipe/run.mjs` in Chromium %s (headless, `--disable-gpu`: WebGL on %s) driven by "
      "playwright-core %s; the model files are served from `bench/mediapipe/node_modules` by the runner's own "
      "server on 127.0.0.1.  Landmarks (normalized) are scaled to pixels by the frame's width and height." % (
          meta["mp"], meta["chromium"], meta["webgl"], meta["playwright"]))
    w("- **Joints compared** (silo points20 name = BlazePose landmark): l/r_hip = 23/24, l/r_knee = 25/26, "
      "l/r_ankle = 27/28, l/r_shoulder = 11/12, l/r_elbow = 13/14, l/r_wrist = 15/16.  They are not defined "
      "alike (silo's hip and shoulder are its body model's joint centres; BlazePose's are learned from "
      "annotators' points), which is what the fixed-offset columns take out.")
    w("- **Frames:** only those where silo tracked a pose (report.json status `ok`) and both MediaPipe models "
      "returned one.")
    w("")
    w("## Left and right")
    w("")
    w("Both name the sides as the performer's own: silo by definition (`include/silo/body/points_of_interest.hpp`), "
      "BlazePose with selfieMode off (its \"left\" landmarks are the person's left).  Checked on the data: in a "
      "side view the performer's left faces the camera when walking left (image -x) and the right when walking "
      "right, so each tracker's nearer shoulder and hip (by its own depth: silo's `depth`, MediaPipe's `z`) "
      "should be that side.  Share of common frames where it is:")
    w("")
    w("| clip | walks | silo: nearer shoulder, hip | MediaPipe full | MediaPipe lite |")
    w("|---|---|---:|---:|---:|")
    for r in rows:
        c = r["cmp"]
        if "near_expected" not in c:
            continue
        ne = c["near_expected"]
        w("| %s | %s | %s, %s | %s, %s | %s, %s |" % (
            r["clip"], c["direction"], pct(ne["silo"]["shoulder"]), pct(ne["silo"]["hip"]),
            pct(ne["full"]["shoulder"]), pct(ne["full"]["hip"]), pct(ne["lite"]["shoulder"]), pct(ne["lite"]["hip"])))
    w("")
    w("(A share well below 100% for silo is its body flipped, the kinetic jump a silhouette cannot tell "
      "apart: [casia-b.md](casia-b.md) counts those frames.)")
    w("")
    w("## Headline: per joint, left and right pooled")
    w("")
    w("Median distance in pixels, silo against MediaPipe full: as it comes / with each joint's fixed offset "
      "in the clip removed; in brackets the same for MediaPipe full against lite (the noise floor).  For "
      "scale, \"height\" is the figure's height in silo's track (top of the head to the lower ankle, median "
      "over the frames).  **Sides matched**: in each frame each limb group (legs: hips, knees, "
      "ankles; arms: shoulders, elbows, wrists) is compared with the left-right assignment that fits best, "
      "so that these figures measure where the limbs are and the leg-label and arm-phase sections below "
      "say whether the labels agree; \"crossed\" is the share of frames where the best fit exchanges the "
      "sides.")
    w("")
    w("| clip | frames | height | " + " | ".join(j[0] + "s" for j in JOINTS) + " | crossed: legs, arms (full vs lite) |")
    w("|---|---:|---:|" + "---:|" * (len(JOINTS) + 1))
    for r in rows:
        c = r["cmp"]
        if "silo_full" not in c:
            w("| %s | %d | n/a |" % (r["clip"], c["frames"]) + " n/a |" * (len(JOINTS) + 1))
            continue
        sf, fl = c["silo_full"]["matched"], c["full_lite"]["matched"]
        cells = ["%s / %s (%s / %s)" % (f1(sf["pooled"][j[0]]["median"]), f1(sf["pooled"][j[0]]["median_fixed"]),
                                        f1(fl["pooled"][j[0]]["median"]), f1(fl["pooled"][j[0]]["median_fixed"]))
                 for j in JOINTS]
        cells.append("%s, %s (%s, %s)" % (pct(sf["crossed"]["legs"]), pct(sf["crossed"]["arms"]),
                                          pct(fl["crossed"]["legs"]), pct(fl["crossed"]["arms"])))
        w("| %s | %d | %.0f px | %s |" % (r["clip"], c["frames"], c["height_px"], " | ".join(cells)))
    w("")
    w("How to read it: where the legs are \"crossed\" in most frames (and the arm swings below anti-correlated), "
      "the two trackers agree on where the limbs are and disagree on which is which: one of them has the gait "
      "half a cycle off, the near leg where the other puts the far one and the arms with them.  For silo that "
      "is the side-view ambiguity a silhouette cannot settle (MediaPipe sees the colours that can); the "
      "arm-against-leg check below says whose own gait hangs together.")
    w("")
    w("**As labelled** (each tracker's left against the other's left), same layout:")
    w("")
    w("| clip | frames | " + " | ".join(j[0] + "s" for j in JOINTS) + " |")
    w("|---|---:|" + "---:|" * len(JOINTS))
    for r in rows:
        c = r["cmp"]
        if "silo_full" not in c:
            continue
        sf, fl = c["silo_full"]["labelled"], c["full_lite"]["labelled"]
        cells = ["%s / %s (%s / %s)" % (f1(sf["pooled"][j[0]]["median"]), f1(sf["pooled"][j[0]]["median_fixed"]),
                                        f1(fl["pooled"][j[0]]["median"]), f1(fl["pooled"][j[0]]["median_fixed"]))
                 for j in JOINTS]
        w("| %s | %d | %s |" % (r["clip"], c["frames"], " | ".join(cells)))
    w("")
    w("## Per joint")
    w("")
    w("Pixels, sides matched per frame as above (a joint is named by silo's label), except the \"as labelled\" "
      "columns.  \"offset\": the joint's mean difference over the clip (dx, dy: silo minus MediaPipe full, "
      "y down); \"offset removed\": the distance after subtracting it.")
    for r in rows:
        c = r["cmp"]
        if "silo_full" not in c:
            continue
        w("")
        w("### %s (%s): %d frames" % (r["clip"], r["what"], c["frames"]))
        w("")
        w("| joint (BlazePose) | silo vs full: median | RMS | offset (dx, dy) | offset removed: median | RMS | "
          "as labelled: median | offset removed | full vs lite: median | RMS | offset removed: median | RMS |")
        w("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for j in JOINTS:
            for side in (0, 1):
                name = j[1][side]
                a = c["silo_full"]["matched"]["joints"][name]
                al = c["silo_full"]["labelled"]["joints"][name]
                b = c["full_lite"]["matched"]["joints"][name]
                w("| %s (%d) | %s | %s | %+.1f, %+.1f | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                    name, a["mp"], f1(a["median"]), f1(a["rms"]), a["offset"][0], a["offset"][1],
                    f1(a["median_fixed"]), f1(a["rms_fixed"]), f1(al["median"]), f1(al["median_fixed"]),
                    f1(b["median"]), f1(b["rms"]), f1(b["median_fixed"]), f1(b["rms_fixed"])))
    w("")
    w("## Arm phase")
    w("")
    w("The near arm's swing: wrist minus shoulder along the walking direction (positive = the hand ahead "
      "of the shoulder), the near arm being each tracker's own (the shoulder nearer the camera by its depth). "
      "Share of frames where the two swings have the same sign, and the correlation of the two series.")
    w("")
    w("| clip | silo vs full: same sign | correlation | silo vs lite: same sign | correlation | "
      "full vs lite: same sign | correlation |")
    w("|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        a = r["cmp"].get("arms")
        if a:
            w("| %s | %s | %s | %s | %s | %s | %s |" % (
                r["clip"], pct(a["silo_full"]["same_sign"]), f2(a["silo_full"]["corr"]),
                pct(a["silo_lite"]["same_sign"]), f2(a["silo_lite"]["corr"]),
                pct(a["full_lite"]["same_sign"]), f2(a["full_lite"]["corr"])))
    w("")
    w("Each tracker's own gait, as a check that needs neither the other nor the truth: the correlation of its "
      "near arm's swing with its near leg's (ankle minus hip along the walking direction, the side whose hip "
      "is nearer).  In a normal walk the arm swings against the leg of its side, so this is negative; silo's "
      "body model does not impose it (its poses come from the library's captured walks and the "
      "silhouette).")
    w("")
    w("| clip | silo | MediaPipe full | MediaPipe lite |")
    w("|---|---:|---:|---:|")
    for r in rows:
        g = r["cmp"].get("arm_leg")
        if g:
            w("| %s | %s | %s | %s |" % (r["clip"], f2(g["silo"]), f2(g["full"]), f2(g["lite"])))
    w("")
    w("## Leg labels")
    w("")
    w("In each common frame where both trackers' legs are apart (ankles or knees at least %.0f px apart in "
      "both), the legs of one are assigned to the other's, left with left or crossed, whichever puts the knees "
      "and ankles closer.  \"changes\": how many times that assignment switches over the clip; \"crossed\": "
      "share of those frames assigned crossed.  \"one-frame flips\": frames whose own legs fit both the frame "
      "before and the frame after better with left and right exchanged (the tracker's own flicker)." % APART_PX)
    w("")
    w("| clip | silo vs full: changes (frames decided, crossed) | silo vs lite | full vs lite | "
      "one-frame flips: silo | full | lite |")
    w("|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        g = r["cmp"].get("legs")
        if g:
            o = r["cmp"]["one_frame_flips"]
            cell = lambda k: "%d (%d, %s)" % (g[k]["changes"], g[k]["decided"], pct(g[k]["crossed"]))
            w("| %s | %s | %s | %s | %d | %d | %d |" % (r["clip"], cell("silo_full"), cell("silo_lite"),
                                                      cell("full_lite"), o["silo"], o["full"], o["lite"]))
    w("")
    w("## Speed")
    w("")
    w("silo: report.json's `tracking_fps` (lookup, chain, splines) and segmentation + tracking (adds decoding "
      "and segmenting), one core.  MediaPipe: `Pose.send()` alone per frame (the PNG already decoded), every "
      "frame but the first (whose send also builds the graph: given apart), in Chromium's software WebGL "
      "(SwiftShader) and WebAssembly on the same machine (%d cores, shared with other work: the 1-minute load "
      "average was %.1f-%.1f while MediaPipe ran)." % (os.cpu_count() or 0, min(x for r in rows for x in r["load"]),
                                                       max(x for r in rows for x in r["load"])))
    w("")
    w("| clip | frames | silo: frames with a pose | tracking frames/s | segmentation + tracking frames/s | "
      "MediaPipe full: frames with a pose | frames/s (first frame s) | lite: frames with a pose | frames/s "
      "(first frame s) |")
    w("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        w("| %s | %d | %d | %.0f | %.0f | %d | %.2f (%.1f) | %d | %.2f (%.1f) |" % (
            r["clip"], r["frames"], r["silo_ok"], r["tracking_fps"], r["pipeline_fps"], r["full"]["frames_with_pose"],
            r["full"]["fps"], r["full"]["first_frame_ms"] / 1e3, r["lite"]["frames_with_pose"], r["lite"]["fps"],
            r["lite"]["first_frame_ms"] / 1e3))
    w("")
    w("## Caveats")
    w("")
    w("- MediaPipe is a peer, not ground truth (see the top); its full and lite models disagree with each "
      "other by the amounts in brackets, most at the feet and wrists.")
    w("- The joints are defined differently by the two (model joint centres against learned annotation "
      "points), so a fixed offset per joint is expected; the \"offset removed\" figures are the ones that "
      "measure how the two move together.  A per-clip offset also absorbs a constant bias of either.")
    w("- The far-side limbs are hidden behind the body in a side view: both trackers guess them (MediaPipe "
      "from appearance and its prior, silo from the silhouette and its library), so far-side figures are "
      "agreement between two guesses.")
    w("- silo sees the silhouette of the segmented person only; frames it skipped (the subject entering or "
      "leaving, too little silhouette) are not compared.  MediaPipe runs its own person detector on the "
      "colour frames.")
    w("- MediaPipe's speed is that of software WebGL in a headless browser, not of a GPU or of its native "
      "C++ build; it says nothing about MediaPipe on a phone.")
    w("- The bag (001-bg-01) and the coat (001-cl-01) hold or hide the arm: there the near arm's swing is "
      "not a clean signal for either tracker (MediaPipe's own arm-against-leg check is not negative there).")
    w("- Leg labels are decided only where the legs are apart; near mid-stance the two assignments cost "
      "the same and are not counted.")
    w("")
    w("Reproduce: `apt-get install chromium ffmpeg nodejs npm`, then `cd bench/mediapipe && npm install` "
      "(the exact versions pinned in its package.json; no lock file is kept), then the command at the top.")
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_tool_arguments(ap)
    ap.add_argument("--tools", default=None, help="folder holding silo-track and silo-pack (default: BUILD/tools)")
    ap.add_argument("--data", default=None, help="the shared data folder (default: $SILO_SHARED_DIR or ../shared)")
    ap.add_argument("--clips", default=None, help="comma-separated subset of the clips (default: all four)")
    ap.add_argument("--work", default=None, help="folder for frames, tracks and landmarks (default: a temporary one, removed)")
    ap.add_argument("--write", default=None, help="write the Markdown report here")
    ap.add_argument("--silo-args", default="", help="more silo-track options, e.g. \"--body-placed 30\" (one string)")
    ap.add_argument("--reuse-landmarks", action="store_true",
                    help="with --work: take MediaPipe's landmarks of an earlier run there (same frames) instead of "
                         "running it again, so silo-track settings compare against the same peer in minutes")
    args = ap.parse_args()
    shared = args.data or shared_dir()
    casia = os.path.join(shared, "data", "video", "casia-b")
    if not os.path.isdir(casia):
        return skip("no CASIA-B clips at %s (set SILO_SHARED_DIR to the shared data folder)" % casia)
    if not shutil.which("ffmpeg"):
        return skip("no ffmpeg (Debian: apt-get install ffmpeg)")
    why = mediapipe_missing()
    if why:
        return skip("MediaPipe peer unavailable: " + why)
    tools = args.tools or os.path.join(args.build, "tools")
    for t in ("silo-track", "silo-pack"):
        if not os.path.exists(os.path.join(tools, t)):
            sys.exit("%s not found in %s: build first (cmake --build %s --target %s), or give --tools" % (
                t, tools, args.build, t))
    if not os.path.exists(args.library):
        os.makedirs(os.path.dirname(os.path.abspath(args.library)), exist_ok=True)
        print("building the default library %s" % args.library, file=sys.stderr)
        run([os.path.join(tools, "silo-pack"), os.path.join(ROOT, "data", "mocap"), "-o", args.library, "--quiet"])
    lib_info = json.loads(run([os.path.join(tools, "silo-pack"), "--inspect", args.library]))
    clips = CLIPS
    if args.clips:
        want = args.clips.split(",")
        clips = [c for c in CLIPS if c[0] in want]
        if not clips:
            sys.exit("mediapipe_peer: none of %s is a known clip (%s)" % (args.clips, ", ".join(c[0] for c in CLIPS)))
    work = args.work or tempfile.mkdtemp(prefix="silo-mediapipe-")
    track = os.path.join(tools, "silo-track")

    rows, meta = [], {"git": git_describe()}  # the checkout's commit when the run starts
    try:
        for clip, what in clips:
            video = os.path.join(casia, clip + "-090.avi")
            frames_dir = os.path.join(work, clip, "frames")
            out = os.path.join(work, clip, "silo")
            lm_path = os.path.join(work, clip, "mediapipe.json")
            os.makedirs(frames_dir, exist_ok=True)
            for n in os.listdir(frames_dir):
                os.remove(os.path.join(frames_dir, n))
            run(["ffmpeg", "-loglevel", "error", "-nostdin", "-y", "-i", video, "-map", "0:v:0", "-start_number", "0",
                 os.path.join(frames_dir, "frame_%05d.png")])
            run([track, video, "-l", args.library, "-o", out, "--quiet", "--background",
                 "plate:" + os.path.join(casia, PLATE), "--no-overlays"] + args.silo_args.split())
            with open(os.path.join(out, "report.json")) as f:
                rep = json.load(f)
            with open(os.path.join(out, "points20.json")) as f:
                pts = json.load(f)
            print("%s: silo-track done (%d frames, %d skipped); MediaPipe full and lite ..." % (
                clip, rep["frames"], rep["skipped_frames"]), file=sys.stderr)
            load = [os.getloadavg()[0]]
            if args.reuse_landmarks and args.work and os.path.exists(lm_path):
                print("%s: MediaPipe's landmarks of the earlier run in %s reused" % (clip, lm_path), file=sys.stderr)
            else:
                r = subprocess.run(["node", os.path.join(MP_DIR, "run.mjs"), "--frames", frames_dir, "--out", lm_path,
                                    "--models", "full,lite", "--chromium", CHROMIUM, "--fps", str(rep["settings"]["fps"])],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                if r.returncode == 3:
                    return skip("MediaPipe peer unavailable: " + r.stderr.strip())
                if r.returncode != 0:
                    sys.exit("mediapipe_peer: run.mjs failed (%d)\n%s" % (r.returncode, r.stderr))
                sys.stderr.write(r.stderr)
            load.append(os.getloadavg()[0])
            with open(lm_path) as f:
                mp = json.load(f)
            if len(mp["frames"]) != rep["frames"]:
                sys.exit("mediapipe_peer: %s: ffmpeg gave %d frames, silo-track read %d" % (
                    clip, len(mp["frames"]), rep["frames"]))
            meta.update(mp=mp["mediapipe_pose"], playwright=mp["playwright_core"], chromium=mp["chromium"],
                        webgl=mp["webgl"] or "none")
            silo, heads = silo_poses(pts, rep)
            full, lite = mp_poses(mp["models"]["full"]), mp_poses(mp["models"]["lite"])
            cmp = compare(silo, full, lite, heads)
            sec = rep["seconds"]
            pipeline = sec["read"] + sec["track"] + sec["decode"] + sec["smooth"]
            rows.append({"clip": clip, "what": what, "frames": rep["frames"], "silo_ok": len(silo), "cmp": cmp,
                         "tracking_fps": rep["tracking_fps"], "load": load,
                         "pipeline_fps": rep["frames"] / pipeline if pipeline > 0 else 0,
                         "full": {k: mp["models"]["full"][k] for k in ("fps", "first_frame_ms", "frames_with_pose")},
                         "lite": {k: mp["models"]["lite"][k] for k in ("fps", "first_frame_ms", "frames_with_pose")}})
            if "silo_full" in cmp:
                sf, fl = cmp["silo_full"]["matched"]["pooled"], cmp["full_lite"]["matched"]["pooled"]
                print("%-10s %3d common frames; median px (sides matched) silo-full / full-lite: %s" % (
                    clip, cmp["frames"], "  ".join("%s %.1f/%.1f" % (j[0], sf[j[0]]["median"], fl[j[0]]["median"])
                                                  for j in JOINTS)), file=sys.stderr)
                a, g = cmp["arms"]["silo_full"], cmp["legs"]["silo_full"]
                print("%-10s arm phase same sign %.0f%% (corr %.2f), leg label changes %d, MediaPipe one-frame "
                      "flips full %d lite %d" % (clip, 100 * a["same_sign"], a["corr"], g["changes"],
                                                 cmp["one_frame_flips"]["full"], cmp["one_frame_flips"]["lite"]),
                      file=sys.stderr)
            shutil.rmtree(frames_dir, ignore_errors=True)  # CASIA-B frames never outlive the run
    finally:
        if not args.work:
            shutil.rmtree(work, ignore_errors=True)

    if args.write:
        cmd = "python3 bench/mediapipe_peer.py --write " + os.path.relpath(os.path.abspath(args.write), ROOT)
        if args.clips:
            cmd += " --clips " + args.clips
        default_lib = os.path.abspath(args.library) == os.path.abspath(ap.get_default("library"))
        meta.update(command=cmd, date=time.strftime("%Y-%m-%d"),
                    library="default.silo" if default_lib or os.path.basename(args.library) == "default.silo"
                    else os.path.basename(args.library),
                    poses=lib_info["poses"], views=lib_info["views"])
        write_doc(args.write, rows, meta)
        print("wrote %s" % args.write, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
