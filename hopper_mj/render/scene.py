"""One off-screen renderer for the hopper: a render-only copy of the model, a side camera,
a ruler, text overlays, and the projection of world points to pixels.

:class:`SceneRenderer` owns one GL context, one ``MjrContext``, one ``MjvScene`` and one
preallocated RGB buffer, and is reused for every frame (the per-frame work is a handful of
MuJoCo C calls; see benchmarks/bench_render.py). The ruler lives in a second, tiny model
compiled from an ``MjSpec`` and is added to the scene with ``mjv_addGeoms``, so the
simulated model itself is never edited.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from hopper_mj.render import backend

# Colours (linear RGB in [0, 1]).
LED_BLUE_RGB = (0.15, 0.42, 1.0)  # a blue (~470 nm) LED as it looks on colour film
RULER_FACE_RGB = (0.12, 0.12, 0.12)
RULER_TICK_RGB = (0.95, 0.95, 0.95)

# Ruler geometry (m): a dark strip with white mm ticks, cm numbers above every cm tick.
RULER_HEIGHT_M = 4e-3
RULER_THICKNESS_M = 0.5e-3
TICK_WIDTH_M = 0.12e-3
TICK_LENGTH_M = {1: 1.0e-3, 5: 1.6e-3, 10: 2.6e-3}  # by tick spacing in mm
RULER_GAP_M = 2e-3  # clearance between the top of the mechanism and the ruler's bottom

SHADOW_MAP_PX = 1024  # MuJoCo's default 4096 costs ~10x the frame time under Mesa llvmpipe
DEFAULT_FOVY_DEG = 15.0  # a long lens: little perspective, as with the paper's macro lens
MIN_SIZE_PX, MAX_SIZE_PX = 16, 4096

_TICK_GROUP, _LABEL_GROUP = 4, 5  # geom groups of the ruler model


def check_size(width: int, height: int, *, even: bool = False) -> None:
    """Validate an image size; errors name the argument, the value and the valid range."""
    for name, value in (("width", width), ("height", height)):
        if not isinstance(value, (int, np.integer)) or not MIN_SIZE_PX <= value <= MAX_SIZE_PX:
            raise ValueError(
                f"{name}={value!r} must be an integer in [{MIN_SIZE_PX}, {MAX_SIZE_PX}] pixels"
            )
        if even and value % 2:
            raise ValueError(f"{name}={value} must be even (H.264 video with 4:2:0 chroma)")


def substrate_rgb(params: object) -> tuple[float, float, float] | None:
    """The bed colour of a trajectory's ``params.substrate`` (a name or a Substrate), if any."""
    sub = getattr(params, "substrate", None)
    if sub is None:
        return None
    if isinstance(sub, str):
        from reduced.paper import substrate

        sub = substrate(sub)
    rgb = getattr(sub, "color_rgb", None)
    return None if rgb is None else tuple(float(c) for c in rgb)


def _name_id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    return mujoco.mj_name2id(model, obj, name)


