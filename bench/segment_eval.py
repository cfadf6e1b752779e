#!/usr/bin/env python3
"""Silhouette quality and speed on CDnet "pedestrians": silo-segment beside
OpenCV's BackgroundSubtractorMOG2 and KNN on the same frames.

    python3 bench/segment_eval.py [--data DIR] [--tool PATH] [--repeat N] [--write docs/segmentation.md]

Needs python3 with numpy and cv2 (Debian: apt-get install python3-numpy
python3-opencv).  OpenCV is only a benchmark peer here, never a dependency of
silo.  Defaults: --data ../shared/data/video/cdnet-pedestrians (beside the
checkout), --tool build/tools/silo-segment.

Scoring (CDnet rules): frames in temporalROI.txt only; ground-truth values 85
(outside the ROI) and 170 (unknown, motion blur) are skipped; 255 is
foreground; 0 and 50 (hard shadow) are background.  TP/FP/FN are summed over
all scored frames; P = TP/(TP+FP), R = TP/(TP+FN), F = 2PR/(P+R),
IoU = TP/(TP+FP+FN).  Every method sees all frames from the first one (the
frames before the ROI warm the models up).  OpenCV's masks mark shadows 127:
only 255 counts as foreground, as an OpenCV user would take it.

Speed is CPU time of one thread, so a busy machine does not distort it, and
both sides run on the same core (cv2.setNumThreads(1) with this script pinned
to CPU 0; silo-segment under taskset -c 0).  "fps" counts segmentation only, with decoding and mask writing
excluded on both sides: OpenCV's apply() (which includes its model update),
and silo-segment's model estimate, labelling, graph cut, components and online
update.  Both write every mask as a PNG between frames (untimed), so the
caches see the same kind of traffic.  "fps with decode" adds JPEG decoding
(OpenCV: cv2.imread; silo: stb_image, plus the frames the batch model
samples in its first pass).  Each timing is the best of
--repeat runs, taken round robin over the methods.
"""
import argparse
import datetime
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time

import cv2
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def read_gray(path):
    m = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    if m is None:
        sys.exit('cannot read ' + path)
    return m


class Scorer:
    def __init__(self, data):
        with open(os.path.join(data, 'temporalROI.txt')) as f:
            self.first, self.last = (int(v) for v in f.read().split()[:2])
        self.gt = {}
        self.empty = []  # scored frames with nobody in them
        self.several = []  # scored frames with more than one person
        for i in range(self.first, self.last + 1):
            g = read_gray(os.path.join(data, 'masks', 'gt%06d.png' % i))
            self.gt[i] = (g == 255, (g != 85) & (g != 170))
            if not np.any(self.gt[i][0]):
                self.empty.append(i)
            else:
                # Frames with more than one person (or the cyclist): two ground-truth blobs of 150+ pixels.
                count, _, stats, _ = cv2.connectedComponentsWithStats(self.gt[i][0].astype(np.uint8), connectivity=8)
                if sum(1 for k in range(1, count) if stats[k, cv2.CC_STAT_AREA] >= 150) >= 2:
                    self.several.append(i)

    def score(self, masks, skip=()):
        """masks: dict frame number -> bool array (True = foreground); frames in `skip` are left out."""
        tp = fp = fn = 0
        skip = set(skip)
        for i in range(self.first, self.last + 1):
            if i in skip:
                continue
            fg, valid = self.gt[i]
            m = masks[i]
            tp += int(np.count_nonzero(m & fg & valid))
            fp += int(np.count_nonzero(m & ~fg & valid))
            fn += int(np.count_nonzero(~m & fg & valid))
        p = tp / (tp + fp) if tp + fp else 0.0
        r = tp / (tp + fn) if tp + fn else 0.0
        f = 2 * p * r / (p + r) if p + r else 0.0
        iou = tp / (tp + fp + fn) if tp + fp + fn else 0.0
        return p, r, f, iou

    def false_blobs(self, masks):
        """Empty frames (no person in the ground truth) whose mask claims someone."""
        return sum(1 for i in self.empty if np.any(masks[i] & self.gt[i][1]))


