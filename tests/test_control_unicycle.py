"""The wheeled base's layer-2 laws (drake_vs/control/unicycle.py, 34.10): the exact
unicycle step, the polar law that parks it at any pose, the offset pan camera's
Jacobian and the redundancy law on it."""

import math

import numpy as np
import pytest

import drake_vs.control.unicycle as mut

GAINS = dict(k_rho=1.0, k_alpha=3.0, k_beta=-1.0)  # Strong: 3 − 5/3 − 2/π = 0.70.
DT = 0.01
GOAL = np.array([0.0, 0.0, 0.0])
STARTS = [
    (0.0, -1.0, 0.0),  # The goal 1 m purely sideways (left) of the robot.
    (0.0, 1.0, 0.0),   # ... and to its right.
    (1.5 * math.cos(math.radians(40)), 1.5 * math.sin(math.radians(40)), 0.0),
    (-1.0, 0.0, 0.0),  # Straight behind the goal, facing it.
    (1.0, 0.0, 0.0),   # Ahead of it, facing away: reverses straight in.
    (-1.0, -1.0, math.pi / 2),
    (0.5, 0.5, -2.5),
    (0.0, 0.0, math.pi),  # At the goal's position, facing backwards (ρ = 0).
]


def _euler(x, y, theta, v, omega, dt, n):
    h = dt / n
    for _ in range(n):
        x, y, theta = (x + h * v * math.cos(theta), y + h * v * math.sin(theta),
                       theta + h * omega)
    return x, y, theta


@pytest.mark.parametrize("v, omega", [(0.7, 0.0), (0.5, 1.3), (-0.4, -2.0),
                                      (0.0, 0.9), (1.0, 1e-9)])
def test_the_exact_step_matches_a_fine_euler_integration(v, omega):
    start, dt = (0.3, -0.2, 0.8), 0.5
    exact = mut.unicycle_step(*start, v, omega, dt)
    # Euler's error is O(h): 2e5 steps of 2.5 µs leave < 1e-5 m.
    np.testing.assert_allclose(exact, _euler(*start, v, omega, dt, 200_000),
                               atol=1e-5)
    # Steps compose: two halves are one whole (the exact flow).
    half = mut.unicycle_step(*mut.unicycle_step(*start, v, omega, dt / 2), v, omega,
                             dt / 2)
    np.testing.assert_allclose(half, exact, atol=1e-14)
    # The motion obeys the non-holonomic constraint: a full turn returns home.
    if abs(omega) > 0.1:
        np.testing.assert_allclose(
            mut.unicycle_step(*start, v, omega, 2 * math.pi / abs(omega))[:2],
            start[:2], atol=1e-12)


def test_polar_coordinates_of_simple_poses():
    # Behind the goal, facing it: on the goal's x axis, at zero angles.
    np.testing.assert_allclose(mut.polar_coordinates(-2.0, 0.0, 0.0, GOAL),
                               (2.0, 0.0, 0.0), atol=1e-15)
    # The goal 1 m to the robot's left: α = π/2 (bearing), β = −π/2.
    np.testing.assert_allclose(mut.polar_coordinates(0.0, -1.0, 0.0, GOAL),
                               (1.0, math.pi / 2, -math.pi / 2), atol=1e-15)
    # A goal elsewhere is the same problem moved: frame invariance.
    goal = np.array([1.0, 2.0, 0.7])
    c, s = math.cos(0.7), math.sin(0.7)
    p = goal[:2] + np.array([[c, -s], [s, c]]) @ [-0.5, 0.3]
    np.testing.assert_allclose(
        mut.polar_coordinates(*p, 0.7 + 0.2, goal),
        mut.polar_coordinates(-0.5, 0.3, 0.2, GOAL), atol=1e-12)
    # ρ = 0: α = 0 and β the heading still to turn.
    np.testing.assert_allclose(mut.polar_coordinates(0.0, 0.0, 0.3, GOAL),
                               (0.0, 0.0, -0.3), atol=1e-15)


