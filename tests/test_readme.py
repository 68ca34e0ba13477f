"""The README's Python example runs as written."""

from __future__ import annotations

from pathlib import Path


def test_readme_python_example_runs():
    import matplotlib

    matplotlib.use("Agg")
    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    start = text.index("```python\n", text.index("## Python: arms and kernels")) + len("```python\n")
    code = text[start : text.index("```", start)]
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["batch"].x.shape == (50, 2001, 4)
    assert namespace["batch"].ok.all()


def test_scenario_format_table_is_current():
    from scarapid.scenario.format import format_table

    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    start = text.index("<!-- scenario-format -->\n") + len("<!-- scenario-format -->\n")
    end = text.index("<!-- /scenario-format -->")
    hint = "regenerate with: python -c 'from scarapid.scenario.format import format_table; print(format_table())'"
    assert text[start:end] == format_table(), hint


def test_readme_scenario_example_runs():
    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    start = text.index("## Scenarios")
    start = text.index("```python\n", start) + len("```python\n")
    namespace: dict = {}
    exec(compile(text[start : text.index("```", start)], "README.md", "exec"), namespace)
    assert namespace["res"].metrics["t_enter_band_s"] is not None
    assert len(namespace["sweep"]) == 3 and namespace["sweep"].ok.all()
