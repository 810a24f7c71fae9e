"""The bed under the hopper: how it is built into a scene, and the height above it.

:func:`height_above_bed_m` is the one place where "height above the bed" is computed: the
suction callback (:mod:`hopper_mj.aero`, and its C twin ``aero_native.c``) uses it for
every base patch and the recorder (:mod:`hopper_mj.simulate`) for the base-centre gap.
:func:`bed_height_m` has a branch per bed kind:

- ``"plane"``: a horizontal MuJoCo plane (the limit of zero roughness).
- ``"heightfield"``: a MuJoCo hfield, evaluated exactly as MuJoCo's collider sees it (each
  grid cell is two triangles split along the diagonal from vertex (row r, col c) to
  (r+1, c+1); ``mjc_ConvexHField`` builds its prisms that way, and ``mj_ray`` agrees;
  ``tests/test_bed_heightfield.py`` checks both at random points).

Heightfield beds are generated here (:func:`generate_elevation`): a surface of packed
grains for the substrate's grain size and spread (:func:`grain_surface`), plus an optional
large-scale shape (slope, ripples, step, bump, crater) or a user's elevation file.
``docs/heightfield.md`` says how and why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from reduced import paper

BED_GEOM = "bed"
BED_HFIELD = "bed_hfield"
CONTACT_BED_GEOM = "bed_envelope"  # base_contact="envelope": the surface the base touches
CONTACT_BED_HFIELD = "bed_envelope_hfield"
CONTACT_BED_GROUP = 4  # its geom group (the contact spheres are in 3)
BED_HALF_SIZE_M = 2.0  # the plane's visual half-extent; a plane is infinite for contact
HFIELD_BASE_M = 5.0e-3  # depth of MuJoCo's solid box below the lowest elevation
FLAT_ELEVATION_M = 1.0e-6  # hfield z-size when the elevation is flat (MuJoCo needs > 0)

# The grain packing (grain_surface): a triangular lattice of spacing = mean diameter with
# positional disorder, and for loose granular beds a second layer dropped into the
# lattice's upward hollows, each site occupied with probability TOP_OCCUPANCY.
LATTICE_JITTER = 0.12  # positional disorder of the bottom layer, in mean diameters
TOP_OCCUPANCY = 0.7  # fraction of hollows holding a second-layer grain
TILE_GRAINS = 1.0e6  # beds of more grains are built from a tile periodic in x ...
TILE_LENGTH_M = 0.1  # ... of about this length (longer than the 4 cm platform)


@dataclass(frozen=True, eq=False)
class BedSurface:
    """What the height function needs about the bed, read once from a compiled model.

    ``kind`` is "plane", "heightfield" or "none" (free space: everything is infinitely
    high). ``height_m`` is the plane's world z, or for a heightfield the world z of
    elevation 0 (the hfield geom's z). A heightfield also has ``origin_xy_m`` (geom x, y:
    the grid centre), ``half_size_m`` (hfield size x, y), ``elevation_m`` (hfield size z:
    the height of normalised elevation 1) and ``data`` (nrow, ncol) (the model's float32
    normalised elevations as float64; row index along y, column along x).
    """

    kind: str
    height_m: float = 0.0
    geom_id: int = -1
    origin_xy_m: tuple[float, float] = (0.0, 0.0)
    half_size_m: tuple[float, float] = (0.0, 0.0)
    elevation_m: float = 0.0
    data: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    @classmethod
    def from_model(cls, model: mujoco.MjModel, geom_id: int | None = None) -> BedSurface:
        """The surface the mechanism rests on in ``model``: the geom ``geom_id``, else the
        grains' upper envelope "bed_envelope" where there is one (base_contact="envelope"),
        else the geom "bed"; kind "none" if there is none."""
        if geom_id is None:
            gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, CONTACT_BED_GEOM)
            if gid < 0:
                gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, BED_GEOM)
        else:
            gid = int(geom_id)
        if gid < 0:
            return cls("none")
        gtype = int(model.geom_type[gid])
        if gtype not in (int(mujoco.mjtGeom.mjGEOM_PLANE), int(mujoco.mjtGeom.mjGEOM_HFIELD)):
            raise ValueError(f"bed geom {gid} has type {gtype}; only planes and heightfields "
                             "are supported")
        if model.geom_bodyid[gid] != 0:
            raise ValueError("the bed must be static (a child of the world body)")
        quat = model.geom_quat[gid]
        if not np.allclose(np.abs(quat), [1, 0, 0, 0], atol=1e-12):
            raise ValueError("the bed must be horizontal (geom quat = 1 0 0 0)")
        pos = model.geom_pos[gid]
        if gtype == int(mujoco.mjtGeom.mjGEOM_PLANE):
            return cls("plane", float(pos[2]), gid)
        hid = int(model.geom_dataid[gid])
        nrow, ncol = int(model.hfield_nrow[hid]), int(model.hfield_ncol[hid])
        adr = int(model.hfield_adr[hid])
        size = model.hfield_size[hid]
        data = np.array(model.hfield_data[adr: adr + nrow * ncol], dtype=np.float64)
        return cls("heightfield", float(pos[2]), gid, (float(pos[0]), float(pos[1])),
                   (float(size[0]), float(size[1])), float(size[2]),
                   data.reshape(nrow, ncol))

    @property
    def shape(self) -> tuple[int, int]:
        """(nrow, ncol) of a heightfield."""
        return self.data.shape  # type: ignore[return-value]

    @property
    def cell_m(self) -> tuple[float, float]:
        """Grid spacing (dx, dy) of a heightfield, m."""
        nrow, ncol = self.shape
        return 2.0 * self.half_size_m[0] / (ncol - 1), 2.0 * self.half_size_m[1] / (nrow - 1)

    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of a heightfield, world."""
        (cx, cy), (sx, sy) = self.origin_xy_m, self.half_size_m
        return cx - sx, cx + sx, cy - sy, cy + sy


