"""The robust chain: ``scarapid bounds``, ``design-map`` and ``certify`` on any scenario.

- :mod:`~scarapid.robust.commands`: the bounds of a scenario's error linearisation over its
  operating set (sampled, and guaranteed from the interval tape where it covers the set) and
  Theorem 1's design map on its sampled box.
- :mod:`~scarapid.robust.certificate`: the certificates of a scenario's loop (Theorem 1, the
  vertex test, the frozen corners, the LMI, Floquet, the continuum).
- :mod:`~scarapid.robust.cli`: their argument parsing.

The floor stands above the papers: it binds a scenario to the design floor's generic math
(:mod:`~scarapid.design.robust`, :mod:`~scarapid.design.lyapunov`) and to Ngamsom's interval
tape (:mod:`scarapid.ngamsom.bounds`, :mod:`scarapid.ngamsom.continuum`).
"""
