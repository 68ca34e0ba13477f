"""The command line's contract for scripts and people: help and defaults everywhere, JSON errors,
a closed pipe, missing optional packages, and progress only on a terminal."""

from __future__ import annotations

import argparse
import json
import os
import pty
import select
import subprocess
import sys

import pytest

from scarapid import cli


def _commands(parser, prefix=()):
    """Every (command path, parser) under ``parser``, ``parser`` itself included."""
    yield prefix, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _commands(sub, (*prefix, name))


COMMANDS = list(_commands(cli.build_parser()))


def test_the_walk_reaches_every_command():
    names = {" ".join(p) for p, _ in COMMANDS}
    assert {"info", "report", "run", "presets", "zhang tune", "ngamsom certify", "study sampling"} <= names
    assert len(names) >= 17


@pytest.mark.parametrize("path,parser", COMMANDS, ids=[" ".join(p) or "scarapid" for p, _ in COMMANDS])
def test_every_option_has_help_and_shows_its_default(path, parser):
    formatter = parser._get_formatter()
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction | argparse._VersionAction | argparse._SubParsersAction):
            continue
        name = "/".join(action.option_strings) or action.dest
        assert action.help, f"{' '.join(path)} {name} has no help text"
        text = formatter._get_help_string(action)
        assert "SPEC" not in text, f"{' '.join(path)} {name} cites an internal document"
        flag = isinstance(action, argparse._StoreTrueAction)
        if action.option_strings and not flag and not action.required:
            assert "default" in text, f"{' '.join(path)} {name}: the help does not show the default: {text!r}"
        if action.choices is not None and action.option_strings:
            assert action.metavar is None or action.metavar in ("SECTION",), f"{name}: choices hidden by metavar"


def test_zhang_defaults_are_the_presets():
    from scarapid.zhang.config import preset

    ((_, tune),) = [(p, c) for p, c in COMMANDS if p == ("zhang", "tune")]
    text = " ".join(tune.format_help().split())
    cfg = preset()
    assert f"tip mass m3, kg (default: {cfg['arm']['m3']:g})" in text
    assert f"threads of the batch simulations (default: {cfg['tuner']['n_threads']})" in text
    start = " ".join(f"{v:g}" for v in cfg["trajectory"]["start"])
    assert f"path start (x, y), m (default: {start})" in text


def run(*args, env=None, stdin_code=None):
    cmd = [sys.executable, "-m", "scarapid.cli", *args] if stdin_code is None else [sys.executable, "-c", stdin_code]
    return subprocess.run(cmd, capture_output=True, text=True, env=env)


def test_json_mode_errors_are_json_on_stderr(tmp_path):
    bad = run("run", "--preset", "zhang", "--set", "payload.mass_kg=-1", "--json")
    assert bad.returncode == 2 and bad.stdout == ""
    err = json.loads(bad.stderr)
    assert err["kind"] == "ParameterError" and "mass_kg" in err["error"]
    usage = run("run", "--preset", "nonexistent", "--json")
    assert usage.returncode == 2
    err = json.loads(usage.stderr)
    assert err["kind"] == "usage" and "nonexistent" in err["error"]
    plain = run("run", "--preset", "zhang", "--set", "payload.mass_kg=-1")
    assert plain.returncode == 2 and plain.stderr.startswith("scarapid: error: ") and plain.stderr.count("\n") == 1


def test_a_closed_pipe_ends_quietly():
    with subprocess.Popen([sys.executable, "-m", "scarapid.cli", "info"], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE) as proc:
        proc.stdout.close()  # the reader is gone before the first line is written (like `| head` after its lines)
        err = proc.stderr.read().decode()
        assert proc.wait(timeout=120) == 0
    assert "Traceback" not in err and "BrokenPipe" not in err and err == ""


def test_info_into_head_ends_cleanly():
    proc = subprocess.run(f"{sys.executable} -m scarapid.cli info --json | head -n 3", shell=True,
                          capture_output=True, text=True, executable="/bin/bash")
    assert proc.returncode == 0 and proc.stdout.count("\n") == 3 and proc.stderr == ""


BLOCK = "import sys; sys.modules[{name!r}] = None; from scarapid.cli import main; sys.exit(main({argv!r}))"


def test_a_missing_control_package_is_one_line_exit_2():
    proc = run(stdin_code=BLOCK.format(name="control", argv=["zhang", "design"]))
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "'control' is not installed" in proc.stderr and "pip install control" in proc.stderr


def test_a_missing_control_at_import_of_the_interop_module_is_one_line():
    code = ("import sys; sys.modules['control'] = None\n"
            "from scarapid.cli import main, _error\n"
            "from scarapid._optional import missing_dependency\n"
            "try:\n    import scarapid.control\nexcept ImportError as exc:\n"
            "    sys.exit(_error(exc, False))\n")
    proc = run(stdin_code=code)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "'control' is not installed" in proc.stderr


