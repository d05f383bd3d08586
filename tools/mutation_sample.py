#!/usr/bin/env python3
"""Mutation testing of a random sample of a module's mutants, through a fork server.

A module such as ``pinmodel.sweep`` has a thousand mutants or more, and ``mutmut run`` on all of
them takes hours on the development machine. A random sample of 60 to 100 of them estimates the
module's mutation score, with a confidence interval, in minutes, and lists surviving mutants to
write tests for. Usage, from the repository root (or anywhere: the script changes to it)::

    .venv/bin/python tools/mutation_sample.py 'pinmodel.sweep*' -n 80 --seed 0
    .venv/bin/python tools/mutation_sample.py src/pinmodel/delta -n 80 --out /tmp/delta.json
    .venv/bin/python tools/mutation_sample.py --show 'pinmodel.sweep.x_run__mutmut_3'
    .venv/bin/python tools/mutation_sample.py --show-survivors /tmp/delta.json

How it works:

1. *Prepare* (a subprocess, skipped with ``--no-prepare``): mutmut 3's own mutant generation
   and stats run, as the first steps of ``mutmut run`` do them: the mutated copy of ``src`` in
   ``mutants/`` (one trampolined function per mutant, chosen at call time by the active mutant's
   name) and ``mutants/mutmut-stats.json``, the tests that call each function and their
   durations. Both are incremental: an unchanged module and unchanged tests cost nothing.
2. *Sample*: the mutant names of the modules that the patterns match (a glob on mutant names
   like ``'pinmodel.sweep*'``, a module name, or a file or folder under ``src``), sorted, and
   ``random.Random(seed).sample`` of N of them. The mutants run in the sample's order, so the
   results of a run stopped early (Ctrl-C, ``--max-minutes``) are still a random sample.
3. *Fork server*: this process imports pytest, NumPy, Pinocchio and the mutated package from
   ``mutants/`` once, and collects the covering test files once (``--collect-only``), then forks
   one child per job. A child selects its mutant (mutmut's ``set_mutant_under_test``) and runs
   ``pytest.main`` on the covering tests' files, keeping only the covering node ids (compared
   as strings, never parsed or passed through a shell: ids with spaces and brackets are safe),
   fastest test first, with ``-x``. Before the mutants, mutmut's forced-fail check
   (the trampolines are live). The clean check: the first time a test kills a mutant, it runs
   alone without one; a test that fails there too (work in progress elsewhere in the tree)
   would "kill" every mutant it covers, so it is left out, listed, and its mutants run again.
   ``PINMODEL_THREADS=1``: an OpenMP pool created before a fork hangs the children. The
   children's ``PYTHONPATH`` starts with ``mutants/src``, so that a test's subprocess (``python
   -m pinmodel.cli ...``) runs the mutant too (mutmut's stats cannot see such a subprocess, so
   it only helps where an in-process test covers the function as well).
4. *Verdicts*: killed (a test failed), timeout (the child ran past ``--timeout-factor`` times
   its tests' stats-run time plus ``--timeout-constant`` seconds, 5 and 60 by default, and was
   killed: counts as killed, reported separately; the stats time leaves out collection and
   fixtures, which the constant covers), crashed (died of a signal: counts as killed), survived, no
   tests (no test calls the function: counts as survived, as in mutmut's score), and error (the
   runner, not the mutant: exit code 2 or 4 of pytest, left out of the score). The score is
   ``(killed + timeout + crashed) / (that + survived + no tests)`` with a Wilson 95 % interval.

The results are written after every mutant as JSON (``--out``; default
``mutants/samples/<pattern>-n<N>-seed<seed>.json``); ``--resume`` keeps the finished mutants of
an earlier run of the same sample. Child logs are in the folder beside it (``<out>.logs/``).
"""

from __future__ import annotations

import argparse
import contextlib
import fnmatch
import importlib
import json
import math
import os
import random
import re
import signal
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
Z_95 = 1.959963984540054  # the standard normal's 97.5 % quantile

