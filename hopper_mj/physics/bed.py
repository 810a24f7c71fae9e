"""The bed under the hopper: its elevation (grains plus a large-scale shape or a user's
file) and how it is built into a scene.

A heightfield bed (:func:`bed_layers`) is the grains of the substrate
(:mod:`hopper_mj.physics.grains`) on a level base plus a large-scale shape (slope, ripples,
step, bump, crater) or a user's elevation file; with ``base_contact="envelope"`` the base
collides with the grains' upper envelope over one base cell (:func:`contact_elevation`).
:func:`add_bed` adds the bed to an MjSpec. docs/heightfield.md says how and why.
"""

from __future__ import annotations

import contextlib
import math
import weakref
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from scipy import ndimage

from hopper_core import paper
from hopper_mj.physics.grains import TILE_GRAINS, TILE_LENGTH_M, Grid, grain_surface
from hopper_mj.physics.params import BED_MAX_SAMPLES, HopperParams
from hopper_mj.physics.surface import (
    BED_GEOM,
    BED_HFIELD,
    CONTACT_BED_GEOM,
    CONTACT_BED_GROUP,
    CONTACT_BED_HFIELD,
    SHAPE_GEOM,
    SHAPE_HFIELD,
)

BED_HALF_SIZE_M = 2.0  # the plane's visual half-extent; a plane is infinite for contact
HFIELD_BASE_M = 5.0e-3  # depth of MuJoCo's solid box below the lowest elevation
FLAT_ELEVATION_M = 1.0e-6  # hfield z-size when the elevation is flat (MuJoCo needs > 0)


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


BED_FILE_MAX_SAMPLES = BED_MAX_SAMPLES  # a bed file's size limit: the bed grid's
BED_FILE_MAX_HEIGHT_M = 1.0  # |height| in a .npy bed file (a PNG's white is <= 0.5 m)


def load_elevation_file(path: str | Path, *, height_m: float | None = None) -> np.ndarray:
    """A user's elevation (nrow, ncol): a .npy array of heights in m (row 0 at y_min,
    column 0 at x_min), or a greyscale image (PNG; white high) scaled so that white is
    ``height_m`` above black (image row 0 is the far edge y_max, as it is displayed).

    ValueError naming the file for anything else: not a file, another format, a dtype that
    is not real numbers, not 2D of at least 2 x 2, more than BED_FILE_MAX_SAMPLES samples
    (checked from the header, before the data is read), non-finite heights, or heights
    beyond BED_FILE_MAX_HEIGHT_M."""
    name = f"bed_file={str(path)!r}"
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{name} {'is not a file' if path.exists() else 'does not exist'}")
    if path.suffix.lower() == ".npy":
        if height_m is not None:
            raise ValueError("bed_file_height_m is for images; a .npy file holds heights in m")
        arr = _read_npy(path, name)
    elif path.suffix.lower() == ".png":
        if height_m is None:
            raise ValueError("a PNG bed_file needs bed_file_height_m (the height of white, m)")
        arr = _read_png(path, name)[::-1] * height_m
    else:
        raise ValueError(f"{name} must be a .npy array or a .png image")
    if arr.ndim != 2 or min(arr.shape) < 2:
        raise ValueError(f"{name} must hold a 2D array of at least 2 x 2, got shape "
                         f"{arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} holds {np.count_nonzero(~np.isfinite(arr))} non-finite "
                         "heights (NaN or inf)")
    if np.abs(arr).max() > BED_FILE_MAX_HEIGHT_M:
        raise ValueError(f"{name} has heights up to {np.abs(arr).max():.3g} m; valid: within "
                         f"+-{BED_FILE_MAX_HEIGHT_M:g} m")
    return arr


