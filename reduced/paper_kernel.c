/* The paper's first-order scheme (Sec. 4) for N points, compiled: reduced/ckernel.py loads it.
 *
 * The same arithmetic, in the same order, as the numpy reference reduced.integrate.paper_kernel
 * (with reduced.params._cutoff_into). Only exp differs: numpy has its own SIMD exp, the scalar
 * path here calls the C library's exp (<= 1 ulp apart), the AVX2 and AVX-512 paths glibc's
 * libmvec vector exp (<= 3 ulp; its 4- and 8-lane versions give the same bits), so
 * trajectories agree to rounding; the cubic law (no exp) agrees bit for bit.
 * Build with -O2 -ffp-contract=off and never -ffast-math (no fused multiply-adds, no
 * reordering), linking -lmvec -lm.
 *
 * Points run independently, in blocks of LANES stepped in lockstep (one point's step is a chain
 * of dependent operations z -> exp -> vz -> z, so independent points overlap: 32 points, four
 * AVX-512 or eight AVX2 registers, keep several such chains in flight, and the exp calls,
 * which clobber every vector register, are paid once per register of 8 or 4 points); a
 * short last block repeats its last point in the spare lanes and records nothing from
 * them. So results do not depend on how the caller splits the points (threads) or on the
 * block size. Besides the optional full
 * trajectory, the kernel records what the sweep metrics need, as the numpy recorder
 * reduced.sweep._MetricsRecorder does step for step: the speed sum, the contact transitions and
 * the strobe samples.
 */
#ifndef PAPER_KERNEL_SIMD_BODY /* all but the SIMD body, which ends the file */
#include <math.h>
#include <stddef.h>
#include <stdint.h>

#define LANES 32
#define ABI_VERSION 3

int32_t hmj_paper_abi_version(void) { return ABI_VERSION; }

typedef struct {
    int64_t n_steps;
    double dtau;
    int update_new, cubic;
    const double *cos_t, *sin_t;
    int64_t drive_len;
    const int64_t *drive_row;
    const double *g, *az, *ax, *mu, *scale, *z0, *vx0, *vz0;
    double *tr_x, *tr_z, *tr_vx, *tr_vz;
    uint8_t *tr_contact;
    const double *w;
    double *speed;
    int64_t ev_cap;
    int64_t *ev_step;
    uint8_t *ev_contact;
    double *ev_zmax;
    int64_t *ev_count;
    int64_t n_strobe;
    const int64_t *strobe_step;
    double *strobe_lo, *strobe_hi;
} Args;

/* Per-block lane state shared by both paths. */
typedef struct {
    int nl;
    int64_t pt[LANES];
    const double *cp[LANES], *sp[LANES];
    double G[LANES], AZ[LANES], AX[LANES], MU[LANES], SC[LANES];
    double x[LANES], z[LANES], vx[LANES], vz[LANES];
    double zmax[LANES], spd[LANES];
    int prev[LANES], cont[LANES];
    int64_t nev[LANES], klo[LANES], khi[LANES];
} Block;

static void block_init(const Args *A, Block *B, int64_t i0, int nl)
{
    B->nl = nl;
    for (int l = 0; l < LANES; l++) {
        const int64_t i = i0 + (l < nl ? l : nl - 1);
        B->pt[l] = i;
        B->cp[l] = A->cos_t + A->drive_row[i] * A->drive_len;
        B->sp[l] = A->sin_t + A->drive_row[i] * A->drive_len;
        B->G[l] = A->g[i]; B->AZ[l] = A->az[i]; B->AX[l] = A->ax[i]; B->MU[l] = A->mu[i];
        B->SC[l] = A->scale[i];
        B->x[l] = 0.0; B->z[l] = A->z0[i]; B->vx[l] = A->vx0[i]; B->vz[l] = A->vz0[i];
        B->prev[l] = B->cont[l] = (B->z[l] <= 0.0) && (B->vz[l] <= 0.0);
        B->zmax[l] = 0.0; B->spd[l] = 0.0; B->nev[l] = 0; B->klo[l] = 0; B->khi[l] = 0;
    }
}

/* The contact transition of lane l at step n (the first sample of a new phase). */
static inline void record_event(const Args *A, Block *B, int l, int64_t n)
{
    if (B->nev[l] < A->ev_cap) {
        const int64_t o = B->pt[l] * A->ev_cap + B->nev[l];
        A->ev_step[o] = n;
        A->ev_contact[o] = (uint8_t)B->cont[l];
        A->ev_zmax[o] = B->zmax[l];
    }
    B->nev[l]++;
    B->zmax[l] = 0.0;
    B->prev[l] = B->cont[l];
}

/* Strobe samples of lane l at step n: states at the strobe steps j go to lo, at j + 1 to hi. */
static inline void record_strobe(const Args *A, Block *B, int l, int64_t n)
{
    const int64_t i = B->pt[l], S = A->n_strobe;
    const int64_t *st = A->strobe_step + i * S;
    while (B->klo[l] < S && st[B->klo[l]] == n) {
        double *o = A->strobe_lo + (i * S + B->klo[l]) * 3;
        o[0] = B->z[l]; o[1] = B->vx[l]; o[2] = B->vz[l];
        B->klo[l]++;
    }
    while (B->khi[l] < S && st[B->khi[l]] >= 0 && st[B->khi[l]] + 1 == n) {
        double *o = A->strobe_hi + (i * S + B->khi[l]) * 3;
        o[0] = B->z[l]; o[1] = B->vx[l]; o[2] = B->vz[l];
        B->khi[l]++;
    }
}

/* The next step at which any lane needs a strobe sample (n_steps + 1 if none). */
static inline int64_t next_strobe(const Args *A, const Block *B)
{
    int64_t nxt = A->n_steps + 1;
    for (int l = 0; l < B->nl; l++) {
        const int64_t *st = A->strobe_step + B->pt[l] * A->n_strobe;
        if (B->klo[l] < A->n_strobe && st[B->klo[l]] >= 0 && st[B->klo[l]] < nxt)
            nxt = st[B->klo[l]];
        if (B->khi[l] < A->n_strobe && st[B->khi[l]] >= 0 && st[B->khi[l]] + 1 < nxt)
            nxt = st[B->khi[l]] + 1;
    }
    return nxt;
}

static inline void record_traj(const Args *A, const Block *B, int64_t n)
{
    const int64_t len = A->n_steps + 1;
    for (int l = 0; l < B->nl; l++) {
        const int64_t o = B->pt[l] * len + n;
        A->tr_x[o] = B->x[l]; A->tr_z[o] = B->z[l]; A->tr_vx[o] = B->vx[l];
        A->tr_vz[o] = B->vz[l]; A->tr_contact[o] = (uint8_t)B->cont[l];
    }
}

static void block_finish(const Args *A, const Block *B, int64_t *overflow)
{
    if (!A->w) return;
    for (int l = 0; l < B->nl; l++) {
        A->speed[B->pt[l]] = B->spd[l];
        A->ev_count[B->pt[l]] = B->nev[l];
        if (B->nev[l] > A->ev_cap) (*overflow)++;
    }
}

