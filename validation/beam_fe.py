"""A free-free Euler-Bernoulli beam finite-element model in plain NumPy (tests and validation).

It stands in for an FE model of a car body: cubic Hermite elements (two nodes, deflection w and
slope w' at each), consistent mass, no supports, so that its two lowest modes are the rigid-body
bounce and pitch (frequency 0) and the next ones the free-free bending modes. Element matrices
(Przemieniecki, Theory of Matrix Structural Analysis, 1968, ch. 5 and 11; any FE text):

    K_e = EI / h^3 [[12, 6h, -12, 6h], [6h, 4h^2, -6h, 2h^2], [-12, -6h, 12, -6h], [6h, 2h^2, -6h, 4h^2]]
    M_e = rho A h / 420 [[156, 22h, 54, -13h], [22h, 4h^2, 13h, -3h^2], [54, 13h, 156, -22h],
                         [-13h, -3h^2, -22h, 4h^2]]

A point mass m (and pitch inertia J) at x inside an element adds m N N^T + J N' N'^T with the
element's Hermite shape functions N at x, the consistent way to attach it anywhere. Nothing here
imports ridesim: the modes are the FE eigenvectors, mass-normalised by scipy's ``eigh``.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import eigh


def _hermite(xi, h):
    """Shape functions N (4,) and dN/dx (4,) of a Hermite element of length h at xi = (x - x_a) / h."""
    N = np.array([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
                  h * (-xi**2 + xi**3)])
    dN = np.array([-6 * xi + 6 * xi**2, h * (1 - 4 * xi + 3 * xi**2), 6 * xi - 6 * xi**2,
                   h * (-2 * xi + 3 * xi**2)]) / h
    return N, dN


def beam_matrices(length, n_elements, EI, mass_per_length, point_masses=()):
    """(nodes x [m], K, M) of a free-free beam; ``EI`` and ``mass_per_length`` are numbers or
    functions of the element's mid-point x; ``point_masses`` holds (m [kg], J [kg m^2], x [m])."""
    x = np.linspace(0.0, length, n_elements + 1)
    n = 2 * x.size
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for e in range(n_elements):
        h, mid = x[e + 1] - x[e], 0.5 * (x[e] + x[e + 1])
        ei = EI(mid) if callable(EI) else EI
        rho = mass_per_length(mid) if callable(mass_per_length) else mass_per_length
        ke = ei / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                   [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
        me = rho * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                       [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
        s = slice(2 * e, 2 * e + 4)
        K[s, s] += ke
        M[s, s] += me
    for m, J, xm in point_masses:
        e = min(int(np.searchsorted(x, xm, side="right")) - 1, n_elements - 1)
        h = x[e + 1] - x[e]
        N, dN = _hermite((xm - x[e]) / h, h)
        s = slice(2 * e, 2 * e + 4)
        M[s, s] += m * np.outer(N, N) + J * np.outer(dN, dN)
    return x, K, M


def elastic_modes(length, n_elements, EI, mass_per_length, n_modes=3, point_masses=()):
    """(nodes x [m], frequencies [Hz], deflections (n_modes, nodes) mass-normalised [1/sqrt(kg)])
    of the first ``n_modes`` elastic modes (the two rigid-body modes skipped)."""
    x, K, M = beam_matrices(length, n_elements, EI, mass_per_length, point_masses)
    w2, V = eigh(K, M)
    w2, V = w2[2:2 + n_modes], V[:, 2:2 + n_modes]
    return x, np.sqrt(w2) / (2 * np.pi), V[0::2, :].T
