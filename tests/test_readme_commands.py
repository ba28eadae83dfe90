"""Every shell command of the README runs as written, and prints what the README says.

The commands are taken from the README itself (``tests/readme_commands.py``), in its order,
in one working directory (so ``optimize fivebar.xml`` reads the file the ``export`` before
it wrote; ``tests/data`` is linked in). Each runs in this process through the command
line's ``main``, on ``PARDESIGN_SMOKE=1`` (smallest grids, one start; see
``pardesign.app.smoke``), except the commands whose printed numbers the README quotes:
those run at full size and their numbers are read back from the README's sentence and
compared at the README's precision. The set-up commands (``pip install``, ``python -m
pytest``) are the ones CI itself runs.
"""

from __future__ import annotations

import json
import re
import shutil

import numpy as np
from pathlib import Path

import pytest

from pardesign.app import smoke
from pardesign.app.commands import COMMANDS
from pardesign.testing import run_main
from readme_commands import ROOT, ReadmeCommand, readme_commands

README = (ROOT / "README.md").read_text()
ALL = readme_commands()
RUNNABLE: list[ReadmeCommand] = []
"""The commands to run, each once (the README repeats ``reproduce --only six_dof``), in README order."""
for _c in ALL:
    if _c.project and not _c.template and all(r.words != _c.words for r in RUNNABLE):
        RUNNABLE.append(_c)
OUTPUT_OPTIONS = ("--out", "--json", "--png")


def _readme_after(command: ReadmeCommand, chars: int = 400) -> str:
    """The README's prose right after ``command`` (one line of text, spans unwrapped)."""
    flat = " ".join(README.split())
    tail = " ".join(command.words[-2:])  # the span's end: "--out opt_slider"
    at = flat.find(tail)
    assert at >= 0, f"README line {command.line}: cannot find {tail!r} again"
    return flat[at + len(tail): at + len(tail) + chars]


def _printed(stdout: str, pattern: str) -> float:
    m = re.search(pattern, stdout)
    assert m, f"{pattern!r} not in the output:\n{stdout}"
    return float(m.group(1))


def _same_at_precision(printed: float, quoted: str, scale: float = 1.0) -> bool:
    """``printed`` (SI) rounds to ``quoted`` (a README number in units of ``scale``) at the
    README's number of decimals."""
    decimals = len(quoted.split(".")[1]) if "." in quoted else 0
    return round(printed / scale, decimals) == pytest.approx(float(quoted), abs=0.51 * 10 ** -decimals)


def _check_slider(command: ReadmeCommand, stdout: str) -> None:
    """"... --out opt_slider`): r = 4 cm, L = 10.4 cm, GCI 0.2886 ..." """
    m = re.match(r"`?\): r = ([\d.]+) cm, L = ([\d.]+) cm, GCI ([\d.]+)", _readme_after(command))
    assert m, _readme_after(command)
    r, length, gci = m.groups()
    assert _same_at_precision(_printed(stdout, r"\br=([\d.e-]+)"), r, 0.01)
    assert _same_at_precision(_printed(stdout, r"\bL=([\d.e-]+)"), length, 0.01)
    assert _same_at_precision(_printed(stdout, r"= ([\d.e-]+) after"), gci)


def _check_torque(command: ReadmeCommand, stdout: str) -> None:
    """"... --out opt_torque`): 0.015848 N m at r = 4 cm (its bound) ..." """
    m = re.match(r"`?\): ([\d.]+) N m at r = ([\d.]+) cm", _readme_after(command))
    assert m, _readme_after(command)
    torque, r = m.groups()
    assert _same_at_precision(_printed(stdout, r"= ([\d.e-]+) after"), torque)
    assert _same_at_precision(_printed(stdout, r"\br=([\d.e-]+)"), r, 0.01)


QUOTED = {"opt_slider": _check_slider, "opt_torque": _check_torque}
"""Commands (by their ``--out``) whose printed numbers the README quotes: run at full size."""


