"""Ngamsom's graphical robust PID for a load-varying SCARA (P. Ngamsom).

Modules: ``error_dynamics`` (generated A(t, m_p), B(t, m_p), w(t)),
``bounds`` (the ten uncertain elements), ``design`` (CARE, K, Theorem 1, the
compiled Z grid), ``certify`` (vertex test, frozen corners, LMI, Floquet),
``simulate`` (nonlinear closed loop), ``compare`` (sliding mode, computed
torque) and ``paper`` (the printed numbers).
"""