def _read_npy(path: Path, name: str) -> np.ndarray:
    """The heights of a .npy file as float, its header checked before the data is read."""
    fmt = np.lib.format
    readers = {(1, 0): fmt.read_array_header_1_0, (2, 0): fmt.read_array_header_2_0}

    def unreadable(exc: Exception) -> ValueError:
        return ValueError(f"{name} is not a readable .npy file: {exc}")

    try:
        with path.open("rb") as f:
            version = fmt.read_magic(f)
            header = readers[version](f) if version in readers else None
    except (OSError, EOFError, ValueError) as exc:
        raise unreadable(exc) from None
    if header is None:
        raise ValueError(f"{name} is a .npy of format version {version}; valid: 1.0 or 2.0")
    shape, _, dtype = header
    if dtype.kind not in "iuf" or dtype.fields is not None or dtype.shape != ():
        raise ValueError(f"{name} holds dtype {dtype}; valid: real numbers (heights in m)")
    if len(shape) != 2 or math.prod(shape) > BED_FILE_MAX_SAMPLES:
        raise ValueError(f"{name} holds an array of shape {shape}; valid: 2D, of at most "
                         f"{BED_FILE_MAX_SAMPLES:.3g} samples")
    try:
        return np.load(path, allow_pickle=False).astype(float)
    except (OSError, EOFError, ValueError) as exc:
        raise unreadable(exc) from None


def _read_png(path: Path, name: str) -> np.ndarray:
    """The luminance (0-1) of a PNG file, its size checked before the pixels are read."""
    import matplotlib.image
    from PIL import Image

    try:
        with Image.open(path) as im:
            fmt, size = im.format, im.size
        if fmt == "PNG" and size[0] * size[1] <= BED_FILE_MAX_SAMPLES:
            img = np.asarray(matplotlib.image.imread(path), dtype=float)
    except (OSError, SyntaxError, ValueError, Image.DecompressionBombError) as exc:
        raise ValueError(f"{name} is not a readable PNG image: {exc}") from None
    if fmt != "PNG":
        raise ValueError(f"{name} is a {fmt} image; valid: a PNG")
    if size[0] * size[1] > BED_FILE_MAX_SAMPLES:
        raise ValueError(f"{name} is {size[0]} x {size[1]} pixels; valid: at most "
                         f"{BED_FILE_MAX_SAMPLES:.3g}")
    if img.ndim == 3:  # RGB(A): luminance of RGB; grey + alpha: the grey
        img = img[..., :3] @ np.array([0.299, 0.587, 0.114]) if img.shape[2] >= 3 else img[..., 0]
    return img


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


def generate_elevation(p: HopperParams, grid: Grid | None = None) -> tuple[Grid, np.ndarray]:
    """The heightfield bed of ``p`` (a :class:`~hopper_mj.physics.params.HopperParams`):
    (grid, elevation (nrow, ncol) in m). Deterministic in ``p.bed_seed``.

    Grains of ``p.substrate`` (:func:`grain_elevation`) plus the large-scale shape and the
    user's ``bed_file`` (:func:`shape_elevation`), all sampled on the grid.
    """
    if grid is None:
        grid = bed_grid(p)
    return grid, grain_elevation(p, grid) + shape_elevation(p, grid)


def grain_elevation(p: HopperParams, grid: Grid) -> np.ndarray:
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


def shape_elevation(p: HopperParams, grid: Grid) -> np.ndarray:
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


def bed_grid(p: HopperParams) -> Grid:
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




# --------------------------------------------------------------------------- layers
_BED_FIELDS = ("substrate", "bed_seed", "bed_length_m", "bed_width_m", "bed_behind_m",
               "bed_resolution_m", "bed_slope_deg", "ripple_wavelength_m",
               "ripple_amplitude_m", "bed_feature", "feature_x_m", "feature_height_m",
               "feature_width_m", "bed_file", "bed_file_size_m", "bed_file_height_m")
_bed_cache: dict[tuple[Any, ...], BedLayers] = {}


@dataclass(frozen=True)
class BedLayers:
    """A heightfield bed of ``p`` on its ``grid``: the ``grains`` (m, on a level base), the
    large-scale ``shape`` (slope, ripples, feature, user file) and their sum ``elevation``
    (what :func:`generate_elevation` returns). Read-only arrays."""

    grid: Grid
    grains: np.ndarray
    shape: np.ndarray
    elevation: np.ndarray
    # contact_elevation()'s envelopes of these grains, by base cell (a few kept)
    envelopes: dict[tuple[float, float], np.ndarray] = field(
        default_factory=dict, compare=False, repr=False)


