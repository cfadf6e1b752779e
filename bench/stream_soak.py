#!/usr/bin/env python3
"""Soak test of silo-stream (silo::frame_tracker): hours of 320x240 y4m, generated on the fly.

    python3 bench/stream_soak.py [--build DIR] [--library LIB] [--minutes N] [--seed S]
                                 [--sample-seconds S] [--rss-tolerance-kb K] [--cpu-factor F]
                                 [--wall-factor F] [--json FILE] [-- SILO-STREAM OPTIONS...]

Pipes silo-synth-y4m (a person walking across a textured room and back, 30 s cycles with
stretches of nobody in view, fresh noise every frame) into silo-stream with the given library
(default: the quick start's default library, built on first use) and reads its lines as they
come.  Every --sample-seconds it reads silo-stream's /proc/PID/status (VmRSS, VmHWM) and
/proc/PID/stat (CPU time).  Checks, each printed with its figures:
  * lines: exactly one line per frame, frame numbers 0, 1, 2, ... in order, 100 fields each,
    no nan or inf anywhere; silo-stream and the generator exit 0 with nothing on stderr;
  * memory: the peak RSS (VmHWM) at the last line is not above the peak after the stream's first
    minute by more than --rss-tolerance-kb (default 128 KiB, 32 pages: the kernel's RSS counters
    are approximate by tens of KiB), read from /proc while it runs; wait4's ru_maxrss at exit is
    shown beside it (not checked: it can hold the parent's size); the VmRSS samples' range and trend;
  * time: the run split into (up to) 10 parts of whole cycles (the same motion in each): each
    part's CPU time per frame within --cpu-factor (default 1.25) of the parts' median, and its
    throughput (wall clock, which a busy machine moves) within --wall-factor (default 2);
  * tracking: in the frames where the whole figure is in view, tracked = 1 in at least 90% and
    the pelvis' image x (image_tx) within 10% of the width of the figure's in 90% of those;
    in the frames with nobody in view, tracked = 0 in at least 98%.
Exits 1 if any check fails.  Default 60 minutes (90,000 frames at 25 frames/s); the short
version runs in the test suite (tests/tools/silo_stream_soak_test.cpp).
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import threading
import time

from bench_common import add_tool_arguments, tools_and_library

FIELDS = 1 + 38 + 1 + 3 * 20
TX = 1 + 35  # image_tx column
TRACKED = 1 + 38


def proc_status(pid):
    """VmRSS and VmHWM of pid in KiB (None once it has exited)."""
    try:
        with open("/proc/%d/status" % pid) as f:
            v = {}
            for line in f:
                if line.startswith(("VmRSS:", "VmHWM:")):
                    k, n = line.split()[:2]
                    v[k[:-1]] = int(n)
            return (v["VmRSS"], v["VmHWM"]) if len(v) == 2 else None
    except (OSError, KeyError, ValueError):
        return None


TICK = os.sysconf("SC_CLK_TCK")


def proc_cpu(pid):
    """User + system CPU seconds of pid (None once it has exited)."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            s = f.read()
        parts = s[s.rindex(")") + 2:].split()
        return (int(parts[11]) + int(parts[12])) / TICK
    except (OSError, ValueError, IndexError):
        return None