# pytest's exit codes (pytest.ExitCode) and what they mean for a mutant
VERDICT_BY_EXIT_CODE = {0: "survived", 1: "killed", 3: "killed", 5: "no tests"}
DETECTED = ("killed", "timeout", "crashed")
UNDETECTED = ("survived", "no tests")
VERDICTS = (*DETECTED, *UNDETECTED, "error")


@dataclass
class Job:
    """One child: a mutant (or "" for the clean run, "fail" for the forced-fail check)."""

    label: str
    mutant: str
    tests: list[str]
    timeout: float = 0.0
    exitfirst: bool = True


@dataclass
class Outcome:
    """What a child did: its pytest exit code (or signal), its first failing tests, its time."""

    exit_code: int | None
    signal: int | None
    timed_out: bool
    seconds: float
    failed: list[str] = field(default_factory=list)
    ran: int = 0


def wilson_interval(successes: int, trials: int, z: float = Z_95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    ``(p + z^2/2n -+ z sqrt(p (1 - p)/n + z^2/4n^2)) / (1 + z^2/n)`` with ``p = successes/n``.
    """
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    denominator = 1 + z * z / trials
    centre = p + z * z / (2 * trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials))
    return max(0.0, (centre - half) / denominator), min(1.0, (centre + half) / denominator)


# --------------------------------------------------------------------------------------------
# mutmut: generation, stats, names, diffs


def prepare(max_children: int) -> None:
    """Generate the mutants and collect the stats, as the first steps of ``mutmut run`` do.

    One change: mutmut's stats run stops at the first failing test (``-x``) and then gives up,
    so that one test broken by work in progress elsewhere in the tree stops every measurement.
    Here the stats run goes through every test and keeps the stats of a failing run; the clean
    run of each sample then leaves the failing tests out, and lists them.
    """
    import mutmut.__main__ as mutmut_main
    from mutmut.__main__ import collect_or_load_stats, create_mutants, store_lines_covered_by_tests
    from mutmut.configuration import config, get_mutants_dir
    from mutmut.mutation.trampoline import set_dependency_tracking_depth, set_mutant_under_test
    from mutmut.runners.harness import PytestRunner, collected_test_names
    from mutmut.state import state
    from mutmut.stats import save_stats
    from mutmut.utils.file_utils import copy_also_copy_files, copy_src_dir, setup_source_paths
    from mutmut.workers.isolation import get_mutant_runner

    regular_run = PytestRunner._pytest_args_regular_run

    def without_exitfirst(self: PytestRunner, tests: Any) -> list[str]:
        return [arg for arg in regular_run(self, tests) if arg != "-x"]

    def run_stats_collection(runner: Any, tests: Any = None) -> None:
        tests = list(tests or [])  # none: all of them
        set_mutant_under_test("stats")
        set_dependency_tracking_depth(config().dependency_tracking_depth)
        start = time.process_time()
        code = runner.collect_stats(tests)
        if code not in (0, 1) or not collected_test_names():
            sys.exit(f"mutmut's stats run failed: pytest exit code {code}")
        if code == 1:
            print("warning: some tests failed in the stats run (the samples leave them out)")
        if not tests:
            state().stats_time = time.process_time() - start
        save_stats()

    PytestRunner._pytest_args_regular_run = without_exitfirst  # type: ignore[method-assign]
    mutmut_main.run_stats_collection = run_stats_collection
    set_mutant_under_test("mutant_generation")
    config()
    get_mutants_dir().mkdir(parents=True, exist_ok=True)
    copy_src_dir()
    copy_also_copy_files()
    setup_source_paths()
    store_lines_covered_by_tests()
    generated = create_mutants(max_children)
    print(f"mutants: {generated.mutated} files mutated, {generated.unmodified} unchanged")
    collect_or_load_stats(
        get_mutant_runner(max_children),
        mutants_caught_by_type_checker={},
        apply_config_invalidation=True,
    )
    set_mutant_under_test("")


def run_prepare(max_children: int, log: Path) -> None:
    """Run :func:`prepare` in a subprocess (it runs the test suite), its output in ``log``."""
    log.parent.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    print(f"preparing mutants and stats (mutmut), log in {log} ...", flush=True)
    command = [sys.executable, str(Path(__file__).resolve()), "--prepare-only"]
    command += ["--jobs", str(max_children)]
    with log.open("w") as out:
        code = subprocess.call(command, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT)
    if code != 0:
        tail = log.read_text(errors="replace")[-4000:]
        sys.exit(f"{tail}\nmutmut's preparation failed (exit code {code}); see {log}")
    print(f"    done in {time.monotonic() - start:.0f} s", flush=True)


def _module_of_path(path: Path) -> str:
    parts = list(path.with_suffix("").parts)
    if parts and parts[0] == "src":
        parts = parts[1:]
    if parts and parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _matches(key: str, path: Path, pattern: str) -> bool:
    if "/" in pattern or pattern.endswith(".py"):  # a file, a folder or a glob of them
        text = pattern.rstrip("/")
        return fnmatch.fnmatch(str(path), text) or Path(text) in path.parents
    if any(ch in pattern for ch in "*?["):  # a glob on mutant names, like mutmut run's
        return fnmatch.fnmatch(key, pattern)
    module = key.partition("__mutmut_")[0].rpartition(".")[0]  # a module (or package) name
    return module == pattern or module.startswith(pattern + ".")


def find_mutants(patterns: list[str]) -> dict[str, str]:
    """The mutant names that the patterns match, with their source files."""
    from mutmut.mutation.data import SourceFileMutationData
    from mutmut.utils.file_utils import walk_mutatable_files

    found: dict[str, str] = {}
    for path in walk_mutatable_files():
        data = SourceFileMutationData(path=path)
        data.load()
        for key in data.exit_code_by_key:
            if any(_matches(key, path, pattern) for pattern in patterns):
                found[key] = str(path)
    return found


def show(names: list[str]) -> None:
    """Print each mutant's diff (``mutmut show``)."""
    from mutmut.mutation.diff_apply import find_mutant, get_diff_for_mutant

    for name in names:
        data = find_mutant(name)
        print(f"# {name} ({data.path})")
        print(get_diff_for_mutant(name, path=data.path))


# --------------------------------------------------------------------------------------------
# the fork server


class _Collector:
    """pytest plugin: the node ids that a --collect-only run selects."""

    def __init__(self) -> None:
        self.ids: set[str] = set()
        self.deselected: set[str] = set()

    def pytest_collection_modifyitems(self, items: list[Any]) -> None:
        self.ids |= {item.nodeid for item in items}

    def pytest_deselected(self, items: list[Any]) -> None:
        self.deselected |= {item.nodeid for item in items}


class _Recorder:
    """pytest plugin: the failing node ids and the number of tests run."""

    def __init__(self) -> None:
        self.failed: list[str] = []
        self.ran = 0

    def pytest_runtest_logreport(self, report: Any) -> None:
        if report.when == "call":
            self.ran += 1
        if report.failed and report.nodeid not in self.failed:
            self.failed.append(report.nodeid)


class _Select:
    """pytest plugin: of the collected tests, the given node ids, in the given order.

    Collecting the test files and selecting here is much faster than hundreds of node ids on
    pytest's command line (seconds a mutant), and no id is parsed, whatever its characters.
    """

    def __init__(self, tests: list[str]) -> None:
        self.order = {test: i for i, test in enumerate(tests)}

    def pytest_collection_modifyitems(self, config: Any, items: list[Any]) -> None:
        chosen = [item for item in items if item.nodeid in self.order]
        dropped = [item for item in items if item.nodeid not in self.order]
        chosen.sort(key=lambda item: self.order[item.nodeid])
        if dropped:
            config.hook.pytest_deselected(items=dropped)
        items[:] = chosen


def _redirect_output(log: Path) -> None:
    fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    sys.stdout.flush()
    sys.stderr.flush()
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)


