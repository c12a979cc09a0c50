"""The two joint-space routes of 34.9 (``make bench``): the law's twist through
J⁺ (``joint_law: twist``, 34.35) against the direct law q̇ = −λ Ĵ_s⁺ e
(``joint_law: direct``, 34.38), eye-in-hand and eye-to-hand, where they differ:
fewer features than joints (the centroid, k = 2 < n = 6) and near a singular
J(q); with k = 8 ≥ n and J regular they are one law (the rows agree). Figures,
not pass/fail; the kinematic arm.

q_path      Σ ‖Δq‖ over the run [rad]
c_path      the markers' (eye-to-hand) or the camera's (eye-in-hand) path
            length relative to what it looks at [m]
max_qdot    max ‖Δq‖/Δt [rad/s]
max_v       max ‖log(X_k⁻¹ X_k+1)‖/Δt of that relative pose [(m, rad)/s]
min_scale   the smallest command_scale (below 1: clipped to the joint speeds)
"""

import numpy as np

from drake_vs.diagrams import arm_eye_to_hand, arm_ibvs
from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u, se3_log

DIAGRAMS = arm_ibvs.__file__.rsplit("/", 1)[0]
Q = [f"q{i}" for i in range(1, 7)]
CASES = (  # (label, module, YAML, replacements)
    ("eye-in-hand, k = 8 (the demo)", arm_ibvs, "arm_ibvs.yaml",
     {"dynamics: dynamic": "dynamics: kinematic"}),
    ("eye-in-hand, centroid k = 2", arm_ibvs, "arm_centroid.yaml", {}),
    ("eye-in-hand, centroid near singular", arm_ibvs, "arm_centroid_near_singular.yaml",
     {}),
    ("eye-to-hand, k = 8", arm_eye_to_hand, "arm_eye_to_hand.yaml", {}),
    ("eye-to-hand, centroid k = 2", arm_eye_to_hand, "arm_eye_to_hand.yaml",
     {"scheme: !IbvsPoints {interaction: current}": "scheme: !Centroid {}",
      "stop_error: 1.0e-5": "stop_error: 1.0e-4"}),
    ("eye-to-hand, centroid near singular", arm_eye_to_hand,
     "arm_eye_to_hand_near_singular.yaml", {}),
)


def _text(name, replacements, joint_law):
    with open(f"{DIAGRAMS}/{name}") as f:
        text = f.read()
    for old, new in replacements.items():
        text = text.replace(old, new)
    text = text.replace("joint_law: direct\n", "")
    return text + f"joint_law: {joint_law}\n"


def _metrics(trace, period):
    q = trace[Q]
    dq = np.linalg.norm(np.diff(q, axis=0), axis=1)
    X_CO = homogeneous(rotation_from_theta_u(np.column_stack(
        [trace[f"X_CO_tu{c}"] for c in "xyz"])), np.column_stack(
        [trace[f"X_CO_{c}"] for c in "xyz"]))
    X_OC = inverse_pose(X_CO)
    steps = se3_log(np.linalg.inv(X_OC[:-1]) @ X_OC[1:])
    return {"q_path": dq.sum(), "c_path": np.linalg.norm(np.diff(X_OC[:, :3, 3], axis=0),
                                                         axis=1).sum(),
            "max_qdot": dq.max() / period, "max_v": np.linalg.norm(steps, axis=1).max()
            / period, "min_scale": trace["command_scale"].min()}


def main():
    print(f"{'case':38} {'route':7} {'status':10} {'steps':>5} {'q_path':>7} "
          f"{'c_path':>7} {'max_qdot':>8} {'max_v':>7} {'min_scale':>9}")
    for label, module, name, replacements in CASES:
        for joint_law in ("twist", "direct"):
            scenario = module.load_scenario(data=_text(name, replacements, joint_law))
            result = module.simulate(scenario)
            m = _metrics(result.trace, scenario.period)
            print(f"{label:38} {joint_law:7} {result.summary['status']:10} "
                  f"{result.summary['steps']:5d} {m['q_path']:7.3f} {m['c_path']:7.3f} "
                  f"{m['max_qdot']:8.3f} {m['max_v']:7.3f} {m['min_scale']:9.3f}")


# How the law knows the camera: the eye-to-hand extrinsic ᶜX_0 (or ᶜX_N by PnP)
# and the eye-in-hand mount ᴺX_C, true, calibrated from 12 rendered poses, or a
# coarse guess (the camera moved 5 cm and turned 10°).
COARSE = "{source: model, error: {translation: [0.05, 0, 0], rotation: !Rpy {deg: [0, 0, 10]}}}"
EXTRINSIC_CASES = (
    ("eye-to-hand ᶜX_0 true", arm_eye_to_hand, "extrinsics: {source: model}"),
    ("eye-to-hand ᶜX_0 calibrated", arm_eye_to_hand, ""),
    ("eye-to-hand ᶜX_0 coarse", arm_eye_to_hand, f"extrinsics: {COARSE}"),
    ("eye-to-hand ᶜX_N by PnP", arm_eye_to_hand, "jacobian: pnp"),
    ("eye-in-hand mount true", arm_ibvs, "camera_mount: {source: model}"),
    ("eye-in-hand mount calibrated", arm_ibvs, "camera_mount: {source: calibrated}"),
    ("eye-in-hand mount coarse", arm_ibvs, f"camera_mount: {COARSE}"),
)


def extrinsics_table():
    print(f"\n{'law (direct)':32} {'status':10} {'steps':>5} {'px':>6} {'mm':>6} "
          f"{'deg':>6} {'err mm':>7} {'err deg':>7} {'min sym':>8} {'min eig':>8}")
    for label, module, line in EXTRINSIC_CASES:
        if module is arm_eye_to_hand:
            with open(f"{DIAGRAMS}/arm_eye_to_hand.yaml") as f:
                text = f.read()
            key = line.split(":")[0]
            if line:
                text = "\n".join(l for l in text.splitlines()
                                 if not l.startswith(key + ":")) + f"\n{line}\n"
            errors = ("extrinsic_error_mm", "extrinsic_error_deg")
        else:
            text = _text("arm_ibvs.yaml", {"dynamics: dynamic": "dynamics: kinematic"},
                         "direct") + line + "\n"
            errors = ("camera_mount_error_mm", "camera_mount_error_deg")
        result = module.simulate(module.load_scenario(data=text))
        s, t = result.summary, result.trace
        print(f"{label:32} {s['status']:10} {s['steps']:5d} "
              f"{s['final_pixel_error_rms']:6.3f} {s['final_pose_error_mm']:6.3f} "
              f"{s['final_pose_error_deg']:6.3f} {s.get(errors[0], 0.0):7.2f} "
              f"{s.get(errors[1], 0.0):7.3f} {np.nanmin(t['joint_margin_sym']):8.3f} "
              f"{np.nanmin(t['joint_margin_eig']):8.3f}")


if __name__ == "__main__":
    main()
    extrinsics_table()
