"""L̂ and L̂⁺ for image points, with the analytic choices of 34.2.2."""

import math

import numpy as np
from pydrake.systems.framework import BasicVector, Diagram, DiagramBuilder, LeafSystem

from drake_vs.checks import check_choice
from drake_vs.control.diagnostics import condition_number
from drake_vs.control.law import DEFAULT_RCOND, pseudo_inverse
from drake_vs.interaction.analytic import INTERACTION_MODES, PointInteractionEstimator
from drake_vs.systems._ports import PackedLayout, export_split


class _Estimate(LeafSystem):
    """Computes the parts of ``layout`` packed; the Diagram names them."""

    def __init__(self, estimator, rcond, layout):
        super().__init__()
        self._estimator = estimator
        self._rcond = rcond
        k = estimator.num_features
        self._k = k
        self._layout = layout
        self._s_port = self.DeclareVectorInputPort("features", k)
        self._Z_port = self.DeclareVectorInputPort("depths", k // 2)
        if estimator.mode == "desired":  # L(s*, Z*) and all it gives, once.
            packed = BasicVector(self._layout.size)
            self._Write(packed, estimator.L_desired)
            self._constant = packed.CopyToVector()
            self.DeclareVectorOutputPort(
                "estimate", self._layout.size,
                lambda context, output: output.SetFromVector(self._constant),
                prerequisites_of_calc={self.nothing_ticket()})
        else:
            self.DeclareVectorOutputPort("estimate", self._layout.size, self._Calc)

    def _Write(self, output, L):
        L_pinv, rank, sv = pseudo_inverse(L, self._rcond)
        self._layout.write(output, interaction_matrix_pinv=L_pinv.ravel(),
                           condition_number=(condition_number(sv, rank),), rank=(rank,),
                           interaction_matrix=L.ravel())

    def _Calc(self, context, output):
        s = self._s_port.Eval(context)
        Z = self._Z_port.Eval(context)
        if math.isfinite(s @ s + Z @ Z) and Z.min() > 0.0:
            self._Write(output, self._estimator(s, Z))
        else:  # L̂ cannot be formed: say so, with zeros rather than NaN.
            zeros = np.zeros(6 * self._k)
            self._layout.write(output, interaction_matrix_pinv=zeros,
                               condition_number=(math.inf,), rank=(0,),
                               interaction_matrix=zeros)


class InteractionMatrixEstimator(Diagram):
    """Estimates the interaction matrix of N image points and its pseudo-inverse.

    .. pydrake_system::

        name: InteractionMatrixEstimator
        input_ports:
        - features
        - depths
        output_ports:
        - interaction_matrix_pinv
        - condition_number
        - rank
        - interaction_matrix

    ``features`` s (2N) and ``depths`` Z (N) are the current measurements; the desired
    s*, Z* are fixed at construction, so ``desired`` mode computes L(s*, Z*) once.
    ``interaction_matrix`` is L̂ (2N×6, row-major), ``interaction_matrix_pinv`` L̂⁺
    (6×2N, row-major, SVD with singular values below ``rcond`` × σ_max dropped),
    ``condition_number`` σ_max/σ_min (inf when L̂ has lost rank, an input is not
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
        check_choice("mode", mode, INTERACTION_MODES)
        estimator = PointInteractionEstimator(mode, desired_features, desired_depths)
        k = estimator.num_features
        layout = PackedLayout([("interaction_matrix_pinv", 6 * k), ("condition_number", 1),
                               ("rank", 1), ("interaction_matrix", 6 * k)])
        builder = DiagramBuilder()
        estimate = builder.AddNamedSystem(
            "estimate", _Estimate(estimator, float(rcond), layout))
        for name in ("features", "depths"):
            builder.ExportInput(estimate.GetInputPort(name), name)
        export_split(builder, estimate.GetOutputPort("estimate"), layout)
        builder.BuildInto(self)
