#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz targets (tests/fuzz/corpus/<target>/). Run once by hand
when the seeds change; the files are committed. Seeds: a tiny valid BAL scene and small broken
variants of it (each a class of error the reader must report), plain and bzip2-compressed; for
bal_solve, bal_covariance and bal_colmap, scenes that solve: the tiny one and small rings of
cameras around a point cloud."""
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


def rotate(w, x):
    """Rodrigues: the rotation by angle-axis w applied to x."""
    import math
    theta = math.sqrt(sum(v * v for v in w))
    if theta == 0.0:
        return list(x)
    k = [v / theta for v in w]
    c, s = math.cos(theta), math.sin(theta)
    kx = [k[1] * x[2] - k[2] * x[1], k[2] * x[0] - k[0] * x[2], k[0] * x[1] - k[1] * x[0]]
    kd = sum(a * b for a, b in zip(k, x))
    return [x[i] * c + kx[i] * s + k[i] * kd * (1 - c) for i in range(3)]


def ring_scene(num_cameras=4, num_points=10, k1=-0.05, k2=0.002):
    """BAL cameras (looking down −z) on an arc around points near the origin; observations are
    the BAL projections, rounded to 0.01 px and offset by ±0.3 px so the solve has work to do."""
    import math
    cameras = []
    for i in range(num_cameras):
        a = 0.2 * (i - num_cameras / 2)
        cameras.append(([0.0, a, 0.0], [0.1 * i, -0.05 * i, -5.0], 500.0 + 5 * i))
    points = [[0.4 * math.cos(2.4 * j), 0.4 * math.sin(2.4 * j), 0.15 * (j % 3)]
              for j in range(num_points)]
    obs = []
    for i, (w, t, f) in enumerate(cameras):
        for j, X in enumerate(points):
            P = [a + b for a, b in zip(rotate(w, X), t)]
            p = [-P[0] / P[2], -P[1] / P[2]]
            r2 = p[0] ** 2 + p[1] ** 2
            d = f * (1 + k1 * r2 + k2 * r2 * r2)
            obs.append((i, j, round(d * p[0] + 0.3 * ((i + j) % 3 - 1), 2), round(d * p[1], 2)))
    lines = ["%d %d %d" % (num_cameras, num_points, len(obs))]
    lines += ["%d %d %r %r" % o for o in obs]
    for w, t, f in cameras:
        lines += [repr(v) for v in w + t + [f, k1, k2]]
    for X in points:
        lines += [repr(v) for v in X]
    return "\n".join(lines) + "\n"


def write(target, name, data):
    path = os.path.join(HERE, "corpus", target, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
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
    # bal_solve: scenes that solve (its size picks the parameterization; the ring in two sizes).
    write("bal_solve", "valid.txt", valid)
    write("bal_solve", "ring.txt", ring_scene().encode())
    write("bal_solve", "ring_undistorted.txt", ring_scene(5, 8, 0.0, 0.0).encode())
    # bal_covariance: the same scenes (its size picks the gauge too) and a three-camera ring.
    write("bal_covariance", "valid.txt", valid)
    write("bal_covariance", "ring.txt", ring_scene().encode())
    write("bal_covariance", "ring_undistorted.txt", ring_scene(5, 8, 0.0, 0.0).encode())
    write("bal_covariance", "ring_3x6.txt", ring_scene(3, 6).encode())
    # bal_colmap: scenes to convert to COLMAP and back.
    write("bal_colmap", "valid.txt", valid)
    write("bal_colmap", "ring.txt", ring_scene().encode())


if __name__ == "__main__":
    main()
