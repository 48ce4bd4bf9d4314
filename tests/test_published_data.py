"""Checks of the transcribed thesis tables in data/published/ against the thesis itself.

Independent of the `lfc` package: every check uses only the printed numbers and the
thesis's own arithmetic (POR = 1 + F_B/F_A, DR = F_C/F_B, Cp = (USL - LSL)/(6 sigma),
beta = D + 1/R from eq. (3.22), averages of Table 4.5), plus a re-parse of the thesis
markdown to confirm the transcription is verbatim.

Rows that the thesis itself gets wrong are marked ``xfail(strict=True)``: the suite stays
green while the erratum is present and turns red if a transcription "fixes" it.
"""

import csv
import io
import itertools
import math
import os
import re
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[1] / "data" / "published"
THESIS = Path(os.environ.get("LFC_THESIS", "/work/shared/thesis.md"))

EXPECTED_COLUMNS = {
    "table_2_1.csv": ["unit_type", "poles", "speed_rpm", "H_min", "H_max"],
    "table_3_1.csv": ["area", "D", "two_H", "R", "Tg", "Tt", "beta"],
    "table_3_1_ties.csv": ["area_i", "area_j", "T_ij"],
    "table_3_2.csv": ["area", "F_A", "F_B", "F_C", "Tr", "Tp", "Ts"],
    "table_3_3.csv": ["area", "POR", "DR", "USL", "LSL", "sigma", "Cp"],
    "table_3_4.csv": ["area", "F_A", "F_B", "F_C", "Tr", "Tp", "Ts"],
    "table_3_5.csv": ["area", "POR", "DR", "USL", "LSL", "sigma", "Cp"],
    "table_3_6.csv": ["area", "disturbance_index", "dPL"],
    "table_4_1.csv": ["metric", "area", "controller", "case", "value"],
    "table_4_2.csv": ["metric", "area", "controller", "case", "value"],
    "table_4_3.csv": ["case", "step_pu", "random_pu"],
    "table_4_4.csv": ["signal", "metric", "area", "controller", "case", "value"],
    "table_4_5.csv": ["case", "area", "controller", "IAE", "ISE", "ITAE"],
    "cpu_times.csv": ["section", "controller", "case", "cpu_time_s"],
    "ref27_case1.csv": ["area", "overshoot", "std"],
}
# Columns that hold labels rather than printed numbers.
LABEL_COLUMNS = {"area", "area_i", "area_j", "unit_type", "metric", "controller", "case",
                 "signal", "section", "disturbance_index"}
# Numeric cells allowed to be empty: printed blank or '-' in the thesis.
OPTIONAL_NUMERIC = {("table_2_1.csv", "poles"), ("table_2_1.csv", "speed_rpm"),
                    ("table_4_3.csv", "random_pu")}
EXPECTED_ROWS = {"table_2_1.csv": 3, "table_3_1.csv": 3, "table_3_1_ties.csv": 6,
                 "table_3_2.csv": 3, "table_3_3.csv": 3, "table_3_4.csv": 3,
                 "table_3_5.csv": 3, "table_3_6.csv": 15, "table_4_1.csv": 54,
                 "table_4_2.csv": 54, "table_4_3.csv": 2, "table_4_4.csv": 48,
                 "table_4_5.csv": 16, "cpu_times.csv": 6, "ref27_case1.csv": 3}
NUMBER = re.compile(r"-?\d+(\.\d+)?")


def load(name):
    """Return (meta, rows) of a published CSV; meta['note'] is a list, cells stay strings."""
    text = (DATA / name).read_text()
    meta, body = {"note": []}, []
    for line in text.splitlines():
        if line.startswith("# "):
            key, _, value = line[2:].partition(": ")
            if key == "note":
                meta["note"].append(value)
            else:
                meta[key] = value
        else:
            body.append(line)
    rows = list(csv.DictReader(io.StringIO("\n".join(body) + "\n")))
    return meta, rows


def frac(s):
    """Exact value of a printed decimal string."""
    return Fraction(Decimal(s))


def half_unit(s):
    """Half a unit in the last printed digit of `s`."""
    return Fraction(1, 2) * Fraction(10) ** Decimal(s).as_tuple().exponent


