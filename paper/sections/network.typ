#import "../lib.typ": *

== The controllers on a nonlinear network (our extra)

Notebook `notebooks/network.ipynb` (budget: about 75 s of CPU for the full run and 15 s in fast
mode; every network run re-loads the ANDES case, about 2 s, and ANDES generates its code once,
into `build/andes/`). The thesis
names larger systems and renewable generation as future work. Every other result in this paper
comes from the linear model (3.10)–(3.17) on which the controllers were designed. Here the plant
is `lfc.network.AndesPlant`: the IEEE 39-bus case that ships with ANDES 2.0.0 (10 GENROU
machines with TGOV1N governors, IEEEX1 exciters and IEEEST stabilisers, AC lines,
constant-power loads), grouped into three control areas joined by the tie lines 1–2, 3–4, 14–15
and 16–17 (`data/systems/ieee39_three_area.toml`). The plant measures each area's
centre-of-inertia frequency and its net tie-line export, and computes the ACE outside ANDES with
the aggregated β. ΔP#sub[c] enters the governors as `paux0`, shared by droop, and ΔP#sub[L]
changes the area's constant-power loads. Each 0.05 s step is one ANDES chunk whose end time is
ANDES's own time plus the step, and the return value of every chunk is checked. The tests show
that chunked stepping equals one uninterrupted ANDES run to 10#super[−10] Hz and that reruns are
bit-identical.

*Equivalent model.* `lfc.network.equivalent_system` aggregates the ANDES data on the 100 MVA
base, with Δf in Hz. Inertia and droop gains are summed over each area's machines. Tg and Tt are
droop-weighted means, and Tt = T3 − T2 is the lag with the mean delay of TGOV1N's lead-lag (an
open choice recorded in the grouping file). β = D + 1/R, and T#sub[ij] is the sum of
V#sub[a]V#sub[b]cos(θ#sub[a] − θ#sub[b])/x over the tie lines at the power-flow point. The
machines have D = 0 and the loads are constant-power, so the equivalent has no damping. Its
steady-state frequency matches the network's within the change in losses (under 5 %, tested).
Its ties, however, are far stiffer than the coupling between the areas' machines, which also
passes through the machines' own reactances. The equivalent therefore has fast, weakly unstable
inter-area modes that the network, with its damper windings and stabilisers, does not have
(the notebook prints the eigenvalue).

#grid(columns: 2, gutter: 1em,
  csv-table("/paper/generated/network/tables/equivalent_parameters.csv",
    caption: [Equivalent three-area parameters of the IEEE 39-bus network.]),
  csv-table("/paper/generated/network/tables/equivalent_ties.csv",
    caption: [Equivalent tie synchronising coefficients.]),
)

#text(size: 7pt)[
#csv-table("/paper/generated/network/tables/equivalence.csv",
  caption: [Small load steps without supplementary control: the network against its linear equivalent.])
]

#figure(image("../generated/network/figures/equivalence.png", width: 100%),
  caption: [Δf and ΔP#sub[tie] after a small load step: network (solid) and linear equivalent (dashed).])

*Controllers.* The PI uses the integral gains of Sec. 3.5a, sampled every 0.1 s (the 0.01 s of
ch3.toml is not a multiple of the network step). The Laguerre MPC is the ch3.toml design,
built on the equivalent's local area models. The adaptive IMC is `lfc.control.IMC` around the
ch4.toml MPC, with the recursive least squares identifier (a notebook parameter; least squares is
the alternative), in scenario 1 (fixed MPC, adaptive internal model), built as in
`lfc.study.build.build_imc`. Chapter 4's identification is being rewritten; this section uses
the identifiers as they exist today. With the unit IMC filter of ch4.toml, the scenario-1 IMC
loop equals its inner MPC's whatever the internal model (Garcia and Morari 1982), so its rows
repeat the MPC's; scenario 2 is a notebook parameter. Both
model-based controllers also run with r#sub[w] = 10, a point of the chapter-3 sensitivity grid.
The cases are a 0.5 pu step in every area, the Table 3.6 sequence scaled by
Σβ#sub[network]/Σβ#sub[Table 3.1] (so that the uncontrolled frequency deviation equals the
thesis system's), and the step with uniform noise. Every run is repeated on the linear
equivalent.

#text(size: 7pt)[
#csv-table("/paper/generated/network/tables/network_summary.csv",
  caption: [Chapter-3 metrics on the network and on its linear equivalent, means over the three areas (per area: `network_metrics.csv`). Empty cells: a run the network could not follow.])
]

#figure(image("../generated/network/figures/network_step.png", width: 90%),
  caption: [0.5 pu step in every area, first area: network (solid) and linear equivalent (dashed).])

*Renewables.* `lfc.sim.renewables.photovoltaic` is a clear-sky ramp with Poisson cloud shadows that
have linear edges (after Lave & Kleissl 2010 and Marcos et al. 2011). `lfc.sim.renewables.wind` is
an Ornstein–Uhlenbeck turbulence with the integral time scale of the IEC 61400-1 Kaimal spectrum,
passed through a cubic power curve. Both are seeded, and both enter as negative load. They drive
the PI loop on the linear equivalent and on the network; this is the linear-model case with
renewables.

#grid(columns: 2, gutter: 1em,
  text(size: 7pt)[#csv-table("/paper/generated/network/tables/renewable.csv",
    caption: [PV in the first area, wind in the third, PI control.])],
  figure(image("../generated/network/figures/renewable.png", width: 100%),
    caption: [Renewable disturbance and Δf (network solid, linear dashed).]),
)

#csv-table("/paper/generated/network/tables/network_verdicts.csv",
  caption: [Do the chapter-3/4 conclusions survive on the network? (step case)])

*Discussion.* The PI, which needs no model, brings every ACE to zero on the network. The
model-based controllers are a different story. Designed as in chapter 3 (q = r#sub[w] = 1) on
the equivalent model, the Laguerre MPC and the IMC around it demand control swings that the
network cannot follow: ANDES stops converging within seconds. The same designs are well behaved
on the linear equivalent. One decade more rate weight (r#sub[w] = 10) makes both work on the
network. The chapter-3 and chapter-4 rankings of controllers therefore carry over only if the
design is detuned for model error, which the thesis's equal-weight rule does not do. The IMC adds nothing in scenario 1 (it equals the MPC, above), so the
chapter-4 verdict is the MPC's. On the linear equivalent, the PI's ACE does not settle within
the run, because of the equivalent's unstable inter-area modes. This is a limit of the
line-only aggregation, not of the controller, and the equivalence table measures the gap: the
equivalent gets the settled frequency and tie flows right, but not the fast swings. The network
itself is stable. Under every controller that runs, its σ and ACE integrals are smaller than the
linear equivalent's, although the equivalent's first frequency peaks are sometimes smaller.