def test_a_module_level_import_failure_names_the_package(tmp_path):
    argv = ["run", "--preset", "zhang", "--out", str(tmp_path / "o"), "--json"]
    proc = run(stdin_code=BLOCK.format(name="matplotlib", argv=argv))
    assert proc.returncode == 2
    err = json.loads(proc.stderr)
    assert err["kind"] == "MissingDependencyError" and "'matplotlib' is not installed" in err["error"]
    assert not (tmp_path / "o").exists()


def test_certify_without_the_lmi_extra_skips_it_with_a_note():
    proc = run(stdin_code=BLOCK.format(name="cvxpy", argv=["ngamsom", "certify", "--json"]))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert "lmi" not in data and "scarapid[lmi]" in data["lmi_skipped"]
    assert "scarapid: note: the LMI certificate was skipped" in proc.stderr
    assert data["notes"] and data["floquet"]["stable"] is True


def test_scenario_certify_without_the_lmi_extra_skips_it_with_a_note_and_refuses_what_needs_it():
    proc = run(stdin_code=BLOCK.format(name="cvxpy", argv=["certify", "--preset", "ngamsom-case1", "--json"]))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert "lmi" not in data and "scarapid[lmi]" in data["lmi_skipped"] and data["certified"]["lmi_sampled"] is None
    assert "scarapid: note: the LMI certificate was skipped" in proc.stderr and data["floquet"]["stable"] is True
    proc = run(stdin_code=BLOCK.format(name="cvxpy", argv=["certify", "--preset", "ngamsom-case1", "--continuum"]))
    assert proc.returncode == 2 and "--continuum needs the SDP: cvxpy not installed" in proc.stderr


def test_continuum_certificate_without_the_lmi_extra_is_skipped_with_a_note():
    # its P comes from the SDP: without cvxpy the report's row says so instead of stopping the report
    code = ("import sys, json; sys.modules['cvxpy'] = None\n"
            "from scarapid.sections import ngamsom as S\n"
            "m = {}; md = S._continuum_md(m); print(json.dumps({'md': md, 'metrics': m}))\n")
    proc = run(stdin_code=code)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    md, metrics = out["md"], out["metrics"]
    assert md.count("| skipped (cvxpy not installed; pip install 'scarapid[lmi]') | - | - | - |") == 2
    assert metrics == {"notes": ["the continuum certificate of the Ngamsom section was skipped: "
                                 "cvxpy not installed; pip install 'scarapid[lmi]'"]}


def test_report_section_without_lmi_says_so():
    from scarapid.sections import ngamsom as S

    metrics: dict = {}
    md = S._certify_md(metrics, lmi=False)
    assert "LMI skipped (--no-lmi)" in md and "lmi_0p6m2" not in metrics
    assert metrics["notes"] == ["the LMI certificate of the Ngamsom section was skipped: --no-lmi"]
    assert metrics["floquet_0p6m2"]["stable"] is True


def _on_a_terminal(*args):
    """Run the command with stderr on a pseudo-terminal; returns (exit code, what reached the terminal)."""
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "scarapid.cli", *args], stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    try:
        return _read_terminal(proc, master)
    finally:
        proc.stdout.close()
        os.close(master)


def _read_terminal(proc, master):
    seen = b""
    while True:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the child closed the terminal
                break
            if not chunk:
                break
            seen += chunk
        elif proc.poll() is not None:
            break
    proc.stdout.read()
    return proc.wait(timeout=120), seen.decode(errors="replace")


def test_progress_only_on_a_terminal_and_not_with_quiet():
    args = ("ngamsom", "grid", "--n-rho", "30", "--n-eta", "30", "--json")
    code, seen = _on_a_terminal(*args)
    assert code == 0 and "Z grid" in seen and "rho" in seen
    code, seen = _on_a_terminal(*args, "--quiet")
    assert code == 0 and "Z grid" not in seen
    piped = run(*args)
    assert piped.returncode == 0 and piped.stderr == ""


def test_info_without_casadi_reports_the_generator_and_no_installed_one(monkeypatch, capsys):
    from scarapid._build import manifest

    monkeypatch.setitem(sys.modules, "casadi", None)
    assert cli.main(["info", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["casadi_version"] == manifest()["casadi_version"]
    assert data["casadi_installed"] is None and data["casadi_matches"] is None and data["warnings"] == []
    assert cli.main(["info"]) == 0
    assert "installed CasADi: none" in capsys.readouterr().out


def test_info_says_whether_the_installed_casadi_matches(capsys):
    pytest.importorskip("casadi")
    assert cli.main(["info", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["casadi_matches"] == (data["casadi_installed"] == data["casadi_version"])
