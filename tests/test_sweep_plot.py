"""The plot of a sweep (issue 21): numeric axes along x, the others as categories (one line
each, named in the legend), and a clear error when no run succeeded."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
import pytest

from pinmodel.errors import InputError, PinmodelError
from pinmodel.sweep import Study, plot_sweep, sweep

STUDY = Study("two_link_planar", duration=0.05, q1=(0.3, 0.2), fixed={"tau_max": 5e4})


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def mixed():
    """A grid with a name axis, a list axis and a numeric axis (8 runs, all ok)."""
    axes = {"anti_windup": ["clamp", "none"], "kp": [[3e5, 1.5e5], [1e5, 5e4]],
            "bandwidth": [10.0, 20.0]}  # fmt: skip
    table = sweep(STUDY, axes, progress=False)
    assert (table["status"] == "ok").all()
    return table


def test_names_and_lists_are_categories_and_the_number_is_x(mixed, tmp_path):
    path = tmp_path / "p.png"
    fig = plot_sweep(mixed, path)
    assert path.stat().st_size > 0
    error_axes = fig.axes[0]
    assert error_axes.get_xlabel() == "bandwidth"
    lines = [line for line in error_axes.get_lines() if line.get_label() != "not ok"]
    assert len(lines) == 4  # one per (anti_windup, kp)
    for line in lines:
        assert list(line.get_xdata()) == [10.0, 20.0]
    legend = fig.axes[-1].get_legend()
    assert legend.get_title().get_text() == "one line per anti_windup, kp"
    labels = sorted(t.get_text() for t in legend.get_texts())
    assert labels[0] == "anti_windup=clamp, kp=[100000.0, 50000.0]"
    # each line's points are its runs' figures
    clamp = mixed[(mixed.anti_windup == "clamp") & (mixed.kp == "[100000.0, 50000.0]")]
    line = next(li for li in lines if li.get_label() == labels[0])
    assert list(line.get_ydata()) == clamp.sort_values("bandwidth")["max_error"].tolist()


def test_an_explicit_category_x(mixed):
    fig = plot_sweep(mixed, x="anti_windup")
    assert fig.axes[0].get_xlabel() == "anti_windup"


def test_no_numeric_parameter_to_plot_against():
    table = sweep(STUDY, {"anti_windup": ["clamp", "none"]}, progress=False)
    with pytest.raises(InputError) as info:
        plot_sweep(table)
    assert str(info.value) == (
        "the sweep varies no numeric parameter (only anti_windup: not numbers): nothing to "
        "plot against; give x"
    )


def test_no_run_succeeded():
    sets = [{"kp": 1e9, "kd": 0.0, "ki": 0.0}, {"kp": 1e10, "kd": 0.0, "ki": 0.0}]
    table = sweep(Study("two_link_planar", duration=0.3, q1=(0.5, 0.2)), sets=sets,
                  progress=False)  # fmt: skip
    assert table["status"].tolist() == ["diverged", "diverged"]
    with pytest.raises(PinmodelError) as info:
        plot_sweep(table)
    assert str(info.value) == (
        "no run of the sweep is ok (2 runs: 2 diverged): nothing to plot; the table's status "
        "column says why each run failed"
    )


def test_no_run_succeeded_counts_each_status():
    table = pd.DataFrame({
        "run": [0, 1, 2], "cycle_hz": [1.0, 2.0, 3.0], "fits": [None, None, None],
        "status": ["infeasible: a quintic stroke pair takes ...", "infeasible: ...", "limits"],
    })  # fmt: skip
    with pytest.raises(PinmodelError) as info:
        plot_sweep(table)
    assert str(info.value) == (
        "no run of the sweep is ok (3 runs: 2 infeasible, 1 limits): nothing to plot; the "
        "table's status column says why each run failed"
    )
