"""The interpretation sweep: the sweep file, the plan, the Dask engine with its Parquet cache
(resume after an interrupt, a killed worker retried, 1 vs 2 workers identical, an existing
scheduler from $LFC_DASK_SCHEDULER), and the verdict logic on tables of known answer.

The engine tests use a tiny sweep (1.5-s runs, 2 seeds, one axis) so they stay cheap."""

import functools
import os
import signal
import sys
import time
from pathlib import Path

import cloudpickle
import numpy as np
import pandas as pd
import pytest

from lfc.study import sweep as sw

from conftest import ROOT

SWEEP_FILE = ROOT / "data/experiments/ch4_sweep.toml"
cloudpickle.register_pickle_by_value(sys.modules[__name__])   # run functions go to workers


def _tiny_file(tmp_path, extra="", fast_axes='["filter_time_constant"]', requires=False):
    """A valid sweep file of one group, one axis (plus optional extra text)."""
    req = 'requires = "an option nobody wrote"' if requires else ""
    text = f'''
[sweep]
study_file = "{ROOT / 'data/experiments/ch4.toml'}"
system_file = "{ROOT / 'data/systems/three_area.toml'}"
seeds = 2
seeds_per_interpretation = 2
hinge_axes = []
[fast]
seeds = 2
t_end = 1.5
axes = {fast_axes}
groups = ["pem"]
[oracle]
filter_time_constants = [0.0, 0.5]
published_rounding = 1e-4
[groups.pem]
description = "PEM"
controller = "mpc_pem"
cases = {{ I = "pem_I", III = "pem_III" }}
tables = {{ df = "table_4_1.csv", dPm = "table_4_2.csv" }}
published_controllers = ["MPC", "IMC-MPC"]
errata = [["III", "dPm_std"]]
[axes.structure]
description = "identifier"
primary = "pem"
[axes.structure.values.pem]
principle = "PEM"
identifier = "pem"
[axes.filter_time_constant]
description = "filter"
primary = "0"
[axes.filter_time_constant.values.0]
principle = "F = 1"
imc = {{ filter_time_constant = 0.0 }}
[axes.filter_time_constant.values."0.5"]
principle = "half a second"
imc = {{ filter_time_constant = 0.5 }}
[axes.filter_time_constant.values.later]
principle = "needs an option"
{req}
[claims.smaller]
text = "smaller overshoot"
source = "test"
group = "pem"
parts = [{{ cases = ["I", "III"], metrics = ["df_overshoot"], areas = [1, 2, 3], sign = -1 }}]
{extra}
'''
    path = tmp_path / "sweep.toml"
    path.write_text(text)
    return path


@pytest.fixture
def tiny(tmp_path):
    return sw.plan(sw.load_sweep(_tiny_file(tmp_path, requires=True)), "fast", code_hash="test")


# -- the sweep file and the plan ---------------------------------------------------------------

def test_the_repository_sweep_file_is_valid_and_every_value_has_a_principle():
    sweep = sw.load_sweep(SWEEP_FILE)
    for axis in sweep["axes"].values():
        for value in axis["values"].values():
            assert value["principle"].strip()
    default = sw.plan(sweep, "default", code_hash="x")
    # one axis at a time: 1 + sum(values - 1) interpretations per group
    per_group = 1 + sum(len(a["values"]) - 1 for a in sweep["axes"].values())
    assert len(default.interpretations) == per_group * len(sweep["groups"])
    not_run = {i.name for i in default.not_run}
    assert {"measurement=interval_mean", "structure=pem_12state",
            "model_input=control_pem4"} <= not_run
    assert all(i.seeds == tuple(range(20)) for i in default.interpretations if i.name == "primary")


@pytest.mark.parametrize("extra, message", [
    ("[claims.bad]\ntext='x'\nsource='y'\ngroup='nope'\n"
     "parts=[{cases=['I'], metrics=['df_std'], areas=[1], sign=-1}]", "group: 'nope' is not one"),
    ("[axes.noise]\ndescription='n'\nprimary='missing'\n[axes.noise.values.u]\nprinciple='u'",
     "primary value 'missing' is not one of"),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "colour='red'", "axes.noise.values.u.colour: unknown field"),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "identifier='kalmanx'", "identifier: not an identifier of ch4.toml"),
])
def test_bad_sweep_files_fail_with_one_line_naming_the_field(tmp_path, extra, message):
    with pytest.raises(sw.SweepFileError, match=message) as info:
        sw.load_sweep(_tiny_file(tmp_path, extra=extra))
    assert "\n" not in str(info.value) and "sweep.toml" in str(info.value)


