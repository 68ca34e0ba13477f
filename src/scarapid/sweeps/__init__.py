"""Design-space sweeps and Monte Carlo studies over any scenario key, on Dask, into Parquet.

A sweep spec (:func:`read_spec`) names a base scenario and the axes over its
keys; :func:`run` computes the runs in chunks of compiled batches on a Dask
distributed cluster and writes each finished chunk as one Parquet file
beside ``_sweep.json``; re-running resumes. :func:`load` reads the results
back as one table; :func:`summarize` reports the feasible fraction, the best
runs and draws the heat map and the feasibility region.
"""

from scarapid.sweeps.runner import Interrupted, run
from scarapid.sweeps.spec import Spec, read_spec
from scarapid.sweeps.store import load, status
from scarapid.sweeps.summary import summarize

__all__ = ["Interrupted", "Spec", "load", "read_spec", "run", "status", "summarize"]