def _hfield_height(bed: BedSurface, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The triangulated heightfield's world z at (x, y): MuJoCo's triangles, linear on each.

    Operation for operation the same as ``bed_height()`` in ``aero_native.c`` (so the two
    agree to rounding). Points outside the grid take the height at the nearest edge point.
    """
    nrow, ncol = bed.shape
    sx, sy = bed.half_size_m
    dx, dy = 2.0 * sx / (ncol - 1), 2.0 * sy / (nrow - 1)
    fc = np.clip((x - bed.origin_xy_m[0] + sx) / dx, 0.0, ncol - 1.0)
    fr = np.clip((y - bed.origin_xy_m[1] + sy) / dy, 0.0, nrow - 1.0)
    c = np.minimum(np.floor(fc), ncol - 2.0).astype(np.intp)
    r = np.minimum(np.floor(fr), nrow - 2.0).astype(np.intp)
    u, v = fc - c, fr - r
    flat = bed.data.ravel()
    i00 = r * ncol + c
    h00, h10 = flat[i00], flat[i00 + 1]
    h01, h11 = flat[i00 + ncol], flat[i00 + ncol + 1]
    # triangle (r,c)-(r,c+1)-(r+1,c+1) where u >= v, else (r,c)-(r+1,c)-(r+1,c+1)
    lower = h00 + u * (h10 - h00) + v * (h11 - h10)
    upper = h00 + u * (h11 - h01) + v * (h01 - h00)
    z = np.where(u >= v, lower, upper)
    return bed.height_m + z * bed.elevation_m


def bed_height_m(bed: BedSurface, xy: np.ndarray) -> np.ndarray:
    """World z of the bed surface below each point ``xy`` (shape (..., 2)), in m."""
    xy = np.asarray(xy, dtype=float)
    if bed.kind == "plane":
        return np.full(xy.shape[:-1], bed.height_m)
    if bed.kind == "heightfield":
        return _hfield_height(bed, xy[..., 0], xy[..., 1])
    if bed.kind == "none":
        return np.full(xy.shape[:-1], -np.inf)
    raise ValueError(f"unknown bed kind {bed.kind!r}")


def height_above_bed_m(bed: BedSurface, points: np.ndarray, *, clip: bool = True) -> np.ndarray:
    """Height (m) of world ``points`` (shape (..., 3)) above the bed surface below them.

    The gap of the suction law (Eqs. az, ax, z3, in units of A there). ``clip=True`` clips
    it at 0 (a point pressed into the soft contact counts as touching); ``clip=False`` keeps
    the sign, so penetration shows as a negative height.
    """
    points = np.asarray(points, dtype=float)
    gap = points[..., 2] - bed_height_m(bed, points[..., :2])
    return np.maximum(gap, 0.0) if clip else gap


# --------------------------------------------------------------------------- generation
@dataclass(frozen=True)
class Grid:
    """A regular grid of ``nrow`` x ``ncol`` vertices, spacing ``cell_m``, lower-left
    vertex at (``x0_m``, ``y0_m``) (rows along y, columns along x, as MuJoCo's hfield)."""

    x0_m: float
    y0_m: float
    cell_m: float
    nrow: int
    ncol: int

    @classmethod
    def covering(cls, x0_m: float, y0_m: float, length_m: float, width_m: float,
                 cell_m: float) -> Grid:
        ncol = int(math.ceil(round(length_m / cell_m, 9))) + 1
        nrow = int(math.ceil(round(width_m / cell_m, 9))) + 1
        return cls(x0_m, y0_m, cell_m, nrow, ncol)

    @property
    def x_m(self) -> np.ndarray:
        return self.x0_m + self.cell_m * np.arange(self.ncol)

    @property
    def y_m(self) -> np.ndarray:
        return self.y0_m + self.cell_m * np.arange(self.nrow)

    @property
    def length_m(self) -> float:
        return self.cell_m * (self.ncol - 1)

    @property
    def width_m(self) -> float:
        return self.cell_m * (self.nrow - 1)


def _splat_max(out: np.ndarray, grid: Grid, cx: np.ndarray, cy: np.ndarray, cz: np.ndarray,
               radius: np.ndarray) -> None:
    """out = max(out, upper caps of the spheres (cx, cy, cz, radius)) at the grid vertices."""
    if len(cx) == 0:
        return
    h = grid.cell_m
    ic = np.rint((cx - grid.x0_m) / h).astype(np.intp)
    ir = np.rint((cy - grid.y0_m) / h).astype(np.intp)
    k = int(math.ceil(float(radius.max()) / h)) + 1
    r2 = radius * radius
    flat = out.reshape(-1)
    for di in range(-k, k + 1):
        rr = ir + di
        dy2 = (grid.y0_m + rr * h - cy) ** 2
        ok_r = (rr >= 0) & (rr < grid.nrow) & (dy2 < r2)
        for dj in range(-k, k + 1):
            cc = ic + dj
            rho2 = dy2 + (grid.x0_m + cc * h - cx) ** 2
            ok = ok_r & (cc >= 0) & (cc < grid.ncol) & (rho2 < r2)
            if not ok.any():
                continue
            val = cz[ok] + np.sqrt(r2[ok] - rho2[ok])
            np.maximum.at(flat, rr[ok] * grid.ncol + cc[ok], val)


def _rest_on_three(p1: np.ndarray, p2: np.ndarray, p3: np.ndarray, s: np.ndarray
                   ) -> np.ndarray:
    """Centres (n, 3) of spheres touching three spheres each: |X - p_k| = s[:, k], upper
    solution (trilateration); where no solution exists (a hollow too wide) the grain drops
    to the height of the lowest triple's plane (z from the clipped square root)."""
    e1 = p2 - p1
    d = np.linalg.norm(e1, axis=1)
    e1 /= d[:, None]
    w = p3 - p1
    i = np.einsum("ij,ij->i", e1, w)
    e2 = w - i[:, None] * e1
    j = np.linalg.norm(e2, axis=1)
    e2 /= j[:, None]
    e3 = np.cross(e1, e2)
    e3 *= np.sign(e3[:, 2])[:, None]
    s1, s2, s3 = s[:, 0] ** 2, s[:, 1] ** 2, s[:, 2] ** 2
    x = (s1 - s2 + d * d) / (2 * d)
    y = (s1 - s3 + i * i + j * j) / (2 * j) - i * x / j
    z = np.sqrt(np.maximum(s1 - x * x - y * y, 0.0))
    return p1 + x[:, None] * e1 + y[:, None] * e2 + z[:, None] * e3


def grain_surface(grid: Grid, diameter_m: float, spread_m: float,
                  rng: np.random.Generator, *, layers: int = 2,
                  period_columns: int | None = None) -> np.ndarray:
    """Top surface (nrow, ncol), m, of spherical grains packed on the plane z = 0.

    Diameters are uniform in ``diameter_m`` +- ``spread_m`` (the catalogue's half-width).
    Layer 1: a triangular lattice of spacing = the mean diameter, each grain displaced
    by up to LATTICE_JITTER diameters (uniform in a disc) and resting on the plane.
    Layer 2 (``layers=2``, loose beds): a grain is dropped into each upward hollow of
    layer 1 with probability TOP_OCCUPANCY and comes to rest touching the three grains of
    its hollow (closed-form trilateration, vectorised). The surface is the upper envelope
    of all grain caps sampled at the grid vertices; where no grain covers, a loose bed
    shows the layer below layer 1, whose tops in close packing are (1 - sqrt(2/3)) d
    above the plane (a flat floor there), a glued monolayer (``layers=1``, sandpaper grit)
    its backing z = 0. ``period_columns`` = n makes the
    random draws repeat every n lattice columns, so the surface is periodic in x with
    period n x diameter (used to tile very fine beds, see :func:`generate_elevation`).
    """
    out = np.zeros((grid.nrow, grid.ncol))
    if diameter_m <= 0:
        return out
    if layers >= 2:  # the holes of layer 1 show the grain tops of the layer below it
        out[:] = (1.0 - math.sqrt(2.0 / 3.0)) * diameter_m
    a = diameter_m
    # lattice covering the grid plus one grain of margin on every side
    x_lo, x_hi = grid.x0_m - 2 * a, grid.x0_m + grid.length_m + 2 * a
    y_lo, y_hi = grid.y0_m - 2 * a, grid.y0_m + grid.width_m + 2 * a
    row_h = a * math.sqrt(3.0) / 2.0
    n_i = int(math.ceil((x_hi - x_lo) / a)) + 2
    n_j = int(math.ceil((y_hi - y_lo) / row_h)) + 2
    if period_columns is not None:  # align the lattice so the x period starts at x = 0
        x_lo = a * math.floor(x_lo / a)
    jj, ii = np.meshgrid(np.arange(n_j), np.arange(n_i), indexing="ij")  # (n_j, n_i)
    n_draw = n_i if period_columns is None else int(period_columns)
    wrap = np.s_[:, ii[0] % n_draw]

    def draw(lo: float, hi: float) -> np.ndarray:
        return rng.uniform(lo, hi, (n_j, n_draw))[wrap]

    bx = x_lo + a * (ii + 0.5 * (jj % 2))
    by = y_lo + row_h * jj
    ang = draw(0.0, 2 * math.pi)
    rad = LATTICE_JITTER * a * np.sqrt(draw(0.0, 1.0))
    bx = bx + rad * np.cos(ang)
    by = by + rad * np.sin(ang)
    br = 0.5 * (diameter_m + spread_m * draw(-1.0, 1.0))
    bz = br.copy()  # resting on the plane
    _splat_max(out, grid, bx.ravel(), by.ravel(), bz.ravel(), br.ravel())
    if layers < 2:
        return out
    # upward hollows: (i, j), (i+1, j) and (i + j%2, j+1)
    j0, i0 = jj[:-1, :-1], ii[:-1, :-1]
    third = i0 + (j0 % 2)
    occupied = draw(0.0, 1.0)[:-1, :-1] < TOP_OCCUPANCY
    top_r = 0.5 * (diameter_m + spread_m * draw(-1.0, 1.0))[:-1, :-1]
    keep = (third < n_i) & occupied
    j0, i0, third, tr = j0[keep], i0[keep], third[keep], top_r[keep]

    def pts(j: np.ndarray, i: np.ndarray) -> np.ndarray:
        return np.stack([bx[j, i], by[j, i], bz[j, i]], axis=1)

    s = np.stack([tr + br[j0, i0], tr + br[j0, i0 + 1], tr + br[j0 + 1, third]], axis=1)
    centre = _rest_on_three(pts(j0, i0), pts(j0, i0 + 1), pts(j0 + 1, third), s)
    centre[:, 2] = np.maximum(centre[:, 2], tr)  # never below the plane
    _splat_max(out, grid, centre[:, 0], centre[:, 1], centre[:, 2], tr)
    return out


SHAPES = ("none", "step", "bump", "crater")


def shape_m(x: np.ndarray, y: np.ndarray, *, slope_deg: float = 0.0,
            ripple_wavelength_m: float = 0.02, ripple_amplitude_m: float = 0.0,
            feature: str = "none", feature_x_m: float = 0.1, feature_height_m: float = 0.0,
            feature_width_m: float = 0.02) -> np.ndarray:
    """Large-scale elevation (m) at (x, y) (broadcast): uniform slope (positive: uphill
    towards +x), ripples z = a sin(2 pi x / lambda) (crests along y), and one feature:

    - "step": +height for x > feature_x_m (a cliff across the bed; negative: a drop);
    - "bump": a cosine ridge across the bed, height at x = feature_x_m, full width width;
    - "crater": a paraboloid bowl of depth height and diameter width centred at
      (feature_x_m, 0), with a rim (the dug material) of equal volume out to 1.5 radii.
    """
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    z = x * math.tan(math.radians(slope_deg))
    if ripple_amplitude_m:
        z = z + ripple_amplitude_m * np.sin(2 * math.pi * x / ripple_wavelength_m)
    if feature == "step":
        z = z + np.where(x > feature_x_m, feature_height_m, 0.0)
    elif feature == "bump":
        s = np.abs(x - feature_x_m) / feature_width_m
        z = z + np.where(s < 0.5, feature_height_m * np.cos(math.pi * s) ** 2, 0.0)
    elif feature == "crater":
        r = np.hypot(x - feature_x_m, y) / (0.5 * feature_width_m)
        bowl = np.where(r < 1.0, -feature_height_m * (1.0 - r * r), 0.0)
        # rim: (1 - ((r - 1.25)/0.25)^2) on 1 < r < 1.5, scaled to the bowl's volume
        ring = np.where((r > 1.0) & (r < 1.5), 1.0 - ((r - 1.25) / 0.25) ** 2, 0.0)
        # bowl volume pi R^2 H / 2; ring integral 2 pi R^2 int (1 - ((r-1.25)/.25)^2) r dr
        ring_int = 2 * math.pi * (2.0 / 3.0 * 0.5) * 1.25  # int over r of profile * r
        z = z + bowl + ring * feature_height_m * (0.5 * math.pi) / ring_int
    elif feature != "none":
        raise ValueError(f"bed_feature={feature!r} is not one of {', '.join(map(repr, SHAPES))}")
    return z


def load_elevation_file(path: str | Path, *, height_m: float | None = None) -> np.ndarray:
    """A user's elevation (nrow, ncol): a .npy array of heights in m (row 0 at y_min,
    column 0 at x_min), or a greyscale image (PNG; white high) scaled so that white is
    ``height_m`` above black (image row 0 is the far edge y_max, as it is displayed)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"bed_file={str(path)!r} does not exist")
    if path.suffix.lower() == ".npy":
        arr = np.load(path, allow_pickle=False).astype(float)
        if height_m is not None:
            raise ValueError("bed_file_height_m is for images; a .npy file holds heights in m")
    elif path.suffix.lower() == ".png":
        import matplotlib.image

        img = np.asarray(matplotlib.image.imread(path), dtype=float)
        if img.ndim == 3:  # RGB(A): luminance of RGB
            img = img[..., :3] @ np.array([0.299, 0.587, 0.114])
        if height_m is None:
            raise ValueError("a PNG bed_file needs bed_file_height_m (the height of white, m)")
        arr = img[::-1] * height_m
    else:
        raise ValueError(f"bed_file={str(path)!r} must be a .npy array or a .png image")
    if arr.ndim != 2 or min(arr.shape) < 2 or not np.isfinite(arr).all():
        raise ValueError(f"bed_file={str(path)!r} must hold a finite 2D array of at least "
                         f"2 x 2, got shape {arr.shape}")
    return arr


def resample(arr: np.ndarray, extent: tuple[float, float, float, float], x: np.ndarray,
             y: np.ndarray) -> np.ndarray:
    """Bilinear samples of ``arr`` (rows along y) spanning ``extent`` = (x0, x1, y0, y1)
    at the grid x (ncol,) by y (nrow,); outside the extent the nearest edge value."""
    x0, x1, y0, y1 = extent
    nr, nc = arr.shape
    fc = np.clip((x - x0) / (x1 - x0) * (nc - 1), 0, nc - 1)
    fr = np.clip((y - y0) / (y1 - y0) * (nr - 1), 0, nr - 1)
    c = np.minimum(np.floor(fc).astype(int), nc - 2)
    r = np.minimum(np.floor(fr).astype(int), nr - 2)
    u, v = (fc - c)[None, :], (fr - r)[:, None]
    a00 = arr[np.ix_(r, c)]
    a10 = arr[np.ix_(r, c + 1)]
    a01 = arr[np.ix_(r + 1, c)]
    a11 = arr[np.ix_(r + 1, c + 1)]
    return (1 - v) * ((1 - u) * a00 + u * a10) + v * ((1 - u) * a01 + u * a11)


def generate_elevation(p, grid: Grid | None = None) -> tuple[Grid, np.ndarray]:
    """The heightfield bed of ``p`` (a :class:`~hopper_mj.params.HopperParams`):
    (grid, elevation (nrow, ncol) in m). Deterministic in ``p.bed_seed``.

    Grains of ``p.substrate`` (:func:`grain_elevation`) plus the large-scale shape and the
    user's ``bed_file`` (:func:`shape_elevation`), all sampled on the grid.
    """
    if grid is None:
        grid = bed_grid(p)
    return grid, grain_elevation(p, grid) + shape_elevation(p, grid)


def grain_elevation(p, grid: Grid) -> np.ndarray:
    """The grains of ``p.substrate`` on ``grid`` (m, on a level base plane z = 0): none on
    glass, a glued monolayer on solid-based substrates such as sandpaper, two layers on
    loose beds. Deterministic in ``p.bed_seed``."""
    sub = paper.substrate(p.substrate)
    seed = 0 if p.bed_seed is None else p.bed_seed  # simulate() sets it to the run's seed
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x6265_6421]))
    d = sub.grain_diameter_m
    layers = 1 if sub.solid_base else 2
    n_grains = layers * grid.length_m * grid.width_m / (d * d * 0.866) if d > 0 else 0
    per_cell = d / grid.cell_m if d > 0 else 0.0
    if n_grains > TILE_GRAINS and abs(per_cell - round(per_cell)) < 1e-9:
        # Too many grains to place in the time budget (sandpaper: ~6 M): make a tile
        # periodic in x (the random draws repeat every n lattice columns) and repeat it.
        n_per = int(math.ceil(TILE_LENGTH_M / d))
        cols = n_per * round(per_cell)
        tile = grain_surface(Grid(grid.x0_m, grid.y0_m, grid.cell_m, grid.nrow, cols + 1),
                             d, sub.grain_spread_m, rng, layers=layers, period_columns=n_per)
        elev = tile[:, np.arange(grid.ncol) % cols]
    else:
        elev = grain_surface(grid, d, sub.grain_spread_m, rng, layers=layers)
    return elev


def shape_elevation(p, grid: Grid) -> np.ndarray:
    """The large-scale shape of ``p``'s bed on ``grid`` (m): slope, ripples, feature
    (:func:`shape_m`) and the user's ``bed_file`` (resampled)."""
    x, y = grid.x_m, grid.y_m
    elev = np.zeros((grid.nrow, grid.ncol))
    elev += shape_m(x[None, :], y[:, None], slope_deg=p.bed_slope_deg,
                    ripple_wavelength_m=p.ripple_wavelength_m,
                    ripple_amplitude_m=p.ripple_amplitude_m, feature=p.bed_feature,
                    feature_x_m=p.feature_x_m, feature_height_m=p.feature_height_m,
                    feature_width_m=p.feature_width_m)
    if p.bed_file is not None:
        arr = load_elevation_file(p.bed_file, height_m=p.bed_file_height_m)
        lx, ly = p.bed_file_size_m if p.bed_file_size_m is not None \
            else (grid.length_m, grid.width_m)
        ext = (grid.x0_m, grid.x0_m + lx, -0.5 * ly, 0.5 * ly)
        elev += resample(arr, ext, x, y)
    return elev


def bed_grid(p) -> Grid:
    """The heightfield grid of ``p``: x from -p.bed_behind_m to bed_length_m - bed_behind_m,
    y over +-bed_width_m / 2, spacing p.resolved_bed_resolution_m."""
    return Grid.covering(-p.bed_behind_m, -0.5 * p.bed_width_m, p.bed_length_m,
                         p.bed_width_m, p.resolved_bed_resolution_m)


def upper_envelope_m(grid: Grid, elev: np.ndarray, window_m: tuple[float, float]
                     ) -> np.ndarray:
    """The bed's upper envelope over a window: at each vertex, the highest elevation (m)
    within the ``window_m`` = (x, y) rectangle centred on it (a whole odd number of cells
    per side, the nearest to the window; at the bed's edges the window is cut off).

    A flat base cell of that size resting on the grains rests on the highest grain top
    under it; a contact sphere at the cell's centre resting on this envelope sits there
    too, wherever in the cell that grain is (docs/heightfield.md, base_contact="envelope").
    """
    from scipy import ndimage

    kx = 2 * int(round(0.5 * window_m[0] / grid.cell_m)) + 1
    ky = 2 * int(round(0.5 * window_m[1] / grid.cell_m)) + 1
    return ndimage.maximum_filter(elev, size=(ky, kx), mode="nearest")


def sphere_support_m(grid: Grid, elev: np.ndarray, xy: np.ndarray, radius_m: float
                     ) -> np.ndarray:
    """Lowest bottom height (m, elevation units) of a sphere of ``radius_m`` centred above
    each point ``xy`` (n, 2) that clears every grid vertex of ``elev`` (an estimate of where
    a sphere rests; exact up to the triangles' interior, ~cell^2 / radius)."""
    h = grid.cell_m
    k = int(math.ceil(radius_m / h))
    out = np.full(len(xy), -np.inf)
    ic = np.rint((xy[:, 0] - grid.x0_m) / h).astype(int)
    ir = np.rint((xy[:, 1] - grid.y0_m) / h).astype(int)
    for di in range(-k, k + 1):
        for dj in range(-k, k + 1):
            r, c = np.clip(ir + di, 0, grid.nrow - 1), np.clip(ic + dj, 0, grid.ncol - 1)
            rho2 = (grid.x0_m + c * h - xy[:, 0]) ** 2 + (grid.y0_m + r * h - xy[:, 1]) ** 2
            ok = rho2 < radius_m**2
            lift = radius_m - np.sqrt(np.maximum(radius_m**2 - rho2, 0.0))
            out = np.where(ok, np.maximum(out, elev[r, c] - lift), out)
    return out


# --------------------------------------------------------------------------- scene
def add_bed(spec: mujoco.MjSpec, *, kind: str, substrate: str, mu: float,
            solref: tuple[float, float], height_m: float = 0.0,
            grid: Grid | None = None, elevation: np.ndarray | None = None,
            contact_elevation: np.ndarray | None = None) -> mujoco.MjsGeom:
    """Add the bed geom "bed" to ``spec``'s world body.

    ``kind="plane"``: a horizontal plane at ``height_m``. ``kind="heightfield"``: the hfield
    asset "bed_hfield" from ``grid`` and ``elevation`` (m; world z = elevation + height_m),
    normalised to [0, 1] as MuJoCo stores it (geom z at the lowest point, hfield z-size =
    the elevation range) over a solid base HFIELD_BASE_M deep. Friction (``mu``, condim 3)
    and ``solref`` are set on the bed as on the base, so the combination rules (max
    friction, mean solref) return exactly these values.

    ``contact_elevation`` (heightfield only; same grid): the surface the mechanism collides
    with instead (base_contact="envelope"), as a second, hidden hfield geom
    "bed_envelope"; "bed" then does not collide and stays the bed that is seen (the
    suction's gaps are measured to the surface :meth:`BedSurface.from_model` picks: the
    envelope where there is one).
    """
    sub = paper.substrate(substrate)
    material = spec.add_material(name="bed_" + sub.name, rgba=[*sub.color_rgb, 1.0])
    contact = dict(friction=[mu, 0.0, 0.0], condim=3, solref=list(solref))
    if kind == "plane":
        return spec.worldbody.add_geom(
            name=BED_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[BED_HALF_SIZE_M, BED_HALF_SIZE_M, 0.01], pos=[0.0, 0.0, height_m],
            material=material.name, **contact)
    if kind != "heightfield":
        raise ValueError(f"bed={kind!r} is not one of 'plane', 'heightfield'")
    if grid is None or elevation is None:
        raise ValueError("a heightfield bed needs its grid and elevation")

    def add(name: str, hfield: str, elev: np.ndarray, **kw) -> mujoco.MjsGeom:
        lo, hi = float(elev.min()), float(elev.max())
        span = hi - lo
        norm = (elev - lo) / span if span > 0 else np.zeros_like(elev)
        hf = spec.add_hfield(name=hfield, nrow=grid.nrow, ncol=grid.ncol,
                             size=[0.5 * grid.length_m, 0.5 * grid.width_m,
                                   span if span > 0 else FLAT_ELEVATION_M, HFIELD_BASE_M])
        hf.userdata = norm.astype(np.float32).ravel().tolist()
        cx, cy = grid.x0_m + 0.5 * grid.length_m, grid.y0_m + 0.5 * grid.width_m
        return spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_HFIELD,
                                       hfieldname=hfield, pos=[cx, cy, lo + height_m], **kw)

    if contact_elevation is None:
        return add(BED_GEOM, BED_HFIELD, elevation, material=material.name, **contact)
    if contact_elevation.shape != elevation.shape:
        raise ValueError(f"contact_elevation has shape {contact_elevation.shape}, the bed "
                         f"{elevation.shape}")
    bed = add(BED_GEOM, BED_HFIELD, elevation, material=material.name, contype=0,
              conaffinity=0)
    # hidden by MuJoCo's default visual options (groups 3-5), translucent if shown
    add(CONTACT_BED_GEOM, CONTACT_BED_HFIELD, contact_elevation, group=CONTACT_BED_GROUP,
        rgba=[0.3, 0.6, 0.9, 0.4], **contact)
    return bed
