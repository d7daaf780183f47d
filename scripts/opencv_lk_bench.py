#!/usr/bin/env python3
"""Tracker time per frame: ours against OpenCV's calcOpticalFlowPyrLK, same frames, same ROI.

Runs the Rust example `lk_frames` (renders the validation sine -- a speckled block moving
10 mm, 1 Hz, 375 mm from the camera -- saves the render window around the ROI as PNG, then
times our two trackers on the frames read back from those files), then tracks the same PNG
files with OpenCV and prints the ratio ours / OpenCV of the time per frame, measured in this
one run. Results go to target/bench/opencv_lk.json.

OpenCV set-up, as close to ours as its API allows: points on a grid whose winSize x winSize
windows tile the ROI, tracked against the reference frame (frame 0) with the previous frame's
flow as the initial guess (OPTFLOW_USE_INITIAL_FLOW), termination
(COUNT | EPS, 30, 0.01 px); a rigid motion (2-D Kabsch) fitted to the tracked points gives the
ROI's translation and rotation, converted to metres with the same calibration as ours
(cv2.undistortPoints, m = d Z / f). Both sides are single-threaded (cv2.setNumThreads(1)) and the
best of three passes is kept. The time counted for OpenCV is one calcOpticalFlowPyrLK call per
frame (its Python binding takes images, so it builds both pyramids and the reference's
derivatives inside the call); for ours Tracker::track.

Usage: scripts/opencv_lk_bench.py [--width 640 --height 480 --roi 96 --frames 1025 --rate 1024]
(MARTHS_LK_FRAMES=path/to/lk_frames uses a prebuilt example binary instead of cargo run.)
"""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def rigid_fit(src, dst):
    """Least-squares rotation + translation mapping src (N,2) onto dst (N,2) about src's mean."""
    cs, cd = src.mean(axis=0), dst.mean(axis=0)
    a, b = src - cs, dst - cd
    phi = np.arctan2(np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]), np.sum(a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]))
    return cd - cs, phi, cs


