"""What the image sees of the camera's motion, sample by sample: the singular
values of L̂, its motion perceptibility (34.5.1) and, when the true L_e is known,
the positivity margins of the stability conditions (34.13), (34.14)."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem

from drake_vs.checks import check_integer
from drake_vs.control.diagnostics import CAMERA_DOF, servo_diagnostics
from drake_vs.control.law import DEFAULT_RCOND
from drake_vs.systems._ports import PackedLayout, export_split

__all__ = ["ServoDiagnostics"]


class _Diagnose(LeafSystem):
    """Computes the parts of ``layout`` packed; the Diagram names them."""

    def __init__(self, k, rcond, layout):
        super().__init__()
        self._k, self._rcond, self._layout = k, rcond, layout
        self._L_port = self.DeclareVectorInputPort("interaction_matrix", 6 * k)
        self._L_pinv_port = self.DeclareVectorInputPort("interaction_matrix_pinv", 6 * k)
        self._L_e_port = self.DeclareVectorInputPort("true_interaction_matrix", 6 * k)
        self.DeclareVectorOutputPort("diagnostics", layout.size, self._Calc)

    def _Calc(self, context, output):
        L_e = (self._L_e_port.Eval(context).reshape(self._k, 6)
               if self._L_e_port.HasValue(context) else None)
        sample = servo_diagnostics(
            self._L_port.Eval(context).reshape(self._k, 6),
            self._L_pinv_port.Eval(context).reshape(6, self._k), L_e, self._rcond)
        self._layout.write(output, singular_values=sample.singular_values,
                           perceptibility=(sample.perceptibility,),
                           stability_margins=sample.stability_margins,
                           margins_valid=(sample.margins_valid,),
                           interaction_error=(sample.interaction_error,))


class ServoDiagnostics(Diagram):
    """Diagnoses the L̂ a law uses: how well the image sees each camera motion,
    and, given the true L_e, how far the sample is from losing the positivity
    that the stability proofs need.

    .. pydrake_system::

        name: ServoDiagnostics
        input_ports:
        - interaction_matrix
        - interaction_matrix_pinv
        - true_interaction_matrix (optional)
        output_ports:
        - singular_values
        - perceptibility
        - stability_margins
        - margins_valid
        - interaction_error

    ``interaction_matrix`` is L̂ (k×6, row-major) and ``interaction_matrix_pinv``
    L̂⁺ (6×k, row-major), as InteractionMatrixEstimator gives them;
    ``true_interaction_matrix`` is L_e (k×6) at the current pose, e.g. of the
    exact projection. ``singular_values`` (6) are σ of L̂, largest first, padded
    with zeros for k < 6; ``perceptibility`` is w = √det(L̂ᵀL̂) = Π σ_i, the
    motion perceptibility of [47] (34.5.1), 0 below rank 6 (σ < rcond·σ_max counts
    as 0). ``stability_margins`` (2) are (λ_min of the symmetric part of L̂⁺L_e,
    positive for the local condition (34.14); λ_min of the symmetric part of
    L_e L̂⁺, positive for the global condition (34.13), which for k > 6 is at
    most 0). ``margins_valid`` is 1 when they were computed, 0 when
    ``true_interaction_matrix`` is not connected or L̂⁺, L_e are not finite (the
    margins are then 0). ``interaction_error`` is ‖L̂ − L_e‖_F / ‖L_e‖_F (0 when
    the margins are not valid). No output is ever NaN: a non-finite L̂ gives zero
    singular values and perceptibility 0. The outputs are direct feedthrough.

    Args:
        num_features: k, the number of rows of L̂ (≥ 1).
        rcond: relative threshold below which a singular value counts as 0.
    """

    def __init__(self, *, num_features, rcond=DEFAULT_RCOND):
        super().__init__()
        k = check_integer("num_features", num_features, minimum=1)
        layout = PackedLayout([("singular_values", CAMERA_DOF), ("perceptibility", 1),
                               ("stability_margins", 2), ("margins_valid", 1),
                               ("interaction_error", 1)])
        builder = DiagramBuilder()
        diagnose = builder.AddNamedSystem("diagnose", _Diagnose(k, float(rcond), layout))
        for name in ("interaction_matrix", "interaction_matrix_pinv",
                     "true_interaction_matrix"):
            builder.ExportInput(diagnose.GetInputPort(name), name)
        export_split(builder, diagnose.GetOutputPort("diagnostics"), layout)
        builder.BuildInto(self)
