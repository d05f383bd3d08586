"""Discovery: what dir() and tab completion show, shell completion of the command, --help."""

from __future__ import annotations

import importlib
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import pinmodel
from pinmodel.cli import _complete_robot, main


def _public_modules() -> list[str]:
    names = []
    for info in pkgutil.walk_packages(pinmodel.__path__, "pinmodel."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return names


def test_pinmodel_lists_its_api_and_modules_only() -> None:
    listed = dir(pinmodel)
    modules = {name.split(".")[1] for name in _public_modules()}
    assert set(listed) == set(pinmodel.__all__) | modules
    assert not {"Any", "TYPE_CHECKING", "np", "annotations"} & set(listed)
    for name in listed:  # each one resolves, modules loaded on first use
        assert getattr(pinmodel, name) is not None


def test_import_pinmodel_does_not_import_pinocchio() -> None:
    code = "import sys, pinmodel; dir(pinmodel); print('pinocchio' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("name", _public_modules())
def test_every_public_module_lists_its_public_names_only(name: str) -> None:
    module = importlib.import_module(name)
    public = set(module.__all__)
    listed = set(dir(module))
    if hasattr(module, "__path__"):  # a package: plus its loaded public submodules
        submodules = {n.rsplit(".", 1)[1] for n in sys.modules if n.startswith(name + ".")}
        assert listed - public <= submodules
    else:
        assert listed == public
    for leaked in ("np", "math", "Any", "annotations", "NDArray", "ArrayLike", "pin"):
        assert leaked not in listed, (name, leaked)
    for entry in public:
        assert hasattr(module, entry), (name, entry)


def test_a_misspelled_module_attribute_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="module 'pinmodel' has no attribute 'robbot'"):
        pinmodel.robbot  # noqa: B018


# -- shell completion ---------------------------------------------------------------------------


def _complete(line: str, tmp_path: Path) -> list[str]:
    """What `pinmodel` answers a shell asking for completions of ``line`` (cursor at its end),
    in a process of its own as a shell runs it (argcomplete's protocol, through a file)."""
    out = tmp_path / "completions"
    env = {
        **os.environ,
        "_ARGCOMPLETE": "1",
        "_ARGCOMPLETE_IFS": "\n",
        "_ARGCOMPLETE_STDOUT_FILENAME": str(out),
        "COMP_LINE": line,
        "COMP_POINT": str(len(line)),
    }
    code = "import sys; from pinmodel.cli import main; sys.exit(main())"
    subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True)
    return out.read_text().split("\n")


def test_completion_of_commands_choices_and_robot_names(tmp_path: Path) -> None:
    assert _complete("pinmodel sim", tmp_path) == ["simulate "]
    assert _complete("pinmodel simulate puma560 --integrator ", tmp_path) == [
        "rk4",
        "euler",
        "adaptive",
    ]
    assert _complete("pinmodel info pu", tmp_path) == ["puma560 "]
    assert set(_complete("pinmodel view example:u", tmp_path)) == {
        "example:ur3",
        "example:ur5",
        "example:ur10",
    }


def test_robot_completer_offers_robot_files_and_directories(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "arm.toml").write_text("")
    (tmp_path / "arm.urdf").write_text("")
    (tmp_path / "arm.txt").write_text("")
    (tmp_path / "arms").mkdir()
    monkeypatch.chdir(tmp_path)
    assert _complete_robot("ar") == ["arm.toml", "arm.urdf", "arms/"]
    assert _complete_robot(f"{tmp_path}/arm.t") == [f"{tmp_path}/arm.toml"]
    assert "two_link_planar" in _complete_robot("two")


@pytest.mark.parametrize("shell", ["bash", "zsh", "fish"])
def test_completion_command_prints_the_shell_code(
    shell: str, capsys: pytest.CaptureFixture[str]
) -> None:
    import argcomplete

    assert main(["completion", shell]) == 0
    assert capsys.readouterr().out == argcomplete.shellcode(["pinmodel"], shell=shell)


# -- help -----------------------------------------------------------------------------------------


def test_simulate_help_shows_every_default_and_what_each_choice_means(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["simulate", "--help"]) == 0
    text = "".join(capsys.readouterr().out.split())  # argparse wraps lines, at hyphens too
    for expected in (
        "(default computed-torque)",
        "pid (independent-joint PID, book sec. 8.3)",
        "pd-gravity (PD plus g(q), sec. 8.5.1)",
        "(default quintic)",
        "trapezoidal velocity profile",
        "(default rk4)",
        "(default report)",
        "(default 1e-3)",
        "(default 20 rad/s)",
        "or the name of one of the robot's configurations",
    ):
        assert "".join(expected.split()) in text, expected


def test_did_you_mean_prefers_a_case_match_and_takes_any_iterable() -> None:
    from pinmodel.errors import did_you_mean

    assert did_you_mean("TOOL", (n for n in ["tool0", "tool"])) == " (did you mean 'tool'?)"
    assert did_you_mean("puma650", iter(["puma560", "ur5"])) == " (did you mean 'puma560'?)"
    assert did_you_mean("zzz", ["puma560"]) == ""
    assert did_you_mean(3, ["puma560"]) == ""


def test_every_robot_and_table_argument_completes_names(tmp_path: Path) -> None:
    for command in ("info", "check", "simulate", "sweep", "view", "urdf2dh"):
        assert "puma560 " in _complete(f"pinmodel {command} pum", tmp_path), command
    for command in ("dh2urdf", "symbolic"):  # DH tables only: no URDF, no Delta
        assert _complete(f"pinmodel {command} pum", tmp_path) == ["puma560 "], command
        assert _complete(f"pinmodel {command} rl5", tmp_path) in ([], [""]), command


def test_symbolic_what_completes_quantities_not_files(tmp_path: Path) -> None:
    from pinmodel import symbolic
    from pinmodel.cli import _SYMBOLIC_WHAT

    assert (*symbolic.QUANTITIES, "base") == _SYMBOLIC_WHAT
    assert set(_complete("pinmodel symbolic puma560 --what ", tmp_path)) == set(_SYMBOLIC_WHAT)
    assert _complete("pinmodel symbolic puma560 --what B,C,t", tmp_path) == ["B,C,tau "]
    # a quantity already in the list is not offered again
    assert "B,C,B" not in _complete("pinmodel symbolic puma560 --what B,C,", tmp_path)
    assert "B,C,g" in _complete("pinmodel symbolic puma560 --what B,C,", tmp_path)


def test_file_options_complete_their_kind_of_file(tmp_path: Path, monkeypatch) -> None:
    for name in ("sweep.toml", "run.npz", "notes.txt"):
        (tmp_path / name).write_text("")
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    assert _complete("pinmodel sweep puma560 --config s", out / "..") == ["sweep.toml "]
    assert _complete("pinmodel view puma560 --trajectory r", out / "..") == ["run.npz "]
