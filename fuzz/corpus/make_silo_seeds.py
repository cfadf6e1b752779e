#!/usr/bin/env python3
"""Write the seeds of fuzz/corpus/silo/ from real libraries built by silo-pack.

    python3 fuzz/corpus/make_silo_seeds.py BUILD_DIR/tools/silo-pack

Run from the repository root.  Three small real libraries are built from the
bundled mocap (few azimuths, a coarse pruning threshold, one thread so the
bytes do not depend on the machine's core count except for META's timings),
then cut and corrupted variants of the smallest.  The variants that must
pass the container's checks (to reach the library checks and the scan) get
their CRC-32s recomputed (zlib's CRC-32 is the one the format uses).
Layout: docs/silo-file-format.md and include/silo/library/silo_file.hpp.
"""
import os
import struct
import subprocess
import sys
import tempfile
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "silo")

HEADER = 64
ENTRY = 32


def build(pack, name, args):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "lib.silo")
        subprocess.run([pack, *args, "--threads", "1", "--quiet", "-o", path], check=True)
        with open(path, "rb") as f:
            data = f.read()
    write(name, data)
    return data


def write(name, data):
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)


def sections(d):
    table, = struct.unpack_from("<Q", d, 24)
    n, = struct.unpack_from("<I", d, 32)
    out = []
    for i in range(n):
        e = table + i * ENTRY
        tag, crc, off, size, count, stride = struct.unpack_from("<4sIQQII", d, e)
        out.append({"entry": e, "tag": tag, "offset": off, "size": size, "count": count, "stride": stride})
    return out


def fix_crcs(d):
    """Recompute every section CRC, the table CRC and the header CRC."""
    d = bytearray(d)
    table, = struct.unpack_from("<Q", d, 24)
    n, = struct.unpack_from("<I", d, 32)
    for s in sections(d):
        struct.pack_into("<I", d, s["entry"] + 4, zlib.crc32(d[s["offset"]:s["offset"] + s["size"]]))
    struct.pack_into("<I", d, 36, zlib.crc32(d[table:table + n * ENTRY]))
    struct.pack_into("<I", d, 60, zlib.crc32(d[:60]))
    return bytes(d)


def section(d, tag):
    return next(s for s in sections(d) if s["tag"] == tag)


def variants(d):
    # Container-level defects (CRCs left as they are: the first check that fails names it).
    write("invalid_empty.silo", b"")
    write("invalid_header_only.silo", d[:HEADER])
    write("invalid_truncated_half.silo", d[: len(d) // 2])
    write("invalid_truncated_last_byte.silo", d[:-1])
    write("invalid_trailing_byte.silo", d + b"\x00")
    flipped = bytearray(d)
    flipped[section(d, b"VIEW")["offset"] + 5] ^= 0x40
    write("invalid_view_bit_flip.silo", bytes(flipped))
    bad_magic = bytearray(d)
    bad_magic[1:5] = b"BVH "
    write("invalid_magic.silo", bytes(bad_magic))

    # Valid containers whose library is wrong (CRCs recomputed so the library checks run).
    lhdr = section(d, b"LHDR")["offset"]
    huge = bytearray(d)
    struct.pack_into("<III", huge, lhdr, 0x40000000, 4, 0)  # pose_count, views_per_pose, view_count (wraps)
    write("invalid_library_huge_counts.silo", fix_crcs(huge))
    nan = bytearray(d)
    struct.pack_into("<f", nan, section(d, b"POSE")["offset"] + 4 * 3, float("nan"))
    write("invalid_library_nan_parameter.silo", fix_crcs(nan))
    no_views = bytearray(d)
    s = section(d, b"VIEW")
    struct.pack_into("<I", no_views, s["entry"] + 24, s["count"] - 1)
    write("invalid_library_view_count.silo", fix_crcs(no_views))
    big_stride = bytearray(d)
    struct.pack_into("<I", big_stride, s["entry"] + 28, 0xFFFFFFFF)
    write("invalid_count_times_stride.silo", fix_crcs(big_stride))
    # Valid: extreme descriptor bytes (turning 255, border -128) still score within the maxima.
    extreme = bytearray(d)
    for v in range(s["count"]):
        base = s["offset"] + v * 248
        extreme[base:base + 128] = b"\xff" * 128 if v % 2 else b"\x00" * 128
        extreme[base + 128:base + 240] = b"\x80" * 112 if v % 2 else b"\x7f" * 112
    write("extreme_descriptors.silo", fix_crcs(extreme))
    # Neighbour table (NBRS): 16-byte header, then pose_count rows of (1 + K) u32.
    nb = section(d, b"NBRS")
    k, = struct.unpack_from("<I", d, nb["offset"])
    poses, = struct.unpack_from("<I", d, nb["offset"] + 4)
    row0 = nb["offset"] + 16
    past = bytearray(d)
    struct.pack_into("<II", past, row0, 1, poses)  # one neighbour, index == pose_count
    write("invalid_nbrs_index_past_pose_count.silo", fix_crcs(past))
    over = bytearray(d)
    struct.pack_into("<I", over, row0, k + 1)
    write("invalid_nbrs_count_over_k.silo", fix_crcs(over))
    # Valid: the smallest container, no sections at all.
    empty = bytearray(HEADER)
    empty[0:8] = b"\x89SILO\r\n\x1a"
    struct.pack_into("<HHIQQII", empty, 8, 1, 0, HEADER, HEADER, HEADER, 0, zlib.crc32(b""))
    struct.pack_into("<I", empty, 44, 64)
    write("no_sections.silo", fix_crcs(empty))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    pack = os.path.abspath(sys.argv[1])
    small = build(pack, "walk_02_01_2az.silo",
                  ["data/mocap/bvh/cgspeed-mb/02_01.bvh", "--azimuths", "2", "--threshold", "300"])
    build(pack, "run_09_06_3az_2el.silo",
          ["data/mocap/asf-amc/09/09_06.amc", "--azimuths", "3", "--elevations", "0,20", "--threshold", "250"])
    build(pack, "walk_02_01_8az.silo",
          ["data/mocap/bvh/cgspeed-mb/02_01.bvh", "--azimuths", "8", "--threshold", "120"])
    # As the files written before the NBRS section existed: a library without one still loads.
    build(pack, "walk_02_01_2az_no_nbrs.silo",
          ["data/mocap/bvh/cgspeed-mb/02_01.bvh", "--azimuths", "2", "--threshold", "300", "--neighbours", "0"])
    variants(small)