def rounds_to(x, printed):
    """True if exact `x` rounds (half up) to `printed` at the printed number of decimals."""
    exp = Decimal(printed).as_tuple().exponent
    scaled = x / Fraction(10) ** exp
    return math.floor(scaled + Fraction(1, 2)) * Fraction(10) ** exp == frac(printed)


def by(rows, *keys):
    """Index rows by a tuple of key columns (must be unique)."""
    out = {tuple(r[k] for k in keys): r for r in rows}
    if len(out) != len(rows):
        raise ValueError(f"Key columns {keys} are not unique.")
    return out


# --------------------------------------------------------------------------- format


@pytest.mark.parametrize("name", sorted(EXPECTED_COLUMNS))
def test_csv_parses_with_stated_columns(name):
    meta, rows = load(name)
    for key in ("table", "title", "source", "units"):
        assert meta.get(key), f"{name}: missing '# {key}:' line"
    assert meta["source"].startswith("thesis.md, Section")
    assert list(rows[0].keys()) == EXPECTED_COLUMNS[name]
    assert len(rows) == EXPECTED_ROWS[name]
    for row in rows:
        assert None not in row and None not in row.values(), f"{name}: ragged row {row}"
        for col, cell in row.items():
            if col in LABEL_COLUMNS:
                assert cell.strip() == cell
                continue
            if cell == "" and (name, col) in OPTIONAL_NUMERIC:
                continue
            assert NUMBER.fullmatch(cell), f"{name}: {col}={cell!r} is not a printed number"


def test_all_published_files_are_checked():
    assert sorted(p.name for p in DATA.glob("*.csv")) == sorted(EXPECTED_COLUMNS)


# ----------------------------------------------------------- verbatim vs thesis.md

requires_thesis = pytest.mark.skipif(not THESIS.exists(), reason=f"{THESIS} not available")


def thesis_block(number, title):
    """Tab-separated lines of the table whose caption is 'Table <number> <title>'."""
    lines = THESIS.read_text(encoding="utf-8").splitlines()
    starts = [i for i, ln in enumerate(lines) if ln.rstrip() == f"Table {number} {title}"]
    assert len(starts) == 1, f"caption 'Table {number} {title}' not found exactly once"
    block, seen = [], False
    for ln in lines[starts[0] + 1:]:
        if "\t" in ln:
            block.append(ln.split("\t"))
            seen = True
        elif seen and ln.strip():
            break
    return block


def data_rows(block, n_labels):
    """Rows whose cells after the first `n_labels` are all numbers or '-'."""
    out = []
    for fields in block:
        values = fields[n_labels:]
        if values and all(NUMBER.fullmatch(v) or v == "-" for v in values):
            out.append((fields[:n_labels], ["" if v == "-" else v for v in values]))
    return out


WIDE_TABLES = ["table_3_2.csv", "table_3_3.csv", "table_3_4.csv", "table_3_5.csv",
               "table_4_3.csv"]


@requires_thesis
@pytest.mark.parametrize("name", WIDE_TABLES)
def test_wide_table_is_verbatim(name):
    meta, rows = load(name)
    printed = data_rows(thesis_block(meta["table"], meta["title"]), 1)
    assert [[lab[0], *vals] for lab, vals in printed] == [list(r.values()) for r in rows]


@requires_thesis
def test_table_2_1_is_verbatim():
    meta, rows = load("table_2_1.csv")
    found = []
    for fields in thesis_block(meta["table"], meta["title"]):
        m = re.fullmatch(r"(-?[\d.]+) - (-?[\d.]+)", fields[-1])
        if not m:
            continue
        sub = re.search(r"(\d+) rpm \((\d+) poles\)", fields[0])
        unit = "Thermal unit" if sub else fields[0]
        poles, speed = (sub.group(2), sub.group(1)) if sub else ("", "")
        found.append([unit, poles, speed, m.group(1), m.group(2)])
    assert found == [list(r.values()) for r in rows]


