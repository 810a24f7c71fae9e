// The suction/drag law of hopper_mj.physics.aero as a native mjcb_passive callback, and the
// granular bed's Winkler contact where the law carries it (add_bed_forces).
//
// Same law, same per-model parameters: everything is read, every call, through the mjModel
// and mjData pointers MuJoCo passes in (the custom numeric field "hopper_aero", whose layout
// hopper_mj/physics/aero.py defines). Nothing is cached, so the callback is safe under
// mujoco.rollout's threads and with any number of models in one process.
//
// Compiled on first use by hopper_mj/physics/native.py against the headers that ship in the
// installed mujoco wheel; hopper_aero_header_version() lets the loader refuse a library
// built against other headers. The Python law is the reference: the loader checks the two
// agree on every model before installing this one. RK4 calls mjcb_passive four times per
// step, so the patches are evaluated in blocks of lanes (the cubic law on a plane, and the
// bed's points, four per AVX2 register where the processor has AVX2), and the wrench
// reaches qfrc_passive through the body's dof chain (apply_wrench), not mj_applyFT's dense
// Jacobians (docs/native.md).
// Built with -ffp-contract=off, never -ffast-math: the reference is matched to rounding,
// and vector lanes round as scalars do.

#include <math.h>
#include <string.h>

#include <mujoco/mujoco.h>

// The numeric layout comes from hopper_mj/physics/aero.py (-D flags, native.layout_defines).
#if !defined(HOPPER_LAYOUT_VERSION) || !defined(HOPPER_HEADER_SIZE) || \
    !defined(HOPPER_PATCH_STRIDE)
#error "build through hopper_mj.physics.native.build(), which defines the numeric layout"
#endif
#define BLOCK 8  // patches evaluated together by the general path, in lanes (see wrench())

static const char kNumericName[] = "hopper_aero";

int hopper_aero_header_version(void) { return mjVERSION_HEADER; }
int hopper_aero_layout_version(void) { return HOPPER_LAYOUT_VERSION; }

// The heightfield geom's grid cell under (x, y) (clipped to the grid): the position (u, v)
// in it and its corner heights h = (h00, h10, h01, h11), normalised. Operation for
// operation as _hfield_cell() in hopper_mj/physics/surface.py.
static void hfield_cell(const mjModel* m, int geom, mjtNum x, mjtNum y, mjtNum* u, mjtNum* v,
                        mjtNum h[4]) {
  int hid = m->geom_dataid[geom];
  int nrow = m->hfield_nrow[hid], ncol = m->hfield_ncol[hid];
  const mjtNum* size = m->hfield_size + 4 * hid;
  const float* data = m->hfield_data + m->hfield_adr[hid];
  const mjtNum* pos = m->geom_pos + 3 * geom;
  mjtNum sx = size[0], sy = size[1];
  mjtNum dx = 2.0 * sx / (ncol - 1), dy = 2.0 * sy / (nrow - 1);
  mjtNum fc = (x - pos[0] + sx) / dx, fr = (y - pos[1] + sy) / dy;
  if (fc < 0) fc = 0;
  if (fc > ncol - 1.0) fc = ncol - 1.0;
  if (fr < 0) fr = 0;
  if (fr > nrow - 1.0) fr = nrow - 1.0;
  mjtNum cf = floor(fc), rf = floor(fr);
  if (cf > ncol - 2.0) cf = ncol - 2.0;
  if (rf > nrow - 2.0) rf = nrow - 2.0;
  int c = (int)cf, r = (int)rf;
  *u = fc - c;
  *v = fr - r;
  int i00 = r * ncol + c;
  h[0] = data[i00], h[1] = data[i00 + 1];
  h[2] = data[i00 + ncol], h[3] = data[i00 + ncol + 1];
}

// World z of the bed below (x, y); returns 0 and sets *ok = 0 for an unsupported bed.
// Planes and heightfields are horizontal and static (checked in Python). A heightfield is
// evaluated as MuJoCo's collider triangulates it: cell (r, c) split along the diagonal
// from vertex (r, c) to (r+1, c+1), linear on each triangle.
static mjtNum bed_height(const mjModel* m, int bed, mjtNum x, mjtNum y, int* ok) {
  if (m->geom_type[bed] == mjGEOM_PLANE) {
    return m->geom_pos[3 * bed + 2];
  }
  if (m->geom_type[bed] == mjGEOM_HFIELD) {
    mjtNum u, v, h[4];
    hfield_cell(m, bed, x, y, &u, &v, h);
    mjtNum z;
    if (u >= v) {
      z = h[0] + u * (h[1] - h[0]) + v * (h[3] - h[1]);
    } else {
      z = h[0] + u * (h[3] - h[2]) + v * (h[2] - h[0]);
    }
    return m->geom_pos[3 * bed + 2] + z * m->hfield_size[4 * m->geom_dataid[bed] + 2];
  }
  *ok = 0;
  return 0;
}

// The upward unit normal n of the bed's large-scale shape (the heightfield geom "shape")
// below (x, y): the normal of its triangle there; (-0, -0, 1) for shape < 0 (level).
static void shape_normal(const mjModel* m, int shape, mjtNum x, mjtNum y, mjtNum n[3]) {
  mjtNum gx = 0, gy = 0;
  if (shape >= 0) {
    mjtNum u, v, h[4];
    hfield_cell(m, shape, x, y, &u, &v, h);
    int hid = m->geom_dataid[shape];
    const mjtNum* size = m->hfield_size + 4 * hid;
    mjtNum dx = 2.0 * size[0] / (m->hfield_ncol[hid] - 1);
    mjtNum dy = 2.0 * size[1] / (m->hfield_nrow[hid] - 1);
    int lower = u >= v;
    gx = (lower ? h[1] - h[0] : h[3] - h[2]) * (size[2] / dx);
    gy = (lower ? h[3] - h[1] : h[2] - h[0]) * (size[2] / dy);
  }
  mjtNum norm = sqrt(1.0 + gx * gx + gy * gy);
  n[0] = -gx / norm, n[1] = -gy / norm, n[2] = 1.0 / norm;
}

// Whether numeric field i of m is named "hopper_aero": its 12 bytes (name and terminator)
// compared inline, where they fit in the names buffer (strcmp was a call per evaluation).
static int is_law_numeric(const mjModel* m, int i) {
  int adr = m->name_numericadr[i];
  return adr + (int)sizeof kNumericName <= m->nnames &&
         memcmp(m->names + adr, kNumericName, sizeof kNumericName) == 0;
}

// The law's parameters of model m, or NULL if it has none (or a malformed field).
static const mjtNum* law_params(const mjModel* m, int* n_patch) {
  // A linear scan of the (few) numeric fields: cheaper per call than mj_name2id here.
  int id = -1;
  for (int i = 0; i < m->nnumeric; i++) {
    if (is_law_numeric(m, i)) {
      id = i;
      break;
    }
  }
  if (id < 0) return NULL;
  int size = m->numeric_size[id];
  const mjtNum* p = m->numeric_data + m->numeric_adr[id];
  if (size < HOPPER_HEADER_SIZE || (int)p[0] != HOPPER_LAYOUT_VERSION) {
    mju_warning("hopper_aero: numeric field has an unknown layout; no suction applied");
    return NULL;
  }
  int n = (int)p[3], n_point = (int)p[13], field = (int)p[22] == 1;
  if (size != HOPPER_HEADER_SIZE + HOPPER_PATCH_STRIDE * (n + n_point) + (field ? n * n : 0) ||
      (field && ((int)p[23] * (int)p[23] != n || (int)p[9] != 1))) {
    mju_warning("hopper_aero: numeric field size does not match its patch and point counts "
                "(or its pressure field its patch grid)");
    return NULL;
  }
  *n_patch = n;
  return p;
}

