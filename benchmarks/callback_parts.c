// Per-call cost of the parts of the native suction callback, with hot caches, for
// benchmarks/bench_callback_parts.py: the law's own source (hopper_mj/physics/aero_native.c)
// is included, so its static functions are timed as compiled there, with the same flags.
//
// Also an alternative plane kernel that is not used (the "grid moment" form): on a regular
// k x k grid of patches at one height the gaps are G + a x_i + b y_j, and the force and
// torque follow from six cutoff-weighted moments of the patch positions. It is here to
// measure what it would save; its results differ from the kernel's at rounding level.

#define _POSIX_C_SOURCE 199309L
#include "aero_native.c"

#include <time.h>

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static volatile double sink;  // keeps every timed result alive

// A callback's signature doing nothing: what an indirect call costs.
static void no_work(const mjModel* m, mjData* d) {
  (void)m;
  (void)d;
}

// The inputs the plane path gets from wrench() for the state in d (plane_input()); 0 if the
// model's law does not take that path.
static int plane_inputs(const mjModel* m, const mjData* d, PlaneIn* in, mjtNum vel6[6]) {
  int n = 0;
  const mjtNum* p = law_params(m, &n);
  if (!p || (int)p[2] < 0) return 0;
  body_velocity(m, d, (int)p[1], vel6);
  return plane_input(m, d, p, n, vel6, in);
}

#ifdef HOPPER_HAVE_AVX2_PATH
// The grid moment form for a k x k grid, k a multiple of 4 (columns in the lanes).
#define GRID_MAX 32
typedef struct {
  int k;                 // patches a side
  mjtNum x[GRID_MAX];    // row positions
  v4d y[GRID_MAX / 4];   // column positions, four to a lane group
  mjtNum z0, wt;
} Grid;

static int grid_of(const PlaneIn* in, Grid* g) {
  int k = 4;
  while (k * k < in->n && k < GRID_MAX) k += 4;
  if (k * k != in->n) return 0;
  const mjtNum* pk = in->patches;
  for (int j = 0; j < in->n; j++) {
    const mjtNum* q = pk + HOPPER_PATCH_STRIDE * j;
    const mjtNum* row = pk + HOPPER_PATCH_STRIDE * k * (j / k);  // first patch of its row
    const mjtNum* col = pk + HOPPER_PATCH_STRIDE * (j % k);      // its column's first patch
    if (q[0] != row[0] || q[1] != col[1] || q[2] != pk[2] || q[3] != pk[3]) {
      return 0;
    }
  }
  g->k = k;
  for (int i = 0; i < k; i++) {
    g->x[i] = pk[HOPPER_PATCH_STRIDE * k * i];
    g->y[i / 4][i % 4] = pk[HOPPER_PATCH_STRIDE * i + 1];
  }
  g->z0 = pk[2], g->wt = pk[3];
  return 1;
}

