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

*Model switches with a filter.* With F = 1 the inner MPC sees y, whatever the model. With
F ≠ 1 it sees $hat(y) + F(y - hat(y))$, and two details that the thesis does not discuss
decide whether an adaptive IMC works. First, when a new model takes over, its output
$hat(y)$ differs from the old model's. If the filter keeps its state, that difference reaches
the MPC as a step that decays only with λ. The MPC answers it, the answer excites the next
identification, and a 30-s case-I run can swing by several hertz. Our IMC switches
bumplessly: the filtered estimate is re-referenced to the new model, so that the MPC's input
does not jump (`[imc] switching`). Second, a stable model does not make a stable IMC loop. The
model error closes a loop through $(1 - F)(hat(G) - G)$, which is absent when
$hat(G) = G$. `lfc.analysis.imc_loop` writes the IMC with a linear inner controller, internal
model and filter as one LTI recurrence. The tests check that it reproduces the simulated loop
sample by sample, and that its spectral radius predicts divergence. Our IMC deploys a model
only if this loop is stable on the nominal plant, the plant the designer knows
(`[imc] loop_check`). The check does nothing for F = 1. The table compares this IMC with the
naive one (neither rule) on the same seeds. The sweep runs the naive one with every
filter (`switching = plain`), so that no verdict rests on either choice.

#text(size: 7.5pt)[
#csv-table("/paper/generated/ch4_imc_pem/tables/filter_switching.csv",
  caption: [Case I with a filter: bumpless switching with the IMC-loop check (ours) against the naive IMC, same seeds; the decisions are summed over the runs.])
]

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
