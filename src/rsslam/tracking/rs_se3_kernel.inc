// The rolling-shutter tracker's per-point pass (RsSE3Tracker::Evaluate), written once on GCC /
// Clang vector extensions and compiled twice by rs_se3_tracker.cc: for the x86-64 baseline
// (4 lanes, SSE2) and, with a function target attribute, for AVX2+FMA (8 lanes, fused
// multiply-adds by contraction), picked at run time. Not a header: the
// includer defines
//   RSSLAM_RS_FN      attributes of the small helpers (always_inline[, target])
//   RSSLAM_RS_KERNEL  attributes of the kernel (noinline[, target])
//   RsSqrt(FV)        the lane-wise square root of its target
// and includes it inside a namespace of its own (the helpers have the same names in both).
//
// One fused pass over a level's reference points, in chunks of kChunk points that stay in L1:
//  A  keyframe point → first-row camera → its row's camera by the fixed point on the row
//     (rs_projection.h). The row's point is a polynomial in the row time τ with per-evaluation
//     vector coefficients, q(τ) = Σ_k τ^k (A_k p + b_k) (RsKernelInputs::A, b), so a fixed-point
//     step is one Horner sweep and a division, no rotation per step; the row camera's
//     translation for eq. 2.16's ∂r/∂D is the polynomial's constant part, Σ_k τ^k b_k;
//  B  bilinear (I, gx, gy) of the frame at the projected points (gathers, prefetched), one
//     4-float store per point, transposed to lanes in registers by C (ToLanes);
//  C  residual, weight (eq. 2.16 + Huber), the 12 (14) Jacobian entries (rs_projection.h, the
//     implicit row dependence included) scaled by √w (the Jacobian is linear in the image
//     gradient, so √w scales G once), stored per chunk;
//  D  the upper triangle of Σ (√w J)(√w J)ᵀ by 3×3 register tiles over the chunk (all
//     accumulators in registers; per point and entry one FMA instead of a load, an FMA and a
//     store), Σ (√w J)(√w r), in float per chunk and added lane-wise into double per chunk.
// Points outside the frame, behind the camera, or with a non-finite sample get weight 0 through
// `valid`, their values replaced by zeros before any arithmetic (bitwise selects: a NaN in the
// lane not taken never leaks).