def figure_x(schedule, frame):
    """Where the generator puts the figure at frame (pixels) and whether it is wholly in view."""
    fps, w = schedule["fps"], schedule["width"]
    t = math.fmod(frame / fps, schedule["cycle_seconds"])
    for g in schedule["segments"]:
        if g["from"] <= t < g["to"]:
            a = (t - g["from"]) / (g["to"] - g["from"])
            cx = (g["x_from"] + (g["x_to"] - g["x_from"]) * a) * w
            if g["kind"] == "nobody" or cx <= -0.2 * w or cx >= 1.2 * w:
                return None, False
            # The figure reaches about 0.12 of its height either side of its centre.
            margin = 0.12 * schedule["figure_height_px"]
            return cx, margin < cx < w - margin
    return None, False


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_tool_arguments(ap)
    ap.add_argument("--minutes", type=float, default=60.0, help="minutes of stream (default 60)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sample-seconds", type=float, default=2.0, help="RSS sampling period (wall clock)")
    ap.add_argument("--rss-tolerance-kb", type=int, default=128)
    ap.add_argument("--cpu-factor", type=float, default=1.25)
    ap.add_argument("--wall-factor", type=float, default=2.0)
    ap.add_argument("--json", help="write the figures here too")
    ap.add_argument("stream_options", nargs="*", help="more silo-stream options (after --)")
    a = ap.parse_args()
    tools, lib = tools_and_library(a, ["silo-stream", "silo-synth-y4m"])
    synth = [os.path.join(tools, "silo-synth-y4m"), "--minutes", repr(a.minutes), "--seed", str(a.seed)]
    schedule = json.loads(subprocess.run(synth + ["--describe"], check=True, stdout=subprocess.PIPE, text=True).stdout)
    frames, fps = schedule["frames"], schedule["fps"]
    cycle = int(schedule["cycle_frames"])
    first_minute = min(frames, 60 * fps)
    stream_cmd = [os.path.join(tools, "silo-stream"), "-l", a.library] + a.stream_options
    print("soak: %d frames (%.1f min at %d frames/s, %dx%d), seed %d; library %s (%d views)" %
          (frames, frames / fps / 60, fps, schedule["width"], schedule["height"], a.seed, os.path.basename(a.library), lib["views"]))
    print("  $ %s | %s" % (" ".join([os.path.basename(synth[0])] + synth[1:]),
                           " ".join([os.path.basename(stream_cmd[0])] + stream_cmd[1:])), flush=True)

    # Parts of whole cycles for the timing check (the same motion in each).
    cycles = frames // cycle
    if cycles >= 2:
        nparts = min(10, cycles)
        per = cycles // nparts
        bounds = [i * per * cycle for i in range(nparts + 1)]
    else:
        nparts = 0
        bounds = []
    marks = {}  # line count -> (wall, cpu, hwm) when that many lines had arrived
    want_marks = set(bounds) | {first_minute}

    t0 = time.monotonic()
    gen = subprocess.Popen(synth, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    st = subprocess.Popen(stream_cmd, stdin=gen.stdout, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    gen.stdout.close()
    samples = []  # (wall, lines, rss, hwm)
    state = {"lines": 0, "done": False}

    def sampler():
        while not state["done"]:
            s = proc_status(st.pid)
            if s:
                samples.append((time.monotonic() - t0, state["lines"], s[0], s[1]))
            time.sleep(a.sample_seconds)

    th = threading.Thread(target=sampler, daemon=True)
    th.start()
    errors_seen = []
    bad_lines = 0
    nonfinite = 0
    in_view = tracked_in_view = close_in_view = nobody = tracked_nobody = 0
    expected = 0
    last_hwm = (0, None)
    progress = max(fps, frames // 10 // fps * fps)  # a progress line on stderr every 10%
    for raw in st.stdout:
        line = raw.decode("ascii", "replace").rstrip("\n")
        cells = line.split(",")
        ok = len(cells) == FIELDS
        if ok:
            try:
                v = [float(c) for c in cells]
            except ValueError:
                ok = False
        if not ok or v[0] != expected:
            bad_lines += 1
            if len(errors_seen) < 5:
                errors_seen.append("line %d: %r" % (expected + 1, line[:120]))
        else:
            if any(not math.isfinite(x) for x in v):
                nonfinite += 1
            cx, whole = figure_x(schedule, expected)
            if cx is None:
                nobody += 1
                tracked_nobody += v[TRACKED] == 1
            elif whole:
                in_view += 1
                if v[TRACKED] == 1:
                    tracked_in_view += 1
                    dx = abs(v[TX] - cx)
                    close_in_view += dx <= 0.1 * schedule["width"]
        expected += 1
        state["lines"] = expected
        if expected in want_marks:
            s = proc_status(st.pid)
            marks[expected] = (time.monotonic() - t0, proc_cpu(st.pid), s[1] if s else None, s[0] if s else None)
        if expected % fps == 0:  # VmHWM once a second of frames: the last one read while it runs
            s = proc_status(st.pid)
            if s:
                last_hwm = (expected, s[1])
            if expected % progress == 0:
                print("  ... %d / %d lines, %.0f s, VmRSS %s KiB" % (expected, frames, time.monotonic() - t0, s[0] if s else "?"),
                      file=sys.stderr, flush=True)
    # wait4: the exit status and ru_maxrss (KiB), which /proc no longer shows once the child has
    # exited; reported beside VmHWM, not checked (see the memory check).
    _, status, usage = os.wait4(st.pid, 0)
    st.returncode = os.waitstatus_to_exitcode(status)
    gen.wait()
    state["done"] = True
    for b, m in list(marks.items()):  # a mark at the very last line may find the process gone
        if m[1] is None:
            marks[b] = (m[0], usage.ru_utime + usage.ru_stime, m[2], m[3])
    wall = time.monotonic() - t0
    stream_err = st.stderr.read().decode("utf-8", "replace")
    gen_err = gen.stderr.read().decode("utf-8", "replace")

    failures = []

    def check(ok, what):
        print("  %-4s %s" % ("ok" if ok else "FAIL", what))
        if not ok:
            failures.append(what)

    print("\nlines")
    check(st.returncode == 0 and not stream_err, "silo-stream exit %d%s" % (st.returncode, (", stderr: " + stream_err.strip()) if stream_err else ""))
    check(gen.returncode == 0 and not gen_err, "silo-synth-y4m exit %d%s" % (gen.returncode, (", stderr: " + gen_err.strip()) if gen_err else ""))
    check(expected == frames and bad_lines == 0,
          "%d frames in, %d lines out, %d malformed or out of order%s" % (frames, expected, bad_lines,
                                                                        ("; " + "; ".join(errors_seen)) if errors_seen else ""))
    check(nonfinite == 0, "%d lines with nan or inf" % nonfinite)

    print("\nmemory (silo-stream, /proc/PID/status)")
    hwm1 = marks.get(first_minute, (None, None, None, None))[2]
    hwm_last, hwm_exit = last_hwm[1], usage.ru_maxrss
    later = [s for s in samples if s[1] >= first_minute]
    early = [s for s in samples if s[1] < first_minute]
    rss_first = max((s[2] for s in early), default=None)
    rss_later = (min((s[2] for s in later), default=None), max((s[2] for s in later), default=None))
    print("  VmRSS samples: %d (every %.0f s); first minute max %s KiB%s" %
          (len(samples), a.sample_seconds, rss_first, "; after it %s..%s KiB" % rss_later if later else ""))
    if len(later) >= 3:
        # Least-squares slope of VmRSS after the first minute, KiB per hour of stream.
        xs, ys = [s[1] / fps / 3600 for s in later], [s[2] for s in later]
        mx, my = statistics.fmean(xs), statistics.fmean(ys)
        sxx = sum((x - mx) ** 2 for x in xs)
        slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0
        print("  VmRSS trend after the first minute: %+.1f KiB per hour of stream" % slope)
    if frames <= first_minute:
        print("  (a stream of a minute or less: no memory check)")
    elif hwm1 is None or hwm_last is None:
        check(False, "VmHWM not read at the end of the first minute")
    else:
        # The check reads VmHWM, not ru_maxrss: a child started by vfork or posix_spawn runs in the
        # parent's memory until exec, and Linux keeps that memory's high-water mark in the child's
        # ru_maxrss, so it can be the parent's size (the test suite's binary showed it); reported only.
        check(hwm_last - hwm1 <= a.rss_tolerance_kb,
              "peak RSS (VmHWM): %d KiB after the first minute (line %d), %d KiB at line %d: %+d KiB (tolerance %d KiB); "
              "%d KiB at exit (wait4 ru_maxrss, which can include the parent's)" % (
                  hwm1, first_minute, hwm_last, last_hwm[0], hwm_last - hwm1, a.rss_tolerance_kb, hwm_exit))

    print("\ntime (%.0f s wall for the run: %.1f frames/s)" % (wall, frames / wall))
    parts = []
    if nparts and all(b in marks and marks[b][1] is not None for b in bounds[1:]) and 0 in bounds:
        prev = (0.0, 0.0)
        for i in range(nparts):
            b0, b1 = bounds[i], bounds[i + 1]
            w1, c1 = marks[b1][0], marks[b1][1]  # (the last part: at its last line, before exit)
            n = b1 - b0
            parts.append({"frames": [b0, b1], "cpu_ms_per_frame": 1000 * (c1 - prev[1]) / n, "frames_per_s": n / (w1 - prev[0])})
            prev = (w1, c1)
        med_cpu = statistics.median(p["cpu_ms_per_frame"] for p in parts)
        med_fps = statistics.median(p["frames_per_s"] for p in parts)
        print("  %d parts of %d cycles (%d frames each; the first starts the stream, background learning included)" %
              (nparts, (bounds[1] - bounds[0]) // cycle, bounds[1] - bounds[0]))
        print("  part  frames            CPU ms/frame  ratio   frames/s (wall)  ratio")
        for i, p in enumerate(parts):
            print("  %4d  %6d..%-6d     %8.3f  %6.3f   %10.1f  %9.3f" %
                  (i + 1, p["frames"][0], p["frames"][1] - 1, p["cpu_ms_per_frame"], p["cpu_ms_per_frame"] / med_cpu,
                   p["frames_per_s"], p["frames_per_s"] / med_fps))
        cpu_spread = max(max(p["cpu_ms_per_frame"] / med_cpu, med_cpu / p["cpu_ms_per_frame"]) for p in parts)
        fps_spread = max(max(p["frames_per_s"] / med_fps, med_fps / p["frames_per_s"]) for p in parts)
        check(cpu_spread <= a.cpu_factor, "CPU time per frame: median %.3f ms, every part within %.3fx of it (allowed %.2fx)" %
              (med_cpu, cpu_spread, a.cpu_factor))
        check(fps_spread <= a.wall_factor, "throughput: median %.1f frames/s, every part within %.3fx of it (allowed %.2fx)" %
              (med_fps, fps_spread, a.wall_factor))
    else:
        print("  (fewer than 2 whole %d-frame cycles, or the stream ended early: no per-part timing)" % cycle)

    print("\ntracking")
    check(in_view > 0 and tracked_in_view >= 0.9 * in_view,
          "figure wholly in view: %d frames, tracked in %d (%.1f%%)" % (in_view, tracked_in_view, 100.0 * tracked_in_view / max(1, in_view)))
    check(tracked_in_view > 0 and close_in_view >= 0.9 * tracked_in_view,
          "image_tx within %.0f px of the figure in %d of those (%.1f%%)" %
          (0.1 * schedule["width"], close_in_view, 100.0 * close_in_view / max(1, tracked_in_view)))
    check(nobody > 0 and tracked_nobody <= 0.02 * nobody,
          "nobody in view: %d frames, tracked in %d (%.2f%%)" % (nobody, tracked_nobody, 100.0 * tracked_nobody / max(1, nobody)))

    if a.json:
        with open(a.json, "w") as f:
            json.dump({"frames": frames, "lines": expected, "bad_lines": bad_lines, "nonfinite_lines": nonfinite,
                       "wall_seconds": wall, "vmhwm_kib_first_minute": hwm1, "vmhwm_kib_last": hwm_last, "maxrss_kib_exit": hwm_exit,
                       "vmrss_kib_samples": [[round(s[0], 1), s[1], s[2], s[3]] for s in samples], "parts": parts,
                       "in_view": in_view, "tracked_in_view": tracked_in_view, "close_in_view": close_in_view,
                       "nobody": nobody, "tracked_nobody": tracked_nobody, "failures": failures}, f, indent=1)
    print("\n%s" % ("soak passed" if not failures else "soak FAILED: %d checks" % len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
