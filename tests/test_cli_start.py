"""A quick command line: ``import scarapid``, ``scarapid --help`` and ``scarapid presets`` load no computations.

Each check runs in a fresh interpreter (``python -c``) and reads ``sys.modules`` afterwards: the
compiled extension, SciPy, CasADi, Matplotlib, Dask and pyarrow are loaded by the commands that
compute, never to list the commands or the presets. ``--help`` loads no NumPy either; ``presets``
does, through the strict TOML loader's type aliases (``scarapid._typing``).
"""

from __future__ import annotations

import argparse
import importlib
import json
import subprocess
import sys

import pytest

import scarapid
from scarapid import cli

#: what only a computing command may load
HEAVY = ("scarapid._core", "scipy", "casadi", "matplotlib", "dask", "pyarrow")


def loaded_after(code: str) -> dict[str, object]:
    """Run ``code`` in a fresh interpreter; which of HEAVY and numpy it loaded, and how many modules."""
    probe = (
        "import contextlib, io, json, sys\n"
        f"{code}\n"
        f"print(json.dumps({{'loaded': [m for m in {(*HEAVY, 'numpy')!r} if m in sys.modules], "
        "'n_modules': len(sys.modules)}))"
    )
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, timeout=120)
    out: dict[str, object] = json.loads(proc.stdout.strip().splitlines()[-1])
    return out


def passes_in_a_fresh_interpreter(code: str) -> None:
    """Run ``code`` (assertions) in a fresh interpreter; it must exit 0 and print nothing but its own ok."""
    proc = subprocess.run([sys.executable, "-c", code + "print('ok')\n"], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "ok"


def command(*argv: str) -> str:
    """Code that runs ``scarapid ARGV`` as the console script does, its output discarded."""
    return (
        "from scarapid.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    assert main({list(argv)!r}) == 0\n"
    )


def test_import_scarapid_loads_no_compiled_code_and_no_numpy():
    got = loaded_after("import scarapid")
    assert got["loaded"] == []


@pytest.mark.parametrize("argv", [("--help",), ("presets",), ("presets", "--json"), ("run", "--help")])
def test_listing_commands_and_presets_loads_no_computation(argv):
    got = loaded_after(command(*argv))
    loaded = got["loaded"]
    assert isinstance(loaded, list)
    assert loaded == [], f"scarapid {' '.join(argv)} loaded {loaded}"


def test_a_computing_command_still_finds_its_modules():
    """The other side: ``info`` imports the compiled extension when it runs, and reports its digest."""
    got = loaded_after(command("info", "--json"))
    assert "scarapid._core" in got["loaded"]  # type: ignore[operator]


def test_every_public_name_resolves_to_its_home():
    assert set(scarapid.__all__) == set(scarapid._LAZY)
    for name in scarapid.__all__:
        module, attr = scarapid._LAZY[name]
        assert getattr(scarapid, name) is getattr(importlib.import_module(module), attr), name
    assert set(scarapid.__all__) | {"control"} <= set(dir(scarapid))
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        scarapid.nonexistent  # noqa: B018


def test_names_shared_with_submodules_stay_the_functions_in_a_fresh_interpreter():
    """``scarapid.model`` and ``scarapid.simulate`` are functions even after their modules are imported first."""
    code = (
        "import sys, types, warnings\n"
        "warnings.simplefilter('error')\n"
        "import scarapid.model, scarapid.simulate, scarapid.scenario.presets\n"
        "from scarapid import model, simulate, presets, Arm, METHODS, __all__\n"
        "assert not isinstance(model, types.ModuleType) and callable(model), model\n"
        "assert not isinstance(simulate, types.ModuleType) and callable(simulate), simulate\n"
        "assert scarapid.model is sys.modules['scarapid.model'].model\n"
        "assert scarapid.simulate is sys.modules['scarapid.simulate'].simulate\n"
        "assert set(presets()) >= {'zhang', 'ngamsom-case1', 'ngamsom-case2'}\n"
        "assert model('zhang').name == 'zhang' and tuple(METHODS) == ('rk4', 'ab4', 'dopri5', 'rodas4')\n"
        "ns = {}\n"
        "exec('from scarapid import *', ns)\n"
        "assert set(__all__) <= set(ns)\n"
        "import scarapid.scenario\n"
        "assert scarapid.scenario.Scenario is sys.modules['scarapid.scenario.core'].Scenario\n"
    )
    passes_in_a_fresh_interpreter(code)


def test_moved_module_paths_still_resolve_after_a_lazy_import():
    code = (
        "import warnings\n"
        "import scarapid\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        "    warnings.simplefilter('always')\n"
        "    import scarapid.plot\n"
        "assert any(issubclass(x.category, DeprecationWarning) and 'scarapid.views.plot' in str(x.message) "
        "for x in w), [str(x.message) for x in w]\n"
        "import scarapid.views.plot\n"
        "assert scarapid.plot.time_response_plot is scarapid.views.plot.time_response_plot\n"
    )
    passes_in_a_fresh_interpreter(code)


def _subcommands(parser: argparse.ArgumentParser) -> list[tuple[str, str | None]]:
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return [(a.dest, a.help) for a in sub._choices_actions]


def test_the_listed_groups_are_the_groups_modules():
    """``scarapid --help`` lists the groups from cli.GROUPS: the same names and helps as their modules add."""
    full, listed = cli.build_parser(), cli.build_parser("")
    assert _subcommands(listed) == _subcommands(full)
    assert listed.format_help() == full.format_help()
    for mod, commands in cli.GROUPS.items():
        # a group's own parser is built when one of its commands runs, and only then
        for name in commands:
            one = cli.build_parser(name)
            (sub,) = [a for a in one._actions if isinstance(a, argparse._SubParsersAction)]
            (ref,) = [a for a in full._actions if isinstance(a, argparse._SubParsersAction)]
            assert sub.choices[name].format_help() == ref.choices[name].format_help(), (mod, name)


def test_lazy_choices_check_values_and_show_them(capsys):
    from scarapid.ngamsom.simulate import PHASES
    from scarapid.simulate import METHODS

    ap = cli.build_parser()
    args = ap.parse_args(["zhang", "simulate", "--method", "dopri5"])
    assert args.method == "dopri5"
    args = ap.parse_args(["ngamsom", "simulate", "--phase=+-", "--data", "derived"])
    assert (args.phase, args.data) == ("+-", "derived")
    assert cli.main(["zhang", "simulate", "--method", "euler"]) == 2
    err = capsys.readouterr().err
    choices = ", ".join(map(repr, METHODS))
    assert f"argument --method: invalid choice: 'euler' (choose from {choices})" in err
    assert cli.main(["ngamsom", "simulate", "--phase", "xx"]) == 2
    err = capsys.readouterr().err
    assert f"(choose from {', '.join(map(repr, (*PHASES, 'pp', 'pm', 'mp', 'mm')))})" in err
    assert cli.main(["ngamsom", "design", "--help"]) == 0
    assert "--data {paper,derived}" in capsys.readouterr().out
