"""The design floor: gain synthesis that names no paper and no scenario.

- :mod:`~scarapid.design.pole_placement`: the PID gains that place the closed-loop roots of a
  joint (Zhang's Eq. 29), vectorised, and the motor behind a gear from two effective inertias.
- :mod:`~scarapid.design.riccati`: the Riccati design K = eta rho B'P, Theorem 1's Z over an
  uncertain model (:class:`~scarapid.design.riccati.Box`) and its surface over a (rho, eta) grid.
- :mod:`~scarapid.design.operating_set`: the extremes of the elements of A(t, m_p), B(t, m_p)
  over an operating set (the one sample-then-refine search), and the Riccati design of a scenario.
- :mod:`~scarapid.design.intervals`: guaranteed interval and Taylor-model enclosures of a
  generated function, evaluated from its instruction tape.
- :mod:`~scarapid.design.loop_shaping`: per joint, the PID whose loop on the decoupled plant
  1 / (J s^2 + B s), continuous or sampled, crosses 0 dB at a given frequency with a given phase
  margin.

The floor imports the leaves, the compiled core and the mechanics, never a scenario, a study or a
paper; the papers bind it to their printed data.
"""
