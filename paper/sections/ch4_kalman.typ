#import "../lib.typ": *

== Our extra: a Kalman-filter identifier

Notebook `notebooks/ch4_kalman_identifier.ipynb`. The parameters Θ = [A B] of (4.33) are
the state of a random walk, observed through the regression (4.37). With process noise
Q = 0 and inflation α = 1/√λ, the Kalman filter is forgetting-factor RLS. The tracking
variant uses λ = 1 and Q = 10#super[−6] per sample. The table puts all six identifiers of
`ch4.toml` side by side. The fit columns are held out: each identifier is fitted on the
last 30-s window of one seed's closed-loop data and scored on another seed. The
closed-loop columns come from the adaptive IMC-MPC in case I, over 20 seeds, as means
over the areas.

#text(size: 7pt)[
#csv-table("/paper/generated/ch4_kalman_identifier/tables/identifiers_case_I.csv",
  caption: [All identifiers: held-out NRMSE fit, adaptation, and closed-loop metrics (case I, mean [95 % CI]).])
#csv-table("/paper/generated/ch4_kalman_identifier/tables/identifiers_case_III.csv",
  caption: [The same for case III (governor mismatch, deterministic).])
]

#grid(columns: 2, gutter: 1em,
  csv-table("/paper/generated/ch4_kalman_identifier/tables/kalman_equals_rls.csv",
    caption: [Kalman identifier (Q = 0) against RLS on the same data.]),
  csv-table("/paper/generated/ch4_kalman_identifier/timings/cpu_times.csv",
    caption: [Mean cost of one re-identification, case I.]),
)

#figure(image("../generated/ch4_kalman_identifier/figures/fig_identifier_parameters.png", width: 100%),
  caption: [Diagonal model parameters over time for every identifier (case I, first seed).])

*Discussion.* With Q = 0, the Kalman identifier reproduces RLS to rounding error (the
equivalence table gives the largest difference). The tracking variant ends up close to
windowed LS. The fits are on the data as the IMC measures them (interval means of ΔP).
All linear identifiers reach one-step fits of about 56 %, the ELM somewhat less. Run freely
over the validation run, every model drifts away (simulation fits far below zero): on these
closed-loop data the identified poles scatter around the true one, just inside or just outside
the unit circle, so a small error in the pole grows over 30 s. The one-step fit, not the
free run, is what the IMC uses. A better fit does not give a better loop. With F = 1 the internal model
acts on the loop only through the redesign. In case I most updates identify an unstable
model and are rejected (the accepted fraction is a quarter to a third; the counts per
update are in the adaptation section); from the accepted ones the linear identifiers deploy
a few redesigns per run, and the ELM, whose linearisation is non-physical, none. The
frequency overshoot is the MPC's for every identifier (the peaks precede the first update),
while the redesigns of LS, RLS, PEM and the Kalman variants raise IAE, ISE and ITAE above
the MPC's. In case III every update is accepted and the linear identifiers deploy a
redesign at every update (the ELM none), yet every loop equals the MPC to the digits
shown: the mismatch (Tg) does not enter the first-order model, whose identified maps stay
within a few per cent of the nominal swing map (adaptation section), so the redesigns stay
close to the nominal design.
