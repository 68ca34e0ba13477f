"""Plots of results; every function returns the matplotlib Axes it drew on."""

from __future__ import annotations


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    return ax


def time_response_plot(result, ax=None, states=None):
    """States of a SimulationResult against time (s)."""
    ax = _axes(ax)
    idx = range(result.x.shape[1]) if states is None else [result.state_names.index(s) for s in states]
    for i in idx:
        ax.plot(result.t, result.x[:, i], label=result.state_names[i])
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("state (rad, rad/s)")
    ax.set_title(f"{result.rhs} ({result.method})")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax
