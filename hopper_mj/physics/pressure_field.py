"""The suction as a pressure field under the base (the model's default on granular beds).

The local law (:mod:`hopper_mj.physics.aero`, Eq. z3 patch by patch) gives patch k of the
base the pressure p_k = v_k / (1 + s_k), in units of M omega alpha_z per area weight, for
its speed v_k into the bed and s_k = (g_k / h)^3 at its gap g_k: the bed's path
(conductance 1) and the squeeze film's (conductance s_k) in parallel, patch by patch. That
is exact for a uniform heave but lets no air flow from patch to patch. Here the two paths
are the fields they stand for, on the same n x n patches, for any motion and any gaps:

    (C_bed + C_film(s)) p = v.

- C_bed, the bed's path: Darcy flow in the incompressible half-space under the base (the
  paper's Sec. 3.1), with p = 0 on the open surface around it. The surface's inflow is
  (kappa / mu) (-Delta)^(1/2) p (the Dirichlet-to-Neumann map, symbol |q|), solved for the
  pressure under the base on ``fine`` x ``fine`` cells a patch of a periodic grid ``pad``
  bases wide (:func:`bed_resistance`). R_kj is the mean pressure on patch k when patch j
  alone draws unit inflow, and C_bed = r_0 R^-1 with r_0 the mean of R 1, so a uniform
  heave at contact gives the law's force exactly.
- C_film(s), the film's path: the Reynolds equation's flux balance -div(g^3 grad p) on the
  patches, with p = 0 beyond the base's edges. A face between neighbours conducts as the
  channel whose gap runs linearly between theirs (exact for a flat base, tilted or not, over
  a plane), an edge face half a cell to p = 0 (:func:`film_operator`). It is scaled by
  r_1 so that a uniform gap gives the law's s in heave (:func:`film_scale`).

With C_bed = 1 and C_film = diag(s) the field is the local law. Both operators are
symmetric positive definite, so the native law solves by Cholesky. On the 8 x 8 patches
the bed's tilt share (pitch torque for a unit pitch rate at contact, against the law's) is
0.541 (continuum 8/15, Dyda 2012 through tilt_film_trial.py). The film's is 0.378 (the
square's continuum 0.330). Method and trials: benchmarks/pressure_field_trial.py,
docs/pressure_field.md.
"""

from __future__ import annotations

import functools

import numpy as np

FINE = 4  # fine cells a patch side in the bed's solve (32 across the 8 x 8 patches)
PAD = 4  # the periodic grid is 4 bases wide (as benchmarks/bed_share_trial.PAD)


@functools.lru_cache(maxsize=8)
def bed_resistance(n: int, fine: int = FINE, pad: int = PAD) -> np.ndarray:
    """R (n^2, n^2): the mean pressure on each of the base's n x n patches for unit inflow
    through each patch alone (mu / kappa = 1, lengths in the base's side; patch k = i n + j,
    i along x, as hopper_mj.physics.aero.patch_grid orders them). Symmetric by
    construction: the map's kernel on the periodic grid, restricted to the base's cells,
    inverted directly."""
    cells = n * fine
    grid = cells * pad
    q = 2.0 * np.pi * np.fft.fftfreq(grid, d=1.0 / cells)
    kernel = np.fft.ifft2(np.sqrt(q[:, None] ** 2 + q[None, :] ** 2)).real
    i, j = np.divmod(np.arange(cells * cells), cells)  # fine cell (i along x, j along y)
    dtn = kernel[np.subtract.outer(i, i) % grid, np.subtract.outer(j, j) % grid]
    dtn = 0.5 * (dtn + dtn.T)  # the kernel is even; this removes the FFT's rounding
    patch = (i // fine) * n + (j // fine)
    member = np.zeros((cells * cells, n * n))
    member[np.arange(cells * cells), patch] = 1.0
    r = member.T @ np.linalg.solve(dtn, member) / (fine * fine)
    return 0.5 * (r + r.T)


@functools.lru_cache(maxsize=8)
def bed_conductance(n: int) -> np.ndarray:
    """C_bed = r_0 R^-1 on n x n patches (read-only; the module docstring)."""
    r = bed_resistance(n)
    c = float(r.sum(axis=1).mean()) * np.linalg.inv(r)
    c = 0.5 * (c + c.T)
    c.setflags(write=False)
    return c


@functools.lru_cache(maxsize=8)
def film_faces(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The n x n patches' neighbour pairs (a, b) and each patch's number of edge faces."""
    k = np.arange(n * n).reshape(n, n)
    a = np.concatenate([k[:-1, :].ravel(), k[:, :-1].ravel()])
    b = np.concatenate([k[1:, :].ravel(), k[:, 1:].ravel()])
    edges = np.zeros((n, n))
    edges[0, :] += 1
    edges[-1, :] += 1
    edges[:, 0] += 1
    edges[:, -1] += 1
    return a, b, edges.ravel()


def film_operator(gaps: np.ndarray, faces: tuple[np.ndarray, np.ndarray, np.ndarray]
                  ) -> np.ndarray:
    """-div(g^3 grad p) on the patches (unnormalised) for the patches' gaps ``gaps`` (any
    unit; the operator is in its cube). A face between neighbours a, b conducts as the
    channel whose gap runs linearly from g_a to g_b (the Reynolds flux of a tilted plate:
    1 / int_0^1 dxi / (g_a + (g_b - g_a) xi)^3 = 2 g_a^2 g_b^2 / (g_a + g_b); g^3 for equal
    gaps, 0 where either touches), an edge face half a cell of the patch's own gap to p = 0."""
    a, b, _ = faces
    ga, gb = gaps[a], gaps[b]
    total = ga + gb
    face = np.where(total > 0, 2.0 * (ga * ga) * (gb * gb) / np.where(total > 0, total, 1.0),
                    0.0)
    return assemble_film(face, gaps * gaps * gaps, faces)


def assemble_film(face: np.ndarray, cubes: np.ndarray,
                  faces: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
    """The flux balance of conductances ``face`` (one per neighbour pair of ``faces``) and,
    through each edge face, half a cell of the patch's own g^3 (``cubes``) to p = 0."""
    a, b, edges = faces
    n = cubes.size
    cells = np.concatenate([a * n + a, b * n + b, a * n + b, b * n + a])  # in this order
    op = np.bincount(cells, weights=np.concatenate([face, face, -face, -face]),
                     minlength=n * n).reshape(n, n)
    op.flat[:: n + 1] += 2.0 * edges * cubes
    return op


@functools.lru_cache(maxsize=8)
def film_scale(n: int) -> float:
    """r_1: the unit film's mean pressure for a uniform unit heave on n x n patches."""
    ones = np.ones(n * n)
    return float(np.linalg.solve(film_operator(ones, film_faces(n)), ones).mean())


def field_pressures(conductance: np.ndarray, r1: float, n: int, gaps_h: np.ndarray,
                    speed: np.ndarray) -> np.ndarray:
    """p on the n x n patches (units of the speeds; the local law's is v / (1 + s), s =
    (g / h)^3) for the bed's ``conductance``, the film's scale ``r1``, the patches' gaps in
    units of h ``gaps_h`` and their speeds into the bed ``speed``."""
    return np.linalg.solve(conductance + r1 * film_operator(gaps_h, film_faces(n)), speed)
