"""The one list of the statuses a run ends with (summary.json's ``status``), and
the command line's exit code for each. Later loops extend this list rather than
invent their own."""

import enum

__all__ = ["EXIT_CODES", "RunStatus"]


class RunStatus(str, enum.Enum):
    """How a run ended; the value is what summary.json says.

    CONVERGED: ‖e‖ fell below ``stop_error``. MAX_STEPS: ``max_steps`` samples
    without converging. FEATURES_LOST: the law stopped (zero command) because a
    feature was not seen or not finite. DIVERGED: a value stopped being finite or
    a depth exceeded ``divergence_depth_ratio`` × the largest initial or desired
    depth. JOINT_LIMIT: an arm blocked by a joint limit. LOCAL_MINIMUM: ‖e‖ stopped
    falling away from the goal. TRACKING: a moving target followed to the end of
    its trajectory. SIMULATION_FAILED: the simulator raised (its message is in the
    summary); the samples up to then are in the trace. INTERRUPTED: Ctrl-C or
    SIGTERM ended the run; the samples so far are kept. MAX_WALL_TIME: the
    scenario's wall-clock limit ``max_wall_s`` ended it (the samples so far are
    kept).
    """

    CONVERGED = "converged"
    MAX_STEPS = "max_steps"
    FEATURES_LOST = "features_lost"
    DIVERGED = "diverged"
    JOINT_LIMIT = "joint_limit"
    LOCAL_MINIMUM = "local_minimum"
    TRACKING = "tracking"
    SIMULATION_FAILED = "simulation_failed"
    INTERRUPTED = "interrupted"
    MAX_WALL_TIME = "max_wall_time"

    def __str__(self):
        return self.value


# ``drake-vs run``: 2 for a scenario refused before the run (nothing written), 0
# for a run that ended with any servo status, 3 when the simulation failed and
# 130 when it was interrupted (outputs written in every case but the first).
EXIT_CODES = {RunStatus.SIMULATION_FAILED: 3, RunStatus.INTERRUPTED: 130}
