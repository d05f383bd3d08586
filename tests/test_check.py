"""`pinmodel check`: the facade against the NumPy reference and the book's identities."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pinmodel.check import cross_validate, load_pair
from pinmodel.cli import main
from pinmodel.library import dh_names
from pinmodel.reference import ReferenceChain

EXAMPLES = ["example:ur5", "example:panda", "kinova", "xarm7", "ur3", "ur10", "z1"]


@pytest.mark.parametrize("name", dh_names() + EXAMPLES)
def test_every_robot_passes(name):
    facade, reference = load_pair(name)
    report = cross_validate(facade, reference, samples=25, seed=1)
    assert report.ok, report.table()
    expected = {"fk", "J", "J_A", "statics by virtual work"}
    if not facade.kinematic_only:
        expected |= {"B", "C", "g", "RNEA", "ABA", "Bdot - 2C skew-symmetric", "ABA(RNEA) = qdd"}
    assert expected <= set(report.quantities)
    assert all(q.samples > 0 for q in report.quantities.values())


def test_check_detects_a_wrong_model():
    """A reference with a different gravity must fail g, RNEA and ABA: the check can fail."""
    facade, reference = load_pair("puma560")
    reference = ReferenceChain(replace(reference.chain, gravity=np.array([0.0, 0.0, -9.0])))
    report = cross_validate(facade, reference, samples=5)
    assert not report.ok
    failed = {q.name for q in report.quantities.values() if not q.ok}
    assert {"g", "RNEA", "ABA"} <= failed, report.table()
    assert "B" not in failed


def test_cli_check(capsys):
    assert main(["check", "two_link_lagrange", "--samples", "10"]) == 0
    out = capsys.readouterr().out
    assert "all quantities within tolerance" in out
    assert "Bdot - 2C skew-symmetric" in out
    assert main(["check", "two_link_lagrange", "--samples", "0"]) == 2


def test_cli_check_unknown_robot(capsys):
    assert main(["check", "no_such_robot"]) == 2
    err = capsys.readouterr().err
    assert "DH tables: " in err
    assert "example:NAME" in err


def test_check_detects_a_wrong_coulomb_sign(monkeypatch):
    """A facade whose Coulomb term has the wrong sign (F_v qd - F_s sgn(qd)) fails the RNEA row
    against the reference, which computes friction on its own (reference.dynamics.friction).

    The row "RNEA = B qdd + C qd + g + friction" cannot catch it: it adds facade.friction on
    its right side (check.py; see issue 10)."""
    from pinmodel.robot import Robot

    def wrong(self, qd):
        return self.F_v * qd - self.F_s * np.sign(qd)

    facade, reference = load_pair("puma560")
    assert np.any(facade.F_s > 0)
    monkeypatch.setattr(Robot, "_friction", wrong)
    report = cross_validate(facade, reference, samples=5)
    failed = {q.name for q in report.quantities.values() if not q.ok}
    assert "RNEA" in failed, report.table()