def opencv_track(frames, roi, win, levels, K, dist, distance_m):
    """Tracks the ROI through `frames`; returns (seconds per frame, x [m] per frame)."""
    x0, y0, w, h = roi
    n = max(1, w // win), max(1, h // win)
    xs_grid = x0 + (np.arange(n[0]) + 0.5) * w / n[0] - 0.5
    ys_grid = y0 + (np.arange(n[1]) + 0.5) * h / n[1] - 0.5
    ref_pts = np.array([[x, y] for y in ys_grid for x in xs_grid], np.float32).reshape(-1, 1, 2)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.01)
    centre = np.array([x0 + (w - 1) / 2.0, y0 + (h - 1) / 2.0])
    anchor_pts = np.array([centre, centre + [w / 2.0, 0.0]])

    def to_x(t, phi, cs):
        c, s = np.cos(phi), np.sin(phi)
        moved = (anchor_pts - cs) @ np.array([[c, s], [-s, c]]) + cs + t
        und = cv2.undistortPoints(np.vstack([anchor_pts, moved]).reshape(-1, 1, 2), K, dist).reshape(-1, 2)
        return distance_m * (und[2, 0] - und[0, 0])

    pts = ref_pts.copy()
    out = [0.0]
    elapsed = 0.0
    for f in frames[1:]:
        t0 = time.perf_counter()
        nxt, status, _ = cv2.calcOpticalFlowPyrLK(
            frames[0], f, ref_pts, pts.copy(), winSize=(win, win), maxLevel=levels,
            criteria=crit, flags=cv2.OPTFLOW_USE_INITIAL_FLOW)
        elapsed += time.perf_counter() - t0
        ok = status.ravel() == 1
        pts = nxt
        t, phi, cs = rigid_fit(ref_pts.reshape(-1, 2)[ok].astype(np.float64), nxt.reshape(-1, 2)[ok].astype(np.float64))
        out.append(to_x(t, phi, cs))
    return elapsed / (len(frames) - 1), np.array(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--roi", type=int, default=96)
    ap.add_argument("--frames", type=int, default=1025)
    ap.add_argument("--rate", type=float, default=1024.0)
    ap.add_argument("--out", default=str(ROOT / "target" / "bench"))
    args = ap.parse_args()
    out = Path(args.out)
    frames_dir = out / f"lk_frames_{args.width}x{args.height}_roi{args.roi}"
    env = dict(os.environ, XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp"))
    # MARTHS_LK_FRAMES: a prebuilt lk_frames binary (else cargo builds and runs it).
    prebuilt = os.environ.get("MARTHS_LK_FRAMES")
    cmd = [prebuilt] if prebuilt else ["cargo", "run", "--quiet", "--release", "-p", "marths-camera", "--example", "lk_frames", "--"]
    subprocess.run(cmd + [str(frames_dir), str(args.width), str(args.height), str(args.roi), str(args.frames), str(args.rate)],
                   check=True, cwd=ROOT, env=env)
    meta = json.loads((frames_dir / "meta.json").read_text())
    ours = json.loads((frames_dir / "ours.json").read_text())
    frames = [cv2.imread(str(frames_dir / f"frame_{k:06d}.png"), cv2.IMREAD_GRAYSCALE) for k in range(meta["frames"])]
    k = meta["intrinsics"]
    # The files hold the render window: shift the principal point into file coordinates.
    wx, wy = meta["window"][0], meta["window"][1]
    K = np.array([[k["fx"], 0, k["cx"] - wx], [0, k["fy"], k["cy"] - wy], [0, 0, 1]], np.float64)
    dist = np.array([k["k1"], k["k2"], k["p1"], k["p2"], k["k3"]], np.float64)
    truth = np.array(meta["truth_x_m"])
    cv2.setNumThreads(1)
    rows = []
    for win, levels in [(21, 0), (21, 3)]:
        best, xs = min((opencv_track(frames, meta["roi_in_file"], win, levels, K, dist, meta["distance_m"]) for _ in range(3)),
                       key=lambda r: r[0])
        rmse = float(np.sqrt(np.mean((xs - truth) ** 2)) * 1e3)
        rows.append({"config": f"winSize {win}, maxLevel {levels}", "ms_per_frame": best * 1e3, "rmse_mm": rmse})
    fastest = min(rows, key=lambda r: r["ms_per_frame"])
    ratio = ours["improved"]["ms_per_frame"] / fastest["ms_per_frame"]
    summary = {
        "frames": meta["frames"], "sensor": meta["sensor"], "window": meta["window"], "roi": meta["roi_in_file"],
        "adapter": meta["adapter"], "opencv_version": cv2.__version__,
        "ours_improved": {k: ours["improved"][k] for k in ("ms_per_frame", "rmse_mm")},
        "ours_seed_lk": {k: ours["seed-lk"][k] for k in ("ms_per_frame", "rmse_mm")},
        "opencv": rows,
        "tracker_vs_opencv_ratio": ratio,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "opencv_lk.json").write_text(json.dumps(summary, indent=2))
    print(f"{meta['frames']} frames, {meta['sensor'][0]}x{meta['sensor'][1]} sensor, ROI {args.roi} px, window {meta['window'][2]}x{meta['window'][3]}")
    print(f"{'tracker':34} {'ms/frame':>9} {'RMSE mm':>9}")
    print(f"{'ours improved (IC rigid)':34} {ours['improved']['ms_per_frame']:9.4f} {ours['improved']['rmse_mm']:9.5f}")
    print(f"{'ours seed-lk':34} {ours['seed-lk']['ms_per_frame']:9.4f} {ours['seed-lk']['rmse_mm']:9.5f}")
    for r in rows:
        print(f"{'OpenCV ' + r['config']:34} {r['ms_per_frame']:9.4f} {r['rmse_mm']:9.5f}")
    print(f"tracker_vs_opencv_ratio (ours improved / fastest OpenCV) = {ratio:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
