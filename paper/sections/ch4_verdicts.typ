#import "../lib.typ": *

== Oracle bounds and the interpretation sweep (all chapter-4 claims)

Notebook `notebooks/ch4_verdicts.ipynb`; library `lfc.study.oracle` and `lfc.study.sweep`;
axes, claims and seeds in `data/experiments/ch4_sweep.toml`. The verdicts of the two
sections above rest on our primary reading of the choices the thesis leaves open. Here every
chapter-4 claim is decided again across the documented readings, and bounded by what perfect
knowledge of the plant could achieve.

*Oracle bounds.* An adaptive IMC can at best learn the true plant. Two controllers are
_given_ it: the Laguerre MPC redesigned on the true (mismatched) plant from t = 0, and the
IMC around the nominal MPC with the whole true plant (ΔPc to Δf, exact ZOH) as its internal
model, for every filter time constant of the documented range (0, 0.2, 0.5, 1 s). Both are
tested against independent references: with no mismatch the oracle MPC reproduces the
nominal MPC exactly, the oracle IMC with F = 1 reproduces the MPC to 1e-13, and its
disturbance estimate equals python-control's response of the true plant to the load alone.
For every published cell of Tables 4.1, 4.2, 4.4 and 4.5 we compare the thesis's improvement
of IMC over MPC (in its own direction, as a fraction of its MPC value, less a 1e-4 allowance
for the 4-decimal printing) with the largest improvement in that direction any oracle
reaches on our runs (the optimistic end of the paired 95 % interval over 20 seeds). We
compare relative changes because our absolute MPC values differ from the thesis's. In cases
I and II the plant is the nominal model: the oracle MPC _is_ the MPC, and only the filter can
change the response. A claim is *refuted by the oracle bound* when fewer of its cells than
it needs have a published improvement within the bound. No identifier, window or warm-up can
then produce the published numbers.

*The sweep.* Each open choice is an axis. Each axis value maps to the constructor arguments
it changes and carries one line of principle (@tab-ch4-axes). The default sweep runs the
primary choices with 20 seeds, then varies one axis at a time. For each claim it computes the
paired 95 % t-interval of IMC − MPC per cell (same seeds, same noise model for both). A run
whose closed loop diverges confirms nothing. The runs execute on Dask (a `LocalCluster`, or an
existing scheduler given by `$LFC_DASK_SCHEDULER`) and are cached in one Parquet table
keyed by each run's configuration and the contents of `lfc/` and `data/`.

*Budget reduction (stated in the sweep file).* One run with the PEM identifier costs about
2.4 s. On the 2-core build machine, even a single axis at 20 seeds does not fit the budget of
the default sweep. The primary interpretation of each group, the MPC baselines and the oracle
bounds therefore keep 20 seeds, and every other axis value runs on the first 3 seeds. Those
intervals are wide (t = 4.3), so a "not confirmed" that rests on one of those values alone is
weaker evidence than one under the primary. A "confirmed" on 3 seeds has passed a wide
interval, but it still rests on 3 noise realisations, and the full mode should check it. `make sweep SWEEP_MODE=full` removes the
reduction, and `SWEEP_MODE=factorial` runs every combination of axis values (for a cluster).

*Not run yet.* Three axis values need options that the identification work of issue 8
(item 1) adds: interval-mean measurements, a 12-state PEM, and a ΔPc-input PEM with four states
per area whose redesign updates Tg. They are listed as "not run: requires ..." and are not
counted in N.

#text(size: 7pt)[
#csv-table("/paper/generated/ch4_verdicts/tables/axes.csv",
  caption: [The axes of the chapter-4 sweep: every value with its principle and what ran.]) <tab-ch4-axes>
]

#figure(image("../generated/ch4_verdicts/figures/fig_oracle_bounds.png", width: 70%),
  caption: [Every published cell of Tables 4.1, 4.2, 4.4 and 4.5: the thesis's improvement of
  IMC over MPC against the best improvement an oracle controller achieves on our runs. The
  crosses exceed the bound: no adaptation can produce them.]) <fig-ch4-oracle>

#text(size: 6.5pt)[
#csv-table("/paper/generated/ch4_verdicts/tables/oracle_bounds.csv",
  caption: [Oracle bound of every published cell (improvements in % of the MPC value; the
  oracle interval is the paired 95 % interval of oracle − MPC over 20 seeds, one run in the
  deterministic cases).])
]

#figure(image("../generated/ch4_verdicts/figures/fig_claims_interpretations.png", width: 100%),
  caption: [Fraction of each claim's cells confirmed under each interpretation (blank: not
  run, requires a missing option).])

#text(size: 7pt)[
#csv-table("/paper/generated/ch4_verdicts/tables/claim_interpretations.csv",
  caption: [Every chapter-4 claim under every interpretation: confirmed cells out of the
  claim's cells, with the range of the mean paired differences.])
#csv-table("/paper/generated/ch4_verdicts/tables/adaptation.csv",
  caption: [Adaptation per interpretation and case: re-identifications, frozen updates and
  deployed redesigns per run, and runs that diverged.])
]

*Claims overview.* For every chapter-4 claim, @tab-ch4-overview gives the verdict under the
primary choices, the best interpretation, the oracle bound and the final verdict. The final
verdict is one of three. It is "refuted by the oracle bound" when the published improvements
exceed what perfect knowledge achieves. Otherwise it is "confirmed under interpretation X" when
any interpretation that ran confirms the claim. Otherwise it is "not confirmed under any of N
interpretations".

#text(size: 7pt)[
#csv-table("/paper/generated/ch4_verdicts/tables/claims_overview.csv",
  caption: [The chapter-4 claims: primary verdict, best interpretation, oracle bound and
  final verdict.]) <tab-ch4-overview>
]