// The cutoffs c(z/h) of BLOCK patches from s = (z/A) * scale (scale as in wrench()):
// exp(s) for law 0, 1/(1 + s^3) for law 1. The exp calls come back to back, outside the
// loops that carry the sums, whose registers an exp call would spill (docs/native.md).
static void cutoffs(int law, const mjtNum s[BLOCK], mjtNum c[BLOCK]) {
  if (law == 0) {
    for (int j = 0; j < BLOCK; j++) c[j] = exp(s[j]);  // exp(-z/h), Eqs. (az), (ax)
  } else {
    for (int j = 0; j < BLOCK; j++) c[j] = 1.0 / (s[j] * s[j] * s[j] + 1.0);  // Eq. (z3)
  }
}

// One block of BLOCK patches, structure of arrays: what the lanes share (the law's
// numbers and the body's motion) and each lane's lever arm, gap and normal. Lanes past the
// patch count repeat the block's first patch and are never summed.
typedef struct {
  mjtNum rx[BLOCK], ry[BLOCK], rz[BLOCK];     // lever arms R p_k, world
  mjtNum s[BLOCK], c[BLOCK], kw[BLOCK];       // cutoff argument, cutoff, M omega w_k
  mjtNum nx[BLOCK], ny[BLOCK], nz[BLOCK];     // the bed's normal
  mjtNum f0[BLOCK], f1[BLOCK], f2[BLOCK];     // patch forces
  mjtNum t0[BLOCK], t1[BLOCK], t2[BLOCK];     // their torques about the platform origin
} Lanes;

// The lever arms r = R p_k of a block and the weights M omega w_k.
static void lever_arms(const mjtNum* pb, int nl, const mjtNum R[9], mjtNum mo, Lanes* L) {
  for (int j = 0; j < BLOCK; j++) {
    const mjtNum* pk = pb + HOPPER_PATCH_STRIDE * (j < nl ? j : 0);
    L->rx[j] = R[0] * pk[0] + R[1] * pk[1] + R[2] * pk[2];
    L->ry[j] = R[3] * pk[0] + R[4] * pk[1] + R[5] * pk[2];
    L->rz[j] = R[6] * pk[0] + R[7] * pk[1] + R[8] * pk[2];
    L->kw[j] = mo * pk[3];
  }
}

// The patch forces of a block: alpha_z on the velocity's part along the bed's normal n,
// alpha_x on the rest (Eqs. az, ax normal and tangential to the bed). A level bed's normal
// (-0, -0, 1) gives Eqs. az, ax as written: its products are signed zeros or exact, and
// adding a zero changes no nonzero number.
static void patch_forces(const mjtNum v[3], const mjtNum w[3], mjtNum alpha_z,
                          mjtNum alpha_x, Lanes* L) {
  for (int j = 0; j < BLOCK; j++) {
    mjtNum rx = L->rx[j], ry = L->ry[j], rz = L->rz[j];
    mjtNum vx = v[0] + (w[1] * rz - w[2] * ry);
    mjtNum vy = v[1] + (w[2] * rx - w[0] * rz);
    mjtNum vz = v[2] + (w[0] * ry - w[1] * rx);
    mjtNum n0 = L->nx[j], n1 = L->ny[j], n2 = L->nz[j];
    mjtNum vn = vx * n0 + vy * n1 + vz * n2;
    mjtNum kc = L->kw[j] * L->c[j];
    mjtNum fn = -alpha_z * (kc * vn);
    mjtNum f0 = -alpha_x * (kc * (vx - vn * n0)) + fn * n0;
    mjtNum f1 = -alpha_x * (kc * (vy - vn * n1)) + fn * n1;
    mjtNum f2 = -alpha_x * (kc * (vz - vn * n2)) + fn * n2;
    L->f0[j] = f0, L->f1[j] = f1, L->f2[j] = f2;
    L->t0[j] = ry * f2 - rz * f1;
    L->t1[j] = rz * f0 - rx * f2;
    L->t2[j] = rx * f1 - ry * f0;
  }
}

// ---- The cubic law on a plane: four patches per SIMD lane group ----
//
// On a plane the gap of patch k is affine in its body-frame position p_k: the height of the
// body origin above the plane, g0, plus the z row of R p_k; the normal is (0, 0, 1). With
// the cubic cutoff nothing per patch calls out (no exp, no bed lookup), so the patches run
// PLANE_LANES at a time through the same operations, each lane summing its own patches
// (lane j: patches j, j + 4, ...), and the four lane sums are added pairwise at the end.
// Floating-point order, against the per-patch loop of the general path (and the Python
// reference): the cutoff argument is gap * ((1/h) / A) instead of (gap / A) * (1/h), and
// the patch sums are the lanes' sums (s0 + s1) + (s2 + s3) instead of one running sum;
// every other operation is the same. Lanes past the patch count carry weight 0.
// plane_sums_avx2 (x86-64 with AVX2, chosen at run time) and plane_sums_scalar (any
// machine) do exactly the same operations in the same order, so they give the same bits
// (tests/test_native.py compares them).
#define PLANE_LANES 4

typedef struct {
  const mjtNum* patches;  // the numeric's patch rows (x, y, z, w)
  int n;                  // their count
  const mjtNum *R, *v, *w;  // body orientation, linear and angular velocity (world)
  mjtNum g0;              // height of the body origin above the plane
  mjtNum ks;              // the cutoff argument per metre of gap, (1/h) / A
  mjtNum mo;              // M omega
  mjtNum nax, naz;        // -alpha_x, -alpha_z
} PlaneIn;

// out = (force, torque about the body origin), plain C over the lanes.
static void plane_sums_scalar(const PlaneIn* in, mjtNum out[6]) {
  const mjtNum* R = in->R;
  const mjtNum *v = in->v, *w = in->w;
  mjtNum acc[6][PLANE_LANES] = {{0}};
  for (int k0 = 0; k0 < in->n; k0 += PLANE_LANES) {
    for (int j = 0; j < PLANE_LANES; j++) {
      int k = k0 + j < in->n ? k0 + j : k0;
      const mjtNum* pk = in->patches + HOPPER_PATCH_STRIDE * k;
      mjtNum x = pk[0], y = pk[1], z = pk[2], wt = k0 + j < in->n ? pk[3] : 0.0;
      mjtNum rx = R[0] * x + R[1] * y + R[2] * z;
      mjtNum ry = R[3] * x + R[4] * y + R[5] * z;
      mjtNum rz = R[6] * x + R[7] * y + R[8] * z;
      mjtNum gap = in->g0 + rz;
      gap = gap < 0 ? 0 : gap;
      mjtNum s = gap * in->ks;
      mjtNum c = 1.0 / (s * s * s + 1.0);  // Eq. (z3)
      mjtNum vx = v[0] + (w[1] * rz - w[2] * ry);
      mjtNum vy = v[1] + (w[2] * rx - w[0] * rz);
      mjtNum vz = v[2] + (w[0] * ry - w[1] * rx);
      mjtNum kc = (in->mo * wt) * c;
      mjtNum f0 = in->nax * (kc * vx), f1 = in->nax * (kc * vy), f2 = in->naz * (kc * vz);
      acc[0][j] += f0;
      acc[1][j] += f1;
      acc[2][j] += f2;
      acc[3][j] += ry * f2 - rz * f1;
      acc[4][j] += rz * f0 - rx * f2;
      acc[5][j] += rx * f1 - ry * f0;
    }
  }
  for (int i = 0; i < 6; i++) out[i] = (acc[i][0] + acc[i][1]) + (acc[i][2] + acc[i][3]);
}

#if defined(__GNUC__) && defined(__x86_64__)
#define HOPPER_HAVE_AVX2_PATH 1
typedef double v4d __attribute__((vector_size(32)));
typedef long long v4l __attribute__((vector_size(32)));

