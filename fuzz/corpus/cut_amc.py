#!/usr/bin/env python3
"""Cut an AMC file down to its first N frames, byte for byte otherwise.

    cut_amc.py SOURCE.amc N > seed.amc

The header (comments and ':' keywords) and the lines of frames 1..N are
copied unchanged, line endings included.  Used to make the fuzz seed corpus
from the CMU files (see README.md).
"""
import re
import sys


def main() -> int:
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    src, n = sys.argv[1], int(sys.argv[2])
    out = []
    for line in open(src, "rb").read().splitlines(keepends=True):
        m = re.match(rb"\s*(\d+)\s*$", line)
        if m and int(m.group(1)) > n:
            break
        out.append(line)
    sys.stdout.buffer.write(b"".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
