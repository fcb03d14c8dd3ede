"""The thresholds of the claims, fixed here before looking at any run.

* "< 1 mm" is the paper's own criterion (:data:`ONE_MM`);
* "tracks" = RMS error at most :data:`TRACK_FRACTION` (5 %) of the paper's
  trajectory amplitude, 0.1 m and π/20 rad (eqs. 41–43): 5 mm, 7.85 mrad;
* "bounded" = maximum error at most :data:`BOUNDED_FRACTION` (10 %) of the
  amplitude: 10 mm;
* "robust" = error with the perturbation at most :data:`ROBUST_RATIO`
  (1.5×) the error of the unperturbed twin of the same duration;
* force tracking: ``|mean F_y − F_d| ≤`` :data:`FORCE_TOLERANCE_N` (0.05 N) and
  RMS force error ``≤`` :data:`FORCE_RMS_TOLERANCE_N` (0.1 N, see there);
* "not worse than the frozen twin": the NN's perturbed/unperturbed ratio at most
  :data:`FROZEN_MARGIN` (1.1×) the frozen twin's ratio (learning must not cost robustness);
* FL-PD Kp for 1 mm: the Kp where the RMS error crosses 1 mm (log-log interpolation
  between sweep points) within :data:`KP_BAND_FRACTION` (±25 %) of 400;
* transients: the force settles when ``|F − F_d|`` stays within
  :data:`SETTLE_FRACTION` (5 %) of ``F_d``; the transient window is the first
  :data:`TRANSIENT_WINDOW_S` (2 s, where every evaluation window starts);
* a not achievable impedance (claim C5) is re-tested at its amplitude ×
  limit / (:data:`ACHIEVABLE_MARGIN` × predicted peak torque).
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
#: Force tracking tolerance on the RMS of F − F_d over the evaluation window [N].
#:
#: Fixed from the physics of Fig. 4 before any run: the RMS holds the mean error
#: (allowed :data:`FORCE_TOLERANCE_N` = 0.05 N) plus the ripple. The ripple a
#: controller that "tracks" may leave is the position criterion (RMS 5 mm, 5 % of
#: the 0.1 m amplitude) seen through the environment (44) on the force axis: at the
#: 1 Hz of trajectory (41)–(43) its dynamic stiffness is
#: |K_e − M_e ω² + j B_e ω| = |10 − 19.7 + 6.3j| ≈ 11.6 N/m, so 5 mm ↔ 0.058 N.
#: Root-sum-square of the two: 0.077 N; rounded up to 10 % of F_d = 1 N
#: (the "bounded" fraction :data:`BOUNDED_FRACTION` applied to the force set-point).
FORCE_RMS_TOLERANCE_N = 0.1
#: NN perturbed/unperturbed error ratio ≤ this × the frozen twin's ratio.
FROZEN_MARGIN = 1.1
#: C1: the 1 mm crossing Kp within (1 ± this) × PAPER_KP.
KP_BAND_FRACTION = 0.25
#: Force settling band: |F − F_d| ≤ this × |F_d|.
SETTLE_FRACTION = 0.05
#: Transient window reported for the headline runs: [0, this] [s].
TRANSIENT_WINDOW_S = 2.0
#: C5: scaled-amplitude re-test keeps the predicted peak torque at limit / this.
ACHIEVABLE_MARGIN = 1.1
#: "starts as the robust PD": NN / frozen error over the first START_WINDOW_S within this band.
START_BAND = (0.9, 1.1)
START_WINDOW_S = 0.1

TRACK_MM = 1e3 * TRACK_FRACTION * PAPER_AMPLITUDE_M
TRACK_MRAD = 1e3 * TRACK_FRACTION * PAPER_AMPLITUDE_RAD
BOUNDED_MM = 1e3 * BOUNDED_FRACTION * PAPER_AMPLITUDE_M
#: "learning matters" (claim C8): leaving the NN output f̂ out of the force makes the RMS
#: position error at least this many times the full NN's.
LEARNING_MATTERS_RATIO = 1.2
#: ``nn_tuned`` (beyond the paper): RMS position error target over [2, 10] s [mm] (against x_c
#: with environment (44), against x_d in free space) and the frozen twin's minimum error ratio.
TUNED_RMS_MM = 0.5
TUNED_FROZEN_RATIO = 1.5
