#!/usr/bin/env python3
"""Write the generated seeds of fuzz/corpus/image/ and fuzz/corpus/y4m/.

    python3 fuzz/corpus/make_image_y4m_seeds.py [--jpeg]

Every seed is a tiny picture made here from a formula (no third-party image):
PNG (grey, grey+alpha, RGB, RGBA, palette, 16-bit, interlaced), PGM/PPM
(binary and ASCII), BMP, TGA, and, with --jpeg and ffmpeg installed, two
JPEGs encoded by ffmpeg from the PPM.  y4m clips cover every colour space the
reader supports, odd sizes, frame parameters, full range, and several frames.
Running it again rewrites the same bytes (the JPEGs depend on ffmpeg's
version; they are kept in the repository as made).
"""
import os
import struct
import subprocess
import sys
import tempfile
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def pixel(x, y, c):
    return (x * 37 + y * 91 + c * 53 + (x * y) % 7 * 11) & 0xFF


def write(folder, name, data):
    os.makedirs(os.path.join(HERE, folder), exist_ok=True)
    with open(os.path.join(HERE, folder, name), "wb") as f:
        f.write(data)


def chunk(tag, body):
    return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)


def png(w, h, color_type, bit_depth=8, palette=None, interlace=0, trns=None):
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[color_type]
    bpp = channels * bit_depth // 8
    rows = b""
    def row(y, xs):
        out = bytearray()
        for x in xs:
            for c in range(channels):
                v = pixel(x, y, c)
                if color_type == 3:
                    v %= len(palette) // 3
                if bit_depth == 16:
                    out += struct.pack(">H", v * 257)
                else:
                    out.append(v)
        return bytes(out)
    if interlace:
        # Adam7 passes (start x, start y, step x, step y)
        passes = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]
        for sx, sy, dx, dy in passes:
            xs = list(range(sx, w, dx))
            if not xs:
                continue
            for y in range(sy, h, dy):
                rows += b"\x00" + row(y, xs)
    else:
        for y in range(h):
            rows += b"\x00"
            rows += row(y, range(w))
    ihdr = struct.pack(">IIBBBBB", w, h, bit_depth, color_type, 0, 0, interlace)
    out = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
    if palette:
        out += chunk(b"PLTE", palette)
    if trns is not None:
        out += chunk(b"tRNS", trns)
    out += chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")
    return out


def pnm(w, h, kind):
    channels = 1 if kind in ("P2", "P5") else 3
    head = f"{kind}\n# silo fuzz seed\n{w} {h}\n255\n".encode()
    if kind in ("P5", "P6"):
        body = bytes(pixel(x, y, c) for y in range(h) for x in range(w) for c in range(channels))
    else:
        body = "\n".join(" ".join(str(pixel(x, y, c)) for x in range(w) for c in range(channels))
                         for y in range(h)).encode() + b"\n"
    return head + body


def bmp(w, h):
    row_bytes = (w * 3 + 3) // 4 * 4
    pix = b""
    for y in reversed(range(h)):
        r = bytes(v for x in range(w) for v in (pixel(x, y, 2), pixel(x, y, 1), pixel(x, y, 0)))
        pix += r + b"\x00" * (row_bytes - len(r))
    info = struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, len(pix), 2835, 2835, 0, 0)
    head = b"BM" + struct.pack("<IHHI", 14 + len(info) + len(pix), 0, 0, 14 + len(info))
    return head + info + pix


def tga(w, h):
    head = struct.pack("<BBBHHBHHHHBB", 0, 0, 2, 0, 0, 0, 0, 0, w, h, 24, 0x20)
    return head + bytes(v for y in range(h) for x in range(w) for v in (pixel(x, y, 2), pixel(x, y, 1), pixel(x, y, 0)))


