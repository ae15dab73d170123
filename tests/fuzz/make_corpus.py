#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz targets (tests/fuzz/corpus/<target>/). Run once by hand
when the seeds change; the files are committed. Seeds: a tiny valid BAL scene and small broken
variants of it (each a class of error the reader must report), plain and bzip2-compressed."""
import bz2
import os

HERE = os.path.dirname(os.path.abspath(__file__))

# 2 cameras, 3 points, 4 observations; camera 0 at the origin, camera 1 shifted along x.
VALID = """2 3 4
0 0 -12.5 3.25
0 1 40.125 -7.5
1 1 38.0 -6.0
1 2 1e1 +2.5E0
0.0
0.0
0.0
0.0
0.0
0.0
500.0
0.0
0.0
0.01
-0.02
0.0
-1.0
0.0
0.0
520.0
1e-3
-1e-6
0.25
-0.0625
-10.0
-0.8
0.15
-10.5
0.2
-0.05
-9.75
"""

BROKEN = {
    "empty": "",
    "whitespace_only": " \n\t\r\n",
    "header_only": "2 3 4\n",
    "header_short": "2 3",
    "truncated_in_observations": VALID[:40],
    "truncated_in_cameras": VALID[: VALID.index("500.0")],
    "truncated_in_points": VALID[: VALID.rindex("-9.75")],
    "trailing_data": VALID + "1.0\n",
    "fewer_observations_than_header": VALID.replace("2 3 4", "2 3 5", 1),
    "more_observations_than_header": VALID.replace("2 3 4", "2 3 3", 1),
    "huge_counts": VALID.replace("2 3 4", "2147483647 2147483647 1000000000", 1),
    "count_beyond_int": VALID.replace("2 3 4", "2 3 99999999999", 1),
    "count_beyond_int64": VALID.replace("2 3 4", "2 3 99999999999999999999999", 1),
    "negative_count": VALID.replace("2 3 4", "-2 3 4", 1),
    "negative_index": VALID.replace("1 2 1e1", "-1 2 1e1", 1),
    "index_out_of_range": VALID.replace("1 2 1e1", "1 3 1e1", 1),
    "non_numeric": VALID.replace("40.125", "forty", 1),
    "float_index": VALID.replace("1 1 38.0", "1.0 1 38.0", 1),
    "hex_count": VALID.replace("2 3 4", "0x2 3 4", 1),
    "nan": VALID.replace("40.125", "nan", 1),
    "inf": VALID.replace("-0.0625", "-inf", 1),
    "out_of_double_range": VALID.replace("40.125", "1e999", 1),
    "zero_focal": VALID.replace("500.0", "0.0", 1),
    "negative_focal": VALID.replace("500.0", "-500.0", 1),
    "plus_minus": VALID.replace("3.25", "+-3.25", 1),
    "long_token": VALID.replace("40.125", "4" * 300, 1),
    "nul_bytes": "2 3 4\n\0\0\0\n",
    "crlf": VALID.replace("\n", "\r\n"),
}


def write(target, name, data):
    path = os.path.join(HERE, "corpus", target, name)
    with open(path, "wb") as f:
        f.write(data)


def main():
    seeds = {"valid": VALID}
    seeds.update(BROKEN)
    for name, text in seeds.items():
        data = text.encode("latin-1")
        write("read_bal_txt", name + ".txt", data)
        write("read_bal_bz2", name + ".mode0", b"\x00\x00\x00" + data)
    valid = VALID.encode()
    write("read_bal_txt", "valid.txt.bz2", bz2.compress(valid))
    write("read_bal_txt", "bz2_magic_only.bz2", b"BZh")
    write("read_bal_bz2", "valid.mode1", b"\x01\x80\x00" + valid)
    write("read_bal_bz2", "valid.mode2", b"\x02\x00\x30" + valid)
    write("read_bal_bz2", "valid.mode3", b"\x03\x00\x00" + bz2.compress(valid))
    write("read_bal_bz2", "concatenated.mode3", b"\x03\x00\x00" + bz2.compress(valid[:50]) +
          bz2.compress(valid[50:]))
    write("read_bal_bz2", "trailing_garbage.mode3", b"\x03\x00\x00" + bz2.compress(valid) + b"junk")
    write("read_bal_bz2", "empty_stream.mode3", b"\x03\x00\x00" + bz2.compress(b""))
    # validate_scene: FuzzedDataProvider bytes; a few fixed patterns to start from.
    write("validate_scene", "zeros", bytes(64))
    write("validate_scene", "ones", b"\xff" * 64)
    write("validate_scene", "ramp", bytes(range(256)))
    write("validate_scene", "text", valid)


if __name__ == "__main__":
    main()
