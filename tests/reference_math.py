"""Independent references for the tests: written out plainly, sharing no code with
the library they check."""

import numpy as np


def twist_matrix(v_c):
    """The 4×4 matrix [[ [ω]×, v ], [0, 0]] of a body twist v_c = (v, ω)."""
    v, w = np.asarray(v_c[:3], float), np.asarray(v_c[3:], float)
    M = np.zeros((4, 4))
    M[:3, :3] = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]
    M[:3, 3] = v
    return M


def expm_taylor(M, terms=30):
    """Truncated Taylor series of the matrix exponential (fine for ‖M‖ ≲ 3)."""
    out = np.eye(M.shape[0])
    term = np.eye(M.shape[0])
    for k in range(1, terms):
        term = term @ M / k
        out = out + term
    return out
