// lfc replication paper. Built by `make paper` (python -m lfc._build pdf).
// Typst root = repository root: "/data/published/..." are the tables transcribed from the
// thesis; "generated/<stem>/{figures,tables}/..." are copied from build/<stem>/ by
// `python -m lfc._build collect`. Only artefacts the notebooks write are referenced: a
// missing file breaks the build rather than vanishing from the paper.
#import "lib.typ": csv-table, side-by-side, csv-rows

#let title = [Replicating "An Advanced Load Frequency Control Based on Adaptive Model Predictive Control"]

#set document(title: title)
#set page(paper: "a4", margin: (x: 2.0cm, y: 2.2cm), numbering: "1")
#set text(size: 10pt)
#set par(justify: true)
#set heading(numbering: "1.1")
#show figure.where(kind: table): set figure.caption(position: top)
#show figure.where(kind: table): set block(breakable: true)
#show link: set text(fill: rgb("#1f4e99"))

// Source, claim and verdict columns, picked by header name from each notebook's claims table.
#let claim-rows(path, source-col, claim-col, verdict-cols) = {
  let rows = csv-rows(path)
  let header = rows.first()
  let col(name) = header.position(h => h == name)
  let si = col(source-col)
  let ci = col(claim-col)
  rows.slice(1).map(r => (r.at(si), r.at(ci), ..verdict-cols.map(v =>
    if v == none { [--] } else { r.at(col(v)) })))
}
#let gen = "/paper/generated/"
#let all-claims = (
  claim-rows(gen + "ch3_load_frequency_control/tables/claims_ch3.csv", "thesis_source", "claim",
    ("verdict", "alternative_definition")),
  claim-rows(gen + "ch4_imc_pem/tables/claims_4_5_1.csv", "source", "claim",
    ("verdict static", "verdict adaptive")),
  claim-rows(gen + "ch4_imc_elm/tables/claims_4_5_2.csv", "source", "claim", ("verdict", none)),
  claim-rows(gen + "ch4_imc_elm/tables/claims_4_5_2_stability.csv", "source", "claim", ("verdict", none)),
  claim-rows(gen + "ch4_imc_elm/timings/claims_cpu.csv", "source", "claim", ("verdict", none)),
).flatten()
#let n-claims = all-claims.len() / 4
#let n-confirmed = range(int(n-claims)).filter(i => all-claims.at(4 * i + 2) == "confirmed").len()
// Chapter 4 decided across interpretations and against the oracle (ch4_verdicts notebook).
#let ch4-final = {
  let rows = csv-rows(gen + "ch4_verdicts/tables/claims_overview.csv")
  let v = rows.first().position(h => h == "verdict")
  rows.slice(1).map(r => r.at(v))
}
#let n-ch4 = ch4-final.len()
#let n-ch4-refuted = ch4-final.filter(v => v.starts-with("refuted")).len()
#let n-ch4-confirmed = ch4-final.filter(v => v.starts-with("confirmed")).len()
#let n-ch4-none = ch4-final.filter(v => v.starts-with("not confirmed")).len()

#align(center)[
  #text(size: 16pt, weight: "bold", title)
  #v(0.4em)
  The `lfc` replication package
]

#v(1em)
#block(inset: (x: 1.5em))[
  *Abstract.* `lfc` re-implements, from the thesis's equations and published parameters, the
  N-area load-frequency-control model, the PI, classical MPC and Laguerre MPC controllers with
  Hildreth's QP, and the adaptive Internal Model Control with least-squares, prediction-error,
  Extreme-Learning-Machine and (our addition) Kalman-filter identifiers. One notebook per
  chapter regenerates every figure and table; this paper is built from their outputs and puts
  each published number beside the reproduced one. The claims of the case studies receive a
  verdict backed by a regenerated number (the summaries' general claims inherit them); noisy cases are run over 20 seeds with 95 %
  intervals. Choices the thesis leaves open are made on stated principles, never tuned toward
  the published values, and listed in the reproduction notes with the errata we found. Of the
  #int(n-claims) claims of the case studies, #n-confirmed are confirmed by the regenerated
  numbers (@sec-claims); in particular, with the IMC structure of Fig. 4.2 and no filter the
  IMC-MPC is algebraically the MPC, so the chapter-4 improvements cannot be reproduced
  without choices the thesis does not state. Decided across the documented interpretations
  and against an oracle with perfect knowledge of the plant, #n-ch4-refuted of the #n-ch4
  chapter-4 claims on Tables 4.1-4.5 promise more than the oracle can deliver, #n-ch4-confirmed
  #if n-ch4-confirmed == 1 [is] else [are] confirmed under at least one interpretation and
  #n-ch4-none #if n-ch4-none == 1 [is] else [are] confirmed under none (@sec-ch4).
]

= Introduction and scope

