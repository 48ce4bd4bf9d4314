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


def _tiny_file(tmp_path, extra="", fast_axes='["filter_time_constant"]', requires=False,
               sweep_extra=""):
    """A valid sweep file of one group, one axis (plus optional extra text)."""
    req = 'requires = "an option nobody wrote"' if requires else ""
    text = f'''
[sweep]
study_file = "{ROOT / 'data/experiments/ch4.toml'}"
system_file = "{ROOT / 'data/systems/three_area.toml'}"
seeds = 2
seeds_per_interpretation = 2
hinge_axes = []
{sweep_extra}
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
    # one axis at a time: 1 + sum(values - 1) interpretations per group, plus the
    # combinations (an axis without effect at the primary is varied only in those)
    per_group = (1 + sum(len(a["values"]) - 1 for a in sweep["axes"].values() if a["vary_alone"])
                 + len(sweep["sweep"]["combinations"]))
    assert len(default.interpretations) == per_group * len(sweep["groups"])
    names = {i.name for i in default.interpretations}
    assert "switching=plain" not in names
    assert "filter_time_constant=0.5; switching=plain" in names
    assert default.not_run == []              # every axis value has its option now
    assert all(i.seeds == tuple(range(20)) for i in default.interpretations if i.name == "primary")
    by = {(i.group, i.name): i for i in default.interpretations}
    # the primary follows the study file: interval-mean measurement (the library default)
    assert by["pem", "primary"].settings["imc"]["measurement"] == "interval_mean"
    assert by["pem", "measurement=sample"].settings["imc"]["measurement"] == "sample"
    # the dPc models with 4 states per area: grey box and PEM-12, on the primary's seeds
    grey = by["pem", "structure=grey_box_4state"]
    assert grey.settings["identifier"] == "grey_box" and len(grey.seeds) == 20
    assert grey.settings["imc"]["model_input"] == "control"
    pem12 = by["pem", "structure=pem_12state"]
    assert pem12.settings["identifier_options"]["pem"]["n_states"] == 12
    assert pem12.settings["imc"]["model_input"] == "control" and len(pem12.seeds) == 20
    # no budget reduction: every interpretation of the default sweep has the 20 seeds
    assert all(i.seeds == tuple(range(20)) for i in default.interpretations)
    assert len(sw.plan(sweep, "full", code_hash="x").interpretations[0].seeds) == 20
    assert all(len(i.seeds) == 20 for i in sw.plan(sweep, "full", code_hash="x").interpretations)


@pytest.mark.parametrize("extra, message", [
    ("[claims.bad]\ntext='x'\nsource='y'\ngroup='nope'\n"
     "parts=[{cases=['I'], metrics=['df_std'], areas=[1], sign=-1}]", "group: 'nope' is not one"),
    ("[axes.noise]\ndescription='n'\nprimary='missing'\n[axes.noise.values.u]\nprinciple='u'",
     "primary value 'missing' is not one of"),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "colour='red'", "axes.noise.values.u.colour: unknown field"),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "identifier='kalmanx'", "identifier: not an identifier of ch4.toml"),
    # overrides are validated by the study file's own schema when the sweep file is read
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "imc={measurement='mean'}", r"axes.noise.values.u.imc: measurement: "),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "imc={warmup=-1.0}", r"axes.noise.values.u.imc: warmup: "),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "identifier_options={pem={n_states=0}}",
     r"identifier_options.pem \(on identifiers.pem\): n_states: "),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "identifier_options={pem={windw=10}}", r"identifier_options.pem .*windw"),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "identifier_options={arx={window=10}}", r"identifier_options.arx: no identifier of ch4.toml"),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "simulation={noise_distribution='cauchy'}", r"axes.noise.values.u.simulation: "
                                                 r"noise_distribution: "),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "simulation={dt=0.1}", r"simulation: unknown key\(s\) \['dt'\]"),
    ("[axes.noise]\ndescription='n'\nprimary='u'\n[axes.noise.values.u]\nprinciple='u'\n"
     "seeds=1", r"axes.noise.values.u.seeds: "),
])
def test_bad_sweep_files_fail_with_one_line_naming_the_field(tmp_path, extra, message):
    with pytest.raises(sw.SweepFileError, match=message) as info:
        sw.load_sweep(_tiny_file(tmp_path, extra=extra))
    assert "\n" not in str(info.value) and "sweep.toml" in str(info.value)


#: A noise axis varied only in combinations (for the combination tests).
NOISE_AXIS_NOT_ALONE = ('[axes.noise]\ndescription="n"\nprimary="uniform"\nvary_alone=false\n'
                        '[axes.noise.values.uniform]\nprinciple="u"\n'
                        '[axes.noise.values.gaussian]\nprinciple="g"\n'
                        'simulation={noise_distribution="gaussian"}')


@pytest.mark.parametrize("combo, message", [
    ('[{ filter_time_constant = "0.5" }]', r"combinations\[0\] must combine at least 2"),
    ('[{ filter_time_constant = "0.5", colour = "red" }]', r"axis 'colour' is not one of"),
    ('[{ filter_time_constant = "0.7", structure = "pem" }]', r"'0.7' is not a value of axis"),
])
def test_bad_combinations_are_named(tmp_path, combo, message):
    with pytest.raises(sw.SweepFileError, match=message) as info:
        sw.load_sweep(_tiny_file(tmp_path, sweep_extra=f"combinations = {combo}"))
    assert "\n" not in str(info.value)


def test_a_combination_merges_its_axis_values(tmp_path):
    sweep = sw.load_sweep(_tiny_file(
        tmp_path, extra=NOISE_AXIS_NOT_ALONE,
        sweep_extra='combinations = [{ filter_time_constant = "0.5", noise = "gaussian" }]'))
    inters = {i.name: i for i in sw.plan(sweep, "default", code_hash="x").interpretations}
    assert "noise=gaussian" not in inters                      # not varied alone
    combo = inters["filter_time_constant=0.5; noise=gaussian"]
    assert combo.settings["imc"]["filter_time_constant"] == 0.5
    assert combo.settings["simulation"]["noise_distribution"] == "gaussian"
    assert combo.choices == (("filter_time_constant", "0.5"), ("noise", "gaussian"))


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


def test_a_run_is_the_direct_library_computation_grey_box_included(tiny):
    """run_one of an IMC equals build_imc + run_case on the study file with the run's
    overrides (sample measurement, grey-box identifier, early warm-up so that it adapts in
    a short run): the sweep adds nothing of its own. The grey-box redesign reads its own
    identifier's parameters, so it is deployed (a deep-copied prototype would not be)."""
    from lfc.study.build import build_imc
    from lfc.study.runs import response_metrics, run_case

    sweep = tiny.sweep
    study, system = sweep["study"], sw._load(sweep["study_file"], sweep["system_file"])[1]
    base = next(r for r in tiny.runs.values() if r["role"] == "imc" and r["case"] == "pem_I")
    overrides = {**base["imc"], "model_input": "control", "measurement": "sample",
                 "warmup": 2.0}
    grey = {**base, "t_end": 4.0, "identifier": "grey_box", "imc": overrides,
            "identifier_spec": {**study.identifier("grey_box").model_dump(), "max_nfev": 3,
                                "max_nfev_update": 1}}
    rows = dict(((m, a), v) for m, a, v in sw.run_one(grey))
    assert rows["redesigns", 0] >= 1 and rows["updates", 0] >= 1
    table = study.identifier("grey_box").model_copy(update={"max_nfev": 3, "max_nfev_update": 1})
    direct_study = study.model_copy(update={"identifiers": {**study.identifiers,
                                                            "grey_box": table}})
    imc = build_imc(direct_study, system, "mpc_pem", "grey_box", scenario="adaptive", seed=0,
                    **overrides)
    trace = run_case(direct_study, system, "pem_I", imc, seed=0, t_end=4.0)
    for metric, values in response_metrics(trace, study.case("pem_I").step).items():
        for area, value in enumerate(values, start=1):
            assert rows[metric, area] == value or (np.isnan(value) and np.isnan(rows[metric, area]))
    assert rows["redesigns", 0] == imc.adaptation_counts()["redesign_deployed"]


@pytest.mark.parametrize("name, value, words", [
    ("mode", "partial", "mode: "), ("n_workers", -1, "n_workers: must be >= 0"),
    ("force", 1, "force: "), ("sweep_fil", "x.toml", "'sweep_fil': unknown parameter")])
def test_verdicts_notebook_parameters_name_the_bad_one(name, value, words):
    from lfc.study.config import NotebookParameterError, notebook_parameters

    good = {"output_dir": "o", "sweep_file": "s.toml", "published_dir": "p"}
    assert notebook_parameters(good, "ch4_verdicts").mode == "default"
    with pytest.raises(NotebookParameterError) as info:
        notebook_parameters({**good, name: value}, "ch4_verdicts")
    assert str(info.value).startswith("ch4_verdicts") and words in str(info.value)
    assert "\n" not in str(info.value)


def test_a_grey_box_without_the_control_input_fails_when_planned(tmp_path):
    extra = ("[axes.model]\ndescription='m'\nprimary='ls'\n[axes.model.values.ls]\n"
             "principle='ls'\n[axes.model.values.grey]\nprinciple='grey, wrong input'\n"
             "identifier='grey_box'\nimc={model_input='net_power'}")
    sweep = sw.load_sweep(_tiny_file(tmp_path, extra=extra, fast_axes='["model"]'))
    with pytest.raises(sw.SweepFileError, match=r"interpretation 'model=grey' of group 'pem': "
                                                r"the grey_box identifier 'grey_box' needs "
                                                r"imc.model_input = 'control'"):
        sw.plan(sweep, "fast", code_hash="x")


def test_cache_directory_is_shared_by_make_through_the_environment(tmp_path, monkeypatch):
    from lfc.study.sweep import CACHE_ENV, cache_directory
    monkeypatch.delenv(CACHE_ENV, raising=False)
    out = tmp_path / ".tmp" / "ch4_verdicts"
    assert cache_directory("", out) == tmp_path / ".tmp" / "sweep"      # private, e.g. tests
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "sweep"))
    assert cache_directory("", out) == tmp_path / "sweep"                # make paper / make sweep
    assert cache_directory(str(tmp_path / "mine"), out) == tmp_path / "mine"


def test_a_combination_that_reduces_to_an_axis_not_varied_alone_still_runs(tmp_path):
    """With the group's primary already at one of the combined values, the combination is
    the one-axis reading of the other, which runs once even if that axis is not varied
    alone."""
    sweep = sw.load_sweep(_tiny_file(
        tmp_path, extra=NOISE_AXIS_NOT_ALONE,
        sweep_extra='combinations = [{ filter_time_constant = "0", noise = "gaussian" }, '
                    '{ structure = "pem", noise = "gaussian" }]'))
    names = [i.name for i in sw.plan(sweep, "default", code_hash="x").interpretations]
    assert names.count("noise=gaussian") == 1
