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