def bed_layers(p: HopperParams) -> BedLayers:
    """The heightfield bed of ``p`` in its layers, cached for the last few bed parameter
    sets (a model is compiled several times while it is built, and replays rebuild it).
    A user's bed_file is re-read every time."""
    key = tuple(getattr(p, f) for f in _BED_FIELDS)
    if p.bed_file is None and key in _bed_cache:
        return _bed_cache[key]
    grid = bed_grid(p)
    grains, shape = grain_elevation(p, grid), shape_elevation(p, grid)
    layers = BedLayers(grid, grains, shape, grains + shape)
    for a in (layers.grains, layers.shape, layers.elevation):
        a.setflags(write=False)
    if p.bed_file is None:
        while len(_bed_cache) >= 2:
            _bed_cache.pop(next(iter(_bed_cache)))
        _bed_cache[key] = layers
    return layers


def contact_cell_m(p: HopperParams) -> tuple[float, float]:
    """(x, y) size of the base cell each contact sphere stands for (base_contact="envelope"):
    the base divided into contact_spheres x contact_spheres equal cells."""
    n = p.contact_spheres
    return p.platform_length_m / n, p.platform_width_m / n


def contact_elevation(p: HopperParams, layers: BedLayers) -> np.ndarray | None:
    """The surface the base collides with on a heightfield, or None for the bed itself:
    for base_contact="envelope" the grains' upper envelope over one base cell
    (:func:`upper_envelope_m`) plus the large-scale shape, so each sphere
    rests on the highest grain top in its cell and the flat base on the highest grains
    under it. The shape is added after the envelope: over a slope the envelope of the
    whole surface would lift a base parallel to the slope by tan(grade) x half a cell."""
    if p.resolved_base_contact != "envelope":
        return None
    cell = contact_cell_m(p)
    if cell not in layers.envelopes:  # kept with the (cached) layers: a sweep's points share it
        while len(layers.envelopes) >= 2:
            layers.envelopes.pop(next(iter(layers.envelopes)))
        touched = upper_envelope_m(layers.grid, layers.grains, cell) + layers.shape
        touched.setflags(write=False)
        layers.envelopes[cell] = touched
    return layers.envelopes[cell]


SHAPE_RESOLUTION_M = 0.5e-3  # grid of the shape layer: it only carries the bed's normal
SHAPE_GROUP = 5  # hidden by MuJoCo's default visual options


def shape_layer(p: HopperParams) -> tuple[Grid, np.ndarray] | None:
    """(grid, elevation m) of the bed's large-scale shape (:func:`shape_elevation`) on a grid
    of SHAPE_RESOLUTION_M (or the bed's, if coarser), or None for a level bed: the surface
    whose normal the suction acts along (hopper_mj.physics.aero)."""
    cell = max(SHAPE_RESOLUTION_M, p.resolved_bed_resolution_m)
    grid = Grid.covering(-p.bed_behind_m, -0.5 * p.bed_width_m, p.bed_length_m,
                         p.bed_width_m, cell)
    elev = shape_elevation(p, grid)
    return None if np.ptp(elev) == 0 else (grid, elev)


# --------------------------------------------------------------------------- scene
HFIELD_FILE_SUFFIX = ".hfield.bin"  # the in-memory hfield files (MuJoCo's custom format)


def hfield_blob(data: np.ndarray) -> bytes:
    """MuJoCo's custom binary hfield file of ``data`` (nrow, ncol; normalised to [0, 1], row 0
    at y_min): int32 nrow, int32 ncol, float32 data. Immutable bytes, so that one file can be
    shared by the specs of a sweep (:func:`hfield_file`) and mounted in an MjVfs as it is."""
    buf = np.empty(2 + data.size, dtype=np.float32)
    buf[:2].view(np.int32)[:] = data.shape
    buf[2:].reshape(data.shape)[...] = data  # the float32 rounding of the array
    return buf.tobytes()


def attach_hfield_file(spec: mujoco.MjSpec, hfield: mujoco.MjsHField, blob: bytes) -> None:
    """Make ``blob`` (:func:`hfield_blob`) the in-memory file of ``hfield`` in
    ``spec.assets``, which the compiler reads from memory; ``nrow``/``ncol`` come from the
    file."""
    name = hfield.name + HFIELD_FILE_SUFFIX
    hfield.file = name
    hfield.nrow = hfield.ncol = 0
    spec.assets = {**spec.assets, name: blob}


