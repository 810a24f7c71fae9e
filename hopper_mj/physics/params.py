"""The physical parameters of the 3D model: one frozen, validated dataclass, SI units.

(Over 500 lines because every field, its check and its derived value live together: one
source of truth per parameter.)

Every number the MuJoCo model is built from lives in :class:`HopperParams` (or is derived
from its fields by a property here), so a model, a trajectory and its sidecar are fully
described by one object. Defaults come from the paper (``hopper_core.paper``, Sec. 2 and
Table 1) or are our estimates, marked as such; the model card ``models/README.md`` says
where each comes from.

Inputs that may be derived are ``None`` by default and resolved by properties, so
``dataclasses.replace(p, voltage_v=3.0)`` re-derives the frequency and alpha_z:

- frequency: ``frequency_hz`` if given, else ``hopper_core.paper.frequency_at_voltage(voltage_v)``,
  else 5.5 V (285 Hz, Sec. 2).
- alpha_z and the cutoff height h_m: given, else from the paths air takes to refill the
  gap (``hopper_core.airflow``: the bed's S, Eq. alphaz_meas, the squeeze film, holes, the
  ambient pressure); h_m of the "exp" cutoff is the paper's 0.4.
- the bed contact's solref: given, else Lysmer's spring and dashpot of the bed
  (``hopper_mj.physics.compliance``); the timestep: given, else the largest the resolution
  rules allow, at most DEFAULT_MAX_TIMESTEP_S.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from hopper_core import airflow, paper
from hopper_core.validate import check_choice, check_fields, check_int, check_real
from hopper_mj.physics import compliance

JOINTS = ("free", "planar")
DRIVES = ("constant", "dc")
CUTOFFS = ("exp", "cubic")
SUCTION_MODELS = ("field", "local")
FIELD_MAX_PATCHES = 16  # the field's bed solve holds (16 x 4)^4 doubles: 134 MB
BEDS = ("plane", "heightfield")
BED_FEATURES = ("none", "step", "bump", "crater")
BASE_CONTACTS = ("box", "envelope", "spheres")
CONTACTS = ("winkler", "soft", "rigid", "hard")

# Heightfield beds (hopper_mj.physics.bed, docs/heightfield.md). Resolution: 5 samples per grain
# diameter, but no finer than BED_MIN_RESOLUTION_M (then the whole number of samples per
# diameter nearest to it, so the grain lattice stays commensurate with the grid).
BED_SAMPLES_PER_GRAIN = 5
BED_MIN_RESOLUTION_M = 0.05e-3
BED_FLAT_RESOLUTION_M = 0.5e-3  # glass: nothing to resolve but the large-scale shape
BED_MAX_SAMPLES = 40_000_000  # memory guard (2 float32 hfields in the model, float64 in Python)
CONTACT_SPHERE_MIN_RADIUS_M = 0.1e-3
CONTACT_SPHERE_MAX_RADIUS_M = 1.0e-3
CONTACT_SPHERE_RADIUS_GRAINS = 0.5  # default sphere radius, in grain diameters

DEFAULT_VOLTAGE_V = 5.5  # the paper's fastest case, 285 Hz (Sec. 2)
MIN_STEPS_PER_TIMECONST = 3.5  # timesteps per contact time constant (docs/convergence.md)
MIN_STEPS_PER_PERIOD = 30  # timesteps per motor period (docs/mujoco_model.md)
DEFAULT_MAX_TIMESTEP_S = 4.0e-5  # the default timestep's cap (docs/mujoco_model.md)
# The Winkler bed's dashpots are explicit in RK4, so on it the default timestep follows
# their decay rate in the built model (model.resolved_timestep_s), not a rule here.

# alpha_x (Eq. ax), refitted once for the paper's 30 cm/s on poppy seeds at 5.5 V (Sec. 4.1)
# on the final model (the Winkler bed, the suction's pressure field on 6 x 6 patches):
# hopper_mj.experiments.calibration.tune_alpha_x() (2 s runs) gives 0.2203 (34.8 cm/s at
# alpha_x = 0; the 2D fits beside it: docs/validation.md). The local law needed none (28.7
# cm/s at 0); on MuJoCo's soft contact it was 0.022.
ALPHA_X_TUNED = 0.22
# The model before the pressure field, on which the Winkler-bed trials in benchmarks/ ran: the
# local suction law on 8 x 8 patches with alpha_x 0 (overrides of HopperParams).
LOCAL_LAW_MODEL = {"suction_model": "local", "alpha_x": 0.0, "aero_patches": 8}


@dataclass(frozen=True)
class HopperParams:
    """Everything the MuJoCo hopper is built from (SI; the unit is in each name).

    Geometry and masses (Sec. 2, Table 1): a foam platform ``platform_length_m`` x
    ``platform_width_m`` x ``platform_thickness_m`` at ``foam_density_kg_m3``; a coin motor
    (``motor_diameter_m`` x ``motor_thickness_m``, ``motor_mass_kg`` including its rotor)
    with its axis along y at ``motor_height_m`` above the platform's top face and
    ``motor_offset_m`` = (x, y) from the platform centre; an eccentric rotor of mass
    m_e = amplitude_m * mass_kg / rotor_radius_m at ``rotor_radius_m`` (so the free-space
    recoil amplitude is A = m_e r_e / M, Eq. (1)); an LED of ``led_mass_kg``; the rest of
    ``mass_kg`` (tape, foam blocks, wires, resistor) in two mounting blocks beside the motor.

    Contact: Coulomb friction ``mu`` (Sec. 2: mu_s ~ 0.7) and ``contact`` (None:
    :attr:`resolved_contact`): "winkler" (granular plane beds) is the bed's own law as a
    force on ``winkler_points`` x ``winkler_points`` points of the base, Lysmer's heave
    spring and dashpot shared over them and Hall's horizontal dashpot up to Coulomb's
    limit (:mod:`hopper_mj.physics.aero`; MuJoCo's bed contact off); "soft" is MuJoCo's
    soft contact with
    ``solref`` = (``solref_timeconst_s``, ``solref_dampratio``), None: the bed's
    compliance (:attr:`bed_contact`, from ``bed_shear_wave_speed_m_s``); "rigid" (planar
    joint, plane bed) is the rigid limit of the 2D model's impact rule, Eq. (du): a frictionless
    velocity-level contact with Coulomb friction on the x slide (the "hopper.coulomb"
    plugin), Euler steps; "hard" is MuJoCo's own velocity-level contact with its convex
    friction cone, RK4 (kept to show why "rigid" exists: models/README.md); ``timestep_s``
    (None: the largest the rules allow, ``hopper_mj.physics.model.resolved_timestep_s``).

    Suction and drag (Eqs. az, ax, z3): ``alpha_z`` and the cutoff height ``h_m`` (units of
    A) None: derived (:attr:`suction`) from the bed, ``base_holes_per_side`` n (n x n holes
    of ``base_hole_diameter_m`` through the base), ``base_roughness_m`` (the film's least gap
    on an impermeable plate), ``ambient_pressure_pa`` and ``darcy_slope_factor`` (a granular
    bed's Table 2 S times this: the paper puts +-15 % on S; no effect on solid plates, whose
    suction is the film's); ``alpha_x``; ``cutoff`` law
    ("cubic" Eq. z3, default, or the paper's "exp" Eq. az); ``aero_patches`` per side of the
    base (n x n patches; 6: with the pressure field the gait on 6 x 6 patches is that on
    8 x 8 to 1 % in speed and 0.01 deg in tilt at half the cost, docs/validation.md "O2 ...
    patch grid"); ``suction_model``: "field" (the air's pressure
    field under the base, :mod:`hopper_mj.physics.pressure_field`: the bed's Darcy path and
    the squeeze film as fields over the patches, the air flowing from patch to patch) or
    "local" (Eq. z3 patch by patch); None: "field" with the cubic cutoff on a granular plane
    bed, else "local" (the exp cutoff has no film to make a field of; a solid plate's suction
    is the film at its roughness, kept local; on a grain-resolved heightfield the base rocks
    on single grains in MuJoCo's soft contact, and on millet's 2 mm grains the field's
    weaker hold on a tilted base lets it escape to hops of 58-91 A and tumble:
    docs/heightfield_field.md).

    Drive: ``drive="constant"`` holds the rotor at omega = 2 pi f (the paper's assumption);
    ``"dc"`` is a DC motor with torque stall_torque_n_m (1 - rate / omega).
    ``joint="free"`` (6 dof) or ``"planar"`` (slide x and z only, the 2D model's dof).

    Bed (``bed``): "plane" (default; the limit of zero roughness) or "heightfield": packed
    grains of the substrate (``hopper_mj.physics.bed.grain_surface``; the same ``bed_seed`` gives
    the same bed; None: ``simulate``'s ``seed``) on a strip from x = -``bed_behind_m`` to
    ``bed_length_m`` - bed_behind_m,
    ``bed_width_m`` wide, sampled every ``bed_resolution_m`` (None: 5 samples per grain
    diameter, see :attr:`resolved_bed_resolution_m`), plus a large-scale shape: uniform
    slope ``bed_slope_deg`` (positive: uphill towards +x), ripples (``ripple_wavelength_m``,
    ``ripple_amplitude_m``), one ``bed_feature`` ("step", "bump" or "crater" at
    ``feature_x_m``, ``feature_height_m`` high (crater: deep), ``feature_width_m`` wide),
    and a user's elevation ``bed_file`` (.npy heights in m, or a greyscale PNG with
    ``bed_file_height_m`` the height of white) spanning ``bed_file_size_m`` = (x, y) m
    from the bed's start (None: the whole bed). ``base_contact``: how the base touches the
    bed: "box" (the foam box itself; default on the plane); "envelope" (default on a
    heightfield): a ``contact_spheres`` x ``contact_spheres`` grid of spheres of
    ``contact_sphere_radius_m`` at the centres of as many equal cells of the base, bottoms
    on its underside, touching the bed's upper envelope over one cell (the highest grain
    top within a cell-sized window), so the flat base rests on the highest grains under
    it; "spheres": the same kind of grid, inset one radius from the edges, touching the
    grains themselves (the spheres reach into the hollows; kept for comparison). See
    docs/heightfield.md. ``aero_patches_heightfield`` replaces ``aero_patches`` on a
    heightfield (a finer sampling of the gap over the grains).
    """

    substrate: str = "poppy"
    voltage_v: float | None = None
    frequency_hz: float | None = None
    mass_kg: float = paper.MECHANISM_MASS_KG
    amplitude_m: float = paper.RECOIL_AMPLITUDE_M
    motor_mass_kg: float = paper.MOTOR_MASS_KG
    rotor_radius_m: float = 2.5e-3
    platform_length_m: float = paper.PLATFORM_LENGTH_M
    platform_width_m: float = paper.PLATFORM_LENGTH_M
    platform_thickness_m: float = paper.PLATFORM_THICKNESS_M
    foam_density_kg_m3: float = paper.FOAM_DENSITY_KG_M3
    motor_diameter_m: float = paper.MOTOR_DIAMETER_M
    motor_thickness_m: float = 3.0e-3
    motor_height_m: float = 0.5 * paper.MOTOR_DIAMETER_M
    motor_offset_m: tuple[float, float] = (0.0, 0.0)
    led_mass_kg: float = 0.05e-3
    mu: float = paper.STATIC_FRICTION
    timestep_s: float | None = None
    solref_timeconst_s: float | None = None
    solref_dampratio: float | None = None
    bed_shear_wave_speed_m_s: float = compliance.SHEAR_WAVE_SPEED_M_S
    alpha_z: float | None = None
    alpha_x: float = ALPHA_X_TUNED
    h_m: float | None = None
    cutoff: str = "cubic"
    base_holes_per_side: int = 0
    base_hole_diameter_m: float = 1.0e-3
    base_roughness_m: float = 100e-6
    ambient_pressure_pa: float = airflow.AMBIENT_PRESSURE_PA
    darcy_slope_factor: float = 1.0
    aero: bool = True
    aero_patches: int = 6
    suction_model: str | None = None
    joint: str = "free"
    contact: str | None = None
    winkler_points: int = 8
    drive: str = "constant"
    stall_torque_n_m: float = 3.0e-4
    phi0_rad: float = 0.0
    initial_gap_m: float = 0.3e-3
    gravity_m_s2: float = paper.GRAVITY_M_S2
    bed: str = "plane"
    bed_seed: int | None = None
    bed_length_m: float = 0.7
    bed_width_m: float = 0.1
    bed_behind_m: float = 0.06
    bed_resolution_m: float | None = None
    bed_slope_deg: float = 0.0
    ripple_wavelength_m: float = 0.02
    ripple_amplitude_m: float = 0.0
    bed_feature: str = "none"
    feature_x_m: float = 0.1
    feature_height_m: float = 0.0
    feature_width_m: float = 0.02
    bed_file: str | None = None
    bed_file_size_m: tuple[float, float] | None = None
    bed_file_height_m: float | None = None
    base_contact: str | None = None
    contact_spheres: int = 6
    contact_sphere_radius_m: float | None = None
    aero_patches_heightfield: int = 8

    def __post_init__(self) -> None:
        check_fields(self)  # every field of its declared type, before any range check
        paper.substrate(self.substrate)  # ValueError listing the valid names
        # Parameters that bound others come first, so an error names the one that is wrong.
        for name in ("platform_length_m", "platform_width_m", "platform_thickness_m"):
            check_real(name, getattr(self, name), lo=0, lo_open=True, hi=1.0)
        check_real("foam_density_kg_m3", self.foam_density_kg_m3, lo=0, lo_open=True, hi=2e4)
        check_real("motor_diameter_m", self.motor_diameter_m, lo=0, lo_open=True,
                   hi=min(self.platform_length_m, self.platform_width_m),
                   bounded_by="platform_length_m, platform_width_m")
        check_real("motor_thickness_m", self.motor_thickness_m, lo=0, lo_open=True,
                   hi=self.motor_diameter_m, bounded_by="motor_diameter_m")
        check_real("motor_height_m", self.motor_height_m, lo=0.5 * self.motor_diameter_m,
                   hi=0.1, bounded_by="motor_diameter_m")
        check_real("rotor_radius_m", self.rotor_radius_m, lo=0, lo_open=True,
                   hi=0.5 * self.motor_diameter_m, hi_open=True, bounded_by="motor_diameter_m")
        check_real("amplitude_m", self.amplitude_m, lo=1e-6, hi=5e-3)
        check_real("motor_mass_kg", self.motor_mass_kg, lo=0, lo_open=True, hi=1.0)
        check_real("led_mass_kg", self.led_mass_kg, lo=0, lo_open=True, hi=1.0)
        # The mass budget bounds mass_kg: platform, motor and LED must fit in it.
        check_real("mass_kg", self.mass_kg, lo=self.mass_kg - self.fixings_mass_kg, hi=1.0,
                   bounded_by="the platform (foam_density_kg_m3 x its size) + motor_mass_kg "
                   "+ led_mass_kg")
        check_real("motor_offset_m[0]", self.motor_offset_m[0],
                   lo=-0.5 * (self.platform_length_m - self.motor_diameter_m),
                   hi=0.5 * (self.platform_length_m - self.motor_diameter_m),
                   bounded_by="platform_length_m, motor_diameter_m")
        check_real("motor_offset_m[1]", self.motor_offset_m[1],
                   lo=-0.5 * (self.platform_width_m - 4 * self.motor_thickness_m),
                   hi=0.5 * (self.platform_width_m - 4 * self.motor_thickness_m),
                   bounded_by="platform_width_m, motor_thickness_m")
        check_real("mu", self.mu, lo=0, hi=5)
        if self.timestep_s is not None:
            check_real("timestep_s", self.timestep_s, lo=1e-7, hi=1e-3)
        if self.solref_timeconst_s is not None:
            check_real("solref_timeconst_s", self.solref_timeconst_s, lo=0, lo_open=True,
                       hi=1.0)
        if self.solref_dampratio is not None:
            check_real("solref_dampratio", self.solref_dampratio, lo=0, lo_open=True, hi=100)
        check_real("bed_shear_wave_speed_m_s", self.bed_shear_wave_speed_m_s, lo=0.1, hi=1e3)
        if self.alpha_z is not None:
            check_real("alpha_z", self.alpha_z, lo=0, hi=1e3)
        check_real("alpha_x", self.alpha_x, lo=0, hi=1e3)
        check_real("darcy_slope_factor", self.darcy_slope_factor, lo=0.1, hi=10.0)
        if self.h_m is not None:
            check_real("h_m", self.h_m, lo=0, lo_open=True, hi=1e3)
        check_choice("cutoff", self.cutoff, CUTOFFS)
        check_int("base_holes_per_side", self.base_holes_per_side, lo=0, hi=32)
        check_real("base_hole_diameter_m", self.base_hole_diameter_m, lo=1e-5,
                   hi=min(self.platform_length_m, self.platform_width_m)
                   / max(1, self.base_holes_per_side), hi_open=True,
                   bounded_by="platform_length_m, platform_width_m, base_holes_per_side")
        check_real("base_roughness_m", self.base_roughness_m, lo=1e-7, hi=1e-3)
        check_real("ambient_pressure_pa", self.ambient_pressure_pa, lo=1.0, hi=1e6)
        check_int("aero_patches", self.aero_patches, lo=1, hi=32)
        if self.suction_model is not None:
            check_choice("suction_model", self.suction_model, SUCTION_MODELS)
            if self.suction_model == "field" and (
                    self.cutoff != "cubic" or paper.substrate(self.substrate).solid_base):
                raise ValueError(f"suction_model='field' needs cutoff='cubic' and a granular "
                                 f"bed (got cutoff={self.cutoff!r}, substrate="
                                 f"{self.substrate!r}); use suction_model='local'")
        check_choice("joint", self.joint, JOINTS)
        if self.contact is not None:
            check_choice("contact", self.contact, CONTACTS)
        contact = self.resolved_contact
        why = "its contact is the bed's law" if contact == "winkler" else (
            "its contact is set by the timestep")
        for name in ("solref_timeconst_s", "solref_dampratio"):
            if contact != "soft" and getattr(self, name) is not None:
                raise ValueError(f"{name}={getattr(self, name)!r} applies to contact='soft', "
                                 f"not contact={contact!r} ({why})")
        if contact != "soft" and self.bed != "plane":
            raise ValueError(f"contact={contact!r} needs bed='plane', not "
                             f"bed={self.bed!r}")
        if contact == "winkler" and paper.substrate(self.substrate).solid_base:
            raise ValueError(f"contact='winkler' is a granular bed's law, not substrate="
                             f"{self.substrate!r}'s (a solid plate); use contact='soft'")
        check_int("winkler_points", self.winkler_points, lo=2, hi=32)
        if self.contact == "rigid" and self.joint != "planar":
            raise ValueError(f"contact='rigid' needs joint='planar' (its Coulomb friction acts "
                             f"on the x slide), not joint={self.joint!r}")
        check_choice("drive", self.drive, DRIVES)
        check_real("stall_torque_n_m", self.stall_torque_n_m, lo=0, lo_open=True, hi=1.0)
        check_real("phi0_rad", self.phi0_rad, lo=-4 * math.pi, hi=4 * math.pi)
        check_real("initial_gap_m", self.initial_gap_m, lo=0, hi=0.1)
        # up to 1e3 m/s^2: the cross-check reaches Gamma = A omega^2 / g ~ 1 at the
        # mechanism's own A and f by raising g
        check_real("gravity_m_s2", self.gravity_m_s2, lo=0, hi=1e3)
        check_choice("bed", self.bed, BEDS)
        self._check_bed()
        if self.resolved_suction_model == "field" and not (
                self.resolved_aero_patches <= FIELD_MAX_PATCHES):
            name = "aero_patches" if self.bed == "plane" else "aero_patches_heightfield"
            raise ValueError(f"{name}={self.resolved_aero_patches} is more than the pressure "
                             f"field's {FIELD_MAX_PATCHES} (its bed solve's memory); use at "
                             f"most {FIELD_MAX_PATCHES} or suction_model='local'")
        if self.frequency_hz is not None:
            check_real("frequency_hz", self.frequency_hz, lo=1, hi=1e4)
        if self.voltage_v is not None:
            f_v = paper.frequency_at_voltage(self.voltage_v)  # ValueError outside 3-5.5 V
            if self.frequency_hz is not None and not math.isclose(
                f_v, self.frequency_hz, rel_tol=1e-9
            ):
                raise ValueError(
                    f"frequency_hz={self.frequency_hz!r} disagrees with voltage_v="
                    f"{self.voltage_v!r} ({f_v:g} Hz, Sec. 2); give only one of them"
                )
        self._check_resolution()
        # The rotor must fit in the motor.
        if self.rotor_mass_kg >= self.motor_mass_kg:
            raise ValueError(
                f"amplitude_m={self.amplitude_m!r} needs a rotor of {self.rotor_mass_kg:.3g} kg "
                f"at rotor_radius_m={self.rotor_radius_m!r}, not below motor_mass_kg="
                f"{self.motor_mass_kg!r}; lower amplitude_m or raise rotor_radius_m"
            )

    def _check_resolution(self) -> None:
        """The timestep resolves the contact and the motor (measured: docs/mujoco_model.md,
        "Resolution"); the default does by construction (timestep_cap_s); the suction's and
        the Winkler bed's stability need the model (model.check_suction_stability)."""
        if self.timestep_s is None:
            return
        dt, tc = self.timestep_s, self.resolved_solref_timeconst_s
        if self.resolved_contact == "soft" and tc < MIN_STEPS_PER_TIMECONST * dt * (1 - 1e-9):
            raise ValueError(
                f"timestep_s={dt:g} does not resolve the contact: its time constant "
                f"{tc:g} s (solref_timeconst_s) is {tc / dt:.3g} steps, below "
                f"{MIN_STEPS_PER_TIMECONST}; use timestep_s <= {tc / MIN_STEPS_PER_TIMECONST:g}"
                " or a larger solref_timeconst_s")
        steps = 1.0 / (self.resolved_frequency_hz * dt)
        if steps < MIN_STEPS_PER_PERIOD * (1 - 1e-9):
            raise ValueError(
                f"timestep_s={dt:g} does not resolve the motor: {steps:.3g} steps per period at "
                f"{self.resolved_frequency_hz:g} Hz, below {MIN_STEPS_PER_PERIOD}; use "
                f"timestep_s <= {1.0 / (MIN_STEPS_PER_PERIOD * self.resolved_frequency_hz):.3g}")

    def _check_bed(self) -> None:
        """Validate the bed options (errors name the parameter, its value and range)."""
        if self.bed_seed is not None:
            check_int("bed_seed", self.bed_seed, lo=0)
        half_diag = 0.5 * math.hypot(self.platform_length_m, self.platform_width_m)
        platform = "platform_length_m, platform_width_m"
        check_real("bed_width_m", self.bed_width_m, lo=2 * half_diag, hi=1.0,
                   bounded_by=platform)
        check_real("bed_behind_m", self.bed_behind_m, lo=half_diag, hi=1.0, bounded_by=platform)
        check_real("bed_length_m", self.bed_length_m, lo=self.bed_behind_m + half_diag,
                   lo_open=True, hi=5.0, bounded_by=f"bed_behind_m, {platform}")
        if self.bed_resolution_m is not None:
            check_real("bed_resolution_m", self.bed_resolution_m, lo=1e-5, hi=5e-3)
        res = self.resolved_bed_resolution_m
        n = (self.bed_length_m / res + 1) * (self.bed_width_m / res + 1)
        if self.bed == "heightfield" and n > BED_MAX_SAMPLES:
            raise ValueError(
                f"bed_length_m={self.bed_length_m!r} x bed_width_m={self.bed_width_m!r} at "
                f"bed_resolution_m={res:g} is {n:.3g} samples, above {BED_MAX_SAMPLES:.3g}; "
                "shorten or narrow the bed, or coarsen bed_resolution_m")
        check_real("bed_slope_deg", self.bed_slope_deg, lo=-45.0, hi=45.0)
        check_real("ripple_wavelength_m", self.ripple_wavelength_m, lo=0, lo_open=True, hi=1.0)
        check_real("ripple_amplitude_m", self.ripple_amplitude_m, lo=0, hi=0.05)
        check_choice("bed_feature", self.bed_feature, BED_FEATURES)
        check_real("feature_x_m", self.feature_x_m,
                   lo=-self.bed_behind_m if self.bed_feature != "none" else -math.inf,
                   hi=self.bed_length_m - self.bed_behind_m if self.bed_feature != "none"
                   else math.inf, bounded_by="bed_behind_m, bed_length_m")
        check_real("feature_height_m", self.feature_height_m, lo=-0.05, hi=0.05)
        check_real("feature_width_m", self.feature_width_m, lo=0, lo_open=True, hi=1.0)
        if self.bed_file == "":
            raise ValueError("bed_file='' is not a file; give the path of a .npy or .png file")
        if self.bed_file_size_m is not None:
            for i, v in enumerate(self.bed_file_size_m):
                check_real(f"bed_file_size_m[{i}]", v, lo=0, lo_open=True, hi=5.0)
        if self.bed_file_height_m is not None:
            check_real("bed_file_height_m", self.bed_file_height_m, lo=0, lo_open=True, hi=0.5)
        if self.base_contact is not None:
            check_choice("base_contact", self.base_contact, BASE_CONTACTS)
        check_int("contact_spheres", self.contact_spheres, lo=2, hi=16)
        if self.contact_sphere_radius_m is not None:
            check_real("contact_sphere_radius_m", self.contact_sphere_radius_m, lo=1e-5,
                       hi=min(0.5 * self.platform_thickness_m,
                              0.25 * min(self.platform_length_m, self.platform_width_m)),
                       bounded_by=f"platform_thickness_m, {platform}")
        check_int("aero_patches_heightfield", self.aero_patches_heightfield, lo=1, hi=32)
        if self.bed == "plane":
            shaped = {"bed_slope_deg": self.bed_slope_deg != 0,
                      "ripple_amplitude_m": self.ripple_amplitude_m != 0,
                      "bed_feature": self.bed_feature != "none",
                      "bed_file": self.bed_file is not None}
            wrong = [k for k, v in shaped.items() if v]
            if wrong:
                raise ValueError(f"{', '.join(f'{k}={getattr(self, k)!r}' for k in wrong)} "
                                 "shape the bed and need bed='heightfield' (bed='plane' is "
                                 "flat and level)")

    # --- derived quantities --------------------------------------------------------
    @property
    def resolved_bed_resolution_m(self) -> float:
        """Heightfield grid spacing: ``bed_resolution_m`` if given; else grain diameter /
        BED_SAMPLES_PER_GRAIN, but no finer than BED_MIN_RESOLUTION_M (then diameter / k
        with k the nearest whole number of samples per diameter); glass: 0.5 mm."""
        if self.bed_resolution_m is not None:
            return float(self.bed_resolution_m)
        d = paper.substrate(self.substrate).grain_diameter_m
        if d <= 0:
            return BED_FLAT_RESOLUTION_M
        if d / BED_SAMPLES_PER_GRAIN >= BED_MIN_RESOLUTION_M:
            return d / BED_SAMPLES_PER_GRAIN
        return d / max(1, round(d / BED_MIN_RESOLUTION_M))

    @property
    def resolved_base_contact(self) -> str:
        """``base_contact``, else "box" on the plane and "envelope" on a heightfield."""
        if self.base_contact is not None:
            return self.base_contact
        return "box" if self.bed == "plane" else "envelope"

    @property
    def resolved_contact_sphere_radius_m(self) -> float:
        """``contact_sphere_radius_m``, else CONTACT_SPHERE_RADIUS_GRAINS grain diameters
        clipped to [CONTACT_SPHERE_MIN_RADIUS_M, CONTACT_SPHERE_MAX_RADIUS_M]
        (docs/heightfield.md: the cost of a sphere grows with the prisms under it)."""
        if self.contact_sphere_radius_m is not None:
            return float(self.contact_sphere_radius_m)
        d = CONTACT_SPHERE_RADIUS_GRAINS * paper.substrate(self.substrate).grain_diameter_m
        return min(max(d, CONTACT_SPHERE_MIN_RADIUS_M), CONTACT_SPHERE_MAX_RADIUS_M)

    @property
    def resolved_aero_patches(self) -> int:
        """Suction patches per side: ``aero_patches`` (plane) or
        ``aero_patches_heightfield`` (heightfield)."""
        return self.aero_patches if self.bed == "plane" else self.aero_patches_heightfield

    @property
    def resolved_suction_model(self) -> str:
        """``suction_model``, else "field" with the cubic cutoff on a granular plane bed and
        "local" otherwise (the class docstring)."""
        if self.suction_model is not None:
            return self.suction_model
        if (self.cutoff == "cubic" and self.bed == "plane"
                and not paper.substrate(self.substrate).solid_base):
            return "field"
        return "local"

    @property
    def resolved_contact(self) -> str:
        """``contact``, else "soft" where a solref is given (MuJoCo's contact is asked for)
        or the bed is a heightfield or a solid plate, and "winkler" on a granular plane."""
        if self.contact is not None:
            return self.contact
        if (self.solref_timeconst_s is not None or self.solref_dampratio is not None
                or self.bed != "plane" or paper.substrate(self.substrate).solid_base):
            return "soft"
        return "winkler"

    @property
    def resolved_frequency_hz(self) -> float:
        """Motor frequency f (Hz): frequency_hz, else from voltage_v (Sec. 2), else 5.5 V."""
        if self.frequency_hz is not None:
            return float(self.frequency_hz)
        volts = DEFAULT_VOLTAGE_V if self.voltage_v is None else self.voltage_v
        return paper.frequency_at_voltage(volts)

    @property
    def omega_rad_s(self) -> float:
        """Motor angular frequency omega = 2 pi f (rad/s)."""
        return 2.0 * math.pi * self.resolved_frequency_hz

    @property
    def gamma(self) -> float:
        """Acceleration parameter Gamma = A omega^2 / g, Eq. (Froude)."""
        if self.gravity_m_s2 == 0:
            return math.inf
        from hopper_core import estimates as physics

        return physics.acceleration_parameter(self.amplitude_m, self.resolved_frequency_hz,
                                              self.gravity_m_s2)

    @property
    def bed_contact(self) -> compliance.BedContact:
        """Lysmer's spring and dashpot of this bed under this base (granular beds; V_s =
        ``bed_shear_wave_speed_m_s``) and its MuJoCo solref: hopper_mj.physics.compliance."""
        return compliance.lysmer_contact(length_m=self.platform_length_m,
                                         width_m=self.platform_width_m, mass_kg=self.mass_kg,
                                         shear_wave_speed_m_s=self.bed_shear_wave_speed_m_s)

    @property
    def resolved_solref_timeconst_s(self) -> float:
        """The contact time constant: ``solref_timeconst_s`` if given, else the bed's
        (:attr:`bed_contact`; solid plates: compliance.SOLID_TIMECONST_S)."""
        if self.solref_timeconst_s is not None:
            return self.solref_timeconst_s
        if paper.substrate(self.substrate).solid_base:
            return compliance.SOLID_TIMECONST_S
        return self.bed_contact.timeconst_s

    @property
    def resolved_solref_dampratio(self) -> float:
        """The contact damping ratio: ``solref_dampratio`` if given, else the bed's
        (:attr:`bed_contact`, 2.25 under the paper's base; solid plates: 2)."""
        if self.solref_dampratio is not None:
            return self.solref_dampratio
        if paper.substrate(self.substrate).solid_base:
            return compliance.SOLID_DAMPRATIO
        return self.bed_contact.dampratio

    @property
    def timestep_cap_s(self) -> float:
        """The largest timestep that resolves the motor (MIN_STEPS_PER_PERIOD) and MuJoCo's
        soft contact (MIN_STEPS_PER_TIMECONST), at most DEFAULT_MAX_TIMESTEP_S. The default
        timestep is this, or less on the Winkler bed, whose bound needs the built model:
        ``hopper_mj.physics.model.resolved_timestep_s``."""
        dt = min(DEFAULT_MAX_TIMESTEP_S,
                 1.0 / (MIN_STEPS_PER_PERIOD * self.resolved_frequency_hz))
        if self.resolved_contact == "soft":
            dt = min(dt, self.resolved_solref_timeconst_s / MIN_STEPS_PER_TIMECONST)
        return dt

    @property
    def suction(self) -> airflow.SuctionCoefficients:
        """alpha_0 and h of the suction from the air's paths (hopper_core.airflow)."""
        return airflow.suction_coefficients(
            substrate=self.substrate, length_m=self.platform_length_m,
            width_m=self.platform_width_m, mass_kg=self.mass_kg,
            frequency_hz=self.resolved_frequency_hz, amplitude_m=self.amplitude_m,
            thickness_m=self.platform_thickness_m, base_holes_per_side=self.base_holes_per_side,
            base_hole_diameter_m=self.base_hole_diameter_m,
            base_roughness_m=self.base_roughness_m, ambient_pressure_pa=self.ambient_pressure_pa,
            slope_factor=self.darcy_slope_factor)

    @property
    def resolved_alpha_z(self) -> float:
        """alpha_z: given, or the suction's alpha_0 (:attr:`suction`)."""
        if self.alpha_z is not None:
            return float(self.alpha_z)
        return self.suction.alpha_0

    @property
    def resolved_h_m(self) -> float:
        """The cutoff height (A): given; "exp": the paper's 0.4 (Sec. 4.1); "cubic":
        (alpha_film / alpha_z)^(1/3), where the squeeze film takes over (:attr:`suction`)."""
        if self.h_m is not None:
            return float(self.h_m)
        if self.cutoff == "exp":
            return paper.PAPER_FIT["h_m"]
        if self.resolved_alpha_z <= 0:  # no suction: h has nothing to cut off
            return self.suction.h
        return (self.suction.alpha_film / self.resolved_alpha_z) ** (1.0 / 3.0)

    @property
    def platform_mass_kg(self) -> float:
        """Foam platform mass: density x volume (Sec. 2: 0.0208 g/cm^3)."""
        return (
            self.foam_density_kg_m3
            * self.platform_length_m
            * self.platform_width_m
            * self.platform_thickness_m
        )

    @property
    def rotor_mass_kg(self) -> float:
        """Eccentric mass m_e = A M / r_e, so that A = m_e r_e / M (Eq. 1)."""
        return self.amplitude_m * self.mass_kg / self.rotor_radius_m

    @property
    def motor_case_mass_kg(self) -> float:
        """Motor mass without its eccentric rotor."""
        return self.motor_mass_kg - self.rotor_mass_kg

    @property
    def fixings_mass_kg(self) -> float:
        """What is left of M for tape, foam blocks, wires and resistor (paper: total 1.4 g)."""
        return self.mass_kg - self.platform_mass_kg - self.motor_mass_kg - self.led_mass_kg

    @property
    def bare_amplitude_m(self) -> float:
        """A_bare = m_e r_e / m_motor: the bare motor's recoil (Sec. 2 measured ~0.5 mm)."""
        return self.rotor_mass_kg * self.rotor_radius_m / self.motor_mass_kg

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of the input fields (what the sidecar records)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> HopperParams:
        """Inverse of :meth:`to_dict` (lists from JSON become tuples); ValueError naming an
        unknown key."""
        if not isinstance(data, dict):
            raise ValueError(f"params={data!r} is not a mapping of HopperParams fields")
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(data) - set(names))
        if unknown:
            raise ValueError(f"unknown parameter(s) {', '.join(map(repr, unknown))}; valid: "
                             f"{', '.join(names)}")
        data = dict(data)
        for key in ("motor_offset_m", "bed_file_size_m"):
            if data.get(key) is not None:
                data[key] = tuple(data[key])
        return cls(**data)


FIELDS = tuple(f.name for f in dataclasses.fields(HopperParams))