/* --- the scalar path ------------------------------------------------------------------- */
static void run_block_scalar(const Args *A, Block *B)
{
    const double dtau = A->dtau;
    double c[LANES];
    int64_t nxt = A->w ? next_strobe(A, B) : A->n_steps + 1;
    for (int64_t n = 0; n <= A->n_steps; n++) {
        if (n > 0) {
            const int64_t k = n - 1; /* the step from tau_k to tau_n */
            for (int l = 0; l < LANES; l++) {
                const double t = B->z[l] * B->SC[l];
                if (A->cubic) { /* 1 / (1 + (z/h)^3), Eq. (z3) */
                    double u = (t * t) * t;
                    u = u + 1.0;
                    c[l] = 1.0 / u;
                } else { /* exp(-z/h), Eqs. (az), (ax); exp(+-0) = 1 exactly */
                    c[l] = (t == 0.0) ? 1.0 : exp(t);
                }
            }
            for (int l = 0; l < LANES; l++) {
                double x = B->x[l], z = B->z[l], vx = B->vx[l], vz = B->vz[l];
                /* a = -1/Gamma + cos - alpha_z vz c ; b = sin - alpha_x vx c */
                double a = vz * c[l];
                a = a * B->AZ[l];
                a = B->G[l] - a;
                a = a + B->cp[l][k];
                double b = vx * c[l];
                b = b * B->AX[l];
                b = B->sp[l][k] - b;
                if (A->update_new) {
                    a = a * dtau; vz = vz + a;
                    b = b * dtau; vx = vx + b;
                    z = z + vz * dtau;
                    x = x + vx * dtau;
                } else {
                    z = z + vz * dtau;
                    x = x + vx * dtau;
                    a = a * dtau; vz = vz + a;
                    b = b * dtau; vx = vx + b;
                }
                /* the bed, as numpy: hit = z <= 0; z = maximum(z, 0);
                 * q = minimum(vz, 0) * hit; vz -= q; q *= mu; vx -= minimum(maximum(vx, q), -q) */
                const int hit = z <= 0.0;
                z = (z >= 0.0) ? z : 0.0;
                double q = (vz <= 0.0) ? vz : 0.0;
                q = q * (hit ? 1.0 : 0.0);
                vz = vz - q;
                q = q * B->MU[l];
                double m = (vx >= q) ? vx : q;
                const double nq = -q;
                m = (m <= nq) ? m : nq;
                vx = vx - m;
                B->x[l] = x; B->z[l] = z; B->vx[l] = vx; B->vz[l] = vz;
                B->cont[l] = hit && vz <= 0.0;
            }
        }
        if (A->tr_x) record_traj(A, B, n);
        if (!A->w) continue;
        const double wn = A->w[n];
        for (int l = 0; l < B->nl; l++) {
            if (B->cont[l] != B->prev[l]) record_event(A, B, l, n);
            B->zmax[l] = (B->zmax[l] >= B->z[l]) ? B->zmax[l] : B->z[l];
            if (wn != 0.0) B->spd[l] = B->spd[l] + B->x[l] * wn;
        }
        if (n == nxt) {
            for (int l = 0; l < B->nl; l++) record_strobe(A, B, l, n);
            nxt = next_strobe(A, B);
        }
    }
}

/* --- the SIMD paths: the scalar path's operations on W lanes per instruction -----------
 * One body, at the end of this file, read twice by including this file: run_block_avx2
 * (W = 4, AVX2) and run_block_avx512 (W = 8, AVX-512F), in GCC's vector extensions. Lanes
 * are chosen by masks (SEL: the comparison's all-ones lanes take a, the others b, bit for
 * bit as blendv), the sign flipped by xor, so every lane rounds as the scalar path does; exp
 * is glibc's libmvec, whose 4- and 8-lane versions give the same bits (checked on 3.2e7
 * arguments in [-800, 0]; tests/test_reduced_kernel.py compares the paths' trajectories and
 * records bit for bit). */
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define HAVE_AVX2_PATH 1
__m256d _ZGVdN4v_exp(__m256d); /* glibc libmvec, AVX2 */
__m512d _ZGVeN8v_exp(__m512d); /* glibc libmvec, AVX-512 */

