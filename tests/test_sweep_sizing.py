"""A sizing row's ``fits`` (issue 21): None when the Delta gives no motor rating (nothing to
judge), True only when every rating it gives is met, False when one is exceeded.

The ratings are chosen on either side of the notes' cycle on the RL5 Delta (3.5 Hz, 15 g /
30 g, 1 kg: about 19 N m peak and 7.4 N m RMS at the motor, 625 rad/s), so the expected
answer is known without the sizing's own comparison."""

from __future__ import annotations

from pathlib import Path

import pytest

from pinmodel.sweep import Study, sweep

RL5 = Path(__file__).resolve().parents[1] / "robots" / "rl5_delta.toml"


def _delta_with(tmp_path: Path, ratings: str) -> str:
    text = RL5.read_text(encoding="utf-8").replace("gear_ratio = 55", f"gear_ratio = 55\n{ratings}")
    path = tmp_path / "rated_delta.toml"
    path.write_text(text, encoding="utf-8")
    return str(path)


def _rows(robot: str, sets: list[dict]) -> list:
    table = sweep(Study(robot, kind="sizing"), sets=sets, progress=False)
    return [table.iloc[i] for i in range(len(table))]


def test_no_rating_is_no_verdict():
    ok, infeasible = _rows("rl5_delta", [{}, {"cycle_hz": 40.0}])
    assert ok["status"] == "ok"
    assert ok["fits"] is None  # never True: nothing was compared
    assert ok["verdicts"] == ""
    assert infeasible["status"].startswith("infeasible: a quintic stroke pair takes")
    assert infeasible["fits"] is False


@pytest.mark.parametrize(
    ("ratings", "fits", "exceeded"),
    [
        ("peak_torque = 100.0\nrated_torque = 50.0\nmax_speed = 1000.0", True, []),
        ("peak_torque = 100.0", True, []),  # the one rating given is met
        ("peak_torque = 100.0\nrated_torque = 5.0\nmax_speed = 1000.0", False,
         ["RMS torque against rated"]),
        ("max_speed = 300.0", False, ["speed"]),
    ],
    ids=["all met", "one given, met", "rms exceeded", "speed exceeded"],
)  # fmt: skip
def test_fits_only_when_every_given_rating_is_met(tmp_path, ratings, fits, exceeded):
    (row,) = _rows(_delta_with(tmp_path, ratings), [{}])
    assert row["status"] == "ok"
    assert row["fits"] is not None
    assert bool(row["fits"]) is fits
    verdicts = row["verdicts"].split("; ")
    assert len(verdicts) == ratings.count("=")
    assert [v.split(":")[0] for v in verdicts if v.endswith("EXCEEDED")] == exceeded
