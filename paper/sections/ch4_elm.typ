#import "../lib.typ": *

== Adaptive IMC with ELM identification (Sec. 4.5.2)

Notebook `notebooks/ch4_imc_elm.ipynb`. This section compares the Laguerre MPC
(a = 0.1, N = 4) with the adaptive IMC. The adaptive IMC uses the same MPC, an ELM internal
model (10 tanh neurons) re-identified every second, and a redesign from every accepted
model. Case I (step plus noise) is run for 20 seeds. Case II (step only) is deterministic.

The key result is the adaptation table. An ELM model is used only if its linearisation at
the nominal point is stable. No accepted model ever led to a deployed redesign, and with
F = 1 a new internal model alone does not change the loop. So the adaptive IMC equals the
MPC to rounding error, in every run. Every difference in Tables 4.4 and 4.5 is therefore
zero.

#csv-table("/paper/generated/ch4_imc_elm/tables/adaptation.csv",
  caption: [ELM adaptation: accepted updates, deployed redesigns, and the gap between the two loops.])

#figure(grid(columns: 2, gutter: 0.6em,
  image("../generated/ch4_imc_elm/figures/fig_4_9_mpc_responses.png", width: 100%),
  image("../generated/ch4_imc_elm/figures/fig_4_10_imc_responses.png", width: 100%),
  image("../generated/ch4_imc_elm/figures/fig_4_11_df_overshoot.png", width: 100%),
  image("../generated/ch4_imc_elm/figures/fig_4_12_dPm_overshoot.png", width: 100%),
), caption: [Figs. 4.9–4.12 reproduced: responses of MPC and adaptive IMC (representative seed), and the frequency and mechanical-power overshoot per area. Bars show our mean with its 95 % interval; diamonds show the thesis values.])

#text(size: 6.5pt)[
#csv-table("/paper/generated/ch4_imc_elm/tables/table_4_4.csv",
  caption: [Table 4.4 reproduced next to the published values (mean [95 % CI], 20 seeds; case II one run).])
#csv-table("/paper/generated/ch4_imc_elm/tables/table_4_5.csv",
  caption: [Table 4.5 (IAE, ISE, ITAE of Δf) reproduced next to the published values.])
]

#csv-table("/paper/generated/ch4_imc_elm/timings/cpu_times.csv",
  caption: [CPU time of one simulated run: the thesis (MATLAB 2016a, i7 2.9 GHz) and ours (Python, this machine).])

*Model size.* The table below backs, and qualifies, the choice `n_hidden = 10` in
`ch4.toml`. Each network is identified on one seed's closed-loop data and validated on
another seed. One-step fits are similar for 10, 30 and 100 neurons, and all are below the
linear LS model. The linearisation at zero is unstable for every size, both on the 5-s
warm-up window that the IMC uses for its first fit and on the whole 30-s run. Ten neurons
come closest to stable (spectral radius about 1.02 on 30 s), which is why ch4.toml uses
them; no size is stable on both windows, so the IMC rejects most ELM models.

#csv-table("/paper/generated/ch4_imc_elm/tables/elm_model_size.csv",
  caption: [ELM model size: held-out fit and spectral radius of the linearisation at zero.])

#text(size: 8pt)[
#csv-table("/paper/generated/ch4_imc_elm/tables/claims_4_5_2.csv",
  columns: (2fr, 1.6fr, 3.4fr, 1.2fr), align: left,
  caption: [Claims of Sec. 4.5.2 with verdicts.])
#csv-table("/paper/generated/ch4_imc_elm/timings/claims_cpu.csv",
  columns: (2fr, 1.6fr, 3.4fr, 1.2fr), align: left,
  caption: [The CPU-time claim of Sec. 4.5.2 (wall times vary from run to run, so this table
  is kept apart from the deterministic ones).])
]

*Discussion.* The overshoot, σ and error-index claims cannot be confirmed. Our adaptive
IMC is the MPC, because no ELM model passes the stability requirement and leads to a
deployed redesign. The CPU ratio depends on the implementation. Ours differs from the
thesis's 4.2–4.3, and it varies between the cases with the number of (rejected) redesign
attempts. The comparison with [27] is "confirmed" for the mechanical power. This only
means that our ΔPm overshoot (measured beyond the load step) is below the six quoted
numbers. Those numbers are the thesis's own MPC values from Table 4.2 (erratum), so the
comparison is not one with another adaptive model. Against the frequency overshoot the
claim fails.