#define SEL(m, a, b) ((vd)(((vl)(a) & (m)) | ((vl)(b) & ~(m))))
#define PAPER_KERNEL_SIMD_BODY
#define W 4
#define RUN_BLOCK run_block_avx2
#define TARGET "avx2"
#define VEXP(t) ((vd)_ZGVdN4v_exp((__m256d)(t)))
#define MOVEMASK(m) _mm256_movemask_pd((__m256d)(m))
#include "paper_kernel.c" /* this file: its SIMD body */
#undef W
#undef RUN_BLOCK
#undef TARGET
#undef VEXP
#undef MOVEMASK
#define W 8
#define RUN_BLOCK run_block_avx512
#define TARGET "avx512f"
#define VEXP(t) ((vd)_ZGVeN8v_exp((__m512d)(t)))
#define MOVEMASK(m) ((int)_mm512_test_epi64_mask((__m512i)(m), (__m512i)(m)))
#include "paper_kernel.c" /* this file: its SIMD body */
#undef PAPER_KERNEL_SIMD_BODY
#else
#define HAVE_AVX2_PATH 0
#endif

/* 1 if this machine runs the AVX2 path (else the scalar path runs). */
int32_t hmj_paper_has_avx2(void)
{
#if HAVE_AVX2_PATH
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") ? 1 : 0;
#else
    return 0;
#endif
}

/* 1 if this machine runs the AVX-512 path. */
int32_t hmj_paper_has_avx512(void)
{
#if HAVE_AVX2_PATH
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") ? 1 : 0;
#else
    return 0;
#endif
}

/* Arguments (arrays C-contiguous; "per point" = shape (n_points,), point i at index i):
 *   path: 0 scalar, 1 the widest the machine has (AVX-512, else AVX2, else scalar), 2 AVX2
 *     if the machine has it (else scalar);
 *   n_points, n_steps, dtau; update_new: 1 "new" (semi-implicit), 0 "old" (explicit Euler);
 *   cubic: 0 exp(z * scale), 1 1 / (1 + (z * scale)^3);
 *   cos_t, sin_t: drive tables of rows of drive_len values (cos/sin(tau_n + phi0)), point i
 *     reads row drive_row[i];
 *   g (-1/Gamma), az, ax, mu, scale (reduced.params.cutoff_scale), z0, vx0, vz0: per point;
 *   tr_x, tr_z, tr_vx, tr_vz, tr_contact: (n_points, n_steps + 1) trajectory, or all NULL;
 *   w: (n_steps + 1) speed weights, or NULL for no metrics (then the rest is unused);
 *   speed: per point, sum_n w[n] x_n (terms with w[n] == 0 skipped, in step order);
 *   ev_cap, ev_step, ev_contact, ev_zmax: (n_points, ev_cap) contact transitions: the step of
 *     the first sample of the new phase, its contact state and the max z since the previous
 *     transition (or the start) up to the step before; ev_count: per point, the number of
 *     transitions, which may exceed ev_cap (then only the first ev_cap were stored);
 *   n_strobe, strobe_step: (n_points, n_strobe) steps j (ascending, -1 padded) whose states
 *     (z, vx, vz) go to strobe_lo (n_points, n_strobe, 3) and the states at j + 1 to strobe_hi.
 * Returns the number of points whose transitions overflowed ev_cap.
 */
int64_t hmj_paper_run(
    int32_t path, int64_t n_points, int64_t n_steps, double dtau, int32_t update_new,
    int32_t cubic, const double *cos_t, const double *sin_t, int64_t drive_len,
    const int64_t *drive_row, const double *g, const double *az, const double *ax,
    const double *mu, const double *scale, const double *z0, const double *vx0,
    const double *vz0, double *tr_x, double *tr_z, double *tr_vx, double *tr_vz,
    uint8_t *tr_contact, const double *w, double *speed, int64_t ev_cap, int64_t *ev_step,
    uint8_t *ev_contact, double *ev_zmax, int64_t *ev_count, int64_t n_strobe,
    const int64_t *strobe_step, double *strobe_lo, double *strobe_hi)
{
    const Args A = {n_steps, dtau, update_new, cubic, cos_t, sin_t, drive_len, drive_row,
                    g, az, ax, mu, scale, z0, vx0, vz0, tr_x, tr_z, tr_vx, tr_vz, tr_contact,
                    w, speed, ev_cap, ev_step, ev_contact, ev_zmax, ev_count, n_strobe,
                    strobe_step, strobe_lo, strobe_hi};
    const int avx512 = path == 1 && hmj_paper_has_avx512();
    const int avx2 = !avx512 && (path == 1 || path == 2) && hmj_paper_has_avx2();
    int64_t overflow = 0;
    for (int64_t i0 = 0; i0 < n_points; i0 += LANES) {
        Block B;
        block_init(&A, &B, i0, (n_points - i0 < LANES) ? (int)(n_points - i0) : LANES);
#if HAVE_AVX2_PATH
        if (avx512)
            run_block_avx512(&A, &B);
        else if (avx2)
            run_block_avx2(&A, &B);
        else
#endif
            run_block_scalar(&A, &B);
        block_finish(&A, &B, &overflow);
    }
    (void)avx2;
    (void)avx512;
    return overflow;
}