@pytest.mark.parametrize("start", STARTS, ids=lambda s: "start=(%.2f,%.2f,%.2f)" % s)
def test_the_polar_law_parks_the_unicycle_from_any_start(start):
    x, y, theta = start
    history = []
    for _ in range(int(30.0 / DT)):
        rho, alpha, beta = mut.polar_coordinates(x, y, theta, GOAL)
        history.append(rho)
        v, omega = mut.polar_law(rho, alpha, beta, **GAINS)
        x, y, theta = mut.unicycle_step(x, y, theta, v, omega, DT)
    rho, alpha, beta = mut.polar_coordinates(x, y, theta, GOAL)
    assert math.hypot(x, y) < 0.01
    assert abs(mut.wrap_angle(theta)) < math.radians(1.0)
    # ρ, α, β → 0 (α, β up to the π of the reversing robot; at most 1e-3 rad).
    assert rho < 0.01
    for angle in (alpha, beta):
        assert min(abs(angle), math.pi - abs(angle)) < 1e-3
    # The position is reached well before 30 s: within 1 cm by 15 s.
    assert history[int(15.0 / DT)] < 0.01


def test_random_starts_converge_without_changing_direction():
    rng = np.random.default_rng(0)
    for x, y, theta in rng.uniform([-2, -2, -math.pi], [2, 2, math.pi], (20, 3)):
        forwards = []
        for _ in range(int(20.0 / DT)):
            rho, alpha, beta = mut.polar_coordinates(x, y, theta, GOAL)
            if rho > 1e-6:
                forwards.append(-math.pi / 2 < alpha <= math.pi / 2)
            v, omega = mut.polar_law(rho, alpha, beta, **GAINS)
            x, y, theta = mut.unicycle_step(x, y, theta, v, omega, DT)
        assert math.hypot(x, y) < 1e-3 and abs(mut.wrap_angle(theta)) < 1e-3
        assert len(set(forwards)) == 1  # Strong stability: no reversal on the way.


def test_the_polar_law_is_discontinuous_only_at_the_goal():
    # Near the goal, along two directions, ω has different limits (in α).
    v1, w1 = mut.polar_law(*mut.polar_coordinates(-1e-9, 0.0, 0.0, GOAL), **GAINS)
    v2, w2 = mut.polar_law(*mut.polar_coordinates(0.0, -1e-9, 0.0, GOAL), **GAINS)
    assert abs(v1) < 1e-8 and abs(v2) < 1e-8
    assert abs(w1 - w2) > 1.0
    # Away from it, a small change of pose changes (v, ω) a little.
    a = mut.polar_law(*mut.polar_coordinates(-1.0, 0.3, 0.2, GOAL), **GAINS)
    b = mut.polar_law(*mut.polar_coordinates(-1.0, 0.3 + 1e-7, 0.2, GOAL), **GAINS)
    np.testing.assert_allclose(a, b, atol=1e-5)


@pytest.mark.parametrize("gains, field", [
    (dict(k_rho=0.0, k_alpha=3.0, k_beta=-1.0), "k_rho"),
    (dict(k_rho=1.0, k_alpha=3.0, k_beta=0.5), "k_beta"),
    (dict(k_rho=1.0, k_alpha=0.9, k_beta=-0.1), "k_alpha"),   # k_α − k_ρ ≤ 0.
    (dict(k_rho=1.0, k_alpha=2.0, k_beta=-1.0), "k_alpha"),   # Not strong: −0.30.
    (dict(k_rho=math.nan, k_alpha=3.0, k_beta=-1.0), "k_rho"),
])
def test_bad_polar_gains_are_refused_naming_the_gain(gains, field):
    with pytest.raises(ValueError, match=field):
        mut.check_polar_gains(**gains)
    with pytest.raises(ValueError, match=field):
        mut.polar_law(1.0, 0.1, 0.1, **gains)


def test_weak_gains_pass_when_strong_stability_is_not_asked():
    assert mut.check_polar_gains(1.0, 2.0, -1.0, strong=False) == (1.0, 2.0, -1.0)


@pytest.mark.parametrize("theta, pan, d, l", [(0.3, -0.4, 0.25, 0.0),
                                              (2.5, 1.0, -0.4, 0.1),
                                              (-1.2, 3.0, 0.05, -0.2)])
