"""Wheel-rail contact (ground floor): profiles, contact geometry, Hertz normal contact, Kalker coefficients,
FASTSIM tangential contact, and the time loop's contact: tables (``contact.tables``), compiled kernels
(``contact.kernels``) and the ``ContactModel`` with its rail interfaces (``contact.model``). Exudyn-free,
takes plain arrays; imports only ``quantities`` and numpy/scipy/numba."""