def test_plan_shares_baselines_and_keys_follow_config_and_code(tmp_path, tiny):
    # 2 cases (I noisy: 2 seeds, III deterministic: 1) for primary and lambda 0.5
    assert sum(r["role"] == "imc" for r in tiny.runs.values()) == 2 * 3
    assert sum(r["role"] == "mpc" for r in tiny.runs.values()) == 3      # shared baselines
    assert [i.name for i in tiny.not_run] == ["filter_time_constant=later"]
    again = sw.plan(sw.load_sweep(_tiny_file(tmp_path, requires=True)), "fast", code_hash="test")
    assert set(again.runs) == set(tiny.runs)
    other = sw.plan(sw.load_sweep(_tiny_file(tmp_path, requires=True)), "fast", code_hash="new")
    assert not set(other.runs) & set(tiny.runs)


def test_source_hash_follows_the_contents_of_lfc_and_data(tmp_path):
    for top in ("lfc", "data"):
        (tmp_path / top).mkdir()
        (tmp_path / top / "a.txt").write_text("one")
    first = sw.source_hash(tmp_path)
    (tmp_path / "data" / "a.txt").write_text("two")
    assert sw.source_hash(tmp_path) != first
    (tmp_path / "data" / "a.txt").write_text("one")
    (tmp_path / "lfc" / "__pycache__").mkdir()
    (tmp_path / "lfc" / "__pycache__" / "x.pyc").write_bytes(b"\0")
    assert sw.source_hash(tmp_path) == first


# -- the engine ---------------------------------------------------------------------------------

def _synchronous(the_plan, cache):
    return sw.run_sweep(the_plan, cache, scheduler="synchronous", progress=False)


def test_interrupted_sweep_resumes_from_the_cache(tmp_path, tiny):
    calls = []

    def interrupted(run):
        if len(calls) == 3:
            raise KeyboardInterrupt
        calls.append(run)
        return sw.run_one(run)

    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(tiny, tmp_path / "c", scheduler="synchronous", progress=False, run=interrupted)
    stored = pd.read_parquet(tmp_path / "c" / sw.CACHE_FILE)
    assert stored["key"].nunique() == 3
    again = _synchronous(tiny, tmp_path / "c")
    assert (again.computed, again.cached) == (len(tiny.runs) - 3, 3)
    assert again.table["key"].nunique() == len(tiny.runs)
    reference = _synchronous(tiny, tmp_path / "fresh")
    pd.testing.assert_frame_equal(again.table, reference.table)
    forced = sw.run_sweep(tiny, tmp_path / "c", scheduler="synchronous", progress=False, force=True)
    assert forced.computed == len(tiny.runs)
    pd.testing.assert_frame_equal(forced.table, reference.table)


def test_a_failing_run_is_named_and_earlier_results_are_kept(tmp_path, tiny):
    done = []

    def failing(run):
        if len(done) == 2:
            raise np.linalg.LinAlgError("singular")
        done.append(1)
        return sw.run_one(run)

    with pytest.raises(RuntimeError, match=r"sweep run failed \(.* seed \d.*LinAlgError"):
        sw.run_sweep(tiny, tmp_path, scheduler="synchronous", progress=False, run=failing)
    assert pd.read_parquet(tmp_path / sw.CACHE_FILE)["key"].nunique() == 2


def test_stale_code_is_recomputed_and_dropped(tmp_path, tiny):
    _synchronous(tiny, tmp_path)
    newer = sw.plan(tiny.sweep, "fast", code_hash="changed")
    result = _synchronous(newer, tmp_path)
    assert result.computed == len(newer.runs)
    assert set(pd.read_parquet(tmp_path / sw.CACHE_FILE)["code"]) == {"changed"}


def _kill_once(run, marker, victim):
    """Kill the worker process the first time the victim run executes."""
    if run["seed"] == victim[0] and run["role"] == victim[1] and not os.path.exists(marker):
        Path(marker).write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return sw.run_one(run)


