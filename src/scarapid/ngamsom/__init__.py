"""Ngamsom's graphical robust PID for a load-varying SCARA (P. Ngamsom).

A tenant of the package: the paper's data, dialect and studies on top of the paper-free design
floor (:mod:`scarapid.design`) and the scenario floor; nothing below imports it. Modules:
``error_dynamics`` (generated A(t, m_p), B(t, m_p), w(t)), ``bounds`` (the ten uncertain
elements, sampled and guaranteed), ``intervals`` (the design floor's interval engine bound to the
paper's tape), ``design`` (the printed or derived box, K, Theorem 1, the compiled Z grid),
``certify`` (vertex test, frozen corners, LMI, Floquet), ``continuum`` (the certificate for every
t and payload), ``simulate`` (the presets' nonlinear closed loops, the paper's metric windows),
``compare`` (sliding mode, computed torque), ``study`` (what each command computes), ``cli``
(argument parsing only), ``plots`` and ``paper`` (the printed numbers).
"""