def images(jpeg):
    write("image", "png_grey_5x4.png", png(5, 4, 0))
    write("image", "png_grey_alpha_3x3.png", png(3, 3, 4))
    write("image", "png_rgb_7x5.png", png(7, 5, 2))
    write("image", "png_rgba_4x4.png", png(4, 4, 6))
    write("image", "png_rgb16_3x2.png", png(3, 2, 2, bit_depth=16))
    write("image", "png_palette_6x3.png", png(6, 3, 3, palette=bytes(range(0, 48)), trns=b"\x00\x80"))
    write("image", "png_interlaced_9x9.png", png(9, 9, 2, interlace=1))
    write("image", "png_1x1.png", png(1, 1, 0))
    write("image", "pgm_binary_6x4.pgm", pnm(6, 4, "P5"))
    write("image", "pgm_ascii_3x2.pgm", pnm(3, 2, "P2"))
    write("image", "ppm_binary_5x3.ppm", pnm(5, 3, "P6"))
    write("image", "ppm_ascii_2x2.ppm", pnm(2, 2, "P3"))
    write("image", "bmp_rgb_5x3.bmp", bmp(5, 3))
    write("image", "tga_rgb_4x2.tga", tga(4, 2))
    if jpeg:
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "in.ppm")
            with open(src, "wb") as f:
                f.write(pnm(16, 8, "P6"))
            for name, extra in (("jpeg_baseline_16x8.jpg", []), ("jpeg_444_16x8.jpg", ["-pix_fmt", "yuvj444p"])):
                out = os.path.join(d, name)
                subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-i", src, *extra, "-q:v", "5", out], check=True)
                with open(out, "rb") as f:
                    write("image", name, f.read())


def y4m(w, h, chroma, frames, header_extra="", frame_params=""):
    cw, ch = w, h
    if chroma.startswith("420"):
        cw, ch = (w + 1) // 2, (h + 1) // 2
    elif chroma == "422":
        cw = (w + 1) // 2
    planes = 1 if chroma == "mono" else 3
    tag = "" if chroma == "" else f" C{chroma}"
    out = f"YUV4MPEG2 W{w} H{h} F25:1 Ip A1:1{tag}{header_extra}\n".encode()
    for k in range(frames):
        out += b"FRAME" + frame_params.encode() + b"\n"
        out += bytes(pixel(x + k, y, 0) for y in range(h) for x in range(w))
        for p in range(1, planes):
            out += bytes(pixel(x, y + k, p) for y in range(ch) for x in range(cw))
    return out


def clips():
    write("y4m", "c420jpeg_4x4_2f.y4m", y4m(4, 4, "420jpeg", 2))
    write("y4m", "c420_default_5x3_1f.y4m", y4m(5, 3, "", 1))
    write("y4m", "c420mpeg2_3x3_1f.y4m", y4m(3, 3, "420mpeg2", 1))
    write("y4m", "c420paldv_2x2_1f.y4m", y4m(2, 2, "420paldv", 1))
    write("y4m", "c422_5x2_2f.y4m", y4m(5, 2, "422", 2))
    write("y4m", "c444_3x2_3f_full_range.y4m", y4m(3, 2, "444", 3, " XCOLORRANGE=FULL XYSCSS=444"))
    write("y4m", "cmono_4x3_2f.y4m", y4m(4, 3, "mono", 2))
    write("y4m", "c420_frame_params_2x2_2f.y4m", y4m(2, 2, "420", 2, frame_params=" Ip XFOO=1"))
    write("y4m", "c444_1x1_0f.y4m", y4m(1, 1, "444", 0))
    # Cut: the second frame stops half way.
    write("y4m", "invalid_truncated_frame.y4m", y4m(4, 4, "420jpeg", 2)[:-10])
    # Two streams glued together (cat a.y4m b.y4m), the second of another size: the reader
    # names the second header where frame 2 should begin.
    write("y4m", "invalid_second_header_resized.y4m", y4m(4, 2, "mono", 1) + y4m(8, 4, "mono", 1))


if __name__ == "__main__":
    images("--jpeg" in sys.argv[1:])
    clips()
