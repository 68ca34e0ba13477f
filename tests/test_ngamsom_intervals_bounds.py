"""Guaranteed (outer) bounds of the ten elements, their check against the sampled ones, the outer box."""

from __future__ import annotations

import json

import numpy as np
import pytest

from scarapid import cli
from scarapid.errors import ParameterError
from scarapid.ngamsom import bounds as Bd
from scarapid.ngamsom import certify as C
from scarapid.ngamsom import design as D
from scarapid.ngamsom.bounds import ELEMENTS, _values
from scarapid.ngamsom.error_dynamics import linearization

#: (the interval tape evaluated in Python; the generated C it samples is evaluated as every other
#: test does: the sanitizer runs leave it out)
pytestmark = pytest.mark.outside_core


@pytest.fixture(scope="module", params=[2.07, 4.14], ids=["0.6m2", "1.2m2"])
def pair(request):
    inner = Bd.compute_bounds(request.param)
    return inner, Bd.outer_bounds(request.param, seed=inner)


def test_outer_bounds_contain_1e6_samples_of_the_generated_c(pair):
    inner, outer = pair
    rng = np.random.default_rng(11)
    for _ in range(4):
        t = rng.uniform(0, 2 * np.pi, 250_000)
        m = rng.uniform(0, outer.mp_max, 250_000)
        m[:1000] = rng.choice([0.0, outer.mp_max], 1000)  # the payload edges
        vals = _values(*linearization(t, m))
        assert np.all(vals >= outer.lower) and np.all(vals <= outer.upper)


def test_gap_within_tolerance_and_bracket(pair):
    inner, outer = pair
    assert outer.converged and outer.tolerance == Bd.TOLERANCE
    chk = Bd.check_inner(inner, outer)
    assert chk["max_gap"] <= Bd.TOLERANCE and chk["narrower_than_outer"] == []
    assert np.all(outer.gap <= Bd.TOLERANCE)
    # attained values are values at points: the generated C there agrees, and they bracket the inner extremes
    A, B = linearization(outer.argmax[:, 0], outer.argmax[:, 1])
    np.testing.assert_allclose(np.diag(_values(A, B)), outer.attained_max, rtol=1e-10, atol=1e-12)
    A, B = linearization(outer.argmin[:, 0], outer.argmin[:, 1])
    np.testing.assert_allclose(np.diag(_values(A, B)), outer.attained_min, rtol=1e-10, atol=1e-12)
    slack = 1e-10 * (1 + np.abs(inner.maximum))  # attained values are guaranteed, so a little below the C values
    assert np.all(outer.attained_max >= inner.maximum - slack) and np.all(outer.attained_min <= inner.minimum + slack)
    assert np.all(outer.lower <= outer.attained_min) and np.all(outer.attained_max <= outer.upper)


def test_coarse_sampling_trap_is_reported():
    """13 x 3 samples stop at a local maximum of A(6,4) about 0.058 low at 4.14 kg."""
    coarse = Bd.compute_bounds(4.14, n_t=13, n_mp=3)
    fine = Bd.compute_bounds(4.14)
    outer = Bd.outer_bounds(4.14, seed=coarse)
    chk = Bd.check_inner(coarse, outer)
    missed = fine.maximum - coarse.maximum
    j = int(np.argmax(missed))
    assert missed[j] > 0.05 and chk["narrower_than_outer"] == [f"max {Bd.element_label(*ELEMENTS[j])}"]
    assert chk["gap_max"][j] == pytest.approx(missed[j], abs=Bd.TOLERANCE)


def test_inner_outside_outer_is_an_assertion(pair):
    inner, outer = pair
    bad = Bd.Bounds(**{**inner.__dict__, "sampled_max": inner.sampled_max + np.eye(10)[3]})
    with pytest.raises(AssertionError, match=r"A\(6,4\)"):
        Bd.check_inner(bad, outer)


def test_larger_tolerance_fewer_cells():
    inner = Bd.compute_bounds(2.07, n_t=181, n_mp=11)
    loose = Bd.outer_bounds(2.07, tolerance=1e-2, seed=inner)
    tight = Bd.outer_bounds(2.07, tolerance=1e-3, seed=inner)
    assert loose.cells < tight.cells
    assert Bd.check_inner(inner, loose)["max_gap"] <= 1e-2
    assert np.all(loose.lower <= tight.lower) and np.all(loose.upper >= tight.upper)


def test_outer_box_contains_inner_box_and_vertex_test_grows():
    outer = Bd.outer_box(2.07)
    inner = D.box("derived", 2.07)
    assert outer.source == "outer"
    for kind in (0, 1):
        M_in = inner.A if kind == 0 else inner.B
        M_out = outer.A if kind == 0 else outer.B
        for (k, i, j, w_in), (_, _, _, w_out) in zip(inner.elems, outer.elems):
            if int(k) == kind:
                lo_in, lo_out = M_in[int(i), int(j)], M_out[int(i), int(j)]
                assert lo_out <= lo_in and lo_out + w_out >= lo_in + w_in
    d = D.design(3, 90, bx=inner)  # one design (P, K), two boxes: the outer corners' max is at least the inner's
    v_in = C.vertex_test(inner, d)["vertex_max_eig"]
    v_out = C.vertex_test(outer, d)["vertex_max_eig"]
    assert v_out >= v_in - 1e-9 * abs(v_in)


@pytest.mark.parametrize("kw, match", [({"tolerance": 0}, "tolerance"), ({"mp_max": -1}, ">= 0 kg")])
def test_outer_bounds_bad_input(kw, match):
    with pytest.raises(ParameterError, match=match):
        Bd.outer_bounds(**kw)


def test_bounds_rigorous_json(capsys):
    assert cli.main(["ngamsom", "bounds", "--rigorous", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key, shape in (("A_lower_outer", (2, 3)), ("A_upper_outer", (2, 3)), ("B_lower_outer", (2, 2))):
        assert np.array(d[key]).shape == shape
    assert np.array(d["B_upper_outer"]).shape == (2, 2)
    assert d["tolerance"] == 1e-3 and d["cells"] > 100 and 0 <= d["max_gap"] <= 1e-3
    assert np.all(np.array(d["A_lower_outer"]) <= np.array(d["A_nominal"]))
    assert np.all(np.array(d["A_upper_outer"]) >= np.array(d["A_nominal"]) + np.array(d["A_width"]))
    for key in ("A_nominal", "B_width", "sampled_min", "refined_max", "paper_diff"):  # the inner keys stay
        assert key in d


@pytest.mark.parametrize(
    "argv, message",
    [
        (["bounds", "--rigorous", "--tolerance", "0"], "--tolerance must be > 0"),
        (["certify", "--box", "outer"], "--box outer needs --data derived"),
        (["design", "--box", "middle", "--data", "derived"], "argument --box: invalid choice: 'middle'"),
    ],
)
def test_cli_bad_box_and_tolerance(capsys, argv, message):
    assert cli.main(["ngamsom", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_design_on_the_outer_box(capsys):
    assert cli.main(["ngamsom", "design", "--data", "derived", "--box", "outer", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["data"] == "outer" and np.array(d["K"]).shape == (2, 6)
