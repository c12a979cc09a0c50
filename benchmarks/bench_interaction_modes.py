"""Every way of getting L̂ (34.2.2, 34.2.9) on the ViSP tutorial start and on the
rendered arm (``make bench``): figures, not pass/fail.

For each mode: the run's status, steps and final ‖e‖ (and, on the arm, the final
pose error against the taught pose). The arm runs are those of
diagrams/arm_broyden_joint.yaml — kinematic, the intrinsics 20 % wrong, no
depth for the learned modes, ‖e‖ < 2e-4 as convergence — with only the mode
changed.
"""

import dataclasses
import pathlib

from drake_vs.diagrams import arm_ibvs, free_camera
from drake_vs.loops import scheme_configs as sc
from drake_vs.loops.law_configs import Adaptive

DIAGRAMS = pathlib.Path(__file__).resolve().parents[1] / "diagrams"
NUMERICAL = sc.NumericalInteraction(amplitude=1e-2, min_motion=3e-2)


def _tutorial_modes():
    tutorial = free_camera.load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")
    yield "current (34.2.2)", tutorial
    yield "desired", dataclasses.replace(tutorial, scheme=sc.IbvsPoints(interaction="desired"))
    yield "mean", dataclasses.replace(tutorial, scheme=sc.IbvsPoints(interaction="mean"))
    yield "current, adaptive λ", dataclasses.replace(tutorial, gain=Adaptive())
    yield "batch (probing, then held)", dataclasses.replace(
        tutorial, scheme=sc.IbvsPoints(interaction="batch"))
    for name in ("free_camera_broyden.yaml", "free_camera_broyden_probing.yaml"):
        scenario = free_camera.load_scenario(filename=DIAGRAMS / name)
        start = scenario.scheme.numerical.initial
        yield f"broyden from {start}", scenario


def _arm_modes():
    joint = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_broyden_joint.yaml")
    yield "joint-space broyden (Ĵ_s)", joint
    yield "joint-space batch (Ĵ_s held)", dataclasses.replace(
        joint, scheme=sc.IbvsPoints(interaction="batch", numerical=NUMERICAL))
    yield "camera-space broyden (L̂, arm model)", dataclasses.replace(
        joint, joint_law="twist", scheme=sc.IbvsPoints(interaction="broyden",
                                                       numerical=NUMERICAL))
    yield "current, Z* (34.2.2)", dataclasses.replace(
        joint, joint_law="twist", scheme=sc.IbvsPoints(interaction="current",
                                                       depth="desired"))
    yield "current, depth image", dataclasses.replace(
        joint, joint_law="twist", scheme=sc.IbvsPoints(interaction="current"))


def main():
    print("interaction_modes: the ViSP tutorial start (free camera)")
    print(f"{'mode':>38} {'status':>14} {'steps':>6} {'final ‖e‖':>10}")
    for name, scenario in _tutorial_modes():
        summary = free_camera.simulate(scenario).summary
        print(f"{name:>38} {summary['status']:>14} {summary['steps']:>6} "
              f"{summary['final_error']:10.2e}")
    print("interaction_modes: the rendered arm, kinematic, intrinsics 20 % wrong")
    print(f"{'mode':>38} {'status':>14} {'steps':>6} {'final ‖e‖':>10} {'mm':>7} "
          f"{'deg':>7}")
    for name, scenario in _arm_modes():
        summary = arm_ibvs.simulate(scenario).summary
        print(f"{name:>38} {summary['status']:>14} {summary['steps']:>6} "
              f"{summary['final_error']:10.2e} {summary['final_pose_error_mm']:7.3f} "
              f"{summary['final_pose_error_deg']:7.3f}")


if __name__ == "__main__":
    main()
