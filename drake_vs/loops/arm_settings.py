"""What every Viper 850 loop shares (eye-in-hand and eye-to-hand): the camera's
image, the arm's start, dynamics and joint law, and their checks."""

import dataclasses
import math

import numpy as np

from drake_vs.camera_model import PinholeCamera
from drake_vs.checks import check_choice, check_non_negative, check_range, check_shape
from drake_vs.loops.robots import check_joint_law
from drake_vs.loops.scenario import ServoSettings
from drake_vs.loops.scene_checks import check_fov_y_deg, check_image_size
from drake_vs.loops.stall import JointLimitStop
from drake_vs.scenes.arm import (
    VIPER850_POSITION_LOWER,
    VIPER850_POSITION_UPPER,
    VIPER850_Q_READY,
)
from drake_vs.scenes.arm_station import ARM_DYNAMICS, PdGains
from drake_vs.scenes.rgbd_camera import resolve_renderer
from drake_vs.vision.distortion import LensDistortion

__all__ = ["ArmSettings"]


@dataclasses.dataclass
class ArmSettings(ServoSettings):
    """The Viper 850's fields, beside ServoSettings'.

    ``image_size`` [px] and ``fov_y_deg`` keep to ``check_image_size`` and
    ``check_fov_y_deg``. ``q_initial`` [rad] is within the joint limits.
    ``dynamics`` is "kinematic" or "dynamic" (the plant with joint PD control,
    ``time_step`` in [0.1 ms, period], ``pd_gains``). ``intrinsics_error``: the
    detector's intrinsics (f_x, f_y, c_u, c_v) are the true ones × (1 + error).
    ``joint_law``: the arm follows the law's camera twist ("twist", 34.35),
    applies q̇ = −λ Ĵ_s⁺ e − Ĵ_s⁺ ∂ê/∂t ("direct", 34.38; then the trace's twist
    columns are the law's −λ L̂⁺ e, not applied, and ``joint_margin_sym``,
    ``joint_margin_eig`` its 34.39/34.40 margins), or with Ĵ_s learned from its
    joints' motion ("estimated", the end of 34.9; then the twist columns are q̇).
    ``damping``, ``singular_threshold`` and ``position_limit_time_constant`` (in
    (period, 10 s]) are the JointSpaceMapper's. ``joint_limit`` (a
    JointLimitStop) says when a joint held at its limit ends the run with
    ``joint_limit``. ``renderer`` draws the camera (wrist or
    fixed): "vtk" (RenderEngineVtk, headless), "gl" (RenderEngineGl: refused
    where no X display works) or "auto" (gl where one works, else vtk). One
    process renders with one of them: VTK then GL in the same process ends it
    with an X error. ``lens_distortion`` (k1, k2, p1, p2, k3, OpenCV's model; all
    zero by default: none) distorts the rendered images as that lens would, and
    the detector removes it with the same coefficients (the calibrated lens);
    it must be invertible over the image (``LensDistortion.Validate``).
    """

    gain: float = 3.0
    period: float = 1.0 / 30.0
    max_steps: int = 300
    divergence_depth_ratio: float = 5.0
    image_size: list[int] = dataclasses.field(default_factory=lambda: [320, 240])
    fov_y_deg: float = 45.0
    q_initial: list[float] = dataclasses.field(
        default_factory=lambda: list(VIPER850_Q_READY))
    joint_law: str = "twist"
    dynamics: str = "kinematic"
    time_step: float = 2e-3
    pd_gains: PdGains = dataclasses.field(default_factory=PdGains)
    intrinsics_error: float = 0.0
    damping: float = 0.0
    singular_threshold: float = 0.0
    position_limit_time_constant: float = 0.1
    joint_limit: JointLimitStop = dataclasses.field(default_factory=JointLimitStop)
    renderer: str = "vtk"
    lens_distortion: LensDistortion = dataclasses.field(default_factory=LensDistortion)

    def ValidateArmSettings(self, diagram_name):
        """Checks ServoSettings' fields and these; returns q_initial (6,)."""
        self.ValidateServoSettings(diagram_name)
        self.joint_limit.Validate("joint_limit")
        resolve_renderer("renderer", self.renderer)
        check_fov_y_deg("fov_y_deg", self.fov_y_deg)
        # time_step ≥ 0.1 ms: the plant costs ~0.1 wall s per simulated s at 2 ms
        # and ~1 s at 0.1 ms (measured, 2 cores), so ~10 s at 0.01 ms, for what
        # 1 ms already gives (arm_ibvs.yaml).
        check_range("time_step", self.time_step, at_least=1e-4, at_most=self.period,
                    unit=" s", why="≤ the period")
        # q̇ is held over a period: a step of length T toward a limit at most T/τ
        # of the way there never crosses it only if T < τ. Beyond 10 s every joint
        # moves at most (distance to its limit)/τ, a tenth of a rad/s: frozen.
        check_range("position_limit_time_constant", self.position_limit_time_constant,
                    above=self.period, at_most=10.0, unit=" s", why="> the period")
        for name in ("kp", "kd"):  # AddArmStation's rule, checked before teaching.
            gains = getattr(self.pd_gains, name, None)
            gains = check_shape(f"pd_gains.{name}",
                                [gains] if np.isscalar(gains) else gains, (None,))
            if len(gains) not in (1, 6) or np.any(gains < 0):
                raise ValueError(f"pd_gains.{name}: expected 1 or 6 values ≥ 0, got "
                                 f"{gains.tolist()}")
        check_choice("dynamics", self.dynamics, ARM_DYNAMICS)
        check_joint_law(self.joint_law, self.scheme, self.gain, self.law)
        check_non_negative("damping", self.damping)
        check_non_negative("singular_threshold", self.singular_threshold)
        check_range("intrinsics_error", self.intrinsics_error, above=-0.5, below=0.5)
        if len(self.image_size) != 2:
            raise ValueError(f"image_size: expected [width, height], got "
                             f"{self.image_size!r}")
        check_image_size("image_size", *self.image_size, sides=("[0]", "[1]"))
        self.lens_distortion.Validate("lens_distortion", PinholeCamera.FromFovY(
            *self.image_size, self.fov_y_deg))
        q = check_shape("q_initial", self.q_initial, (6,))
        for i, (q_i, lower, upper) in enumerate(zip(q, VIPER850_POSITION_LOWER,
                                                     VIPER850_POSITION_UPPER)):
            if not lower <= q_i <= upper:
                raise ValueError(
                    f"q_initial[{i}]: joint{i + 1} at {math.degrees(q_i):.4g}° is "
                    f"outside its range [{math.degrees(lower):.4g}°, "
                    f"{math.degrees(upper):.4g}°]")
        return q