Every figure and every table labelled _reproduced_ is written by a notebook in `notebooks/`
and copied here by `make paper`; every table labelled _published_ is transcribed verbatim from
the thesis into `data/published/`, with transcription notes as comment lines. The verdicts use
three words: *confirmed* (the regenerated numbers support the claim; for seed-averaged
comparisons the whole 95 % interval of the paired difference lies on the claimed side),
*not confirmed* (they do not, or the difference is not resolved), *not testable* (nothing in
the thesis or our model can decide it). The simulations are also written as rerun recordings
(`make view`).

The three-area system of the case studies (thesis Table 3.1):

#csv-table("/data/published/table_3_1.csv", caption: [Parameters of the three-area power system (thesis Table 3.1), published.])
#csv-table("/data/published/table_3_1_ties.csv", caption: [Tie-line synchronising coefficients $T_(i j)$ (thesis Table 3.1), published.])

= Power-system stability (thesis chapter 2)
#include "sections/ch2.typ"

= Load frequency control (thesis chapter 3)
#include "sections/ch3.typ"

= Adaptive IMC (thesis chapter 4) <sec-ch4>
#include "sections/ch4_pem.typ"
#include "sections/ch4_elm.typ"
#include "sections/ch4_kalman.typ"
#include "sections/ch4_adaptation.typ"
#include "sections/ch4_verdicts.typ"

= Future work: a nonlinear network and renewables
#include "sections/network.typ"
= Robustness to plant perturbations (our extension)
#include "sections/robustness.typ"

= Claims and verdicts <sec-claims>

Every qualitative claim of chapters 3 and 4, with the verdict the regenerated numbers give
(the evidence is in the tables of the sections above). For the chapter-4 claims the verdict
needs the whole 95 % interval of the paired seed difference on the claimed side in every cell
the claim covers; "adaptive" is the scenario in which the MPC is redesigned from each model.

#figure(
  text(size: 8pt, table(
    columns: (1.3fr, 3fr, 1fr, 1.6fr),
    align: left,
    stroke: (x, y) => (top: if y <= 1 { 0.6pt } else { none }),
    table.header([*Source*], [*Claim of the thesis*], [*Verdict*], [*Variant*]),
    ..all-claims,
  )),
  caption: [Claims of the case studies and their verdicts. _Variant_: chapter 3, the verdict
  under the alternative definition of the measured signal; Sec. 4.5.1, the adaptive scenario
  (the MPC redesigned from each model, our construction) next to the static one.],
  kind: table,
)

The summaries (Secs. 3.6, 4.6, 5.1) restate these claims in general terms ("the proposed
controller can work to handle the frequency dynamics better than the conventional
controllers", "can effectively reduce the frequency and mechanical power deviation"); their
verdicts are those of the case-study claims above. Two statements cannot be tested with the
thesis's material: that the simulation "can be extended to a larger area power system" (a
statement about effort; `lfc` itself handles any number of areas), and that the sequence
responses of PI and MPC show "no significantly different" behaviour except for ΔP#sub[m]
(a visual judgement without a stated measure; Figs. 3.14-3.15 are regenerated above).

= Chapter-3 forensics (apart from the primary reproduction)
#include "sections/ch3_forensics.typ"

= Reproduction notes

== Choices and definitions

#include "sections/notes_general.typ"

#include "sections/ch3_notes.typ"

#include "sections/ch4_notes.typ"

= Performance

The thesis reports CPU times without naming the machine for Sec. 3.5c, and on an Intel Core
i7 at 2.9 GHz with MATLAB 2016a for Sec. 4.5.2. Our times are wall
times of `lfc.simulate` on a 2-core machine, printed by the notebooks above; `make bench`
prints the same ratios against named baselines measured in the same run (python-control's
`forced_response` and `input_output_response`, and the plain MPC for the adaptive IMC).
For the PI and the classical and Laguerre MPC (constrained or not), `lfc.simulate` fuses
plant and controller into one compiled loop (numba, cached on disk; the constrained MPC
solves Hildreth's QP in compiled code at every sample); its traces equal those of the generic
Python loop to 1e-12 (tested), and `make bench` also prints its ratio to the generic loop, to
python-control's `forced_response` of the same closed loop and to a minimal fused recurrence
(the floor). An IMC around one of these linear controllers runs compiled too: internal
model, filter and inner law in numba, returning to Python only at each re-identification
(identifier, IMC-loop check, redesign), with the generic loop's traces within rounding
(tested for every identifier). Batching the compiled loop over perturbed plants (one
parallel numba call, scenario k bitwise equal to its single run) is what makes the
robustness study above affordable. The wall times in the
chapter-3 timing table are therefore those of the compiled path for the PI and the MPC.

#csv-table("/data/published/cpu_times.csv", caption: [CPU times quoted in the thesis (Sections 3.5c and 4.5.2), published.])
