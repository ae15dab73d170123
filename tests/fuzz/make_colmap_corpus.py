#!/usr/bin/env python3
"""Writes the seed corpus of the COLMAP fuzz targets (tests/fuzz/corpus/read_colmap_bin/,
read_colmap_txt/, read_colmap_rigs_bin/ and read_colmap_rigs_txt/). Run by hand when the seeds change; the files are committed. Each seed is a
three-file model in the container of colmap_fuzz_common.h:
  [u16 LE len(cameras)][u16 LE len(images)][cameras][images][points3D]
Seeds: a small valid model (COLMAP 3.8 layout), an empty one, and broken variants of it. The
rigs seeds are the rigs and frames files (COLMAP 3.12 layout) of that model, as
  [u16 LE len(rigs)][rigs][frames]
one rig per camera, a stereo rig with an IMU, and broken variants. The colmap_scene seeds are
text models that solve: small scenes of every supported camera model, shared and per image, and
variants (an unsupported camera used and unused, a focal length of zero, an image that sees
nothing, a point at a camera's centre, one behind a camera). Given the path of a built bal_tool
(`make_colmap_corpus.py build/apps/bal_tool`) it also writes the colmap_rig_scene seeds: models
with rigs that bal_tool generates, and variants (rig_scene_seeds)."""
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

# (camera_id, model_id, model_name, width, height, params)
CAMERAS = [(1, 2, "SIMPLE_RADIAL", 640, 480, [500.25, 320.0, 240.0, -0.015625]),
           (7, 1, "PINHOLE", 1024, 768, [800.5, 801.25, 512.125, 383.875])]
