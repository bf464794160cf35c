"""Make head-gesture test media from one real portrait: nods, shakes and look-alikes.

Usage: make_head_media.py PORTRAIT OUT_DIR

A test-data tool (see ../shared/STACK-NOTES.md, "Test videos of head gestures"). MediaPipe Face
Mesh finds the portrait's 478 landmarks with their relative depth; the textured mesh is then
turned in 3-D about a neck pivot (pitch for a nod, yaw for a shake), re-projected and re-drawn
triangle by triangle over the photo, so that the face really turns. Look-alikes that must not
trigger: a single look aside, a single look down, a lean of the whole body (the picture rolls and
shifts), and a drift of the person across the frame (the picture slides back and forth).

For every sequence OUT_DIR gets, in pawlink-classify's input format (one JSON line a frame,
30 frames a second, coordinates normalised to a 480x360 frame):

- `<name>.keypoints.jsonl`: FaceDetector's 6 keypoints taken from the turned mesh;
- `<name>.mesh.jsonl`: the 478 turned mesh points;
- `<name>.detected.jsonl`: what MediaPipe FaceDetector finds in the rendered frames;

`face_mesh.json` holds the portrait's 478 mesh points (pixels, with MediaPipe's relative depth
in the same scale) for the gesture crate's own sequence generator (`pawlink_gestures::head_sim`),
and `manifest.json` lists the sequences with the command each should produce (STAND for a nod,
SIT for a shake, none otherwise). The browser tests' six videos (`nod`, `shake`, `look_aside`,
`look_down`, `lean`, `drift`) are also written as `<name>.y4m` for Chromium's fake camera.
Landmarks get a little noise (0.15 % of the frame, about what MediaPipe jitters) and the head a
slow sway of a degree or two, seeded, so the output is the same on every run.
"""

import json
import math
import multiprocessing
import os
import sys

import cv2
import mediapipe as mp
import numpy as np

WIDTH, HEIGHT, FPS = 480, 360, 30
# Source pixels shown in the frame: a 4:3 window around the face, scaled up to WIDTH x HEIGHT.
CROP_WIDTH = 270
NOISE = 0.0015
VIDEOS = ("nod", "shake", "look_aside", "look_down", "lean", "drift")
# FaceDetector's keypoints from the mesh: iris centres (refined mesh), nose tip, mouth centre,
# and the face sides at the ears.
RIGHT_IRIS, LEFT_IRIS, NOSE_TIP, UPPER_LIP, LOWER_LIP, RIGHT_SIDE, LEFT_SIDE = 468, 473, 1, 13, 14, 234, 454


def mesh_of(image):
    with mp.solutions.face_mesh.FaceMesh(static_image_mode=True, refine_landmarks=True, max_num_faces=1) as fm:
        found = fm.process(cv2.cvtColor(image, cv2.COLOR_BGR2RGB))
    if not found.multi_face_landmarks:
        sys.exit("no face found in the portrait")
    h, w = image.shape[:2]
    # Pixels; MediaPipe's z has the scale of x.
    return np.array([[p.x * w, p.y * h, p.z * w] for p in found.multi_face_landmarks[0].landmark])


def triangles_of(edges):
    neighbours = {}
    for a, b in edges:
        neighbours.setdefault(a, set()).add(b)
        neighbours.setdefault(b, set()).add(a)
    tris = set()
    for a, b in edges:
        for c in neighbours[a] & neighbours[b]:
            tris.add(tuple(sorted((a, b, c))))
    return np.array(sorted(tris))


def rotation(pitch, yaw):
    """Pitch (down positive) about x, then yaw about y; y points down, z away from the camera."""
    p, y = math.radians(pitch), math.radians(yaw)
    rx = np.array([[1, 0, 0], [0, math.cos(p), -math.sin(p)], [0, math.sin(p), math.cos(p)]])
    ry = np.array([[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]])
    return ry @ rx


