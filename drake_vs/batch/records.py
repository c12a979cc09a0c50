"""What the batched engine keeps of its steps: every trace row (trace mode), or
only a campaign row's reductions (summary mode)."""

import math

import numpy as np

from drake_vs.control.diagnostics import servo_diagnostics
from drake_vs.loops.trace_layout import OPTIONAL_RECORDED, pixel_error_rms, trace_columns
from drake_vs.reporting.trace import Trace
from drake_vs.spatial import pose_error, theta_u_from_rotation

__all__ = ["SUMMARY_KEYS", "SummaryRecorder", "TraceRecorder"]

# The free camera's optional trace columns, in the runner's order: the law's λ,
# the camera's command_scale and ServoDiagnostics' outputs.
OPTIONAL = [column for name in ("gain", "command_scale", "singular_values",
                                "perceptibility", "stability_margins", "margins_valid",
                                "interaction_error")
            for column in OPTIONAL_RECORDED[name]]

SUMMARY_KEYS = ("status", "steps", "e_norm_final", "e_norm_max", "translation_error_m",
                "rotation_error_deg", "max_depth_ratio", "min_singular_value",
                "condition_number_max")


class TraceRecorder:
    """Keeps every row of every run, in the runner's trace layout."""

    def __init__(self, batch):
        self._camera = batch.setup.camera
        self._desired_pixels = self._camera.normalized_to_pixel(
            batch.goal.s_star.reshape(-1, 2))
        self._period = batch.period
        self._blocks = []  # (ids, rows) of each step.
        self._size = batch.size
        self._num_points = len(batch.setup.p_OP)

    def __call__(self, sample):
        n, rows = self._num_points, len(sample.ids)
        f = sample.scheme
        diagnosed = servo_diagnostics(f.L, sample.inverse.L_pinv, f.L_e)
        pixels = self._camera.normalized_to_pixel(sample.s_img.reshape(rows, n, 2))
        X_CO = sample.X_CO
        block = np.column_stack([
            np.full(rows, sample.k), np.full(rows, sample.k * self._period), sample.v,
            sample.e_norm, X_CO[:, :3, 3], theta_u_from_rotation(X_CO[:, :3, :3]), f.s,
            sample.code.astype(float), sample.inverse.cond, pixels.reshape(rows, -1), sample.Z,
            pixel_error_rms(pixels, self._desired_pixels), sample.gain, sample.scale,
            diagnosed.singular_values, diagnosed.perceptibility,
            diagnosed.stability_margins, diagnosed.margins_valid,
            diagnosed.interaction_error])
        self._blocks.append((sample.ids, block))

    def traces(self, num_features):
        """One Trace per run, in the batch's order."""
        columns = trace_columns(num_features, self._num_points, 0, OPTIONAL)
        rows = [[] for _ in range(self._size)]
        for ids, block in self._blocks:
            for i, row in zip(ids, block):
                rows[i].append(row)
        return [Trace.FromArray(columns, np.array(r).reshape(-1, len(columns)))
                for r in rows]


class SummaryRecorder:
    """Keeps, per run, only what a campaign row needs (SUMMARY_KEYS)."""

    def __init__(self, batch):
        N = batch.size
        self._X_CdO = batch.goal.X_CdO.GetAsMatrix4()
        # depth_limit = ratio × max(Z_initial.max(), Z_star.max()) (scene_checks).
        self._reference_depth = batch.depth_limit / batch.divergence_depth_ratio
        self.e_final = np.full(N, np.nan)
        self.e_max = np.full(N, -np.inf)
        self.depth_ratio = np.full(N, -np.inf)
        self.sv_min = np.full(N, np.inf)
        self.cond_max = np.full(N, -np.inf)
        self.X_CO = np.zeros((N, 4, 4))

    def __call__(self, sample):
        ids = sample.ids
        self.e_final[ids] = sample.e_norm
        self.e_max[ids] = np.fmax(self.e_max[ids], sample.e_norm)
        self.depth_ratio[ids] = np.fmax(self.depth_ratio[ids], sample.Z.max(axis=-1)
                                        / self._reference_depth[ids])
        self.sv_min[ids] = np.fmin(self.sv_min[ids], sample.inverse.sv_min)
        self.cond_max[ids] = np.fmax(self.cond_max[ids], sample.inverse.cond_value)
        self.X_CO[ids] = sample.X_CO

    def summaries(self, statuses, steps, names):
        """One dict per run (SUMMARY_KEYS), ``names`` the RunStatus of each code."""
        translation, angle = pose_error(self.X_CO, self._X_CdO)
        e_max = np.where(np.isfinite(self.e_max), self.e_max, np.nan)
        return [{
            "status": str(names[code]), "steps": int(count),
            "e_norm_final": float(self.e_final[i]), "e_norm_max": float(e_max[i]),
            "translation_error_m": float(translation[i]),
            "rotation_error_deg": math.degrees(float(angle[i])),
            "max_depth_ratio": float(self.depth_ratio[i]),
            "min_singular_value": float(self.sv_min[i]),
            "condition_number_max": float(self.cond_max[i]),
        } for i, (code, count) in enumerate(zip(statuses, steps))]