#else /* PAPER_KERNEL_SIMD_BODY: run_block_scalar's step on W lanes per instruction */
__attribute__((target(TARGET))) static void RUN_BLOCK(const Args *A, Block *B)
{
    typedef double vd __attribute__((vector_size(8 * W)));
    typedef int64_t vl __attribute__((vector_size(8 * W)));
    typedef double vd_u __attribute__((vector_size(8 * W), aligned(8))); /* unaligned */
    typedef int64_t vl_u __attribute__((vector_size(8 * W), aligned(8)));
    enum { NVW = LANES / W, FULL = (1 << W) - 1 };
#define LOAD(p) ((vd)(*(const vd_u *)(p)))
#define STORE(p, v) (*(vd_u *)(p) = (v))
    const vd zero = {0}, one = zero + 1.0, dt = zero + A->dtau;
    const vl sign = (vl){0} | INT64_MIN; /* the sign bit */
    vd X[NVW], Z[NVW], VX[NVW], VZ[NVW], G[NVW], AZ[NVW], AX[NVW], MU[NVW], SC[NVW];
    vd ZM[NVW], SP[NVW];
    vl CT[NVW], PV[NVW]; /* contact masks now and at the previous step */
    for (int j = 0; j < NVW; j++) {
        X[j] = LOAD(B->x + W * j); Z[j] = LOAD(B->z + W * j);
        VX[j] = LOAD(B->vx + W * j); VZ[j] = LOAD(B->vz + W * j);
        G[j] = LOAD(B->G + W * j); AZ[j] = LOAD(B->AZ + W * j);
        AX[j] = LOAD(B->AX + W * j); MU[j] = LOAD(B->MU + W * j);
        SC[j] = LOAD(B->SC + W * j);
        ZM[j] = zero; SP[j] = zero;
        int64_t ct[W];
        for (int l = 0; l < W; l++) ct[l] = -(int64_t)B->cont[W * j + l];
        CT[j] = *(const vl_u *)ct;
        PV[j] = CT[j];
    }
    int shared = 1; /* all lanes read the same drive row: broadcast instead of gathering */
    for (int l = 1; l < LANES; l++) shared &= B->cp[l] == B->cp[0];
    const uint64_t valid = (B->nl >= 64) ? ~0ull : ((1ull << B->nl) - 1ull); /* lanes that record */
    int64_t nxt = A->w ? next_strobe(A, B) : A->n_steps + 1;

    for (int64_t n = 0; n <= A->n_steps; n++) {
        if (n > 0) {
            const int64_t k = n - 1;
            for (int j = 0; j < NVW; j++) {
                vd cs, sn;
                if (shared) {
                    cs = zero + B->cp[0][k];
                    sn = zero + B->sp[0][k];
                } else {
                    for (int l = 0; l < W; l++) {
                        cs[l] = B->cp[W * j + l][k];
                        sn[l] = B->sp[W * j + l][k];
                    }
                }
                const vd t = Z[j] * SC[j];
                vd c;
                if (A->cubic) {
                    vd u = (t * t) * t;
                    u = u + one;
                    c = one / u;
                } else {
                    const vl t0 = t == zero;
                    c = (MOVEMASK(t0) == FULL) ? one : SEL(t0, one, VEXP(t));
                }
                vd a = VZ[j] * c;
                a = a * AZ[j];
                a = G[j] - a;
                a = a + cs;
                vd b = VX[j] * c;
                b = b * AX[j];
                b = sn - b;
                if (A->update_new) {
                    VZ[j] = VZ[j] + a * dt;
                    VX[j] = VX[j] + b * dt;
                    Z[j] = Z[j] + VZ[j] * dt;
                    X[j] = X[j] + VX[j] * dt;
                } else {
                    Z[j] = Z[j] + VZ[j] * dt;
                    X[j] = X[j] + VX[j] * dt;
                    VZ[j] = VZ[j] + a * dt;
                    VX[j] = VX[j] + b * dt;
                }
                const vl hit = Z[j] <= zero;
                Z[j] = SEL(Z[j] >= zero, Z[j], zero);
                vd q = SEL(VZ[j] <= zero, VZ[j], zero);
                q = q * (vd)(hit & (vl)one);
                VZ[j] = VZ[j] - q;
                q = q * MU[j];
                vd m = SEL(VX[j] >= q, VX[j], q);
                const vd nq = (vd)((vl)q ^ sign);
                m = SEL(m <= nq, m, nq);
                VX[j] = VX[j] - m;
                CT[j] = hit & (VZ[j] <= zero);
            }
        }
        if (A->tr_x || (A->w && n == nxt)) { /* the scalar recorders read the lanes */
            for (int j = 0; j < NVW; j++) {
                STORE(B->x + W * j, X[j]); STORE(B->z + W * j, Z[j]);
                STORE(B->vx + W * j, VX[j]); STORE(B->vz + W * j, VZ[j]);
                const int mk = MOVEMASK(CT[j]);
                for (int l = 0; l < W; l++) B->cont[W * j + l] = (mk >> l) & 1;
            }
            if (A->tr_x) record_traj(A, B, n);
        }
        if (!A->w) continue;
        const vd wn = zero + A->w[n];
        const int wnz = A->w[n] != 0.0;
        for (int j = 0; j < NVW; j++) {
            const int changed = MOVEMASK(CT[j] ^ PV[j]) & (int)((valid >> (W * j)) & FULL);
            if (changed) { /* rare: a transition in some lane; handle it lane by lane */
                const int mk = MOVEMASK(CT[j]);
                double zm[W];
                STORE(zm, ZM[j]);
                for (int l = 0; l < W; l++) {
                    const int L = W * j + l;
                    if (!((changed >> l) & 1)) continue;
                    B->cont[L] = (mk >> l) & 1;
                    B->zmax[L] = zm[l];
                    record_event(A, B, L, n); /* resets B->zmax[L] to 0, sets prev */
                    zm[l] = 0.0;
                }
                ZM[j] = LOAD(zm);
                PV[j] = CT[j];
            }
            /* zmax = (zmax >= z) ? zmax : z ; speed += x * w[n] where w[n] != 0 */
            ZM[j] = SEL(ZM[j] >= Z[j], ZM[j], Z[j]);
            if (wnz) SP[j] = SP[j] + X[j] * wn;
        }
        if (n == nxt) {
            for (int l = 0; l < B->nl; l++) record_strobe(A, B, l, n);
            nxt = next_strobe(A, B);
        }
    }
    for (int j = 0; j < NVW; j++) {
        STORE(B->spd + W * j, SP[j]);
        STORE(B->zmax + W * j, ZM[j]);
    }
#undef LOAD
#undef STORE
}
#endif
