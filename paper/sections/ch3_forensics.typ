#import "../lib.typ": *

This section is forensics. It is kept apart from the reproduction of chapter 3 above, and it
never replaces the principled choices: every chapter-3 number and verdict elsewhere in this
paper comes from `data/experiments/ch3.toml` and `data/systems/three_area.toml`, whatever is
found here.

Notebook `notebooks/ch3_forensics.ipynb`, library `lfc.study.forensics`, readings in
`data/experiments/ch3_forensics.toml`. Tables 3.2-3.5 do not say which signal they measure,
in which units, or how the 0.6 pu step is applied over the areas. Table 3.1 leaves the 2π of
the tie lines (3.10) and the meaning of its inertia column open. The PI's proportional gain,
the MPC tuning, the settling band and the numerator of Cp are not given. We list the
documented readings of each (@tab-ch3-forensics-axes), run every combination (480 readings
for the PI tables, 840 for the MPC tables), and rank them per table. The ranking uses the mean
symmetric relative error |r − p| / ((|r| + |p|)/2) over the table's cells: 0 is exact, 2 is
the worst, and an undefined cell counts as 2. The columns use the definitions of the primary
reproduction. A test plants one reading as the "published" table and checks that the search
recovers it with zero residual.

#text(size: 7pt)[
#csv-table("/paper/generated/ch3_forensics/tables/forensics_axes.csv",
  caption: [The documented readings of Tables 3.2-3.5 searched by the forensics (the first
  value of each axis is the primary reproduction's).]) <tab-ch3-forensics-axes>
]

#figure(image("../generated/ch3_forensics/figures/fig_forensics_residuals.png", width: 62%),
  caption: [Distance of Tables 3.2-3.5 to the printed numbers: the primary reproduction and
  the closest documented reading.])

#text(size: 7pt)[
#csv-table("/paper/generated/ch3_forensics/tables/forensics_summary.csv",
  caption: [Best residual per table, the cells within 5 % of the print, the closest reading
  (the axis values that differ from the primary) and the conclusion.])
#csv-table("/paper/generated/ch3_forensics/tables/forensics_ranking.csv",
  caption: [The closest readings per table.])
#csv-table("/paper/generated/ch3_forensics/tables/forensics_cells.csv",
  caption: [Cell by cell: the printed value, the primary reproduction, the closest reading,
  and their errors.])
]

*Conclusion.* The conclusion column of the summary table is generated from the search. When
no documented reading reproduces a table, or the closest one matches only a few cells while
others stay far off, the printed table was made with choices outside the documented ones, or
carries errors of its own (the transcription notes record several, e.g. Ts printed as 0 for
the PI and Cp printed as 2/(6σ)). In either case the chapter-3 verdicts remain those of the
primary reproduction.
