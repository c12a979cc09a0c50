"""Complete closed loops (layer 5), one module a diagram (each wires a sensor, a
scheme and a robot of ``drake_vs.loops``), and the registry the command line
dispatches on (the ``diagram:`` field of a scenario YAML)."""

__all__ = ["DIAGRAMS"]

DIAGRAMS = {
    "free_camera": "drake_vs.diagrams.free_camera",
    "arm_ibvs": "drake_vs.diagrams.arm_ibvs",
    "arm_eye_to_hand": "drake_vs.diagrams.arm_eye_to_hand",
    "pan_tilt": "drake_vs.diagrams.pan_tilt",
    "wheeled_base": "drake_vs.diagrams.wheeled_base",
    "quadrotor": "drake_vs.diagrams.quadrotor_ibvs",
}
