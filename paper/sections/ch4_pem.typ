#import "../lib.typ": *

== Adaptive IMC-MPC with PEM identification (Sec. 4.5.1)

Notebook `notebooks/ch4_imc_pem.ipynb`. Three controllers per case and seed: the Laguerre
MPC (a = 0.3, N = 4), the IMC-MPC with a fixed MPC and a PEM internal model re-identified
every second (_static_ scenario), and the IMC-MPC whose MPC is redesigned from every
accepted model (_adaptive_ scenario). Cases I and II: 20 seeds; case III: deterministic, one
run. The IMC of Fig. 4.2 has no filter (F = 1). Then the IMC loop is the MPC loop, whatever
the internal model: the inner controller sees $hat(y) + (y - hat(y)) = y$. Our static
IMC-MPC reproduces the MPC to rounding error (the notebook checks that the largest Δf gap
is below 10#super[−12]), so every static-scenario difference in the tables below is zero. Overshoot means max |Δf|
[Hz] (the frequency nadir) for the frequency and the largest excursion of ΔPm beyond the
load step [pu] for the prime mover (definitions in the notes); σ is in the same units. With F = 1 the
internal model can affect the loop only through the redesign of the adaptive scenario.

#figure(grid(columns: 2, gutter: 0.6em,
  image("../generated/ch4_imc_pem/figures/fig_4_3_mpc_case_I.png", width: 100%),
  image("../generated/ch4_imc_pem/figures/fig_4_4_imc_case_I.png", width: 100%),
  image("../generated/ch4_imc_pem/figures/fig_4_5_mpc_case_II.png", width: 100%),
  image("../generated/ch4_imc_pem/figures/fig_4_6_imc_case_II.png", width: 100%),
  image("../generated/ch4_imc_pem/figures/fig_4_7_mpc_case_III.png", width: 100%),
  image("../generated/ch4_imc_pem/figures/fig_4_8_imc_case_III.png", width: 100%),
), caption: [Figs. 4.3–4.8 reproduced: Δf and ΔPm of the representative seed (the one whose
MPC frequency overshoot is closest to the median over seeds). Left: MPC. Right: adaptive
IMC-MPC, with the MPC dashed.]) <fig-ch4-pem-responses>

Tables 4.1 and 4.2 are reproduced below. For each cell: the published values, our means
(static, adaptive), and the paired difference adaptive IMC − MPC with its 95 % t-interval.
The verdict tests the thesis's direction (published IMC-MPC vs MPC). Our means are
interval midpoints. The complete CSV files (`table_4_1.csv`, `table_4_2.csv`) also hold
every interval and the static differences, which are all zero.

#text(size: 7pt)[
#csv-table("/paper/generated/ch4_imc_pem/tables/table_4_1_paper.csv",
  caption: [Table 4.1 (frequency deviation): published next to reproduced (20 seeds; case III one run).])
#csv-table("/paper/generated/ch4_imc_pem/tables/table_4_2_paper.csv",
  caption: [Table 4.2 (prime-mover deviation): published next to reproduced. The case III σ cells are not tested, because the thesis repeats overshoot values there (erratum).])
]

#text(size: 8pt)[
#csv-table("/paper/generated/ch4_imc_pem/tables/claims_4_5_1.csv",
  columns: (2.2fr, 1.4fr, 0.8fr, 1.6fr, 0.9fr, 1.6fr, 0.9fr), align: left,
  caption: [Claims of Sec. 4.5.1d. A claim over several cells counts as confirmed only if every cell is confirmed ("most": at least 5 of 9). _Published support_ counts the cells in which the thesis's own tables point the claimed way.])
]

*Adaptation.* The adaptation table gives, per case, the fraction of accepted PEM updates
and the redesigns deployed per run. In cases I and II, with load noise, only part of the
updates is accepted; in the runs of the adaptation section the others identify an unstable
model and are rejected, and none is frozen. In case III every update is
accepted and every redesign deployed, yet the loop equals the MPC's in Tables 4.1 and 4.2:
the peaks come before the first update, and the governor mismatch does not enter the
first-order model, so it has nothing to learn. The identified diagonals differ from the
nominal ones (figure below): the net power is fed as its mean over each sample, and the
remaining difference is the bias of least squares on closed-loop data (the 2H/D table of
the adaptation section). A redesign is deployed only if it stabilises the nominal plant.

#csv-table("/paper/generated/ch4_imc_pem/tables/adaptation.csv",
  caption: [Accepted model updates and deployed redesigns per 30-s run.])

#figure(image("../generated/ch4_imc_pem/figures/fig_model_parameters_case_I.png", width: 90%),
  caption: [Diagonals of the identified A and B over time (adaptive IMC-MPC, case I), with the nominal swing-equation values dashed.])