@requires_thesis
def test_table_3_1_is_verbatim():
    meta, rows = load("table_3_1.csv")
    _, ties = load("table_3_1_ties.csv")
    block = thesis_block(meta["table"], meta["title"])
    body = [f for f in block if NUMBER.fullmatch(f[0])]
    assert [f[:7] for f in body] == [list(r.values()) for r in rows]
    printed_ties = [list(m) for f in body for m in re.findall(r"T_\{(\d)(\d)\}=([\d.]+)", f[7])]
    assert printed_ties == [list(r.values()) for r in ties]


@requires_thesis
def test_table_3_6_is_verbatim():
    meta, rows = load("table_3_6.csv")
    printed = data_rows(thesis_block(meta["table"], meta["title"]), 1)
    tidy = [[lab[0], str(k + 1), v] for lab, vals in printed for k, v in enumerate(vals)]
    assert tidy == [list(r.values()) for r in rows]


METRIC = {"Overshoot": "overshoot", "Decay Ratio": "decay_ratio",
          "Standard Deviation": "std"}
# Column layout of the printed wide tables: (leading key columns, column-key product).
TIDY_LAYOUT = {
    "table_4_1.csv": (["metric", "area"], [("MPC", "IMC-MPC"), ("I", "II", "III")],
                      ["controller", "case"]),
    "table_4_2.csv": (["metric", "area"], [("MPC", "IMC-MPC"), ("I", "II", "III")],
                      ["controller", "case"]),
    "table_4_4.csv": (["metric", "area"],
                      [("df", "dPm"), ("MPC", "Adaptive IMC"), ("I", "II")],
                      ["signal", "controller", "case"]),
}


@requires_thesis
@pytest.mark.parametrize("name", sorted(TIDY_LAYOUT))
def test_tidy_table_is_verbatim(name):
    meta, rows = load(name)
    lead, product, col_keys = TIDY_LAYOUT[name]
    expected, metric = {}, None
    for (label, area), vals in data_rows(thesis_block(meta["table"], meta["title"]), 2):
        metric = METRIC[label] if label else metric  # label is printed on the first area row only
        combos = list(itertools.product(*product))
        assert len(combos) == len(vals)
        for combo, v in zip(combos, vals):
            key = dict(zip(lead, (metric, area))) | dict(zip(col_keys, combo))
            expected[tuple(sorted(key.items()))] = v
    got = {tuple(sorted((k, r[k]) for k in r if k != "value")): r["value"] for r in rows}
    assert got == expected


@requires_thesis
def test_table_4_5_is_verbatim():
    meta, rows = load("table_4_5.csv")
    expected, case = [], None
    for (label, area), vals in data_rows(thesis_block(meta["table"], meta["title"]), 2):
        case = label.removeprefix("Case ") if label else case
        for i, ctrl in enumerate(("MPC", "Adaptive IMC")):
            expected.append((case, area, ctrl, *vals[3 * i:3 * i + 3]))
    assert sorted(expected) == sorted(tuple(r.values()) for r in rows)


@requires_thesis
def test_prose_numbers_are_verbatim():
    text = THESIS.read_text(encoding="utf-8")
    _, cpu = load("cpu_times.csv")
    t = {(r["section"], r["controller"], r["case"]): r["cpu_time_s"] for r in cpu}
    assert (f"PI controllers take about {t['3.5c', 'PI', '']}s while using MPC controllers "
            f"consume {t['3.5c', 'MPC', '']}s") in text
    assert (f"{t['4.5.2', 'MPC', 'I']}, {t['4.5.2', 'MPC', 'II']}, "
            f"{t['4.5.2', 'Adaptive IMC', 'I']} and {t['4.5.2', 'Adaptive IMC', 'II']} "
            "seconds respectively") in text
    _, ref = load("ref27_case1.csv")
    ov, sd = [r["overshoot"] for r in ref], [r["std"] for r in ref]
    assert (f"overshoot responses {ov[0]}, {ov[1]}, and {ov[2]} and standard deviation "
            f"{sd[0]}, {sd[1]}, and {sd[2]} for area 1-3") in text


# ------------------------------------------------------- Tables 3.3 / 3.5 arithmetic

PAIRS = [("table_3_2.csv", "table_3_3.csv"), ("table_3_4.csv", "table_3_5.csv")]
ROWS_3X = [(props, perf, area) for props, perf in PAIRS for area in ("1", "2", "3")]


def _props_perf(props, perf, area):
    return by(load(props)[1], "area")[(area,)], by(load(perf)[1], "area")[(area,)]


