// The rolling-shutter tracker's per-point pass (RsSE3Tracker::Evaluate), written once on GCC /
// Clang vector extensions and compiled twice by rs_se3_tracker.cc: for the x86-64 baseline
// (two SSE registers per 8-lane vector) and, with a function target attribute, for AVX2+FMA
// (one register, fused multiply-adds by contraction), picked at run time. Not a header: the
// includer defines
//   RSSLAM_RS_FN      attributes of the small helpers (always_inline[, target])
//   RSSLAM_RS_KERNEL  attributes of the kernel (noinline[, target])
//   RsSqrt(F8)        the lane-wise square root of its target
// and includes it inside a namespace of its own (the helpers have the same names in both).
//
// One fused pass over a level's reference points, in chunks of kChunk points that stay in L1:
//  A  keyframe point → first-row camera → its row's camera by the fixed point on the row
//     (rs_projection.h). The row's point is a polynomial in the row time τ with per-evaluation
//     vector coefficients, q(τ) = Σ_k τ^k (A_k p + b_k) (RsKernelInputs::A, b), so a fixed-point
//     step is one Horner sweep and a division, no rotation per step;
//  B  bilinear (I, gx, gy) of the frame at the projected points (scalar gathers, prefetched);
//  C  residual, weight (eq. 2.16 + Huber), the 12 (14) Jacobian entries (rs_projection.h, the
//     implicit row dependence included), stored per chunk;
//  D  the upper triangle of Σ w J Jᵀ by 3×3 register tiles over the chunk (all accumulators in
//     registers; per point and entry one FMA instead of a load, an FMA and a store), Σ w J r,
//     in float per chunk and added into double per chunk.
// Points outside the frame, behind the camera, or with a non-finite sample get weight 0 through
// `valid`, their values replaced by zeros before any arithmetic (bitwise selects: a NaN in the
// lane not taken never leaks).

