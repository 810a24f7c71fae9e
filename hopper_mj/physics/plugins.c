// The native library of hopper_mj: the suction law and its mjcb_passive callback
// (aero_native.c), and the MuJoCo engine plugins, registered when the library is loaded
// (by ctypes in hopper_mj.physics.native, or by mj_loadPluginLibrary in any MuJoCo tool).
//
// "hopper.suction": the suction law of aero_native.c as a passive-force plugin, so that an
// MJCF file carries its own suction into any MuJoCo tool that has loaded this library. It
// reads the law's parameters where the callback does, from the model's "hopper_aero"
// numeric (layout: hopper_mj/physics/aero.py), and adds the same wrench to qfrc_passive
// through the same code (add_suction); the callback stands down on a model that carries
// this plugin, so the suction is never applied twice. No attributes, no state.
//
// "hopper.coulomb": Coulomb friction of a rigid, frictionless bed contact, for the planar
// model's rigid limit (docs/crosscheck/README.md). MuJoCo's convex contact model lets a
// sliding contact push off along its normal; this plugin keeps the contact frictionless and
// puts the friction on the tangential slide joint instead, as a friction-loss constraint
// whose bound is mu times the bed's normal force of the previous step (the plugin's state,
// so rollouts and saved states carry it).

#include <stdlib.h>

#include "aero_native.c"

typedef struct {
  int friction_dof;  // the tangential slide: its friction-loss row carries the friction
  int normal_dof;    // the slide along the bed normal: its constraint force is the normal force
  mjtNum mu;
} Coulomb;

static int slide_dof(const mjModel* m, int instance, const char* key) {
  const char* name = mj_getPluginConfig(m, instance, key);
  int j = name ? mj_name2id(m, mjOBJ_JOINT, name) : -1;
  if (j < 0 || m->jnt_type[j] != mjJNT_SLIDE) return -1;
  return m->jnt_dofadr[j];
}

static int coulomb_nstate(const mjModel* m, int instance) { return 1; }

static int coulomb_init(const mjModel* m, mjData* d, int instance) {
  const char* mu = mj_getPluginConfig(m, instance, "mu");
  Coulomb c = {slide_dof(m, instance, "friction_joint"), slide_dof(m, instance, "normal_joint"),
               mu ? strtod(mu, NULL) : -1};
  if (c.friction_dof < 0 || c.normal_dof < 0 || !(c.mu >= 0)) {
    mju_warning("hopper.coulomb: friction_joint and normal_joint must name slide joints and "
                "mu be >= 0");
    return -1;
  }
  if (!(m->dof_frictionloss[c.friction_dof] > 0)) {
    mju_warning("hopper.coulomb: friction_joint needs frictionloss > 0 (a placeholder) so "
                "that MuJoCo makes its friction-loss row");
    return -1;
  }
  Coulomb* data = (Coulomb*)mju_malloc(sizeof(Coulomb));
  *data = c;
  d->plugin_data[instance] = (uintptr_t)data;
  return 0;
}

