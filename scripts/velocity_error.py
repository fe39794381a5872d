#!/usr/bin/env python3
"""Per-frame velocity of an aware-mode run against the simulator's dense ground truth.

usage: velocity_error.py RUN_DIR DATASET_DIR [--readout S] [--anchor S]

RUN_DIR holds frames.csv (v_x..w_z: the tracked velocity in the first-row camera per second, v in
keyframe units); DATASET_DIR holds groundtruth_dense.txt (TUM, camera-to-world, every 1 ms). The
truth is the mean velocity over each frame's readout [t, t + t_r] in the first-row camera, the
quantity the tracker's constant-velocity model estimates (tracking/rs_projection.h). Printed: the
angular velocity error |w - w_true| (deg/s) and the cosine between the translational velocities
(scale-free: v is in keyframe units) over the tracked frames, median and 90th percentile.
With --anchor S the same is printed, over the dataset's frames (groundtruth.txt), for the ground
truth's own mean velocity from S seconds before the frame (what a motion prior tied to an anchor that far back pulls towards, with exact poses)
and for its linear trend from the interval before (RsSE3Tracker::Options::motion_prior_trend = 1).
"""
import argparse
import bisect
import csv
import math
import os
import statistics


def quat_to_mat(q):
    x, y, z, w = q
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def mat_t(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat_vec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def so3_log(r):
    c = max(-1.0, min(1.0, (r[0][0] + r[1][1] + r[2][2] - 1) / 2))
    th = math.acos(c)
    axis = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]]
    s = th / (2 * math.sin(th)) if th > 1e-9 else 0.5
    return [s * a for a in axis]


def read_tum(path):
    ts, poses = [], []
    with open(path) as f:
        for line in f:
            if line.startswith('#') or not line.strip():
                continue
            v = [float(x) for x in line.split()]
            ts.append(v[0])
            poses.append((quat_to_mat(v[4:8]), v[1:4]))
    return ts, poses


def so3_exp(w):
    th = math.sqrt(sum(x * x for x in w))
    k = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
    k2 = mat_mul(k, k)
    a = math.sin(th) / th if th > 1e-9 else 1.0
    b = (1 - math.cos(th)) / (th * th) if th > 1e-9 else 0.5
    return [[(i == j) + a * k[i][j] + b * k2[i][j] for j in range(3)] for i in range(3)]


def pose_at(ts, poses, t):
    """Interpolated between the 1 ms samples: SLERP on rotation, a line on the centre."""
    i = bisect.bisect_left(ts, t)
    i = max(1, min(i, len(ts) - 1))
    t0, t1 = ts[i - 1], ts[i]
    a = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
    r0, r1 = poses[i - 1][0], poses[i][0]
    r = mat_mul(r0, so3_exp([a * x for x in so3_log(mat_mul(mat_t(r0), r1))]))
    c = [(1 - a) * poses[i - 1][1][k] + a * poses[i][1][k] for k in range(3)]
    return r, c


def velocity_between(ts, poses, t_a, t_b):
    """Mean velocity (v, w) from t_a to t_b in the camera at t_a (rs_projection.h's model)."""
    r_a, c_a = pose_at(ts, poses, t_a)
    r_b, c_b = pose_at(ts, poses, t_b)
    dt = t_b - t_a
    v = mat_vec(mat_t(r_a), [(c_b[k] - c_a[k]) / dt for k in range(3)])
    w = [x / dt for x in so3_log(mat_mul(mat_t(r_a), r_b))]
    return v, w, r_a


def cosine(a, b):
    na = math.sqrt(sum(x * x for x in a))
    nb = math.sqrt(sum(x * x for x in b))
    return sum(x * y for x, y in zip(a, b)) / (na * nb) if na > 0 and nb > 0 else float('nan')


def summary(name, w_err, cos):
    if not w_err:
        print(f'{name}: no frames')
        return
    q = sorted(w_err)
    p90 = q[min(len(q) - 1, int(0.9 * len(q)))]
    print(f'{name}: {len(w_err)} frames, w error median {statistics.median(w_err):.2f} '
          f'p90 {p90:.2f} deg/s, v cosine median {statistics.median(cos):.3f}')


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('run_dir')
    ap.add_argument('dataset_dir')
    ap.add_argument('--readout', type=float, default=0.03)
    ap.add_argument('--anchor', type=float, default=0.0)
    args = ap.parse_args()
    ts, poses = read_tum(os.path.join(args.dataset_dir, 'groundtruth_dense.txt'))
    deg = 180 / math.pi
    w_err, cos = [], []
    times = read_tum(os.path.join(args.dataset_dir, 'groundtruth.txt'))[0]
    with open(os.path.join(args.run_dir, 'frames.csv')) as f:
        for row in csv.DictReader(f):
            if row['state'] == 'lost':
                continue
            t = float(row['t_s'])
            v = [float(row[k]) for k in ('v_x', 'v_y', 'v_z')]
            w = [float(row[k]) for k in ('w_x', 'w_y', 'w_z')]
            if not any(v + w) or t + args.readout > ts[-1]:
                continue
            v_true, w_true, _ = velocity_between(ts, poses, t, t + args.readout)
            w_err.append(deg * math.dist(w, w_true))
            cos.append(cosine(v, v_true))
    summary('tracked', w_err, cos)
    if args.anchor > 0:
        lag_w, lag_c, tr_w, tr_c = [], [], [], []
        da, db = args.anchor, 2 * args.anchor
        for t in times:
            if t - db < ts[0] or t + args.readout > ts[-1]:
                continue
            v_true, w_true, r_f = velocity_between(ts, poses, t, t + args.readout)
            # The mean from a, in f's camera (VelocityBetween expresses it in the later camera).
            r_a, c_a = pose_at(ts, poses, t - da)
            r_fa = mat_mul(mat_t(r_a), r_f)
            w_af = [x / da for x in so3_log(r_fa)]
            c_f = pose_at(ts, poses, t)[1]
            v_af = mat_vec(mat_t(r_f), [(c_f[k] - c_a[k]) / da for k in range(3)])
            lag_w.append(deg * math.dist(w_af, w_true))
            lag_c.append(cosine(v_af, v_true))
            # The mean b -> a, in a's camera, rotated into f's, and the line through both.
            r_b, c_b = pose_at(ts, poses, t - db)
            w_ba = [x / (db - da) for x in so3_log(mat_mul(mat_t(r_b), r_a))]
            v_ba = mat_vec(mat_t(r_a), [(c_a[k] - c_b[k]) / (db - da) for k in range(3)])
            r_f_a = mat_mul(mat_t(r_f), r_a)
            w_ba, v_ba = mat_vec(r_f_a, w_ba), mat_vec(r_f_a, v_ba)
            kappa = (0.5 * args.readout + 0.5 * da) / (0.5 * db)
            w_tr = [w_af[k] + kappa * (w_af[k] - w_ba[k]) for k in range(3)]
            v_tr = [v_af[k] + kappa * (v_af[k] - v_ba[k]) for k in range(3)]
            tr_w.append(deg * math.dist(w_tr, w_true))
            tr_c.append(cosine(v_tr, v_true))
        summary(f'truth, mean since {da:.3f} s', lag_w, lag_c)
        summary('truth, with the trend', tr_w, tr_c)


if __name__ == '__main__':
    main()
