"""Undamped modes of the FE rail: the `ModeSet` result type, the spectrum-slicing eigensolver and the
classification of modes (vertical, lateral, torsional or coupled; order in half-waves).

Solver: shift-invert `scipy.sparse.linalg.eigsh` on the undamped (K, M) of each independent block of a
`track_models.discrete.DiscreteTrack`, in spectrum slices whose completeness is checked by Sylvester
inertia counts (unpivoted sparse LDL^T), so no mode below f_max can be missed silently; about 3 s for
the 733 modes of the 60 m track below 2.5 kHz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from track_models.rail_mesh import DIRECTIONS, TrackMesh

__all__ = ["ModeSet", "MODE_KINDS", "eigenpairs_below", "mode_set_from_eigenpairs"]

MODE_KINDS = DIRECTIONS + ("coupled",)
# Kinetic-energy fraction above which a mode is called purely vertical / lateral / torsional.
_PURE_MODE_FRACTION = 0.9


@dataclass(frozen=True)
class ModeSet:
    """Undamped modes of a `DiscreteTrack` below a frequency (a named result type).

    Parameters
    ----------
    frequencies : ndarray (n,)  Natural frequencies [Hz], ascending.
    shapes : ndarray (n_dofs, n)  Mass-normalised mode shapes (phi^T M phi = 1 [kg^-1/2 units]) in the
        global numbering of `mesh`, zero at constrained dofs; the largest entry of each is positive.
    kinds : tuple[str]  "vertical", "lateral", "torsional" (kinetic-energy fraction >= 0.9) or "coupled".
    orders : ndarray (n,) int  Number of half-waves along the whole rail of the dominant field (sign
        changes of its nodal deflection + 1, ignoring nodes below 1 % of the maximum).
    energy_fractions : ndarray (n, 3)  Kinetic-energy fractions (lateral, vertical, torsional).
    mesh : TrackMesh  Mesh and numbering the shapes refer to.
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    kinds: tuple[str, ...]
    orders: np.ndarray
    energy_fractions: np.ndarray
    mesh: TrackMesh = field(repr=False)

    def __len__(self) -> int:
        return len(self.frequencies)

    @property
    def angular_frequencies(self) -> np.ndarray:
        """Natural angular frequencies [rad/s]."""
        return 2.0 * math.pi * self.frequencies

    def shapes_at(self, positions, direction: str = "vertical") -> np.ndarray:
        """Mode shapes evaluated at positions (Hermite / quadratic interpolation inside elements).

        Returns
        -------
        ndarray (n_positions, n_modes)  Deflection [m per unit modal coordinate] (rad for torsional).
        """
        dofs, weights = self.mesh.interpolation(positions, direction)
        return np.einsum("pk,pkm->pm", weights, self.shapes[dofs])

    def count(self, kind: str) -> int:
        """Number of modes of a kind ("vertical", "lateral", "torsional", "coupled")."""
        return sum(k == kind for k in self.kinds)


