// lfc replication paper. Built by `make paper` (python -m lfc._build pdf).
// Typst root = repository root: "/data/published/..." are the tables transcribed from the
// thesis; "generated/<stem>/{figures,tables}/..." are copied from build/<stem>/ by
// `python -m lfc._build collect`. Reference only artefacts a notebook is known to write:
// a missing file must break the build rather than vanish from the paper.
#import "lib.typ": csv-table, side-by-side

#let title = [Replicating "An Advanced Load Frequency Control Based on Adaptive Model Predictive Control"]

#set document(title: title)
#set page(paper: "a4", margin: (x: 2.2cm, y: 2.4cm), numbering: "1")
#set text(size: 10.5pt)
#set par(justify: true)
#set heading(numbering: "1.1")
#show figure.where(kind: table): set figure.caption(position: top)
#show link: set text(fill: rgb("#1f4e99"))

#align(center)[
  #text(size: 16pt, weight: "bold", title)
  #v(0.4em)
  The `lfc` replication package
]

#v(1em)
#block(inset: (x: 1.5em))[
  *Abstract.* `lfc` is a Python package with Jupyter notebooks that re-implements the
  N-area load-frequency-control model, the controllers (PI, MPC, Laguerre MPC, adaptive
  internal model control) and the case studies of the thesis from its equations and
  published parameters, and builds this paper from the notebooks' outputs, showing the
  values the thesis publishes next to the values the package computes. In this version the
  paper shows the published tables, transcribed from the thesis; the reproduced results are
  added section by section as the chapter notebooks are completed.
]

= Introduction and scope

This paper accompanies the `lfc` package. Every number and figure labelled _reproduced_ is
written by a notebook in `notebooks/` and copied here by the build (`make paper`); every
table labelled _published_ is transcribed from the thesis into `data/published/`, with the
transcription notes kept as comment lines in the CSV files. The simulations log their
signals as rerun recordings (`make view` opens them).

= Power-system stability (thesis chapter 2)

Chapter 2 reviews stability classes, the swing equation and the synchronous-generator,
excitation and active-power control models. The thesis tabulates typical inertia constants:

#csv-table("/data/published/table_2_1.csv", caption: [Typical inertia constant $H$ (thesis Table 2.1), published.])

// TODO(ch2): notebooks/ch2_power_system_stability.ipynb regenerates this section; add its
// figures here once it writes them, e.g.
//   #figure(image("generated/ch2_power_system_stability/figures/<name>.png"), caption: [...])

= Load frequency control (thesis chapter 3)

The three-area system of the case studies (Section 3.5):

#csv-table("/data/published/table_3_1.csv", caption: [Parameters of the three-area power system (thesis Table 3.1), published.])

#csv-table("/data/published/table_3_1_ties.csv", caption: [Tie-line synchronising coefficients $T_(i j)$ (thesis Table 3.1), published.])

== PI controller (Section 3.5a)

#csv-table("/data/published/table_3_2.csv", caption: [Properties of the PI-controlled response (thesis Table 3.2), published.])

#csv-table("/data/published/table_3_3.csv", caption: [Performance indices of the PI-controlled response (thesis Table 3.3), published.])

// TODO(ch3): the chapter-3 notebook writes the reproduced tables; replace the two tables
// above with
//   #side-by-side("/data/published/table_3_2.csv", "generated/<ch3 stem>/tables/table_3_2.csv", [...])
// and add the frequency-deviation figures.

== MPC controller (Section 3.5b)

#csv-table("/data/published/table_3_4.csv", caption: [Properties of the MPC-controlled response (thesis Table 3.4), published.])

#csv-table("/data/published/table_3_5.csv", caption: [Performance indices of the MPC-controlled response (thesis Table 3.5), published.])

// TODO(ch3): side-by-side with generated/<ch3 stem>/tables/table_3_4.csv, table_3_5.csv.

== Sequence disturbance (Section 3.5c)

#csv-table("/data/published/table_3_6.csv", caption: [Sequence load disturbance (thesis Table 3.6), published.])

// TODO(ch3): sequence-disturbance figures and CPU times (data/published/cpu_times.csv).

= Adaptive IMC (thesis chapter 4)

#csv-table("/data/published/table_4_3.csv", caption: [Disturbance amplitudes of the cases (thesis Table 4.3), published.])

#csv-table("/data/published/table_4_5.csv", caption: [Error integrals (thesis Table 4.5), published.])

// TODO(ch4): tables 4.1, 4.2 and 4.4 (long format in data/published) side by side with the
// chapter-4 notebook's tables; IMC-PEM and IMC-ELM response figures.

= Claims and verdicts

// TODO: one row per claim of the thesis (claim, where, evidence, verdict), written by the
// notebooks as generated/<stem>/tables/claims.csv.
This section will list each claim of the thesis with the evidence from the notebooks and a
verdict; no verdicts have been produced yet.

= Reproduction notes

== Open choices

// TODO: list the choices the thesis leaves open (data/experiments/*.toml) and the value
// each notebook uses.
Where the thesis leaves a quantity unspecified, the value used is recorded in
`data/experiments/` and listed here.

== Errata

The transcription notes in `data/published/*.csv` record inconsistencies found in the
published tables; for example, the printed $beta$ of areas 2 and 3 in Table 3.1 differs
from $D + 1/R$ in the fourth decimal.

= Performance

#csv-table("/data/published/cpu_times.csv", caption: [CPU times quoted in the thesis (Sections 3.5c and 4.5.2), published.])

// TODO: our timings from benchmarks/bench_*.py and the traces' wall_time metadata.
