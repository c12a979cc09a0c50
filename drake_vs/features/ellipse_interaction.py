"""The interaction matrix of an ellipse's features s = (x_g, y_g, n20, n11, n02)
(34.2.7; ``drake_vs.features.ellipse`` computes the features).

L (5×6) follows from the moments of a planar region [21]: a point of the plane
moves in the image by (34.12) with 1/Z = A x + B y + C, a velocity field U(x, y)
quadratic in (x, y), so ṁ_ij = ∬ ∇·(x^i y^j U) dx dy needs the region's moments
up to order 3. An ellipse is centrally symmetric, so its centred moments of order
3 vanish and every one of those moments is a polynomial in s: L is exact.
"""

import math

import numpy as np

from drake_vs.checks import check_shape

__all__ = ["ellipse_interaction_matrix"]


# Polynomials in (x, y) as {(p, q): coefficient of x^p y^q}.
def _mul(P, R):
    out = {}
    for (p1, q1), a in P.items():
        for (p2, q2), b in R.items():
            out[p1 + p2, q1 + q2] = out.get((p1 + p2, q1 + q2), 0.0) + a * b
    return out


def _divergence(U, W):
    """∂U/∂x + ∂W/∂y."""
    out = {}
    for (p, q), a in U.items():
        if p:
            out[p - 1, q] = out.get((p - 1, q), 0.0) + p * a
    for (p, q), a in W.items():
        if q:
            out[p, q - 1] = out.get((p, q - 1), 0.0) + q * a
    return out


def _image_velocity_fields(plane):
    """The image velocity (U, W) = (ẋ, ẏ) of the plane's points for each column of
    the twist (v, ω): (34.12) with 1/Z = A x + B y + C."""
    A, B, C = plane
    rho = {(1, 0): A, (0, 1): B, (0, 0): C}
    minus_rho = {k: -v for k, v in rho.items()}
    return [
        (minus_rho, {}),
        ({}, minus_rho),
        (_mul({(1, 0): 1.0}, rho), _mul({(0, 1): 1.0}, rho)),
        ({(1, 1): 1.0}, {(0, 0): 1.0, (0, 2): 1.0}),
        ({(0, 0): -1.0, (2, 0): -1.0}, {(1, 1): -1.0}),
        ({(0, 1): 1.0}, {(1, 0): -1.0}),
    ]


def _normalised_raw_moments(s):
    """E[x^p y^q] = m_pq / m00, p + q ≤ 3, of a centrally symmetric region with
    centre (x_g, y_g) and centred moments n20, n11, n02 (those of order 3 are 0)."""
    x_g, y_g, n20, n11, n02 = s
    mu = {(0, 0): 1.0, (2, 0): n20, (1, 1): n11, (0, 2): n02}
    E = {}
    for p in range(4):
        for q in range(4 - p):
            E[p, q] = sum(math.comb(p, a) * math.comb(q, b) * x_g ** (p - a)
                          * y_g ** (q - b) * mu.get((a, b), 0.0)
                          for a in range(p + 1) for b in range(q + 1))
    return E


def ellipse_interaction_matrix(s, plane):
    """L (5×6) with ṡ = L v_c for s = (x_g, y_g, n20, n11, n02) of an ellipse, the
    image of a planar circle whose plane has 1/Z = A x + B y + C, plane = (A, B, C).

    Each column: İ_ij = ∬ ∇·(x^i y^j U) / a (the region moves with the field U of
    (34.12)), then ė_ij = İ_ij − e_ij İ_00 for e_ij = m_ij / a, and x_g = e10,
    n20 = e20 − x_g², n11 = e11 − x_g y_g, n02 = e02 − y_g².
    """
    s = check_shape("s", s, (5,))
    plane = check_shape("plane", plane, (3,))
    E = _normalised_raw_moments(s)
    x_g, y_g = s[0], s[1]
    monomials = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]
    L = np.zeros((5, 6))
    for k, (U, W) in enumerate(_image_velocity_fields(plane)):
        rate = {}
        for ij in monomials:
            f = {ij: 1.0}
            g = _divergence(_mul(f, U), _mul(f, W))
            rate[ij] = sum(a * E[pq] for pq, a in g.items())
        de = {ij: rate[ij] - E[ij] * rate[0, 0] for ij in monomials[1:]}
        dx, dy = de[1, 0], de[0, 1]
        L[:, k] = (dx, dy, de[2, 0] - 2.0 * x_g * dx,
                   de[1, 1] - x_g * dy - y_g * dx, de[0, 2] - 2.0 * y_g * dy)
    return L