RSSLAM_RS_FN F8 Splat(float c) { return F8{} + c; }
RSSLAM_RS_FN F8 Load(const float* p) {
  F8 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
RSSLAM_RS_FN void Store(float* p, F8 v) { std::memcpy(p, &v, sizeof(v)); }
RSSLAM_RS_FN F8 Min(F8 a, F8 b) { return a < b ? a : b; }
RSSLAM_RS_FN F8 Max(F8 a, F8 b) { return a > b ? a : b; }
RSSLAM_RS_FN F8 Abs(F8 a) { return a < 0.0f ? -a : a; }
RSSLAM_RS_FN F8 Keep(I8 m, F8 a) { return (F8)((I8)a & m); }  // m ? a : 0
RSSLAM_RS_FN F8 Ones(I8 m) { return Keep(m, Splat(1.0f)); }   // m ? 1 : 0
RSSLAM_RS_FN float Sum(F8 a) {
  float s = 0;
  for (int k = 0; k < kTrackingLanes; ++k) s += a[k];
  return s;
}

struct V3 {
  F8 x, y, z;
};
RSSLAM_RS_FN V3 Cross(const float w[3], const V3& a) {  // w × a, w constant
  return {w[1] * a.z - w[2] * a.y, w[2] * a.x - w[0] * a.z, w[0] * a.y - w[1] * a.x};
}
RSSLAM_RS_FN V3 Cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// a + s b + t c
RSSLAM_RS_FN V3 Combine(const V3& a, F8 s, const V3& b, F8 t, const V3& c) {
  return {a.x + s * b.x + t * c.x, a.y + s * b.y + t * c.y, a.z + s * b.z + t * c.z};
}
// c0 + s c1 + t c2, c0 + s c1 with constant vectors
RSSLAM_RS_FN V3 Combine(const float c0[3], F8 s, const float c1[3], F8 t, const float c2[3]) {
  return {c0[0] + s * c1[0] + t * c2[0], c0[1] + s * c1[1] + t * c2[1],
          c0[2] + s * c1[2] + t * c2[2]};
}
RSSLAM_RS_FN V3 Line(const float c0[3], F8 s, const float c1[3]) {
  return {c0[0] + s * c1[0], c0[1] + s * c1[1], c0[2] + s * c1[2]};
}

// τ = a + b y_n clamped to the rows from −½ to 1½ image heights (NaN → a bound).
RSSLAM_RS_FN F8 RowTime(const RsKernelInputs& in, F8 yn) {
  return Min(Max(in.ra + in.rb * yn, Splat(in.tau_lo)), Splat(in.tau_hi));
}

// Rodrigues' coefficients in x = θ² (θ = τ|ω| ≤ 1, RsKernelInputs): s1 = sin θ / θ,
// s2 = (1 − cos θ) / θ², s3 = (θ − sin θ) / θ³ by their Taylor series to θ⁸ (the first omitted
// terms are θ¹⁰/11!, /12!, /13! < 3e-8).
struct RowCoefficients {
  F8 s1, s2, s3;
};
RSSLAM_RS_FN RowCoefficients RowCoefficientsAt(F8 x) {
  RowCoefficients c;
  c.s1 = 1.0f + x * (-1.0f / 6 + x * (1.0f / 120 + x * (-1.0f / 5040 + x * (1.0f / 362880))));
  c.s2 = 0.5f + x * (-1.0f / 24 + x * (1.0f / 720 + x * (-1.0f / 40320 + x * (1.0f / 3628800))));
  c.s3 = 1.0f / 6 +
         x * (-1.0f / 120 + x * (1.0f / 5040 + x * (-1.0f / 362880 + x * (1.0f / 39916800))));
  return c;
}

// Σ_i w_i j_p,i j_q,i over a chunk for a P×Q tile of parameters p0.., q0.. (Q ≤ 3), added into
// the double upper triangle `h` (only q ≥ p of a diagonal tile).
template <int N, int P, int Q>
RSSLAM_RS_FN void AccumulateTile(const float (*j)[kRsChunk], const float* w, int cn, int p0, int q0,
                                 double* h) {
  F8 acc[P][Q];
  for (int a = 0; a < P; ++a) {
    for (int b = 0; b < Q; ++b) acc[a][b] = F8{};
  }
  for (int i = 0; i < cn; i += kTrackingLanes) {
    const F8 wi = Load(w + i);
    F8 wj[P], jq[Q];
    for (int a = 0; a < P; ++a) wj[a] = wi * Load(j[p0 + a] + i);
    for (int b = 0; b < Q; ++b) jq[b] = Load(j[q0 + b] + i);
    for (int a = 0; a < P; ++a) {
      for (int b = 0; b < Q; ++b) acc[a][b] += wj[a] * jq[b];
    }
  }
  for (int a = 0; a < P; ++a) {
    const int p = p0 + a;
    for (int b = 0; b < Q; ++b) {
      const int q = q0 + b;
      if (q < p) continue;
      h[p * N - p * (p - 1) / 2 + (q - p)] += Sum(acc[a][b]);
    }
  }
}

template <int N>
RSSLAM_RS_KERNEL void RunRsKernel(const RsKernelInputs& in, RsKernelSums<N>* out) {
  constexpr int kChunk = kRsChunk;
  constexpr int kPrefetchAhead = 32;
  static_assert(kChunk % kTrackingLanes == 0, "chunks hold whole lane blocks");
  alignas(32) int off[kChunk];
  alignas(32) float wx[kChunk], wy[kChunk], s_i[kChunk], s_gx[kChunk], s_gy[kChunk];
  alignas(32) float c_in[kChunk], c_tau[kChunk], c_xn[kChunk], c_yn[kChunk], c_iz[kChunk];
  alignas(32) float c_q[3][kChunk], c_q0[3][kChunk];
  alignas(32) float c_j[N][kChunk], c_w[kChunk], c_wr[kChunk];
  const size_t row4 = 4 * static_cast<size_t>(in.width);
  F8 lane;
  for (int k = 0; k < kTrackingLanes; ++k) lane[k] = static_cast<float>(k);
  const float n_f = static_cast<float>(in.n), width_f = static_cast<float>(in.width);
  const F8 k_huber = Splat(in.huber_k);
  const F8 inf = Splat(std::numeric_limits<float>::infinity());
  const F8 eps_z = Splat(1e-6f);
  const int degree = in.degree;

  for (int c0 = 0; c0 < in.n; c0 += kChunk) {
    const int cn = PadToLanes(std::min(kChunk, in.n - c0));

    // A: the row-time polynomial's coefficients c_k = A_k p + b_k, then the fixed point.
    for (int i = 0; i < cn; i += kTrackingLanes) {
      const int gi = c0 + i;
      const F8 x = Load(in.x + gi), y = Load(in.y + gi), z = Load(in.z + gi);
      V3 c[kRsMaxDegree + 1];
      for (int k = 0; k <= degree; ++k) {
        const float(*A)[3] = in.A[k];
        const float* b = in.b[k];
        c[k] = {A[0][0] * x + A[0][1] * y + A[0][2] * z + b[0],
                A[1][0] * x + A[1][1] * y + A[1][2] * z + b[1],
                A[2][0] * x + A[2][1] * y + A[2][2] * z + b[2]};
      }
      const V3 q0 = c[0];
      I8 alive = (eps_z < q0.z) & (lane + static_cast<float>(gi) < n_f);
      // From the previous evaluation's row (warm start) or the zero-motion projection's.
      F8 yn = q0.y / Max(q0.z, eps_z);
      F8 tau = in.tau_from != nullptr ? Load(in.tau_from + gi) : RowTime(in, yn);
      V3 q = q0;
      for (int it = 0; it < in.iterations; ++it) {
        if (it > 0) tau = RowTime(in, yn);
        q = c[degree];
        for (int k = degree - 1; k >= 0; --k) {
          q = {c[k].x + tau * q.x, c[k].y + tau * q.y, c[k].z + tau * q.z};
        }
        alive &= eps_z < q.z;
        yn = q.y / Max(q.z, eps_z);
      }
      const F8 iz = 1.0f / Max(q.z, eps_z);
      const F8 xn = q.x * iz;
      yn = q.y * iz;
      // The next step's row: where the following evaluation starts. Finite in every lane (the
      // clamp maps NaN to a bound).
      if (in.tau_to != nullptr) Store(in.tau_to + gi, RowTime(in, yn));
      const F8 u = in.fx * xn + in.cx, v = in.fy * yn + in.cy;
      const I8 ins = alive & (1.0f < u) & (1.0f < v) & (u < in.u_max) & (v < in.v_max);
      // NaN-safe: lanes outside convert a constant, never a wild value.
      const F8 uc = ins ? u : Splat(1.5f), vc = ins ? v : Splat(1.5f);
      const I8 ix = __builtin_convertvector(uc, I8), iy = __builtin_convertvector(vc, I8);
      Store(wx + i, uc - __builtin_convertvector(ix, F8));
      Store(wy + i, vc - __builtin_convertvector(iy, F8));
      // Exact in float: pixel indices are far below 2^24.
      const I8 o = __builtin_convertvector(
          __builtin_convertvector(iy, F8) * width_f + __builtin_convertvector(ix, F8), I8);
      std::memcpy(off + i, &o, sizeof(o));
      Store(c_in + i, Ones(ins));
      Store(c_tau + i, Keep(ins, tau));
      Store(c_xn + i, Keep(ins, xn));
      Store(c_yn + i, Keep(ins, yn));
      Store(c_iz + i, Keep(ins, iz));
      Store(c_q[0] + i, Keep(ins, q.x));
      Store(c_q[1] + i, Keep(ins, q.y));
      Store(c_q[2] + i, Keep(ins, q.z));
      Store(c_q0[0] + i, Keep(ins, q0.x));
      Store(c_q0[1] + i, Keep(ins, q0.y));
      Store(c_q0[2] + i, Keep(ins, q0.z));
    }

    // B: bilinear (I, gx, gy) at the projected points: both pixels of a cell row in one load.
    for (int i = 0; i < cn; ++i) {
      if (i + kPrefetchAhead < cn) {
        const float* pf = in.igg + 4 * static_cast<size_t>(off[i + kPrefetchAhead]);
        __builtin_prefetch(pf);
        __builtin_prefetch(pf + row4);
      }
      const float* p0 = in.igg + 4 * static_cast<size_t>(off[i]);
      const F8 r0 = Load(p0), r1 = Load(p0 + row4);
      const F8 rows = r0 + wy[i] * (r1 - r0);
      const float fx = wx[i];
      s_i[i] = rows[0] + fx * (rows[4] - rows[0]);
      s_gx[i] = rows[1] + fx * (rows[5] - rows[1]);
      s_gy[i] = rows[2] + fx * (rows[6] - rows[2]);
    }

    // C: residuals, weights, Jacobians.
    F8 cost = F8{}, r2 = F8{}, isum = F8{}, i2sum = F8{}, num = F8{}, good = F8{};
    for (int i = 0; i < cn; i += kTrackingLanes) {
      const int gi = c0 + i;
      const F8 s = Load(s_i + i), su = Load(s_gx + i), sv = Load(s_gy + i);
      // Invalid pixels (non-finite samples) are dropped like points outside the image.
      const I8 valid = (Load(c_in + i) > 0.5f) & (Abs(s + su + sv) < inf);
      const F8 valid01 = Ones(valid);
      const F8 ikf = Load(in.intensity + gi);
      const F8 r = Keep(valid, in.a * ikf + in.b_affine - s);  // eq. 2.17
      const F8 gu = Keep(valid, su), gv = Keep(valid, sv);
      const F8 gx = in.fx * gu, gy = in.fy * gv;
      const F8 rr = r * r;
      good += Ones(valid & (rr < in.diff_c + in.diff_g * (gu * gu + gv * gv)));
      num += valid01;
      r2 += rr;
      const F8 ikf_v = valid01 * ikf;
      isum += ikf_v;
      i2sum += ikf_v * ikf;

      const F8 tau = Load(c_tau + i);
      const F8 xn = Load(c_xn + i), yn = Load(c_yn + i), iz = Load(c_iz + i);
      const V3 q{Load(c_q[0] + i), Load(c_q[1] + i), Load(c_q[2] + i)};
      const V3 q0{Load(c_q0[0] + i), Load(c_q0[1] + i), Load(c_q0[2] + i)};
      const F8 tau2 = tau * tau;
      const RowCoefficients rc = RowCoefficientsAt(tau2 * in.w_sq);
      // Exp(−τω) x = x − a1 ω×x + a2 ω×(ω×x); its transpose flips the sign of a1.
      const F8 a1 = tau * rc.s1, a2 = tau2 * rc.s2;
      // ∂q/∂τ = −ω × q − Exp(−τω) v, and its image motion ∂(x_n, y_n)/∂τ.
      const V3 Rv = Combine(in.v, -a1, in.w_x_v, a2, in.w_x_w_x_v);
      const V3 wq = Cross(in.w, q);
      const F8 dqx = -wq.x - Rv.x, dqy = -wq.y - Rv.y, dqz = -wq.z - Rv.z;
      const F8 dx_dtau = iz * (dqx - xn * dqz), dy_dtau = iz * (dqy - yn * dqz);
      const F8 inv_denom = 1.0f / (1.0f - in.rb * dy_dtau);
      // J' = G_x dx + G_y dy with dy = ∂y/∂θ / denom, dx = ∂x/∂θ + ∂x/∂τ b dy: the weight of
      // ∂y/∂θ, then (G ∂n/∂q) at fixed τ as B_q and through the rotation as B.
      const F8 cyw = (gy + gx * dx_dtau * in.rb) * inv_denom;
      const V3 Bq{gx * iz, cyw * iz, -(gx * xn + cyw * yn) * iz};
      const V3 wB = Cross(in.w, Bq);
      const V3 B = Combine(Bq, a1, wB, a2, Cross(in.w, wB));  // Exp(−τω)ᵀ B_q
      const V3 rot = Cross(q0, B);                            // −B [q₀]×
      const V3 e = Cross(Bq, q);
      const V3 we = Cross(in.w, e);
      const V3 jl = Combine(e, tau * rc.s2, we, tau2 * rc.s3, Cross(in.w, we));
      // ∂r/∂D (eq. 2.16's weight) with the row camera's translation Exp(−τω)(t − τ v), the row
      // dependence neglected; ω×(t − τv) and ω×(ω×(t − τv)) are linear in τ with constant
      // vectors. 1/D is the reference point's z.
      const V3 ut = Line(in.t, -tau, in.v);
      const V3 wut = Line(in.w_x_t, -tau, in.w_x_v);
      const V3 wwut = Line(in.w_x_w_x_t, -tau, in.w_x_w_x_v);
      const V3 te = Combine(ut, -a1, wut, a2, wwut);
      const F8 drdd = (gx * (te.x - te.z * xn) + gy * (te.y - te.z * yn)) * iz * Load(in.z + gi);
      const F8 inv_var =
          1.0f / (in.two_sigma_i_sq + in.var_weight * Load(in.var + gi) * (drdd * drdd));
      const F8 en = Abs(r) * RsSqrt(inv_var);  // eq. 2.15
      // Huber without branches: weight min(1, k/e) = k / max(e, k), cost ½ min(e, k)² +
      // k (e − min(e, k)).
      const F8 ek = Min(en, k_huber);
      const F8 w = Keep(valid, (k_huber / Max(en, k_huber)) * inv_var);
      cost += valid01 * (0.5f * ek * ek + k_huber * (en - ek));
      Store(c_w + i, w);
      Store(c_wr + i, w * r);
      Store(c_j[0] + i, B.x);
      Store(c_j[1] + i, B.y);
      Store(c_j[2] + i, B.z);
      Store(c_j[3] + i, rot.x);
      Store(c_j[4] + i, rot.y);
      Store(c_j[5] + i, rot.z);
      Store(c_j[6] + i, -tau * B.x);
      Store(c_j[7] + i, -tau * B.y);
      Store(c_j[8] + i, -tau * B.z);
      Store(c_j[9] + i, tau * jl.x);  // τ J_l(−τω)ᵀ (B_q × q)
      Store(c_j[10] + i, tau * jl.y);
      Store(c_j[11] + i, tau * jl.z);
      if constexpr (N == 14) {
        Store(c_j[12] + i, -ikf);
        Store(c_j[13] + i, Splat(-1.0f));
      }
    }
    out->cost += Sum(cost);
    out->r2 += Sum(r2);
    out->i += Sum(isum);
    out->i2 += Sum(i2sum);
    out->num += static_cast<int>(Sum(num));
    out->good += static_cast<int>(Sum(good));

    // D: Σ w J Jᵀ (upper triangle) by tiles, Σ w J r.
    for (int p0 = 0; p0 < 12; p0 += 3) {
      for (int q0 = p0; q0 < 12; q0 += 3) AccumulateTile<N, 3, 3>(c_j, c_w, cn, p0, q0, out->h);
      if constexpr (N == 14) AccumulateTile<N, 3, 2>(c_j, c_w, cn, p0, 12, out->h);
    }
    if constexpr (N == 14) AccumulateTile<N, 2, 2>(c_j, c_w, cn, 12, 12, out->h);
    F8 gg[N];
    for (F8& e : gg) e = F8{};
    for (int i = 0; i < cn; i += kTrackingLanes) {
      const F8 wr = Load(c_wr + i);
      for (int p = 0; p < N; ++p) gg[p] += wr * Load(c_j[p] + i);
    }
    for (int p = 0; p < N; ++p) out->g[p] += Sum(gg[p]);
  }
}
