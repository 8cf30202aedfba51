"""Params, Mechanism and ComputedTorque pickle, copy and compare by value, for
multiprocessing, concurrent.futures and Dask; a process pool (spawn) computes the serial
result bit for bit."""

from __future__ import annotations

import copy
import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import asymbot
import asymbot_rs
from asymbot import paper


def _objects():
    p = asymbot.Params(M=0.3, fv2=0.1, I_CE=0.004)
    m = asymbot.Mechanism(p, singular_tol=1e-4)
    return [
        p,
        asymbot.Params.paper(),
        m,
        asymbot.Mechanism(),
        asymbot_rs.Mechanism({"m2": 0.6}),
        asymbot_rs.ComputedTorque(m, "distributed", kp=[100.0, 200.0, 300.0], kd=5.0),
        asymbot_rs.ComputedTorque(asymbot_rs.Mechanism()),
    ]


@pytest.mark.parametrize("obj", _objects(), ids=lambda o: type(o).__qualname__)
def test_round_trips_keep_type_value_and_hash(obj) -> None:
    for back in (pickle.loads(pickle.dumps(obj, protocol=p)) for p in range(2, pickle.HIGHEST_PROTOCOL + 1)):
        assert type(back) is type(obj) and back == obj and hash(back) == hash(obj)
    for back in (copy.copy(obj), copy.deepcopy(obj)):
        assert type(back) is type(obj) and back == obj and hash(back) == hash(obj)
    cloudpickle = pytest.importorskip("cloudpickle")  # what Dask sends
    assert cloudpickle.loads(cloudpickle.dumps(obj)) == obj


def test_the_subclass_comes_back_with_its_params() -> None:
    p = asymbot.Params(m2=0.5)  # I_CE follows m2
    m = pickle.loads(pickle.dumps(asymbot.Mechanism(p, singular_tol=1e-5)))
    assert isinstance(m.params, asymbot.Params) and m.params == p and m.singular_tol == 1e-5
    assert m.params.replace(m2=1.0).I_CE == pytest.approx(2 * p.I_CE)  # still follows its bar
    c = pickle.loads(pickle.dumps(asymbot_rs.ComputedTorque(m, "distributed")))
    assert c.model == "distributed" and c.mechanism == m and type(c.mechanism) is asymbot_rs.Mechanism


def test_equality_is_by_value() -> None:
    a, b = asymbot.Mechanism(asymbot.Params(M=0.2)), asymbot.Mechanism({"M": 0.2})
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a == asymbot_rs.Mechanism({"M": 0.2})  # the same physics, with or without Params
    assert a != asymbot.Mechanism(asymbot.Params(M=0.2), singular_tol=1e-3)
    assert a != asymbot.Mechanism(asymbot.Params(M=0.3)) and a != "Mechanism"
    c = asymbot_rs.ComputedTorque(a, kp=10.0)
    assert c == asymbot_rs.ComputedTorque(b, kp=[10.0, 10.0, 10.0]) and c != asymbot_rs.ComputedTorque(a, kp=11.0)
    assert c != asymbot_rs.ComputedTorque(a, "distributed", kp=10.0)
    # a Params that follows its bars is not one with the same inertia fixed: they differ under replace
    fixed = asymbot.Params(I_CE=asymbot.Params.paper().I_CE)
    assert fixed != asymbot.Params.paper() and fixed.replace(m2=0.6).I_CE != asymbot.Params.paper().replace(m2=0.6).I_CE


def _tau(mech, q, qd, qdd):
    return mech.inverse_dynamics(q, qd, qdd, "distributed")


def test_process_pool_with_spawn_gives_the_serial_result_bit_for_bit() -> None:
    mech = asymbot.Mechanism(asymbot.Params(M=0.25, fc2=0.05, v_eps=0.01))
    s = paper.simulation(2, dt=1e-3)
    serial = _tau(mech, s.q, s.qd, s.qdd)
    chunks = [np.array_split(a, 8) for a in (s.q, s.qd, s.qdd)]
    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as pool:
        parts = list(pool.map(_tau, [mech] * 8, *chunks))
        methods = list(pool.map(mech.inverse_dynamics, *chunks))  # a bound method pickles with its mechanism
    np.testing.assert_array_equal(np.concatenate(parts), serial)
    np.testing.assert_array_equal(np.concatenate(methods), mech.inverse_dynamics(s.q, s.qd, s.qdd))