def _inertia_count(K: sp.spmatrix, M: sp.spmatrix, shift: float) -> int:
    """Number of eigenvalues lambda < shift of K q = lambda M q (Sylvester's law of inertia).

    LU of K - shift M without pivoting in the natural (banded) order equals L D L^T, so the number of
    negative pivots is the number of eigenvalues below the shift.
    """
    a = (K - shift * M).tocsc()
    lu = spla.splu(a, permc_spec="NATURAL", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    n = a.shape[0]
    if not (np.array_equal(lu.perm_r, np.arange(n)) and np.array_equal(lu.perm_c, np.arange(n))):
        raise RuntimeError("inertia count needs an unpivoted factorisation; SuperLU pivoted")
    return int(np.count_nonzero(lu.U.diagonal() < 0.0))


def eigenpairs_below(
    K: sp.spmatrix, M: sp.spmatrix, lam_max: float, window: int = 100
) -> tuple[np.ndarray, np.ndarray]:
    """All eigenpairs of K q = lambda M q with lambda <= lam_max (K, M symmetric, K positive definite).

    Spectrum slicing: each window is one shift-invert `eigsh` call around a shift sigma chosen (by
    inertia counts) so that the interval [lo, 2 sigma - lo) holds about 0.7 * window eigenvalues;
    the `window` eigenvalues nearest sigma then contain all of them. Each window's count is checked
    against the inertia count, so a missed or duplicated mode raises instead of passing silently.
    """
    n = K.shape[0]
    n_target = _inertia_count(K, M, lam_max * (1 + 1e-12))
    if n_target == 0:
        return np.zeros(0), np.zeros((n, 0))
    if n <= 600 or n_target > 0.5 * n:
        vals, vecs = scipy.linalg.eigh(K.toarray(), M.toarray(), subset_by_index=(0, n_target - 1))
        return vals, vecs
    values, vectors = [], []
    lo, n_lo = -math.inf, 0
    k = min(window, n - 2)
    want = max(1, int(0.7 * k))
    while n_lo < n_target:
        if n_lo == 0:
            # lowest window: the k eigenvalues nearest 0 are the k lowest.
            sigma, hi = 0.0, None
        else:
            # bisection on sigma for N(2 sigma - lo) - N(lo) ~ want
            a, b = lo, lo
            step = max(lo, 1.0)
            while _inertia_count(K, M, 2 * (b + step) - lo) - n_lo < want and 2 * b - lo < 4 * lam_max:
                b += step
                step *= 2
            b += step
            for _ in range(30):
                mid = 0.5 * (a + b)
                c = _inertia_count(K, M, 2 * mid - lo) - n_lo
                if c > want:
                    b = mid
                elif c < 0.5 * want:
                    a = mid
                else:
                    a = b = mid
                    break
            sigma = 0.5 * (a + b)
            hi = 2 * sigma - lo
        # a fixed start vector: ARPACK's default is random, which made two runs of the same flexible
        # scenario differ by ~1e-9 relative in the modes (and ~1e-13 m in the logged motion)
        vals, vecs = spla.eigsh(K, k=k, M=M, sigma=sigma, which="LM", v0=np.ones(K.shape[0]))
        order = np.argsort(vals)
        vals, vecs = vals[order], vecs[:, order]
        radius = np.max(np.abs(vals - sigma))
        if hi is None:
            hi = sigma + radius
        if hi > sigma + radius:
            raise RuntimeError(f"spectrum slice around {sigma:.6g} did not reach its upper edge")
        # Every eigenvalue in (sigma - radius, sigma + radius) has been found, so the found values
        # around hi are its true neighbours: move the slice edge to their midpoint, away from any
        # eigenvalue, where the inertia count is unambiguous.
        below = vals[(vals < hi) & (vals >= lo)]
        above = vals[vals >= hi]
        if above.size and below.size:
            hi = 0.5 * (below.max() + above.min())
        elif above.size:
            hi = 0.5 * (max(lo, sigma - radius) + above.min()) if math.isfinite(lo) else 0.5 * above.min()
        own = (vals >= lo) & (vals < hi)
        n_hi = _inertia_count(K, M, hi)
        if int(np.count_nonzero(own)) != n_hi - n_lo:
            raise RuntimeError(
                f"spectrum slice [{lo:.6g}, {hi:.6g}) found {int(np.count_nonzero(own))} "
                f"eigenvalues, inertia count says {n_hi - n_lo}"
            )
        values.append(vals[own])
        vectors.append(vecs[:, own])
        lo, n_lo = hi, n_hi
    vals = np.concatenate(values)
    vecs = np.concatenate(vectors, axis=1)
    keep = np.argsort(vals)[:n_target]
    return vals[keep], vecs[:, keep]


def _half_waves(values: np.ndarray) -> int:
    """Number of half-waves of a nodal deflection sequence (sign changes + 1, small values ignored)."""
    peak = np.max(np.abs(values))
    if peak == 0.0:
        return 0
    significant = values[np.abs(values) > 0.01 * peak]
    return int(np.count_nonzero(np.diff(np.sign(significant)) != 0)) + 1


def mode_set_from_eigenpairs(
    values: np.ndarray, vectors: np.ndarray, mass: sp.spmatrix, mesh: TrackMesh
) -> ModeSet:
    """The `ModeSet` of eigenpairs K q = lambda M q in the global numbering of `mesh`.

    Sorted ascending, mass-normalised with `mass` (phi^T M phi = 1), signed so that the largest entry
    of each shape is positive, and classified by kinetic-energy fractions and half-wave counts.
    """
    order = np.argsort(values)
    vals, vecs = values[order], vectors[:, order]
    m = mass
    modal_mass = np.einsum("im,im->m", vecs, m @ vecs)
    vecs = vecs / np.sqrt(modal_mass)
    sign = np.sign(vecs[np.argmax(np.abs(vecs), axis=0), np.arange(vecs.shape[1])])
    vecs = vecs * np.where(sign == 0, 1.0, sign)
    fractions = np.empty((len(vals), 3))
    for j, direction in enumerate(DIRECTIONS):
        d = mesh.field_dofs(direction)
        m_d = m[d][:, d]
        fractions[:, j] = np.einsum("im,im->m", vecs[d], m_d @ vecs[d])
    fractions /= fractions.sum(axis=1, keepdims=True)
    kinds, orders = [], []
    node_field = {"lateral": 0, "vertical": 2, "torsional": 4}
    for i in range(len(vals)):
        dominant = int(np.argmax(fractions[i]))
        kinds.append(DIRECTIONS[dominant] if fractions[i, dominant] >= _PURE_MODE_FRACTION else "coupled")
        orders.append(_half_waves(vecs[mesh.node_dofs[:, node_field[DIRECTIONS[dominant]]], i]))
    return ModeSet(
        frequencies=np.sqrt(np.maximum(vals, 0.0)) / (2.0 * math.pi),
        shapes=vecs,
        kinds=tuple(kinds),
        orders=np.array(orders, dtype=int),
        energy_fractions=fractions,
        mesh=mesh,
    )
