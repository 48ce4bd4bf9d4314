#import "../lib.typ": *

== The adaptation made visible <sec-ch4-adaptation>

Notebook `notebooks/ch4_adaptation.ipynb`. Does the adaptive internal model adapt, and is
what it learns closer to the plant? Every re-identification of the IMC now records a
decision: *accepted* (the new model becomes the internal model), *frozen* (the identifier
kept its model; the reason is recorded), or *rejected as unstable*. In scenario 2 the
redesign is then *deployed* or *refused* (unsafe, or non-physical). Each deployed model is
compared with the *true plant*, the one the case simulates (mismatched in case III). The
measure is the relative step-response error over 15 s, ‖S#sub[model] − S#sub[true]‖ /
‖S#sub[true]‖, over all input-output pairs (`lfc.analysis.model_error`).

Three changes make this possible; each is tested against the true plant
(`tests/test_identification_truth.py`).

- *Interval means.* The first-order models are fed the mean of ΔP = ΔPm − ΔPtie over each
  0.1-s sample, instead of its value at the start of the sample. ΔP moves by up to 0.1 pu
  inside a sample after the step, and the sample aliases that motion into the ZOH model.
  The mean is the held value whose response matches to first order. Δf is a state and stays
  sampled. ΔPc is held by the plant, so its sample is exact.
- *Excitation judged on the data the fit uses.* The whole 30-s window is judged, or, for
  the recursive identifiers, the forgetting-weighted information matrix. The old criterion
  judged only the newest ten rows. These are always nearly collinear (condition 10#super[10]
  to 10#super[16]), so every update froze from 6 s on, while the window stays near
  10#super[2]. Only "data too poor" (`PoorExcitation`) freezes an update. Any other
  identifier error propagates, and a misconfigured identifier (or a window or warm-up shorter
  than its regressors) is refused when the IMC is built.
- *A structure that contains the case-III plant.* `GreyBoxAreaModel` identifies the
  interconnected areas (3.10)-(3.17), four states per area, from ΔPc to Δf, in their physical
  parameters 2H, D, R, Tg and Tt (ties nominal). It also estimates an unmeasured constant
  load per area. The method is prediction error with the load-noise Kalman predictor; the
  initial state and the loads are eliminated by variable projection. The scenario-2 redesign
  (`area_redesign`) rebuilds the MPC from every parameter it identified, Tg included.

#text(size: 6.5pt)[
#csv-table("/paper/generated/ch4_adaptation/tables/adaptation_counts.csv",
  caption: [What every re-identification did, per case, identifier and scenario (one run per case, seed 0), and the internal model's error to the true plant at the first update and at the end. The first-order models are compared with the true net-power map, the grey box with the true ΔPc map.])
]

#figure(image("../generated/ch4_adaptation/figures/fig_model_error.png", width: 100%),
  caption: [Error of each internal model to the true plant over time (a step at each accepted update; t = 0 is the nominal model). Dotted: the nominal ΔPc model.])

*Case III.* The grey-box model's error to the true plant drops at the first update orders
of magnitude below the nominal model's (1.5 %), and stays there (adaptation table). Tg is
identified in every area, and every redesign is deployed. The first-order net-power models are now accepted at every update
(they froze from 6 s on before). They cannot see the mismatch, though: Tg does not enter
the swing equation, so the true net-power map is the nominal one. The error of the linear
ones (LS, RLS, PEM; a few per cent) is the identification error of a model that has nothing
to learn. The ELM's linearisation is much further from that map and non-physical, and every
one of its redesigns is refused.

