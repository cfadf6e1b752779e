#!/usr/bin/env python3
"""OpenCV peers of silo-bench's stages, on the very inputs silo-bench timed.

    python3 bench/opencv_peers.py --frames FRAMES.rgb --width W --height H --count N
                                  --mask MASK.u8 [--repeat R]

silo-bench writes the frames it segmented (N raw interleaved RGB frames of
W x H, rows top to bottom) and the mask it gave its distance transform (W x H
bytes, nonzero = foreground) to a temporary folder and runs this script; it
prints one JSON object on stdout:

    {"opencv": "4.6.0", "threads": 1,
     "mog2_fps": ..., "distance_transform_per_s": ..., "distance_transform_mask5_per_s": ...}

* mog2_fps: cv2.createBackgroundSubtractorMOG2() with its defaults, apply() on
  every frame in order (apply includes its model update), frames per second;
* distance_transform_per_s: cv2.distanceTransform(mask, DIST_L2,
  DIST_MASK_PRECISE), the exact Euclidean transform as silo's, float32 output,
  "distance to the nearest zero pixel" (silo: dt_seeds::zero); also the 5x5
  chamfer approximation (DIST_MASK_5) for reference.

Timing is the CPU time of this thread (time.thread_time), OpenCV limited to
one thread, best of --repeat runs, as silo-bench times its own stages.  Needs
Debian's python3-numpy and python3-opencv (scripts/install-deps.sh
--with-bench-peers); without them it prints {"error": ...} and exits 3.
OpenCV is a benchmark peer only, never a dependency of silo.
"""
import argparse
import json
import sys
import time


def best_of(repeat, fn):
    best = float('inf')
    for _ in range(repeat):
        t0 = time.thread_time()
        fn()
        best = min(best, time.thread_time() - t0)
    return max(best, 1e-9)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--frames', required=True)
    ap.add_argument('--width', type=int, required=True)
    ap.add_argument('--height', type=int, required=True)
    ap.add_argument('--count', type=int, required=True)
    ap.add_argument('--mask', required=True)
    ap.add_argument('--repeat', type=int, default=3)
    a = ap.parse_args()
    try:
        import cv2
        import numpy as np
    except ImportError as e:
        print(json.dumps({'error': 'python3-opencv / python3-numpy not importable by %s (%s)' % (sys.executable, e)}))
        return 3
    cv2.setNumThreads(1)
    w, h, n = a.width, a.height, a.count
    raw = np.fromfile(a.frames, dtype=np.uint8)
    if raw.size != w * h * 3 * n:
        print(json.dumps({'error': '%s holds %d bytes, not %d frames of %d x %d RGB' % (a.frames, raw.size, n, w, h)}))
        return 2
    # OpenCV works in BGR; convert once, untimed (silo-bench does not time its decode either).
    frames = [cv2.cvtColor(f, cv2.COLOR_RGB2BGR) for f in raw.reshape(n, h, w, 3)]
    mask = np.fromfile(a.mask, dtype=np.uint8)
    if mask.size != w * h:
        print(json.dumps({'error': '%s is not a %d x %d mask' % (a.mask, w, h)}))
        return 2
    mask = np.where(mask.reshape(h, w) != 0, 255, 0).astype(np.uint8)

    def mog2():
        m = cv2.createBackgroundSubtractorMOG2()
        for f in frames:
            m.apply(f)

    reps = 200

    def dt(mask_size):
        def run():
            for _ in range(reps):
                cv2.distanceTransform(mask, cv2.DIST_L2, mask_size, dstType=cv2.CV_32F)
        return run

    out = {
        'opencv': cv2.__version__,
        'threads': cv2.getNumThreads(),
        'width': w,
        'height': h,
        'frames': n,
        'mog2_fps': n / best_of(a.repeat, mog2),
        'distance_transform_per_s': reps / best_of(a.repeat, dt(cv2.DIST_MASK_PRECISE)),
        'distance_transform_mask5_per_s': reps / best_of(a.repeat, dt(cv2.DIST_MASK_5)),
    }
    print(json.dumps(out))
    return 0


if __name__ == '__main__':
    sys.exit(main())
