"""Finite-element mesh of one rail: the element-size rule, nodes and dof numbering (`TrackMesh`), the
Hermite / quadratic shape functions and the curved-beam element matrices of `track_models.discrete`.

The model these elements discretise (the Vlasov curved-beam energy, Eqs. 16-17, and the reading of
Eqs. 20-21) is described in the `track_models.discrete` docstring.

Element size rule
-----------------
`elements_per_bay_for` gives the smallest integer number of elements per bay for which the element
length h satisfies h <= lambda_b(f_max) / 6 for both bending waves and h <= lambda_t(f_max) / 4 for the
torsional wave (quadratic elements have two nodal intervals per element), with
lambda_b = 2 pi (EI / (m w^2))^(1/4) the free bending wavelength and lambda_t = 2 pi sqrt(G J / (rho I0)) / w
the torsional one. For the Hermite bending element 6 elements per wavelength give a frequency error
below 0.1 %, and 4 quadratic torsion elements per wavelength about 0.4 % (checked in
tests/unit/test_track_discrete.py). The count is rounded up to an even number so that mid-span is a
node. `resolved_frequency` inverts the rule: the highest frequency a given element length resolves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

import quantities as q
from track_models.sections import RailSection

__all__ = [
    "TrackMesh",
    "build_mesh",
    "element_matrices",
    "bending_wavelength",
    "torsional_wavelength",
    "elements_per_bay_for",
    "resolved_frequency",
    "DIRECTIONS",
    "DEFAULT_MAX_FREQUENCY",
]

#: Minimum Hermite elements per free bending wavelength at the highest frequency.
ELEMENTS_PER_BENDING_WAVELENGTH = 6
#: Minimum quadratic torsion elements per torsional wavelength at the highest frequency.
ELEMENTS_PER_TORSION_WAVELENGTH = 4
#: Frequency the default mesh resolves when no max_frequency is given [Hz] (the modal basis of the
#: time-domain model reaches 2.5 kHz, DESIGN Sec. 7).
DEFAULT_MAX_FREQUENCY = 2500.0

DIRECTIONS = ("lateral", "vertical", "torsional")

# 4-point Gauss-Legendre on [0, 1]: exact to polynomial degree 7; the highest integrand here is the
# Hermite mass N N^T (degree 6).
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)
_GAUSS_X = 0.5 * (_GAUSS_X + 1.0)
_GAUSS_W = 0.5 * _GAUSS_W


# ----------------------------------------------------------------------------------------------------
# Free wavelengths and the element-size rule
# ----------------------------------------------------------------------------------------------------
def bending_wavelength(frequency: float, bending_stiffness: float, mass_per_length: float) -> float:
    """Free Euler-Bernoulli bending wavelength lambda = 2 pi (EI / (m w^2))^(1/4).

    Parameters
    ----------
    frequency : float  Frequency [Hz], > 0.
    bending_stiffness : float  EI [N m^2].
    mass_per_length : float  m [kg/m].

    Returns
    -------
    float  Wavelength [m].
    """
    omega = 2.0 * math.pi * frequency
    return 2.0 * math.pi * (bending_stiffness / (mass_per_length * omega**2)) ** 0.25


def torsional_wavelength(frequency: float, torsional_stiffness: float, torsional_inertia: float) -> float:
    """St-Venant torsional wavelength lambda = 2 pi sqrt(G J / (rho I0)) / w.

    Parameters
    ----------
    frequency : float  Frequency [Hz], > 0.
    torsional_stiffness : float  G J [N m^2].
    torsional_inertia : float  rho I0 [kg m].

    Returns
    -------
    float  Wavelength [m].
    """
    return math.sqrt(torsional_stiffness / torsional_inertia) / frequency


def _shortest_wavelengths(section: RailSection, frequency: float) -> tuple[float, float]:
    """(shortest bending wavelength, torsional wavelength) [m] at frequency [Hz]."""
    lam_b = min(
        bending_wavelength(frequency, section.bending_stiffness_vertical, section.mass_per_length),
        bending_wavelength(frequency, section.bending_stiffness_lateral, section.mass_per_length),
    )
    lam_t = torsional_wavelength(frequency, section.torsional_stiffness, section.torsional_inertia)
    return lam_b, lam_t


def elements_per_bay_for(section: RailSection, sleeper_spacing: float, max_frequency: float) -> int:
    """Smallest number of elements per bay resolving every rail wave up to max_frequency.

    Rule (module docstring): h <= lambda_bending / 6 and h <= lambda_torsion / 4 at max_frequency.

    Parameters
    ----------
    section : RailSection  Rail section.
    sleeper_spacing : float  Bay length d_f [m].
    max_frequency : float  Highest frequency to resolve [Hz].

    Returns
    -------
    int  Elements per bay (>= 2, so that mid-span is a node).
    """
    lam_b, lam_t = _shortest_wavelengths(section, max_frequency)
    h_max = min(lam_b / ELEMENTS_PER_BENDING_WAVELENGTH, lam_t / ELEMENTS_PER_TORSION_WAVELENGTH)
    n = max(2, math.ceil(sleeper_spacing / h_max * (1.0 - 1e-12)))
    return n + (n % 2)  # even, so that mid-span between fasteners is a node


def resolved_frequency(section: RailSection, element_length: float) -> float:
    """Highest frequency [Hz] at which elements of length element_length [m] satisfy the mesh rule."""
    # Bending: h = lambda_b / 6 with lambda_b = 2 pi (EI / (m w^2))^(1/4)  ->  w = (2 pi / (6 h))^2 sqrt(EI/m)
    ei_min = min(section.bending_stiffness_vertical, section.bending_stiffness_lateral)
    k_b = 2.0 * math.pi / (ELEMENTS_PER_BENDING_WAVELENGTH * element_length)
    f_bending = k_b**2 * math.sqrt(ei_min / section.mass_per_length) / (2.0 * math.pi)
    # Torsion: h = lambda_t / 4 with lambda_t = c_t / f.
    c_t = math.sqrt(section.torsional_stiffness / section.torsional_inertia)
    f_torsion = c_t / (ELEMENTS_PER_TORSION_WAVELENGTH * element_length)
    return min(f_bending, f_torsion)


# ----------------------------------------------------------------------------------------------------
# Mesh
# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TrackMesh:
    """Node positions and degree-of-freedom numbering of a `DiscreteTrack` (a named result type).

    node_dofs[i] holds the global indices of (u_y, u_y', u_z, u_z', phi) at node i; mid_dofs[e] the
    mid-element phi of element e; sleeper_dofs[j] the (y, z) sleeper indices of fastener j (second
    layer only, else shape (n_fasteners, 0)). Global numbering follows x, so the matrices are banded.
    """

    sleeper_spacing: float
    n_bays: int
    elements_per_bay: int
    node_x: np.ndarray
    fastener_nodes: np.ndarray
    node_dofs: np.ndarray
    mid_dofs: np.ndarray
    sleeper_dofs: np.ndarray
    n_dofs: int
    fixed_dofs: np.ndarray

    @property
    def element_length(self) -> float:
        """Element length h [m]."""
        return self.sleeper_spacing / self.elements_per_bay

    @property
    def length(self) -> float:
        """Rail length L [m]."""
        return self.sleeper_spacing * self.n_bays

    @property
    def n_elements(self) -> int:
        """Number of beam elements."""
        return self.n_bays * self.elements_per_bay

    @cached_property
    def element_dofs(self) -> np.ndarray:
        """(n_elements, 11) global dofs of each element, local order
        (uy_i, sy_i, uz_i, sz_i, phi_i, phi_mid, uy_j, sy_j, uz_j, sz_j, phi_j)."""
        e = np.arange(self.n_elements)
        return np.column_stack([self.node_dofs[e], self.mid_dofs[e], self.node_dofs[e + 1]])

    @cached_property
    def free_dofs(self) -> np.ndarray:
        """Unconstrained global dofs (sorted)."""
        mask = np.ones(self.n_dofs, dtype=bool)
        mask[self.fixed_dofs] = False
        return np.flatnonzero(mask)

    def field_dofs(self, direction: str) -> np.ndarray:
        """Global dofs whose motion belongs to a direction (for energy fractions and blocks).

        "lateral": u_y, u_y' and sleeper y; "vertical": u_z, u_z' and sleeper z; "torsional": phi.
        """
        q.choice("direction", direction, DIRECTIONS)
        if direction == "lateral":
            parts = [self.node_dofs[:, 0:2].ravel(), self.sleeper_dofs[:, 0:1].ravel()]
        elif direction == "vertical":
            parts = [self.node_dofs[:, 2:4].ravel(), self.sleeper_dofs[:, 1:2].ravel()]
        else:
            parts = [self.node_dofs[:, 4], self.mid_dofs]
        return np.sort(np.concatenate(parts).astype(int))

    def check_positions(self, positions, name: str = "x") -> np.ndarray:
        """Positions as a float array; ValueError if any is NaN or outside [0, L]."""
        x = np.atleast_1d(q.array(name, positions, "m"))
        if x.ndim != 1:
            raise ValueError(f"{name} must be a scalar or a 1-D array of positions [m], got shape {x.shape}")
        bad = (x < 0.0) | (x > self.length * (1 + 1e-12))
        if np.any(bad):
            raise ValueError(f"{name} must lie on the rail, 0 <= x <= {self.length:g} m, got {x[bad][:3]}")
        return x

    def interpolation(self, positions, direction: str = "vertical") -> tuple[np.ndarray, np.ndarray]:
        """Global dofs and weights that evaluate a field at positions along the rail.

        Parameters
        ----------
        positions : array_like  Positions x [m], 0 <= x <= L.
        direction : str  "vertical" (u_z, Hermite), "lateral" (u_y, Hermite) or "torsional" (phi, quadratic).

        Returns
        -------
        (dofs, weights) : (n, k) int and float arrays with field(x_i) = sum_k weights[i, k] q[dofs[i, k]]
            (k = 4 for bending, 3 for torsion). The same weights give the consistent nodal load of a
            point force (or torque) at x (virtual work).
        """
        q.choice("direction", direction, DIRECTIONS)
        x = self.check_positions(positions)
        h = self.element_length
        element = np.minimum(np.floor(x / h).astype(int), self.n_elements - 1)
        xi = x / h - element
        dofs_e = self.element_dofs[element]
        if direction == "vertical":
            return dofs_e[:, [2, 3, 8, 9]], _hermite(xi, h)
        if direction == "lateral":
            return dofs_e[:, [0, 1, 6, 7]], _hermite(xi, h)
        return dofs_e[:, [4, 5, 10]], _quadratic(xi)


def _hermite(xi: np.ndarray, h: float) -> np.ndarray:
    """Hermite cubic shape functions (w_i, w_i', w_j, w_j') at local coordinate xi in [0, 1]."""
    xi = np.asarray(xi, dtype=float)
    return np.stack(
        [
            1 - 3 * xi**2 + 2 * xi**3,
            h * (xi - 2 * xi**2 + xi**3),
            3 * xi**2 - 2 * xi**3,
            h * (-(xi**2) + xi**3),
        ],
        axis=-1,
    )


def _hermite_dx(xi: np.ndarray, h: float) -> np.ndarray:
    """d/dx of the Hermite shape functions."""
    xi = np.asarray(xi, dtype=float)
    return np.stack(
        [(-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / h, -2 * xi + 3 * xi**2],
        axis=-1,
    )


def _hermite_dxx(xi: np.ndarray, h: float) -> np.ndarray:
    """d^2/dx^2 of the Hermite shape functions."""
    xi = np.asarray(xi, dtype=float)
    return np.stack(
        [(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (-2 + 6 * xi) / h], axis=-1
    )


def _quadratic(xi: np.ndarray) -> np.ndarray:
    """Quadratic Lagrange shape functions (phi_i, phi_mid, phi_j)."""
    xi = np.asarray(xi, dtype=float)
    return np.stack([(1 - xi) * (1 - 2 * xi), 4 * xi * (1 - xi), xi * (2 * xi - 1)], axis=-1)


def _quadratic_dx(xi: np.ndarray, h: float) -> np.ndarray:
    """d/dx of the quadratic Lagrange shape functions."""
    xi = np.asarray(xi, dtype=float)
    return np.stack([(-3 + 4 * xi) / h, (4 - 8 * xi) / h, (-1 + 4 * xi) / h], axis=-1)


_LAT = [0, 1, 6, 7]
_VER = [2, 3, 8, 9]
_TOR = [4, 5, 10]


def element_matrices(
    section: RailSection, element_length: float, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and mass matrices (11 x 11) of one curved rail element.

    Strain energy (`track_models.discrete` docstring; Eqs. 16-17):
    U_e = 1/2 int [E I_v (u_z'' - phi/R)^2 + G J (phi' + u_z'/R)^2 + E I_l (u_y''^2 - u_y'^2/R^2)] dx,
    kinetic energy T_e = 1/2 int [m (u_y_t^2 + u_z_t^2) + rho I0 phi_t^2] dx (consistent mass).

    Parameters
    ----------
    section : RailSection  Rail section.
    element_length : float  h [m].
    radius : float  Radius of the rail axis R [m]; math.inf for straight track.

    Returns
    -------
    (K_e, M_e) : 11 x 11 arrays in the local order of `TrackMesh.element_dofs`.
    """
    h = element_length
    curvature = 0.0 if math.isinf(radius) else 1.0 / radius
    ei_v = section.bending_stiffness_vertical
    ei_l = section.bending_stiffness_lateral
    gj = section.torsional_stiffness
    k_e = np.zeros((11, 11))
    m_e = np.zeros((11, 11))
    for xi, w in zip(_GAUSS_X, _GAUSS_W, strict=True):
        n_b, dn_b, ddn_b = _hermite(xi, h), _hermite_dx(xi, h), _hermite_dxx(xi, h)
        n_t, dn_t = _quadratic(xi), _quadratic_dx(xi, h)
        kappa_v = np.zeros(11)
        kappa_v[_VER] = ddn_b
        kappa_v[_TOR] = -curvature * n_t  # Vlasov: kappa_v = u_z'' - phi / R
        twist = np.zeros(11)
        twist[_TOR] = dn_t
        twist[_VER] += curvature * dn_b  # tau = phi' + u_z' / R  (cf. Eqs. 18-20)
        kappa_l = np.zeros(11)
        kappa_l[_LAT] = ddn_b
        slope_l = np.zeros(11)
        slope_l[_LAT] = dn_b
        k_e += (
            w
            * h
            * (
                ei_v * np.outer(kappa_v, kappa_v)
                + gj * np.outer(twist, twist)
                + ei_l * np.outer(kappa_l, kappa_l)
                - ei_l * curvature**2 * np.outer(slope_l, slope_l)
            )
        )  # Eq. (16): EI_z u_y''/R^2
        shape_y = np.zeros(11)
        shape_y[_LAT] = n_b
        shape_z = np.zeros(11)
        shape_z[_VER] = n_b
        shape_t = np.zeros(11)
        shape_t[_TOR] = n_t
        m_e += (
            w
            * h
            * (
                section.mass_per_length * (np.outer(shape_y, shape_y) + np.outer(shape_z, shape_z))
                + section.torsional_inertia * np.outer(shape_t, shape_t)
            )
        )
    return k_e, m_e


