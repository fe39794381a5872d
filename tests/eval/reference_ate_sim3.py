#!/usr/bin/env python3
"""Reference ATE for a TUM ground truth and an estimate, independent of rsslam's code.

Pure Python (no numpy), used once to compute the expected values of the fr2_desk tests in
eval_real_data_test.cc / eval_cli_test.cc. Association as TUM's associate.py (every pair with
|t_gt - t_est| < max_diff is a candidate, taken smallest difference first, each stamp once);
alignment by Umeyama (1991) with scale (its SVD of the cross-covariance obtained from a Jacobi
eigen-decomposition; rsslam uses Horn's quaternion instead); ATE = RMSE of |p_gt - (s R p_est + t)|.

  reference_ate_sim3.py GT EST [--max-diff 0.02] [--keep first|last] [--no-scale]

--keep: which line of a repeated stamp counts (associate.py's dict keeps the last).
--no-scale: SE(3), the arithmetic of TUM's evaluate_ate.py.
"""
import argparse
import math


def read(path, keep):
    poses = {}
    for line in open(path):
        f = line.replace(",", " ").replace("\t", " ").split()
        if not f or f[0].startswith("#"):
            continue
        t = float(f[0])
        if keep == "first" and t in poses:
            continue
        poses[t] = [float(v) for v in f[1:4]]
    return poses


def associate(a, b, max_diff):
    cand = sorted((abs(ta - tb), ta, tb) for ta in a for tb in b if abs(ta - tb) < max_diff)
    used_a, used_b, pairs = set(), set(), []
    for _, ta, tb in cand:
        if ta in used_a or tb in used_b:
            continue
        used_a.add(ta)
        used_b.add(tb)
        pairs.append((ta, tb))
    return sorted(pairs)


def matmul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(len(B))) for j in range(len(B[0]))]
            for i in range(len(A))]


def transpose(A):
    return [list(r) for r in zip(*A)]


def det3(M):
    return (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
            M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
            M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]))


def jacobi_eig(S):
    """Eigenvalues and eigenvectors (columns) of a symmetric matrix."""
    n = len(S)
    A = [row[:] for row in S]
    V = [[float(i == j) for j in range(n)] for i in range(n)]
    for _ in range(100):
        off = sum(A[i][j] ** 2 for i in range(n) for j in range(n) if i != j)
        if off < 1e-30:
            break
        for p in range(n):
            for q in range(p + 1, n):
                if abs(A[p][q]) < 1e-300:
                    continue
                theta = (A[q][q] - A[p][p]) / (2 * A[p][q])
                t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1))
                c = 1 / math.sqrt(t * t + 1)
                s = t * c
                for k in range(n):
                    akp, akq = A[k][p], A[k][q]
                    A[k][p], A[k][q] = c * akp - s * akq, s * akp + c * akq
                for k in range(n):
                    apk, aqk = A[p][k], A[q][k]
                    A[p][k], A[q][k] = c * apk - s * aqk, s * apk + c * aqk
                for k in range(n):
                    vkp, vkq = V[k][p], V[k][q]
                    V[k][p], V[k][q] = c * vkp - s * vkq, s * vkp + c * vkq
    return [A[i][i] for i in range(n)], V


def umeyama(x, y, with_scale):
    """s, R, t minimising sum |y - (s R x + t)|^2 (s = 1 without scale)."""
    n = len(x)
    mx = [sum(p[i] for p in x) / n for i in range(3)]
    my = [sum(p[i] for p in y) / n for i in range(3)]
    xc = [[p[i] - mx[i] for i in range(3)] for p in x]
    yc = [[p[i] - my[i] for i in range(3)] for p in y]
    var_x = sum(sum(v * v for v in p) for p in xc) / n
    Sigma = [[sum(yc[k][i] * xc[k][j] for k in range(n)) / n for j in range(3)] for i in range(3)]
    # Sigma = U D V^T: V, D^2 from Sigma^T Sigma; U = Sigma V D^-1.
    evals, V = jacobi_eig(matmul(transpose(Sigma), Sigma))
    order = sorted(range(3), key=lambda i: -evals[i])
    V = [[V[r][i] for i in order] for r in range(3)]
    d = [math.sqrt(max(evals[i], 0.0)) for i in order]
    SV = matmul(Sigma, V)
    U = [[SV[r][c] / d[c] for c in range(3)] for r in range(3)]
    sign = [1.0, 1.0, 1.0 if det3(U) * det3(V) > 0 else -1.0]
    R = matmul(matmul(U, [[sign[i] * (i == j) for j in range(3)] for i in range(3)]), transpose(V))
    s = sum(d[i] * sign[i] for i in range(3)) / var_x if with_scale else 1.0
    Rmx = [sum(R[i][j] * mx[j] for j in range(3)) for i in range(3)]
    t = [my[i] - s * Rmx[i] for i in range(3)]
    return s, R, t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("gt")
    ap.add_argument("est")
    ap.add_argument("--max-diff", type=float, default=0.02)
    ap.add_argument("--keep", choices=["first", "last"], default="last")
    ap.add_argument("--no-scale", action="store_true")
    a = ap.parse_args()
    gt, est = read(a.gt, a.keep), read(a.est, a.keep)
    pairs = associate(gt, est, a.max_diff)
    y = [gt[a] for a, _ in pairs]
    x = [est[b] for _, b in pairs]
    s, R, t = umeyama(x, y, not a.no_scale)
    sq = []
    for xp, yp in zip(x, y):
        e = [yp[i] - (s * sum(R[i][j] * xp[j] for j in range(3)) + t[i]) for i in range(3)]
        sq.append(sum(v * v for v in e))
    print("pairs %d scale %.9f ate_rmse %.9f" % (len(pairs), s, math.sqrt(sum(sq) / len(sq))))


if __name__ == "__main__":
    main()
