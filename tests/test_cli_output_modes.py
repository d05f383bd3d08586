"""The commands' failure exits and output modes, through the command line: a check whose
models disagree exits 1, ``-o -`` is the same text as ``-o FILE``, and ``--seed`` makes a noisy
run reproducible (and another seed gives another run)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import pinmodel
from pinmodel import check
from pinmodel.cli import main
from pinmodel.reference import ReferenceChain
from pinmodel.simulate import load_result


def test_a_check_whose_models_disagree_exits_1(monkeypatch, capsys):
    real = check.load_pair

    def off_by_a_millimetre(robot, **kwargs):
        facade, _ = real(robot, **kwargs)
        table = pinmodel.load_dh("two_link_planar")
        rows = (dataclasses.replace(table.rows[0], a=table.rows[0].a + 1e-3), *table.rows[1:])
        return facade, ReferenceChain.from_dh(dataclasses.replace(table, rows=rows))

    monkeypatch.setattr(check, "load_pair", off_by_a_millimetre)
    assert main(["check", "two_link_planar", "--samples", "3"]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out
    assert "all quantities within tolerance" not in out


def test_a_check_that_agrees_exits_0(capsys):
    assert main(["check", "two_link_planar", "--samples", "3"]) == 0
    assert capsys.readouterr().out.rstrip().endswith("all quantities within tolerance")


@pytest.mark.parametrize(
    ("argv", "suffix"),
    [
        (["dh2urdf", "two_link_planar", "--no-verify"], ".urdf"),
        (["urdf2dh", "example:ur5", "--no-verify"], ".toml"),
        (["symbolic", "two_link_planar", "--what", "B,g"], ".txt"),
        (["symbolic", "two_link_planar", "--what", "g", "--c"], ".c"),
    ],
    ids=lambda a: " ".join(a[:1] + a[-1:]) if isinstance(a, list) else a,
)
def test_dash_is_standard_output_with_the_file_s_text(argv, suffix, tmp_path, capsys):
    assert main([*argv, "-o", "-"]) == 0
    printed = capsys.readouterr().out
    out = tmp_path / f"x{suffix}"
    assert main([*argv, "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == printed
    assert len(printed) > 50


def test_the_seed_makes_a_noisy_run_reproducible(tmp_path, capsys):
    noisy = ["simulate", "two_link_planar", "--duration", "0.05", "--encoder-cpr", "4096",
             "--encoder-noise", "1e-3", "--force"]  # fmt: skip
    runs = {}
    for name, seed in (("a", "7"), ("b", "7"), ("c", "8")):
        assert main([*noisy, "--seed", seed, "-o", str(tmp_path / f"{name}.npz")]) == 0
        runs[name] = load_result(tmp_path / f"{name}.npz")
    capsys.readouterr()
    np.testing.assert_array_equal(runs["a"].q, runs["b"].q)
    np.testing.assert_array_equal(runs["a"].tau, runs["b"].tau)
    assert not np.array_equal(runs["a"].tau, runs["c"].tau)
