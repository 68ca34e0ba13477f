"""Arms as data (scarapid.arms) and their Lagrangian derivation (codegen/models/chain.py).

(a) the two paper arms as chains reproduce the shipped compiled kernels; (b) Pinocchio, built
from the chain's own URDF, agrees on M, bias, forward and inverse dynamics, the tool pose and its
geometric Jacobian on a 4-axis SCARA and on random chains; (c) every bad input is refused naming
the joint and the key; (d) TOML, URDF and dict round trips; (e) trees, loops, unsupported joints
and missing inertials in a URDF are refused by name; the closed-form IK inverts the FK.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid import arms
from scarapid.arms import Chain, Drive, Inertial, Joint, Limits
from scarapid.errors import MissingDependencyError, ParameterError
from tests.chain_samplers import random_chain
from tests.samplers import arm_params

ROOT = Path(__file__).resolve().parent.parent
SCARA_TOML = ROOT / "examples" / "arms" / "scara4.toml"
SCARA_URDF = ROOT / "examples" / "arms" / "scara4.urdf"

ca = pytest.importorskip("casadi")
pytest.importorskip("yourdfpy")
from codegen.models import arm as arm_mod  # noqa: E402
from codegen.models import chain as chain_mod  # noqa: E402

codegen = pytest.mark.codegen


def functions(chain: Chain) -> dict[str, ca.Function]:
    return {g.function.name().split("_", 1)[1]: g.function for g in chain_mod.chain_functions("c", chain.to_dict())}


def batch(f: ca.Function, n: int, *args) -> list[np.ndarray]:
    """f on n points: args are (n, k) arrays or one column (p); outputs (n, rows, cols)."""
    cols = [np.asarray(a, dtype=float).T if np.ndim(a) == 2 else np.asarray(a, dtype=float)[:, None] for a in args]
    outs = f.map(n)(*cols)
    outs = outs if isinstance(outs, tuple) else (outs,)
    res = []
    for i, o in enumerate(outs):
        r, c = f.size_out(i)
        res.append(np.asarray(o).reshape(r, n, c).transpose(1, 0, 2) if c > 1 else np.asarray(o).T)
    return res


def close(got, want, rtol, what):
    scale = np.abs(want).max()
    np.testing.assert_allclose(got, want, rtol=rtol, atol=rtol * max(scale, 1e-300), err_msg=what)


# ---- (a) the paper arms --------------------------------------------------------------------


@codegen
@pytest.mark.parametrize("model", ["zhang", "ngamsom"])
def test_paper_arms_as_chains_match_the_compiled_kernels(model, rng):
    make = arms.zhang_chain if model == "zhang" else arms.ngamsom_chain
    for k in range(4):
        d = scarapid.model(model).params if k == 0 else dict(zip(arm_mod.NAMES, arm_params(rng, model, 1)[0]))
        arm = scarapid.model(model, **d)
        chain = make(arm.params)
        assert chain.angles == ("absolute" if model == "zhang" else "relative")
        f = functions(chain)
        p = chain_mod.values(chain.to_dict(), arm.params["m_p"], arm.params["I_p"])
        n = 200
        q, qd = rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(-3, 3, (n, 2))
        qdd, tau = rng.uniform(-10, 10, (n, 2)), rng.uniform(-20, 20, (n, 2))
        pairs = {
            "mass_matrix": (batch(f["mass_matrix"], n, q, p)[0], arm.mass_matrix(q)),
            "bias": (batch(f["bias"], n, q, qd, p)[0], arm.bias(q, qd)),
            "gravity": (batch(f["gravity"], n, q, p)[0], arm._k_gravity(q)),
            "forward_dynamics": (batch(f["forward_dynamics"], n, q, qd, tau, p)[0], arm.forward_dynamics(q, qd, tau)),
            "inverse_dynamics": (batch(f["inverse_dynamics"], n, q, qd, qdd, p)[0], arm.inverse_dynamics(q, qd, qdd)),
            "fk": (batch(f["fk"], n, q, p)[0][:, :2], arm.fk(q)),
            "jacobian": (batch(f["jacobian"], n, q, p)[0][:, :2, :], arm.jacobian(q)),
        }
        for key, (got, want) in pairs.items():
            got = got.reshape(np.shape(want))
            if key == "gravity" and not np.abs(want).max():
                assert np.abs(got).max() == 0
                continue
            close(got, want, 1e-12, f"{model} {key}")
        # the arm stays in its plane
        assert np.abs(batch(f["fk"], n, q, p)[0][:, 2]).max() == 0


# ---- (b) Pinocchio -------------------------------------------------------------------------


def against_pinocchio(chain: Chain, rng, n=1000, rtol=1e-10):
    """The CasADi functions of the chain against Pinocchio (scarapid.arms.check, as ``scarapid arm check``)."""
    pytest.importorskip("pinocchio")
    from scarapid.arms import check

    m_p, I_p, q, qd, qdd, tau = check.states(rng, n, chain.n_joints)
    f = functions(chain)
    p = chain_mod.values(chain.to_dict(), m_p, I_p)
    pos, R = batch(f["fk_pose"], n, q, p)
    got = {
        "mass_matrix": batch(f["mass_matrix"], n, q, p)[0],
        "bias": batch(f["bias"], n, q, qd, p)[0],
        "forward_dynamics": batch(f["forward_dynamics"], n, q, qd, tau, p)[0],
        "inverse_dynamics": batch(f["inverse_dynamics"], n, q, qd, qdd, p)[0],
        "tool_position": pos,
        "tool_rotation": R,
        "geometric_jacobian": batch(f["geometric_jacobian"], n, q, p)[0],
    }
    err = check.errors(got, check.reference(chain, m_p, I_p, q, qd, qdd, tau))
    assert max(err.values()) <= rtol, (err, [j.kind for j in chain.joints])


@codegen
def test_scara4_against_pinocchio(rng):
    chain = arms.load(SCARA_TOML)
    assert [j.kind for j in chain.moving_joints] == ["revolute", "revolute", "prismatic", "revolute"]
    against_pinocchio(chain, rng)


@codegen
@pytest.mark.slow
def test_random_chains_against_pinocchio(rng):
    kinds = set()
    for _ in range(20):
        chain = random_chain(rng)
        kinds.update(j.kind for j in chain.joints)
        against_pinocchio(chain, rng)
    assert kinds == {"revolute", "prismatic", "continuous", "fixed"}


@codegen
def test_six_joint_chain_against_pinocchio(rng):
    against_pinocchio(random_chain(rng, 6), rng, n=200)


# ---- (c) bad input -------------------------------------------------------------------------


def scara_table():
    from scarapid.config import read_toml

    return read_toml(SCARA_TOML)["arm"]


def edit(path, value):
    t = scara_table()
    j, key = path
    if j is None:
        t[key] = value
    elif value is None:
        del t["joints"][j][key]
    else:
        t["joints"][j][key] = value
    return t


BAD_TOML = [
    ((1, "mass_kg"), 0.0, ["'elbow'", "mass_kg", "> 0"]),
    ((1, "mass_kg"), -2.0, ["'elbow'", "mass_kg", "> 0"]),
    ((0, "inertia_kg_m2"), [[0.1, 0, 0], [0, -0.1, 0], [0, 0, 0.1]],
     ["'shoulder'", "inertia_kg_m2", "positive definite"]),
    ((0, "inertia_kg_m2"), [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.05]], ["'shoulder'", "inertia_kg_m2", "triangle"]),
    ((0, "inertia_kg_m2"), [[0.1, 0.01, 0], [0, 0.1, 0], [0, 0, 0.1]], ["'shoulder'", "inertia_kg_m2", "symmetric"]),
    ((3, "axis"), [0.0, 0.0, 0.0], ["'wrist'", "axis", "nonzero"]),
    ((0, "lower_rad"), 2.0, ["'shoulder'", "lower_rad", "upper_rad"]),
    ((2, "lower_m"), 0.3, ["'quill'", "lower_m", "upper_m"]),
    ((2, "gear_ratio"), 0.0, ["'quill'", "gear_ratio"]),
    ((2, "lower_rad"), 0.0, ["'quill'", "lower_rad", "lower_m"]),
    ((1, "lamda"), 1.0, ["'elbow'", "lamda"]),
    ((1, "kind"), "floating", ["'elbow'", "kind"]),
    ((1, "damping_N_m_s"), -1.0, ["'elbow'", "damping_N_m_s"]),
    ((None, "tool_link"), "link1", ["tool_link", "link1"]),
    ((None, "gravity_m_s2"), [0, 0], ["gravity_m_s2"]),
    ((None, "angles"), "absolute", ["'quill'", "absolute"]),
]


@pytest.mark.parametrize(("path", "value", "words"), BAD_TOML, ids=[f"{p[1]}={v}" for p, v, _ in BAD_TOML])
def test_bad_toml_is_refused_naming_joint_and_key(path, value, words):
    with pytest.raises(ParameterError) as exc:
        arms.from_table(edit(path, value))
    for w in words:
        assert w in str(exc.value), (w, str(exc.value))


def test_joint_counts():
    t = scara_table()
    with pytest.raises(ParameterError, match="n = 0"):
        arms.from_table({**t, "joints": []})
    j = t["joints"][0]
    seven = [{**j, "name": f"j{i}", "link": f"l{i}"} for i in range(7)]
    with pytest.raises(ParameterError, match="n = 7"):
        arms.from_table({**t, "joints": seven})
    fixed = [{k: v for k, v in j.items() if k in ("name", "kind", "link", "mass_kg", "com_m")} | {"kind": "fixed"}]
    with pytest.raises(ParameterError, match="inertia_kg_m2"):
        arms.from_table({**t, "joints": fixed})
    with pytest.raises(ParameterError, match="n = 0"):
        Chain((Joint("f", "fixed", "l"),))


def bad_urdf(old, new, count=1):
    text = SCARA_URDF.read_text()
    assert old in text
    return text.replace(old, new, count)


BAD_URDF = [
    ('<mass value="5.0"/>', '<mass value="0.0"/>', ["'elbow'", "mass_kg"]),
    ('<mass value="5.0"/>', '<mass value="-1.0"/>', ["'elbow'", "mass_kg"]),
    ('<axis xyz="0.0 0.0 -1.0"/>', '<axis xyz="0.0 0.0 0.0"/>', ["'quill'", "axis"]),
    ('lower="0.0" upper="0.21"', 'lower="0.3" upper="0.21"', ["'quill'", "lower_m"]),
    ('gear_ratio="314.1592653589793"', 'gear_ratio="0.0"', ["'quill'", "gear_ratio"]),
]


@pytest.mark.parametrize(("old", "new", "words"), BAD_URDF)
def test_bad_urdf_is_refused_naming_joint_and_key(old, new, words):
    with pytest.raises(ParameterError) as exc:
        arms.from_urdf(bad_urdf(old, new))
    for w in words:
        assert w in str(exc.value), (w, str(exc.value))


def test_bad_urdf_tensor_and_tool_link():
    text = SCARA_URDF.read_text()
    start = text.index("<inertia ", text.index('<link name="link1">'))
    end = text.index("/>", start)
    t = text[:start] + '<inertia ixx="0.01" ixy="0.0" ixz="0.0" iyy="0.01" iyz="0.0" izz="0.05"' + text[end:]
    with pytest.raises(ParameterError, match=r"'shoulder'.*inertia_kg_m2.*triangle"):
        arms.from_urdf(t)
    t = text[:start] + '<inertia ixx="0.1" ixy="0.0" ixz="0.0" iyy="-0.1" iyz="0.0" izz="0.1"' + text[end:]
    with pytest.raises(ParameterError, match=r"'shoulder'.*inertia_kg_m2.*positive definite"):
        arms.from_urdf(t)
    with pytest.raises(ParameterError, match="tool_link 'nowhere'"):
        arms.from_urdf(SCARA_URDF, tool_link="nowhere")
    with pytest.raises(ParameterError, match="does not exist"):
        arms.from_urdf(ROOT / "no_such.urdf")


def test_missing_parser_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "yourdfpy", None)
    with pytest.raises(MissingDependencyError, match=r"scarapid\[urdf\]"):
        arms.from_urdf(SCARA_URDF)


# ---- (d) round trips -----------------------------------------------------------------------


def test_round_trips(rng):
    chains = [arms.load(SCARA_TOML), arms.zhang_chain(scarapid.model("zhang").params),
              arms.ngamsom_chain(scarapid.model("ngamsom").params)] + [random_chain(rng) for _ in range(20)]
    for c in chains:
        assert arms.from_urdf(c.to_urdf()) == c
        assert arms.from_table(arms.to_table(c)) == c
        assert Chain.from_dict(c.to_dict()) == c
        assert arms.from_urdf(c.to_urdf()).digest() == c.digest()
    assert len({c.digest() for c in chains}) == len(chains)
    moved = dataclasses.replace(chains[0].joints[0], damping=0.6)
    assert chains[0].with_(joints=(moved, *chains[0].joints[1:])).digest() != chains[0].digest()


def test_example_toml_and_urdf_are_the_same_arm():
    chain = arms.load(SCARA_TOML)
    assert arms.load(SCARA_URDF) == chain
    assert SCARA_URDF.read_text() == chain.to_urdf(), "examples/arms/scara4.urdf is stale: write it with to_urdf()"
    assert arms.from_table({"urdf": "scara4.urdf"}, SCARA_TOML.parent) == chain
    assert chain.n_joints == 4 and chain.joint_names == ("shoulder", "elbow", "quill", "wrist")
    g = arms.from_table({"urdf": "scara4.urdf", "gravity_m_s2": [0.0, 0.0, -9.80665]}, SCARA_TOML.parent)
    assert g.gravity_m_s2 == (0.0, 0.0, -9.80665)


# ---- (e) URDF shapes that are not a serial chain -------------------------------------------


def _urdf(body: str) -> str:
    inert = '<inertial><mass value="1.0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>'
    return f'<robot name="r"><link name="base"/>{body.replace("INERT", inert)}</robot>'


def _j(name, parent, child, kind="continuous"):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')


def test_urdf_tree_loop_type_and_inertial_are_refused_by_name():
    two = '<link name="a">INERT</link><link name="b">INERT</link>'
    tree = _urdf(two + _j("ja", "base", "a") + _j("jb", "base", "b"))
    with pytest.raises(ParameterError, match=r"link 'base'.*\['ja', 'jb'\].*tree"):
        arms.from_urdf(tree)
    assert arms.from_urdf(tree, tool_link="b").joint_names == ("jb",)
    loop = _urdf('<link name="a">INERT</link><link name="b">INERT</link>'
                 + _j("ja", "base", "a") + _j("jb", "a", "b") + _j("jc", "base", "b"))
    with pytest.raises(ParameterError, match=r"link 'b'.*'jb' and 'jc'.*closed loop"):
        arms.from_urdf(loop)
    planar = _urdf('<link name="a">INERT</link>' + _j("ja", "base", "a", "planar"))
    with pytest.raises(ParameterError, match=r"joint 'ja'.*'planar'.*not supported"):
        arms.from_urdf(planar)
    floating = _urdf('<link name="a">INERT</link>' + _j("ja", "base", "a", "floating"))
    with pytest.raises(ParameterError, match=r"joint 'ja'.*'floating'"):
        arms.from_urdf(floating)
    bare = _urdf('<link name="a">INERT</link><link name="b"/>' + _j("ja", "base", "a") + _j("jb", "a", "b"))
    with pytest.raises(ParameterError, match=r"joint 'jb'.*link 'b' has no inertial"):
        arms.from_urdf(bare)


# ---- closed-form inverse kinematics --------------------------------------------------------


@codegen
def test_ik_inverts_fk(rng):
    chain = arms.load(SCARA_TOML)
    f = functions(chain)
    p = chain_mod.values(chain.to_dict())
    n = 500
    lo = np.array([j.limits.lower if j.limits else -np.pi for j in chain.moving_joints])
    hi = np.array([j.limits.upper if j.limits else np.pi for j in chain.moving_joints])
    q = rng.uniform(lo, hi, (n, 4))
    q[:, 1] = np.where(np.abs(q[:, 1]) < 0.05, 0.5, q[:, 1])  # away from the stretched arm
    pos, R = batch(f["fk_pose"], n, q, p)
    yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    target = np.column_stack([pos[:, :3], yaw])
    for s in (1.0, -1.0):
        qi = batch(f["ik"], n, target, np.full(n, s), p)[0]
        pos2, R2 = batch(f["fk_pose"], n, qi, p)
        np.testing.assert_allclose(pos2, pos, rtol=0, atol=1e-12)
        np.testing.assert_allclose(R2, R, rtol=0, atol=1e-12)
        # one branch gives back the joint angles themselves (modulo 2 pi)
        same = np.sign(q[:, 1]) == -s
        dq = (qi[same] - q[same] + np.pi) % (2 * np.pi) - np.pi
        np.testing.assert_allclose(np.where([True, True, False, True], dq, qi[same] - q[same]), 0, atol=1e-9)
    for model, make in (("zhang", arms.zhang_chain), ("ngamsom", arms.ngamsom_chain)):
        arm = scarapid.model(model)
        c = make(arm.params)
        f2, p2 = functions(c), chain_mod.values(c.to_dict())
        xy = np.column_stack([rng.uniform(0.15, 0.45, 100), rng.uniform(-0.3, 0.3, 100)])
        for s in (1.0, -1.0):
            qi = batch(f2["ik"], 100, xy, np.full(100, s), p2)[0]
            close(qi, arm.ik(xy, s), 1e-12, f"{model} ik")
            np.testing.assert_allclose(batch(f2["fk"], 100, qi, p2)[0][:, :2], xy, rtol=0, atol=1e-12)


@codegen
def test_no_ik_for_other_chains_and_the_derivation_contract(rng):
    from codegen.derive import derive

    chain = random_chain(rng, 3)
    assert "ik" not in functions(chain)
    spec = chain_mod.chain_model("rnd", chain.to_dict())
    out = derive(spec)
    assert set(out) >= {f"rnd_{k}" for k in ("mass_matrix", "bias", "rhs", "fk_pose", "geometric_jacobian")}
    g = out["rnd_rhs"]
    assert g.params == tuple(pp.name for pp in spec.params) and g.meta["n_joints"] == 3
    assert g.function.size_in(1) == (6, 1) and g.function.name_in() == ["t", "x", "u", "p"]
    assert [c for c, _ in spec.coordinates] == list(chain.joint_names)
    # one structure, two sets of numbers: the same functions
    other = dataclasses.replace(chain.joints[0], origin_xyz_m=(0.1, 0.2, 0.3))
    c2 = chain.with_(joints=(other, *chain.joints[1:]))
    assert chain_mod.structure_digest(c2.to_dict()) == chain_mod.structure_digest(chain.to_dict())
    assert c2.digest() != chain.digest()


def test_drive_and_limits_shapes():
    j = Joint("j", "prismatic", "l", inertial=Inertial(1.0, (0, 0, 0), 0.1), limits=Limits(0.0, 0.2),
              drive=Drive(1e-4, -314.0))
    c = Chain((j,))
    assert c.n_joints == 1 and c.joints[0].drive.gear_ratio == -314.0
    with pytest.raises(ParameterError, match=r"'j'.*upper_m is missing"):
        Chain((dataclasses.replace(j, limits=Limits(0.0)),))
    with pytest.raises(ParameterError, match=r"'k'.*a fixed joint has no damping"):
        Chain((j, Joint("k", "fixed", "m", damping=1.0)))

