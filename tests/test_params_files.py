"""Saving parameters: Params.to_dict, to_toml and from_toml round-trip every field, the
slender-rod inertias keep following their bars unless they were set, and ``asymbot params``
writes a commented file that the commands read back."""

from __future__ import annotations

import tomllib

import pytest

from asymbot import Params, cli
from asymbot.params import FIELD_DOCS, INERTIAS

CASES = {
    "table 1": Params.paper(),
    "one inertia fixed": Params(I_CE=0.004, M=0.3),
    "all fixed": Params(I_AC=1e-3, I_CE=2e-3, I_par=3e-3, fv1=0.5, fc3=0.02, v_eps=0.01, g=-9.81),
    "odd values": Params(L=0.21, l=0.0987654321, a1=0.1 + 0.2, m1=0.0, M=1e-9),
}


@pytest.mark.parametrize("p", CASES.values(), ids=CASES.keys())
def test_round_trips_keep_every_field_and_what_follows_the_bars(p: Params, tmp_path) -> None:
    path = tmp_path / "p.toml"
    text = p.to_toml(path)
    assert path.read_text(encoding="utf-8") == text
    for back in (Params.from_toml(path), Params.from_mapping(p.to_dict()), Params(**p.to_dict())):
        assert back == p
        assert back.as_dict() == p.as_dict()  # every value, bit for bit
        for change in ({"m2": 0.6}, {"m1": 0.9, "a5": 0.3}):
            assert back.replace(**change) == p.replace(**change)
    assert set(tomllib.loads(text)) == set(Params.field_names()) - (p._defaulted & set(INERTIAS))


def test_the_issue_case_follows_the_mass_after_a_round_trip() -> None:
    p = Params.paper()
    assert Params.from_mapping(p.to_dict()).replace(m2=0.6).I_CE == pytest.approx(2 * p.I_CE)
    assert p.to_dict()["I_CE"] is None and p.as_dict()["I_CE"] == p.I_CE
    fixed = Params.from_mapping(p.as_dict())  # as_dict fixes the values: the inertias stay put
    assert fixed.replace(m2=0.6).I_CE == p.I_CE


def test_the_file_states_every_unit_and_is_read_back_by_the_commands(tmp_path, capsys) -> None:
    out = tmp_path / "table1.toml"
    assert cli.main(["params", "--out", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    for name, (unit, _) in FIELD_DOCS.items():
        line = next(ln for ln in text.splitlines() if ln.lstrip("# ").startswith(f"{name} "))
        assert f"# {unit}: " in line, line
        assert line.startswith("# ") == (name in INERTIAS), line  # the rods are commented out
    assert Params.from_toml(out) == Params.paper()
    # edit, pass back, and the commands use it
    edited = out.read_text(encoding="utf-8").replace("M     = 0.0", "M     = 0.5").replace("# I_CE ", "I_CE ")
    out.write_text(edited, encoding="utf-8")
    p = Params.from_toml(out)
    assert p.M == 0.5 and "I_CE" not in p._defaulted and "I_AC" in p._defaulted
    assert cli.main(["params", "--params", str(out)]) == 0
    assert Params.from_mapping(tomllib.loads(capsys.readouterr().out)) == p
    torques = ["torques", "--sim", "1", "--dt", "0.1", "--params", str(out), "--out", str(tmp_path / "t.csv")]
    assert cli.main(torques) == 0