// plane_sums_scalar in AVX2 registers, one lane per patch of a group of four.
__attribute__((target("avx2"))) static void plane_sums_avx2(const PlaneIn* in, mjtNum out[6]) {
  const mjtNum* R = in->R;
  const mjtNum *v = in->v, *w = in->w;
  const v4d zero = {0, 0, 0, 0}, one = zero + 1.0;
  v4d R0 = zero + R[0], R1 = zero + R[1], R2 = zero + R[2], R3 = zero + R[3];
  v4d R4 = zero + R[4], R5 = zero + R[5], R6 = zero + R[6], R7 = zero + R[7];
  v4d R8 = zero + R[8];
  v4d v0 = zero + v[0], v1 = zero + v[1], v2 = zero + v[2];
  v4d w0 = zero + w[0], w1 = zero + w[1], w2 = zero + w[2];
  v4d g0 = zero + in->g0, ks = zero + in->ks, mo = zero + in->mo;
  v4d nax = zero + in->nax, naz = zero + in->naz;
  v4d F0 = zero, F1 = zero, F2 = zero, T0 = zero, T1 = zero, T2 = zero;
  int n = in->n;
  for (int k0 = 0; k0 < n; k0 += PLANE_LANES) {
    const mjtNum* a = in->patches + HOPPER_PATCH_STRIDE * k0;
    const mjtNum* b = k0 + 1 < n ? a + HOPPER_PATCH_STRIDE : a;
    const mjtNum* c = k0 + 2 < n ? a + 2 * HOPPER_PATCH_STRIDE : a;
    const mjtNum* e = k0 + 3 < n ? a + 3 * HOPPER_PATCH_STRIDE : a;
    v4d x = {a[0], b[0], c[0], e[0]}, y = {a[1], b[1], c[1], e[1]};
    v4d z = {a[2], b[2], c[2], e[2]};
    v4d wt = {a[3], k0 + 1 < n ? b[3] : 0.0, k0 + 2 < n ? c[3] : 0.0, k0 + 3 < n ? e[3] : 0.0};
    v4d rx = R0 * x + R1 * y + R2 * z;
    v4d ry = R3 * x + R4 * y + R5 * z;
    v4d rz = R6 * x + R7 * y + R8 * z;
    v4d gap = g0 + rz;
    gap = (v4d)((v4l)gap & ~(gap < zero));  // gap < 0 ? +0 : gap
    v4d s = gap * ks;
    v4d cut = one / (s * s * s + one);  // Eq. (z3)
    v4d vx = v0 + (w1 * rz - w2 * ry);
    v4d vy = v1 + (w2 * rx - w0 * rz);
    v4d vz = v2 + (w0 * ry - w1 * rx);
    v4d kc = (mo * wt) * cut;
    v4d f0 = nax * (kc * vx), f1 = nax * (kc * vy), f2 = naz * (kc * vz);
    F0 += f0;
    F1 += f1;
    F2 += f2;
    T0 += ry * f2 - rz * f1;
    T1 += rz * f0 - rx * f2;
    T2 += rx * f1 - ry * f0;
  }
  const v4d* acc[6] = {&F0, &F1, &F2, &T0, &T1, &T2};
  for (int i = 0; i < 6; i++) {
    v4d t = *acc[i];
    out[i] = (t[0] + t[1]) + (t[2] + t[3]);
  }
}

static int have_avx2(void) {
  static int known = -1;  // the processor's answer, asked once (a benign race: same value)
  if (known < 0) known = __builtin_cpu_supports("avx2") ? 1 : 0;
  return known;
}
#else
static int have_avx2(void) { return 0; }
#endif

// The plane path's sums: AVX2 where the processor has it (simd != 0), else plain C.
static void plane_sums(const PlaneIn* in, mjtNum out[6], int simd) {
#ifdef HOPPER_HAVE_AVX2_PATH
  if (simd && have_avx2()) {
    plane_sums_avx2(in, out);
    return;
  }
#endif
  plane_sums_scalar(in, out);
}

// The body's (angular, linear) velocity at its frame origin, world frame: what
// mj_objectVelocity(m, d, mjOBJ_XBODY, body, vel6, 0) gives, operation for operation
// (cvel is about the subtree com of the body's root; lin -= (xpos - com) x ang), without
// the call (tests/test_native.py compares the bits).
static void body_velocity(const mjModel* m, const mjData* d, int body, mjtNum vel6[6]) {
  const mjtNum* cvel = d->cvel + 6 * body;
  const mjtNum* xpos = d->xpos + 3 * body;
  const mjtNum* com = d->subtree_com + 3 * m->body_rootid[body];
  mjtNum dif[3] = {xpos[0] - com[0], xpos[1] - com[1], xpos[2] - com[2]};
  vel6[0] = cvel[0], vel6[1] = cvel[1], vel6[2] = cvel[2];
  vel6[3] = cvel[3] - (dif[1] * cvel[2] - dif[2] * cvel[1]);
  vel6[4] = cvel[4] - (dif[2] * cvel[0] - dif[0] * cvel[2]);
  vel6[5] = cvel[5] - (dif[0] * cvel[1] - dif[1] * cvel[0]);
}

// Whether the law p (law_params') takes the plane path: the cubic law on a plane bed with no
// shape, and the path's inputs for the state in d with the body's velocity vel6 (its
// body_velocity(), kept alive by the caller).
static inline int plane_input(const mjModel* m, const mjData* d, const mjtNum* p, int n,
                              const mjtNum vel6[6], PlaneIn* in) {
  int body = (int)p[1], bed = (int)p[2];
  if (bed < 0 || m->geom_type[bed] != mjGEOM_PLANE || (int)p[11] >= 0 || (int)p[9] != 1) {
    return 0;
  }
  mjtNum scale = 1.0 / p[10];  // law 1's cutoff scale, as reduced.params.cutoff_scale
  PlaneIn x = {p + HOPPER_HEADER_SIZE, n, d->xmat + 9 * body, vel6 + 3, vel6,
               d->xpos[3 * body + 2] - m->geom_pos[3 * bed + 2], scale / p[8], p[4] * p[5],
               -p[7], -p[6]};
  *in = x;
  return 1;
}

// Whether the points' extent p[18..21] bounds every point (add_bed_forces skips them by it).
static int points_bounded(const mjtNum* p, int n_patch) {
  const mjtNum* pts = p + HOPPER_HEADER_SIZE + HOPPER_PATCH_STRIDE * n_patch;
  for (int j = 0; j < (int)p[13]; j++) {
    const mjtNum* pk = pts + HOPPER_PATCH_STRIDE * j;
    if (!(fabs(pk[0]) <= p[18] && fabs(pk[1]) <= p[19] && p[20] <= pk[2] && pk[2] <= p[21])) {
      return 0;
    }
  }
  return 1;
}

// The Winkler bed (law p[12] = 1) on its points, added to force and torque (about the
// platform origin, world frame): AeroLaw.bed_forces of hopper_mj/physics/aero.py, point by
// point. Point j at lever r = R p_j, depth e = plane_z - z_j, moving at v_j, is pushed up by
// N = w_j k e - w_j c v_jz where e > 0 and N > 0, and held by the horizontal dashpot up to
// Coulomb's limit: -min(w_j c_t |v_jt|, mu N) v_jt / |v_jt|, v_jt = (v_jx, v_jy).
// bed_points_avx2 (four points per lane group) and bed_points_scalar do the same operations
// per point and add the bearing points in the points' order: the same bits.
typedef struct {
  const mjtNum* pts;  // the numeric's point rows (x, y, z, w)
  int n;              // their count
  const mjtNum *R, *v, *w;  // body orientation, linear and angular velocity (world)
  mjtNum plane_z, z0;  // the plane's height and the body origin's (world)
  mjtNum k, c, mu, ct;  // the bed's spring, dashpot, friction and horizontal dashpot
} BedIn;