static void coulomb_destroy(mjData* d, int instance) {
  mju_free((void*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

static void coulomb_copy(mjData* dest, const mjModel* m, const mjData* src, int instance) {
  Coulomb* data = (Coulomb*)mju_malloc(sizeof(Coulomb));
  *data = *(const Coulomb*)src->plugin_data[instance];
  dest->plugin_data[instance] = (uintptr_t)data;
}

static void coulomb_reset(const mjModel* m, mjtNum* plugin_state, void* plugin_data,
                          int instance) {
  plugin_state[0] = 0;
}

// Set the bound of the friction-loss row of the friction dof, in efc and in the island copy.
static void set_bound(int n, const int* type, const int* id, mjtNum* bound, int dof,
                      mjtNum value) {
  for (int r = 0; r < n; r++) {
    if (type[r] == mjCNSTR_FRICTION_DOF && id[r] == dof) bound[r] = value;
  }
}

// Passive stage (after the constraints are made, before they are solved): the bound.
static void coulomb_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  const Coulomb* c = (const Coulomb*)d->plugin_data[instance];
  mjtNum normal = d->plugin_state[m->plugin_stateadr[instance]];
  mjtNum bound = c->mu * (normal > 0 ? normal : 0);
  set_bound(d->nefc, d->efc_type, d->efc_id, d->efc_frictionloss, c->friction_dof, bound);
  if (d->nisland > 0) {
    set_bound(d->nefc, d->iefc_type, d->iefc_id, d->iefc_frictionloss, c->friction_dof, bound);
  }
}

// After the step: remember its normal force (the constraint force on the normal slide).
static void coulomb_advance(const mjModel* m, mjData* d, int instance) {
  const Coulomb* c = (const Coulomb*)d->plugin_data[instance];
  d->plugin_state[m->plugin_stateadr[instance]] = d->qfrc_constraint[c->normal_dof];
}

static const char* const kCoulombAttributes[] = {"friction_joint", "normal_joint", "mu"};

static int suction_nstate(const mjModel* m, int instance) { return 0; }

// A model whose law this library cannot apply is refused when its mjData is made (MuJoCo then
// fails with "plugin init failed"), rather than run without suction.
static int suction_init(const mjModel* m, mjData* d, int instance) {
  int n = 0;
  const mjtNum* p = law_params(m, &n);
  if (!p) {
    mju_warning("hopper.suction: the model has no valid numeric 'hopper_aero' (layout version "
                "%d); write the model with hopper_mj (hopper_mj.physics.model.to_xml)",
                HOPPER_LAYOUT_VERSION);
    return -1;
  }
  for (int i = 0; i < instance; i++) {
    if (m->plugin[i] == m->plugin[instance]) {
      mju_warning("hopper.suction: the model has more than one instance; it needs one");
      return -1;
    }
  }
  if (!points_bounded(p, n)) {
    mju_warning("hopper.suction: the bed points' extent in 'hopper_aero' (values 18-21) does "
                "not bound its points; write the model with hopper_mj");
    return -1;
  }
  int bed = (int)p[2];
  if (bed >= m->ngeom || (bed >= 0 && m->geom_type[bed] != mjGEOM_PLANE &&
                          m->geom_type[bed] != mjGEOM_HFIELD)) {
    mju_warning("hopper.suction: bed geom %d of 'hopper_aero' is not a plane or heightfield",
                bed);
    return -1;
  }
  return 0;
}

static void suction_reset(const mjModel* m, mjtNum* plugin_state, void* plugin_data,
                          int instance) {}

static void suction_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  add_suction(m, d);
}

mjPLUGIN_LIB_INIT(hopper_plugins) {
  mjpPlugin s;
  mjp_defaultPlugin(&s);
  s.name = "hopper.suction";
  s.capabilityflags = mjPLUGIN_PASSIVE;
  s.nstate = suction_nstate;
  s.init = suction_init;
  s.reset = suction_reset;
  s.compute = suction_compute;
  suction_plugin_slot = mjp_registerPlugin(&s);

  mjpPlugin p;
  mjp_defaultPlugin(&p);
  p.name = "hopper.coulomb";
  p.capabilityflags = mjPLUGIN_PASSIVE;
  p.nattribute = 3;
  p.attributes = kCoulombAttributes;
  p.nstate = coulomb_nstate;
  p.init = coulomb_init;
  p.destroy = coulomb_destroy;
  p.copy = coulomb_copy;
  p.reset = coulomb_reset;
  p.compute = coulomb_compute;
  p.advance = coulomb_advance;
  mjp_registerPlugin(&p);
}

int hopper_plugins_registered(void) {
  int slot = -1;
  return mjp_getPlugin("hopper.coulomb", &slot) != NULL &&
         mjp_getPlugin("hopper.suction", &slot) != NULL;
}

// The slot "hopper.suction" was registered in (-1 if it was not).
int hopper_suction_slot(void) { return suction_plugin_slot; }
