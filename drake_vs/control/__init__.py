"""Control laws and their diagnostics (layer 2)."""

from drake_vs.control.diagnostics import (
    InteractionDiagnostics,
    condition_number,
    interaction_diagnostics,
    stability_margins,
)
from drake_vs.control.law import (
    DEFAULT_RCOND,
    pseudo_inverse,
    saturate_twist,
    servo_velocity,
)
from drake_vs.control.status import ServoStatus
from drake_vs.control.servo import ServoCommand, servo_step
