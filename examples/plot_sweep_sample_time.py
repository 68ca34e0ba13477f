"""
A distributed sweep: sample time and delay of Zhang's controller
================================================================

``scarapid.sweeps`` runs chunks of compiled ``run_batch`` calls on a Dask cluster into a Parquet
dataset that survives interruptions. ``scarapid sweep`` starts a local cluster of worker processes
by itself; here the script starts one in its own process (worker threads: the compiled batches
release the GIL) and hands its address over, as one would hand over a remote scheduler's. This sweep runs the
Zhang preset as a digital controller over 24 sample times, with and without a one-sample
computation delay, and reads the results back as a pandas DataFrame.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
from dask.distributed import LocalCluster

from scarapid import sweeps

spec_text = """
description = "Zhang's printed gains as a digital controller: sample time x delay"
scenario = "zhang"
chunk_size = 24

[set]
"simulation.method" = "dopri5"   # the sample instants are breakpoints of the adaptive method

[[axis]]
key = "controller.delay_samples"
values = [0, 1]

[[axis]]
key = "controller.sample_time_s"
logspace = [0.0005, 0.02, 24]   # s

[outputs]
metrics = ["e_tf_mm", "J_mm2", "max_abs_tau_Nm"]
"""
work = Path(tempfile.mkdtemp())
(work / "spec.toml").write_text(spec_text)
spec = sweeps.read_spec(work / "spec.toml")
with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
    info = sweeps.run(spec, work / "results", scheduler=cluster.scheduler_address, progress=False)
df = sweeps.load(work / "results")
print(f"{len(df)} runs in {info['n_chunks']} chunks, {info['elapsed_s']:.2f} s ({info['runs_per_s']:.0f} runs/s)")
print(df[["controller.delay_samples", "controller.sample_time_s", "e_tf_mm", "J_mm2"]].head(6).to_string(index=False))

# %%
# The tip error at the end of the move against the sample time. With a one-sample delay the loop
# loses stability between 11 and 16 ms; without it, the error stays within the 2.5 mm requirement.

fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for delay, group in df.groupby("controller.delay_samples"):
    ax.loglog(1e3 * group["controller.sample_time_s"], group["e_tf_mm"], "o-", ms=3,
              label=f"delay {delay} sample(s)")
ax.axhline(2.5, color="r", ls="--", lw=1, label="requirement 2.5 mm")
ax.set_xlabel("sample time T_s [ms]")
ax.set_ylabel("|e(t_f)| [mm]")
ax.set_title("Zhang's printed gains as a digital controller (a sweep of 48 runs)")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
