#!/usr/bin/env python3
"""Writes a spectral OpenEXR of any size without ever holding the image (issue 11 §5).

    "$(scripts/python-env)" scripts/make_large_exr.py big.exr                       # 8192x8192, 81 bands: 21.7 GB
    "$(scripts/python-env)" scripts/make_large_exr.py small.exr --size 64x32 --bands 81

The file is a single-part scanline EXR, uncompressed, FLOAT channels `S0.<λ>nm` of the spectral
layout of Fichet, Pacanowski and Wilkie ("An OpenEXR Layout for Spectral Images", JCGT 10(3),
2021), bands of 5 nm centred on 380, 385, ... nm. The header, the offset table and each scanline
block are written by hand from the OpenEXR file layout ("The OpenEXR File Layout",
openexr.com/en/latest/OpenEXRFileLayout.html): for an uncompressed scanline file every block is one
line, `int32 y`, `int32 byte count`, then each channel's line of samples in the channel list's
(alphabetical) order. Only one scanline (W x bands floats) is ever in memory.

The scene is the seed scene's rainbow with a width: pixel (x, y) holds a Gaussian line of
σ = 10 nm centred on λc(x) = 380 + 420·x/W nm, scaled by (y + 0.5)/H, in W·m⁻²·sr⁻¹·nm⁻¹:

    L(x, y, λ) = (y + 0.5)/H · exp(-(λ - λc(x))² / (2·10²))

so any row is a multiple of row 0, which the writer computes once.
"""
import argparse
import os
import struct
import sys
import time

import numpy as np

FLOAT = 2  # OpenEXR pixel type
NO_COMPRESSION = 0
INCREASING_Y = 0
MAGIC = 20000630
SIGMA_NM = 10.0


def attribute(name, kind, value):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value


def channel_names(bands):
    return [f"S0.{380 + 5 * b:d},000000nm" for b in range(bands)]


def header(width, height, names):
    # Channel names of three-digit wavelengths sort like the wavelengths; the list must be sorted.
    assert names == sorted(names), "channel names must be in alphabetical order"
    channels = b"".join(n.encode() + b"\0" + struct.pack("<iB3xii", FLOAT, 0, 1, 1) for n in names) + b"\0"
    window = struct.pack("<iiii", 0, 0, width - 1, height - 1)
    text = b"".join(
        [
            attribute("channels", "chlist", channels),
            attribute("compression", "compression", bytes([NO_COMPRESSION])),
            attribute("dataWindow", "box2i", window),
            attribute("displayWindow", "box2i", window),
            attribute("lineOrder", "lineOrder", bytes([INCREASING_Y])),
            attribute("pixelAspectRatio", "float", struct.pack("<f", 1.0)),
            attribute("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0)),
            attribute("screenWindowWidth", "float", struct.pack("<f", 1.0)),
            attribute("spectralLayoutVersion", "string", b"1.0"),
            attribute("emissiveUnits", "string", b"W.m^-2.sr^-1"),
        ]
    )
    long_names = max(len(n) for n in names) > 31
    version = 2 | (0x400 if long_names else 0)
    return struct.pack("<ii", MAGIC, version) + text + b"\0"


def row_zero(width, bands):
    """Row 0's samples, channel-planar as a block stores them: shape (bands, width), float32."""
    centres = 380.0 + 420.0 * np.arange(width, dtype=np.float64) / width
    lam = 380.0 + 5.0 * np.arange(bands, dtype=np.float64)
    return np.exp(-((lam[:, None] - centres[None, :]) ** 2) / (2.0 * SIGMA_NM**2))


def write(path, width, height, bands):
    names = channel_names(bands)
    head = header(width, height, names)
    line_bytes = bands * width * 4
    block_bytes = 8 + line_bytes
    first_block = len(head) + 8 * height
    offsets = struct.pack(f"<{height}Q", *(first_block + y * block_bytes for y in range(height)))
    base = row_zero(width, bands)
    partial = path + ".partial"
    started = time.monotonic()
    with open(partial, "wb") as f:
        f.write(head)
        f.write(offsets)
        for y in range(height):
            line = (base * ((y + 0.5) / height)).astype("<f4")
            f.write(struct.pack("<ii", y, line_bytes))
            f.write(line.tobytes())
            if y % 1024 == 1023:
                done = (y + 1) * block_bytes / 1e9
                print(f"  {y + 1}/{height} lines, {done:.1f} GB, {time.monotonic() - started:.0f} s", file=sys.stderr)
    os.replace(partial, path)
    return first_block + height * block_bytes


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output")
    parser.add_argument("--size", default="8192x8192", help="WIDTHxHEIGHT (default 8192x8192)")
    parser.add_argument("--bands", type=int, default=81, help="5 nm bands from 380 nm (default 81: 380-780 nm)")
    parser.add_argument("--force", action="store_true", help="overwrite an existing output")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    if width < 1 or height < 1 or not 1 <= args.bands <= 124:
        parser.error("--size needs positive sides and --bands 1..124 (three-digit wavelengths up to 995 nm)")
    if os.path.exists(args.output) and not args.force:
        parser.error(f"{args.output} exists (use --force to overwrite)")
    size = write(args.output, width, height, args.bands)
    print(f"wrote {args.output}: {width}x{height}x{args.bands} FLOAT, {size / 1e9:.2f} GB ({size / 2**30:.2f} GiB)")


if __name__ == "__main__":
    sys.exit(main())