def frame_files(data):
    names = sorted(n for n in os.listdir(os.path.join(data, 'frames')) if re.match(r'in\d+\.jpg$', n))
    return [(int(n[2:-4]), os.path.join(data, 'frames', n)) for n in names]


def run_opencv(make, files):
    """One run: (masks, segmentation seconds, seconds with decoding).  Each mask is written as a PNG,
    untimed, as silo-segment writes its masks: the same I/O between frames on both sides."""
    cv2.setNumThreads(1)
    sub = make()
    out = {}
    t_apply = t_decode = 0.0
    tmp = tempfile.mkdtemp(prefix='silo-seg-eval-cv-')
    for num, path in files:
        t0 = time.thread_time()
        img = cv2.imread(path)
        t1 = time.thread_time()
        m = sub.apply(img)
        t2 = time.thread_time()
        t_decode += t1 - t0
        t_apply += t2 - t1
        out[num] = m == 255
        cv2.imwrite(os.path.join(tmp, 'mask_%06d.png' % num), m)
    shutil.rmtree(tmp)
    return out, t_apply, t_apply + t_decode


def run_silo(tool, data, args, files):
    """One run of silo-segment: (masks, segmentation seconds, seconds with decoding), from its --stats."""
    out = tempfile.mkdtemp(prefix='silo-seg-eval-')
    cmd = [tool, os.path.join(data, 'frames'), '-o', out, '--quiet', '--stats'] + args
    if shutil.which('taskset'):
        cmd = ['taskset', '-c', '0'] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit('silo-segment failed (%s):\n%s' % (' '.join(cmd), r.stderr))
    stats = dict(kv.split('=', 1) for kv in re.search(r'stats: (.*)', r.stderr).group(1).split())
    seg = float(stats['segment_s']) + float(stats['model_s'])
    masks = {num: read_gray(os.path.join(out, 'mask_%06d.png' % num)) > 0 for num, _ in files}
    shutil.rmtree(out)
    return masks, seg, seg + float(stats['decode_s'])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--data', default=os.path.join(os.path.dirname(ROOT), 'shared', 'data', 'video', 'cdnet-pedestrians'))
    ap.add_argument('--tool', default=os.path.join(ROOT, 'build', 'tools', 'silo-segment'))
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--write', metavar='MD', help='write the report (e.g. docs/segmentation.md)')
    ap.add_argument('--no-sweep', action='store_true', help='skip the parameter sensitivity table')
    a = ap.parse_args()
    if not os.path.isdir(os.path.join(a.data, 'frames')):
        sys.exit('no CDnet clip at %s (use --data)' % a.data)
    if not os.access(a.tool, os.X_OK):
        sys.exit('silo-segment not found at %s (build it, or use --tool)' % a.tool)

    if hasattr(os, 'sched_setaffinity'):
        os.sched_setaffinity(0, {0})  # OpenCV on the same core that silo-segment is pinned to
    scorer = Scorer(a.data)
    files = frame_files(a.data)
    plate = str(scorer.first - 1)  # the frames before the ROI show the empty scene
    silo_rows = [
        ('silo, batch (largest component, the paper)', []),
        ('silo, batch, all components', ['--keep', 'all']),
        ('silo, online (largest component)', ['--background', 'online']),
        ('silo, online, all components', ['--background', 'online', '--keep', 'all']),
        ('silo, plate: first %s frames (largest component)' % plate, ['--plate-frames', plate]),
        ('silo, plate: first %s frames, all components' % plate, ['--plate-frames', plate, '--keep', 'all']),
        ('silo, batch, all components, no graph cut', ['--keep', 'all', '--smoothness', '0']),
        ('silo, batch, all components, shadow suppression', ['--keep', 'all', '--shadows']),
    ]
    methods = [(label, ' '.join(args) or '(defaults)', lambda args=args: run_silo(a.tool, a.data, args, files))
               for label, args in silo_rows]
    for name, make in [('MOG2', cv2.createBackgroundSubtractorMOG2), ('KNN', cv2.createBackgroundSubtractorKNN)]:
        methods.append(('OpenCV %s BackgroundSubtractor%s, defaults' % (cv2.__version__, name), '',
                        lambda make=make: run_opencv(make, files)))
    # Round robin over the methods, --repeat times, keeping each one's fastest run: a change in the
    # machine's load during the benchmark then affects every method alike.
    best = {}
    for rep in range(a.repeat):
        for label, opts, run in methods:
            masks, seg, total = run()
            if label not in best:
                best[label] = [scorer.score(masks), scorer.score(masks, scorer.several)[2], scorer.false_blobs(masks),
                               seg, total]
            elif seg < best[label][3]:
                best[label][3:] = [seg, total]
            print('run %d/%d  %-55s %6.0f fps' % (rep + 1, a.repeat, label, len(files) / seg), flush=True)
    rows = []
    for label, opts, _ in methods:
        (p, r, f, iou), f1, blobs, seg, total = best[label]
        rows.append((label, opts, p, r, f, iou, f1, blobs, len(files) / seg, len(files) / total))

    table = ['| method | silo-segment options | precision | recall | F | IoU | F without the %d frames with two people '
             '| empty frames with a blob (of %d) | fps | fps with decode |' % (len(scorer.several), len(scorer.empty)),
             '|---|---|---|---|---|---|---|---|---|---|']
    for label, opts, p, r, f, iou, f1, blobs, fps, fps_dec in rows:
        table.append('| %s | %s | %.3f | %.3f | %.3f | %.3f | %.3f | %d | %.0f | %.0f |' %
                     (label, '`%s`' % opts if opts else '', p, r, f, iou, f1, blobs, fps, fps_dec))
    print('\n'.join(table))

    # How much the defaults matter: batch model, all components, one setting changed at a time.
    sweep = ['| change from the defaults | precision | recall | F | IoU |', '|---|---|---|---|---|']
    if not a.no_sweep:
        for args in [['--threshold', '5'], ['--threshold', '7'], ['--threshold', '8'], ['--threshold', '9'],
                     ['--smoothness', '0.5'], ['--smoothness', '2'], ['--noise-floor', '3,1.5'],
                     ['--noise-floor', '5,2.5'], ['--chroma-weight', '0.5'], ['--chroma-weight', '0']]:
            masks, _, _ = run_silo(a.tool, a.data, ['--keep', 'all'] + args, files)
            p, r, f, iou = scorer.score(masks)
            sweep.append('| `%s` | %.3f | %.3f | %.3f | %.3f |' % (' '.join(args), p, r, f, iou))
            print(sweep[-1], flush=True)
    if a.write:
        write_report(a.write, table, sweep, scorer, len(files), a.repeat)
        print('wrote', a.write)