RSSLAM_RS_FN FV Splat(float c) { return FV{} + c; }
RSSLAM_RS_FN FV Load(const float* p) {
  FV v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
RSSLAM_RS_FN void Store(float* p, FV v) { std::memcpy(p, &v, sizeof(v)); }
RSSLAM_RS_FN F8 Load8(const float* p) {
  F8 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
RSSLAM_RS_FN FV Min(FV a, FV b) { return a < b ? a : b; }
RSSLAM_RS_FN FV Max(FV a, FV b) { return a > b ? a : b; }
RSSLAM_RS_FN FV Abs(FV a) { return a < 0.0f ? -a : a; }
RSSLAM_RS_FN FV Keep(IV m, FV a) { return (FV)((IV)a & m); }  // m ? a : 0
RSSLAM_RS_FN FV Ones(IV m) { return Keep(m, Splat(1.0f)); }   // m ? 1 : 0
RSSLAM_RS_FN float Sum(FV a) {
  float s = 0;
  for (int k = 0; k < kLanes; ++k) s += a[k];
  return s;
}

struct V3 {
  FV x, y, z;
};
RSSLAM_RS_FN V3 Cross(const float w[3], const V3& a) {  // w × a, w constant
  return {w[1] * a.z - w[2] * a.y, w[2] * a.x - w[0] * a.z, w[0] * a.y - w[1] * a.x};
}
RSSLAM_RS_FN V3 Cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// a + s b + t c
RSSLAM_RS_FN V3 Combine(const V3& a, FV s, const V3& b, FV t, const V3& c) {
  return {a.x + s * b.x + t * c.x, a.y + s * b.y + t * c.y, a.z + s * b.z + t * c.z};
}
// c0 + s c1 + t c2 with constant vectors
RSSLAM_RS_FN V3 Combine(const float c0[3], FV s, const float c1[3], FV t, const float c2[3]) {
  return {c0[0] + s * c1[0] + t * c2[0], c0[1] + s * c1[1] + t * c2[1],
          c0[2] + s * c1[2] + t * c2[2]};
}

// τ = a + b y_n clamped to the rows from −½ to 1½ image heights (NaN → a bound).
RSSLAM_RS_FN FV RowTime(const RsKernelInputs& in, FV yn) {
  return Min(Max(in.ra + in.rb * yn, Splat(in.tau_lo)), Splat(in.tau_hi));
}

// Rodrigues' coefficients in x = θ² (θ = τ|ω| ≤ 1, RsKernelInputs): s1 = sin θ / θ,
// s2 = (1 − cos θ) / θ², s3 = (θ − sin θ) / θ³ by their Taylor series to θ⁸ (the first omitted
// terms are θ¹⁰/11!, /12!, /13! < 3e-8).
struct RowCoefficients {
  FV s1, s2, s3;
};
RSSLAM_RS_FN RowCoefficients RowCoefficientsAt(FV x) {
  RowCoefficients c;
  c.s1 = 1.0f + x * (-1.0f / 6 + x * (1.0f / 120 + x * (-1.0f / 5040 + x * (1.0f / 362880))));
  c.s2 = 0.5f + x * (-1.0f / 24 + x * (1.0f / 720 + x * (-1.0f / 40320 + x * (1.0f / 3628800))));
  c.s3 = 1.0f / 6 +
         x * (-1.0f / 120 + x * (1.0f / 5040 + x * (-1.0f / 362880 + x * (1.0f / 39916800))));
  return c;
}

// Σ_i w_i j_p,i j_q,i over a chunk for a P×Q tile of parameters p0.., q0.. (Q ≤ 3) from the
// stored √w J (`sj`), added lane-wise into the double upper triangle `h`; a diagonal tile
// (p0 = q0) forms only its upper triangle. The lanes are summed once per evaluation.
template <int N, int P, int Q, bool kDiagonal>
RSSLAM_RS_FN void AccumulateTile(const float (*sj)[kRsChunk], int cn, int p0, int q0, DV* h) {
  FV acc[P][Q];
  for (int a = 0; a < P; ++a) {
    for (int b = 0; b < Q; ++b) acc[a][b] = FV{};
  }
  for (int i = 0; i < cn; i += kLanes) {
    FV jp[P], jq[Q];
    for (int a = 0; a < P; ++a) jp[a] = Load(sj[p0 + a] + i);
    for (int b = 0; b < Q; ++b) jq[b] = kDiagonal ? jp[b] : Load(sj[q0 + b] + i);
    for (int a = 0; a < P; ++a) {
      for (int b = kDiagonal ? a : 0; b < Q; ++b) acc[a][b] += jp[a] * jq[b];
    }
  }
  for (int a = 0; a < P; ++a) {
    const int p = p0 + a;
    for (int b = kDiagonal ? a : 0; b < Q; ++b) {
      const int q = q0 + b;
      h[p * N - p * (p - 1) / 2 + (q - p)] += __builtin_convertvector(acc[a][b], DV);
    }
  }
}

// Phase B's samples (I, gx, gy, 0), 4 floats per point, are stored so that a lane block's
// transposition to (I, gx, gy) lanes (ToLanes) needs only in-lane shuffles: with 8 lanes, point
// j of a block at slot 2j (j < 4) or 2(j − 4) + 1, so that one 8-float load holds points m and
// m + 4, the two 128-bit halves' points; with 4 lanes in order.
RSSLAM_RS_FN int SampleSlot(int i) {  // i: a point's index within its lane block
  if constexpr (kLanes == 8) {
    return i < 4 ? 2 * i : 2 * (i - 4) + 1;
  } else {
    return i;
  }
}
// (A template on the vector type V = FV: the other lane count's branch is discarded.)
template <class V>
RSSLAM_RS_FN V LoadV(const float* p) {
  V v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
template <class V>
RSSLAM_RS_FN void ToLanes(const float* smp, V* s, V* su, V* sv) {
  constexpr int kL = sizeof(V) / sizeof(float);
  const V t0 = LoadV<V>(smp), t1 = LoadV<V>(smp + kL), t2 = LoadV<V>(smp + 2 * kL),
          t3 = LoadV<V>(smp + 3 * kL);
  if constexpr (kL == 8) {
    const V u0 = __builtin_shufflevector(t0, t1, 0, 8, 1, 9, 4, 12, 5, 13);    // unpacklo
    const V u1 = __builtin_shufflevector(t0, t1, 2, 10, 3, 11, 6, 14, 7, 15);  // unpackhi
    const V u2 = __builtin_shufflevector(t2, t3, 0, 8, 1, 9, 4, 12, 5, 13);
    const V u3 = __builtin_shufflevector(t2, t3, 2, 10, 3, 11, 6, 14, 7, 15);
    *s = __builtin_shufflevector(u0, u2, 0, 1, 8, 9, 4, 5, 12, 13);
    *su = __builtin_shufflevector(u0, u2, 2, 3, 10, 11, 6, 7, 14, 15);
    *sv = __builtin_shufflevector(u1, u3, 0, 1, 8, 9, 4, 5, 12, 13);
  } else {
    static_assert(kL == 4, "4 or 8 lanes");
    const V u0 = __builtin_shufflevector(t0, t1, 0, 4, 1, 5);
    const V u1 = __builtin_shufflevector(t0, t1, 2, 6, 3, 7);
    const V u2 = __builtin_shufflevector(t2, t3, 0, 4, 1, 5);
    const V u3 = __builtin_shufflevector(t2, t3, 2, 6, 3, 7);
    *s = __builtin_shufflevector(u0, u2, 0, 1, 4, 5);
    *su = __builtin_shufflevector(u0, u2, 2, 3, 6, 7);
    *sv = __builtin_shufflevector(u1, u3, 0, 1, 4, 5);
  }
}

// A chunk's points projected (phase A): bilinear cells and weights, and what phase C reads.
struct ProjectedChunk {
  alignas(32) int off[kRsChunk];
  alignas(32) float wx[kRsChunk], wy[kRsChunk];
  alignas(32) float in[kRsChunk], tau[kRsChunk], xn[kRsChunk], yn[kRsChunk], iz[kRsChunk];
  alignas(32) float q[3][kRsChunk], q0[3][kRsChunk];
  // ∂r/∂D = g_x dd[0] + g_y dd[1] (eq. 2.16's weight, G = (fx g_u, fy g_v)): with the row
  // camera's translation t_c = Exp(−τω)(t − τv) = Σ_k τ^k b_k (the row polynomial's constant
  // part), dd = ((t_c,x − t_c,z x_n), (t_c,y − t_c,z y_n)) / (q_z D), the row dependence
  // neglected; 1/D is the reference point's z.
  alignas(32) float dd[2][kRsChunk];
};

// Phase A for points c0..c0+cn of a row polynomial of degree K (a compile-time degree keeps the
// coefficients in registers): c_k = A_k p + b_k, then the fixed point on the row.
template <int K>
RSSLAM_RS_KERNEL void ProjectChunk(const RsKernelInputs& in, int c0, int cn, ProjectedChunk* pc) {
  FV lane;
  for (int k = 0; k < kLanes; ++k) lane[k] = static_cast<float>(k);
  const float n_f = static_cast<float>(in.n), width_f = static_cast<float>(in.width);
  const FV eps_z = Splat(1e-6f);
  for (int i = 0; i < cn; i += kLanes) {
    const int gi = c0 + i;
    const FV x = Load(in.x + gi), y = Load(in.y + gi), z = Load(in.z + gi);
    V3 c[K + 1];
    for (int k = 0; k <= K; ++k) {
      const float(*A)[3] = in.A[k];
      const float* b = in.b[k];
      c[k] = {A[0][0] * x + A[0][1] * y + A[0][2] * z + b[0],
              A[1][0] * x + A[1][1] * y + A[1][2] * z + b[1],
              A[2][0] * x + A[2][1] * y + A[2][2] * z + b[2]};
    }
    const V3 q0 = c[0];
    IV alive = (eps_z < q0.z) & (lane + static_cast<float>(gi) < n_f);
    // From the previous evaluation's row (warm start) or the zero-motion projection's. The
    // last step's 1/q_z is the projection's (iterations ≥ 1).
    FV tau = in.tau_from != nullptr ? Load(in.tau_from + gi) : RowTime(in, q0.y / Max(q0.z, eps_z));
    V3 q = q0;
    FV iz = FV{}, yn = FV{};
    for (int it = 0; it < in.iterations; ++it) {
      if (it > 0) tau = RowTime(in, yn);
      q = c[K];
      for (int k = K - 1; k >= 0; --k) {
        q = {c[k].x + tau * q.x, c[k].y + tau * q.y, c[k].z + tau * q.z};
      }
      alive &= eps_z < q.z;
      iz = 1.0f / Max(q.z, eps_z);
      yn = q.y * iz;
    }
    const FV xn = q.x * iz;
    V3 tc = {Splat(in.b[K][0]), Splat(in.b[K][1]), Splat(in.b[K][2])};
    for (int k = K - 1; k >= 0; --k) {
      tc = {in.b[k][0] + tau * tc.x, in.b[k][1] + tau * tc.y, in.b[k][2] + tau * tc.z};
    }
    const FV iz_d = iz * z;
    // The next step's row: where the following evaluation starts. Finite in every lane (the
    // clamp maps NaN to a bound).
    if (in.tau_to != nullptr) Store(in.tau_to + gi, RowTime(in, yn));
    const FV u = in.fx * xn + in.cx, v = in.fy * yn + in.cy;
    const IV ins = alive & (1.0f < u) & (1.0f < v) & (u < in.u_max) & (v < in.v_max);
    // NaN-safe: lanes outside convert a constant, never a wild value.
    const FV uc = ins ? u : Splat(1.5f), vc = ins ? v : Splat(1.5f);
    const IV ix = __builtin_convertvector(uc, IV), iy = __builtin_convertvector(vc, IV);
    Store(pc->wx + i, uc - __builtin_convertvector(ix, FV));
    Store(pc->wy + i, vc - __builtin_convertvector(iy, FV));
    // Exact in float: pixel indices are far below 2^24.
    const IV o = __builtin_convertvector(
        __builtin_convertvector(iy, FV) * width_f + __builtin_convertvector(ix, FV), IV);
    std::memcpy(pc->off + i, &o, sizeof(o));
    Store(pc->in + i, Ones(ins));
    Store(pc->tau + i, Keep(ins, tau));
    Store(pc->xn + i, Keep(ins, xn));
    Store(pc->yn + i, Keep(ins, yn));
    Store(pc->iz + i, Keep(ins, iz));
    Store(pc->q[0] + i, Keep(ins, q.x));
    Store(pc->q[1] + i, Keep(ins, q.y));
    Store(pc->q[2] + i, Keep(ins, q.z));
    Store(pc->q0[0] + i, Keep(ins, q0.x));
    Store(pc->q0[1] + i, Keep(ins, q0.y));
    Store(pc->q0[2] + i, Keep(ins, q0.z));
    Store(pc->dd[0] + i, Keep(ins, (tc.x - tc.z * xn) * iz_d));
    Store(pc->dd[1] + i, Keep(ins, (tc.y - tc.z * yn) * iz_d));
  }
}

template <int... K>
RSSLAM_RS_FN void ProjectChunkOfDegree(const RsKernelInputs& in, int c0, int cn, ProjectedChunk* pc,
                                       std::integer_sequence<int, K...>) {
  ((in.degree == K + 1 ? ProjectChunk<K + 1>(in, c0, cn, pc) : void()), ...);
}

// N parameters: 12 (pose, velocity) or 14 (and affine). Over 80 lines on purpose: the SIMD
// kernel's residual and normal-equation pass over a chunk stays in one loop.
template <int N>
RSSLAM_RS_KERNEL void RunRsKernel(const RsKernelInputs& in, RsKernelSums<N>* out) {
  static_assert(N == 12 || N == 14, "pose, velocity [+ affine]");
  constexpr int kGeometric = 12;  // pose, velocity; affine follows
  constexpr bool kAffine = N == kGeometric + 2;
  constexpr int kChunk = kRsChunk;
  constexpr int kPrefetchAhead = 32;
  static_assert(kChunk % kLanes == 0, "chunks hold whole lane blocks");
  ProjectedChunk pc;
  const int* off = pc.off;
  const float *wx = pc.wx, *wy = pc.wy;
  alignas(32) float smp[4 * kChunk];  // (I, gx, gy, 0) per point, at SampleSlot
  // √w J', √w r: Σ w J'J'ᵀ and Σ w J' r are their products (one array instead of J' and w J').
  alignas(32) float c_j[N][kChunk], c_r[kChunk];
  const size_t row4 = 4 * static_cast<size_t>(in.width);
  const FV k_huber = Splat(in.huber_k);
  const FV inf = Splat(std::numeric_limits<float>::infinity());
  constexpr int kNumH = RsKernelSums<N>::kNumH;
  DV h[kNumH], g[N];  // lane-wise sums of the chunks' float sums
  for (DV& e : h) e = DV{};
  for (DV& e : g) e = DV{};

  for (int c0 = 0; c0 < in.n; c0 += kChunk) {
    const int cn = PadToLanes(std::min(kChunk, in.n - c0));

    ProjectChunkOfDegree(in, c0, cn, &pc, std::make_integer_sequence<int, kRsMaxDegree>());

    // B: bilinear (I, gx, gy) at the projected points: both pixels of a cell row in one load,
    // a lane block at a time (the sample slots are constants).
    for (int i = 0; i < cn; i += kLanes) {
      const bool prefetch = i + kPrefetchAhead < cn;
#pragma GCC unroll 8
      for (int j = 0; j < kLanes; ++j) {
        if (prefetch) {
          const float* pf = in.igg + 4 * static_cast<size_t>(off[i + j + kPrefetchAhead]);
          __builtin_prefetch(pf);
          __builtin_prefetch(pf + row4);
        }
        const float* p0 = in.igg + 4 * static_cast<size_t>(off[i + j]);
        const float* p1 = p0 + row4;
        const F8 top = Load8(p0);
        const F8 rows = top + wy[i + j] * (Load8(p1) - top);
        const F4 left = __builtin_shufflevector(rows, rows, 0, 1, 2, 3);
        const F4 right = __builtin_shufflevector(rows, rows, 4, 5, 6, 7);
        const F4 sample = left + wx[i + j] * (right - left);
        std::memcpy(smp + 4 * (i + SampleSlot(j)), &sample, sizeof(sample));
      }
    }

    // C: residuals, weights, Jacobians.
    FV cost = FV{}, r2 = FV{}, isum = FV{}, i2sum = FV{}, num = FV{}, good = FV{};
    for (int i = 0; i < cn; i += kLanes) {
      const int gi = c0 + i;
      FV s, su, sv;
      ToLanes(smp + 4 * i, &s, &su, &sv);
      // Invalid pixels (non-finite samples) are dropped like points outside the image.
      const IV valid = (Load(pc.in + i) > 0.5f) & (Abs(s + su + sv) < inf);
      const FV valid01 = Ones(valid);
      const FV ikf = Load(in.intensity + gi);
      const FV r = Keep(valid, in.a * ikf + in.b_affine - s);  // eq. 2.17
      const FV gu = Keep(valid, su), gv = Keep(valid, sv);
      const FV gx = in.fx * gu, gy = in.fy * gv;
      const FV rr = r * r;
      good += Ones(valid & (rr < in.diff_c + in.diff_g * (gu * gu + gv * gv)));
      num += valid01;
      r2 += rr;
      const FV ikf_v = valid01 * ikf;
      isum += ikf_v;
      i2sum += ikf_v * ikf;

      // The weight first: √w scales the Jacobian, which is linear in G (√w J' below).
      const FV drdd = gx * Load(pc.dd[0] + i) + gy * Load(pc.dd[1] + i);  // ProjectedChunk::dd
      const FV inv_var =
          1.0f / (in.two_sigma_i_sq + in.var_weight * Load(in.var + gi) * (drdd * drdd));
      const FV inv_sigma = RsSqrt(inv_var);
      const FV en = Abs(r) * inv_sigma;  // eq. 2.15
      // Huber without branches: weight min(1, k/e) = k / max(e, k), cost ½ min(e, k)² +
      // k (e − min(e, k)); √w = √(k / max(e, k)) / σ.
      const FV ek = Min(en, k_huber);
      const FV sw = Keep(valid, RsSqrt(k_huber / Max(en, k_huber)) * inv_sigma);
      cost += valid01 * (0.5f * ek * ek + k_huber * (en - ek));
      Store(c_r + i, sw * r);

      const FV tau = Load(pc.tau + i);
      const FV xn = Load(pc.xn + i), yn = Load(pc.yn + i), iz = Load(pc.iz + i);
      const V3 q{Load(pc.q[0] + i), Load(pc.q[1] + i), Load(pc.q[2] + i)};
      const V3 q0{Load(pc.q0[0] + i), Load(pc.q0[1] + i), Load(pc.q0[2] + i)};
      const FV tau2 = tau * tau;
      const RowCoefficients rc = RowCoefficientsAt(tau2 * in.w_sq);
      // Exp(−τω) x = x − a1 ω×x + a2 ω×(ω×x); its transpose flips the sign of a1.
      const FV a1 = tau * rc.s1, a2 = tau2 * rc.s2;
      // ∂q/∂τ = −ω × q − Exp(−τω) v, and its image motion ∂(x_n, y_n)/∂τ.
      const V3 Rv = Combine(in.v, -a1, in.w_x_v, a2, in.w_x_w_x_v);
      const V3 wq = Cross(in.w, q);
      const FV dqx = -wq.x - Rv.x, dqy = -wq.y - Rv.y, dqz = -wq.z - Rv.z;
      const FV dx_dtau = iz * (dqx - xn * dqz), dy_dtau = iz * (dqy - yn * dqz);
      const FV inv_denom = 1.0f / (1.0f - in.rb * dy_dtau);
      // J' = G_x dx + G_y dy with dy = ∂y/∂θ / denom, dx = ∂x/∂θ + ∂x/∂τ b dy: the weight of
      // ∂y/∂θ, then (G ∂n/∂q) at fixed τ as B_q and through the rotation as B; all scaled by √w.
      const FV sgx = sw * gx;
      const FV cyw = (sw * gy + sgx * dx_dtau * in.rb) * inv_denom;
      const V3 Bq{sgx * iz, cyw * iz, -(sgx * xn + cyw * yn) * iz};
      const V3 wB = Cross(in.w, Bq);
      const V3 B = Combine(Bq, a1, wB, a2, Cross(in.w, wB));  // Exp(−τω)ᵀ B_q
      const V3 rot = Cross(q0, B);                            // −B [q₀]×
      const V3 e = Cross(Bq, q);
      const V3 we = Cross(in.w, e);
      const V3 jl = Combine(e, tau * rc.s2, we, tau2 * rc.s3, Cross(in.w, we));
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
      if constexpr (kAffine) {
        Store(c_j[kGeometric] + i, -sw * ikf);
        Store(c_j[kGeometric + 1] + i, -sw);
      }
    }
    out->cost += Sum(cost);
    out->r2 += Sum(r2);
    out->i += Sum(isum);
    out->i2 += Sum(i2sum);
    out->num += static_cast<int>(Sum(num));
    out->good += static_cast<int>(Sum(good));

    // D: Σ w J Jᵀ (upper triangle) by tiles, Σ w J r (as the √w-scaled products).
    for (int p0 = 0; p0 < kGeometric; p0 += 3) {
      AccumulateTile<N, 3, 3, true>(c_j, cn, p0, p0, h);
      for (int q0 = p0 + 3; q0 < kGeometric; q0 += 3) {
        AccumulateTile<N, 3, 3, false>(c_j, cn, p0, q0, h);
      }
      if constexpr (kAffine) AccumulateTile<N, 3, 2, false>(c_j, cn, p0, kGeometric, h);
    }
    if constexpr (kAffine) {
      AccumulateTile<N, 2, 2, true>(c_j, cn, kGeometric, kGeometric, h);
    }
    FV gg[N];
    for (FV& e : gg) e = FV{};
    for (int i = 0; i < cn; i += kLanes) {
      const FV r = Load(c_r + i);
      for (int p = 0; p < N; ++p) gg[p] += r * Load(c_j[p] + i);
    }
    for (int p = 0; p < N; ++p) g[p] += __builtin_convertvector(gg[p], DV);
  }
  for (int m = 0; m < kNumH; ++m) {
    for (int k = 0; k < kLanes; ++k) out->h[m] += h[m][k];
  }
  for (int p = 0; p < N; ++p) {
    for (int k = 0; k < kLanes; ++k) out->g[p] += g[p][k];
  }
}
