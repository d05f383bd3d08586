"""How the library resolves a robot's name (pinmodel.library): the messages for names it does
not know (with the closest name and the whole list), paths against names, and the
--allow-nonphysical choice carried to what the name designates (a DH table, a URDF)."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

import pinmodel
from pinmodel import library
from pinmodel.errors import ModelError, NonPhysicalInertiaWarning, NotFoundError
from pinmodel.robot import Robot

DATA = Path(__file__).parent / "data"


def test_the_module_lists_its_public_names_only():
    assert dir(library) == sorted(library.__all__)


def test_a_misspelled_table_gets_the_closest_name_and_the_list():
    with pytest.raises(NotFoundError) as info:
        pinmodel.load_dh("puma56")
    assert str(info.value) == (
        "no DH table file or library robot 'puma56' (did you mean 'puma560'?); library robots: "
        + ", ".join(library.dh_names())
    )


def test_a_misspelled_delta_gets_the_whole_list():
    with pytest.raises(NotFoundError) as info:
        library.resolve_delta("rl6_delta")
    assert str(info.value).endswith(f"library Deltas: {', '.join(library.delta_names())}")
    assert ", " in ", ".join(library.delta_names())  # two Deltas at least: the list is joined


def test_a_path_is_never_read_as_a_library_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no file named puma560 here
    assert library.resolve_dh("puma560").name == "puma560.toml"
    with pytest.raises(NotFoundError, match="no DH table file or library robot 'puma560'"):
        library.resolve_dh(Path("puma560"))


@pytest.mark.parametrize("name", ["not_psd.toml", "triangle.toml"])
def test_allow_nonphysical_reaches_a_dh_table(name):
    path = str(DATA / "bad_dh" / name)
    with pytest.raises(ModelError):
        library.resolve_robot(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        spec = library.resolve_robot(path, allow_nonphysical=True)
    assert spec.kind == "dh"
    assert any(issubclass(w.category, NonPhysicalInertiaWarning) for w in caught)


def test_allow_nonphysical_reaches_a_urdf(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text(
        '<robot name="bad"><link name="base"/><link name="l1"><inertial><mass value="1"/>'
        '<inertia ixx="1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        "</robot>"
    )  # ixx > iyy + izz: the triangle inequality fails
    with pytest.raises(ModelError):
        Robot.from_spec(library.resolve_robot(str(bad)))
    spec = library.resolve_robot(str(bad), allow_nonphysical=True)
    assert spec.allow_nonphysical is True
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = Robot.from_spec(spec)
    assert robot.n == 1
    assert any(issubclass(w.category, NonPhysicalInertiaWarning) for w in caught)
