"""One curved rail on discrete fasteners (`DiscreteTrack`): the model, its assembled matrices, receptance,
static stiffness and modes.

Model (paper Sec. 3.1.1 and 3.3)
--------------------------------
One rail is an Euler-Bernoulli beam of length L = n_bays * d_f (d_f the sleeper spacing) with hinged
(pinned) ends, and fasteners at x = j d_f, j = 1 .. n_bays - 1 (the two end supports are the hinges,
so every bay is one span between supports). Each fastener is a point spring-damper in the vertical,
lateral and roll (torsional) directions. The paper's track is the short-sleeper slab track whose
sleepers are embedded in a rigid slab: "the rail support stiffness and damping in the model are only
the stiffness and damping of the fastener" (Sec. 3.3), so the fasteners act on a fixed base and the
two rails of a track are uncoupled; one `DiscreteTrack` is therefore one rail (inner or outer: give that
rail's own radius). An optional second layer (`SecondLayerParams`: sleeper mass on slab pads) models
other track forms.

Degrees of freedom per node: lateral deflection u_y and its slope u_y', vertical deflection u_z and its
slope u_z' (rotational degrees of freedom are the slopes du/dx, not right-hand rotations), and the
torsion angle phi about the rail axis. Bending uses Hermite cubic elements; torsion uses quadratic
Lagrange elements (an extra mid-element phi) because the torsional wave is the shortest wave of the
rail at high frequency (0.30 m at 2.5 kHz against 0.58 m for lateral bending) and a fastener roll
spring puts a kink in phi that a C1 (Hermite) torsion field could not represent.

Curvature coupling (Eqs. 16-21), the reading chosen
---------------------------------------------------
The stiffness comes from the strain energy of the curved beam (Vlasov's curved-beam theory as used
e.g. by Yoo, J. Eng. Mech. Div. ASCE 108 (1982) 1351; rail axis in the horizontal plane, radius R):

    U = 1/2 int [ E I_v kappa_v^2 + G J tau^2 + E I_l (u_y''^2 - u_y'^2 / R^2) ] dx,
    kappa_v = u_z'' - phi / R    (vertical bending curvature change),
    tau     = phi' + u_z' / R    (rate of twist),

whose Euler-Lagrange equation for u_z is exactly the paper's Eq. (17),

    E I_y u_z'''' - (G I_d / R^2) u_z'' - (E I_y + G I_d) / R phi'' + ... = load,

and whose lateral part gives exactly Eq. (16), E I_z (u_y'''' + u_y'' / R^2). The torsion equation,
which the paper does not print, follows from the same energy:
-G J phi'' - (E I_v + G J)/R u_z'' + (E I_v / R^2) phi + rho I0 phi_tt + roll springs = torque.
The lateral (in-plane) and the vertical-torsional (out-of-plane) motions are uncoupled in this theory
and in the paper, so the model splits into two independent blocks (used to halve solve costs).

Not used: Eqs. (20)-(21). Eq. (20), phi = (1/R) du_z/dx, is dimensionally inconsistent (an angle equal
to a quantity in 1/m). Read from its derivation, Eqs. (18)-(19) (phi = d psi * theta with d psi = dx/R),
it is the rate of twist induced by the bending slope on a curved axis, dphi/dx = u_z'/R, i.e. the
u_z'/R part of tau above, which the energy already contains. Eq. (21) substitutes Eq. (20) into
Eq. (17) literally, which would give -(E I_y + G I_d)/R^2 u_z''' (still dimensionally wrong by 1/m);
the printed 1/R^3 is one more power of R, and a third derivative makes the stiffness operator
non-symmetric (an odd, imaginary term i (xi - kappa)^3 in Eq. 29), which no conservative beam has.
So Eq. (21) is taken as an error of the paper and the coupled Eq. (17) + torsion is solved instead.
Magnitudes: for CHN60 at R = 300 m, E I_l / R^2 = 12 N and (E I_v + G J)/R = 2.3e4 N m, against
k_y/d_f = 2.5e7 N/m^2, so curvature hardly changes the rail receptance at metro radii (60 m track,
paper fasteners, 10-2000 Hz: median change 1e-5 at R = 200 m; at most 1.6 %, and only at the
undamped pinned-pinned peak). Where a vertical and a torsional mode nearly coincide, the weak
coupling still mixes them (12 "coupled" modes below 2.5 kHz at R = 300 m).

Not modelled: warping torsion (the paper neglects it), rotary inertia and shear deformation of the
bending (Euler-Bernoulli), the height offsets between shear centre, fastener and contact point (which
would couple lateral bending and torsion also on straight track; the paper's model has no such term).

Where the parts live
--------------------
The mesh, the element-size rule, the shape functions and the element matrices are in
`track_models.rail_mesh`; the eigensolver and the `ModeSet` result in `track_models.rail_modes`; the
reduced modal model for the time loop in `track_models.modal` (`ModalRail.from_track(track, f_max)`).
The fastener defaults are those of `track_models.params.DEFAULT_TRACK` (the support parameter set).
`elements_per_bay` defaults to the mesh rule at max_frequency (2.5 kHz when not given); asking for
responses or modes above the frequency the mesh resolves raises ValueError.

Solvers
-------
Receptance: one banded LU solve (LAPACK gbsv via scipy.linalg.solve_banded) of
(K_rail (1 + i eta) + K_support + i w C - w^2 M) u = F per frequency on the independent block that
the force direction belongs to; the dof numbering follows x, so the bandwidth is 5 (vertical-torsional)
or 3 (lateral) and a 2000-frequency sweep of the 60 m track takes about 2 s.
Modes: shift-invert `eigsh` per independent block in inertia-checked spectrum slices
(`track_models.rail_modes`); about 3 s for the 733 modes of the 60 m track below 2.5 kHz.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import quantities as q
from track_models.params import DEFAULT_TRACK, UNITS, TrackParams
from track_models.rail_mesh import (
    DEFAULT_MAX_FREQUENCY,
    DIRECTIONS,
    TrackMesh,
    build_mesh,
    element_matrices,
    elements_per_bay_for,
    resolved_frequency,
)
from track_models.rail_modes import MODE_KINDS, ModeSet, eigenpairs_below, mode_set_from_eigenpairs
from track_models.sections import CHN60, RailSection

__all__ = ["DiscreteTrack", "SecondLayerParams", "BlockMatrices"]

logger = logging.getLogger(__name__)


# ----------------------------------------------------------------------------------------------------
# Parameters
# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SecondLayerParams:
    """Optional second support layer: a sleeper mass under each fastener on a slab (or ballast) pad.

    The fastener then connects the rail to the sleeper and the pad connects the sleeper to the rigid
    base. Sleeper roll is not modelled: the fastener roll spring acts between rail and base.

    Parameters
    ----------
    sleeper_mass : float  Mass moving with one rail seat (half a sleeper / one short sleeper) [kg], > 0.
    kz : float  Vertical pad stiffness under the sleeper [N/m], >= 0.
    cz : float  Vertical pad damping [N s/m], >= 0.
    ky : float  Lateral pad stiffness [N/m], >= 0.
    cy : float  Lateral pad damping [N s/m], >= 0.
    """

    sleeper_mass: float
    kz: float
    cz: float
    ky: float
    cy: float

    def __post_init__(self) -> None:
        q.positive("second_layer.sleeper_mass", self.sleeper_mass, "kg")
        _check_springs(self, "second_layer.")


def _check_springs(params, prefix: str = "") -> None:
    """kz, cz, ky, cy of `params` >= 0 (a free rail, kz = 0, is allowed here, unlike in TrackParams)."""
    for name in ("kz", "cz", "ky", "cy"):
        q.nonnegative(prefix + name, getattr(params, name), UNITS[name])


@dataclass(frozen=True)
class BlockMatrices:
    """The matrices of one independent block of a `DiscreteTrack` (lateral | vertical-torsional).

    dofs : ndarray (n,) int  Free global dofs of the block, ascending (block-local index i is dofs[i]).
    sparse : dict[str, scipy.sparse.csc_matrix]  "K_rail", "K_support", "C", "M" on those dofs.
    banded : dict[str, ndarray]  The same in LAPACK general band storage, `bandwidth` off-diagonals.
    bandwidth : int  Number of sub- (= super-) diagonals of the block [-].
    """

    dofs: np.ndarray
    sparse: dict
    banded: dict
    bandwidth: int


# ----------------------------------------------------------------------------------------------------
# The track
# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DiscreteTrack:
    """One rail on discrete fasteners, finite length with hinged ends (module docstring for the model).

    Parameters
    ----------
    section : RailSection  Rail section (default CHN60).
    sleeper_spacing : float  Fastener spacing d_f [m], > 0.
    n_bays : int  Number of spans between supports (>= 2); the rail is n_bays * d_f long.
    kz, cz : float  Vertical fastener stiffness [N/m] and damping [N s/m], >= 0.
    ky, cy : float  Lateral fastener stiffness [N/m] and damping [N s/m], >= 0.
    k_roll, c_roll : float or None  Roll stiffness [N m/rad] and damping [N m s/rad] of a fastener;
        None -> kz b^2 / 12 and cz b^2 / 12 with b the rail foot width (a uniform pad under a rigid
        foot), 75 kN m/rad for CHN60 at kz = 40 MN/m; the values used are `roll_stiffness`,
        `roll_damping`.
    radius : float  Radius of this rail's axis R [m], > 0; math.inf (default) for straight track.
    loss_factor : float  Rail material loss factor eta [-] (E* = E (1 + i eta), Eqs. 22-23), >= 0.
    elements_per_bay : int or None  Beam elements per bay; None -> `elements_per_bay_for(max_frequency)`
        (the value used is `n_elements_per_bay`).
    second_layer : SecondLayerParams or None  Sleeper mass and pad; None = the paper's single layer.
    max_frequency : float or None  Highest frequency the mesh must resolve [Hz]; None -> 2500 Hz when
        elements_per_bay is None, else not checked at construction.

    The support defaults are `track_models.params.DEFAULT_TRACK`; `DiscreteTrack.from_track(params, ...)`
    builds the rail of a `TrackParams`.

    Raises
    ------
    ValueError  Non-positive spacing or radius, negative stiffness, damping or loss factor, n_bays < 2,
        NaN anywhere, too few elements for max_frequency; the message names the value
        (quantities.ParameterError for the scalar checks).
    """

    section: RailSection = CHN60
    sleeper_spacing: float = DEFAULT_TRACK.sleeper_spacing
    n_bays: int = 100
    kz: float = DEFAULT_TRACK.kz
    cz: float = DEFAULT_TRACK.cz
    ky: float = DEFAULT_TRACK.ky
    cy: float = DEFAULT_TRACK.cy
    k_roll: float | None = None
    c_roll: float | None = None
    radius: float = DEFAULT_TRACK.radius
    loss_factor: float = DEFAULT_TRACK.loss_factor
    elements_per_bay: int | None = None
    second_layer: SecondLayerParams | None = None
    max_frequency: float | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.section, RailSection):
            raise ValueError(f"section must be a RailSection, got {self.section!r}")
        q.positive("sleeper_spacing", self.sleeper_spacing, UNITS["sleeper_spacing"])
        q.integer("n_bays", self.n_bays, minimum=2)
        _check_springs(self)
        # None stays None (resolved by the properties below), so dataclasses.replace(track, kz=...)
        # re-derives the roll stiffness and the mesh instead of keeping stale derived values.
        if self.k_roll is not None:
            q.nonnegative("k_roll", self.k_roll, "N m/rad")
        if self.c_roll is not None:
            q.nonnegative("c_roll", self.c_roll, "N m s/rad")
        q.positive("radius", self.radius, UNITS["radius"], allow_inf=True)
        q.nonnegative("loss_factor", self.loss_factor)
        if self.second_layer is not None and not isinstance(self.second_layer, SecondLayerParams):
            raise ValueError(f"second_layer must be SecondLayerParams or None, got {self.second_layer!r}")
        if self.max_frequency is not None:
            q.positive("max_frequency", self.max_frequency, "Hz")
        n_el = self.elements_per_bay
        if n_el is not None:
            q.integer("elements_per_bay", n_el, minimum=1)
            if self.max_frequency is not None and self.resolved_frequency < self.max_frequency:
                needed = elements_per_bay_for(
                    self.section, float(self.sleeper_spacing), float(self.max_frequency)
                )
                raise ValueError(
                    f"elements_per_bay={n_el} resolves the rail waves only up to "
                    f"{self.resolved_frequency:.0f} Hz < max_frequency={self.max_frequency!r} Hz; "
                    f"use elements_per_bay >= {needed}"
                )

    @classmethod
    def from_track(cls, track: TrackParams, **options) -> DiscreteTrack:
        """The rail on the support `track` (spacing, fasteners, radius, loss factor of a `TrackParams`).

        options : section, n_bays, k_roll, c_roll, elements_per_bay, second_layer, max_frequency.
        """
        return cls(sleeper_spacing=track.sleeper_spacing, kz=track.kz, cz=track.cz, ky=track.ky,
                   cy=track.cy, radius=track.radius, loss_factor=track.loss_factor, **options)

    @property
    def roll_stiffness(self) -> float:
        """Fastener roll stiffness used [N m/rad]: k_roll, or kz b^2 / 12 (b the rail foot width)."""
        if self.k_roll is not None:
            return float(self.k_roll)
        return self.kz * self.section.foot_width**2 / 12.0  # uniform pad under a rigid foot

    @property
    def roll_damping(self) -> float:
        """Fastener roll damping used [N m s/rad]: c_roll, or cz b^2 / 12."""
        if self.c_roll is not None:
            return float(self.c_roll)
        return self.cz * self.section.foot_width**2 / 12.0

    @property
    def n_elements_per_bay(self) -> int:
        """Elements per bay used: elements_per_bay, or the mesh rule at max_frequency (default 2.5 kHz)."""
        if self.elements_per_bay is not None:
            return int(self.elements_per_bay)
        f_mesh = DEFAULT_MAX_FREQUENCY if self.max_frequency is None else float(self.max_frequency)
        return elements_per_bay_for(self.section, float(self.sleeper_spacing), f_mesh)

    # -- geometry and matrices ------------------------------------------------------------------------
    @property
    def length(self) -> float:
        """Rail length L = n_bays * d_f [m]."""
        return self.sleeper_spacing * self.n_bays

    @property
    def resolved_frequency(self) -> float:
        """Highest frequency [Hz] the mesh resolves by the element-size rule (`track_models.rail_mesh`)."""
        return resolved_frequency(self.section, self.sleeper_spacing / self.n_elements_per_bay)

    def midspan_position(self, bay: int | None = None) -> float:
        """Position of mid-span of a bay [m] (default: the bay just after the middle of the rail)."""
        bay = self.n_bays // 2 if bay is None else bay
        if not 0 <= bay < self.n_bays:
            raise ValueError(f"bay must be in 0..{self.n_bays - 1}, got {bay!r}")
        return (bay + 0.5) * self.sleeper_spacing

    def sleeper_position(self, index: int | None = None) -> float:
        """Position of a fastener [m] (default: the one nearest the middle of the rail)."""
        index = self.n_bays // 2 if index is None else index
        if not 1 <= index < self.n_bays:
            raise ValueError(f"index must be in 1..{self.n_bays - 1}, got {index!r}")
        return index * self.sleeper_spacing

    @cached_property
    def mesh(self) -> TrackMesh:
        """Mesh and dof numbering."""
        return build_mesh(
            float(self.sleeper_spacing),
            int(self.n_bays),
            self.n_elements_per_bay,
            self.second_layer is not None,
        )

    @cached_property
    def matrices(self) -> dict[str, sp.csr_matrix]:
        """Global sparse matrices (all dofs, constraints not applied).

        Keys: "K_rail" (beam stiffness, takes the loss factor), "K_support" (fasteners and second layer),
        "C" (viscous dampers), "M" (consistent mass plus sleeper masses).
        """
        mesh = self.mesh
        k_e, m_e = element_matrices(self.section, mesh.element_length, float(self.radius))
        dofs = mesh.element_dofs
        rows = np.repeat(dofs, 11, axis=1).ravel()
        cols = np.tile(dofs, (1, 11)).ravel()
        n = mesh.n_dofs
        n_el = mesh.n_elements
        k_rail = sp.coo_matrix((np.tile(k_e.ravel(), n_el), (rows, cols)), shape=(n, n)).tocsr()
        m_rail = sp.coo_matrix((np.tile(m_e.ravel(), n_el), (rows, cols)), shape=(n, n)).tocsr()
        fast = mesh.node_dofs[mesh.fastener_nodes]
        uy, uz, phi = fast[:, 0], fast[:, 2], fast[:, 4]
        ks, cs, ms = _Triplets(n), _Triplets(n), _Triplets(n)
        ks.ground(phi, self.roll_stiffness)
        cs.ground(phi, self.roll_damping)
        layer = self.second_layer
        if layer is None:
            ks.ground(uy, self.ky)
            ks.ground(uz, self.kz)
            cs.ground(uy, self.cy)
            cs.ground(uz, self.cz)
        else:
            sy, sz = mesh.sleeper_dofs[:, 0], mesh.sleeper_dofs[:, 1]
            ks.link(uy, sy, self.ky)
            ks.link(uz, sz, self.kz)
            cs.link(uy, sy, self.cy)
            cs.link(uz, sz, self.cz)
            ks.ground(sy, layer.ky)
            ks.ground(sz, layer.kz)
            cs.ground(sy, layer.cy)
            cs.ground(sz, layer.cz)
            ms.ground(sy, layer.sleeper_mass)
            ms.ground(sz, layer.sleeper_mass)
        return {
            "K_rail": k_rail,
            "K_support": ks.matrix(),
            "C": cs.matrix(),
            "M": (m_rail + ms.matrix()).tocsr(),
        }

    def block_dofs(self, direction: str) -> np.ndarray:
        """Free global dofs of the independent block that a direction belongs to.

        "lateral": the in-plane block (u_y, u_y', sleeper y); "vertical" and "torsional": the
        out-of-plane block (u_z, u_z', phi, sleeper z), coupled through 1/R.
        """
        q.choice("direction", direction, DIRECTIONS)
        mesh = self.mesh
        if direction == "lateral":
            dofs = mesh.field_dofs("lateral")
        else:
            dofs = np.union1d(mesh.field_dofs("vertical"), mesh.field_dofs("torsional"))
        return np.intersect1d(dofs, mesh.free_dofs)

    def block_matrices(self, direction: str) -> BlockMatrices:
        """The matrices of the independent block a direction belongs to (`block_dofs`), cached."""
        key = ("lateral" if direction == "lateral" else "vertical", "block")
        if key not in self._cache:
            dofs = self.block_dofs(direction)
            sub = {name: mat[dofs][:, dofs].tocsc() for name, mat in self.matrices.items()}
            for mat in sub.values():
                mat.eliminate_zeros()  # e.g. the exact-zero 1/R couplings of straight track
            pattern = abs(sub["K_rail"]) + abs(sub["K_support"]) + abs(sub["C"]) + abs(sub["M"])
            coo = pattern.tocoo()
            bandwidth = int(np.max(np.abs(coo.row - coo.col))) if coo.nnz else 0
            banded = {name: _to_banded(mat, bandwidth) for name, mat in sub.items()}
            self._cache[key] = BlockMatrices(dofs=dofs, sparse=sub, banded=banded, bandwidth=bandwidth)
        return self._cache[key]

    # -- frequency response ---------------------------------------------------------------------------
    def _check_frequencies(self, freqs) -> np.ndarray:
        f = np.atleast_1d(q.array("freqs", freqs, "Hz", minimum=0.0))
        if f.ndim != 1 or f.size == 0:
            raise ValueError(f"freqs must be a non-empty 1-D array of frequencies [Hz], got shape {f.shape}")
        if f.max() > self.resolved_frequency * (1 + 1e-9):
            raise ValueError(
                f"frequency {f.max():.1f} Hz exceeds the {self.resolved_frequency:.0f} Hz the mesh "
                f"resolves with elements_per_bay={self.n_elements_per_bay}; build the track with "
                f"max_frequency={f.max():.0f} or more elements_per_bay"
            )
        return f

    def _single_position(self, x) -> float:
        """One force position [m] on the rail; an array is refused rather than silently truncated."""
        if np.ndim(x) != 0:
            raise ValueError(
                f"x must be a single position [m], got an array of shape {np.shape(x)}; "
                f"use response_x for responses at several positions"
            )
        return float(self.mesh.check_positions(x, "x")[0])

    def _load_vector(self, block: BlockMatrices, x: float, direction: str) -> np.ndarray:
        """Consistent load of a unit point force at x, in block-local numbering."""
        dofs, weights = self.mesh.interpolation([x], direction)
        local = np.searchsorted(block.dofs, dofs[0])
        if not np.array_equal(block.dofs[local], dofs[0]):
            raise RuntimeError("point dofs outside the solved block")  # cannot happen for valid directions
        load = np.zeros(len(block.dofs))
        np.add.at(load, local, weights[0])
        return load

    def _readout(
        self, block: BlockMatrices, positions: np.ndarray, direction: str
    ) -> tuple[np.ndarray, np.ndarray]:
        dofs, weights = self.mesh.interpolation(positions, direction)
        local = np.searchsorted(block.dofs, dofs)
        return local, weights

    def receptance(self, freqs, x: float, direction: str = "vertical", response_x=None) -> np.ndarray:
        """Receptance of the rail by harmonic FE response, (K + i w C - w^2 M) u = F at each frequency.

        The rail stiffness carries the loss factor, K = K_rail (1 + i eta) + K_support (Eqs. 22-23);
        fastener dampers are viscous. A unit force at x in `direction` is applied through the
        element shape functions; each frequency is one banded LU solve (LAPACK gbsv on the
        bandwidth-ordered sparse block).

        Parameters
        ----------
        freqs : array_like  Frequencies [Hz], 0 <= f <= resolved_frequency.
        x : float  Force position along the rail [m], 0 <= x <= L.
        direction : str  "vertical" (force and response u_z), "lateral" (u_y) or "torsional" (torque,
            twist, [rad/(N m)]).
        response_x : array_like or None  Response positions [m]; None -> the point receptance at x.

        Returns
        -------
        ndarray complex  (n_freqs,) point receptance [m/N], or (n_freqs, n_response) transfer receptances.
        """
        f = self._check_frequencies(freqs)
        x_force = self._single_position(x)
        block = self.block_matrices(direction)
        load = self._load_vector(block, x_force, direction)
        resp = (
            np.array([x_force]) if response_x is None else self.mesh.check_positions(response_x, "response_x")
        )
        local, weights = self._readout(block, resp, direction)
        b = block.banded
        bw = block.bandwidth
        stiffness = b["K_rail"] * (1.0 + 1j * float(self.loss_factor)) + b["K_support"]
        out = np.empty((len(f), len(resp)), dtype=complex)
        load_c = load.astype(complex)
        for i, fi in enumerate(f):
            w = 2.0 * math.pi * fi
            a = stiffness + (1j * w) * b["C"] - (w * w) * b["M"]
            u = scipy.linalg.solve_banded((bw, bw), a, load_c, overwrite_ab=True, check_finite=False)
            out[i] = np.sum(weights * u[local], axis=1)
        return out[:, 0] if response_x is None else out

    def point_stiffness(self, x: float, direction: str = "vertical") -> float:
        """Static point stiffness F/u at x [N/m] (undamped static solve; [N m/rad] for torsional)."""
        x_force = self._single_position(x)
        block = self.block_matrices(direction)
        s = block.sparse
        load = self._load_vector(block, x_force, direction)
        u = spla.spsolve((s["K_rail"] + s["K_support"]).tocsc(), load)
        local, weights = self._readout(block, np.array([x_force]), direction)
        return float(1.0 / np.sum(weights * u[local]))

    # -- modes ------------------------------------------------------------------------------------------
    def _check_f_max(self, f_max) -> float:
        f = q.positive("f_max", f_max, "Hz")
        if f > self.resolved_frequency * (1 + 1e-9):
            raise ValueError(
                f"f_max={f:g} Hz exceeds the {self.resolved_frequency:.0f} Hz the mesh resolves with "
                f"elements_per_bay={self.n_elements_per_bay}; build the track with max_frequency="
                f"{f:.0f} or more elements_per_bay"
            )
        return f

    def modes(self, f_max: float) -> ModeSet:
        """Undamped modes with frequency <= f_max (shift-invert `eigsh` on K, M per independent block).

        Parameters
        ----------
        f_max : float  Highest natural frequency [Hz], <= resolved_frequency.

        Returns
        -------
        ModeSet  Frequencies, mass-normalised shapes, kinds, orders, energy fractions (sorted ascending).
        """
        f = self._check_f_max(f_max)
        key = ("modes", f)
        if key in self._cache:
            return self._cache[key]
        lam_max = (2.0 * math.pi * f) ** 2
        mesh = self.mesh
        all_vals, all_vecs = [], []
        for direction in ("lateral", "vertical"):
            block = self.block_matrices(direction)
            s = block.sparse
            vals, vecs = eigenpairs_below((s["K_rail"] + s["K_support"]).tocsc(), s["M"], lam_max)
            full = np.zeros((mesh.n_dofs, len(vals)))
            full[block.dofs] = vecs
            all_vals.append(vals)
            all_vecs.append(full)
        result = mode_set_from_eigenpairs(
            np.concatenate(all_vals), np.concatenate(all_vecs, axis=1), self.matrices["M"], mesh
        )
        self._cache[key] = result
        logger.info(
            "DiscreteTrack: %d modes below %.0f Hz (%d vertical, %d lateral, %d torsional, %d coupled)",
            len(result),
            f,
            result.count("vertical"),
            result.count("lateral"),
            result.count("torsional"),
            result.count("coupled"),
        )
        return result

    def natural_frequencies(self, f_max: float, kind: str | None = None) -> np.ndarray:
        """Natural frequencies [Hz] up to f_max, ascending (see `modes`).

        Parameters
        ----------
        f_max : float  Highest frequency [Hz].
        kind : str or None  Only modes of this kind ("vertical", "lateral", "torsional", "coupled");
            None = all.
        """
        mode_set = self.modes(f_max)
        if kind is None:
            return mode_set.frequencies.copy()
        q.choice("kind", kind, MODE_KINDS)
        return mode_set.frequencies[[k == kind for k in mode_set.kinds]]


class _Triplets:
    """Small helper collecting point springs / masses as COO triplets."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []

    def ground(self, dofs: np.ndarray, value: float) -> None:
        if value:
            self.rows.append(dofs)
            self.cols.append(dofs)
            self.vals.append(np.full(len(dofs), float(value)))

    def link(self, a: np.ndarray, b: np.ndarray, value: float) -> None:
        if value:
            v = np.full(len(a), float(value))
            self.rows += [a, b, a, b]
            self.cols += [a, b, b, a]
            self.vals += [v, v, -v, -v]

    def matrix(self) -> sp.csr_matrix:
        if not self.rows:
            return sp.csr_matrix((self.n, self.n))
        return sp.coo_matrix(
            (np.concatenate(self.vals), (np.concatenate(self.rows), np.concatenate(self.cols))),
            shape=(self.n, self.n),
        ).tocsr()


def _to_banded(mat: sp.spmatrix, bandwidth: int) -> np.ndarray:
    """LAPACK general band storage ab[u + i - j, j] = a[i, j] with u = l = bandwidth."""
    coo = mat.tocoo()
    ab = np.zeros((2 * bandwidth + 1, mat.shape[1]))
    np.add.at(ab, (bandwidth + coo.row - coo.col, coo.col), coo.data)
    return ab
