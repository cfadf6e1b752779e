#!/usr/bin/env python3
"""Contact sheet of silo-segment masks on the CASIA-B clips.

    python3 bench/segment_contact_sheet.py [--data DIR] [--tool PATH] [--write docs/segmentation-casia-contact.png]

Runs `silo-segment CLIP -o DIR --background plate:001-bkgrd-090.avi` on each
CASIA-B clip (default --data ../shared/data/video/casia-b beside the
checkout) and tiles the masks: one row per clip, twelve frames evenly spaced
over the part of the clip where the person is in view, at half resolution.
Masks only: the CASIA-B video is licensed for research use and must not be
redistributed, so no frame of it goes into the picture.  Needs python3 with
numpy and cv2 (Debian: python3-numpy, python3-opencv).
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

import cv2
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLIPS = ['001-nm-01-090', '001-bg-01-090', '001-cl-01-090', '002-nm-01-090']
PLATE = '001-bkgrd-090'
COLUMNS = 12


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--data', default=os.path.join(os.path.dirname(ROOT), 'shared', 'data', 'video', 'casia-b'))
    ap.add_argument('--tool', default=os.path.join(ROOT, 'build', 'tools', 'silo-segment'))
    ap.add_argument('--write', default=os.path.join(ROOT, 'docs', 'segmentation-casia-contact.png'))
    a = ap.parse_args()
    if not os.access(a.tool, os.X_OK):
        sys.exit('silo-segment not found at %s (build it, or use --tool)' % a.tool)
    rows = []
    for clip in CLIPS:
        out = tempfile.mkdtemp(prefix='silo-casia-')
        cmd = [a.tool, os.path.join(a.data, clip + '.avi'), '-o', out, '--quiet',
               '--background', 'plate:' + os.path.join(a.data, PLATE + '.avi')]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit('silo-segment failed: %s\n%s' % (' '.join(cmd), r.stderr))
        names = sorted(n for n in os.listdir(out) if n.endswith('.png'))
        masks = [cv2.imread(os.path.join(out, n), cv2.IMREAD_GRAYSCALE) for n in names]
        shutil.rmtree(out)
        present = [i for i, m in enumerate(masks) if np.count_nonzero(m) > 0]
        if not present:
            sys.exit('%s: every mask is empty' % clip)
        picks = np.linspace(present[0], present[-1], COLUMNS).round().astype(int)
        tiles = []
        for i in picks:
            t = cv2.resize(masks[i], (masks[i].shape[1] // 2, masks[i].shape[0] // 2), interpolation=cv2.INTER_AREA)
            t = (t > 127).astype(np.uint8) * 255
            t[:, -1] = 96  # a thin grey rule between tiles
            t[-1, :] = 96
            cv2.putText(t, str(i + 1), (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4, 160, 1, cv2.LINE_AA)
            tiles.append(t)
        label = np.zeros((18, COLUMNS * tiles[0].shape[1]), np.uint8)
        cv2.putText(label, '%s.avi (plate %s.avi), frames %d-%d of %d' % (clip, PLATE, picks[0] + 1, picks[-1] + 1,
                                                                          len(masks)),
                    (4, 13), cv2.FONT_HERSHEY_SIMPLEX, 0.42, 200, 1, cv2.LINE_AA)
        rows.append(np.vstack([label, np.hstack(tiles)]))
        print('%s: %d masks, %d with someone in them' % (clip, len(masks), len(present)))
    sheet = np.vstack(rows)
    tmp = a.write + '.tmp-%d.png' % os.getpid()
    cv2.imwrite(tmp, sheet, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    os.replace(tmp, a.write)
    print('wrote %s (%d x %d, %d bytes)' % (a.write, sheet.shape[1], sheet.shape[0], os.path.getsize(a.write)))


if __name__ == '__main__':
    main()