def set_hfield_data(spec: mujoco.MjSpec, hfield: mujoco.MjsHField, data: np.ndarray) -> None:
    """Give ``hfield`` the elevations ``data`` (nrow, ncol; normalised to [0, 1], row 0 at
    y_min) as an in-memory hfield file (:func:`attach_hfield_file`): the array's bytes,
    where ``hfield.userdata`` takes a Python sequence element by element (0.2 s per 4.6 M
    samples; the same float32 in the model, tested bit for bit). :func:`embed_hfield_data`
    turns it back into userdata for MJCF text."""
    attach_hfield_file(spec, hfield, hfield_blob(data))


@dataclass(frozen=True)
class HFieldFile:
    """An elevation as MuJoCo stores it: its lowest point ``lo_m`` and range ``span_m`` (m;
    0 if flat) and ``blob``, the hfield file of the elevation normalised to [0, 1]."""

    lo_m: float
    span_m: float
    blob: bytes


def make_hfield_file(elev: np.ndarray) -> HFieldFile:
    """The :class:`HFieldFile` of ``elev`` (m)."""
    lo, hi = float(elev.min()), float(elev.max())
    span = hi - lo
    norm = (elev - lo) / span if span > 0 else np.zeros_like(elev)
    return HFieldFile(lo, span, hfield_blob(norm))


_hfield_files: dict[int, HFieldFile] = {}  # by id of a read-only elevation, while it lives


def hfield_file(elev: np.ndarray) -> HFieldFile:
    """:func:`make_hfield_file` of ``elev`` (m), kept while ``elev`` lives if it is read-only
    and owns its data (the cached bed layers' elevation and envelope, which never change: a
    sweep's builds share the files and, through :func:`compile_spec`, MuJoCo's copy)."""
    key = id(elev)
    if key not in _hfield_files:
        made = make_hfield_file(elev)
        if elev.flags.writeable or elev.base is not None:
            return made
        _hfield_files[key] = made
        weakref.finalize(elev, _hfield_files.pop, key, None)
    return _hfield_files[key]


_kept_vfs: dict[tuple[tuple[str, int], ...], tuple[dict[str, bytes], mujoco.MjVfs]] = {}


def _mounted(files: dict[str, bytes]) -> mujoco.MjVfs:
    """An MjVfs holding (a copy of) each of ``files`` under its name."""
    vfs = mujoco.MjVfs()
    for name, blob in files.items():
        vfs[name] = blob
    return vfs


def compile_spec(spec: mujoco.MjSpec) -> mujoco.MjModel:
    """``spec.compile()``, bit for bit, with ``spec.assets`` (if all bytes) mounted in an MjVfs
    kept for the next compile of the same file objects. From ``spec.assets`` MuJoCo copies
    every file twice and hashes it byte by byte on each compile (0.2 s of 0.3 s for
    cornmeal's two 35 MB hfields); a kept VFS is copied and hashed once. Only the last
    set of files is kept (with MuJoCo's copy: 70 MB for cornmeal); the spec's assets are
    restored after the compile."""
    files = dict(spec.assets)
    if not files or not all(isinstance(b, bytes) for b in files.values()):
        return spec.compile()
    key = tuple(sorted((name, id(blob)) for name, blob in files.items()))
    entry = _kept_vfs.get(key)
    if entry is None:
        entry = files, _mounted(files)  # the files held: their ids stay theirs
        _kept_vfs.clear()
        _kept_vfs[key] = entry
    spec.assets.clear()  # MuJoCo takes a VFS or assets, not both
    try:
        return spec.compile(entry[1])
    finally:
        spec.assets.update(files)


@contextlib.contextmanager
def stand_in_hfields(spec: mujoco.MjSpec) -> Iterator[None]:
    """Compile ``spec`` in the block with 2 x 2 stand-ins for the elevations
    :func:`attach_hfield_file` gave it (restored after): for the builder's trial compiles,
    which read ids and settle the start in free space and need no bed surface; each
    full copy of a poppy bed's two hfields costs the compiler ~0.1 s."""
    assets = dict(spec.assets)  # a copy: the setter refills the spec's own dict
    stub = np.array([2, 2], dtype=np.int32).tobytes() + np.zeros(4, np.float32).tobytes()
    spec.assets = {k: stub if k.endswith(HFIELD_FILE_SUFFIX) else v for k, v in assets.items()}
    try:
        yield
    finally:
        spec.assets = assets