static void bed_points_scalar(const BedIn* in, mjtNum sum[6]) {
  const mjtNum *R = in->R, *v = in->v, *w = in->w;
  mjtNum k = in->k, c = in->c, mu = in->mu, ct = in->ct;
  for (int j = 0; j < in->n; j++) {
    const mjtNum* pk = in->pts + HOPPER_PATCH_STRIDE * j;
    mjtNum rz = R[6] * pk[0] + R[7] * pk[1] + R[8] * pk[2];
    mjtNum depth = in->plane_z - (in->z0 + rz);
    if (!(depth > 0)) continue;  // above the bed (the usual case in flight)
    mjtNum rx = R[0] * pk[0] + R[1] * pk[1] + R[2] * pk[2];
    mjtNum ry = R[3] * pk[0] + R[4] * pk[1] + R[5] * pk[2];
    mjtNum vz = v[2] + (w[0] * ry - w[1] * rx);
    mjtNum normal = (pk[3] * k) * depth - (pk[3] * c) * vz;
    if (!(normal > 0)) continue;  // leaving faster than the spring follows: no tension
    mjtNum vx = v[0] + (w[1] * rz - w[2] * ry);
    mjtNum vy = v[1] + (w[2] * rx - w[0] * rz);
    mjtNum slip = sqrt(vx * vx + vy * vy), drag = pk[3] * ct, limit = mu * normal;
    mjtNum hold = -(drag * slip > limit ? limit / slip : drag);
    mjtNum f0 = hold * vx, f1 = hold * vy, f2 = normal;
    sum[0] += f0, sum[1] += f1, sum[2] += f2;
    sum[3] += ry * f2 - rz * f1;
    sum[4] += rz * f0 - rx * f2;
    sum[5] += rx * f1 - ry * f0;
  }
}

#ifdef HOPPER_HAVE_AVX2_PATH
// bed_points_scalar in AVX2 registers, one lane per point of a group of four; the bearing
// lanes are then added one by one, in the points' order.
__attribute__((target("avx2"))) static void bed_points_avx2(const BedIn* in, mjtNum sum[6]) {
  const mjtNum *R = in->R, *v = in->v, *w = in->w;
  const v4d zero = {0, 0, 0, 0};
  v4d R0 = zero + R[0], R1 = zero + R[1], R2 = zero + R[2], R3 = zero + R[3];
  v4d R4 = zero + R[4], R5 = zero + R[5], R6 = zero + R[6], R7 = zero + R[7];
  v4d R8 = zero + R[8];
  v4d v0 = zero + v[0], v1 = zero + v[1], v2 = zero + v[2];
  v4d w0 = zero + w[0], w1 = zero + w[1], w2 = zero + w[2];
  v4d plane_z = zero + in->plane_z, z0 = zero + in->z0;
  v4d k = zero + in->k, c = zero + in->c, mu = zero + in->mu;
  v4d ct = zero + in->ct;
  mjtNum s0 = sum[0], s1 = sum[1], s2 = sum[2], s3 = sum[3], s4 = sum[4], s5 = sum[5];
  int n = in->n;
  for (int j0 = 0; j0 < n; j0 += 4) {
    const mjtNum* a = in->pts + HOPPER_PATCH_STRIDE * j0;
    const mjtNum* b = j0 + 1 < n ? a + HOPPER_PATCH_STRIDE : a;
    const mjtNum* e = j0 + 2 < n ? a + 2 * HOPPER_PATCH_STRIDE : a;
    const mjtNum* g = j0 + 3 < n ? a + 3 * HOPPER_PATCH_STRIDE : a;
    v4d x = {a[0], b[0], e[0], g[0]}, y = {a[1], b[1], e[1], g[1]};
    v4d z = {a[2], b[2], e[2], g[2]}, wt = {a[3], b[3], e[3], g[3]};
    v4d rz = R6 * x + R7 * y + R8 * z;
    v4d depth = plane_z - (z0 + rz);
    v4d rx = R0 * x + R1 * y + R2 * z;
    v4d ry = R3 * x + R4 * y + R5 * z;
    v4d vz = v2 + (w0 * ry - w1 * rx);
    v4d normal = (wt * k) * depth - (wt * c) * vz;
    v4l bears = (depth > zero) & (normal > zero);
    if (!(bears[0] | bears[1] | bears[2] | bears[3])) continue;
    v4d vx = v0 + (w1 * rz - w2 * ry);
    v4d vy = v1 + (w2 * rx - w0 * rz);
    v4d slip = __builtin_ia32_sqrtpd256(vx * vx + vy * vy), drag = wt * ct;
    v4d limit = mu * normal;
    v4l capped = drag * slip > limit;
    v4d held = (v4d)((capped & (v4l)(limit / slip)) | (~capped & (v4l)drag));
    v4d hold = -held;
    v4d f0 = hold * vx, f1 = hold * vy, f2 = normal;
    v4d t0 = ry * f2 - rz * f1, t1 = rz * f0 - rx * f2, t2 = rx * f1 - ry * f0;
    int lanes = n - j0 < 4 ? n - j0 : 4;
    for (int i = 0; i < lanes; i++) {
      if (!bears[i]) continue;
      s0 += f0[i], s1 += f1[i], s2 += f2[i];
      s3 += t0[i], s4 += t1[i], s5 += t2[i];
    }
  }
  sum[0] = s0, sum[1] = s1, sum[2] = s2, sum[3] = s3, sum[4] = s4, sum[5] = s5;
}
#endif

// Whether no point can reach the bed (the usual case in flight): every lever's height is
// at least low, from the points' extent p[18..21] (aero.point_extent); 1 nm is far beyond
// the loop's rounding, so what is skipped would have added nothing.
static inline int bed_out_of_reach(const mjtNum* p, const mjtNum R[9], mjtNum z0,
                                   mjtNum plane_z) {
  mjtNum low = fmin(R[8] * p[20], R[8] * p[21]) - fabs(R[6]) * p[18] - fabs(R[7]) * p[19];
  return plane_z - (z0 + low) < -1e-9;
}

// The points' input: the numeric p (n_patch patches) and the body's frame and velocity.
static inline BedIn bed_input(const mjtNum* p, int n_patch, const mjtNum xpos[3],
                              const mjtNum R[9], const mjtNum v[3], const mjtNum w[3],
                              mjtNum plane_z) {
  BedIn in = {p + HOPPER_HEADER_SIZE + HOPPER_PATCH_STRIDE * n_patch, (int)p[13], R, v, w,
              plane_z, xpos[2], p[14], p[15], p[16], p[17]};
  return in;
}

static void add_bed_forces(const mjtNum* p, int n_patch, const mjtNum xpos[3],
                           const mjtNum R[9], const mjtNum v[3], const mjtNum w[3],
                           mjtNum plane_z, mjtNum force[3], mjtNum torque[3], int simd) {
  if (bed_out_of_reach(p, R, xpos[2], plane_z)) return;
  BedIn in = bed_input(p, n_patch, xpos, R, v, w, plane_z);
  mjtNum sum[6] = {force[0], force[1], force[2], torque[0], torque[1], torque[2]};
#ifdef HOPPER_HAVE_AVX2_PATH
  if (simd && have_avx2()) {
    bed_points_avx2(&in, sum);
  } else {
    bed_points_scalar(&in, sum);
  }
#else
  (void)simd;
  bed_points_scalar(&in, sum);
#endif
  force[0] = sum[0], force[1] = sum[1], force[2] = sum[2];
  torque[0] = sum[3], torque[1] = sum[4], torque[2] = sum[5];
}

