"""Error growth with image noise, PnP and homography, on the 4-point target.

Setting: the ±0.1 m square of TARGET_POINTS_O; the current camera 0.5–1 m from
it, its view direction tilted up to 40° from the target's normal, rolled by any
angle; Gaussian noise of σ pixels on each current image coordinate (σ/580 in
normalised units, f = 580 px). PnP gets the exact model. The homography maps an
exact desired image (camera 0.6 m in front of the target, frontal) to the noisy
current one; its decomposition gets the true n* as hint. 200 trials per σ, seed
60. Measured medians / 95th percentiles (errors of X_CO for PnP: its rotation and
ᶜt_o, and ᶜ*t_c derived from it; of ᶜ*R_c and ᶜ*t_c = d*·(ᶜ*t_c/d*) for the
homography):

    σ        PnP rotation    PnP ᶜt_o         PnP ᶜ*t_c         H ᶜ*R_c         H ᶜ*t_c
    0.5 px   0.59° / 1.73°   1.5 mm / 5.0 mm   7.6 mm / 24 mm   1.34° / 3.17°   16 mm / 46 mm
    1.0 px   1.20° / 3.41°   3.0 mm / 10 mm    15 mm / 48 mm    2.70° / 6.37°   32 mm / 93 mm

(``python tests/test_estimation_noise.py`` prints it.) ᶜ*t_c = −ᶜ*R_c ᶜt_c*
inherits the rotation error times the 0.5–1 m distance, hence its size next to
ᶜt_o; the homography fits 8 parameters exactly to 8 noisy coordinates, PnP 6.

The tests below check only what physics says: errors grow about linearly with σ
(small-noise regime), the PnP rotation error at 1 px stays below 2° (four points
~70–230 px apart), the PnP ᶜt_o error below the depth resolution
Z² σ / (f L) = 8.6 mm of a target of size L = 0.2 m at Z = 1 m, and the ᶜ*t_c
errors below the rotation error times the distance.
"""

import numpy as np

from drake_vs.estimation import (
    EstimationStatus,
    decompose_homography,
    estimate_homography,
    estimate_pose_pnp,
)
from drake_vs.scenes.arm import TARGET_POINTS_O
from test_estimation_geometry import (
    F_PX,
    inverse,
    look_at,
    plane_in_camera,
    pose,
    project,
    rotation_error_deg,
)

TRIALS = 200
SIGMAS_PX = (0.5, 1.0)
KEYS = ("pnp_rot", "pnp_trans", "pnp_cstar_trans", "h_rot", "h_trans")
UNITS = ("°", " mm", " mm", "°", " mm")
# The desired camera: 0.6 m in front of the target, looking at it (z_C = −z_O).
X_CDO = inverse(pose(np.diag([1.0, -1.0, -1.0]), [0.0, 0.0, 0.6]))


def noise_errors(sigma_px, *, trials=TRIALS, seed=60):
    """Returns a dict of error arrays (deg, mm) over ``trials`` random poses."""
    rng = np.random.default_rng(seed)
    s_star = project(X_CDO, TARGET_POINTS_O)[0]
    n_star, d_star = plane_in_camera(X_CDO, np.zeros(3), np.array([0.0, 0.0, 1.0]))
    errors = {key: [] for key in KEYS}
    failures = 0
    for _ in range(trials):
        X_CO = look_at(rng, distance=(0.5, 1.0), max_tilt_deg=40.0)
        s = project(X_CO, TARGET_POINTS_O)[0]
        s = s + rng.normal(scale=sigma_px / F_PX, size=s.shape)
        pnp = estimate_pose_pnp(TARGET_POINTS_O, s)
        H = estimate_homography(s, s_star)
        failures += pnp.status != EstimationStatus.OK
        failures += H.status != EstimationStatus.OK
        errors["pnp_rot"].append(rotation_error_deg(pnp.X_CO[:3, :3], X_CO[:3, :3]))
        errors["pnp_trans"].append(1e3 * np.linalg.norm(pnp.X_CO[:3, 3] - X_CO[:3, 3]))
        result = decompose_homography(H.H, n_star_hint=n_star, s=s, s_star=s_star)
        failures += result.status != EstimationStatus.OK
        X_CdC = X_CDO @ inverse(X_CO)
        errors["pnp_cstar_trans"].append(
            1e3 * np.linalg.norm((X_CDO @ inverse(pnp.X_CO))[:3, 3] - X_CdC[:3, 3]))
        errors["h_rot"].append(rotation_error_deg(result.R_CdC, X_CdC[:3, :3]))
        errors["h_trans"].append(
            1e3 * np.linalg.norm(d_star * result.p_CdC_over_d - X_CdC[:3, 3]))
    out = {key: np.array(value) for key, value in errors.items()}
    out["failures"] = failures
    return out


def noise_table():
    rows = []
    for sigma in SIGMAS_PX:
        e = noise_errors(sigma)
        cells = [f"{np.median(e[k]):.2f}{u} / {np.percentile(e[k], 95):.2f}{u}"
                 for k, u in zip(KEYS, UNITS)]
        rows.append(f"{sigma:.1f} px   " + "   ".join(cells))
    return "\n".join(rows)


def test_errors_grow_with_noise_within_physical_bounds():
    low, high = (noise_errors(sigma) for sigma in SIGMAS_PX)
    assert low["failures"] == 0 and high["failures"] == 0
    for key in KEYS:
        ratio = np.median(high[key]) / np.median(low[key])
        assert 1.5 < ratio < 2.7, (key, ratio)  # ≈ 2: linear in σ.
    assert np.median(high["pnp_rot"]) < 2.0
    # The homography fits its 8 parameters exactly to the 8 noisy coordinates
    # (PnP fits 6): it may be worse, not by an order of magnitude.
    assert np.median(high["h_rot"]) < 5.0
    assert np.median(high["pnp_trans"]) < 8.6
    # ᶜ*t_c = −ᶜ*R_c ᶜt_c*: a rotation error δθ moves it by ≈ δθ · (0.5–1 m).
    for rot, trans in (("pnp_rot", "pnp_cstar_trans"), ("h_rot", "h_trans")):
        assert np.median(high[trans]) < 1.5 * np.radians(np.median(high[rot])) * 1e3


def test_exact_images_have_no_error():
    errors = noise_errors(0.0, trials=20)
    assert errors["failures"] == 0
    for key in KEYS:
        assert np.max(errors[key]) < 1e-6, key


if __name__ == "__main__":
    print(noise_table())
