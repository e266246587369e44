"""lieplan.so3 against scipy's Rotation, an independent implementation (quaternion based),
on 10^5 random inputs each, angles within 1e-9 of 0 and of pi included.

Tolerance 1e-12 (the issue's): both sides are backward stable, so their difference is a few
ulps of the entries (about 1e-15); 1e-12 leaves room for the conditioning of log near pi and
of the Euler angles near gimbal lock, where noted.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

import lieplan
from lieplan import so3

N = 100_000
TOL = 1e-12
rng = np.random.default_rng(0x11E9)


def unit(n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def angles(n):
    """A mix: generic in [0, pi), within 1e-9 of 0, within 1e-9 (down to 1e-12) of pi."""
    a = rng.uniform(0, np.pi, n)
    near0 = rng.random(n) < 0.2
    a[near0] = 10.0 ** rng.uniform(-18, -9, near0.sum())
    a[rng.random(n) < 0.05] = 0.0
    nearpi = rng.random(n) < 0.2
    a[nearpi] = np.pi - 10.0 ** rng.uniform(-12, -9, nearpi.sum())
    return a


def rotvecs(n=N):
    return unit(n) * angles(n)[:, None]


def test_exp_matches_scipy_from_rotvec():
    w = np.concatenate([rotvecs(), unit(1000) * rng.uniform(np.pi, 3 * np.pi, (1000, 1))])
    R = so3.exp(w)
    assert R.shape == (len(w), 3, 3) and R.dtype == np.float64
    assert np.abs(R - Rotation.from_rotvec(w).as_matrix()).max() <= TOL


def test_exp_keeps_leading_shape():
    w = rotvecs(24).reshape(2, 3, 4, 3)
    R = so3.exp(w)
    assert R.shape == (2, 3, 4, 3, 3)
    np.testing.assert_array_equal(R.reshape(-1, 3, 3), so3.exp(w.reshape(-1, 3)))
    assert so3.exp(w[0, 0, 0]).shape == (3, 3)
    assert so3.exp([0.0, 0.0, 0.0]).tolist() == np.eye(3).tolist()


def test_log_matches_scipy_as_rotvec():
    w = rotvecs()
    R = Rotation.from_rotvec(w).as_matrix()
    got = so3.log(R)
    want = Rotation.from_matrix(R).as_rotvec()
    assert got.shape == (N, 3)
    assert np.abs(got - want).max() <= TOL
    assert np.linalg.norm(got, axis=1).max() <= np.pi


def test_log_at_exactly_pi_is_a_principal_log():
    # at pi the two logs ±pi·k are both principal: compare up to that sign, and check that
    # lieplan picks the one whose largest component is positive
    k = unit(1000)
    R = Rotation.from_rotvec(k * np.pi).as_matrix()
    got = so3.log(R)
    want = Rotation.from_matrix(R).as_rotvec()
    diff = np.minimum(np.abs(got - want).max(axis=1), np.abs(got + want).max(axis=1))
    assert diff.max() <= 1e-7  # exp(pi·k) itself is only known to ~1e-16: its angle to ~1e-8
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), np.pi, rtol=0, atol=1e-7)
    assert np.abs(so3.exp(got) - R).max() <= TOL


def test_distance_matches_scipy_magnitude():
    R1 = Rotation.random(N, random_state=1)
    R2 = Rotation.from_rotvec(rotvecs()) * R1
    got = so3.distance(R1.as_matrix(), R2.as_matrix())
    want = (R1.inv() * R2).magnitude()
    assert got.shape == (N,)
    assert np.abs(got - want).max() <= TOL
    # broadcasting one matrix against many
    one = so3.distance(np.eye(3), R2.as_matrix())
    assert np.abs(one - R2.magnitude()).max() <= TOL


def euler_inputs(n=N):
    a = np.column_stack([
        rng.uniform(-np.pi, np.pi, n),
        rng.uniform(-np.pi / 2, np.pi / 2, n),
        rng.uniform(-np.pi, np.pi, n),
    ])
    near = rng.random(n) < 0.1  # within 1e-9 of gimbal lock, and of 0
    a[near, 1] = np.sign(rng.normal(size=near.sum())) * (np.pi / 2 - 10.0 ** rng.uniform(-12, -9, near.sum()))
    zero = rng.random(n) < 0.05
    a[zero] = 10.0 ** rng.uniform(-18, -9, (zero.sum(), 3))
    return a


def test_from_euler_xyz_matches_scipy_intrinsic_xyz():
    a = euler_inputs()
    R = so3.from_euler_xyz(a)
    assert np.abs(R - Rotation.from_euler("XYZ", a).as_matrix()).max() <= TOL


def test_to_euler_xyz_matches_scipy_away_from_gimbal_lock():
    R = Rotation.random(N, random_state=2)
    got = so3.to_euler_xyz(R.as_matrix())
    # the angles are ill-conditioned as cos(b) -> 0 (an error e in R moves a and c by
    # e / cos b): compare them where cos b > 1e-3, and everywhere through the matrix
    b = got[:, 1]
    away = np.cos(b) > 1e-3
    want = R.as_euler("XYZ")
    d = np.abs(got - want)
    d = np.minimum(d, 2 * np.pi - d)  # -pi and pi are the same angle
    assert d[away].max() <= TOL
    assert np.abs(so3.from_euler_xyz(got) - R.as_matrix()).max() <= TOL


def test_to_euler_xyz_round_trips_near_gimbal_lock_and_zero():
    a = euler_inputs()
    R = so3.from_euler_xyz(a)
    back = so3.to_euler_xyz(R)
    assert np.abs(so3.from_euler_xyz(back) - R).max() <= TOL


def end_pairs(count):
    R0 = Rotation.random(count, random_state=3)
    RN = Rotation.from_rotvec(rotvecs(count)) * R0
    return R0, RN


L = np.linspace(0.0, 1.0, 100)


def test_geodesic_matches_scipy_slerp():
    R0, RN = end_pairs(1000)
    worst = 0.0
    for i in range(len(R0)):
        ends = Rotation.from_quat(np.stack([R0[i].as_quat(), RN[i].as_quat()]))
        want = Slerp([0.0, 1.0], ends)(L).as_matrix()
        got = so3.interpolate(R0[i].as_matrix(), RN[i].as_matrix(), L, method="geodesic")
        worst = max(worst, np.abs(got - want).max())
    # at exactly pi the shorter arc is ill-defined (scipy and lieplan may go opposite ways):
    # rotvecs() keeps the relative angle at least 1e-12 away from pi
    assert worst <= TOL, worst


def test_lie_algebra_matches_exp_of_interpolated_logs():
    R0, RN = end_pairs(1000)
    w0, wN = R0.as_rotvec(), RN.as_rotvec()
    worst = 0.0
    for i in range(len(R0)):
        want = Rotation.from_rotvec((1 - L)[:, None] * w0[i] + L[:, None] * wN[i]).as_matrix()
        got = so3.interpolate(R0[i].as_matrix(), RN[i].as_matrix(), L)
        worst = max(worst, np.abs(got - want).max())
    assert worst <= TOL, worst


def test_euler_xyz_matches_scipy_on_unwrapped_angles():
    R0, RN = end_pairs(1000)
    e0, eN = R0.as_euler("XYZ"), RN.as_euler("XYZ")
    away = (np.cos(e0[:, 1]) > 1e-3) & (np.cos(eN[:, 1]) > 1e-3)
    eN = e0 + np.remainder(eN - e0 + np.pi, 2 * np.pi) - np.pi
    tie = np.abs(np.abs(eN - e0) - np.pi).min(axis=1) < 1e-9  # the unwrap is a coin toss
    worst = 0.0
    for i in np.flatnonzero(away & ~tie):
        want = Rotation.from_euler("XYZ", (1 - L)[:, None] * e0[i] + L[:, None] * eN[i]).as_matrix()
        got = so3.interpolate(R0[i].as_matrix(), RN[i].as_matrix(), L, method="euler-xyz")
        worst = max(worst, np.abs(got - want).max())
    assert worst <= TOL, worst


def test_interpolate_shape_and_ends():
    R0, RN = end_pairs(1)
    got = so3.interpolate(R0.as_matrix()[0], RN.as_matrix()[0], np.array([0.0, 0.5, 1.0]))
    assert got.shape == (3, 3, 3)
    assert np.abs(got[0] - R0.as_matrix()[0]).max() <= TOL
    assert np.abs(got[-1] - RN.as_matrix()[0]).max() <= TOL


def test_a_matrix_that_is_not_a_rotation_raises_the_library_message():
    assert issubclass(lieplan.Error, ValueError)
    assert f"{lieplan.Error.__module__}.{lieplan.Error.__name__}" == "lieplan.Error"
    with pytest.raises(lieplan.Error, match=r"^matrix is not a rotation: its determinant is -1\.000000"):
        so3.log(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(lieplan.Error, match=r"^matrix is not orthogonal: \|MᵀM - I\| = .* exceeds the tolerance 1\.0e-3$"):
        so3.to_euler_xyz(np.eye(3) * 1.1)
    with pytest.raises(lieplan.Error, match=r"^matrix entry \[0\]\[1\] is not finite \(NaN\)$"):
        so3.distance(np.eye(3), np.array([[1.0, np.nan, 0], [0, 1, 0], [0, 0, 1]]))
    with pytest.raises(lieplan.Error, match=r"^R0: matrix is not a rotation"):
        so3.interpolate(-np.eye(3), np.eye(3), [0.5])


def test_the_first_bad_pose_of_a_large_batch_is_named():
    R = np.tile(np.eye(3), (100_000, 1, 1))
    R[70_001, 2, 2] = 2.0
    R[90_000, 0, 0] = np.inf
    with pytest.raises(lieplan.Error, match=r"^R\[70001\]: matrix is not orthogonal"):
        so3.log(R)


def test_bad_shapes_and_values_raise_error():
    with pytest.raises(lieplan.Error, match=r"omega must have shape \(\.\.\.,3\), got \[2, 4\]"):
        so3.exp(np.zeros((2, 4)))
    with pytest.raises(lieplan.Error, match=r"rotation vector is not finite"):
        so3.exp([0.0, np.nan, 0.0])
    with pytest.raises(lieplan.Error, match=r'unknown orientation method "slerp"'):
        so3.interpolate(np.eye(3), np.eye(3), [0.0], method="slerp")


def test_inputs_of_other_dtypes_and_orders_are_converted():
    w = rotvecs(10)
    R = so3.exp(w)
    np.testing.assert_array_equal(so3.exp(w.tolist()), R)
    np.testing.assert_array_equal(so3.log(np.asfortranarray(R)), so3.log(R))
    assert so3.exp(w.astype(np.float32)).dtype == np.float64