// ---- The pressure field (p[22] = 1; hopper_mj/physics/pressure_field.py) ----
//
// The patches' pressures along the bed's normal solve (C_bed + r_1 L(s)) p = v_n: C_bed the
// numeric's matrix (after the points), L the film operator of the patches' gaps u = gap / (h A)
// on the side x side grid (patch k = i side + j): a face between neighbours a, b conducts
// 2 u_a^2 u_b^2 / (u_a + u_b) (the linear channel's), an edge face 2 u_a^3 to p = 0. Both are
// symmetric positive definite, so a Cholesky factorisation solves it. L is assembled in
// film_operator's order of additions.

// Solve A x = b in place (x into b) for A (n x n, row stride ld >= n + 3, symmetric positive
// definite), by Cholesky in panels of PANEL columns: column j of the factor L goes below the
// diagonal and, as row j of L^T, right of it (the trailing update's contiguous operand); the
// diagonal keeps 1 / L_jj. Every element takes its updates column by column, as the
// unblocked right-looking factorisation does, so the AVX2 path (four columns a lane group,
// its last group running into the rows' padding, whose values are never read) and the plain
// C path give the same bits. Returns 0 if A is not positive definite (a NaN in the state).
#define PANEL 4

// Factor columns j0 .. j0 + jb - 1 (their rows j0 .. n - 1 have all earlier updates): first
// the diagonal block column by column (0 if A is not positive definite), then each row below
// it as a triangular solve against the block (the same operations per element, in the
// same order).
static inline int cholesky_block(mjtNum* A, int ld, int j0, int jb) {
  int end = j0 + jb;
  for (int j = j0; j < end; j++) {
    mjtNum djj = A[j * ld + j];
    if (!(djj > 0)) return 0;
    mjtNum inv = 1.0 / sqrt(djj);
    A[j * ld + j] = inv;
    for (int i = j + 1; i < end; i++) {
      mjtNum lij = A[i * ld + j] * inv;
      A[i * ld + j] = A[j * ld + i] = lij;
      for (int c = j + 1; c <= i; c++) A[i * ld + c] = A[i * ld + c] - lij * A[j * ld + c];
    }
  }
  return 1;
}

// Rows i_from .. n - 1 of the panel's columns: each a triangular solve against the block.
static inline void cholesky_rows(mjtNum* A, int n, int ld, int j0, int jb, int i_from) {
  int end = j0 + jb;
  if (jb == 4) {  // the same operations, the block's numbers held in registers
    const mjtNum *d0 = A + j0 * ld, *d1 = d0 + ld, *d2 = d1 + ld, *d3 = d2 + ld;
    mjtNum i0 = d0[j0], i1 = d1[j0 + 1], i2 = d2[j0 + 2], i3 = d3[j0 + 3];
    mjtNum l10 = d0[j0 + 1], l20 = d0[j0 + 2], l30 = d0[j0 + 3];
    mjtNum l21 = d1[j0 + 2], l31 = d1[j0 + 3], l32 = d2[j0 + 3];
    mjtNum *u0 = A + j0 * ld, *u1 = u0 + ld, *u2 = u1 + ld, *u3 = u2 + ld;
    for (int i = i_from; i < n; i++) {
      mjtNum* out = A + i * ld + j0;
      mjtNum a0 = out[0], a1 = out[1], a2 = out[2], a3 = out[3];
      mjtNum x0 = a0 * i0;
      a1 = a1 - x0 * l10;
      mjtNum x1 = a1 * i1;
      a2 = a2 - x0 * l20;
      a2 = a2 - x1 * l21;
      mjtNum x2 = a2 * i2;
      a3 = a3 - x0 * l30;
      a3 = a3 - x1 * l31;
      a3 = a3 - x2 * l32;
      mjtNum x3 = a3 * i3;
      out[0] = x0, out[1] = x1, out[2] = x2, out[3] = x3;
      u0[i] = x0, u1[i] = x1, u2[i] = x2, u3[i] = x3;
    }
    return;
  }
  for (int i = i_from; i < n; i++) {
    mjtNum* out = A + i * ld;
    for (int j = j0; j < end; j++) {
      mjtNum a = out[j];
      for (int t = j0; t < j; t++) a = a - out[t] * A[t * ld + j];
      mjtNum lij = a * A[j * ld + j];
      out[j] = A[j * ld + i] = lij;
    }
  }
}

// The solves with the factor: L y = b by rows of L^T, then L^T x = y by rows of L. b has ld
// entries: the forward sweep's last lane group may run into its padding (never read).
#define DEFINE_SUBSTITUTE(NAME, ATTR, AXPY_PADDED, AXPY)                            \
  ATTR static inline void NAME(const mjtNum* A, int n, int ld, mjtNum* b) {         \
    for (int j = 0; j < n; j++) {                                                   \
      mjtNum y = b[j] * A[j * ld + j];                                              \
      b[j] = y;                                                                     \
      AXPY_PADDED(b + j + 1, y, A + j * ld + j + 1, n - j - 1);                     \
    }                                                                               \
    for (int i = n - 1; i >= 0; i--) {                                              \
      mjtNum x = b[i] * A[i * ld + i];                                              \
      b[i] = x;                                                                     \
      AXPY(b, x, A + i * ld, i);                                                    \
    }                                                                               \
  }

// y[k] -= a x[k], k < len, element by element (the lanes below give the same bits).
static inline void axpy_scalar(mjtNum* y, mjtNum a, const mjtNum* x, int len) {
  for (int k = 0; k < len; k++) y[k] = y[k] - a * x[k];
}

DEFINE_SUBSTITUTE(cholesky_substitute_scalar, , axpy_scalar, axpy_scalar)

static int cholesky_solve_scalar(mjtNum* A, int n, int ld, mjtNum* b) {
  for (int j0 = 0; j0 < n; j0 += PANEL) {
    int jb = n - j0 < PANEL ? n - j0 : PANEL;
    if (!cholesky_block(A, ld, j0, jb)) return 0;
    cholesky_rows(A, n, ld, j0, jb, j0 + jb);
    for (int i = j0 + jb; i < n; i++) {
      for (int k = j0 + jb; k <= i; k++) {
        mjtNum a = A[i * ld + k];
        for (int t = 0; t < jb; t++) a = a - A[i * ld + j0 + t] * A[(j0 + t) * ld + k];
        A[i * ld + k] = a;
      }
    }
  }
  cholesky_substitute_scalar(A, n, ld, b);
  return 1;
}

#ifdef HOPPER_HAVE_AVX2_PATH
// axpy_scalar in lane groups of four: padded, the last group may pass len (into padding);
// else the rest goes element by element.
__attribute__((target("avx2"))) static inline void axpy_avx2(mjtNum* y, mjtNum a,
                                                             const mjtNum* x, int len) {
  const v4d va = {a, a, a, a};
  int k = 0;
  for (; k + 4 <= len; k += 4) {
    v4d xv, yv;
    memcpy(&xv, x + k, sizeof xv);
    memcpy(&yv, y + k, sizeof yv);
    yv = yv - va * xv;
    memcpy(y + k, &yv, sizeof yv);
  }
  for (; k < len; k++) y[k] = y[k] - a * x[k];
}

__attribute__((target("avx2"))) static inline void axpy_avx2_padded(mjtNum* y, mjtNum a,
                                                                    const mjtNum* x, int len) {
  const v4d va = {a, a, a, a};
  for (int k = 0; k < len; k += 4) {
    v4d xv, yv;
    memcpy(&xv, x + k, sizeof xv);
    memcpy(&yv, y + k, sizeof yv);
    yv = yv - va * xv;
    memcpy(y + k, &yv, sizeof yv);
  }
}

DEFINE_SUBSTITUTE(cholesky_substitute_avx2, __attribute__((target("avx2"))), axpy_avx2_padded,
                  axpy_avx2)