def hfield_data(spec: mujoco.MjSpec, hfield: mujoco.MjsHField) -> np.ndarray | None:
    """The (nrow, ncol) float32 elevations ``hfield`` carries in ``spec`` (its in-memory
    file from :func:`attach_hfield_file`, read-only, else its userdata), None if neither (a
    file on disk, or an hfield MuJoCo fills with zeros)."""
    blob = spec.assets.get(hfield.file) if hfield.file else None
    if blob is not None:
        nrow, ncol = (int(v) for v in np.frombuffer(blob, dtype=np.int32, count=2))
        return np.frombuffer(blob, dtype=np.float32, offset=8).reshape(nrow, ncol)
    if len(hfield.userdata) and hfield.nrow * hfield.ncol == len(hfield.userdata):
        return np.asarray(hfield.userdata, np.float32).reshape(hfield.nrow, hfield.ncol)
    return None


def embed_hfield_data(spec: mujoco.MjSpec) -> None:
    """Move the elevations of every hfield :func:`attach_hfield_file` gave an in-memory file
    into its ``userdata`` (for :meth:`mujoco.MjSpec.to_xml`: MJCF text that carries them)."""
    assets = dict(spec.assets)
    for hf in spec.hfields:
        blob = assets.pop(hf.file, None) if hf.file.endswith(HFIELD_FILE_SUFFIX) else None
        if blob is None:
            continue
        nrow, ncol = (int(v) for v in np.frombuffer(blob[:8], dtype=np.int32))
        hf.file = ""
        hf.nrow, hf.ncol = nrow, ncol
        hf.userdata = np.frombuffer(blob[8:], dtype=np.float32).tolist()
    spec.assets = assets


def add_bed(spec: mujoco.MjSpec, *, kind: str, substrate: str, mu: float,
            solref: tuple[float, float], height_m: float = 0.0,
            grid: Grid | None = None, elevation: np.ndarray | None = None,
            contact_elevation: np.ndarray | None = None,
            shape: tuple[Grid, np.ndarray] | None = None) -> mujoco.MjsGeom:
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
    envelope where there is one). ``shape`` (heightfield only): the (grid, elevation) of
    the bed's large-scale shape (:func:`shape_layer`) as a third hfield geom "bed_shape"
    that neither collides nor shows; the suction's normal is its normal.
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

    def add(name: str, hfield: str, grid: Grid, elev: np.ndarray, **kw: Any) -> mujoco.MjsGeom:
        f = hfield_file(elev)
        hf = spec.add_hfield(name=hfield, size=[0.5 * grid.length_m, 0.5 * grid.width_m,
                                                f.span_m if f.span_m > 0 else FLAT_ELEVATION_M,
                                                HFIELD_BASE_M])
        attach_hfield_file(spec, hf, f.blob)
        cx, cy = grid.x0_m + 0.5 * grid.length_m, grid.y0_m + 0.5 * grid.width_m
        return spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_HFIELD,
                                       hfieldname=hfield, pos=[cx, cy, f.lo_m + height_m], **kw)

    if shape is not None:
        add(SHAPE_GEOM, SHAPE_HFIELD, *shape, group=SHAPE_GROUP, contype=0, conaffinity=0,
            rgba=[0.9, 0.9, 0.3, 0.3])
    if contact_elevation is None:
        return add(BED_GEOM, BED_HFIELD, grid, elevation, material=material.name, **contact)
    if contact_elevation.shape != elevation.shape:
        raise ValueError(f"contact_elevation has shape {contact_elevation.shape}, the bed "
                         f"{elevation.shape}")
    bed = add(BED_GEOM, BED_HFIELD, grid, elevation, material=material.name, contype=0,
              conaffinity=0)
    # hidden by MuJoCo's default visual options (groups 3-5), translucent if shown
    add(CONTACT_BED_GEOM, CONTACT_BED_HFIELD, grid, contact_elevation, group=CONTACT_BED_GROUP,
        rgba=[0.3, 0.6, 0.9, 0.4], **contact)
    return bed
