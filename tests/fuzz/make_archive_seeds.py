#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes the hand-made seeds of the checkpoint fuzzer into corpus/archive/: small archives
in the format of sdk/src/archive.cc (magic "XPLOREA1", u64 entry count, per entry u32 key
length, key, u8 type, u64 byte length, bytes; then the CRC-32 of everything before it;
little-endian), one of each entry type and the key names a real checkpoint has.
corpus/archive/tiny_run_step40.ckpt is a real checkpoint of a 40-step run."""
import os
import struct
import zlib

FLOATS, DOUBLES, U64S, STRING = 1, 2, 3, 4


def archive(entries):
    out = b"XPLOREA1" + struct.pack("<Q", len(entries))
    for key, kind, data in sorted(entries):
        k = key.encode()
        out += struct.pack("<I", len(k)) + k + struct.pack("<BQ", kind, len(data)) + data
    return out + struct.pack("<I", zlib.crc32(out) & 0xFFFFFFFF)


seeds = {
    "empty.xar": [],
    "one_of_each.xar": [
        ("a", FLOATS, struct.pack("<3f", 1.0, -2.5, 3.25)),
        ("b", DOUBLES, struct.pack("<2d", 0.5, 1e300)),
        ("c", U64S, struct.pack("<Q", 7)),
        ("d", STRING, b"hello"),
    ],
    "kernel.xar": [
        ("kernel/step", U64S, struct.pack("<Q", 300)),
        ("kernel/episodes", U64S, struct.pack("<Q", 2)),
        ("kernel/recent_returns", DOUBLES, struct.pack("<2d", -1200.0, -1100.0)),
        ("kernel/wall_seconds", DOUBLES, struct.pack("<d", 1.5)),
        ("kernel/warmup_rng", U64S, struct.pack("<2Q", 12345, 6)),
        ("actor0/obs", FLOATS, struct.pack("<3f", 0.1, 0.2, 0.3)),
    ],
    "empty_entries.xar": [("a", FLOATS, b""), ("kernel/step", STRING, b""), ("", U64S, b"")],
}
here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "archive")
os.makedirs(here, exist_ok=True)
for name, entries in seeds.items():
    with open(os.path.join(here, name), "wb") as f:
        f.write(archive(entries))