*Case I.* The load noise is an unmeasured input, and the data are closed-loop. Most
first-order models are unstable (rejected). The few accepted ones are more than 100 % away
from the true swing map. The grey-box model is accepted at every update. Fitted in one
batch on the first T seconds of case-I runs (mean over three seeds), its error to the true
plant falls with the run length, from 0.18 at 30 s to 0.05 at 600 s (grey-box table). It
stays above the 1.5 % reference at every length we fit (the nominal model's error under the
case-III mismatch, the accuracy needed to tell that mismatch apart). The estimator is not
the cause. The data are exactly the discrete model driven by the true load, and at the true
parameters the predictor's errors are white with the covariance of the uniform load noise
(both tested). The model set contains the truth, and the noise model is the true one. What
limits the fit is the information in the data. The Cramér-Rao bound at the true plant says how well an unbiased estimator can do on the
same data, for Gaussian innovations. For the uniform load noise it is the asymptotic
covariance of the best-weighted prediction-error estimate with the true predictor; our
unweighted fit can only do worse, so every length it gives is a lower bound on the length
our fit needs. Mapped to the model error, it is 0.20 at 30 s, 0.08 at 600 s and 0.037 at 3600 s. It
falls as 1/sqrt(T) and reaches the reference only after at least 2.2 × 10#super[4] s, six hours
of closed-loop data, or 2.2 × 10#super[5] samples of three outputs for 15 physical
parameters (and 15 nuisance ones: the initial state and the loads). The fitted model's
error is of the bound's size at every length, and below it at 300 and 600 s: its box of a
factor 3 around the nominal values keeps D from wandering, a bias that the bound excludes.
The parameter table shows what limits the model. After an hour, 2H is known to 1-2 % and D
not at all (its relative std is 60-90 %); the droop R (6-8 %) causes the largest part of
the model error. The 15 parameters are locally identifiable: the condition number of the
equilibrated sensitivity matrix stays near 10. They are just weakly informed: the ±0.1 pu
load noise is the only excitation of the loop.

#text(size: 7pt)[
#csv-table("/paper/generated/ch4_adaptation/tables/grey_box_identifiability_case_I.csv",
  caption: [Case I: the grey-box ΔPc model fitted on the first T seconds (mean and range over three seeds), against the Cramér-Rao bound (Gaussian innovations; rms relative step-response error, seed-0 data; beyond 600 s the bound alone). The last row is the length at which the bound reaches the reference, extrapolated as 1/sqrt(T).])
]

#grid(columns: 2, gutter: 1em,
  csv-table("/paper/generated/ch4_adaptation/tables/swing_parameters_case_I.csv",
    caption: [Case I: 2H and D from the first-order net-power model (4.32), LS on 30 s per seed, mean [95 % CI] over seeds.]),
  csv-table("/paper/generated/ch4_adaptation/tables/grey_box_parameter_bound_case_I.csv",
    caption: [Case I: the Cramér-Rao bound of each grey-box parameter after the longest run (relative std), the model error its uncertainty alone causes, and the run length for a 10 % std.]),
)

*2H and D.* With interval means the first-order model gives 2H within a few per cent of the
true value in every area (median over seeds; the test requires 10 %). D moves Δf by only
about 0.005 pu, far below the ±0.1 pu load noise. Its interval is wide, and where it misses
the true D, the estimate lies above it. This is the bias of least squares on closed-loop
data: within each sample the load noise drives Δf, and through the governor and the ties
also ΔP, so the regressor is correlated with the equation error. With the start-of-interval
sample, aliasing adds a far larger bias: D comes out about 20 times the true value, and no
interval covers it.

#grid(columns: 2, gutter: 1em,
  csv-table("/paper/generated/ch4_adaptation/tables/unit_filter_equivalence.csv",
    caption: [F = 1: the IMC equals the MPC for any internal model.]),
  csv-table("/paper/generated/ch4_adaptation/tables/peak_timing.csv",
    caption: [Peak times against the first possible update (computed from each identifier's configuration).]),
)

*Two structural facts.* With `filter_time_constant = 0` (F = 1), the inner controller sees
ŷ + (y − ŷ) = y. The IMC is then its inner controller for _any_ internal model, exact or
deliberately wrong. This is property-tested over random stable models. In the static
scenario, every F = 1 verdict therefore tests nothing about identification. Every Δf peak
and every ΔPm overshoot precedes the first possible re-identification (about one update
period after the step; peak-timing table). No identifier can change an overshoot unless
a model is in hand before the step.
