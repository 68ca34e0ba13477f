"""``scarapid arm info|urdf|check FILE``: an arm description read, summarised, written as URDF, or compiled and
compared with Pinocchio."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from scarapid.errors import ParameterError

if TYPE_CHECKING:
    from scarapid._io import CommandResult
    from scarapid.arms.chain import Chain

#: the unit of a joint position and of its limits, by joint kind
_UNIT = {"revolute": "rad", "continuous": "rad", "prismatic": "m"}


def _chain(args: argparse.Namespace) -> Chain:
    from scarapid.arms.table import load  # reads TOML/URDF (yourdfpy for URDF): not to build the parser

    return load(args.file)


def _info(args: argparse.Namespace) -> CommandResult:
    from scarapid._io import CommandResult

    chain = _chain(args)
    joints = [j for j in chain.joints if j.moving]
    data = {
        "n_joints": chain.n_joints,
        "joint_names": list(chain.joint_names),
        "kinds": [j.kind for j in joints],
        "units": [_UNIT[j.kind] for j in joints],
        "link_mass_kg": sum(j.inertial.mass_kg for j in chain.joints if j.inertial is not None),
        "gravity_m_s2": list(chain.gravity_m_s2),
        "digest": chain.digest(),
    }
    kinds = ", ".join(f"{j.name} ({j.kind}, q in {_UNIT[j.kind]})" for j in joints)
    text = (f"{chain.n_joints} joints: {kinds}\n"
            f"link mass {data['link_mass_kg']:.6g} kg, gravity {tuple(chain.gravity_m_s2)} m/s^2\n"
            f"description digest {data['digest']}")
    return CommandResult(data, text)


def _urdf(args: argparse.Namespace) -> CommandResult:
    from scarapid._io import CommandResult, check_out_dir, write_outputs

    if args.urdf_out is None:
        raise ParameterError("arm urdf needs --out FILE.urdf, the file to write")
    dest = Path(args.urdf_out)
    if dest.suffix.lower() != ".urdf" or dest.is_dir():
        raise ParameterError(f"--out {dest} must name a .urdf file")
    check_out_dir(dest.parent)  # before the arm is read
    text = _chain(args).to_urdf()
    write_outputs(dest.parent, {dest.name: lambda path: path.write_text(text)})
    return CommandResult({"out": str(dest), "bytes": len(text.encode())}, f"wrote {dest} ({len(text)} characters)")


def _check(args: argparse.Namespace) -> CommandResult:
    from scarapid._io import CommandResult
    from scarapid._optional import require
    from scarapid.arms.check import N_STATES, RTOL, check  # the compiled core and Pinocchio: not to build the parser
    from scarapid.arms.compiled import load_arm

    require("pinocchio")  # before anything is built
    arm = load_arm(args.file)
    data = check(arm)
    width = max(map(len, data["max_rel_error"]))
    rows = "\n".join(f"  {k:<{width}}  {v:.3g}{'' if v <= RTOL else '  FAILED'}"
                     for k, v in data["max_rel_error"].items())
    built = arm.build_report
    how = f"built in {built['build_s']:.1f} s" if built["built"] else "loaded from the cache"
    verdict = "passed" if data["passed"] else "FAILED"
    text = (f"{arm.chain.name}: {arm.n_joints} joints ({', '.join(arm.joint_names)}), compiled family {how}\n"
            f"largest relative error against Pinocchio at {N_STATES} random states (tolerance {RTOL:g}):\n"
            f"{rows}\n{verdict}")
    return CommandResult(data, text, exit_code=0 if data["passed"] else 1)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
             common: argparse.ArgumentParser) -> None:
    """Add ``arm info``, ``arm urdf`` and ``arm check``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The command line's subcommands, to add the command to.
    common : argparse.ArgumentParser
        Parent parser with the options every command takes (--json, --debug, --quiet).
    """
    hlp = "an arm as data: a TOML [arm] table or a URDF file, summarised, written as URDF or checked"
    p = subparsers.add_parser("arm", help=hlp, description=hlp)
    sub = p.add_subparsers(dest="arm_command", required=True, metavar="{info,urdf,check}")
    i = sub.add_parser("info", parents=[common], help="joints, their kinds and units, mass, gravity")
    i.add_argument("file", help="a .toml file holding [arm], or a .urdf file")
    i.set_defaults(func=_info)
    u = sub.add_parser("urdf", parents=[common], help="write the URDF of an arm (reading it back gives the same arm)")
    u.add_argument("file", help="a .toml file holding [arm], or a .urdf file")
    u.add_argument("--out", dest="urdf_out", metavar="FILE.urdf", required=True,
                   help="the URDF file to write (atomically)")
    u.set_defaults(func=_urdf)
    c = sub.add_parser("check", parents=[common],
                       help="build the arm and compare it with Pinocchio at random states (exit 1 when it disagrees)")
    c.add_argument("file", help="a .toml file holding [arm], or a .urdf file")
    c.set_defaults(func=_check)
