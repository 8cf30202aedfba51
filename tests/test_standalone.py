"""The compiled module stands on its own: it imports and works without the ``asymbot``
package, owns its exceptions (which ``asymbot.errors`` re-exports), and copies the
parameters it is given."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import asymbot
import asymbot_rs

BLOCKED = textwrap.dedent(
    """
    import importlib.abc, sys

    class Block(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name == "asymbot" or name.startswith("asymbot."):
                raise ImportError(f"{name} is blocked for this test")
            return None

    sys.meta_path.insert(0, Block())
    try:
        import asymbot
    except ImportError:
        pass
    else:
        raise SystemExit("the blocker did not block asymbot")
    import numpy as np
    import asymbot_rs

    m = asymbot_rs.Mechanism()
    x = m.forward_kinematics([0.0, 0.7853981633974483, 0.7853981633974483])
    assert abs(x[2] - 0.319510) < 1e-6, x
    m2 = asymbot_rs.Mechanism({"m2": 0.6})
    assert m2.params["I_CE"] == 0.6 * 0.3**2 / 12
    try:
        m.inverse_dynamics([0.29, 0.0, 0.0], [0, 0, 0], [0, 0, 0])
    except asymbot_rs.WorkspaceError as e:
        assert isinstance(e, ValueError) and e.index is None
        print("WorkspaceError:", e)
    else:
        raise SystemExit("no error for an unreachable q")
    assert not any(k == "asymbot" or k.startswith("asymbot.") for k in sys.modules)
    """
)


def test_asymbot_rs_works_without_the_package() -> None:
    run = subprocess.run([sys.executable, "-c", BLOCKED], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "WorkspaceError: q = (0.29, 0, 0): outside the workspace" in run.stdout


def test_the_package_re_exports_the_cores_exceptions() -> None:
    for name in ("AsymbotError", "ParameterError", "WorkspaceError", "SingularityError"):
        assert getattr(asymbot.errors, name) is getattr(asymbot_rs, name)
        assert getattr(asymbot, name) is getattr(asymbot_rs, name)
        assert issubclass(getattr(asymbot_rs, name), ValueError)
        assert getattr(asymbot_rs, name).__module__ == "asymbot_rs"
    assert issubclass(asymbot_rs.WorkspaceError, asymbot_rs.AsymbotError)


def test_the_mechanism_copies_its_parameters() -> None:
    values = {"m3": 1.0}
    m = asymbot_rs.Mechanism(values)
    tau = m.gravity_forces([0.0, 0.8, 0.8])
    values["m3"] = 100.0  # the caller's object changes; the mechanism does not
    assert m.params["m3"] == 1.0
    np.testing.assert_array_equal(m.gravity_forces([0.0, 0.8, 0.8]), tau)
    p = asymbot.Params(m3=1.0)
    assert asymbot_rs.Mechanism(p).params == asymbot_rs.Mechanism(values | {"m3": 1.0}).params == p.as_dict()


def test_parameters_from_the_core() -> None:
    assert tuple(asymbot_rs.MODELS) == asymbot.mechanism.MODELS == ("lumped", "distributed")
    assert tuple(asymbot_rs.PI_NAMES) == asymbot.params.PI_NAMES
    with pytest.raises(asymbot_rs.ParameterError, match="unknown parameter.*: bogus"):
        asymbot_rs.Mechanism({"bogus": 1.0})
    with pytest.raises(asymbot_rs.ParameterError, match="real number"):
        asymbot_rs.Mechanism({"m1": True})
    with pytest.raises(asymbot_rs.ParameterError, match="m4 = -0.001 must be >= 0"):
        asymbot_rs.complete_params({"m4": -1e-3})
    # a massless bar is physical; a zero-length one is not
    assert asymbot_rs.complete_params({"m1": 0.0, "I_AC": None})["I_AC"] == 0.0
    with pytest.raises(asymbot_rs.ParameterError, match="a1 = 0 must be > 0"):
        asymbot_rs.complete_params({"a1": 0.0})
