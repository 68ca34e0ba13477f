"""The README's Python example runs as written."""

from __future__ import annotations

from pathlib import Path


def test_readme_python_example_runs():
    import matplotlib

    matplotlib.use("Agg")
    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    start = text.index("```python\n") + len("```python\n")
    code = text[start : text.index("```", start)]
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["batch"].x.shape == (50, 2001, 4)
    assert namespace["batch"].ok.all()