__attribute__((target("avx2"))) static int cholesky_solve_avx2(mjtNum* A, int n, int ld,
                                                               mjtNum* b) {
  const v4d zero = {0, 0, 0, 0};
  for (int j0 = 0; j0 < n; j0 += PANEL) {
    int jb = n - j0 < PANEL ? n - j0 : PANEL, end = j0 + jb;
    if (!cholesky_block(A, ld, j0, jb)) return 0;
    mjtNum *x0 = A + j0 * ld, *x1 = x0 + ld, *x2 = x1 + ld, *x3 = x2 + ld;  // rows of L^T
    int i = end;
    if (jb == PANEL) {  // four rows at a time, a lane a row: cholesky_rows' operations,
      // then their trailing update, the lane groups running past the rows' diagonals
      // into parts not yet written (cholesky_solve)
      v4d i0 = zero + x0[j0], i1 = zero + x1[j0 + 1], i2 = zero + x2[j0 + 2];
      v4d i3 = zero + x3[j0 + 3], l10 = zero + x0[j0 + 1], l20 = zero + x0[j0 + 2];
      v4d l30 = zero + x0[j0 + 3], l21 = zero + x1[j0 + 2], l31 = zero + x1[j0 + 3];
      v4d l32 = zero + x2[j0 + 3];
      for (; i + 3 < n; i += 4) {
        mjtNum *r0 = A + i * ld + j0, *r1 = r0 + ld, *r2 = r1 + ld, *r3 = r2 + ld;
        v4d a0 = {r0[0], r1[0], r2[0], r3[0]}, a1 = {r0[1], r1[1], r2[1], r3[1]};
        v4d a2 = {r0[2], r1[2], r2[2], r3[2]}, a3 = {r0[3], r1[3], r2[3], r3[3]};
        v4d y0 = a0 * i0;
        a1 = a1 - y0 * l10;
        v4d y1 = a1 * i1;
        a2 = a2 - y0 * l20;
        a2 = a2 - y1 * l21;
        v4d y2 = a2 * i2;
        a3 = a3 - y0 * l30;
        a3 = a3 - y1 * l31;
        a3 = a3 - y2 * l32;
        v4d y3 = a3 * i3;
        memcpy(x0 + i, &y0, sizeof y0);
        memcpy(x1 + i, &y1, sizeof y1);
        memcpy(x2 + i, &y2, sizeof y2);
        memcpy(x3 + i, &y3, sizeof y3);
        for (int r = 0; r < 4; r++) {
          mjtNum* row = r0 + r * ld;
          row[0] = y0[r], row[1] = y1[r], row[2] = y2[r], row[3] = y3[r];
        }
      }
    }
    cholesky_rows(A, n, ld, j0, jb, i);  // the rows left: one at a time, in plain C
    if (jb == PANEL) {  // the trailing update, two rows a pass (their factors in registers),
      // the lane groups running past the rows' diagonals into parts not yet written
      int i2 = end;
      for (; i2 + 1 < n; i2 += 2) {
        mjtNum *outp = A + i2 * ld, *outq = outp + ld;
        v4d p0 = zero + outp[j0], p1 = zero + outp[j0 + 1], p2 = zero + outp[j0 + 2];
        v4d p3 = zero + outp[j0 + 3], q0 = zero + outq[j0], q1 = zero + outq[j0 + 1];
        v4d q2 = zero + outq[j0 + 2], q3 = zero + outq[j0 + 3];
        for (int k = end; k <= i2 + 1; k += 4) {
          v4d s0, s1, s2, s3, a, c;
          memcpy(&s0, x0 + k, sizeof s0);
          memcpy(&s1, x1 + k, sizeof s1);
          memcpy(&s2, x2 + k, sizeof s2);
          memcpy(&s3, x3 + k, sizeof s3);
          memcpy(&a, outp + k, sizeof a);
          memcpy(&c, outq + k, sizeof c);
          a = a - p0 * s0;
          c = c - q0 * s0;
          a = a - p1 * s1;
          c = c - q1 * s1;
          a = a - p2 * s2;
          c = c - q2 * s2;
          a = a - p3 * s3;
          c = c - q3 * s3;
          memcpy(outp + k, &a, sizeof a);
          memcpy(outq + k, &c, sizeof c);
        }
      }
      i = i2;
    }
    for (; i < n; i++) {
      mjtNum* out = A + i * ld;
      for (int k = end; k <= i; k++) {
        mjtNum a = out[k];
        for (int t = 0; t < jb; t++) a = a - out[j0 + t] * A[(j0 + t) * ld + k];
        out[k] = a;
      }
    }
  }
  cholesky_substitute_avx2(A, n, ld, b);
  return 1;
}
#endif

static int cholesky_solve(mjtNum* A, int n, int ld, mjtNum* b, int simd) {
#ifdef HOPPER_HAVE_AVX2_PATH
  if (simd && have_avx2()) return cholesky_solve_avx2(A, n, ld, b);
#endif
  (void)simd;
  return cholesky_solve_scalar(A, n, ld, b);
}