def test_the_jacobian_matches_finite_differences(theta, pan, d, l):
    def camera(q):  # q = (x, y, θ, q_pan) → (x_C, y_C, φ)
        phi = q[2] + q[3]
        return np.array([q[0] + d * math.cos(q[2]) + l * math.cos(phi),
                         q[1] + d * math.sin(q[2]) + l * math.sin(phi), phi])

    q = np.array([0.1, -0.3, theta, pan])
    J = mut.camera_point_jacobian(theta, pan, d, camera_offset=l)
    h = 1e-6
    for u in np.eye(3):  # (v, ω, q̇_pan) → q̇ = (v cos θ, v sin θ, ω, q̇_pan).
        q_dot = np.array([u[0] * math.cos(theta), u[0] * math.sin(theta), u[1], u[2]])
        numeric = (camera(q + h * q_dot) - camera(q - h * q_dot)) / (2 * h)
        np.testing.assert_allclose(J @ u, numeric, atol=1e-8)
    assert np.linalg.det(J) == pytest.approx(d, abs=1e-14)


def test_the_determinant_is_d_and_vanishes_with_it():
    rng = np.random.default_rng(3)
    for d in (0.5, 0.1, 1e-3, 1e-6, -0.2):
        for theta, pan, l in rng.uniform(-3, 3, size=(5, 3)):
            J = mut.camera_point_jacobian(theta, pan, d, camera_offset=l * 0.1)
            assert np.linalg.det(J) == pytest.approx(d, rel=1e-9, abs=1e-15)
    J0 = mut.camera_point_jacobian(0.7, 0.2, 0.0)
    assert np.linalg.matrix_rank(J0) == 2
    # The lost direction: the camera point cannot move sideways (along y_B).
    sideways = np.array([-math.sin(0.7), math.cos(0.7), 0.0])
    assert np.abs(sideways @ J0).max() < 1e-15


@pytest.mark.parametrize("d, l", [(0.3, 0.0), (-0.25, 0.08)])
def test_the_redundancy_law_makes_the_camera_error_decay_at_the_gain(d, l):
    gain = 1.0
    x, y, theta, pan = 0.0, 0.0, 0.4, -0.2
    goal = np.array([1.0, -0.8, 1.2])  # The camera point's (x, y) and heading.

    def error():
        phi = theta + pan
        e = np.array([x + d * math.cos(theta) + l * math.cos(phi),
                      y + d * math.sin(theta) + l * math.sin(phi), phi]) - goal
        e[2] = mut.wrap_angle(e[2])
        return e

    e0 = error()
    for k in range(1, 501):
        v, omega, pan_rate = mut.redundancy_law(error(), gain, d, theta=theta,
                                                pan=pan, camera_offset=l)
        x, y, theta = mut.unicycle_step(x, y, theta, v, omega, DT)
        pan += pan_rate * DT
        if k % 100 == 0:
            # The discrete e_k = (1 − λ dt)^k e_0 (= exp(−λt) to 1 − 0.5 λ²t dt):
            # exact for the heading, to < 2 % for the position.
            expected = (1.0 - gain * DT) ** k * e0
            np.testing.assert_allclose(error()[2], expected[2], rtol=1e-9)
            np.testing.assert_allclose(error()[:2], expected[:2], rtol=0.02)
            assert math.exp(-gain * k * DT) == pytest.approx((1 - gain * DT) ** k,
                                                             rel=0.03)
    assert np.abs(error()).max() < 0.01
    # The base was not controlled: its heading is far from the camera's goal.
    assert abs(mut.wrap_angle(theta - goal[2])) > 0.5


@pytest.mark.parametrize("kwargs, field", [
    (dict(camera_error=[0.1, 0.0, 0.0], gain=1.0, d=0.0), "d"),
    (dict(camera_error=[0.1, 0.0, 0.0], gain=0.0, d=0.2), "gain"),
    (dict(camera_error=[0.1, 0.0], gain=1.0, d=0.2), "camera_error"),
    (dict(camera_error=[0.1, 0.0, 0.0], gain=1.0, d=math.inf), "d"),
])
def test_bad_redundancy_arguments_are_refused_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"redundancy_law {field}:"):
        mut.redundancy_law(theta=0.0, **kwargs)


def test_a_negative_step_is_refused():
    with pytest.raises(ValueError, match="unicycle_step dt"):
        mut.unicycle_step(0.0, 0.0, 0.0, 1.0, 0.0, -0.1)
