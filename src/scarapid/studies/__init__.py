"""Studies over scenarios: many compiled runs of one scenario, summarised into tables and figures.

``sampling``: how a continuous design degrades when it is run as a digital
controller (sample time, computation delay) on saturating actuators (torque
limit, anti-windup). Command line: ``scarapid study sampling``.
"""

from scarapid.studies.sampling import SamplingStudy, sampling_study

__all__ = ["SamplingStudy", "sampling_study"]