@pytest.mark.parametrize("props,perf,area", ROWS_3X)
def test_por_is_one_plus_first_peak_over_setpoint(props, perf, area):
    p, q = _props_perf(props, perf, area)
    assert rounds_to(1 + frac(p["F_B"]) / frac(p["F_A"]), q["POR"])


@pytest.mark.parametrize("props,perf,area", ROWS_3X)
def test_dr_is_second_over_first_peak(props, perf, area):
    p, q = _props_perf(props, perf, area)
    assert rounds_to(frac(p["F_C"]) / frac(p["F_B"]), q["DR"])


CP_ERRATUM = pytest.mark.xfail(
    strict=True,
    reason="thesis erratum: printed Cp = 2/(6 sigma) (prose: USL - LSL 'about 2 Hz'), "
           "but the printed USL/LSL are +/-0.5, so (USL - LSL)/(6 sigma) is half of it")


@pytest.mark.parametrize("props,perf,area",
                         [pytest.param(*r, marks=CP_ERRATUM) for r in ROWS_3X])
def test_cp_is_spec_width_over_six_sigma(props, perf, area):
    _, q = _props_perf(props, perf, area)
    width = frac(q["USL"]) - frac(q["LSL"])
    assert rounds_to(width / (6 * frac(q["sigma"])), q["Cp"])


@pytest.mark.parametrize("props,perf,area", ROWS_3X)
def test_cp_matches_worked_example_numerator_two(props, perf, area):
    # The worked examples Cp = 2/(6(0.1775)) and 2/(6(0.2105)) use a 2 Hz spec width.
    _, q = _props_perf(props, perf, area)
    assert rounds_to(Fraction(2) / (6 * frac(q["sigma"])), q["Cp"])


# ------------------------------------------------------------- Table 3.1 beta and ties

BETA_ERRATUM = {
    "2": "D + 1/R = 0.016 + 1/2.73 = 0.3823 but the thesis prints beta = 0.3827",
    "3": "D + 1/R = 0.015 + 1/2.82 = 0.3696 but the thesis prints beta = 0.3692",
}


@pytest.mark.parametrize("area", [
    pytest.param(a, marks=pytest.mark.xfail(strict=True, reason=BETA_ERRATUM[a]))
    if a in BETA_ERRATUM else a for a in ("1", "2", "3")])
def test_beta_is_damping_plus_inverse_droop(area):
    row = by(load("table_3_1.csv")[1], "area")[(area,)]
    assert rounds_to(frac(row["D"]) + 1 / frac(row["R"]), row["beta"])  # eq. (3.22)


def test_beta_known_discrepancy_values():
    rows = by(load("table_3_1.csv")[1], "area")
    got = {}
    for (area,), r in rows.items():
        recomputed = frac(r["D"]) + 1 / frac(r["R"])
        got[area] = (f"{float(recomputed):.4f}", r["beta"])
    assert got == {"1": ("0.3483", "0.3483"), "2": ("0.3823", "0.3827"),
                   "3": ("0.3696", "0.3692")}


@pytest.mark.parametrize("area", ["1", "2", "3"])
def test_beta_consistent_with_unrounded_droop(area):
    # Printed beta is reachable with some R that rounds to the printed R (2 decimals),
    # so the discrepancy is explainable by R having been rounded in the table.
    r = by(load("table_3_1.csv")[1], "area")[(area,)]
    d, rr, h = frac(r["D"]), frac(r["R"]), half_unit(r["R"])
    lo, hi = d + 1 / (rr + h), d + 1 / (rr - h)
    b, hb = frac(r["beta"]), half_unit(r["beta"])
    assert lo <= b + hb and b - hb <= hi


def test_tie_line_coefficients_are_symmetric():
    ties = {(r["area_i"], r["area_j"]): r["T_ij"] for r in load("table_3_1_ties.csv")[1]}
    assert all(ties[(j, i)] == t for (i, j), t in ties.items())


# ------------------------------------------------------------------- Table 4.5 avg

