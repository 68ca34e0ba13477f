"""Arms as data: a serial chain of joints, from a TOML table, a URDF file or Python.

:class:`Chain` is the validated description (joints, link inertials, damping, friction, drives,
limits, tool point, gravity); :func:`from_table` reads ``[arm]``, :func:`from_urdf` a URDF file,
:func:`load` either; :meth:`Chain.to_urdf` writes it back; ``codegen/models/chain.py`` derives
its mechanics from :meth:`Chain.to_dict`.
"""

from scarapid.arms.chain import MAX_JOINTS, Chain, Drive, Friction, Inertial, Joint, Limits, to_urdf
from scarapid.arms.papers import ngamsom_chain, zhang_chain
from scarapid.arms.table import from_table, load, to_table
from scarapid.arms.urdf import from_urdf

__all__ = [
    "MAX_JOINTS",
    "Chain",
    "Drive",
    "Friction",
    "Inertial",
    "Joint",
    "Limits",
    "from_table",
    "from_urdf",
    "load",
    "ngamsom_chain",
    "to_table",
    "to_urdf",
    "zhang_chain",
]
