"""Kinetic-theory (Enskog) predictions for the Lucy fluid, m = k = 1, density 1."""

import numpy as np


def eta_kinetic(T, h):
    """Enskog shear viscosity (0.24 sqrt(T) / h) (1 + 4 (T h^2)^2)."""
    return 0.24 * np.sqrt(T) / h * (1.0 + 4.0 * (T * h * h) ** 2)


def kappa_enskog(T, h):
    """Enskog heat conductivity, about 4 eta: (sqrt(T) / h) (1 + 4 (T h^2)^2).

    0.23 at T = 0.07 and 23 at T = 0.54 for h = 3 (method.md).
    """
    return float(np.sqrt(T) / h * (1.0 + 4.0 * (T * h * h) ** 2))


def lucy_potential(r, h):
    """Lucy's 2d kernel of unit integral, (5 / (pi h^2)) (1 + 3 r/h) (1 - r/h)^3 for r < h.

    Its maximum, at r = 0, is 5 / (pi h^2): 5 / (9 pi) = 0.177 for h = 3.
    """
    x = np.asarray(r, dtype=float) / h
    return np.where(x < 1.0, 5.0 / (np.pi * h * h) * (1.0 + 3.0 * x) * (1.0 - x) ** 3, 0.0)
