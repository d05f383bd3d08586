"""The documentation site (docs/): it builds with Sphinx without a single warning, and what its
pages say runs.

* The build: ``python -m sphinx -W --keep-going -b html docs OUT`` in a subprocess (conf.py
  sets ``nitpicky``: every cross-reference must resolve), with the notebooks that
  tests/test_notebooks.py executes (tests/_notebook_run.py: one execution per session, handed
  to the build through ``PINMODEL_DOCS_NOTEBOOKS``, so myst-nb executes nothing), once per
  session (:func:`build_site`; tests/test_docs_offline.py opens the same site in a browser). A
  broken cross-reference, a malformed docstring or a notebook output Sphinx cannot render fails
  the test with Sphinx's messages.
* The pages' code: every ```` ```python ```` block of the pages listed in ``CODE_PAGES`` runs,
  in order, in one namespace per page, and where a ```` ```text ```` block follows it, what the
  block prints must be that text (``-0.`` read as ``0.``, NumPy's column padding ignored).
  Snippets of other libraries would be written as ```` ```py ```` and are not run.
* The file formats page: its sweep files load (the tracking studies on the PUMA 560, the sizing
  study on a Delta) into the runs they announce, and its tables name every setting and
  parameter.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from _notebook_run import executed_all

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
CODE_PAGES = [
    "getting-started.md",
    "conventions.md",
    "coming-from/roboticstoolbox.md",
    "coming-from/pinocchio.md",
    "coming-from/modern-robotics.md",
]
_FENCE = re.compile(r"^```(\S*)\s*$")
_NEGATIVE_ZERO = re.compile(r"-(0\.0*)(?![0-9])")


def _blocks(markdown: str) -> list[tuple[str, str]]:
    """The fenced blocks of a Markdown text, as (language, text), in order."""
    blocks, language, lines = [], None, []
    for line in markdown.splitlines():
        match = _FENCE.match(line)
        if language is None:
            if match and match.group(1):
                language, lines = match.group(1), []
        elif match and not match.group(1):
            blocks.append((language, "\n".join(lines)))
            language = None
        else:
            lines.append(line)
    assert language is None, "unclosed ``` block"
    return blocks


def _normalise(text: str) -> str:
    """The text with -0. read as 0. and NumPy's column padding ignored, line by line."""
    lines = []
    for line in text.strip().splitlines():
        line = _NEGATIVE_ZERO.sub(r"\1", line)
        line = re.sub(r"\s+", " ", line).replace("[ ", "[").replace(" ]", "]").strip()
        lines.append(line)
    return "\n".join(lines)


_built: dict[str, Path | str] = {}
"""The session's build: its output directory, or Sphinx's failure message."""


def build_site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The HTML site, built on the first call of the session; later calls (this module's
    fixture, tests/test_docs_offline.py) return the same directory, or fail with the same
    message."""
    if "site" not in _built:
        runs = executed_all(tmp_path_factory)  # executed once per session, shared with tests
        notebooks = runs[0].executed.parent
        out = tmp_path_factory.mktemp("docs_html")
        doctrees = tmp_path_factory.mktemp("docs_doctrees")
        env = {**os.environ, "PINMODEL_DOCS_NOTEBOOKS": str(notebooks)}
        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "-q",
             "-d", str(doctrees), str(DOCS), str(out)],
            capture_output=True, text=True, env=env, cwd=ROOT, check=False,
        )  # fmt: skip
        seconds = time.perf_counter() - start
        _built["site"] = (
            out
            if proc.returncode == 0
            else f"sphinx-build exited {proc.returncode} after {seconds:.0f} s:\n{proc.stderr}"
        )
    site = _built["site"]
    if isinstance(site, str):
        pytest.fail(site, pytrace=False)
    return site


@pytest.fixture(scope="module")
def built_site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_site(tmp_path_factory)


def test_docs_build_without_warnings(built_site: Path) -> None:
    for page in ("index", "getting-started", "conventions", "formats", "cli", "api/robot"):
        assert (built_site / f"{page}.html").is_file(), page
    cli = (built_site / "cli.html").read_text(encoding="utf-8")
    for command in ("dh2urdf", "urdf2dh", "check", "simulate", "sweep", "info", "view"):
        assert command in cli, f"the CLI reference has no {command!r}"


def test_notebooks_rendered_with_their_plots(
    built_site: Path, tmp_path_factory: pytest.TempPathFactory
) -> None:
    for run in executed_all(tmp_path_factory):
        html = (built_site / "notebooks" / f"{run.source.stem}.html").read_text(encoding="utf-8")
        assert "<iframe" not in html, f"{run.source.name}: a viewer iframe reached the page"
        if run.error is None:  # a failed notebook is test_notebooks.py's failure
            assert "<img" in html, f"{run.source.name}: no figure on its page"


@pytest.mark.parametrize("name", CODE_PAGES)
def test_page_code_runs_and_prints_what_the_page_shows(name: str) -> None:
    blocks = _blocks((DOCS / name).read_text(encoding="utf-8"))
    namespace: dict[str, object] = {"__name__": f"docs:{name}"}
    ran = 0
    for k, (language, code) in enumerate(blocks):
        if language != "python":
            continue
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code, f"{name} block {k + 1}", "exec"), namespace)
        ran += 1
        if k + 1 < len(blocks) and blocks[k + 1][0] == "text":
            assert _normalise(out.getvalue()) == _normalise(blocks[k + 1][1]), (
                f"{name}, block {k + 1}: printed\n{out.getvalue()}"
            )
    assert ran, f"{name} has no python block"


def _section(text: str, title: str) -> str:
    start = text.index(f"\n## {title}")
    end = text.find("\n## ", start + 1)
    return text[start : end if end >= 0 else len(text)]


def test_formats_page_sweep_files(tmp_path: Path) -> None:
    from pinmodel.sweep import PARAMETERS, SIZING_PARAMETERS, Study, load_sweep

    section = _section((DOCS / "formats.md").read_text(encoding="utf-8"), "Sweep files")
    files = [code for language, code in _blocks(section) if language == "toml"]
    assert len(files) == 3
    for k, text in enumerate(files):
        path = tmp_path / f"sweep{k}.toml"
        path.write_text(text, encoding="utf-8")
        sizing = 'kind = "sizing"' in text
        study, sets = load_sweep(path, "rl5_delta" if sizing else "puma560")
        assert study.kind == ("sizing" if sizing else "tracking")
        assert len(sets) == (8 if sizing else 40 if k == 0 else 2), (
            f"block {k + 1}: {len(sets)} sets"
        )
    named = set(re.findall(r"`([a-z_0-9]+)`", section))
    settings = {f for f in Study.__dataclass_fields__} - {"robot", "fixed", "reference"}
    for group, names in (
        ("setting", settings),
        ("parameter", set(PARAMETERS)),
        ("sizing parameter", set(SIZING_PARAMETERS)),
    ):
        missing = sorted(names - named)
        assert not missing, f"formats.md does not describe the sweep {group}s {missing}"