// The field's wrench (force, torque about the platform origin, world), per patch as the
// general path's lever arms, gaps and normals; the drag along the bed stays local (Eq. ax
// with the cutoff). Returns 1 (NaN forces if the factorisation failed: a NaN in the state),
// -1 for an unsupported bed.
static int field_wrench(const mjModel* m, const mjtNum* p, int n, const mjtNum xpos[3],
                        const mjtNum R[9], const mjtNum v[3], const mjtNum w[3],
                        mjtNum force[3], mjtNum torque[3], int simd) {
  int bed = (int)p[2], shape = (int)p[11], side = (int)p[23];
  mjtNum mo = p[4] * p[5], alpha_z = p[6], alpha_x = p[7], amp = p[8], scale = 1.0 / p[10];
  mjtNum r1 = p[24];
  const mjtNum* patches = p + HOPPER_HEADER_SIZE;
  const mjtNum* cbed = patches + HOPPER_PATCH_STRIDE * (n + (int)p[13]);
  int level = m->geom_type[bed] == mjGEOM_PLANE && shape < 0;
  mjtNum plane_z = m->geom_pos[3 * bed + 2];
  int ld = (n + 6) / 4 * 4;  // the matrix's row stride: n + 3 or more (cholesky_solve)
  mjtNum* A = (mjtNum*)mju_malloc(sizeof(mjtNum) * (size_t)n * (size_t)(ld + 13));
  mjtNum *lever = A + n * ld, *nrm = lever + 3 * n, *vel = nrm + 3 * n;
  mjtNum *gh = vel + 3 * n, *cut = gh + n, *pr = cut + n, *diag = pr + n;
  for (int i = 0; i < n; i++) {  // C_bed's rows, the padding zeroed (cholesky_solve reads it)
    memcpy(A + i * ld, cbed + i * n, sizeof(mjtNum) * (size_t)n);
    for (int k = n; k < ld; k++) A[i * ld + k] = 0.0;
  }
  int ok = 1;
  for (int k = 0; k < n; k++) {
    const mjtNum* pk = patches + HOPPER_PATCH_STRIDE * k;
    mjtNum rx = R[0] * pk[0] + R[1] * pk[1] + R[2] * pk[2];
    mjtNum ry = R[3] * pk[0] + R[4] * pk[1] + R[5] * pk[2];
    mjtNum rz = R[6] * pk[0] + R[7] * pk[1] + R[8] * pk[2];
    mjtNum nk[3] = {-0.0, -0.0, 1.0}, gap;
    if (level) {
      gap = xpos[2] + rz - plane_z;
    } else {
      mjtNum px = xpos[0] + rx, py = xpos[1] + ry;
      gap = xpos[2] + rz - bed_height(m, bed, px, py, &ok);
      if (shape >= 0) {
        shape_normal(m, shape, px, py, nk);
        gap = gap * nk[2];
      }
    }
    if (gap < 0) gap = 0;
    mjtNum s = (gap / amp) * scale;  // the gap in units of h
    gh[k] = s;
    cut[k] = 1.0 / (s * s * s + 1.0);
    mjtNum vx = v[0] + (w[1] * rz - w[2] * ry);
    mjtNum vy = v[1] + (w[2] * rx - w[0] * rz);
    mjtNum vz = v[2] + (w[0] * ry - w[1] * rx);
    lever[3 * k] = rx, lever[3 * k + 1] = ry, lever[3 * k + 2] = rz;
    nrm[3 * k] = nk[0], nrm[3 * k + 1] = nk[1], nrm[3 * k + 2] = nk[2];
    vel[3 * k] = vx, vel[3 * k + 1] = vy, vel[3 * k + 2] = vz;
    pr[k] = vx * nk[0] + vy * nk[1] + vz * nk[2];  // v_n, then the pressure
  }
  // A = C_bed + r_1 L(s), as film_operator assembles L: a face's conductance is its two
  // off-diagonal entries (-face each); the diagonal sums the faces where the patch is a (the
  // faces along x, b = a + side, then along y, b = a + 1), then where it is b, then its edges
  for (int k = 0; k < n; k++) diag[k] = 0.0;
  for (int pass = 0; pass < 2; pass++) {
    for (int dir = 0; dir < 2; dir++) {
      for (int i = 0; i + (dir == 0) < side; i++) {
        for (int j = 0; j + (dir == 1) < side; j++) {
          int a = i * side + j, b = dir == 0 ? a + side : a + 1;
          mjtNum ga = gh[a], gb = gh[b], total = ga + gb;  // the linear channel's conductance
          mjtNum face = total > 0 ? 2.0 * (ga * ga) * (gb * gb) / total : 0.0;
          if (pass == 0) {
            diag[a] += face;
            A[a * ld + b] = cbed[a * n + b] + r1 * -face;
            A[b * ld + a] = cbed[b * n + a] + r1 * -face;
          } else {
            diag[b] += face;
          }
        }
      }
    }
  }
  for (int i = 0; i < side; i++) {
    for (int j = 0; j < side; j++) {
      int a = i * side + j;
      mjtNum edges = (mjtNum)((i == 0) + (i == side - 1) + (j == 0) + (j == side - 1));
      diag[a] += (2.0 * edges) * (gh[a] * gh[a] * gh[a]);
      A[a * ld + a] = cbed[a * n + a] + r1 * diag[a];
    }
  }
  int solved = cholesky_solve(A, n, ld, pr, simd);
  mjtNum fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
  for (int k = 0; solved && k < n; k++) {
    const mjtNum *r = lever + 3 * k, *nk = nrm + 3 * k, *vk = vel + 3 * k;
    mjtNum kw = mo * patches[HOPPER_PATCH_STRIDE * k + 3];
    mjtNum vn = vk[0] * nk[0] + vk[1] * nk[1] + vk[2] * nk[2];
    mjtNum kc = kw * cut[k], fn = -alpha_z * (kw * pr[k]);
    mjtNum f0 = -alpha_x * (kc * (vk[0] - vn * nk[0])) + fn * nk[0];
    mjtNum f1 = -alpha_x * (kc * (vk[1] - vn * nk[1])) + fn * nk[1];
    mjtNum f2 = -alpha_x * (kc * (vk[2] - vn * nk[2])) + fn * nk[2];
    fx += f0, fy += f1, fz += f2;
    tx += r[1] * f2 - r[2] * f1;
    ty += r[2] * f0 - r[0] * f2;
    tz += r[0] * f1 - r[1] * f0;
  }
  mju_free(A);
  if (!solved) fx = fy = fz = tx = ty = tz = NAN;  // a NaN state: MuJoCo's check stops the run
  force[0] = fx, force[1] = fy, force[2] = fz;
  torque[0] = tx, torque[1] = ty, torque[2] = tz;
  return ok ? 1 : -1;
}

// Total force and torque (about the platform origin, world frame) of the law now, and the
// body they act on. Returns 0 when the model has no law (or no bed, or zero coefficients),
// 1 otherwise, -1 for a bed this library cannot evaluate. simd: whether the plane path may
// use AVX2 (the same bits either way; 0 only for the test that says so).
//
// The cubic law on a plane takes the plane path (plane_sums). Everything else (the exp
// law, heightfields, tilted beds) runs per block of patches: the lever arms, the gaps and
// cutoffs, the patch forces and their torques in lanes, then the sums, patch after patch
// in the patches' order (so the rounding is that of one loop over the patches, as before
// the plane path existed). On a level plane the bed height is one number and the normal
// (0, 0, 1); a heightfield or a tilted bed takes the per-patch height and normal.
static int wrench(const mjModel* m, const mjData* d, mjtNum force[3], mjtNum torque[3],
                  int* body_out, int simd) {
  int n = 0;
  const mjtNum* p = law_params(m, &n);
  force[0] = force[1] = force[2] = 0;
  torque[0] = torque[1] = torque[2] = 0;
  if (!p) return 0;
  int body = (int)p[1], bed = (int)p[2], shape = (int)p[11];
  *body_out = body;
  mjtNum mass = p[4], omega = p[5], alpha_z = p[6], alpha_x = p[7], amp = p[8], h = p[10];
  int law = (int)p[9], winkler = (int)p[12] == 1;
  if (bed < 0 || (alpha_z == 0 && alpha_x == 0 && !winkler)) return 0;
  if (winkler && (m->geom_type[bed] != mjGEOM_PLANE || shape >= 0)) return -1;  // level planes

  mjtNum vel6[6];  // (angular, linear) at the body frame origin, world frame
  body_velocity(m, d, body, vel6);
  const mjtNum* w = vel6;
  const mjtNum* v = vel6 + 3;
  const mjtNum* xpos = d->xpos + 3 * body;
  const mjtNum* R = d->xmat + 9 * body;
  mjtNum scale = law == 0 ? -1.0 / h : 1.0 / h;  // as reduced.params.cutoff_scale
  mjtNum mo = mass * omega;
  int plane = m->geom_type[bed] == mjGEOM_PLANE;
  mjtNum plane_z = m->geom_pos[3 * bed + 2];

  if ((int)p[22] == 1) {  // the pressure field
    int status = field_wrench(m, p, n, xpos, R, v, w, force, torque, simd);
    if (status == 1 && winkler) add_bed_forces(p, n, xpos, R, v, w, plane_z, force, torque, simd);
    return status;
  }
  PlaneIn in;
  if (plane_input(m, d, p, n, vel6, &in)) {
    mjtNum out[6];
    plane_sums(&in, out, simd);
    force[0] = out[0], force[1] = out[1], force[2] = out[2];
    torque[0] = out[3], torque[1] = out[4], torque[2] = out[5];
    if (winkler) add_bed_forces(p, n, xpos, R, v, w, plane_z, force, torque, simd);
    return 1;
  }
  int ok = 1;

  mjtNum fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;  // the sums
  Lanes L;
  for (int j = 0; j < BLOCK; j++) {  // level (shape_normal's for shape < 0); a shape sets its own
    L.nx[j] = -0.0, L.ny[j] = -0.0, L.nz[j] = 1.0;
  }
  for (int k0 = 0; k0 < n; k0 += BLOCK) {
    int nl = n - k0 < BLOCK ? n - k0 : BLOCK;  // patches in this block
    lever_arms(p + HOPPER_HEADER_SIZE + HOPPER_PATCH_STRIDE * k0, nl, R, mo, &L);
    // the cutoff arguments from the gaps along the bed's normal
    if (plane && shape < 0) {
      for (int j = 0; j < BLOCK; j++) {
        mjtNum gap = xpos[2] + L.rz[j] - plane_z;
        gap = gap < 0 ? 0 : gap;
        L.s[j] = (gap / amp) * scale;
      }
    } else {
      for (int j = 0; j < BLOCK; j++) {
        mjtNum px = xpos[0] + L.rx[j], py = xpos[1] + L.ry[j];
        mjtNum gap = xpos[2] + L.rz[j] - bed_height(m, bed, px, py, &ok);
        if (shape >= 0) {
          mjtNum nrm[3];
          shape_normal(m, shape, px, py, nrm);
          L.nx[j] = nrm[0], L.ny[j] = nrm[1], L.nz[j] = nrm[2];
          gap = gap * nrm[2];
        }
        if (gap < 0) gap = 0;
        L.s[j] = (gap / amp) * scale;
      }
    }
    cutoffs(law, L.s, L.c);
    patch_forces(v, w, alpha_z, alpha_x, &L);
    for (int j = 0; j < nl; j++) {
      fx += L.f0[j];
      fy += L.f1[j];
      fz += L.f2[j];
      tx += L.t0[j];
      ty += L.t1[j];
      tz += L.t2[j];
    }
  }
  force[0] = fx, force[1] = fy, force[2] = fz;
  torque[0] = tx, torque[1] = ty, torque[2] = tz;
  if (winkler) add_bed_forces(p, n, xpos, R, v, w, plane_z, force, torque, simd);
  return ok ? 1 : -1;
}

