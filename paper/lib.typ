// Helpers for the lfc paper: CSV tables (comment lines skipped) and published-vs-reproduced pairs.
//
// Paths: "/data/..." is relative to the typst root (the repository root, set by
// `python -m lfc._build pdf`); other paths are relative to this directory (paper/).
// A missing file is a compile error on purpose: the paper must never silently drop a result.

// The rows of a CSV file whose lines starting with '#' (metadata comments) and blank lines
// are dropped; the first remaining row is the header.
#let csv-rows(path) = {
  let lines = read(path).split("\n").map(l => l.trim("\r", at: end))
  let kept = lines.filter(l => l.trim() != "" and not l.trim().starts-with("#"))
  csv(bytes(kept.join("\n")))
}

// Long identifiers in cells (filter_time_constant=0.2) get break opportunities after '_', '='
// and '/', so that narrow columns wrap instead of overflowing into their neighbours.
#let breakable(cell) = cell.replace("_", "_\u{200B}").replace("=", "=\u{200B}").replace("/", "/\u{200B}")

// Render a CSV file as a table with a bold, repeated header row.
// `columns` defaults to one auto column per header field; other named arguments
// (`align`, `stroke`, `inset`, ...) go to `table`. With a caption, the table is wrapped
// in a numbered table figure; `label` (a label) is attached to that figure.
#let csv-table(path, caption: none, label: none, columns: auto, align: right, ..args) = {
  let rows = csv-rows(path)
  if rows.len() == 0 { panic("csv-table: no header row in " + path) }
  let header = rows.first()
  let body = rows.slice(1)
  let n = header.len()
  let tbl = table(
    columns: if columns == auto { n } else { columns },
    align: (x, y) => if x == 0 { left } else { align },
    stroke: (x, y) => (
      top: if y == 0 { 0.8pt } else if y == 1 { 0.5pt } else { none },
      bottom: if y == body.len() { 0.8pt } else { none },
    ),
    inset: (x: 5pt, y: 3pt),
    ..args.named(),
    table.header(..header.map(h => strong(breakable(h)))),
    ..body.flatten().map(breakable),
  )
  if caption == none {
    tbl
  } else {
    let fig = figure(tbl, caption: caption, kind: table)
    if label == none { fig } else { [#fig #label] }
  }
}

// Two tables next to each other: what the thesis publishes (left) and what the package
// reproduces (right). Each argument is a CSV path or ready-made content.
#let side-by-side(published, reproduced, caption, label: none) = {
  let as-table(x) = if type(x) == str { csv-table(x) } else { x }
  let fig = figure(
    grid(
      columns: 2,
      column-gutter: 1.5em,
      row-gutter: 0.6em,
      align: center + top,
      [_Published (thesis)_], [_Reproduced (lfc)_],
      as-table(published), as-table(reproduced),
    ),
    caption: caption,
    kind: table,
  )
  if label == none { fig } else { [#fig #label] }
}
