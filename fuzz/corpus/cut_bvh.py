#!/usr/bin/env python3
"""Cut a BVH file down to its first N frames, byte for byte otherwise.

    cut_bvh.py SOURCE.bvh N > seed.bvh

Everything up to and including the "Frame Time:" line is copied unchanged
(line endings, tabs and spacing included) except the count after "Frames:",
which becomes N; then the first N frame lines are copied unchanged.  Used to
make the fuzz seed corpus from the CMU files (see README.md).
"""
import re
import sys


def main() -> int:
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    src, n = sys.argv[1], int(sys.argv[2])
    data = open(src, "rb").read()
    lines = data.splitlines(keepends=True)  # keeps CR, LF and CRLF as found
    out = []
    i = 0
    while i < len(lines):
        line = lines[i]
        i += 1
        if re.match(rb"\s*Frames\s*:", line):
            line = re.sub(rb"(Frames\s*:\s*)\d+", lambda m: m.group(1) + str(n).encode(), line, count=1)
        out.append(line)
        if re.match(rb"\s*Frame\s+Time\s*:", line):
            break
    else:
        sys.stderr.write(f"{src}: no 'Frame Time:' line\n")
        return 1
    out.extend(lines[i:i + n])
    sys.stdout.buffer.write(b"".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
