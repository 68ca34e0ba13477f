"""The numbers the README and docs print come from a fresh run.

The report is built once; every row of docs/zhang.md's results tables must be
a row of its Zhang section, and each result the README's tables quote is
recomputed from the report's metrics and formatted as the README prints it.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent


def _exp(x: float, digits: int) -> str:
    """x in the README's exponent form: 9.0e-4, 1e-3."""
    return f"{x:.{digits}e}".replace("e-0", "e-").replace("e+0", "e+")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    import matplotlib

    matplotlib.use("Agg")
    from scarapid.report import build_report

    res = build_report(sections=["zhang", "ngamsom"])
    path = tmp_path_factory.mktemp("report") / "report.md"
    res.files["report.md"](path)  # only the markdown; the figures are not drawn
    return path.read_text(), res.data["metrics"]


def test_docs_zhang_tables_are_rows_of_the_report(report):
    text, _ = report
    doc = (ROOT / "docs" / "zhang.md").read_text()
    block = doc[doc.index("<!-- report rows -->") : doc.index("<!-- /report rows -->")]
    rows = [ln for ln in block.splitlines() if ln.startswith("|") and not ln.startswith("|---")]
    assert len(rows) > 20
    missing = [r for r in rows if r not in text.splitlines()]
    assert not missing, missing


def test_readme_result_tables_match_the_run(report):
    _, m = report
    readme = (ROOT / "README.md").read_text()
    z, n = m["zhang"], m["ngamsom"]
    sim, ls, tu = z["simulate"], z["load_study"], z["tune"]
    g = z["design"]["gains"]
    rho = n["printed_minus_0p04"]["rho_with_paper_sign_at_eta_90"][0]
    paper_sign = f"| {n['grid_paper_paper']['max_eig_Z_at_3_90']:.3f}; −0.04 only at ρ = {rho:.4f} |"
    paper_sign = paper_sign.replace("-", "−", 1)  # the README's minus sign
    quoted = [
        f"| {g['KP'][0]:.5g}, {g['KP'][1]:.5g} |",
        f"| {g['KI'][0]:.5g}, {g['KI'][1]:.5g} |",
        f"| {g['KD'][0]:.5g}, {g['KD'][1]:.5g} |",
        f"| {sim['physical_I_ab4']['e_tf_mm']:.3f} mm (met) |",
        f"| {sim['physical_I_ab4']['J_mm2']:.3f} mm² (**not met**, limit 2.5) |",
        f"| {sim['paper_I_ab4']['e_tf_mm']:.3f} mm, {sim['paper_I_ab4']['J_mm2']:.3f} mm² |",
        f"| {ls['routh'][0]:.2f} / {ls['routh'][1]:.2f} kg |",
        f"| {ls['coupled_linear_at_rest_end']:.3f} kg / [{ls['nonlinear_bracket'][0]:.3f}, "
        f"{ls['nonlinear_bracket'][1]:.3f}] kg |",
        f"| {ls['coupled_linear_min_along_path']:.3f} kg (an indicator only) |",
        f"\\|e(t_f)\\| = {tu['e_tf_mm']:.3f} mm, J = {tu['J_mm2']:.4f} mm²",
        f"Table 2 (2,2) = {n['bounds_0p6m2']['B_width'][1][1]:.2f} 1/(kg·m²)",
        f"every entry within {max(np.max(np.abs(v)) for k, v in n['bounds_1p2m2'].items() if k.endswith('_diff')):.3f}",
        f"within {n['design_3_90']['max_abs_dev_from_printed']:.2f} of every printed entry",
        f"| {n['grid_paper_correct']['max_eig_Z_at_3_90']:.1f} (no point",
        paper_sign,
        f"{n['printed_minus_0p04']['rho_with_paper_sign_at_eta_90'][0]:.4f} |",
        f"LMI decay rate {n['lmi_0p6m2']['lmi_alpha_per_s']:.3f} 1/s",
        f"Floquet max \\|μ\\| = {n['floquet_0p6m2']['max_multiplier_abs']:.4f}",
    ]
    sims = n["simulations"]
    worst = {
        c: max(max(v["max_e_after_6s_rad"]) for k, v in sims.items() if k.startswith(c)) for c in ("case1", "case2")
    }
    quoted.append(f"| {worst['case1']:.4f} / {worst['case2']:.4f} rad |")
    quoted.append(f"| {max(max(v['max_Tc_after_6s_Nm']) for v in sims.values()):.2f} N·m |")
    c2 = max(max(v["max_Tc_Nm"]) for k, v in sims.items() if k.startswith("case2"))
    quoted.append(f"| {c2:.2f} N·m (−K x(0) alone: ")
    ob = [n[f"outer_bounds_{k}"] for k in ("0p6m2", "1p2m2")]
    gap = max(o["max_gap"] for o in ob)
    cells = " / ".join(f"{o['cells']:,}".replace(",", " ") for o in ob)
    quoted.append(
        f"every inner extreme within {_exp(gap, 1)} of the outer box (tolerance {_exp(ob[0]['tolerance'], 0)}), "
        f"2.07 and 4.14 kg; {cells} cells |"
    )
    ct = [n[f"continuum_{k}"] for k in ("0p6m2", "1p2m2")]
    assert all(c["certified"] for c in ct)
    quoted.append(
        f"guaranteed decay rate {ct[0]['decay_rate']:.4f} 1/s (2.07 kg), {ct[1]['decay_rate']:.4f} 1/s (4.14 kg); "
        "sampled hull "
    )
    missing = [q for q in quoted if q not in readme]
    assert not missing, missing
    # the sampled-hull rate is the decay rate of the P that a 12-step bisection of SDPs found: it is
    # resolved to one step, (upper bound) / 2^12 = 2e-4 1/s, and moves within it between solver releases
    printed = re.search(r"sampled hull (\d\.\d+) / (\d\.\d+) \(to one bisection step, 2e-4 1/s", readme)
    assert printed, "the README's sampled-hull rates"
    got = [c["verification"]["sdp_sampled_rate_per_s"] for c in ct]
    assert np.allclose([float(v) for v in printed.groups()], got, rtol=0, atol=2e-4), (printed.groups(), got)