// qfrc += J^T force + Jr^T torque for a force acting at point on body: what mj_applyFT
// does, without its dense 3 x nv Jacobians. MuJoCo's cdof (computed before mjcb_passive)
// are the dofs' 6D motion axes (rotation, translation) about the subtree com of the body's
// tree root, so dof i takes cdof_rot . (torque + (point - com) x force) + cdof_lin . force;
// the dofs that move the body are its own and its ancestors' (the dof_parentid chain from
// its last dof, after skipping bodies welded to their parent), as in mj_jac.
static void apply_wrench(const mjModel* m, const mjData* d, const mjtNum force[3],
                         const mjtNum torque[3], const mjtNum point[3], int body,
                         mjtNum* qfrc) {
  while (body > 0 && m->body_dofnum[body] == 0) body = m->body_parentid[body];
  if (body <= 0) return;  // welded to the world: no dof feels it
  const mjtNum* com = d->subtree_com + 3 * m->body_rootid[body];
  mjtNum off[3] = {point[0] - com[0], point[1] - com[1], point[2] - com[2]};
  mjtNum tc[3] = {  // the torque about com
      torque[0] + (off[1] * force[2] - off[2] * force[1]),
      torque[1] + (off[2] * force[0] - off[0] * force[2]),
      torque[2] + (off[0] * force[1] - off[1] * force[0])};
  // body by body up the chain: each body's dofs are contiguous, the last one's parent is
  // the last dof of the nearest ancestor that has dofs (dof_parentid of its first dof)
  for (int last = m->body_dofadr[body] + m->body_dofnum[body] - 1; last >= 0;) {
    int first = m->body_dofadr[m->dof_bodyid[last]];
    for (int i = last; i >= first; i--) {
      const mjtNum* cd = d->cdof + 6 * i;
      qfrc[i] += (cd[0] * tc[0] + cd[1] * tc[1] + cd[2] * tc[2]) +
                 (cd[3] * force[0] + cd[4] * force[1] + cd[5] * force[2]);
    }
    last = m->dof_parentid[first];
  }
}

// The same wrench, for the loader's check against the Python reference.
int hopper_aero_wrench(const mjModel* m, const mjData* d, mjtNum force[3], mjtNum torque[3]) {
  int body = -1;
  return wrench(m, d, force, torque, &body, 1);
}

// The same with the plane path in plain C whatever the processor, for the test that it
// gives the AVX2 path's bits.
int hopper_aero_wrench_scalar(const mjModel* m, const mjData* d, mjtNum force[3],
                              mjtNum torque[3]) {
  int body = -1;
  return wrench(m, d, force, torque, &body, 0);
}

// The body velocity the law reads, for the test that it is mj_objectVelocity's to the bit.
void hopper_aero_body_velocity(const mjModel* m, const mjData* d, int body, mjtNum vel6[6]) {
  body_velocity(m, d, body, vel6);
}

// The Winkler bed's net force (world) on the platform in n recorded states: row i's
// position pos[3i..], unit quaternion quat[4i..] (w, x, y, z) and velocities lin[3i..],
// ang[3i..] (world, at the origin), into out[3i..], as AeroLaw.bed_net_force_n does (the
// rotation as its quat_to_mat). Returns 0, out untouched, for a law with no such bed.
int hopper_bed_net_force(const mjModel* m, int n, const mjtNum* pos, const mjtNum* quat,
                         const mjtNum* lin, const mjtNum* ang, mjtNum* out) {
  int n_patch = 0;
  const mjtNum* p = law_params(m, &n_patch);
  if (!p || (int)p[12] != 1) return 0;
  int bed = (int)p[2];
  if (bed < 0 || m->geom_type[bed] != mjGEOM_PLANE || (int)p[11] >= 0) return 0;
  mjtNum plane_z = m->geom_pos[3 * bed + 2];
  for (int i = 0; i < n; i++) {
    mjtNum w = quat[4 * i], x = quat[4 * i + 1], y = quat[4 * i + 2], z = quat[4 * i + 3];
    mjtNum R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                   2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    mjtNum force[3] = {0, 0, 0}, torque[3] = {0, 0, 0};
    add_bed_forces(p, n_patch, pos + 3 * i, R, lin + 3 * i, ang + 3 * i, plane_z, force,
                   torque, 1);
    out[3 * i] = force[0], out[3 * i + 1] = force[1], out[3 * i + 2] = force[2];
  }
  return 1;
}

// Whether the plane path runs in AVX2 registers on this machine.
int hopper_aero_simd(void) { return have_avx2(); }

// Add the law's generalized force to qfrc (nv); the status of wrench(). The loader checks
// it against mj_applyFT of the same wrench.
int hopper_aero_qfrc(const mjModel* m, const mjData* d, mjtNum* qfrc) {
  mjtNum force[3], torque[3];
  int body = -1;
  int status = wrench(m, d, force, torque, &body, 1);
  if (status == 1) apply_wrench(m, d, force, torque, d->xpos + 3 * body, body, qfrc);
  return status;
}

// The plugin slot of "hopper.suction" (plugins.c registers it when the library loads; -1
// before). A model carrying an instance of that engine plugin gets the law from the plugin.
static int suction_plugin_slot = -1;

// Whether model m carries an instance of the "hopper.suction" plugin.
int hopper_suction_in_model(const mjModel* m) {
  if (suction_plugin_slot < 0) return 0;
  for (int i = 0; i < m->nplugin; i++) {
    if (m->plugin[i] == suction_plugin_slot) return 1;
  }
  return 0;
}

// Add the law's wrench to qfrc_passive (the one place both the callback and the plugin
// apply it), warning for a bed this library cannot evaluate.
static void add_suction(const mjModel* m, mjData* d) {
  if (hopper_aero_qfrc(m, d, d->qfrc_passive) < 0) {
    mju_warning("hopper_aero: bed geom type not supported natively; no suction applied");
  }
}

// The mjcb_passive callback: add the law's wrench to qfrc_passive, unless the model's own
// "hopper.suction" plugin applies it (never twice).
void hopper_aero_passive(const mjModel* m, mjData* d) {
  if (!hopper_suction_in_model(m)) add_suction(m, d);
}

// For benchmarks only (benchmarks/bench_step.py): the callback's work, with the generalized
// force added to scratch space instead of qfrc_passive. A step then costs the callback's
// own evaluation without the physics the suction adds (with it, the constraint solver
// iterates more), which separates the two in the measured step cost.
void hopper_aero_passive_dry(const mjModel* m, mjData* d) {
  mj_markStack(d);
  mjtNum* scratch = mj_stackAllocNum(d, m->nv);
  mju_zero(scratch, m->nv);
  hopper_aero_qfrc(m, d, scratch);
  mj_freeStack(d);
}
