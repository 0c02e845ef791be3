"""Attach wheel-rail contact forces to Exudyn wheelsets so that they are evaluated inside the residual.

Why inside the residual (DESIGN Sec. 7): a Hertz spring of ~1e9 N/m held constant over a step (a
pre-step, explicit coupling) adds negative damping of about omega_c dt / 2 and diverges within tenths of
a second.  Here every wheelset gets one ``LoadForceVector`` and one ``LoadTorqueVector`` whose
``loadVectorUserFunction`` returns the contact force and torque of the CURRENT Newton iterate: the
loads read the iterate through numpy views of Exudyn's current ODE2 coordinates and velocities and a
cache keyed on that state makes the (compiled) contact kernel run once per residual evaluation,
however many loads ask.  The contact is not in the Jacobian (``computeLoadsJacobian = 0``): with
dt = 7e-5 s, k_Hertz ~ 1e9 N/m and a 1.5 t wheelset, k dt^2 / m ~ 0.004, and the creep "dampers"
(c ~ 1e6 N s/m at 50 km/h) give c dt / m ~ 0.05, so modified Newton with the mass-dominated Jacobian
converges in ~2 iterations (measured: ``bench/vehicle.py``).  An ``ObjectGenericODE2`` with the
contact in a force user function was measured too: the same iterations, ~2x the cost per step, and
with the contact's numerical Jacobian frozen from an earlier state the iterations *increased*.

The views: ``GetODE2Coordinates(copy=False)`` returns a numpy view on Exudyn's current state vector.
Its memory stays put during a solve (checked every step in the pre-step hook, which re-acquires it:
``refresh_views``), so a load function costs one compiled state comparison plus the return.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from contact.kernels import NODE_ROTATION_VECTOR, NODE_RXYZ
from contact.model import ContactModel, WheelsetLayout

logger = logging.getLogger(__name__)

__all__ = ["ContactAdapter", "StateViews", "layout_from_handles", "node_kind"]


def node_kind(mbs, node: int) -> int:
    """Kernel node code of an Exudyn rigid-body node (Rxyz or rotation vector / Lie group)."""
    node_type = mbs.GetNode(node)["nodeType"]
    name = str(node_type)
    if "RigidBodyRxyz" in name:
        return NODE_RXYZ
    if "RotVecLG" in name or "RigidBodyRotVec" in name:
        return NODE_ROTATION_VECTOR
    raise ValueError(f"node {node} is a {name}: the contact adapter supports NodeRigidBodyRxyz and "
                     f"NodeRigidBodyRotVecLG wheelset nodes only")


def layout_from_handles(mbs, handles) -> WheelsetLayout:
    """``WheelsetLayout`` of wheelsets in an ASSEMBLED system.

    handles : sequence of objects with ``node`` [-], ``axle_local`` [-] (body-frame axle towards the left
        wheel) and ``wheel_radius`` [m] (``vehicle_models.wheelset.WheelsetHandle`` or an equivalent).
    """
    index = np.array([mbs.systemData.GetNodeLTGODE2(h.node) for h in handles], dtype=np.int64)
    kind = np.array([node_kind(mbs, h.node) for h in handles], dtype=np.int64)
    axle = np.array([h.axle_local for h in handles], dtype=float)
    radius = np.array([h.wheel_radius for h in handles], dtype=float)
    return WheelsetLayout(index=index, kind=kind, axle_local=axle, wheel_radius=radius)


@dataclass
class StateViews:
    """Numpy views of an Exudyn system's current ODE2 state (``ContactAdapter.views``).

    q, qd : ndarray  Current coordinates and velocities, views on Exudyn's memory (not copies) [m, rad, ...].
    qref : ndarray  Reference coordinates (a copy; they do not change during a run).
    """

    q: np.ndarray
    qd: np.ndarray
    qref: np.ndarray


class ContactAdapter:
    """The Exudyn side of the wheel-rail contact: loads on the wheelset markers.

    Parameters
    ----------
    mbs : exudyn.MainSystem  The (not yet assembled) system.
    markers : sequence of int  One rigid-body marker per wheelset at its centre (the node position),
        in the order of the ContactModel's wheelsets.
    model_factory : callable  ``model_factory(layout) -> ContactModel``, called by ``bind`` after
        ``mbs.Assemble()`` when the coordinate layout is known.
    handles : sequence  Wheelset handles (node, axle_local, wheel_radius) for ``layout_from_handles``.

    Use: ``adapter = ContactAdapter(mbs, markers, factory, handles)`` before ``mbs.Assemble()``, then
    ``adapter.bind()`` after it; call ``adapter.refresh_views()`` and ``adapter.model.new_step()`` at
    the start of every step (``cosim.timeloop`` does this in its pre-step function).
    """

    def __init__(self, mbs, markers, model_factory, handles):
        import exudyn.itemInterface as eii

        markers = [int(m) for m in markers]
        if len(markers) != len(handles) or not markers:
            raise ValueError(f"need one marker per wheelset handle, got {len(markers)} markers and "
                             f"{len(handles)} handles")
        self.mbs = mbs
        self.markers = markers
        self.handles = list(handles)
        self._factory = model_factory
        self.model: ContactModel | None = None
        self._views: StateViews | None = None
        self.loads: list[tuple[int, int]] = []
        for i, marker in enumerate(markers):
            force = mbs.AddLoad(eii.LoadForceVector(
                markerNumber=marker, bodyFixed=False,
                loadVectorUserFunction=self._load_function(i, slice(0, 3)),
                visualization=eii.VLoadForceVector(show=False)))
            torque = mbs.AddLoad(eii.LoadTorqueVector(
                markerNumber=marker, bodyFixed=False,
                loadVectorUserFunction=self._load_function(i, slice(3, 6)),
                visualization=eii.VLoadTorqueVector(show=False)))
            self.loads.append((int(force), int(torque)))

    # -- set-up after Assemble -------------------------------------------------------------------
    def bind(self) -> ContactModel:
        """Create the ContactModel from the assembled layout and take the state views."""
        if not self.mbs.systemIsConsistent:
            raise RuntimeError("ContactAdapter.bind: call mbs.Assemble() first")
        layout = layout_from_handles(self.mbs, self.handles)
        model = self._factory(layout)
        if not isinstance(model, ContactModel):
            raise ValueError(f"model_factory must return a contact.model.ContactModel, "
                             f"got {type(model).__name__}")
        if model.layout.n_wheelsets != len(self.markers):
            raise ValueError("model_factory returned a model for a different number of wheelsets")
        self.model = model
        self.refresh_views()
        return model

    def refresh_views(self) -> None:
        """(Re)acquire numpy views of the current coordinates (cheap; once per step)."""
        import exudyn as exu

        sd = self.mbs.systemData
        q = sd.GetODE2Coordinates(exu.ConfigurationType.Current, False)
        qd = sd.GetODE2Coordinates_t(exu.ConfigurationType.Current, False)
        views = self._views
        if views is None or views.q.shape != q.shape:
            qref = np.array(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Reference))
            self._views = StateViews(q, qd, qref)
        else:
            views.q = q
            views.qd = qd

    @property
    def views(self) -> StateViews | None:
        """The views of the current state (q, qd, qref) the loads read (None before ``bind``).

        ``refresh_views`` re-acquires them: read them after it (e.g. in the pre-step function) rather than
        keeping them.
        """
        return self._views

    def evaluate_current(self, force: bool = False) -> None:
        """Evaluate the contact at the current state (for logging after a step; cached)."""
        v = self._views
        if force:
            self.model.evaluate(v.q, v.qd, v.qref)
        else:
            self.model.evaluate_if_changed(v.q, v.qd, v.qref)

    # -- load user functions ---------------------------------------------------------------------
    def _load_function(self, i: int, components: slice):
        """Load user function of wheelset i: ``generalized[i, components]`` at the current iterate
        (0:3 the force, 3:6 the torque)."""
        def load(mbs, t, load_vector):
            v = self._views
            self.model.evaluate_if_changed(v.q, v.qd, v.qref)
            return self.model.generalized[i, components]

        return load

    def check_finite(self) -> bool:
        """True if the current state and the contact forces are finite."""
        v = self._views
        return bool(np.all(np.isfinite(v.q)) and np.all(np.isfinite(v.qd))
                    and np.all(np.isfinite(self.model.generalized)))