class ForkServer:
    """Imports the mutated package and the tests once, then forks a child per job."""

    def __init__(self, mutants_dir: Path, pytest_args: list[str], logs: Path) -> None:
        self.mutants_dir = mutants_dir
        self.pytest_args = ["--rootdir=.", "-p", "no:randomly", "-p", "no:random-order"]
        self.pytest_args += pytest_args
        self.logs = logs
        self.logs.mkdir(parents=True, exist_ok=True)

    def start(self, modules: list[str], test_files: list[str]) -> set[str]:
        """Import everything once; returns the node ids that the test files have now."""
        from mutmut.utils.file_utils import setup_source_paths

        setup_source_paths()  # mutants/src first on sys.path, src off it
        # and in the Python subprocesses that tests start (``python -m pinmodel.cli``): they
        # import the mutated package too, and take the mutant from MUTANT_UNDER_TEST
        mutated = str((self.mutants_dir / "src").resolve())
        os.environ["PYTHONPATH"] = os.pathsep.join(
            [mutated, *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))]
        )
        os.chdir(self.mutants_dir)
        import numpy  # noqa: F401
        import pinocchio  # noqa: F401
        import pytest

        import pinmodel

        where = Path(pinmodel.__file__).resolve()
        if self.mutants_dir.resolve() not in where.parents:
            sys.exit(f"pinmodel was imported from {where}, not from {self.mutants_dir}")
        for module in modules:
            try:
                importlib.import_module(module)
            except Exception as error:  # the tests will show it, the verdicts too
                print(f"warning: importing {module}: {error!r}")
        collector = _Collector()
        saved = os.dup(1), os.dup(2)
        _redirect_output(self.logs / "collect.log")
        try:
            code = pytest.main(
                [*self.pytest_args, "--collect-only", "-q", *test_files], [collector]
            )
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
        if code not in (0, 5):
            print(f"warning: collecting the tests gave exit code {int(code)}: see collect.log")
        return collector.ids - collector.deselected

    def _child(self, job: Job, result: Path, log: Path) -> None:
        code = 70  # EX_SOFTWARE: the runner itself failed
        try:
            os.setpgid(0, 0)  # a group of its own: a timeout kills the test's subprocesses too
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            _redirect_output(log)
            import pytest
            from mutmut.mutation.trampoline import set_mutant_under_test

            set_mutant_under_test(job.mutant)
            recorder = _Recorder()
            args = [*self.pytest_args, "-q", "--tb=short", *(["-x"] if job.exitfirst else [])]
            files = list(dict.fromkeys(test.split("::", 1)[0] for test in job.tests))
            code = int(pytest.main([*args, *files], [recorder, _Select(job.tests)]))
            result.write_text(json.dumps({"failed": recorder.failed[:20], "ran": recorder.ran}))
        except BaseException:
            traceback.print_exc()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)

    def run(self, jobs: list[Job], parallel: int, done: Any, deadline: float | None) -> bool:
        """Run the jobs, ``parallel`` at a time, calling ``done(job, outcome)`` for each.

        Returns False when it stopped early: on Ctrl-C the running children are killed; past
        the deadline they finish, and no new mutant starts. ``done`` may add jobs to ``jobs``.
        """
        pending = jobs  # the caller's list: ``done`` may add to it
        stopping = False
        running: dict[int, tuple[Job, float, Path, Path]] = {}
        try:
            while pending or running:
                if deadline is not None and time.monotonic() > deadline and not stopping:
                    print("stopping: --max-minutes reached (running mutants finish)", flush=True)
                    stopping = True
                while pending and len(running) < parallel:
                    job = pending.pop(0)
                    if stopping and job.mutant != "":  # a clean check still runs
                        continue
                    slug = re.sub(r"[^\w.-]", "_", job.label)[:150]
                    result, log = self.logs / f"{slug}.json", self.logs / f"{slug}.log"
                    result.unlink(missing_ok=True)
                    pid = os.fork()
                    if pid == 0:
                        self._child(job, result, log)
                    running[pid] = (job, time.monotonic(), result, log)
                if not running:
                    continue
                # WNOWAIT: the finished child stays a zombie, its process group id taken, until
                # the group (whatever the tests left running) has been killed
                info = os.waitid(os.P_ALL, 0, os.WEXITED | os.WNOHANG | os.WNOWAIT)
                if info is None:
                    now = time.monotonic()
                    for child, (job, started, _, _) in list(running.items()):
                        if now - started > job.timeout:
                            self._kill(child)
                            os.waitpid(child, 0)
                            running.pop(child)
                            done(job, Outcome(None, None, True, now - started))
                    time.sleep(0.05)
                    continue
                pid = info.si_pid
                if pid in running:
                    self._kill(pid)
                _, status = os.waitpid(pid, 0)
                if pid not in running:
                    continue
                job, started, result, _ = running.pop(pid)
                seconds = time.monotonic() - started
                details = json.loads(result.read_text()) if result.exists() else {}
                outcome = Outcome(
                    exit_code=os.WEXITSTATUS(status) if os.WIFEXITED(status) else None,
                    signal=os.WTERMSIG(status) if os.WIFSIGNALED(status) else None,
                    timed_out=False,
                    seconds=seconds,
                    failed=details.get("failed", []),
                    ran=details.get("ran", 0),
                )
                done(job, outcome)
        except KeyboardInterrupt:
            print("stopping: interrupted", flush=True)
            return False
        finally:
            for child in list(running):
                self._kill(child)
                os.waitpid(child, 0)
        return not stopping

    @staticmethod
    def _kill(pid: int) -> None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pid, signal.SIGKILL)