def test_dead_worker_is_retried_and_workers_do_not_change_results(tmp_path, tiny, monkeypatch):
    """On an existing scheduler named by $LFC_DASK_SCHEDULER: 2 workers, one of which dies
    during a run (SIGKILL, once), then 1 worker; both tables equal the in-process one."""
    from distributed import Client, LocalCluster

    reference = _synchronous(tiny, tmp_path / "sync")
    marker = tmp_path / "killed"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        monkeypatch.setenv(sw.SCHEDULER_ENV, cluster.scheduler_address)
        two = sw.run_sweep(tiny, tmp_path / "two", progress=False,
                           run=functools.partial(_kill_once, marker=str(marker), victim=(1, "imc")))
        assert marker.exists()                                # a worker did die mid-run
        assert two.scheduler == cluster.scheduler_address     # the existing scheduler
        pd.testing.assert_frame_equal(two.table, reference.table)
        cluster.scale(1)
        with Client(cluster) as client:
            deadline = time.monotonic() + 60
            while len(client.scheduler_info()["workers"]) != 1 and time.monotonic() < deadline:
                time.sleep(0.2)
            assert len(client.scheduler_info()["workers"]) == 1
        one = sw.run_sweep(tiny, tmp_path / "one", progress=False)
    pd.testing.assert_frame_equal(one.table, reference.table)


# -- verdicts on tables of known answer -------------------------------------------------------

def _fake_result(the_plan, shift):
    """Every run's metric 1.0, IMC runs ``1 + shift(seed)``: the paired difference is known."""
    rows = []
    for key, run in the_plan.runs.items():
        rows.append((key, "x", run["case"], run["role"], run["seed"], "diverged", 0, 0.0))
        for metric in sw._METRIC_COLUMNS:
            for area in (1, 2, 3):
                value = 1.0 + (shift(run["seed"]) if run["role"] == "imc" else 0.0)
                rows.append((key, "x", run["case"], run["role"], run["seed"], metric, area, value))
    table = pd.DataFrame(rows, columns=list(sw._Cache.COLUMNS))
    return sw.SweepResult(table, 0, len(the_plan.runs), 0.0, "none")


def test_claim_verdicts_follow_the_paired_interval(tiny):
    lower = sw.claim_verdicts(tiny, _fake_result(tiny, lambda s: -0.1 - 0.01 * s))
    by = {r["interpretation"]: r for r in lower}
    assert by["primary"]["verdict"] == "confirmed" and by["primary"]["confirmed"] == 6
    assert by["filter_time_constant=later"]["verdict"].startswith("not run: requires an option")
    # zero difference (F = 1 makes the IMC the MPC) is never confirmed
    same = sw.claim_verdicts(tiny, _fake_result(tiny, lambda s: 0.0))
    assert all(r["verdict"] != "confirmed" for r in same)
    # noise straddling zero is not confirmed either
    straddle = sw.claim_verdicts(tiny, _fake_result(tiny, lambda s: (-1) ** s * 0.1))
    assert {r["verdict"] for r in straddle if r["interpretation"] == "primary"} == {"not confirmed"}


def test_overview_precedence_and_counts(tiny):
    result = _fake_result(tiny, lambda s: -0.1 - 0.01 * s)
    overview = sw.claims_overview(tiny, result, ROOT / "data/published")
    (row,) = overview
    # the oracle changes nothing (all 1.0): every published improvement exceeds the bound
    assert row["verdict"] == "refuted by the oracle bound"
    assert row["primary"].startswith("confirmed")
    assert row["not_run"] == "filter_time_constant=later"
    cells = sw.oracle_cells(tiny, result, ROOT / "data/published")
    assert {c["bound"] for c in cells} <= {"exceeds the bound", "within the bound", "n/a (equal)"}


def test_a_run_does_not_depend_on_what_ran_before_in_the_worker(tiny):
    """Designs are built once per worker and deep-copied: a run gives the same rows fresh,
    after other runs, and again."""
    runs = sorted(tiny.runs.values(), key=sw._canonical)
    imc = next(r for r in runs if r["role"] == "imc" and r["imc"]["filter_time_constant"] > 0)
    sw._PROTOTYPES.clear()
    fresh = sw.run_one(imc)
    for other in runs:
        sw.run_one(other)
    assert sw.run_one(imc) == fresh


def test_published_cells_and_every_claim_cell_is_printed():
    sweep = sw.load_sweep(SWEEP_FILE)
    pem = sw.published_cells(sweep, "pem", ROOT / "data/published")
    elm = sw.published_cells(sweep, "elm", ROOT / "data/published")
    assert pem["I", "df_overshoot", 1] == (0.2582, 0.2574)            # Table 4.1 as printed
    assert elm["I", "iae", 1] == (1.9340, 1.9039)                     # Table 4.5 as printed
    assert ("III", "dPm_std", 1) not in pem                           # the erratum is left out
    for name, claim in sweep["claims"].items():
        cells = pem if claim["group"] == "pem" else elm
        for case, metric, area, _ in sw._claim_cells(claim):
            assert (case, metric, area) in cells or (case, metric) == ("III", "dPm_std"), name
