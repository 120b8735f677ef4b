"""The named records a time loop takes its arguments in (numba compiles them as tuples)."""

from collections import namedtuple

import numpy as np

#: The track under the wheelsets (``railsim.inputs.track``): its kind code, coefficients, samples and
#: each wheelset's offset along it [m]; and the designed track's rows (curvature and cant under each
#: body, ``railsim.inputs.geometry.design_rows``; shape (0, 3) on straight track).
TrackInput = namedtuple("TrackInput", "kind coeffs samples offsets design")
#: The ``design`` of straight track: no rows.
STRAIGHT = np.zeros((0, 3))
#: The controlled dampers' law (``railsim.inputs.damper_laws``): its code (NO_LAW: the model's own
#: passive damper) and its parameter vector.
DamperInput = namedtuple("DamperInput", "kind law")
#: Step control: relative and absolute tolerances, the first step to try [s] (0: the loop's own) and
#: the longest step [s] (inf: none; the explicit adaptive loops' bound, ``simulate.step_bound``).
StepControl = namedtuple("StepControl", "rtol atol h0 max_step")
