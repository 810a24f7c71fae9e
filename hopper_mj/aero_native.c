// The suction/drag law of hopper_mj.aero as a native mjcb_passive callback.
//
// Same law, same per-model parameters: everything is read, every call, through the mjModel
// and mjData pointers MuJoCo passes in (the custom numeric field "hopper_aero", layout
// version 1, documented in hopper_mj/aero.py). Nothing is cached, so the callback is safe
// under mujoco.rollout's threads and with any number of models in one process.
//
// Compiled on first use by hopper_mj/native.py against the headers that ship in the
// installed mujoco wheel; hopper_aero_header_version() lets the loader refuse a library
// built against other headers. The Python law (hopper_mj.aero) is the reference: the
// loader checks the two agree on every model before installing this one.

#include <math.h>
#include <string.h>

#include <mujoco/mujoco.h>

#define HOPPER_LAYOUT_VERSION 1
#define HOPPER_HEADER_SIZE 11
#define HOPPER_PATCH_STRIDE 4

static const char kNumericName[] = "hopper_aero";

int hopper_aero_header_version(void) { return mjVERSION_HEADER; }
int hopper_aero_layout_version(void) { return HOPPER_LAYOUT_VERSION; }

// World z of the bed below (x, y); returns 0 and sets *ok = 0 for an unsupported bed.
// Planes and heightfields are horizontal and static (checked in Python). A heightfield is
// read through m (hfield_size/nrow/ncol/adr/data of the geom's dataid) and evaluated as
// MuJoCo's collider triangulates it: cell (r, c) split along the diagonal from vertex
// (r, c) to (r+1, c+1), linear on each triangle; points outside the grid take the height
// of the nearest edge point. Operation for operation as hopper_mj.bed._hfield_height.
static mjtNum bed_height(const mjModel* m, int bed, mjtNum x, mjtNum y, int* ok) {
  if (m->geom_type[bed] == mjGEOM_PLANE) {
    return m->geom_pos[3 * bed + 2];
  }
  if (m->geom_type[bed] == mjGEOM_HFIELD) {
    int hid = m->geom_dataid[bed];
    int nrow = m->hfield_nrow[hid], ncol = m->hfield_ncol[hid];
    const mjtNum* size = m->hfield_size + 4 * hid;
    const float* data = m->hfield_data + m->hfield_adr[hid];
    const mjtNum* pos = m->geom_pos + 3 * bed;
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
    mjtNum u = fc - c, v = fr - r;
    int i00 = r * ncol + c;
    mjtNum h00 = data[i00], h10 = data[i00 + 1];
    mjtNum h01 = data[i00 + ncol], h11 = data[i00 + ncol + 1];
    mjtNum z;
    if (u >= v) {
      z = h00 + u * (h10 - h00) + v * (h11 - h10);
    } else {
      z = h00 + u * (h11 - h01) + v * (h01 - h00);
    }
    return pos[2] + z * size[2];
  }
  *ok = 0;
  return 0;
}

// The law's parameters of model m, or NULL if it has none (or a malformed field).
static const mjtNum* law_params(const mjModel* m, int* n_patch) {
  // A linear scan of the (few) numeric fields: cheaper per call than mj_name2id here.
  int id = -1;
  for (int i = 0; i < m->nnumeric; i++) {
    if (strcmp(m->names + m->name_numericadr[i], kNumericName) == 0) {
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
  int n = (int)p[3];
  if (size != HOPPER_HEADER_SIZE + HOPPER_PATCH_STRIDE * n) {
    mju_warning("hopper_aero: numeric field size does not match its patch count");
    return NULL;
  }
  *n_patch = n;
  return p;
}

// Total force and torque (about the platform origin, world frame) of the law now, and the
// body they act on. Returns 0 when the model has no law (or no bed, or zero coefficients),
// 1 otherwise, -1 for a bed this library cannot evaluate.
static int wrench(const mjModel* m, const mjData* d, mjtNum force[3], mjtNum torque[3],
                  int* body_out) {
  int n = 0;
  const mjtNum* p = law_params(m, &n);
  force[0] = force[1] = force[2] = 0;
  torque[0] = torque[1] = torque[2] = 0;
  if (!p) return 0;
  int body = (int)p[1], bed = (int)p[2];
  *body_out = body;
  mjtNum mass = p[4], omega = p[5], alpha_z = p[6], alpha_x = p[7], amp = p[8], h = p[10];
  int law = (int)p[9];
  if (bed < 0 || (alpha_z == 0 && alpha_x == 0)) return 0;

  mjtNum vel6[6];  // (angular, linear) at the body frame origin, world frame
  mj_objectVelocity(m, d, mjOBJ_XBODY, body, vel6, 0);
  const mjtNum* w = vel6;
  const mjtNum* v = vel6 + 3;
  const mjtNum* xpos = d->xpos + 3 * body;
  const mjtNum* R = d->xmat + 9 * body;
  mjtNum scale = law == 0 ? -1.0 / h : 1.0 / h;  // as reduced.params.cutoff_scale
  int ok = 1;

  for (int k = 0; k < n; k++) {
    const mjtNum* pk = p + HOPPER_HEADER_SIZE + HOPPER_PATCH_STRIDE * k;
    mjtNum r[3], vel[3], f[3];
    for (int i = 0; i < 3; i++) {
      r[i] = R[3 * i] * pk[0] + R[3 * i + 1] * pk[1] + R[3 * i + 2] * pk[2];
    }
    vel[0] = v[0] + (w[1] * r[2] - w[2] * r[1]);
    vel[1] = v[1] + (w[2] * r[0] - w[0] * r[2]);
    vel[2] = v[2] + (w[0] * r[1] - w[1] * r[0]);
    mjtNum gap = xpos[2] + r[2] - bed_height(m, bed, xpos[0] + r[0], xpos[1] + r[1], &ok);
    if (gap < 0) gap = 0;
    mjtNum s = (gap / amp) * scale, c;
    if (law == 0) {
      c = exp(s);  // exp(-z/h), Eqs. (az), (ax)
    } else {
      c = 1.0 / (s * s * s + 1.0);  // 1/(1 + (z/h)^3), Eq. (z3)
    }
    mjtNum kc = mass * omega * pk[3] * c;
    f[0] = -alpha_x * (kc * vel[0]);
    f[1] = -alpha_x * (kc * vel[1]);
    f[2] = -alpha_z * (kc * vel[2]);
    for (int i = 0; i < 3; i++) force[i] += f[i];
    torque[0] += r[1] * f[2] - r[2] * f[1];
    torque[1] += r[2] * f[0] - r[0] * f[2];
    torque[2] += r[0] * f[1] - r[1] * f[0];
  }
  return ok ? 1 : -1;
}

// The same wrench, for the loader's check against the Python reference.
int hopper_aero_wrench(const mjModel* m, const mjData* d, mjtNum force[3], mjtNum torque[3]) {
  int body = -1;
  return wrench(m, d, force, torque, &body);
}

// The mjcb_passive callback: add the law's wrench to qfrc_passive.
void hopper_aero_passive(const mjModel* m, mjData* d) {
  mjtNum force[3], torque[3];
  int body = -1;
  int status = wrench(m, d, force, torque, &body);
  if (status == 1) {
    mj_applyFT(m, d, force, torque, d->xpos + 3 * body, body, d->qfrc_passive);
  } else if (status < 0) {
    mju_warning("hopper_aero: bed geom type not supported natively; no suction applied");
  }
}
