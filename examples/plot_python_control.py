"""
python-control: responses, linearisations and your own controller
==================================================================

A scenario result converts to ``control.TimeResponseData`` with named signals; the arm and any
continuous closed loop linearise to ``control.StateSpace``; and the arm becomes a
``control.NonlinearIOSystem`` that a controller written with python-control can drive.
"""

import time

import control as ct
import matplotlib.pyplot as plt
import numpy as np

import scarapid
from scarapid.control import arm_system
from scarapid.zhang import drive

# %%
# A run as a TimeResponseData: signals first, time last.

res = scarapid.load_scenario("zhang").run()
resp = res.to_control()
print("outputs:", resp.output_labels)
print("states:", resp.state_labels, "inputs:", resp.input_labels)
print("shape of the outputs (signals, times):", resp.outputs.shape)

# %%
# The coupled closed loop at rest after the move (t = 2 s) and its slowest and fastest poles.

lin = scarapid.load_scenario("zhang").linearize(2.0)
poles = np.linalg.eigvals(lin.A)
print(f"closed-loop poles at rest: real parts from {poles.real.min():.1f} to {poles.real.max():.2f} 1/s")

# %%
# Ngamsom's printed PID written with python-control, driving the compiled arm (1 kg payload, no
# disturbance), against the same loop compiled as a scenario.

sc = scarapid.load_scenario("ngamsom-case2", {"payload": {"kind": "constant", "mass_kg": 1.0},
                                              "disturbance": {"kind": "none"}, "simulation.t_end": 1.0,
                                              "simulation.output_dt": 0.01})
K = np.asarray(sc.controller.gain(sc))


def r(t):
    return np.array([np.sin(t), np.cos(t)]), np.array([np.cos(t), -np.sin(t)])


plant = arm_system(scarapid.model("ngamsom", m_p=1.0))
pid = ct.nlsys(lambda t, z, u, p: r(t)[0] - u[:2],
               lambda t, z, u, p: -K @ np.concatenate([z, r(t)[0] - u[:2], r(t)[1] - u[2:]]),
               states=["int_e1", "int_e2"], inputs=plant.output_labels, outputs=["tau1", "tau2"], name="pid")
loop = ct.interconnect([plant, pid], inputs=[], outputs=plant.output_labels)

t0 = time.perf_counter()
compiled = sc.run()
t_compiled = time.perf_counter() - t0
x0 = np.concatenate([compiled.q[0], compiled.qd[0], [0.0, 0.0]])
t0 = time.perf_counter()
ours = ct.input_output_response(loop, compiled.t, 0, x0, solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
t_python = time.perf_counter() - t0
dev = np.abs(ours.outputs[:2].T - compiled.q).max()
print(f"largest difference of the joint angles: {dev:.2e} rad")
print(f"input_output_response {t_python:.2f} s, compiled {1e3 * t_compiled:.2f} ms: {t_python / t_compiled:.0f}x")

fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for k in range(2):
    ax.plot(compiled.t, compiled.e[:, k], label=f"e{k + 1}, compiled")
    ax.plot(ours.time, r(ours.time)[0][k] - ours.outputs[k], "--", label=f"e{k + 1}, python-control")
ax.set_xlabel("time t [s]")
ax.set_ylabel("joint error e = r - q [rad]")
ax.set_title("Ngamsom's PID: python-control loop vs compiled scenario")
ax.grid(True, alpha=0.3)
ax.legend(fontsize=8)

# %%
# Zhang's per-joint closed loops (Eq. 27, corrected) carry signal names.

zs = scarapid.load_scenario("zhang")
ref, dist = drive.transfer_functions(drive.J_eff_of(zs), drive.drive_of(zs).B_eff, drive.gains_of(zs),
                                     drive.drive_of(zs).r, 0)
info = ct.step_info(ref)
print(f"joint 1, {ref.input_labels[0]} -> {ref.output_labels[0]}: rise time {info['RiseTime']:.4f} s, "
      f"settling time {info['SettlingTime']:.4f} s, overshoot {info['Overshoot']:.2f} %")