AVG_LAST_DIGIT = {
    ("I", "MPC", "ISE"): "mean of printed areas 0.68263 rounds to 0.6826, printed 0.6827",
    ("II", "MPC", "IAE"): "mean of printed areas 2.19247 rounds to 2.1925, printed 2.1924",
    ("II", "Adaptive IMC", "ITAE"):
        "mean of printed areas 13.65677 rounds to 13.6568, printed 13.6567",
}
AVG_CELLS = list(itertools.product(("I", "II"), ("MPC", "Adaptive IMC"),
                                   ("IAE", "ISE", "ITAE")))


def _area_mean(case, ctrl, index):
    rows = by(load("table_4_5.csv")[1], "case", "controller", "area")
    areas = [rows[(case, ctrl, a)][index] for a in ("1", "2", "3")]
    return sum(map(frac, areas)) / 3, rows[(case, ctrl, "avg")][index]


@pytest.mark.parametrize("case,ctrl,index", [
    pytest.param(*c, marks=pytest.mark.xfail(
        strict=True, reason="thesis last-digit mismatch: " + AVG_LAST_DIGIT[c]))
    if c in AVG_LAST_DIGIT else c for c in AVG_CELLS])
def test_avg_row_is_rounded_mean_of_areas(case, ctrl, index):
    mean, printed = _area_mean(case, ctrl, index)
    assert rounds_to(mean, printed)


@pytest.mark.parametrize("case,ctrl,index", AVG_CELLS)
def test_avg_row_within_rounding_propagation(case, ctrl, index):
    # Area values are themselves rounded, so the true mean lies within one half-unit of
    # the mean of printed values; the printed avg adds one more half-unit.
    mean, printed = _area_mean(case, ctrl, index)
    assert abs(frac(printed) - mean) <= 2 * half_unit(printed)


# ------------------------------------------------------- documented repetition errata


def _tidy(name):
    return {(r["metric"], r["area"], r["controller"], r["case"]): r["value"]
            for r in load(name)[1]}


def test_table_4_2_case_iii_std_repeats_overshoot():
    t41, t42 = _tidy("table_4_1.csv"), _tidy("table_4_2.csv")
    areas = ("1", "2", "3")
    mpc_std = [t42["std", a, "MPC", "III"] for a in areas]
    imc_std = [t42["std", a, "IMC-MPC", "III"] for a in areas]
    # MPC case III std column is a copy of the MPC case III overshoot column of Table 4.2.
    assert mpc_std == [t42["overshoot", a, "MPC", "III"] for a in areas] \
        == ["0.1464", "0.1718", "0.1661"]
    # IMC-MPC case III std column is (almost) Table 4.1's case III overshoot column.
    assert imc_std == ["0.2738", "0.4024", "0.1614"]
    assert imc_std[1:] == [t41["overshoot", a, "IMC-MPC", "III"] for a in areas[1:]]
    assert imc_std[0] == t41["overshoot", "1", "MPC", "III"]
    assert t41["overshoot", "1", "IMC-MPC", "III"] == "0.2737"


def test_ref27_numbers_repeat_table_4_2_mpc_case_i():
    t42 = _tidy("table_4_2.csv")
    ref = load("ref27_case1.csv")[1]
    assert [r["overshoot"] for r in ref] == [t42["overshoot", a, "MPC", "I"] for a in "123"]
    assert [r["std"] for r in ref] == [t42["std", a, "MPC", "I"] for a in "123"]


def test_table_3_2_pi_settling_times_printed_zero():
    # Documents the conflict with Sec. 3.5c prose ("settling times that have high value
    # compared to MPC"): PI Ts is printed as 0 in every area.
    assert [r["Ts"] for r in load("table_3_2.csv")[1]] == ["0", "0", "0"]
    assert all(frac(r["Ts"]) > 0 for r in load("table_3_4.csv")[1])


def test_cpu_time_ratio_matches_four_times_claim():
    t = {(r["section"], r["controller"], r["case"]): frac(r["cpu_time_s"])
         for r in load("cpu_times.csv")[1]}
    for case in ("I", "II"):
        ratio = t["4.5.2", "Adaptive IMC", case] / t["4.5.2", "MPC", case]
        assert 4 <= ratio < 5  # prose: "4 times longer"
    assert t["3.5c", "PI", ""] > t["3.5c", "MPC", ""]  # prose: PI "consume more time"