NONE = 2**64 - 1
# (image_id, qvec, tvec, camera_id, name, [(x, y, point3D_id)])
IMAGES = [(5, [0.9, 0.1, -0.3, 0.2], [1 / 3, -2.0, 0.5], 1, "a.jpg",
           [(10.5, 20.25, 10), (11.0, 12.0, NONE), (1e-300, -0.0, 3)]),
          (2, [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 7, "dir/b.png",
           [(100.125, 200.5, 10), (300.0, 400.0, 3)]),
          (9, [0.5, 0.5, 0.5, 0.5], [1e10, -1e-10, 3.0], 1, "c.jpg", [])]
# (point3D_id, xyz, rgb, error, [(image_id, point2D_idx)])
POINTS = [(10, [1.0, 2.0, 3.0], [255, 0, 17], 0.75, [(2, 0), (5, 0)]),
          (3, [-1 / 3, 0.1, 1e20], [1, 2, 3], -1.0, [(5, 2), (2, 1)]),
          (7, [0.0, 0.0, 0.0], [0, 0, 0], 0.0, [])]


def binary(cameras, images, points):
    c = struct.pack("<Q", len(cameras))
    for cid, mid, _, w, h, params in cameras:
        c += struct.pack("<IiQQ", cid, mid, w, h) + struct.pack("<%dd" % len(params), *params)
    i = struct.pack("<Q", len(images))
    for iid, q, t, cid, name, pts in images:
        i += struct.pack("<I4d3dI", iid, *q, *t, cid) + name.encode() + b"\0"
        i += struct.pack("<Q", len(pts))
        for x, y, pid in pts:
            i += struct.pack("<ddQ", x, y, pid)
    p = struct.pack("<Q", len(points))
    for pid, xyz, rgb, err, track in points:
        p += struct.pack("<Q3d3BdQ", pid, *xyz, *rgb, err, len(track))
        for iid, idx in track:
            p += struct.pack("<II", iid, idx)
    return [c, i, p]


def g17(v):
    return "%.17g" % v


def text(cameras, images, points):
    c = "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, " \
        "PARAMS[]\n# Number of cameras: %d\n" % len(cameras)
    for cid, _, name, w, h, params in cameras:
        c += " ".join([str(cid), name, str(w), str(h)] + [g17(v) for v in params]) + "\n"
    obs = sum(1 for im in images for k in im[5] if k[2] != NONE)
    i = ("# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, "
         "TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n# Number of images: %d, "
         "mean observations per image: %s\n") % (len(images),
                                                 g17(obs / len(images) if images else 0))
    for iid, q, t, cid, name, pts in images:
        i += " ".join([str(iid)] + [g17(v) for v in q + t] + [str(cid), name]) + "\n"
        i += " ".join("%s %s %s" % (g17(x), g17(y), "-1" if pid == NONE else pid)
                      for x, y, pid in pts) + "\n"
    p = ("# 3D point list with one line of data per point:\n#   POINT3D_ID, X, Y, Z, R, G, B, "
         "ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n# Number of points: %d, mean track length: "
         "%s\n") % (len(points), g17(obs / len(points) if points else 0))
    for pid, xyz, rgb, err, track in points:
        p += " ".join([str(pid)] + [g17(v) for v in xyz] + [str(v) for v in rgb] + [g17(err)])
        p += " " + " ".join("%d %d" % e for e in track) + "\n"
    return [s.encode("latin-1") for s in (c, i, p)]


def container(files):
    c, i, p = files
    return struct.pack("<HH", len(c), len(i)) + c + i + p


def write(target, name, files):
    path = os.path.join(HERE, "corpus", target, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(container(files) if isinstance(files, list) else files)


def changed(table, index, field, value):
    cams, ims, pts = [list(r) for r in CAMERAS], [list(r) for r in IMAGES], \
        [list(r) for r in POINTS]
    rows = {"c": cams, "i": ims, "p": pts}[table]
    rows[index][field] = value
    return cams, ims, pts


# Rigs and frames of the model above. Rig: (rig_id, [(type, id, pose or None)]), the first the
# reference sensor; frame: (frame_id, rig_id, qvec + tvec, [(type, sensor_id, data_id)]).
CAMERA, IMU = 0, 1
POSE = {iid: q + t for iid, q, t, *_ in IMAGES}
RIGS = [(1, [(CAMERA, 1, None)]), (7, [(CAMERA, 7, None)])]
FRAMES = [(5, 1, POSE[5], [(CAMERA, 1, 5)]), (2, 7, POSE[2], [(CAMERA, 7, 2)]),
          (9, 1, POSE[9], [(CAMERA, 1, 9)])]
STEREO_RIGS = [(3, [(CAMERA, 1, None), (CAMERA, 7, [0.5, -0.5, 0.5, 0.5, 0.1, 1e-17, -3.0]),
                    (IMU, 2, None)])]
STEREO_FRAMES = [(1, 3, POSE[5], [(CAMERA, 1, 5), (CAMERA, 7, 2), (IMU, 2, 77)]),
                 (4, 3, POSE[9], [(CAMERA, 1, 9)])]


def rigs_binary(rigs, frames):
    r = struct.pack("<Q", len(rigs))
    for rid, sensors in rigs:
        r += struct.pack("<II", rid, len(sensors))
        for k, (kind, sid, pose) in enumerate(sensors):
            r += struct.pack("<iI", kind, sid)
            if k > 0:
                r += struct.pack("<B", 0 if pose is None else 1)
                if pose is not None:
                    r += struct.pack("<7d", *pose)
    f = struct.pack("<Q", len(frames))
    for fid, rid, pose, data in frames:
        f += struct.pack("<II7dI", fid, rid, *pose, len(data))
        for kind, sid, did in data:
            f += struct.pack("<iIQ", kind, sid, did)
    return [r, f]


def rigs_text(rigs, frames):
    name = {CAMERA: "CAMERA", IMU: "IMU"}
    r = ("# Rig calib list with one line of data per calib:\n#   RIG_ID, NUM_SENSORS, "
         "REF_SENSOR_TYPE, REF_SENSOR_ID, SENSORS[] as (SENSOR_TYPE, SENSOR_ID, HAS_POSE, [QW, QX, "
         "QY, QZ, TX, TY, TZ])\n# Number of rigs: %d\n") % len(rigs)
    for rid, sensors in rigs:
        items = [str(rid), str(len(sensors))]
        for k, (kind, sid, pose) in enumerate(sensors):
            items += [name[kind], str(sid)]
            if k > 0:
                items += ["0"] if pose is None else ["1"] + [g17(v) for v in pose]
        r += " ".join(items) + "\n"
    f = ("# Frame list with one line of data per frame:\n#   FRAME_ID, RIG_ID, RIG_FROM_WORLD[QW, "
         "QX, QY, QZ, TX, TY, TZ], NUM_DATA_IDS, DATA_IDS[] as (SENSOR_TYPE, SENSOR_ID, "
         "DATA_ID)\n# Number of frames: %d\n") % len(frames)
    for fid, rid, pose, data in frames:
        items = [str(fid), str(rid)] + [g17(v) for v in pose] + [str(len(data))]
        for kind, sid, did in data:
            items += [name[kind], str(sid), str(did)]
        f += " ".join(items) + "\n"
    return [s.encode("latin-1") for s in (r, f)]


def rigs_container(files):
    r, f = files
    return struct.pack("<H", len(r)) + r + f


def write_rigs(target, name, files):
    path = os.path.join(HERE, "corpus", target, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as out:
        out.write(rigs_container(files) if isinstance(files, list) else files)


def rig_seeds():
    broken = {
        "missing_rig": (RIGS, [(5, 4, POSE[5], [(CAMERA, 1, 5)])] + FRAMES[1:]),
        "missing_image": (RIGS, FRAMES[:2] + [(9, 1, POSE[9], [(CAMERA, 1, 8)])]),
        "image_in_no_frame": (RIGS, FRAMES[:2]),
        "image_in_two_frames": (RIGS, FRAMES + [(6, 1, POSE[9], [(CAMERA, 1, 9)])]),
        "wrong_camera": (RIGS, FRAMES[:2] + [(9, 7, POSE[9], [(CAMERA, 7, 9)])]),
        "sensor_not_in_rig": (RIGS, FRAMES[:2] + [(9, 1, POSE[9], [(CAMERA, 7, 9)])]),
        "missing_camera": ([(1, [(CAMERA, 3, None)])] + RIGS[1:], FRAMES),
        "duplicate_rig": (RIGS + RIGS[:1], FRAMES),
        "duplicate_frame": (RIGS, FRAMES + FRAMES[:1]),
        "sensor_in_two_rigs": (RIGS + [(8, [(CAMERA, 7, None)])], FRAMES),
        "zero_frame_quaternion": (RIGS, [(5, 1, [0.0] * 7, [(CAMERA, 1, 5)])] + FRAMES[1:]),
        "nan_sensor_pose": ([(3, [(CAMERA, 1, None), (CAMERA, 7, [float("nan")] + [0.0] * 6)])],
                            STEREO_FRAMES),
    }
    for target, encode in (("read_colmap_rigs_bin", rigs_binary), ("read_colmap_rigs_txt", rigs_text)):
        write_rigs(target, "one_rig_per_camera", encode(RIGS, FRAMES))
        write_rigs(target, "stereo_rig_with_imu", encode(STEREO_RIGS, STEREO_FRAMES))
        write_rigs(target, "empty", encode([], []))
        write_rigs(target, "short_input", b"\x01")
        for name, (rigs, frames) in broken.items():
            write_rigs(target, name, encode(rigs, frames))
    r, f = rigs_binary(RIGS, FRAMES)
    write_rigs("read_colmap_rigs_bin", "truncated_frames", [r, f[:-5]])
    write_rigs("read_colmap_rigs_bin", "huge_sensor_count",
               [r[:12] + struct.pack("<I", 2**32 - 1) + r[16:], f])
    write_rigs("read_colmap_rigs_bin", "unknown_sensor_type", [r[:16] + struct.pack("<i", 5) + r[20:], f])
    write_rigs("read_colmap_rigs_bin", "trailing_data", [r, f + b"\0"])
    r, f = rigs_text(STEREO_RIGS, STEREO_FRAMES)
    write_rigs("read_colmap_rigs_txt", "unknown_sensor_name", [r.replace(b"IMU", b"LIDAR"), f])
    write_rigs("read_colmap_rigs_txt", "short_data_ids", [r, f.replace(b"CAMERA 1 9", b"CAMERA 1")])
    write_rigs("read_colmap_rigs_txt", "bad_has_pose", [r.replace(b"IMU 2 0", b"IMU 2 2"), f])


# Supported COLMAP camera models: (name, model_id, params for focal f and principal point c).
SCENE_CAMERAS = [
    ("SIMPLE_PINHOLE", 0, lambda f, c: [f, c, c]),
    ("PINHOLE", 1, lambda f, c: [f, f * 1.01, c, c * 0.75]),
    ("SIMPLE_RADIAL", 2, lambda f, c: [f, c, c, -0.02]),
    ("RADIAL", 3, lambda f, c: [f, c, c, -0.02, 0.003]),
    ("OPENCV", 4, lambda f, c: [f, f * 0.99, c, c * 0.75, -0.02, 0.003, 1e-4, -2e-4]),
    ("OPENCV_FISHEYE", 5, lambda f, c: [f, f * 0.99, c, c * 0.75, 0.02, -0.005, 1e-3, -2e-4]),
    ("FULL_OPENCV", 6, lambda f, c: [f, f * 0.99, c, c * 0.75, -0.02, 0.003, 1e-4, -2e-4,
                                     5e-4, 0.01, -1e-3, 2e-4]),
    ("FOV", 7, lambda f, c: [f, f * 0.99, c, c * 0.75, 0.5]),
    ("SIMPLE_RADIAL_FISHEYE", 8, lambda f, c: [f, c, c, 0.02]),
    ("RADIAL_FISHEYE", 9, lambda f, c: [f, c, c, 0.02, -0.005]),
    ("THIN_PRISM_FISHEYE", 10, lambda f, c: [f, f * 0.99, c, c * 0.75, 0.02, -0.005, 1e-4, -2e-4,
                                            1e-3, -2e-4, 4e-4, -2e-4]),
    ("RAD_TAN_THIN_PRISM_FISHEYE", 11, lambda f, c: [f, f * 0.99, c, c * 0.75, 0.02, -0.005, 1e-3,
                                                    -2e-4, 5e-5, -1e-5, 5e-4, -3e-4, 4e-4,
                                                    -2e-4, 3e-4, 1e-4]),
    ("SIMPLE_DIVISION", 12, lambda f, c: [f, c, c, -0.04]),
    ("DIVISION", 13, lambda f, c: [f, f * 0.99, c, c * 0.75, -0.04]),
    ("SIMPLE_FISHEYE", 14, lambda f, c: [f, c, c]),
    ("FISHEYE", 15, lambda f, c: [f, f * 0.99, c, c * 0.75]),
    ("EUCM", 16, lambda f, c: [f, f * 0.99, c, c * 0.75, 0.3, 1.0]),
]


def small_scene(model, shared, num_images=3, num_points=8):
    """A ring of images around points near the origin, looking at them; observations are the
    pinhole projections (the distortion is left out, so the solve has something to do)."""
    import math
    name, mid, params = model
    f, c = 400.0, 320.0
    cameras = [(1 if shared else k + 1, mid, name, 640, 480, params(f + 10 * k, c))
               for k in range(1 if shared else num_images)]
    points = [[0.3 * math.cos(2.4 * j), 0.3 * math.sin(2.4 * j), 0.1 * (j % 3)]
              for j in range(num_points)]
    images, tracks = [], [[] for _ in points]
    for i in range(num_images):
        a = 0.25 * (i - 1)  # rotation about y, camera 4 units from the origin
        q = [math.cos(a / 2), 0.0, math.sin(a / 2), 0.0]
        ca, sa = math.cos(a), math.sin(a)
        t = [0.05 * i, -0.02 * i, 4.0]
        keypoints = []
        for j, X in enumerate(points):
            P = [ca * X[0] + sa * X[2] + t[0], X[1] + t[1], -sa * X[0] + ca * X[2] + t[2]]
            keypoints.append((f * P[0] / P[2] + c + 0.3 * ((i + j) % 3 - 1),
                              f * P[1] / P[2] + c * 0.75, 100 + j))
            tracks[j].append((10 + i, j))
        images.append((10 + i, q, t, cameras[0 if shared else i][0], "im%d.jpg" % i, keypoints))
    pts = [(100 + j, X, [j, 2 * j, 3 * j], 0.5, tracks[j]) for j, X in enumerate(points)]
    return cameras, images, pts


def scene_seeds():
    for model in SCENE_CAMERAS:
        for shared in (True, False):
            write("colmap_scene", "%s_%s" % (model[0].lower(), "shared" if shared else "per_image"),
                  text(*small_scene(model, shared)))
    cams, ims, pts = small_scene(SCENE_CAMERAS[2], False)
    fisheye = lambda cid: (cid, 17, "EQUIRECTANGULAR", 640, 480, [640, 480])
    write("colmap_scene", "unsupported_used", text([fisheye(1)] + cams[1:], ims, pts))
    write("colmap_scene", "unsupported_unused", text(cams + [fisheye(9)], ims, pts))
    write("colmap_scene", "zero_focal_unused",
          text(cams + [(9, 2, "SIMPLE_RADIAL", 640, 480, [0.0, 320, 240, 0])], ims, pts))
    blind = [list(r) for r in ims]
    blind[0][5] = [(x, y, NONE) for x, y, _ in blind[0][5]]
    write("colmap_scene", "first_image_sees_nothing",
          text(cams, blind, [(p[0], p[1], p[2], p[3], [e for e in p[4] if e[0] != 10]) for p in pts]))
    at_centre = [list(r) for r in pts]
    at_centre[0][1] = [-0.05, 0.02, -4.0]  # image 11's centre (R = I): R·X + t = 0
    write("colmap_scene", "point_at_a_centre", text(cams, ims, at_centre))
    behind = [list(r) for r in pts]
    behind[1][1] = [0.0, 0.0, -9.0]
    write("colmap_scene", "point_behind", text(cams, ims, behind))
    write("colmap_scene", "small_model", text(CAMERAS, IMAGES, POINTS))
    write("colmap_scene", "empty_model", text([], [], []))


def rig_scene_seeds(bal_tool):
    """colmap_rig_scene's seeds: five-file text models (split_files<5>) that bal_tool generates
    with rigs of 1-3 cameras, and variants: two images of the reference camera in one frame, a
    rig camera without a pose in the rig, an image off its frame's pose, an image in no frame."""
    import subprocess
    import tempfile
    names = ["cameras.txt", "images.txt", "points3D.txt", "rigs.txt", "frames.txt"]

    def five(files):
        return struct.pack("<4H", *(len(f) for f in files[:4])) + b"".join(files)

    def put(name, files):
        path = os.path.join(HERE, "corpus", "colmap_rig_scene", name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as out:
            out.write(five(files))

    def generate(model, rig_cameras):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "m")
            subprocess.run([bal_tool, "generate", "--format=colmap", "--camera_model=" + model,
                            "--rig_cameras=%d" % rig_cameras,
                            "--num_cameras=%d" % (3 if rig_cameras < 3 else 2),
                            "--num_points=8", "--output_format=txt", "--output=" + out],
                           check=True, stdout=subprocess.DEVNULL)
            return compact([open(os.path.join(out, n), "rb").read() for n in names])

    def compact(files):
        """Under run_fuzzers.sh's -max_len=4096: no comment lines, keypoints and points rounded
        (the poses, which must compose to 1e-9, keep every digit)."""
        lines = [[l for l in f.split(b"\n") if l and not l.startswith(b"#")] for f in files]
        short = lambda v: b"%.6g" % float(v)
        for k in range(1, len(lines[1]), 2):  # images.txt: POINTS2D lines
            fields = lines[1][k].split(b" ")
            lines[1][k] = b" ".join(short(v) if n % 3 != 2 else v for n, v in enumerate(fields))
        for k, l in enumerate(lines[2]):  # points3D.txt: X Y Z and ERROR
            fields = l.split(b" ")
            for n in (1, 2, 3, 7):
                fields[n] = short(fields[n])
            lines[2][k] = b" ".join(fields)
        return [b"\n".join(l) + b"\n" for l in lines]

    for model in ("simple_pinhole", "pinhole", "simple_radial", "radial", "opencv",
                  "opencv_fisheye", "full_opencv", "fov", "simple_radial_fisheye",
                  "radial_fisheye", "thin_prism_fisheye", "rad_tan_thin_prism_fisheye",
                  "simple_division", "division", "simple_fisheye", "fisheye", "eucm"):
        for rig_cameras in (1, 2, 3):
            put("%s_rig%d" % (model, rig_cameras), generate(model, rig_cameras))
    c, i, p, r, f = generate("simple_radial", 1)
    rows = f.split(b"\n")[:-1]  # compact: no comments, one line per record
    # Frame 2's image joins frame 1 at frame 1's pose.
    first, second = rows[0].split(b" "), rows[1].split(b" ")
    merged = first[:9] + [b"2"] + first[10:] + second[10:]
    joined = b"\n".join([b" ".join(merged)] + rows[2:]) + b"\n"
    image_lines = i.split(b"\n")
    at = [k for k, l in enumerate(image_lines) if k % 2 == 0 and l.startswith(b"2 ")][0]
    pose = first[2:9]
    image_lines[at] = b" ".join([b"2"] + pose + image_lines[at].split(b" ")[8:])
    put("two_images_one_frame", [c, b"\n".join(image_lines), p, r, joined])
    c, i, p, r, f = generate("simple_radial", 2)
    rig = r.split(b"\n")[0].split(b" ")
    put("rig_camera_without_pose", [c, i, p, b" ".join(rig[:6] + [b"0"]) + b"\n", f])
    lines = i.split(b"\n")
    at = [k for k, l in enumerate(lines) if k % 2 == 0 and l.startswith(b"4 ")][0]
    fields = lines[at].split(b" ")
    fields[5] = g17(float(fields[5]) + 1e-6).encode()
    lines[at] = b" ".join(fields)
    put("image_off_its_frame", [c, b"\n".join(lines), p, r, f])
    rows = f.split(b"\n")[:-1]
    last = rows[-1].split(b" ")
    last = last[:9] + [b"1"] + last[10:13]
    put("image_in_no_frame", [c, i, p, r, b"\n".join(rows[:-1] + [b" ".join(last)]) + b"\n"])


def main():
    valid_bin = binary(CAMERAS, IMAGES, POINTS)
    valid_txt = text(CAMERAS, IMAGES, POINTS)
    semantic = {
        "track_missing_image": changed("p", 0, 4, [(2, 0), (4, 0)]),
        "track_index_out_of_range": changed("p", 1, 4, [(5, 3), (2, 1)]),
        "keypoint_missing_point": changed("i", 1, 5, [(100.125, 200.5, 99), (300.0, 400.0, 3)]),
        "duplicate_camera_id": changed("c", 1, 0, 1),
        "duplicate_image_id": changed("i", 2, 0, 5),
        "duplicate_point_id": changed("p", 2, 0, 10),
        "missing_camera": changed("i", 1, 3, 4),
        "zero_quaternion": changed("i", 1, 1, [0.0, 0.0, 0.0, 0.0]),
        "nan_xyz": changed("p", 1, 1, [float("nan"), 0.1, 1.0]),
        "inf_param": changed("c", 0, 5, [500.25, float("inf"), 240.0, -0.015625]),
        "empty_name": changed("i", 2, 4, ""),
        "space_in_name": changed("i", 2, 4, "c d.jpg"),
    }
    # Binary seeds.
    write("read_colmap_bin", "valid", valid_bin)
    write("read_colmap_bin", "empty_model", binary([], [], []))
    write("read_colmap_bin", "empty_files", [b"", b"", b""])
    write("read_colmap_bin", "short_input", b"\x01")
    for name, tables in semantic.items():
        write("read_colmap_bin", name, binary(*tables))
    c, i, p = valid_bin
    write("read_colmap_bin", "truncated_camera", [c[:-3], i, p])
    write("read_colmap_bin", "truncated_name", [c, i[:i.index(b"c.jpg") + 2], p])
    write("read_colmap_bin", "truncated_track", [c, i, p[:-5]])
    write("read_colmap_bin", "huge_counts", [struct.pack("<Q", 2**62) + c[8:], i, p])
    at = i.index(b"a.jpg\0") + 6  # image 5's num_points2D
    write("read_colmap_bin", "huge_points2D", [c, i[:at] + struct.pack("<Q", 2**63) + i[at + 8:], p])
    write("read_colmap_bin", "unknown_model", [c[:12] + struct.pack("<i", 18) + c[16:], i, p])
    write("read_colmap_bin", "trailing_data", [c, i, p + b"\0"])
    # Text seeds.
    write("read_colmap_txt", "valid", valid_txt)
    write("read_colmap_txt", "empty_model", text([], [], []))
    write("read_colmap_txt", "empty_files", [b"", b"", b""])
    write("read_colmap_txt", "short_input", b"\x01")
    write("read_colmap_txt", "crlf", [s.replace(b"\n", b"\r\n") for s in valid_txt])
    for name, tables in semantic.items():
        write("read_colmap_txt", name, text(*tables))
    c, i, p = valid_txt
    write("read_colmap_txt", "unknown_model_name", [c.replace(b"PINHOLE", b"PINHOLEX"), i, p])
    write("read_colmap_txt", "extra_param", [c.replace(b"383.875", b"383.875 1"), i, p])
    write("read_colmap_txt", "missing_points2D_line", [c, i[:-1], p])
    write("read_colmap_txt", "odd_track", [c, i, p.replace(b"2 0 5 0", b"2 0 5")])
    write("read_colmap_txt", "bad_number", [c, i.replace(b"10.5", b"1O.5"), p])
    write("read_colmap_txt", "trailing_garbage", [c + b"garbage\n", i, p])
    write("read_colmap_txt", "rgb_out_of_range", [c, i, p.replace(b"255 0 17", b"256 0 17")])
    rig_seeds()
    scene_seeds()
    if len(sys.argv) > 1:
        rig_scene_seeds(sys.argv[1])


if __name__ == "__main__":
    main()
