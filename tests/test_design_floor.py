"""The design floor: each concept has one home, and its callers get that home's numbers bit for bit."""

import importlib
import sys

import numpy as np
import pytest

from scarapid.design import intervals, operating_set, pole_placement, riccati
from scarapid.errors import DesignError, ParameterError
from scarapid.ngamsom import bounds as ngamsom_bounds
from scarapid.ngamsom import design as ngamsom_design
from scarapid.ngamsom import intervals as ngamsom_intervals
from scarapid.zhang import tune

J_EFF = np.array([0.0060831, 0.0026601])
B_EFF = np.array([0.1, 0.1])


def test_eq29_over_rows_is_eq29_per_joint_bit_for_bit(rng):
    X = rng.uniform([5, 5, 0.3, 0.3, 5, 5], [40, 40, 1.5, 1.5, 60, 60], (50, 6))
    rows = tune.gains_of(X, J_EFF, B_EFF)
    assert all(g.shape == (50, 2) for g in rows)
    for s in range(X.shape[0]):
        one = pole_placement.pid_gains(J_EFF, B_EFF, X[s, 0:2], X[s, 2:4], X[s, 4:6])
        for a, b in zip(rows, one):
            assert a[s].tobytes() == b.tobytes()


def test_pole_placement_names_the_joint_that_needs_a_negative_kd():
    with pytest.raises(DesignError, match="joint 2"):
        pole_placement.pole_placement(J_EFF, [0.1, 10.0], [30, 30], [0.9, 0.9], [20, 20])
    rows = np.array([[30.0, 30.0], [30.0, 0.01]])
    with pytest.raises(DesignError, match="joint 2"):  # rows of designs: the joint is the last axis
        pole_placement.pole_placement(J_EFF, B_EFF, rows, 0.9, rows)


def test_the_motor_solve_inverts_the_effective_inertias():
    D = np.array([0.0213, 0.0071])
    J_m, r = pole_placement.motor_from_inertias(D, 2e-5 + 0.3**2 * D)
    np.testing.assert_allclose([J_m, r], [2e-5, 0.3], rtol=1e-12)
    with pytest.raises(DesignError, match="r\\^2"):
        pole_placement.motor_from_inertias(D, [1e-3, 2e-3])


def test_the_search_refines_from_the_best_sample_and_can_skip_constant_elements():
    def values(t, mp):
        return np.column_stack([np.sin(t) * (1 + mp), np.zeros_like(t)])

    ext = operating_set.search_extrema(values, (0.0, 6.0), (0.0, 1.0), n_t=7, n_mp=3)
    np.testing.assert_allclose([ext.minimum[0], ext.maximum[0]], [-2.0, 2.0], rtol=1e-9)
    np.testing.assert_allclose(ext.argmax[0], [np.pi / 2, 1.0], atol=1e-5)
    assert np.all(ext.sampled_min[0] >= ext.minimum[0]) and ext.maximum[1] == ext.minimum[1] == 0.0
    skipped = operating_set.search_extrema(values, (0.0, 6.0), (0.0, 1.0), n_t=7, n_mp=3, skip_constant=True)
    assert skipped.refined_min[1] == skipped.sampled_min[1] and skipped.refined_min[0] == ext.refined_min[0]
    with pytest.raises(ParameterError, match="non-finite"):
        operating_set.search_extrema(lambda t, mp: np.full((t.size, 2), np.nan), (0.0, 6.0), (0.0, 1.0), n_t=7, n_mp=3)


def test_the_paper_modules_offer_the_floor_under_their_old_names():
    moved = ("Box", "DesignPoint", "GridResult", "SIGNS", "care", "check_sign", "e_matrices", "theorem1_z",
             "theorem1_point", "z01", "zgrid_numpy")
    for name in moved:
        assert getattr(ngamsom_design, name) is getattr(riccati, name)
    assert ngamsom_design.make_box is ngamsom_bounds.make_box
    for name in ("Tape", "Program", "tapes", "parse_tapes", "isub", "_dn", "_up", "_read_tapes", "TRIG_ULPS"):
        assert getattr(ngamsom_intervals, name) is getattr(intervals, name)


def test_the_paper_design_is_the_floor_design_on_the_paper_box():
    bx = ngamsom_design.box("paper")
    a, b = ngamsom_design.design(3.0, 90.0), riccati.design_point(bx, 3.0, 90.0)
    assert a.K.tobytes() == b.K.tobytes() and a.max_eig_Z == b.max_eig_Z
    g = ngamsom_design.zgrid([1.0, 2.0, 3.0], [1.0, 90.0])
    assert g.max_eig.tobytes() == riccati.zgrid([1.0, 2.0, 3.0], [1.0, 90.0], bx=bx).max_eig.tobytes()
    with pytest.raises(ParameterError, match="increase strictly"):  # the grid is refused before any box is derived
        ngamsom_design.zgrid([2.0, 1.0], [1.0], data="derived")


def test_the_old_scenario_designs_path_warns_and_resolves():
    sys.modules.pop("scarapid.scenario.designs", None)
    with pytest.warns(DeprecationWarning, match="scarapid.design.operating_set"):
        old = importlib.import_module("scarapid.scenario.designs")
    assert old.riccati is operating_set.riccati and old.pole_placement is pole_placement.pole_placement
    assert old.ErrorLinearization is operating_set.ErrorLinearization