*Filter sensitivity.* A first-order IMC filter $F = 1 slash (lambda s + 1)$ makes the
internal model matter even with a fixed MPC. We ran case I with 6 seeds for
$lambda in {0.2, 0.5, 1.0}$ s. The filter delays the disturbance feedback, so σ and
overshoot grow against the MPC. The table gives the verdicts per λ: the verdicts therefore depend
on this open choice; compare them with the thesis's pattern of fourth-decimal
improvements.

#figure(image("../generated/ch4_imc_pem/figures/fig_filter_sensitivity.png", width: 95%),
  caption: [IMC − MPC paired differences of the overshoots (case I) against the filter time constant, with 95 % intervals.])

#text(size: 7.5pt)[
#csv-table("/paper/generated/ch4_imc_pem/tables/filter_sensitivity.csv",
  caption: [Filter sensitivity, case I (6 seeds): the IMC-MPC and its paired difference from the MPC, with verdicts on the thesis's case I direction.])
]

*Why the filtered runs nearly diverge.* With λ > 0 and interval means, the mean Δf overshoot
of case I is 4.5–8 Hz (static: 6.5, 8.0, 7.3 Hz at λ = 0.2 s; 5.0, 6.7, 5.1 Hz at 0.5 s;
4.5, 4.7, 4.5 Hz at 1 s, areas 1–3), and the 95 % intervals reach below zero because the seeds
spread widely: at λ = 0.5 s three of the 6 exceed 10 Hz and one stays under 1 Hz. With the start-of-interval sample
(`measurement = "sample"`, the former reading) the same runs give 0.8–1.1 Hz at λ = 0.2 s,
1.6–1.8 Hz at 0.5 s and 2.5–3.0 Hz at 1 s. The static and adaptive scenarios hardly
differ, so the redesign is not the cause. Neither is an error in the interval-mean bookkeeping:
with the nominal internal model the two readings give the same overshoot (0.71 against
0.69 Hz, λ = 0.5 s, seed 0). The tests check that d̂ is then the swing equation's
response to the load alone (within 3·10#super[−4] Hz), and that least squares on noise-free
interval means returns the exact ZOH swing equation (within 3·10#super[−4]). No update
is frozen in either reading, so the excitation and freeze rules are not the cause either.
The cause is the identified models. The swing equation's own pole is
a = 0.988–0.992 per 0.1 s, and the interval mean removes the bias that kept the
start-of-interval fits well inside the unit circle. The closed-loop noisy data then scatter the
PEM estimate around the true pole. Over the 6 seeds at λ = 0.5 s, 119 of 156 updates
identify an unstable model and are rejected, and 92 % of the 37 accepted models have a
spectral radius above 0.99 (median 0.993, with strong spurious coupling between areas). With
the sample, 153 of 156 are accepted, with median radius 0.960. With F = 1 none of this
matters, but with F ≠ 1 the inner MPC sees
$y + (1 - F)(hat(y) - y)$, and the model error $(1 - F)(hat(G) - G)$ closes a loop
ΔPc → ΔPm → ΔP → $hat(G)$ → MPC that is absent when $hat(G) = G$. For the model
accepted at 5 s in seed 0 (eigenvalues 0.430, 0.884, 0.998), this loop at λ = 0.5 s has a
closed-loop pole of modulus ≈ 1.0009 per sample, a growing oscillation of about 0.15 Hz
(e-folding time about 110 s). It is measured from the decay of a 160-s noise-free step response
with that model held fixed. The same model fed start-of-interval samples gives 0.997, which is stable. A
30-s run therefore grows to several hertz without reaching the divergence bound. This is a
property of the interval-mean reading combined with a filter and an identified model, not a bug.
The rejection rule tests only the model's own stability, not that of the loop it closes.

#csv-table("/paper/generated/ch4_imc_pem/timings/cpu_times.csv",
  caption: [Wall time of one 30-s run and of one re-identification (this machine, Python).])

*Discussion.* The claims table gives the verdicts of the five claims of Sec. 4.5.1d in both
scenarios. With F = 1, the static scenario is the MPC by construction. Most published
differences of cases I and II are in the fourth decimal, and the printed overshoots of the
two controllers are equal in some cells, which is what an IMC without filter would give;
case III's prime-mover overshoot (0.1004 against 0.1464 in area 1) is the exception our
reading cannot produce. In the adaptive scenario the redesigns change the response in cases I and II, and
mostly for the worse (case II overshoot and σ); the paired differences of Tables 4.1 and
4.2 show in which cells the change is resolved.
Our absolute levels differ from the thesis's: the noise model, MPC horizon and weights,
and the simulation length are open choices (see the notes on open choices).
