"""The thresholds of the claims, fixed here before looking at any run.

* "< 1 mm" is the paper's own criterion (:data:`ONE_MM`);
* "tracks" = RMS error at most :data:`TRACK_FRACTION` (5 %) of the paper's
  trajectory amplitude, 0.1 m and π/20 rad (eqs. 41–43): 5 mm, 7.85 mrad;
* "bounded" = maximum error at most :data:`BOUNDED_FRACTION` (10 %) of the
  amplitude: 10 mm;
* "robust" = error with the perturbation at most :data:`ROBUST_RATIO`
  (1.5×) the error of the unperturbed twin of the same duration;
* force tracking: ``|mean F_y − F_d| ≤`` :data:`FORCE_TOLERANCE_N` (0.05 N).
"""

from __future__ import annotations

import math

#: The paper's error criterion for FL-PD [m].
ONE_MM = 1e-3
#: The Kp from which the paper says FL-PD error is below 1 mm [1/s²].
PAPER_KP = 400.0
#: Paper trajectory amplitudes (eqs. 41–43): position [m], orientation [rad].
PAPER_AMPLITUDE_M = 0.1
PAPER_AMPLITUDE_RAD = math.pi / 20
#: "tracks": RMS error ≤ this fraction of the amplitude.
TRACK_FRACTION = 0.05
#: "bounded": max error ≤ this fraction of the amplitude.
BOUNDED_FRACTION = 0.10
#: "robust": perturbed error ≤ this × unperturbed error.
ROBUST_RATIO = 1.5
#: Force tracking tolerance on |mean F − F_d| [N].
FORCE_TOLERANCE_N = 0.05
#: "starts as the robust PD": NN / frozen error over the first START_WINDOW_S within this band.
START_BAND = (0.9, 1.1)
START_WINDOW_S = 0.1

TRACK_MM = 1e3 * TRACK_FRACTION * PAPER_AMPLITUDE_M
TRACK_MRAD = 1e3 * TRACK_FRACTION * PAPER_AMPLITUDE_RAD
BOUNDED_MM = 1e3 * BOUNDED_FRACTION * PAPER_AMPLITUDE_M