class Scene:
    def __init__(self, image, mesh, tris):
        self.image = image
        self.mesh = mesh
        self.tris = tris
        eye_line = mesh[LEFT_SIDE] - mesh[RIGHT_SIDE]
        face_width = np.linalg.norm(eye_line[:2])
        sides = (mesh[RIGHT_SIDE] + mesh[LEFT_SIDE]) / 2
        # The head turns about the top of the neck: below the ears, at their depth.
        self.pivot = np.array([sides[0], sides[1] + 0.45 * face_width, sides[2]])
        hull = cv2.convexHull(mesh[:, :2].astype(np.float32)).astype(np.int32)
        mask = np.zeros(image.shape[:2], np.uint8)
        cv2.fillConvexPoly(mask, hull, 255)
        mask = cv2.dilate(mask, np.ones((9, 9), np.uint8))
        # The photo without its face, for the turned face to be drawn on.
        self.background = cv2.inpaint(image, mask, 7, cv2.INPAINT_TELEA)
        centre = mesh[:, :2].mean(0)
        crop_height = CROP_WIDTH * HEIGHT / WIDTH
        self.crop = np.array([centre[0] - CROP_WIDTH / 2, centre[1] - crop_height / 2])
        self.scale = WIDTH / CROP_WIDTH

    def turned(self, pitch, yaw):
        return (self.mesh - self.pivot) @ rotation(pitch, yaw).T + self.pivot

    def render(self, points):
        frame = self.background.copy()
        order = np.argsort(-points[self.tris][:, :, 2].mean(1))  # far triangles first
        for t in self.tris[order]:
            dst = points[t, :2].astype(np.float32)
            src = self.mesh[t, :2].astype(np.float32)
            area = (dst[1, 0] - dst[0, 0]) * (dst[2, 1] - dst[0, 1]) - (dst[2, 0] - dst[0, 0]) * (dst[1, 1] - dst[0, 1])
            area0 = (src[1, 0] - src[0, 0]) * (src[2, 1] - src[0, 1]) - (src[2, 0] - src[0, 0]) * (src[1, 1] - src[0, 1])
            if area * area0 <= 0:  # turned away from the camera
                continue
            x, y, w, h = cv2.boundingRect(dst)
            if w <= 0 or h <= 0:
                continue
            m = cv2.getAffineTransform(src, dst - np.float32([x, y]))
            patch = cv2.warpAffine(self.image, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
            mask = np.zeros((h, w), np.uint8)
            cv2.fillConvexPoly(mask, np.round(dst - np.float32([x, y])).astype(np.int32), 255, cv2.LINE_AA)
            x0, y0 = max(x, 0), max(y, 0)
            x1, y1 = min(x + w, frame.shape[1]), min(y + h, frame.shape[0])
            if x1 <= x0 or y1 <= y0:
                continue
            roi = frame[y0:y1, x0:x1]
            pm = mask[y0 - y:y1 - y, x0 - x:x1 - x, None].astype(np.float32) / 255
            roi[:] = (patch[y0 - y:y1 - y, x0 - x:x1 - x] * pm + roi * (1 - pm)).astype(np.uint8)
        return frame

    def view(self, roll, shift):
        """The camera's affine map from source pixels to frame pixels: a lean rolls the picture
        about the bottom of the frame, a drift slides it (shift in frame widths)."""
        s = self.scale
        to_frame = np.array([[s, 0, -s * self.crop[0] + shift * WIDTH], [0, s, -s * self.crop[1]], [0, 0, 1]])
        r = math.radians(roll)
        cx, cy = WIDTH / 2, HEIGHT * 1.2
        about = np.array([[math.cos(r), -math.sin(r), cx - cx * math.cos(r) + cy * math.sin(r)],
                          [math.sin(r), math.cos(r), cy - cx * math.sin(r) - cy * math.cos(r)], [0, 0, 1]])
        return (about @ to_frame)[:2]


def sway(rng, n):
    """A slow random sway of the head (degrees), a degree or two."""
    phase = rng.uniform(0, 2 * math.pi, 4)
    t = np.arange(n) / FPS
    return (0.8 * np.sin(2 * math.pi * 0.23 * t + phase[0]) + 0.5 * np.sin(2 * math.pi * 0.41 * t + phase[1]),
            0.8 * np.sin(2 * math.pi * 0.19 * t + phase[2]) + 0.5 * np.sin(2 * math.pi * 0.37 * t + phase[3]))


def smooth_step(x):
    x = min(max(x, 0.0), 1.0)
    return x * x * (3 - 2 * x)


def gesture(kind, freq, amplitude, cycles=2.0, still=1.2):
    """(pitch, yaw, roll, shift) per frame: `cycles` of a sine of peak-to-peak `amplitude`, after
    `still` seconds of a still face (the rules measure the landmark jitter for a second first)."""
    active = cycles / freq
    n = int((2 * still + active) * FPS)
    out = []
    for i in range(n):
        t = i / FPS - still
        a = amplitude / 2 * math.sin(2 * math.pi * freq * t) if 0 <= t <= active else 0.0
        out.append((a, 0, 0, 0) if kind == "nod" else (0, a, 0, 0))
    return out


def look(kind, angle, hold=1.0, move=0.45, still=0.6):
    """A single look aside or down: turn, hold, come back."""
    n = int((2 * still + 2 * move + hold) * FPS)
    out = []
    for i in range(n):
        t = i / FPS - still
        k = smooth_step(t / move) - smooth_step((t - move - hold) / move)
        a = angle * k
        out.append((a, 0, 0, 0) if kind == "down" else (0, a, 0, 0))
    return out


def lean(angle, seconds=3.5):
    """A lean of the body: the picture rolls to one side and back, with the head following."""
    n = int(seconds * FPS)
    return [(0, 0, angle * math.sin(math.pi * i / n), 0.04 * math.sin(math.pi * i / n)) for i in range(n)]


def drift(distance, freq, seconds=3.5):
    """The person drifting across the frame and back."""
    n = int(seconds * FPS)
    return [(0, 0, 0, distance / 2 * math.sin(2 * math.pi * freq * i / FPS)) for i in range(n)]


def sequences():
    seqs = []
    for kind, command in (("nod", "STAND"), ("shake", "SIT")):
        for freq in (1.0, 1.5, 2.0, 2.5):
            for amplitude in (10, 20, 30):
                seqs.append((f"{kind}_{freq:g}hz_{amplitude}deg", command, gesture(kind, freq, amplitude)))
    for angle in (20, 35):
        seqs.append((f"look_aside_{angle}deg", None, look("aside", angle)))
        seqs.append((f"look_aside_{angle}deg_other_way", None, look("aside", -angle)))
        seqs.append((f"look_down_{angle}deg", None, look("down", angle)))
    for angle in (8, 15):
        seqs.append((f"lean_{angle}deg", None, lean(angle)))
    for distance, freq in ((0.3, 0.4), (0.5, 0.8)):
        seqs.append((f"drift_{distance:g}_{freq:g}hz", None, drift(distance, freq)))
    # The six videos for the browser test, named plainly.
    seqs.append(("nod", "STAND", gesture("nod", 1.5, 20, cycles=2.0, still=1.0)))
    seqs.append(("shake", "SIT", gesture("shake", 1.5, 30, cycles=2.0, still=1.0)))
    # Chromium loops a fake-camera video: long still ends keep one look from running into the
    # next (two looks aside 1.5 s apart are a slow shake).
    seqs.append(("look_aside", None, look("aside", 30, still=1.6)))
    seqs.append(("look_down", None, look("down", 30, still=1.6)))
    seqs.append(("lean", None, lean(12)))
    seqs.append(("drift", None, drift(0.4, 0.5)))
    return seqs


def keypoints(points):
    eyes_r = points[RIGHT_IRIS]
    eyes_l = points[LEFT_IRIS]
    mouth = (points[UPPER_LIP] + points[LOWER_LIP]) / 2
    return np.array([eyes_r, eyes_l, points[NOSE_TIP], mouth, points[RIGHT_SIDE], points[LEFT_SIDE]])


def normalised(points_xy):
    return [[round(float(x) / WIDTH, 5), round(float(y) / HEIGHT, 5)] for x, y in points_xy]


def write_y4m(path, frames):
    with open(path, "wb") as f:
        f.write(f"YUV4MPEG2 W{WIDTH} H{HEIGHT} F{FPS}:1 Ip A1:1 C420jpeg\n".encode())
        for bgr in frames:
            yuv = cv2.cvtColor(bgr, cv2.COLOR_BGR2YUV_I420)
            f.write(b"FRAME\n" + yuv.tobytes())


# Each worker process's scene, output folder and face detector (`start_worker`).
SCENE = None
OUT_DIR = None
DETECTOR = None


def start_worker(image, mesh, tris, out_dir):
    """Set up a worker process (started fresh: MediaPipe's threads do not survive a fork)."""
    global SCENE, OUT_DIR, DETECTOR
    SCENE, OUT_DIR = Scene(image, mesh, tris), out_dir
    DETECTOR = mp.solutions.face_detection.FaceDetection(model_selection=0, min_detection_confidence=0.5)


def make_sequence(job):
    """Render sequence `job` = (index, (name, command, motion)) and write its files; its manifest
    entry and the landmark sources written."""
    index, (name, command, motion) = job
    scene, out_dir = SCENE, OUT_DIR
    rng = np.random.default_rng(1000 + index)
    sway_pitch, sway_yaw = sway(rng, len(motion))
    lines = {"keypoints": [], "mesh": [], "detected": []}
    frames = []
    for i, (pitch, yaw, roll, shift) in enumerate(motion):
        points = scene.turned(pitch + sway_pitch[i], yaw + sway_yaw[i])
        view = scene.view(roll, shift)
        on_frame = np.c_[points[:, :2], np.ones(len(points))] @ view.T
        source = scene.render(points)
        frame = cv2.warpAffine(source, view, (WIDTH, HEIGHT), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        frames.append(frame)
        t_ms = round(i * 1000 / FPS, 1)
        jitter = rng.normal(0, NOISE * WIDTH, on_frame.shape)
        noisy = on_frame + jitter
        lines["mesh"].append({"t_ms": t_ms, "face": normalised(noisy), "image_size": [WIDTH, HEIGHT]})
        lines["keypoints"].append({"t_ms": t_ms, "face": normalised(keypoints(noisy)), "image_size": [WIDTH, HEIGHT]})
        found = DETECTOR.process(cv2.cvtColor(frame, cv2.COLOR_BGR2RGB)).detections
        face = [] if not found else [[round(k.x, 5), round(k.y, 5)] for k in found[0].location_data.relative_keypoints]
        lines["detected"].append({"t_ms": t_ms, "face": face, "image_size": [WIDTH, HEIGHT]})
    for source, rows in lines.items():
        with open(os.path.join(out_dir, f"{name}.{source}.jsonl"), "w") as f:
            f.writelines(json.dumps(r) + "\n" for r in rows)
    if name in VIDEOS:
        write_y4m(os.path.join(out_dir, f"{name}.y4m"), frames)
    seen = sum(1 for r in lines["detected"] if r["face"])
    print(f"{name}: {len(motion)} frames, face detected in {seen}", flush=True)
    return {"name": name, "command": command, "frames": len(motion), "detected_frames": seen}, list(lines)


def main():
    portrait, out_dir = sys.argv[1], sys.argv[2]
    os.makedirs(out_dir, exist_ok=True)
    image = cv2.imread(portrait)
    if image is None:
        sys.exit(f"cannot read {portrait}")
    mesh = mesh_of(image)
    with open(os.path.join(out_dir, "face_mesh.json"), "w") as f:
        json.dump({"portrait": os.path.basename(portrait), "image_size": [image.shape[1], image.shape[0]],
                   "points": [[round(float(v), 3) for v in p] for p in mesh]}, f)
    tris = triangles_of(mp.solutions.face_mesh_connections.FACEMESH_TESSELATION)
    # The sequences are independent (each has its own seed): one process per core; the manifest
    # keeps the sequences' order.
    context = multiprocessing.get_context("spawn")
    with context.Pool(os.cpu_count() or 1, initializer=start_worker, initargs=(image, mesh, tris, out_dir)) as pool:
        made = pool.map(make_sequence, list(enumerate(sequences())), chunksize=1)
    manifest = [entry for entry, _ in made]
    sources = made[0][1]
    with open(os.path.join(out_dir, "manifest.json"), "w") as f:
        json.dump({"sources": sources, "sequences": manifest}, f, indent=1)


if __name__ == "__main__":
    main()
