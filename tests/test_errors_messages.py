"""Errors that say what went wrong: messages name the input (and in a batch the sample), the
tangent pose is a singularity, the controller refuses a reference it cannot track and
negative gains, and complex input is a TypeError, never a ComplexWarning and a result."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import asymbot
import asymbot_rs
from asymbot_rs import ComputedTorque

HOME = np.array([0.0, np.pi / 4, np.pi / 4])
Z = np.zeros(3)
TANGENT = np.array([0.0, 1e-9, 1e-9])  # the two circles of eq. 1 touch (Table 1)


def test_batch_messages_name_the_sample_and_its_input() -> None:
    m = asymbot.Mechanism()
    q = np.array([HOME, HOME, [0.29, 0.0, 0.0]])
    with pytest.raises(asymbot.WorkspaceError) as e:
        m.inverse_dynamics(q, np.zeros((3, 3)), np.zeros((3, 3)))
    assert str(e.value).startswith("sample 2: q = (0.29, 0, 0): outside the workspace: eq. 1") and e.value.index == 2
    x = np.array([m.forward_kinematics(HOME), [0.0, 0.0, 0.6]])
    with pytest.raises(asymbot.WorkspaceError, match=r"^sample 1: x = \(0, 0, 0\.6\): outside the workspace"):
        m.inverse_kinematics(x)
    with pytest.raises(asymbot.AsymbotError, match=r"^sample 1: qd\[2\] = inf is not finite$"):
        m.bias_forces(np.array([HOME, HOME]), np.array([Z, [0, 0, np.inf]]))
    # numbers are printed readably
    with pytest.raises(asymbot.SingularityError, match=r"^sample 0: q = \(0, 1e-9, 1e-9\): singular configuration: "
                       r"\|det Jx / a2\^2\| = \S+ < tol = 1e-6$"):
        m.inverse_dynamics(TANGENT[None], Z[None], Z[None])


def test_scalar_messages_name_their_input_as_batches_do() -> None:
    m = asymbot.Mechanism()
    with pytest.raises(asymbot.WorkspaceError) as e:
        m.forward_kinematics([0.2345, 0.7, 0.7])
    assert str(e.value) == ("q = (0.2345, 0.7, 0.7): outside the workspace: eq. 1 has no real solution for the two "
                            "RSS limbs (short by 0.0289833 m²)")
    assert e.value.index is None
    with pytest.raises(asymbot.WorkspaceError, match=r"^x = \(0, 0, 0\.6\): outside the workspace"):
        m.inverse_kinematics([0.0, 0.0, 0.6])
    with pytest.raises(asymbot.SingularityError, match=r"^q = \(0, 1e-9, 1e-9\): singular configuration: "):
        m.inverse_dynamics(TANGENT, Z, Z)
    # a non-finite input names itself, as in a batch
    with pytest.raises(asymbot.AsymbotError, match=r"^qd\[2\] = inf is not finite$") as e:
        m.bias_forces(HOME, [0, 0, np.inf])
    assert e.value.index is None


def test_the_tangent_pose_is_a_singularity_not_outside_the_workspace() -> None:
    m = asymbot.Mechanism()
    for q in (TANGENT, Z):
        x = m.forward_kinematics(q)  # the position is defined: the point where the circles touch
        assert np.linalg.norm(x) < 1e-8 and abs(m.margins(q)[0]) < 1e-12
        with pytest.raises(asymbot.SingularityError, match="det Jx"):
            m.inverse_dynamics(q, Z, Z)
    _, ok, code = m.mass_matrix(np.array([HOME, TANGENT]), errors="mask")
    assert ok.tolist() == [True, False] and asymbot_rs.ERROR_CODES[int(code[1])] == "singular_jx"
    with pytest.raises(asymbot.WorkspaceError):  # with q1 > 0 the circles shrink apart: outside
        m.forward_kinematics([0.01, 0.0, 0.0])


@pytest.mark.parametrize(("bad", "error"), [([0.29, np.pi / 4, np.pi / 4], asymbot.WorkspaceError),
                                            (TANGENT, asymbot.SingularityError)])
def test_the_controller_refuses_a_reference_it_cannot_track(bad, error) -> None:
    m = asymbot.Mechanism()
    c = ComputedTorque(m)
    with pytest.raises(error):  # was tau1 = 5953 N for q1_des = 0.29 m
        c.step(HOME, Z, bad, Z, Z)
    ref = np.tile(HOME, (6, 1))
    ref[4] = bad
    with pytest.raises(error, match=r"^sample 4: q_des = \(") as e:
        c.track(m, ref, np.zeros((6, 3)), np.zeros((6, 3)), 1e-3)
    assert e.value.index == 4


@pytest.mark.parametrize("gains", [{"kp": -1.0}, {"kd": [1.0, -2.0, 1.0]}, {"kp": np.nan}, {"kd": np.inf}])
def test_gains_must_be_finite_and_not_negative(gains) -> None:
    with pytest.raises(asymbot.ParameterError, match=r"parameter k[pd] = \S+ must be finite and >= 0"):
        ComputedTorque(asymbot.Mechanism(), **gains)
    ComputedTorque(asymbot.Mechanism(), kp=0.0, kd=[0.0, 1.0, 2.0])  # zero is allowed


COMPLEX = [np.array(HOME, dtype=complex), np.array(HOME, dtype=np.complex64), [0, 0.8, np.complex64(0.8)],
           [0, 0.8, 0.8j], np.tile(HOME, (3, 1)).astype(complex)]


@pytest.mark.parametrize("value", COMPLEX, ids=["complex128", "complex64", "list-np", "list-py", "batch"])
def test_complex_arrays_are_type_errors(value) -> None:
    m = asymbot.Mechanism()
    c = ComputedTorque(m)
    shape = np.shape(value)
    real = np.zeros(shape)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a ComplexWarning would fail the test
        q = HOME * np.ones(shape)
        for call in (lambda: m.forward_kinematics(value), lambda: m.inverse_dynamics(q, value, real),
                     lambda: m.inverse_kinematics(value), lambda: m.joint_rates(q, value),
                     lambda: c.step(HOME, Z, HOME, Z, value) if shape == (3,) else c.track(m, value, real, real, 1e-3)):
            with pytest.raises((TypeError, ValueError)) as e:
                call()
            assert "complex" in str(e.value) or "real number" in str(e.value), str(e.value)


@pytest.mark.parametrize("z", [np.complex128(1e-3), np.complex64(1e-3), 1e-3 + 0j])
def test_complex_scalars_are_refused_too(z) -> None:
    m = asymbot.Mechanism()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for call in (lambda: m.simulate(HOME, Z, np.zeros((2, 3)), z), lambda: asymbot_rs.Mechanism(singular_tol=z),
                     lambda: ComputedTorque(m, kp=z), lambda: asymbot_rs.Mechanism({"M": z}),
                     lambda: ComputedTorque(m).track(m, np.tile(HOME, (2, 1)), np.zeros((2, 3)), np.zeros((2, 3)), z)):
            with pytest.raises((TypeError, ValueError), match="complex|real number"):
                call()
