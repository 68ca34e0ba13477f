"""Every public function documents every parameter, with a summary line under 80 characters."""

from __future__ import annotations

import inspect
import re

import pytest

import scarapid


def _public():
    out = []
    for name in scarapid.__all__:
        obj = getattr(scarapid, name)
        if callable(obj) and not isinstance(obj, type):
            out.append((name, obj))
    out += [(f"Arm.{n}", getattr(scarapid.Arm, n)) for n in dir(scarapid.Arm)
            if not n.startswith("_") and callable(getattr(scarapid.Arm, n))]
    return out


@pytest.mark.parametrize("name,func", _public(), ids=[n for n, _ in _public()])
def test_documented(name, func):
    doc = inspect.getdoc(func)
    assert doc, f"{name} has no docstring"
    assert len(doc.splitlines()[0]) < 80, f"{name}: summary line too long"
    params = [p for p in inspect.signature(func).parameters if p != "self"]
    missing = [p for p in params if not re.search(rf"\b{re.escape(p)}\b", doc)]
    assert not missing, f"{name} does not document {missing}"