# --------------------------------------------------------------------------------------------
# the sample


def verdict(outcome: Outcome) -> str:
    if outcome.timed_out:
        return "timeout"
    if outcome.signal is not None:
        return "crashed"
    return VERDICT_BY_EXIT_CODE.get(outcome.exit_code or 0, "error")


def summarise(results: dict[str, dict[str, Any]]) -> dict[str, Any]:
    counts = {name: 0 for name in VERDICTS}
    for entry in results.values():
        counts[entry["verdict"]] += 1
    detected = sum(counts[name] for name in DETECTED)
    scored = detected + sum(counts[name] for name in UNDETECTED)
    low, high = wilson_interval(detected, scored)
    return {
        "counts": counts,
        "score": detected / scored if scored else None,
        "interval_95": [low, high],
        "scored": scored,
        "survivors": sorted(k for k, v in results.items() if v["verdict"] in UNDETECTED),
    }


def report(data: dict[str, Any]) -> None:
    summary = data["summary"]
    counts = summary["counts"]
    done = sum(counts.values())
    minutes = data["seconds"] / 60
    print()
    print(f"{', '.join(data['patterns'])}: {done} of {data['sampled']} sampled mutants run")
    print(
        f"    (population {data['population']}, seed {data['seed']}), {minutes:.1f} min, ", end=""
    )
    print(f"{done / minutes if minutes else 0:.1f} mutants/min")
    print("    " + ", ".join(f"{name} {counts[name]}" for name in VERDICTS))
    if summary["score"] is not None:
        low, high = summary["interval_95"]
        print(
            f"    score {summary['score']:.1%} (killed + timeout + crashed of {summary['scored']}),"
            f" Wilson 95 % interval [{low:.1%}, {high:.1%}]"
        )
    if data["clean_failures"]:
        print(f"    tests that fail without a mutant, left out: {data['clean_failures']}")
    if data["stale_tests"]:
        print(f"    {data['stale_tests']} covering tests are gone since the stats run (re-prepare)")
    for name in summary["survivors"]:
        print(f"    {data['results'][name]['verdict']}: {name}")
    errors = [k for k, v in data["results"].items() if v["verdict"] == "error"]
    for name in errors:
        print(f"    error (see its log): {name}")