def test_readme_digital_findings_match_a_fresh_run():
    import matplotlib

    matplotlib.use("Agg")
    from scarapid.report import build_report
    from scarapid.sections.digital import findings

    metrics = build_report(sections=["digital"]).data["metrics"]["digital"]
    readme = (ROOT / "README.md").read_text()
    block = readme[readme.index("<!-- digital findings -->\n") + 26 : readme.index("<!-- /digital findings -->")]
    assert block == findings(metrics), "regenerate with scarapid.sections.digital.findings"


def _numbers(line: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", line)]


@pytest.mark.slow
def test_the_robustness_guide_prints_what_its_commands_print(tmp_path, monkeypatch, capsys):
    """Every ``console`` block of docs/guide/robust.md is its command's output (the LMI's to 1e-3: an SDP)."""
    import shlex

    from scarapid import cli

    page = (ROOT / "docs" / "guide" / "robust.md").read_text()
    blocks = re.findall(r"```console\n\$ (.*?)\n(.*?)\n```", page, flags=re.S)
    assert len(blocks) == 6
    example = str(ROOT / "examples" / "my_arm_uncertain.toml")
    monkeypatch.chdir(tmp_path)  # --out out/ writes here
    for command, shown in blocks:
        argv = [example if a == "examples/my_arm_uncertain.toml" else a for a in shlex.split(command)[1:]]
        code = cli.main(argv)
        out = capsys.readouterr()
        got = (out.out if code == 0 else out.err).rstrip().splitlines()
        want = shown.splitlines()
        if want[0] == "...":  # the tail of a long output
            want, got = want[1:], got[-(len(want) - 1) :]
        assert len(got) == len(want), (command, got)
        for g, w in zip(got, want):
            if "LMI" in w and g != w:
                assert re.sub(r"[\d.]+", "#", g) == re.sub(r"[\d.]+", "#", w), (command, g, w)
                np.testing.assert_allclose(_numbers(g), _numbers(w), rtol=1e-3)
            else:
                assert g == w, command
