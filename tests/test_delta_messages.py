"""The Delta's error messages show indices and values as plain numbers (``p[1, 1]``,
``(3, 2.5)``), never NumPy's reprs (``p[np.int64(1), np.int64(1)]``, ``np.float64(0.0)``),
whatever types the caller passed."""

from __future__ import annotations

import re
from collections.abc import Callable

import numpy as np
import pytest

from pinmodel.delta import Delta, sizing, tracking
from pinmodel.delta.params import DeltaGeometry
from pinmodel.errors import PinmodelError

LAB = Delta(0.2, 0.05, 0.25, 0.6, platform_mass=0.2)
SHORT = Delta(0.2, 0.05, 0.25, 0.1)  # its forearms cannot meet at (1.5, -1.5, 0) rad


CASES: list[tuple[str, Callable[[], object], str]] = [
    (
        "non-finite entry of a batch",
        lambda: LAB.igm(np.array([[0.0, 0.0, -0.5], [0.0, np.nan, -0.5]])),
        r"p must be finite; p\[1, 1\] = nan",
    ),
    (
        "unreachable row of a batch",
        lambda: LAB.igm(np.array([[0.0, 0.0, -0.5], [3.0, 0.0, -0.5]])),
        r"p\[1\] = \(3, 0, -0.5\) m is outside the workspace: arm \d",
    ),
    (
        "unassembled row of a batch",
        lambda: SHORT.check_assembly(np.array([[2.0, 2.0, 2.0], [1.5, -1.5, 0.0]]), "path"),
        r"path\[1\] = \[1.5, -1.5, 0\] rad cannot be assembled",
    ),
    (
        "unassembled row, the DGM's own message",
        lambda: SHORT.dgm(np.array([[2.0, 2.0, 2.0], [1.5, -1.5, 0.0]])),
        r"theta\[1\] = ",
    ),
    (
        "a sensor pair of NumPy numbers",
        lambda: tracking._sensors([(np.int64(4000), np.float64(2.5))]),
        r"integers; got \(4000, 2.5\)$",
    ),
    (
        "a NumPy cycle count",
        lambda: tracking.tracking_study(LAB, cycles=np.int64(0)),
        r"cycles must be an integer >= 1, got 0$",
    ),
    (
        "NumPy azimuths",
        lambda: DeltaGeometry(
            0.2, 0.05, 0.25, 0.6, azimuths=(np.float64(0.0), np.float64(0.0), 1.0)
        ),
        r"distinct directions, got \(0.0, 0.0, 1.0\)$",
    ),
    (
        "a NumPy payload",
        lambda: LAB.g([0.3, 0.3, 0.3], payload=np.float64(-1.0)),
        r"got -1.0$",
    ),
    (
        "a NumPy cycle rate",
        lambda: sizing.feasibility(cycle_hz=np.float64(0.0)),
        r"cycle_hz must be a finite number > 0, got 0.0$",
    ),
    (
        "a NumPy workspace spacing",
        lambda: LAB.workspace(np.float64(-0.01)),
        r"got -0.01$",
    ),
    (
        "NumPy Baumgarte gains",
        lambda: LAB.multibody.set_baumgarte(np.float64(-1.0), 0.0),
        r"Baumgarte Kp must be a finite number >= 0, got -1.0$",
    ),
]


@pytest.mark.parametrize(("what", "call", "message"), CASES, ids=[c[0] for c in CASES])
def test_messages_show_plain_numbers(what: str, call: Callable[[], object], message: str) -> None:
    with pytest.raises(PinmodelError) as info:
        call()
    text = str(info.value)
    assert "np." not in text, text
    assert "int64" not in text, text
    assert "float64" not in text, text
    assert re.search(message, text), text
