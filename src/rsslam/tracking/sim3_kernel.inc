// One evaluation of Sim3Tracker's normal equations over a level, written once on GCC/Clang vector
// extensions: sim3_tracker.cc includes this file twice, with RSSLAM_SIM3_LANES 4 (x86-64 baseline,
// SSE2) and, inside a region compiled for AVX2 + FMA, 8. Expects Sim3KernelInputs and
// Sim3KernelSums (sim3_tracker.cc) and defines RunSim3Kernel in the including namespace.
//
// The formulas are photometric_model.h's EvaluatePhotometric and EvaluateDepth (the tests compare
// both kernels with them), in float. As SE3Tracker's kernel, one fused pass over chunks of points
// that stay in L1:
//  A (vectorised) q = sR p + t, projection, bilinear cell offsets and weights;
//  B (scalar gathers) the current keyframe's (I, gx, gy) and its inverse depth (value, pixel
//    derivatives, variance) at the warped points;
//  C (vectorised) both residuals, their variance-normalised Huber weights and the upper triangle
//    of the 7×7 normal equations, in float per chunk and added into double per chunk.
// Points outside the image or behind the camera, samples that are not finite and depth cells
// without four usable estimates get weight 0 through lane masks, never a branch.

typedef float VF __attribute__((vector_size(4 * RSSLAM_SIM3_LANES)));
typedef int32_t VI __attribute__((vector_size(4 * RSSLAM_SIM3_LANES)));
constexpr int kLanes = RSSLAM_SIM3_LANES;
static_assert(kTrackingLanes % kLanes == 0, "reference arrays are padded to whole lane blocks");

