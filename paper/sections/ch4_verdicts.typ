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
primary choices with 20 seeds, then varies one axis at a time and runs the combinations named in the sweep file. For each claim it computes the
paired 95 % t-interval of IMC − MPC per cell (same seeds, same noise model for both). A run
whose closed loop diverges confirms nothing. The runs execute on Dask (a `LocalCluster`, or an
existing scheduler given by `$LFC_DASK_SCHEDULER`) and are cached in one Parquet table
keyed by each run's configuration and the contents of `lfc/` and `data/`.

*Seeds.* Every interpretation runs on the same 20 seeds as the primary, with the MPC
baselines and the oracle bounds on those seeds too, so a verdict under any axis value is as
strong as one under the primary. (An earlier budget ran the other values on 3 seeds. The
compiled IMC loop and the compiled PEM and grey-box fits made it unnecessary: a 30-s run with
PEM now costs a few hundredths of a second.) An axis that has no effect at the primary
choices is varied only in combinations: with F = 1 the switching rule cannot matter, so the
naive switching runs with every filter time constant. `make sweep SWEEP_MODE=factorial` runs
every combination of axis values (for a cluster).

*The identification options.* Every axis value now runs; none is marked "requires". The
measurement axis compares the interval mean of ΔP over each 0.1-s sample (the primary: the
default of the library and of `ch4.toml`, since ΔP moves by up to 0.1 pu inside one sample)
with the value at the sampling instant. The primary was the sampled value before the
interval mean existed; the rows "measurement=sample" show that former reading.
The structure axis has two ΔPc-input models with four
states per area, the least that can represent governor and turbine and the case-III change
of Tg. The first is the grey-box model of the areas in their physical parameters 2H, D, R,
Tg and Tt; its redesign rebuilds the MPC from every one of them and deploys a design only
when it stabilises the identified plant. The second is a black-box PEM with 12 states. On the
closed-loop data of these cases the 12-state PEM's regressors are far too ill-conditioned
(condition number about 1e18 against the limit of 1e8), so it freezes its updates and the IMC
keeps its nominal model; the adaptation table shows how often. On case-I data the grey-box
model would need hours of data to approach the true plant (case I in @sec-ch4-adaptation); within
30 s its redesigns rest on models a few per cent to tens of per cent from the truth.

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