__attribute__((target("avx2"), noinline)) static void grid_sums(const PlaneIn* in,
                                                                const Grid* g,
                                                                mjtNum out[6]) {
  const mjtNum *R = in->R, *v = in->v, *w = in->w;
  const v4d zero = {0, 0, 0, 0}, one = zero + 1.0;
  const v4d ks = zero + in->ks, base = zero + (in->g0 + R[8] * g->z0), ry = zero + R[7];
  // per lane: sum over rows i and lane groups of c, x c, x^2 c, y c, x y c, y^2 c
  v4d c0 = zero, c1 = zero, c2 = zero, a = zero, b = zero, e = zero;
  for (int l = 0; l < g->k / 4; l++) {
    v4d y = g->y[l];
    v4d col = base + ry * y;  // column part of gap
    v4d s0 = zero, s1 = zero, s2 = zero;
    for (int i = 0; i < g->k; i++) {
      v4d gap = col + R[6] * g->x[i];
      gap = (v4d)((v4l)gap & ~(gap < zero));
      v4d s = gap * ks;
      v4d c = one / (s * s * s + one);  // Eq. (z3)
      s0 += c, s1 += g->x[i] * c, s2 += (g->x[i] * g->x[i]) * c;
    }
    c0 += s0, c1 += s1, c2 += s2, a += y * s0, b += y * s1, e += (y * y) * s0;
  }
  mjtNum wm = g->wt * in->mo, z = g->z0;
  mjtNum S0 = wm * ((c0[0] + c0[1]) + (c0[2] + c0[3]));
  mjtNum Sx = wm * ((c1[0] + c1[1]) + (c1[2] + c1[3]));
  mjtNum Sxx = wm * ((c2[0] + c2[1]) + (c2[2] + c2[3]));
  mjtNum Sy = wm * ((a[0] + a[1]) + (a[2] + a[3]));
  mjtNum Sxy = wm * ((b[0] + b[1]) + (b[2] + b[3]));
  mjtNum Syy = wm * ((e[0] + e[1]) + (e[2] + e[3]));
  mjtNum S1[3] = {Sx, Sy, z * S0};
  mjtNum S2[9] = {Sxx, Sxy, z * Sx, Sxy, Syy, z * Sy, z * Sx, z * Sy, z * z * S0};
  mjtNum m1[3], A[9], M[9];  // m1 = R S1, M = R S2 R^T (world moments of the lever arms)
  for (int r = 0; r < 3; r++) {
    m1[r] = R[3 * r] * S1[0] + R[3 * r + 1] * S1[1] + R[3 * r + 2] * S1[2];
    for (int k = 0; k < 3; k++) {
      A[3 * r + k] = R[3 * r] * S2[k] + R[3 * r + 1] * S2[3 + k] + R[3 * r + 2] * S2[6 + k];
    }
  }
  for (int r = 0; r < 3; r++) {
    for (int k = 0; k < 3; k++) {
      M[3 * r + k] =
          A[3 * r] * R[3 * k] + A[3 * r + 1] * R[3 * k + 1] + A[3 * r + 2] * R[3 * k + 2];
    }
  }
  mjtNum nax = in->nax, naz = in->naz, dn = naz - nax;
  mjtNum u[3] = {S0 * v[0] + (w[1] * m1[2] - w[2] * m1[1]),
                 S0 * v[1] + (w[2] * m1[0] - w[0] * m1[2]),
                 S0 * v[2] + (w[0] * m1[1] - w[1] * m1[0])};
  out[0] = nax * u[0], out[1] = nax * u[1], out[2] = naz * u[2];
  mjtNum nv[3] = {nax * v[0], nax * v[1], naz * v[2]}, tr = M[0] + M[4] + M[8];
  mjtNum Mw[3];
  for (int r = 0; r < 3; r++) Mw[r] = M[3 * r] * w[0] + M[3 * r + 1] * w[1] + M[3 * r + 2] * w[2];
  // sum r x N (v + w x r) = m1 x N v + nax (tr M w - M w) + dn (w_x M_yy - w_y M_xy, ...)
  out[3] = (m1[1] * nv[2] - m1[2] * nv[1]) + nax * (tr * w[0] - Mw[0]) +
           dn * (w[0] * M[4] - w[1] * M[1]);
  out[4] = (m1[2] * nv[0] - m1[0] * nv[2]) + nax * (tr * w[1] - Mw[1]) +
           dn * (w[1] * M[0] - w[0] * M[1]);
  out[5] = (m1[0] * nv[1] - m1[1] * nv[0]) + nax * (tr * w[2] - Mw[2]);
}
#endif

// The grid moment form's (force, torque) at the state in d; 0 where it does not apply.
int hopper_bench_grid_wrench(const mjModel* m, const mjData* d, mjtNum out[6]) {
#ifdef HOPPER_HAVE_AVX2_PATH
  PlaneIn in;
  mjtNum vel6[6];
  Grid g;
  if (!have_avx2() || !plane_inputs(m, d, &in, vel6) || !grid_of(&in, &g)) return 0;
  grid_sums(&in, &g, out);
  return 1;
#else
  (void)m, (void)d, (void)out;
  return 0;
#endif
}

