#!/usr/bin/env python3
"""Writes the seed corpora fuzz/corpus/<target>/ (small valid and near-valid inputs).

Run once from the repository root; scripts/fuzz.sh keeps what the fuzzer adds in the same folders
(only the seeds are meant to be kept in the repository). Needs only the standard library.
"""
import os
import random
import shutil
import struct
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "fuzz", "corpus")
rng = random.Random(8)


def out(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def png(w, h, bit_depth, colour_type, rows, extra_chunks=()):
    """A PNG from raw rows (filter byte 0 prepended here)."""
    def chunk(t, body):
        return struct.pack(">I", len(body)) + t + body + struct.pack(">I", zlib.crc32(t + body))
    raw = b"".join(b"\x00" + r for r in rows)
    ihdr = struct.pack(">IIBBBBB", w, h, bit_depth, colour_type, 0, 0, 0)
    body = b"".join(chunk(t, b) for t, b in extra_chunks)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + body + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))


# ---- depth PNGs: 16-bit greyscale (a person-like blob at 1.5 m before a wall at 3 m) ----------
def depth_rows(w, h):
    rows = []
    for y in range(h):
        r = b""
        for x in range(w):
            v = 1500 if abs(x - w // 2) < w // 6 and y > h // 4 else 3000
            r += struct.pack(">H", v if rng.random() > 0.05 else 0)
        rows.append(r)
    return rows

out("depth_png", "blob_64x48.png", png(64, 48, 16, 0, depth_rows(64, 48)))
out("depth_png", "tiny_8x8.png", png(8, 8, 16, 0, depth_rows(8, 8)))
out("depth_png", "grey8_wrong_kind.png", png(16, 12, 8, 0, [bytes(range(16))] * 12))
out("depth_png", "truncated.png", png(64, 48, 16, 0, depth_rows(64, 48))[:300])

# ---- colour PNGs: the 8-bit kinds read_colour_png converts, and a 16-bit one it refuses ------
rgb = [bytes(rng.randrange(256) for _ in range(32 * 3)) for _ in range(24)]
out("colour_png", "rgb_32x24.png", png(32, 24, 8, 2, rgb))
out("colour_png", "grey_32x24.png", png(32, 24, 8, 0, [r[:32] for r in rgb]))
out("colour_png", "rgba_16x12.png", png(16, 12, 8, 6, [r[:64] for r in rgb[:12]]))
out("colour_png", "grey_alpha_16x12.png", png(16, 12, 8, 4, [r[:32] for r in rgb[:12]]))
out("colour_png", "palette_16x12.png",
    png(16, 12, 8, 3, [bytes(b % 4 for b in r[:16]) for r in rgb[:12]],
        [(b"PLTE", bytes([0, 0, 0, 255, 0, 0, 0, 255, 0, 0, 0, 255]))]))
out("colour_png", "rgb16_wrong_kind.png", png(8, 6, 16, 2, [r[:48] for r in rgb[:6]]))

# ---- camera.yaml: the OpenCV form of docs/formats.md and the ROS forms of tests/data ---------
out("camera_yaml", "opencv.yaml", """%YAML:1.0
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 525., 0., 319.5, 0., 525., 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0.1, -0.2, 0., 0., 0.05 ]
depth_scale: 0.001
camera_height_m: 1.2
camera_pitch_deg: 5.0
fps: 30
""")
out("camera_yaml", "opencv_minimal.yaml", """%YAML:1.0
image_width: 320
image_height: 240
camera_matrix: { rows: 3, cols: 3, data: [ 262.5, 0., 159.5, 0., 262.5, 119.5, 0., 0., 1. ] }
""")
for name in sorted(os.listdir(os.path.join(ROOT, "tests", "data"))):
    if name.endswith(".yaml"):
        shutil.copy(os.path.join(ROOT, "tests", "data", name), os.path.join(CORPUS, "camera_yaml", name))

# ---- frames.csv ------------------------------------------------------------------------------
out("frames_csv", "plain.csv", "frame,timestamp_s\n0,0\n1,0.0333\n2,\n5,0.2\n")
out("frames_csv", "poses.csv", "\ufeffframe,timestamp_s,tx,ty,tz,qx,qy,qz,qw\n"
    "0,0.0,0,0,1.2,-0.7071068,0,0,0.7071068\n1,0.033,0.1,0,1.2,-0.7071068,0,0,0.7071068\n"
    "2,0.066,,,,,,,\r\n")

# ---- labels.jsonl ----------------------------------------------------------------------------
out("labels_jsonl", "full.jsonl",
    '{"frame": 12, "persons": [{"id": 1, "bbox": [100, 80, 60, 90], "position_m": [0.1, 2.0, 1.1], '
    '"orientation_deg": -30.0, "walking": true, "world_position_m": [1, 2, 1.1], '
    '"world_yaw_deg": 12.0, "joints": {"head": [0, 2, 1.6], "neck": [0, 2, 1.45]}, "gesture": 3}]}\n'
    '{"frame": 13, "persons": []}\n\n'
    '{"frame": 14, "persons": [{"id": 2, "bbox": null, "orientation_deg": 180}]}\r\n')

# ---- model files: small headers with tiny payloads (checksums are fixed up by the harness) ---
def model(magic, header, sections, version=1):
    text = magic + "\nversion %d\n" % version + "".join(header)
    for name, payload in sections:
        text += "payload_bytes %d\npayload_fnv1a64 %016x\n%s\n%s" % (
            len(payload), fnv(payload.encode()), name, payload)
    return text


def fnv(b):
    h = 14695981039346656037
    for c in b:
        h = ((h ^ c) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


svc = ("svm_type c_svc\nkernel_type linear\nnr_class 2\ntotal_sv 1\nrho 0.5\nlabel 1 -1\n"
       "nr_sv 1 0\nSV\n1 1:0.1 2:-0.2 3:0.3 4:0.4\n")
svr = "svm_type epsilon_svr\nkernel_type linear\nnr_class 2\ntotal_sv 1\nrho 0.5\nSV\n1 1:0.1 2:0.2 3:0.3 4:0.4\n"
with open(os.path.join(ROOT, "models", "detector.model"), "rb") as f:
    detector = f.read()
head = detector[:detector.index(b"libsvm\n")].decode()
det_header = head[head.index("window"):head.index("payload_bytes")]
# Detector format 2: the libsvm section, then box_regression (empty, or 4 rows of features + 1).
box = " ".join(["0.5"] * 5) + "\n"
out("detector_model", "tiny_window.model",
    model("orient-detector", ["window 8 8\ncell 4\nblock 8\nstride 4\nbins 9\ndepth_gain_per_m 150\n"
                              "background_margin_m 0.5\nreference_region 0.3 0.7 0.25 0.75\n"],
          [("libsvm", svc), ("box_regression", box * 4)], version=2))
out("detector_model", "shipped_header.model",
    model("orient-detector", [det_header], [("libsvm", svc), ("box_regression", "")], version=2))
out("detector_model", "shipped_truncated.model", detector[:4000])


def bmodel(magic, header, sections, version):
    """model() for sections of bytes (the binary ones)."""
    data = (magic + "\nversion %d\n" % version + "".join(header)).encode()
    for name, payload in sections:
        data += b"payload_bytes %d\npayload_fnv1a64 %016x\n%s\n" % (
            len(payload), fnv(payload), name.encode()) + payload
    return data


# The tiny layout (36 features) with a verifier of 2 components and 2 support vectors.
f32 = lambda values: b"".join(struct.pack("<f", v) for v in values)
projection = f32([0.1] * 36 + [1.0] * 36 + [1.0 / 6] * 72)
verifier_svm = f32([0.7, 0.5, 0.1, -0.1, -0.7, -0.5, -0.1, 0.1])
out("detector_model", "tiny_verifier.model",
    bmodel("orient-detector", ["window 8 8\ncell 4\nblock 8\nstride 4\nbins 9\n"
                               "depth_gain_per_m 150\nbackground_margin_m 0.5\n"
                               "reference_region 0.3 0.7 0.25 0.75\nverifier -0.6 2 2 2 0.05 0.1\n"],
           [("libsvm", svc.encode()), ("box_regression", b""),
            ("verifier_projection", projection), ("verifier_svm", verifier_svm)], version=2))
with open(os.path.join(ROOT, "models", "orientation.model"), "rb") as f:
    orientation = f.read(6000)
out("orientation_model", "hog_truncated.model", orientation)
# A whole format 2 HOG model on one component: the shipped layout, two support vectors, the
# binary sections (little-endian binary32; one byte per component of each support vector).
hog_head = orientation[orientation.index(b"window"):orientation.index(b"support_vectors")].decode()
hog = ("orient-orientation-hog\nversion 2\n" + hog_head.replace("components 48", "components 1") +
       "support_vectors 2\ngamma 0.01\nrho 0.1 -0.2\n").encode()
for name, payload in [("projection", struct.pack("<1010f", *[0.1] * 1010) +
                       struct.pack("<1010f", *[1.0] * 1010) + struct.pack("<1010f", *[0.03] * 1010)),
                      ("support-vectors", struct.pack("<2f", -1.0, 0.01) + bytes([0, 200])),
                      ("coefficients", struct.pack("<4f", 0.5, -0.5, 0.25, 0.75))]:
    hog += b"payload_bytes %d\npayload_fnv1a64 %016x\n%s\n" % (len(payload), fnv(payload),
                                                               name.encode()) + payload
out("orientation_model", "hog_tiny.model", hog)
out("orientation_model", "profile_svr.model",
    model("orient-orientation-profile",
          ["method svr\nc 1\nsvr_epsilon 0.1\nstd_deg 20\ntruncated_std_factor 2\ntraining_samples 10\n"
           "lines 1\nline_height_rel 0.5\nsamples_per_line 4\nmin_line_pixels 6\nband_m 0.3 0.5\n"
           "value_unit_m 0.1\nappend_widths_m 0\ntorso_region 0.25 0.75 0.4 0.85\n"
           "torso_centre_rel 0.67\nfront_quantile 0.05\nbackground_margin_m 0.4\n"
           "body_half_m 0.25 0.1\nmin_valid_pixels 10\nfeature_size 4\n"], [("libsvm", svr)]))

# ---- pipeline: tiles (byte 0 = width - 1, then uint16 LE) scaled up to 640x480 ---------------
def tile(w, h, f):
    return bytes([w - 1]) + b"".join(struct.pack("<H", f(x, y)) for y in range(h) for x in range(w))

out("pipeline", "person_40x30.bin",  # a head-and-torso blob at 1.5 m before a wall at 3.5 m
    tile(40, 30, lambda x, y: 1500 if (abs(x - 20) < 2 and 4 < y < 8) or (abs(x - 20) < 5 and y >= 8)
         else 3500))
out("pipeline", "zeros_8x6.bin", tile(8, 6, lambda x, y: 0))
out("pipeline", "noise_40x30.bin", tile(40, 30, lambda x, y: rng.randrange(65536)))
out("pipeline", "max_4x3.bin", tile(4, 3, lambda x, y: 65535))
