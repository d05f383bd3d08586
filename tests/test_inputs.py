"""The inputs contract: one rule per test, each on the public entry points that take the input.

Rules: real data only (complex, boolean, string and object arrays are refused, not truncated);
bool keywords take bools only; scalars are finite reals; seeds are integers >= 0 or a
Generator; arrays returned are fresh (mutating one leaves the caller's input as it was); and
physically absurd masses are refused with a message that says so.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from pinmodel import control, load_dh
from pinmodel.check import cross_validate
from pinmodel.errors import InputError, ModelError
from pinmodel.inertia import MassProperties, check_inertia
from pinmodel.reference import ReferenceChain
from pinmodel.robot import Robot


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


@pytest.mark.parametrize(
    ("value", "kind"),
    [
        (np.array([1 + 1j, 0.5, 0, 0, 0, 0]), "complex"),
        (np.ones(6, dtype=bool), "boolean"),
        ([True] * 6, "boolean"),
        (np.array(["1"] * 6), "string"),
        (np.array([1.0] * 6, dtype=object), "object"),
    ],
)
@pytest.mark.parametrize("method", ["J", "B", "fk"])
def test_non_real_data_is_refused_not_cast(puma, value, kind, method):
    with pytest.raises(InputError, match=rf"q must be numeric \(real numbers\).*{kind} data"):
        getattr(puma, method)(value)


def test_integer_data_is_still_accepted(puma):
    q = np.arange(6)
    assert np.array_equal(puma.B(q), puma.B(q.astype(float)))


@pytest.mark.parametrize("value", ["yes", 0, 1, None, 1.0])
def test_bool_keywords_take_bools_only(puma, value):
    q = np.zeros(6)
    with pytest.raises(InputError, match="local must be True or False"):
        puma.J(q, local=value)
    with pytest.raises(InputError, match="desired must be True or False"):
        control.gravity_feedforward(puma, desired=value)


def test_bool_keyword_true_and_false_give_the_two_frames(puma):
    """J^e = blockdiag(R^T, R^T) J (book eq. 3.87): local=True against the rotated base-frame
    Jacobian, so a swapped branch would fail."""
    q = np.linspace(-0.4, 0.6, 6)
    R = puma.fk(q)[:3, :3]
    J = puma.J(q, local=False)
    J_local = puma.J(q, local=np.True_)
    assert np.abs(J_local - np.vstack([R.T @ J[:3], R.T @ J[3:]])).max() < 1e-12


@pytest.mark.parametrize("q_i", [math.nan, math.inf, "0.3", 1j, True, None])
def test_dh_A_validates_its_scalar(q_i):
    table = load_dh("puma560")
    with pytest.raises(InputError, match="q_2 must be"):
        table.A(2, q_i)
    with pytest.raises(InputError, match="row index"):
        table.A(0, 0.1)


def test_dh_A_accepts_numpy_reals_and_matches_frames():
    table = load_dh("two_link_planar")
    a1 = table.rows[0].a
    A = table.A(1, np.float32(0.5))
    # standard DH, alpha = 0, d = 0: the origin of frame 1 is (a cos q, a sin q, 0)
    assert np.abs(A[:3, 3] - [a1 * math.cos(0.5), a1 * math.sin(0.5), 0.0]).max() < 1e-7


@pytest.mark.parametrize("seed", [-1, 1.5, "0", True])
def test_bad_seeds_are_refused_everywhere(puma, seed):
    with pytest.raises(InputError, match="seed must be an integer >= 0 or a numpy Generator"):
        puma.random_q(seed=seed)
    with pytest.raises(InputError, match="seed must be an integer >= 0"):
        control.Encoder(1000, noise_std=1e-3, seed=seed)
    ref = ReferenceChain.from_dh(load_dh("two_link_planar"))
    with pytest.raises(InputError, match="seed must be an integer >= 0"):
        cross_validate(Robot.load("two_link_planar"), ref, samples=2, seed=seed)


def test_good_seeds_reproduce_and_a_generator_continues(puma):
    a = puma.random_q(3, seed=7)
    assert np.array_equal(a, puma.random_q(3, seed=np.int64(7)))
    gen = np.random.default_rng(7)
    first, second = puma.random_q(3, seed=gen), puma.random_q(3, seed=gen)
    assert np.array_equal(first, a)
    assert not np.array_equal(second, a)
    assert ((a >= puma.lower) & (a <= puma.upper)).all()


def test_to_pinocchio_returns_a_fresh_array(puma):
    q = np.linspace(0.1, 0.6, 6)
    keep = q.copy()
    out = puma.to_pinocchio(q)
    assert out is not q
    assert not np.shares_memory(out, q)
    out[:] = 99.0
    assert np.array_equal(q, keep)


def test_absurd_masses_are_refused_with_the_reason():
    with pytest.raises(ModelError, match=r"mass 1e\+308 kg is above the physical bound 1e\+09"):
        check_inertia(1e308, np.eye(3))
    with pytest.raises(ModelError, match="above the physical bound 1e\\+12 kg m\\^2"):
        check_inertia(1.0, 1e300 * np.eye(3))
    with pytest.raises(ModelError, match="m \\|r_C\\|\\^2 overflows"):
        MassProperties(1e8, [1e160, 0, 0], np.eye(3))
    check_inertia(1e9, np.eye(3))  # the bound itself is accepted


def test_a_non_finite_inertia_matrix_is_called_overflow_not_singular():
    """Built directly in Pinocchio (the loaders now refuse such masses): B(q) overflows."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j1")
    inertia = pin.Inertia(1e300, np.array([1e10, 0.0, 0.0]), np.eye(3))
    model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
    model.addFrame(pin.Frame("ee", joint, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    with pytest.raises(ModelError, match=r"B\(q\) is not finite \(overflow"):
        Robot(model)