def _check_reproduce(directory: Path, stdout: str) -> None:
    """``reproduce`` (reduced by the smoke run) writes every study's results where the
    README says (``results/``) and prints their summary."""
    summary = json.loads(stdout)
    from pardesign.app.commands.reproduce import TASKS

    assert set(summary) == set(TASKS)
    assert summary["ankle"]["inv_kappa"]["best"]["r"] == pytest.approx(0.04)  # the paper's best radius, its lower bound
    assert summary["spm"]["4_legs"]["singular_share"] == 1.0  # the 4-leg coaxial SPM is singular everywhere
    for stem in ("ankle_index_maps", "puu3_stiffness_map", "spm_coaxial_3legs_workspace"):
        assert (directory / "results" / f"{stem}.nc").exists()
        assert (directory / "results" / f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


AFTER_SMOKE = {"reproduce": _check_reproduce}
"""Commands (by their words) with more to check after a smoke run."""

PROVIDED = {"bench-main.json": "bench.json"}
"""Files a command reads that the README says the user keeps from an earlier command:
the pipeline's ``bench-main.json`` is the main branch's ``bench --json`` document (here
the main branch is this checkout)."""


def _option(command: ReadmeCommand, option: str) -> str | None:
    words = command.words
    return words[words.index(option) + 1] if option in words[:-1] else None


def _quoted_check(command: ReadmeCommand):
    return QUOTED.get(_option(command, "--out") or "")


@pytest.fixture(scope="module")
def readme_dir(tmp_path_factory) -> Path:
    """The user's working directory, with the checkout's test data."""
    d = tmp_path_factory.mktemp("readme")
    (d / "tests").symlink_to(ROOT / "tests")
    return d


def test_the_extractor_finds_every_form_of_command():
    """A README of each form: a wrapped inline span, a fenced block with a continuation, a
    comment and an ``&&`` chain, a ``$`` prompt with its output, a template."""
    text = ("Run `python optimize.py map x --counts\n4 --out a.zarr` now.\n\n"
            "```bash\npip install -e . && python optimize.py analyze x\npardesign optimize x --vary \\\n"
            "    r=1:2 --out o   # a comment\n```\n\n```\n$ python -m pardesign analyze y --set R=9\nerror: R\n\n```\n"
            "and `python optimize.py check NAME` is a template; `pardesign.model` is a module; `sweep x --vary r=1:2:3` and\n"
            "`list [--json] [--modes]`, a synopsis; `map --numeric` is an option.\n")
    got = [(c.line, c.launcher, c.words, c.expected_output, c.template) for c in readme_commands(text, ("map", "sweep", "list"))]
    assert got == [
        (1, ("python", "optimize.py"), ["map", "x", "--counts", "4", "--out", "a.zarr"], [], False),
        (5, (), ["pip", "install", "-e", "."], [], False),
        (5, ("python", "optimize.py"), ["analyze", "x"], [], False),
        (6, ("pardesign",), ["optimize", "x", "--vary", "r=1:2", "--out", "o"], [], False),
        (11, ("python", "-m", "pardesign"), ["analyze", "y", "--set", "R=9"], ["error: R"], False),
        (15, ("python", "optimize.py"), ["check", "NAME"], [], True),
        (15, (), ["sweep", "x", "--vary", "r=1:2:3"], [], False),
        (16, (), ["list", "[--json]", "[--modes]"], [], True),
    ]


def test_every_readme_command_names_a_command_and_the_other_commands_are_the_set_up():
    assert {c.command for c in ALL if c.project and not c.template} <= set(COMMANDS)
    others = {" ".join(c.words) for c in ALL if not c.project}
    assert others == {"pip install -e .[test]", "python -m pytest"}, others
    # the two set-up commands are the README's first fenced block, as CI runs them
    assert (ROOT / ".ci" / "run").read_text().count("python -m pytest") >= 1
    assert {"opt_slider", "opt_torque"} <= {_option(c, "--out") for c in RUNNABLE}  # the quoted ones are still there


@pytest.mark.parametrize("command", RUNNABLE, ids=[f"line{c.line}-{c.command}" for c in RUNNABLE])
def test_readme_command_runs_as_written(command: ReadmeCommand, readme_dir: Path, monkeypatch):
    check = _quoted_check(command)
    if check is None:
        monkeypatch.setenv(smoke.SMOKE_ENV, "1")
    else:
        monkeypatch.delenv(smoke.SMOKE_ENV, raising=False)
    needed = [PROVIDED.get(w, w) for w in command.words]
    for earlier in RUNNABLE:  # a file an earlier command writes (fivebar.xml): written first, as the reader would have
        made = [_option(earlier, o) for o in OUTPUT_OPTIONS]
        if earlier.line < command.line and any(m and m in needed and not (readme_dir / m).exists() for m in made):
            assert run_main(*earlier.words, cwd=readme_dir).returncode == 0
    for kept, source in PROVIDED.items():
        if kept in command.words:
            shutil.copy(readme_dir / source, readme_dir / kept)
    res = run_main(*command.words, cwd=readme_dir)
    said = f"README line {command.line}: {command.text}\nstdout:\n{res.stdout}\nstderr:\n{res.stderr}"
    if command.expected_output:  # a documented refusal: exactly the README's lines
        assert res.returncode == 2, said
        assert [line for line in res.stderr.splitlines() if not line.startswith("warning:")] == command.expected_output, said
        return
    if "--compare" in command.words and res.returncode == 1:
        # a regression exit: only speed ratios may have fallen (machine noise, not this test's
        # business); every value must agree with the stored document's
        regressions = [line for line in res.stderr.splitlines() if line.startswith("REGRESSION")]
        assert regressions and all("speed ratio fell" in line for line in regressions), said
    else:
        assert res.returncode == 0, said
    assert "Traceback" not in res.stderr, said
    assert (smoke.SMOKE_ENV in res.stderr) == (check is None), said  # a smoke run says so; a full one does not
    for option in OUTPUT_OPTIONS:  # what it says it writes is there
        path = _option(command, option)
        if path:
            assert (readme_dir / path).exists(), said
    if "--compare" in command.words:  # both documents of the same code and sizes: every value agrees
        new = json.loads((readme_dir / _option(command, "--json")).read_text())
        assert new["quick"] and new["cases"] and not [line for line in res.stderr.splitlines() if "value" in line], said
    if check is not None:
        check(command, res.stdout)
    elif " ".join(command.words) in AFTER_SMOKE:
        AFTER_SMOKE[" ".join(command.words)](readme_dir, res.stdout)


def test_a_smoke_run_shrinks_the_grids_says_so_and_refuses_what_a_full_run_refuses(tmp_path, monkeypatch):
    import xarray as xr

    monkeypatch.setenv(smoke.SMOKE_ENV, "1")
    out = tmp_path / "m.nc"
    res = run_main("map", "ankle_uprs", "--vary", "r=0.04:0.08:21", "--vary", "L=0.08:0.12:2", "--index", "gci", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "--counts 20 -> 4" in res.stderr and "--vary r (21 values) -> 3 values" in res.stderr and "L (2" not in res.stderr
    with xr.open_dataset(out) as ds:
        assert ds.sizes["r"] == 3 and ds.sizes["L"] == 2  # a count already small is kept
        np.testing.assert_allclose(ds["r"].values, [0.04, 0.06, 0.08])  # the same span
    # what a full run refuses, a smoke run refuses too, with the value as typed
    for args, message in ((["--counts", "2000"], "4,000,000 poses"), (["--counts", "3,x"], "--counts '3,x' must be integers"),
                          (["--vary", "r=0.08:0.04:5"], "'r=0.08:0.04:5'")):
        res = run_main("map", "ankle_uprs", "--index", "gci", "--out", str(out), *args)
        assert res.returncode == 2 and message in res.stderr, (args, res.stderr)
        monkeypatch.delenv(smoke.SMOKE_ENV)
        full = run_main("map", "ankle_uprs", "--index", "gci", "--out", str(out), *args)
        monkeypatch.setenv(smoke.SMOKE_ENV, "1")
        assert full.returncode == 2 and full.stderr.splitlines()[-1] == res.stderr.splitlines()[-1]
    monkeypatch.setenv(smoke.SMOKE_ENV, "yes")
    res = run_main("analyze", "ankle_uprs")
    assert res.returncode == 2 and "PARDESIGN_SMOKE='yes'" in res.stderr
    monkeypatch.delenv(smoke.SMOKE_ENV)
    res = run_main("map", "ankle_uprs", "--vary", "r=0.04:0.08:4", "--index", "gci", "--counts", "4", "--out", str(out))
    assert res.returncode == 0 and smoke.SMOKE_ENV not in res.stderr
    with xr.open_dataset(out) as ds:
        assert ds.sizes["r"] == 4