// The Winkler bed's points at the state in d: -2 without the bed, -1 when add_bed_forces
// skips them all by their extent (the usual case in flight), else how many bear: the
// points whose own evaluation by bed_points_scalar pushes (the law's tests, point by point).
int hopper_bench_bed_points(const mjModel* m, const mjData* d) {
  int n = 0;
  const mjtNum* p = law_params(m, &n);
  if (!p || (int)p[12] != 1 || (int)p[2] < 0) return -2;
  mjtNum vel6[6];
  int body = (int)p[1];
  body_velocity(m, d, body, vel6);
  const mjtNum *R = d->xmat + 9 * body, *xpos = d->xpos + 3 * body;
  mjtNum plane_z = m->geom_pos[3 * (int)p[2] + 2];
  if (bed_out_of_reach(p, R, xpos[2], plane_z)) return -1;
  BedIn one = bed_input(p, n, xpos, R, vel6 + 3, vel6, plane_z);
  int n_point = one.n, bearing = 0;
  one.n = 1;
  for (int j = 0; j < n_point; j++, one.pts += HOPPER_PATCH_STRIDE) {
    mjtNum sum[6] = {0, 0, 0, 0, 0, 0};
    bed_points_scalar(&one, sum);
    bearing += sum[2] > 0;
  }
  return bearing;
}

// Seconds per call of part `part` over n calls at the state in d (hot caches), or -1 where
// the part does not apply: 0 an indirect call of a callback that does no work, 1 the law's
// lookup (law_params), 2 the body's velocity, 3 the plane path's lane sums (the kernel),
// 4 the J^T product (apply_wrench), 5 wrench() (1 + 2 + 3 + 8 and set-up), 6 the
// callback's whole work (hopper_aero_qfrc), 7 the grid moment form in place of 3, 8 the
// Winkler bed's points (add_bed_forces; -1 without the bed).
double hopper_bench_part(const mjModel* m, mjData* d, int part, long n) {
  PlaneIn in;
  mjtNum vel6[6], out[6], force[3] = {0.1, 0.2, 0.3}, torque[3] = {1e-3, 2e-3, 3e-3};
  mjtNum qfrc[64] = {0};  // the generalized force (the hopper has 7 dofs)
  int np = 0;
  if (m->nv > 64 || !plane_inputs(m, d, &in, vel6)) return -1;
  const mjtNum* p = law_params(m, &np);
  int body = (int)p[1];
  if (part == 8 && (int)p[12] != 1) return -1;
  mjtNum plane_z = m->geom_pos[3 * (int)p[2] + 2];
#ifdef HOPPER_HAVE_AVX2_PATH
  Grid g;
  if (part == 7 && (!have_avx2() || !grid_of(&in, &g))) return -1;
#else
  if (part == 7) return -1;
#endif
  void (*volatile callee)(const mjModel*, mjData*) = no_work;
  double t0 = now_s();
  for (long i = 0; i < n; i++) {
    switch (part) {
      case 0: callee(m, d); break;
      case 1: sink = law_params(m, &np)[4]; break;
      case 2: body_velocity(m, d, body, vel6); sink = vel6[2]; break;
      case 3: plane_sums(&in, out, 1); sink = out[2]; break;
      case 4: apply_wrench(m, d, force, torque, d->xpos + 3 * body, body, qfrc); break;
      case 5: wrench(m, d, force, torque, &body, 1); sink = force[2]; break;
      case 6: hopper_aero_qfrc(m, d, qfrc); break;
#ifdef HOPPER_HAVE_AVX2_PATH
      case 7: grid_sums(&in, &g, out); sink = out[2]; break;
#endif
      case 8:
        add_bed_forces(p, np, d->xpos + 3 * body, in.R, in.v, in.w, plane_z, force, torque,
                       1);
        sink = force[2];
        break;
      default: return -1;
    }
  }
  double dt = (now_s() - t0) / (double)n;
  sink = qfrc[0];
  return dt;
}