def build_mesh(sleeper_spacing: float, n_bays: int, elements_per_bay: int, second_layer: bool) -> TrackMesh:
    """Nodes, fastener nodes and banded dof numbering (see `TrackMesh`)."""
    n_el = n_bays * elements_per_bay
    n_nodes = n_el + 1
    node_x = np.arange(n_nodes) * (sleeper_spacing / elements_per_bay)
    fastener_nodes = np.arange(1, n_bays) * elements_per_bay
    is_fastener = np.zeros(n_nodes, dtype=bool)
    is_fastener[fastener_nodes] = True
    node_dofs = np.empty((n_nodes, 5), dtype=int)
    mid_dofs = np.empty(n_el, dtype=int)
    sleeper_dofs = np.empty((len(fastener_nodes), 2 if second_layer else 0), dtype=int)
    counter = 0
    j = 0
    for i in range(n_nodes):
        node_dofs[i] = np.arange(counter, counter + 5)
        counter += 5
        if second_layer and is_fastener[i]:
            sleeper_dofs[j] = (counter, counter + 1)
            counter += 2
            j += 1
        if i < n_el:
            mid_dofs[i] = counter
            counter += 1
    ends = node_dofs[[0, -1]]
    fixed = np.sort(ends[:, [0, 2, 4]].ravel())  # hinged ends: u_y = u_z = phi = 0 (fork support)
    return TrackMesh(sleeper_spacing=sleeper_spacing, n_bays=n_bays, elements_per_bay=elements_per_bay,
                     node_x=node_x, fastener_nodes=fastener_nodes, node_dofs=node_dofs, mid_dofs=mid_dofs,
                     sleeper_dofs=sleeper_dofs, n_dofs=counter, fixed_dofs=fixed)
