"""L̂ and L̂⁺ for image points, with the analytic choices of 34.2.2."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_vs.control.diagnostics import condition_number
from drake_vs.control.law import DEFAULT_RCOND, pseudo_inverse
from drake_vs.interaction.analytic import PointInteractionEstimator


class InteractionMatrixEstimator(LeafSystem):
    """Estimates the interaction matrix of N image points and its pseudo-inverse.

    .. pydrake_system::

        name: InteractionMatrixEstimator
        input_ports:
        - features
        - depths
        output_ports:
        - interaction_matrix
        - interaction_matrix_pinv
        - condition_number
        - rank

    ``features`` s (2N) and ``depths`` Z (N) are the current measurements; the desired
    s*, Z* are fixed at construction, so ``desired`` mode computes L(s*, Z*) once.
    ``interaction_matrix`` is L̂ (2N×6, row-major), ``interaction_matrix_pinv`` L̂⁺
    (6×2N, row-major, SVD with singular values below ``rcond`` × σ_max dropped),
    ``condition_number`` σ_max/σ_min (inf when L̂ has lost rank or an input is not
    finite or a depth is not positive) and ``rank`` the number of singular values
    kept. When L̂ cannot be formed, both matrices are zero, never NaN.

    Args:
        mode: ``current``, ``desired`` or ``mean``.
        desired_features: s* (2N,).
        desired_depths: Z* (N,), all positive.
        rcond: relative pseudo-inverse threshold.
    """

    def __init__(self, *, mode, desired_features, desired_depths, rcond=DEFAULT_RCOND):
        super().__init__()
        self._estimator = PointInteractionEstimator(mode, desired_features, desired_depths)
        self._rcond = float(rcond)
        k = self._estimator.num_features
        self._k = k
        self._s_port = self.DeclareVectorInputPort("features", k)
        self._Z_port = self.DeclareVectorInputPort("depths", k // 2)
        self._estimate = self.DeclareCacheEntry(
            description="interaction estimate",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(()), calc=self._CalcEstimate),
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        prerequisites = {self._estimate.ticket()}
        for i, (name, size) in enumerate((
                ("interaction_matrix", 6 * k), ("interaction_matrix_pinv", 6 * k),
                ("condition_number", 1), ("rank", 1))):
            self.DeclareVectorOutputPort(
                name, size,
                lambda context, output, i=i: output.SetFromVector(
                    self._estimate.Eval(context)[i]),
                prerequisites_of_calc=prerequisites)

    def _CalcEstimate(self, context, abstract_value):
        s = self._s_port.Eval(context)
        Z = self._Z_port.Eval(context)
        usable = np.all(np.isfinite(s)) and np.all(np.isfinite(Z)) and np.all(Z > 0.0)
        if self._estimator.mode == "desired" or usable:
            L = self._estimator(s, Z)
            L_pinv, rank, sv = pseudo_inverse(L, self._rcond)
            cond = condition_number(sv, rank)
        else:
            L = np.zeros((self._k, 6))
            L_pinv, rank, cond = np.zeros((6, self._k)), 0, np.inf
        abstract_value.set_value(
            (L.ravel(), L_pinv.ravel(), np.array([cond]), np.array([float(rank)])))
