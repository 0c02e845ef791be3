"""Track models: rail sections, the support parameter set, the curved, discretely supported
Euler-Bernoulli rail, its modes and receptances (FE harmonic, the paper's periodic
generalised-wavenumber method, closed-form check) and the flexible rails of the time loop."""

from track_models import sections
from track_models.discrete import DiscreteTrack, SecondLayerParams
from track_models.params import DEFAULT_TRACK, TrackParams
from track_models.rail_modes import ModeSet

__all__ = ["DiscreteTrack", "ModeSet", "SecondLayerParams", "TrackParams", "DEFAULT_TRACK", "sections"]