def cpu_name():
    try:
        with open('/proc/cpuinfo') as f:
            for line in f:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or 'unknown CPU'


def write_report(path, table, sweep, scorer, nframes, repeat):
    template_path = os.path.join(ROOT, 'bench', 'segmentation.md.in')
    with open(template_path) as f:
        text = f.read()
    machine = '%s, %s, Python %s, NumPy %s, OpenCV %s; %s' % (
        cpu_name(), platform.system(), platform.python_version(), np.__version__, cv2.__version__,
        datetime.date.today().isoformat())
    text = (text.replace('@TABLE@', '\n'.join(table))
            .replace('@SWEEP@', '\n'.join(sweep) if len(sweep) > 2 else '(not run: --no-sweep)')
            .replace('@MACHINE@', machine)
            .replace('@FRAMES@', str(nframes))
            .replace('@FIRST@', str(scorer.first))
            .replace('@LAST@', str(scorer.last))
            .replace('@SCORED@', str(scorer.last - scorer.first + 1))
            .replace('@REPEAT@', str(repeat))
            .replace('@SEVERAL@', str(len(scorer.several)))
            .replace('@EMPTY@', str(len(scorer.empty))))
    tmp = path + '.tmp-%d' % os.getpid()
    with open(tmp, 'w') as f:
        f.write(text)
    os.replace(tmp, path)


if __name__ == '__main__':
    main()
