#import "../lib.typ": *

== Adaptive IMC with ELM identification (Sec. 4.5.2)

Notebook `notebooks/ch4_imc_elm.ipynb`. This section compares the Laguerre MPC
(a = 0.1, N = 4) with the adaptive IMC. The adaptive IMC uses the same MPC, an ELM internal
model (10 tanh neurons) re-identified every second, and a redesign from every accepted
model. Case I (step plus noise) is run for 20 seeds. Case II (step only) is deterministic.

#csv-table("/data/published/table_4_3.csv",
  caption: [Table 4.3, the simulation setup (published; `data/experiments/ch4.toml` cases elm_I and elm_II).])

The key result is the adaptation table. The IMC accepts a new internal model only if its
linearisation at the nominal point is stable (the rule is the same for every identifier),
and the adaptive scenario deploys a redesign only if the identified swing parameters are
physical (a diagonal of A in (0, 1), of B positive) and the new design stabilises the
nominal plant. No ELM redesign is deployed (in the runs of the adaptation section every
one is refused as non-physical). The table gives the accepted fraction, the deployed redesigns and the largest gap between the
IMC and MPC loops: with F = 1 and no deployed redesign, the adaptive IMC is the MPC to
rounding error, and so are Tables 4.4 and 4.5.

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

*Model size.* `ch4.toml` uses 10 hidden neurons, the smallest of the sizes in the table
below. Each network is identified on one seed's closed-loop data and validated on another
seed; the table gives the held-out one-step fit and the spectral radius of the
linearisation at zero on the 5-s warm-up window (the IMC's first fit) and on the whole run,
so the reader can see whether a larger network would have fitted better or been closer to
stable.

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

*Discussion.* The overshoot, σ and error-index claims are not confirmed: the differences
are those of the adaptation table, i.e. none when no redesign is deployed. The CPU ratio
depends on the implementation and varies between the cases with the number of (rejected)
redesign attempts. The comparison with [27] uses the three quoted overshoot values only
(the quoted σ values are not compared); a "confirmed" for the mechanical power only means
that our ΔPm overshoot (measured beyond the load step) is below them. Those numbers are the
thesis's own MPC values from Table 4.2 (erratum), so the comparison is not one with another
adaptive model.