def _write(path: Path, data: dict[str, Any]) -> None:
    data["summary"] = summarise(data["results"])
    temporary = path.with_suffix(".tmp")
    temporary.write_text(json.dumps(data, indent=1, ensure_ascii=False))
    temporary.replace(path)


def sample(args: argparse.Namespace) -> int:
    from mutmut.configuration import config, get_mutants_dir

    mutants_dir = ROOT / get_mutants_dir()
    if not args.no_prepare:
        run_prepare(args.jobs, mutants_dir / "samples" / "prepare.log")
    population = find_mutants(args.patterns)
    if not population:
        print(f"no mutants match {args.patterns} (is the module in [tool.mutmut] only_mutate?)")
        return 2
    names = random.Random(args.seed).sample(sorted(population), min(args.n, len(population)))
    stats = json.loads((mutants_dir / "mutmut-stats.json").read_text())
    tests_by_function: dict[str, list[str]] = stats["tests_by_mangled_function_name"]
    duration: dict[str, float] = stats["duration_by_test"]

    slug = re.sub(r"[^\w.-]+", "_", "+".join(args.patterns)).strip("_")
    out = (
        Path(args.out)
        if args.out
        else mutants_dir / "samples" / f"{slug}-n{args.n}-seed{args.seed}.json"
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, Any]] = {}
    previous_seconds = 0.0
    if args.resume and out.exists():
        previous = json.loads(out.read_text())
        results = {k: v for k, v in previous.get("results", {}).items() if k in names}
        previous_seconds = previous.get("seconds", 0.0) if results else 0.0
        print(f"resuming: {len(results)} of {len(names)} mutants already run")

    covering = {
        n: sorted(set(tests_by_function.get(n.partition("__mutmut_")[0], []))) for n in names
    }
    test_files = sorted({t.split("::", 1)[0] for tests in covering.values() for t in tests})
    print(f"{len(population)} mutants match; sample of {len(names)} (seed {args.seed}),")
    count = len({t for tests in covering.values() for t in tests})
    print(f"    covered by {count} tests in {len(test_files)} files")
    if args.dry_run:
        for name in names:
            seconds = sum(duration.get(t, 0.0) for t in covering[name])
            print(f"    {name}: {len(covering[name])} tests, {seconds:.1f} s")
        return 0

    server = ForkServer(mutants_dir, list(config().pytest_add_cli_args), Path(f"{out}.logs"))
    modules = sorted({_module_of_path(Path(population[name])) for name in names})
    collected = server.start(modules, test_files)
    stale = {t for tests in covering.values() for t in tests if t not in collected}
    covering = {n: [t for t in tests if t in collected] for n, tests in covering.items()}

    def timeout_of(tests: list[str]) -> float:
        return (
            args.timeout_factor * sum(duration.get(t, 0.0) for t in tests) + args.timeout_constant
        )

    start = time.monotonic()
    data: dict[str, Any] = {
        "patterns": args.patterns,
        "seed": args.seed,
        "population": len(population),
        "sampled": len(names),
        "names": names,
        "stale_tests": len(stale),
        "clean_failures": [],
        "seconds": 0.0,
        "results": results,
    }

    # the forced-fail check: every test must fail when the trampolines raise
    todo = [n for n in names if n not in results]
    probe = min(
        (t for n in todo for t in covering[n]), key=lambda t: duration.get(t, 0.0), default=None
    )
    if probe is not None:
        checks: list[Outcome] = []
        check = Job("forced-fail", "fail", [probe], timeout_of([probe]))
        server.run([check], 1, lambda job, outcome: checks.append(outcome), None)
        if not checks or verdict(checks[0]) != "killed":
            print(f"the forced-fail check did not fail ({checks}): the trampolines are not active")
            return 1

    def record(job: Job, outcome: Outcome) -> None:
        results[job.mutant] = {
            "verdict": verdict(outcome),
            "exit_code": outcome.exit_code,
            "signal": outcome.signal,
            "seconds": round(outcome.seconds, 2),
            "tests": len(job.tests),
            "killed_by": outcome.failed[:1],
            "ran": outcome.ran,
            "file": population[job.mutant],
        }
        data["seconds"] = previous_seconds + time.monotonic() - start
        data["clean_failures"] = sorted(failing)
        _write(out, data)
        print(f"    {len(results)}/{len(names)} {verdict(outcome)}: {job.mutant}", flush=True)

    # The clean check: a test that fails without a mutant (work in progress elsewhere in the
    # tree) would "kill" every mutant it covers. The first time a test kills, it runs alone
    # without a mutant; if it fails there too, it is left out and its mutants run again.
    passing: set[str] = set()
    failing: set[str] = set()
    waiting: dict[str, list[tuple[Job, Outcome]]] = {}
    jobs: list[Job] = []

    def queue(job: Job) -> None:
        tests = [t for t in job.tests if t not in failing]
        if tests:
            jobs.insert(0, Job(job.label, job.mutant, tests, timeout_of(tests)))
        else:
            record(Job(job.label, job.mutant, []), Outcome(5, None, False, 0.0))

    def done(job: Job, outcome: Outcome) -> None:
        if job.mutant == "":  # a clean check of job.tests[0]
            test = job.tests[0]
            clean = verdict(outcome) == "survived"
            (passing if clean else failing).add(test)
            if not clean:
                print(f"    left out, it fails without a mutant: {test}", flush=True)
            for held, held_outcome in waiting.pop(test, []):
                if clean:
                    record(held, held_outcome)
                else:
                    queue(held)
            return
        killer = outcome.failed[0] if outcome.failed and verdict(outcome) == "killed" else None
        if killer is None or killer in passing or args.no_clean_check:
            record(job, outcome)
        elif killer in failing:
            queue(job)
        else:
            if killer not in waiting:
                waiting[killer] = []
                jobs.insert(0, Job(f"clean {killer}", "", [killer], timeout_of([killer])))
            waiting[killer].append((job, outcome))

    for name in todo:
        tests = sorted(covering[name], key=lambda t: duration.get(t, 0.0))  # fastest first
        if tests:
            jobs.append(Job(name, name, tests, timeout_of(tests)))
        else:
            record(Job(name, name, []), Outcome(5, None, False, 0.0))
    deadline = start + 60 * args.max_minutes if args.max_minutes else None
    finished = server.run(jobs, args.jobs, done, deadline)
    data["seconds"] = previous_seconds + time.monotonic() - start
    _write(out, data)
    report(data)
    print(f"results: {out}")
    return 0 if finished else 130


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Mutation testing of a random sample of mutants (mutmut 3), fork server.",
        epilog="Example: tools/mutation_sample.py 'pinmodel.sweep*' -n 80 --seed 0",
    )
    parser.add_argument(
        "patterns", nargs="*", help="'pinmodel.sweep*', pinmodel.delta, src/pinmodel/cli.py"
    )
    parser.add_argument("-n", type=int, default=80, help="sample size (default 80)")
    parser.add_argument("--seed", type=int, default=0, help="the sample's seed (default 0)")
    parser.add_argument("--jobs", type=int, default=2, help="children at a time (default 2)")
    parser.add_argument(
        "--out", help="results JSON (default mutants/samples/<pattern>-n<N>-seed<S>.json)"
    )
    parser.add_argument(
        "--timeout-factor", type=float, default=5.0, help="x the tests' time (default 5)"
    )
    parser.add_argument(
        "--timeout-constant", type=float, default=60.0, help="+ seconds (default 60)"
    )
    parser.add_argument("--max-minutes", type=float, help="start no mutant after this many minutes")
    parser.add_argument("--resume", action="store_true", help="keep the mutants already in --out")
    parser.add_argument(
        "--no-prepare", action="store_true", help="use mutants/ and its stats as they are"
    )
    parser.add_argument(
        "--no-clean-check", action="store_true", help="trust that every test passes unmutated"
    )
    parser.add_argument(
        "--dry-run", action="store_true", help="print the sample and its tests, run nothing"
    )
    parser.add_argument("--show", nargs="+", metavar="NAME", help="print these mutants' diffs")
    parser.add_argument(
        "--show-survivors", metavar="JSON", help="print the diffs of a run's survivors"
    )
    parser.add_argument(
        "--prepare-only", action="store_true", help="generate mutants and stats, then exit"
    )
    args = parser.parse_args(argv)

    os.chdir(ROOT)  # mutmut reads [tool.mutmut] from ./pyproject.toml
    # before NumPy and Pinocchio are imported: no thread pool that a fork would break
    os.environ["PINMODEL_THREADS"] = "1"
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ["PY_IGNORE_IMPORTMISMATCH"] = "1"
    os.environ.pop("MUTANT_UNDER_TEST", None)
    if args.prepare_only:
        prepare(args.jobs)
        return 0
    if args.show or args.show_survivors:
        names = list(args.show or [])
        if args.show_survivors:
            names += json.loads(Path(args.show_survivors).read_text())["summary"]["survivors"]
        show(names)
        return 0
    if not args.patterns:
        parser.error("give a module pattern, --show or --prepare-only")
    return sample(args)


if __name__ == "__main__":
    sys.exit(main())