inline VF Splat(float c) { return VF{} + c; }
inline VF Load(const float* p) {
  VF v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store(float* p, VF v) { std::memcpy(p, &v, sizeof v); }
inline VF And(VI m, VF a) { return (VF)(m & (VI)a); }
inline VF Abs(VF a) { return (VF)((VI)a & (VI{} + 0x7fffffff)); }
inline VF Min(VF a, VF b) {  // b where a is NaN
  const VI m = a < b;
  return (VF)((m & (VI)a) | (~m & (VI)b));
}
inline VF Max(VF a, VF b) {
  const VI m = a > b;
  return (VF)((m & (VI)a) | (~m & (VI)b));
}
inline VF Sqrt(VF a) {
#if RSSLAM_SIM3_LANES == 8
  return (VF)_mm256_sqrt_ps((__m256)a);
#elif defined(__SSE2__)
  return (VF)_mm_sqrt_ps((__m128)a);
#else
  for (int k = 0; k < kLanes; ++k) a[k] = std::sqrt(a[k]);
  return a;
#endif
}
inline double SumLanes(VF a) {
  double s = 0;
  for (int k = 0; k < kLanes; ++k) s += a[k];
  return s;
}

// (g_u, g_v) · ∂(u, v)/∂δ for δ ∈ se(3) with G = (fx g_u, fy g_v), as GradientTimesDPixelDPose.
inline void GradientTimesDPixelDPose(VF gx, VF gy, VF xn, VF yn, VF iz, VF j[6]) {
  const VF one = Splat(1.0f), xy = xn * yn;
  j[0] = iz * gx;
  j[1] = iz * gy;
  j[2] = -(gx * xn + gy * yn) * iz;
  j[3] = -(gx * xy + gy * (one + yn * yn));
  j[4] = gx * (one + xn * xn) + gy * xy;
  j[5] = gy * xn - gx * yn;
}

// Huber weight and cost of the normalised residual e = |r| / σ: weight min(1, k/e) / σ², cost
// ½ min(e,k)² + k (e − min(e,k)); 0 outside `valid`.
inline void Huber(VI valid, VF r, VF inv_var, VF k, VF* w, VF* cost) {
  const VF e = Abs(r) * Sqrt(inv_var);
  const VF ek = Min(e, k);
  *w = And(valid, (k / Max(e, k)) * inv_var);
  *cost += And(valid, Splat(0.5f) * ek * ek + k * (e - ek));
}

// Over 80 lines on purpose: a SIMD kernel, its three phases fused in one chunk loop.
__attribute__((noinline)) void RunSim3Kernel(const Sim3KernelInputs& in, Sim3KernelSums* out) {
  constexpr int kChunk = 256;
  constexpr int kPrefetchAhead = 32;
  static_assert(kChunk % kTrackingLanes == 0, "chunks hold whole lane blocks");
  alignas(32) int off[kChunk];
  alignas(32) float wx[kChunk], wy[kChunk], c_xn[kChunk], c_yn[kChunk], c_iz[kChunk];
  alignas(32) int32_t c_in[kChunk];
  alignas(32) float s_i[kChunk], s_gu[kChunk], s_gv[kChunk];
  alignas(32) float d_val[kChunk], d_du[kChunk], d_dv[kChunk], d_var[kChunk];
  const size_t row4 = 4 * static_cast<size_t>(in.width), row2 = row4 / 2;
  VI lane;
  for (int k = 0; k < kLanes; ++k) lane[k] = k;
  const VF one = Splat(1.0f), zero = VF{}, k = Splat(in.huber_k);
  const VF inf = Splat(std::numeric_limits<float>::infinity());
  const VF fx = Splat(in.fx), fy = Splat(in.fy), cx = Splat(in.cx), cy = Splat(in.cy);
  const VF t0 = Splat(in.t[0]), t1 = Splat(in.t[1]), t2 = Splat(in.t[2]);

  for (int c0 = 0; c0 < in.n; c0 += kChunk) {
    const int cn = PadToLanes(std::min(kChunk, in.n - c0));

    // A: the bilinear cell of points outside is pixel (1, 1) (any readable cell: weight 0).
    for (int i = 0; i < cn; i += kLanes) {
      const int gi = c0 + i;
      const VF x = Load(in.x + gi), y = Load(in.y + gi), z = Load(in.z + gi);
      VF q[3];
      for (int r = 0; r < 3; ++r) {
        q[r] = Splat(in.sR[r][0]) * x + Splat(in.sR[r][1]) * y + Splat(in.sR[r][2]) * z +
               Splat(in.t[r]);
      }
      const VF iz = one / Max(q[2], Splat(1e-6f));
      const VF xn = q[0] * iz, yn = q[1] * iz;
      const VF u = fx * xn + cx, v = fy * yn + cy;
      const VI ins = (q[2] > Splat(1e-6f)) & (u > one) & (v > one) & (u < Splat(in.u_max)) &
                     (v < Splat(in.v_max)) & ((lane + gi) < (VI{} + in.n));
      // NaN-safe: lanes outside convert a constant, never a wild value.
      const VF uc = (VF)((ins & (VI)u) | (~ins & (VI)Splat(1.5f)));
      const VF vc = (VF)((ins & (VI)v) | (~ins & (VI)Splat(1.5f)));
      const VI ix = __builtin_convertvector(uc, VI), iy = __builtin_convertvector(vc, VI);
      Store(wx + i, uc - __builtin_convertvector(ix, VF));
      Store(wy + i, vc - __builtin_convertvector(iy, VF));
      const VI o = iy * (VI{} + in.width) + ix;
      std::memcpy(off + i, &o, sizeof o);
      Store(c_xn + i, And(ins, xn));
      Store(c_yn + i, And(ins, yn));
      Store(c_iz + i, And(ins, iz));
      std::memcpy(c_in + i, &ins, sizeof ins);
    }

    // B: (I, gx, gy) from the interleaved image, (D, V) from the depth cells (D is NaN where a
    // pixel has no usable estimate, so any such corner makes the sample non-finite).
    for (int i = 0; i < cn; ++i) {
      if (i + kPrefetchAhead < cn) {
        const size_t o = static_cast<size_t>(off[i + kPrefetchAhead]);
        __builtin_prefetch(in.igg + 4 * o);
        __builtin_prefetch(in.igg + 4 * o + row4);
        __builtin_prefetch(in.depth + 2 * o);
        __builtin_prefetch(in.depth + 2 * o + row2);
      }
      const size_t o = static_cast<size_t>(off[i]);
      const float ax = wx[i], ay = wy[i], bx = 1.0f - ax, by = 1.0f - ay;
      const float* p0 = in.igg + 4 * o;
      const float* p1 = p0 + row4;
      float s[3];
      for (int c = 0; c < 3; ++c) {
        s[c] = by * (bx * p0[c] + ax * p0[4 + c]) + ay * (bx * p1[c] + ax * p1[4 + c]);
      }
      s_i[i] = s[0];
      s_gu[i] = s[1];
      s_gv[i] = s[2];
      const float* d0 = in.depth + 2 * o;  // D00 V00 D01 V01
      const float* d1 = d0 + row2;         // D10 V10 D11 V11
      d_val[i] = by * (bx * d0[0] + ax * d0[2]) + ay * (bx * d1[0] + ax * d1[2]);
      d_du[i] = by * (d0[2] - d0[0]) + ay * (d1[2] - d1[0]);
      d_dv[i] = bx * (d1[0] - d0[0]) + ax * (d1[2] - d0[2]);
      d_var[i] = by * (bx * d0[1] + ax * d0[3]) + ay * (bx * d1[1] + ax * d1[3]);
    }

    // C: both residuals and the normal equations.
    VF h[28], g[7];
    for (VF& e : h) e = zero;
    for (VF& e : g) e = zero;
    VF cost = zero, num_ph = zero, num_d = zero, good = zero;
    for (int i = 0; i < cn; i += kLanes) {
      const int gi = c0 + i;
      VI ins;
      std::memcpy(&ins, c_in + i, sizeof ins);
      const VF xn = Load(c_xn + i), yn = Load(c_yn + i), iz = Load(c_iz + i);
      const VF z_ref = Load(in.z + gi), var_ref = Load(in.var + gi);

      // Photometric, eq. 2.17 with the fixed affine model; the Jacobian is −jp.
      const VF s = Load(s_i + i), su = Load(s_gu + i), sv = Load(s_gv + i);
      const VI pv = ins & (Abs(s + su + sv) < inf);  // false for a non-finite sample
      const VF ikf = Load(in.intensity + gi);
      const VF r = And(pv, Splat(in.a) * ikf + Splat(in.b) - s);
      const VF gu = And(pv, su), gv = And(pv, sv);
      const VF gx = fx * gu, gy = fy * gv;
      good += And(pv & (r * r < Splat(in.diff_c) + Splat(in.diff_g) * (gu * gu + gv * gv)), one);
      num_ph += And(pv, one);
      // ∂r/∂D (sign dropped, it is squared): G · ∂pixel/∂D (DPixelDIdepth); 1/D = z_ref.
      const VF drdd = (gx * (t0 - t2 * xn) + gy * (t1 - t2 * yn)) * iz * z_ref;
      const VF inv_var_p =  // eq. 2.16
          one / (Splat(in.two_sigma_i_sq) + Splat(in.var_weight) * var_ref * drdd * drdd);
      VF wp;
      Huber(pv, r, inv_var_p, k, &wp, &cost);
      VF jp[6];
      GradientTimesDPixelDPose(gx, gy, xn, yn, iz, jp);

      // Inverse depth: r_d = 1/q_z − D_cur(u, v), Jacobian ∂(1/q_z)/∂ζ − G_D · ∂pixel/∂δ.
      const VF dd = Load(d_val + i), ddu = Load(d_du + i), ddv = Load(d_dv + i);
      const VF dvar = Load(d_var + i);
      const VI dvld = ins & (Abs(dd + ddu + ddv + dvar) < inf);
      const VF rd = And(dvld, iz - dd);
      const VF Gx = fx * And(dvld, ddu), Gy = fy * And(dvld, ddv);
      const VF izm = And(dvld, iz), xnm = And(dvld, xn), ynm = And(dvld, yn);
      VF jd[7];
      GradientTimesDPixelDPose(Gx, Gy, xnm, ynm, izm, jd);
      jd[0] = zero - jd[0];
      jd[1] = zero - jd[1];
      jd[2] = zero - izm * izm - jd[2];
      jd[3] = zero - ynm * izm - jd[3];
      jd[4] = xnm * izm - jd[4];
      jd[5] = zero - jd[5];
      jd[6] = zero - izm;
      // ∂r_d/∂D_ref = ∂(1/q_z)/∂D − G_D · ∂pixel/∂D = iz z_ref ((1 − t_z iz) − G_D · (t − t_z n)).
      const VF drd_dd =
          izm * z_ref * ((one - t2 * izm) - (Gx * (t0 - t2 * xnm) + Gy * (t1 - t2 * ynm)));
      const VF var_d = And(dvld, dvar) + Splat(in.var_weight) * drd_dd * drd_dd * var_ref;
      // Lanes outside have variance 0 (1/0 = ∞) and residual 0: masked in Huber.
      const VF inv_var_d = And(dvld, one / Max(var_d, Splat(1e-30f)));
      VF wd;
      Huber(dvld, rd, inv_var_d, k, &wd, &cost);
      num_d += And(dvld, one);

      const VF wpr = wp * r, wdr = wd * rd;
      int m = 0;  // row-major upper triangle; the photometric term has no σ column
      for (int p = 0; p < 6; ++p) {
        const VF wjp = wp * jp[p], wjd = wd * jd[p];
        g[p] += wdr * jd[p] - wpr * jp[p];  // photometric J = −jp
        for (int q = p; q < 6; ++q) h[m++] += wjp * jp[q] + wjd * jd[q];
        h[m++] += wjd * jd[6];
      }
      g[6] += wdr * jd[6];
      h[m] += wd * jd[6] * jd[6];
    }
    for (int m = 0; m < 28; ++m) out->h[m] += SumLanes(h[m]);
    for (int p = 0; p < 7; ++p) out->g[p] += SumLanes(g[p]);
    out->cost += SumLanes(cost);
    out->photometric += static_cast<int>(SumLanes(num_ph));
    out->depth += static_cast<int>(SumLanes(num_d));
    out->good += static_cast<int>(SumLanes(good));
  }
}
