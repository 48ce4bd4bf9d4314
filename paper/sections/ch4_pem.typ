#import "../lib.typ": *

== Adaptive IMC-MPC with PEM identification (Sec. 4.5.1)

Notebook `notebooks/ch4_imc_pem.ipynb`. Three controllers per case and seed: the Laguerre
MPC (a = 0.3, N = 4), the IMC-MPC with a fixed MPC and a PEM internal model re-identified
every second (_static_ scenario), and the IMC-MPC whose MPC is redesigned from every
accepted model (_adaptive_ scenario). Cases I and II: 20 seeds; case III: deterministic, one
run. The IMC of Fig. 4.2 has no filter (F = 1). Then the IMC loop is the MPC loop, whatever
the internal model: the inner controller sees $hat(y) + (y - hat(y)) = y$. Our static
IMC-MPC reproduces the MPC to rounding error (largest $|Delta f|$ gap $< 10^(-15)$). Every
static-scenario difference in the tables below is therefore exactly zero. With F = 1 the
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

*Adaptation.* Almost every PEM update is accepted in cases I and II. In case III the data
carry no information once the step has settled, so 25 of 26 updates are frozen. Redesigns
are rare: about 1 per 30-s run in case I and fewer in case II, none in case III. The
identified first-order model has a damping near the frequency-response characteristic
$beta = D + 1 slash R$ rather than D, because closed-loop data mix in the governor. The
nominal-plant stability check then rejects most redesigns.

#csv-table("/paper/generated/ch4_imc_pem/tables/adaptation.csv",
  caption: [Accepted model updates and deployed redesigns per 30-s run.])

#figure(image("../generated/ch4_imc_pem/figures/fig_model_parameters_case_I.png", width: 90%),
  caption: [Diagonals of the identified A and B over time (adaptive IMC-MPC, case I), with the nominal swing-equation values dashed.])

*Filter sensitivity.* A first-order IMC filter $F = 1 slash (lambda s + 1)$ makes the
internal model matter even with a fixed MPC. We ran case I with 6 seeds for
$lambda in {0.2, 0.5, 1.0}$ s. The filter delays the disturbance feedback, so σ and
overshoot grow against the MPC. In the full table, the "larger σ" claims of case I are
confirmed for every λ, and no "smaller overshoot" claim is. The verdicts therefore depend
on this open choice. None of them reproduces the thesis's pattern of fourth-decimal
improvements.

#figure(image("../generated/ch4_imc_pem/figures/fig_filter_sensitivity.png", width: 95%),
  caption: [IMC − MPC paired differences of the overshoots (case I) against the filter time constant, with 95 % intervals.])

#text(size: 7.5pt)[
#csv-table("/paper/generated/ch4_imc_pem/tables/filter_sensitivity.csv",
  caption: [Filter sensitivity, case I (6 seeds): the IMC-MPC and its paired difference from the MPC, with verdicts on the thesis's case I direction.])
]

#csv-table("/paper/generated/ch4_imc_pem/timings/cpu_times.csv",
  caption: [Wall time of one 30-s run and of one re-identification (this machine, Python).])

*Discussion.* None of the five claims of Sec. 4.5.1d is confirmed in either scenario.
With F = 1, the static scenario is the MPC by construction. The published differences
are in the fourth decimal, and the printed overshoots of the two controllers are equal in
some cells. This suggests that the thesis's IMC-MPC was, in effect, its MPC plus numerical
noise. In the adaptive scenario the rare redesigns make the response more oscillatory.
They increase overshoot and σ in case I, the opposite of the "smaller overshoot" claims.
Our absolute levels differ from the thesis's: the noise model, MPC horizon and weights,
and the simulation length are open choices (see the notes on open choices).