def _grain_texture(shape: tuple[int, int, int], rgb: Sequence[float], seed: int) -> np.ndarray:
    """uint8 texture (h, w, c) of grains: the substrate colour with per-grain brightness."""
    rng = np.random.default_rng(seed)
    h, w, c = shape
    cell = 3  # texels per grain
    shade = rng.uniform(0.6, 1.25, size=(-(-h // cell), -(-w // cell)))
    shade = np.repeat(np.repeat(shade, cell, 0), cell, 1)[:h, :w]
    tex = np.clip(np.asarray(rgb)[None, None, :3] * shade[..., None], 0, 1) * 255
    if c == 4:
        tex = np.concatenate([tex, np.full((h, w, 1), 255.0)], axis=2)
    return tex[..., :c].astype(np.uint8)


def render_model(
    model: mujoco.MjModel,
    *,
    width: int,
    height: int,
    bed_rgb: Sequence[float] | None = None,
    led_rgb: Sequence[float] = LED_BLUE_RGB,
    fovy_deg: float = DEFAULT_FOVY_DEG,
    shadows: bool = True,
) -> mujoco.MjModel:
    """A render-only copy of ``model``: framebuffer size, camera lens, bed and LED colours.

    The bed geom ("bed") takes ``bed_rgb``; when it has a textured material, the texture is
    redrawn as grains in that colour. The LED lamp geom ("led_lamp") becomes emissive in
    ``led_rgb``. The simulated model is not touched.
    """
    m = copy.deepcopy(model)
    m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), width)
    m.vis.global_.offheight = max(int(m.vis.global_.offheight), height)
    m.vis.global_.fovy = fovy_deg
    m.vis.quality.shadowsize = SHADOW_MAP_PX if shadows else 0
    bed = _name_id(m, mujoco.mjtObj.mjOBJ_GEOM, "bed")
    if bed >= 0 and bed_rgb is not None:
        m.geom_rgba[bed, :3] = bed_rgb[:3]
        m.geom_rgba[bed, 3] = 1.0
        mat = int(m.geom_matid[bed])
        if mat >= 0:
            m.mat_rgba[mat] = (1.0, 1.0, 1.0, 1.0)
            tex = int(m.mat_texid[mat, int(mujoco.mjtTextureRole.mjTEXROLE_RGB)])
            if tex >= 0:
                h, w, c = int(m.tex_height[tex]), int(m.tex_width[tex]), int(m.tex_nchannel[tex])
                adr = int(m.tex_adr[tex])
                m.tex_data[adr : adr + h * w * c] = _grain_texture((h, w, c), bed_rgb, 0).ravel()
            else:
                m.mat_rgba[mat, :3] = bed_rgb[:3]
    lamp = _name_id(m, mujoco.mjtObj.mjOBJ_GEOM, "led_lamp")
    if lamp >= 0:
        m.geom_rgba[lamp] = (*led_rgb[:3], 1.0)
        m.geom_matid[lamp] = -1
    return m


def ruler_model(x_min_m: float, x_max_m: float, *, y_m: float, z_bottom_m: float) -> mujoco.MjModel:
    """A model holding only a ruler from x_min_m to x_max_m (whole cm), face towards -y.

    The ruler's tick face lies in the plane y = y_m, so it reads true at that depth (put it
    at the LED's depth); its bottom edge is at z_bottom_m; ticks rise from the bottom edge.
    Every cm tick carries its number as a geom label (geom group 5; ticks in group 4).
    """
    cm0, cm1 = math.floor(x_min_m * 100), math.ceil(x_max_m * 100)
    spec = mujoco.MjSpec()
    spec.modelname = "ruler"
    wb = spec.worldbody
    box = mujoco.mjtGeom.mjGEOM_BOX
    x0, x1 = cm0 / 100, cm1 / 100
    zc = z_bottom_m + RULER_HEIGHT_M / 2
    wb.add_geom(
        type=box, group=_TICK_GROUP, rgba=(*RULER_FACE_RGB, 1),
        size=((x1 - x0) / 2 + 1e-3, RULER_THICKNESS_M / 2, RULER_HEIGHT_M / 2),
        pos=((x0 + x1) / 2, y_m + RULER_THICKNESS_M / 2 + 1e-5, zc),
    )
    for mm in range(cm0 * 10, cm1 * 10 + 1):
        step = 10 if mm % 10 == 0 else 5 if mm % 5 == 0 else 1
        length = TICK_LENGTH_M[step]
        wb.add_geom(
            type=box, group=_TICK_GROUP, rgba=(*RULER_TICK_RGB, 1),
            size=(TICK_WIDTH_M / 2, 2e-5, length / 2),
            pos=(mm / 1000, y_m - 1e-5, z_bottom_m + length / 2),
        )
        if step == 10:
            wb.add_geom(
                name=f"{mm // 10}", type=box, group=_LABEL_GROUP, rgba=(*RULER_FACE_RGB, 1),
                size=(1e-5, 1e-5, 1e-5),
                pos=(mm / 1000 - 0.3e-3, y_m - 1e-4, z_bottom_m + TICK_LENGTH_M[10] + 0.2e-3),
            )
    return spec.compile()


@dataclass(frozen=True)
class Projection:
    """The pinhole (or orthographic) camera of a rendered frame, for world -> pixel maps."""

    pos: np.ndarray  # (3,) camera position (m)
    forward: np.ndarray  # (3,) unit view direction
    up: np.ndarray  # (3,) unit up
    near: float
    left: float
    right: float
    bottom: float
    top: float
    orthographic: bool
    width: int
    height: int

    def pixels(self, points_m: np.ndarray) -> np.ndarray:
        """(n, 3) world points -> (n, 2) continuous pixel coordinates (column, row).

        Pixel (row i, column j) covers [j, j+1) x [i, i+1), row 0 at the top of the image,
        as in the arrays the renderer returns; a pixel's centre is at (j + 0.5, i + 0.5).
        """
        rel = np.asarray(points_m, dtype=float) - self.pos
        right = np.cross(self.forward, self.up)
        depth = rel @ self.forward
        xs, ys = rel @ right, rel @ self.up
        if not self.orthographic:
            xs, ys = xs * self.near / depth, ys * self.near / depth
        col = (xs - self.left) / (self.right - self.left) * self.width
        row = (self.top - ys) / (self.top - self.bottom) * self.height
        return np.stack([col, row], axis=-1)

    def metres_per_pixel(self, depth_m: float) -> float:
        """Size of one pixel at distance depth_m in front of the camera."""
        span = self.right - self.left
        return span / self.width if self.orthographic else span * depth_m / self.near / self.width


class SceneRenderer:
    """Renders the hopper from the side, with a ruler, into one reused buffer.

    ``model`` is the simulated MjModel (copied, never edited). The camera is a free camera
    looking along +y (from the -y side), at azimuth 90 deg and the given elevation, framing
    ``field_width_m`` of the x axis at its look-at point. ``ruler`` = (x_min_m, x_max_m,
    y_m, z_bottom_m) or None.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        width: int,
        height: int,
        *,
        bed_rgb: Sequence[float] | None = None,
        led_rgb: Sequence[float] = LED_BLUE_RGB,
        ruler: tuple[float, float, float, float] | None = None,
        elevation_deg: float = 0.0,
        fovy_deg: float = DEFAULT_FOVY_DEG,
        shadows: bool = True,
    ):
        check_size(width, height)
        if not -89.0 <= elevation_deg <= 89.0:
            raise ValueError(f"elevation_deg={elevation_deg!r} must be in [-89, 89] degrees")
        if not 1.0 <= fovy_deg <= 120.0:
            raise ValueError(f"fovy_deg={fovy_deg!r} must be in [1, 120] degrees")
        self.width, self.height = int(width), int(height)
        self.model = render_model(model, width=self.width, height=self.height, bed_rgb=bed_rgb,
                                  led_rgb=led_rgb, fovy_deg=fovy_deg, shadows=shadows)
        self.data = mujoco.MjData(self.model)
        self._fovy_rad = math.radians(fovy_deg)
        self._ruler = None if ruler is None else ruler_model(
            ruler[0], ruler[1], y_m=ruler[2], z_bottom_m=ruler[3])
        self._ruler_data = None if self._ruler is None else mujoco.MjData(self._ruler)
        if self._ruler is not None:
            mujoco.mj_forward(self._ruler, self._ruler_data)
        self._ctx = None
        self._con = None
        self._ctx = backend.make_context(self.width, self.height)
        try:
            self._con = mujoco.MjrContext(self.model, mujoco.mjtFontScale.mjFONTSCALE_100.value)
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._con)
        except Exception as exc:  # mujoco.FatalError when the context is not really current
            self.close()
            raise backend.unavailable(backend.gl_backend(), exc) from exc
        extra = 0 if self._ruler is None else self._ruler.ngeom
        self._scene = mujoco.MjvScene(self.model, maxgeom=self.model.ngeom + extra + 200)
        self._opt = mujoco.MjvOption()
        self._opt.sitegroup[:] = 0  # the LED is drawn by its lamp geom, not its site
        self._hide_all = mujoco.MjvOption()
        self._hide_all.geomgroup[:] = 0
        self._tick_opt = mujoco.MjvOption()
        self._tick_opt.geomgroup[:] = 0
        self._tick_opt.geomgroup[_TICK_GROUP] = 1
        self._label_opt = mujoco.MjvOption()
        self._label_opt.geomgroup[:] = 0
        self._label_opt.geomgroup[_LABEL_GROUP] = 1
        self._label_opt.label = mujoco.mjtLabel.mjLABEL_GEOM.value
        self._pert = mujoco.MjvPerturb()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FREE.value
        self._cam.azimuth = 90.0
        self._cam.elevation = -float(elevation_deg)
        self._rect = mujoco.MjrRect(0, 0, self.width, self.height)
        self._rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self._catmask = mujoco.mjtCatBit.mjCAT_ALL.value
        self._font = mujoco.mjtFont.mjFONT_NORMAL.value
        self._grid = mujoco.mjtGridPos.mjGRID_BOTTOMLEFT.value

    # --- state and camera -------------------------------------------------------------
    def set_qpos(self, qpos: np.ndarray) -> None:
        """Pose the model at ``qpos`` (nq,): kinematics and camera/light poses only."""
        self.data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def distance_for(self, field_width_m: float) -> float:
        """Camera distance (m) at which the look-at plane shows field_width_m across."""
        field_height_m = field_width_m * self.height / self.width
        return field_height_m / 2 / math.tan(self._fovy_rad / 2)

    def look_at(self, x_m: float, y_m: float, z_m: float, field_width_m: float) -> None:
        """Aim the side camera at (x_m, y_m, z_m), showing field_width_m of x across."""
        self._cam.lookat[:] = (x_m, y_m, z_m)
        self._cam.distance = self.distance_for(field_width_m)

    # --- rendering ------------------------------------------------------------------
    def _update(self, *, model_geoms: bool = True) -> None:
        mujoco.mjv_updateScene(self.model, self.data, self._opt if model_geoms else self._hide_all,
                               self._pert, self._cam, self._catmask, self._scene)
        if self._ruler is not None:
            mujoco.mjv_addGeoms(self._ruler, self._ruler_data, self._tick_opt, self._pert,
                                self._catmask, self._scene)
            mujoco.mjv_addGeoms(self._ruler, self._ruler_data, self._label_opt, self._pert,
                                self._catmask, self._scene)

    def render(self, overlay: tuple[str, str] | None = None, *, model_geoms: bool = True
               ) -> np.ndarray:
        """Render the current pose; returns an (height, width, 3) uint8 view, top row first.

        The view shares the renderer's buffer: it is overwritten by the next call (copy it
        to keep it). ``overlay`` = (labels, values), newline-separated, drawn bottom left.
        ``model_geoms=False`` renders the ruler alone.
        """
        self._ctx.make_current()
        self._update(model_geoms=model_geoms)
        mujoco.mjr_render(self._rect, self._scene, self._con)
        if overlay is not None:
            mujoco.mjr_overlay(self._font, self._grid, self._rect, overlay[0], overlay[1],
                               self._con)
        mujoco.mjr_readPixels(self._rgb, None, self._rect, self._con)
        return self._rgb[::-1]

    def projection(self) -> Projection:
        """The camera of the last rendered frame (call after :meth:`render`)."""
        # camera[0] and [1] are the stereo eyes (offset by +-ipd/2); mono renders use their mean
        cam = mujoco.mjv_averageCamera(self._scene.camera[0], self._scene.camera[1])
        half_w = cam.frustum_width or 0.5 * self.width / self.height * (
            cam.frustum_top - cam.frustum_bottom)
        return Projection(
            pos=np.array(cam.pos, float), forward=np.array(cam.forward, float),
            up=np.array(cam.up, float), near=float(cam.frustum_near),
            left=float(cam.frustum_center - half_w), right=float(cam.frustum_center + half_w),
            bottom=float(cam.frustum_bottom), top=float(cam.frustum_top),
            orthographic=bool(cam.orthographic), width=self.width, height=self.height,
        )

    # --- lifetime -------------------------------------------------------------------
    def close(self) -> None:
        """Free the MuJoCo render context and the GL context (idempotent)."""
        if self._con is not None and self._ctx is not None:
            self._ctx.make_current()
            self._con.free()
        self._con = None
        if self._ctx is not None:
            self._ctx.free()
        self._ctx = None

    def __enter__(self) -> SceneRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # interpreter shutdown: modules may already be gone
            pass
