"""Property-based tests (hypothesis): every input either gives a clear one-line error or a
finite result, nothing is written on failure, and nothing hangs.

Generated: system and machine TOML files (valid values, out-of-range and non-finite numbers,
wrong types, unknown keys, mutated text, garbage bytes), API arguments of the model, the
controllers, the constraints, the disturbances and the metrics, and data arrays.

"Clear" means: the documented exception type (:class:`ParameterFileError` for files,
:class:`InvalidParameterError` — a ValueError and a TypeError — for arguments), a message on
one line that names the file (and a field) or the parameter and its owner.

Budget: derandomised, small sizes, a per-example deadline; the module runs in about 30 s.
"""

import json
import math
import os
import re
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import lfc
from lfc._validation import InvalidParameterError, ParameterFileError
from lfc.analysis import metrics, stats
from lfc.control import PI, MPC, Constraints, LaguerreMPC
from lfc.model import Area, PowerSystem, load_system, zoh
from lfc.model.machine import _MACHINE_CONSTRAINTS, load_machine
from lfc.model.system import PARAMETER_RANGES
from lfc.sim import Trace
from lfc.sim import disturbance as ld
from toml_text import toml_value

ROOT = Path(__file__).resolve().parents[1]
SYSTEM_TEXT = (ROOT / "data" / "systems" / "three_area.toml").read_text()
MACHINE_TEXT = (ROOT / "data" / "machines" / "typical_machine.toml").read_text()

FAST = settings(max_examples=60, deadline=2000, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(FAST, max_examples=25)

# ------------------------------------------------------------------ value strategies
FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
NICE = st.floats(1e-3, 10.0)                                      # plausible magnitudes
BAD_SCALARS = st.one_of(
    st.sampled_from([0.0, -1.0, math.nan, math.inf, -math.inf, 1e300, 1e-300, -0.0]),
    st.integers(-10**400, 10**400),
    st.booleans(),
    st.text(max_size=6),
    st.just(None),
    st.lists(st.floats(-2, 2), max_size=3),
)
ANY_SCALAR = st.one_of(NICE, FINITE, BAD_SCALARS)


def rarely(draw, one_in: int) -> bool:
    """True about once in ``one_in`` draws (hypothesis favours small integers, so the rare
    case is a value in the middle of the range, not 0)."""
    return draw(st.integers(0, one_in - 1)) == one_in // 2


def one_of_good_or(good, bad=ANY_SCALAR, p_good=0.9):
    """``good`` with probability ``p_good``, else anything (so both outcomes are exercised)."""
    return st.integers(0, 999).flatmap(lambda k: good if k < 1000 * p_good else bad)


def _parameter_error(exc: Exception, owner: str) -> None:
    event("refused")
    assert isinstance(exc, InvalidParameterError), repr(exc)
    message = str(exc)
    assert "\n" not in message, message
    assert re.match(r"^The '\w+' parameter of " + re.escape(owner) + r"\b", message), message


# ------------------------------------------------------------------ TOML writing
_toml_value = toml_value


def _toml(top: dict, tables: dict, arrays: dict) -> str:
    lines = [f"{k} = {_toml_value(v)}" for k, v in top.items()]
    for name, table in tables.items():
        lines.append(f"[{name}]")
        lines += [f"{k} = {_toml_value(v)}" for k, v in table.items()]
    for name, rows in arrays.items():
        for row in rows:
            lines.append(f"[[{name}]]")
            lines += [f"{k} = {_toml_value(v)}" for k, v in row.items()]
    return "\n".join(lines) + "\n"


AREA_KEYS = ["damping", "inertia_2h", "droop", "governor_time_constant",
             "turbine_time_constant", "bias"]


@st.composite
def system_files(draw):
    n = draw(st.integers(1, 3))
    areas = []
    for i in range(n):
        area = {"name": draw(one_of_good_or(st.just(f"a{i}"), st.sampled_from(["a0", "", 3])))}
        for key in AREA_KEYS:
            if rarely(draw, 80):
                continue                                         # a missing field
            area[key] = draw(one_of_good_or(NICE, p_good=0.98))
        if rarely(draw, 40):
            area[draw(st.sampled_from(["colour", "Droop", "R"]))] = 1.0   # unknown key
        areas.append(area)
    size = draw(st.integers(0, 4)) if rarely(draw, 10) else n
    ties = [[0.0] * size for _ in range(size)]
    for i in range(size):
        for j in range(i + 1, size):
            ties[i][j] = ties[j][i] = draw(st.floats(0, 1))
    if size and rarely(draw, 5):
        i, j = draw(st.integers(0, size - 1)), draw(st.integers(0, size - 1))
        ties[i][j] = draw(ANY_SCALAR)                            # a bad or asymmetric entry
    top = {"name": draw(one_of_good_or(st.just("sys"), st.sampled_from([1, True, ""])))}
    for key, good in (("nominal_frequency", st.sampled_from([50.0, 60])),
                      ("tie_line_scale", st.sampled_from(["2pi", 6.283, 1.0])),
                      ("ace_bias", st.sampled_from(["published", "natural"]))):
        if draw(st.booleans()):
            top[key] = draw(one_of_good_or(good, p_good=0.95))
    if rarely(draw, 15):
        top[draw(st.sampled_from(["areas", "foo", "tie_coefficients"]))] = 1
    return _toml(top, {"tie_lines": {"coefficients": ties}}, {"area": areas})


def _mutate(text: str, data) -> bytes:
    """The valid file with a random edit: inserted text or bytes, or a cut."""
    raw = text.encode()
    pos = data.draw(st.integers(0, len(raw)))
    kind = data.draw(st.sampled_from(["insert-text", "insert-bytes", "cut"]))
    if kind == "insert-text":
        return raw[:pos] + data.draw(st.text(max_size=8)).encode() + raw[pos:]
    if kind == "insert-bytes":
        return raw[:pos] + data.draw(st.binary(max_size=8)) + raw[pos:]
    return raw[:pos] + raw[pos + data.draw(st.integers(1, 40)):]


def _load_or_refuse(loader, raw: bytes):
    """The loaded object, or None after checking the refusal names the file on one line."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "parameters.toml"
        path.write_bytes(raw)
        try:
            loaded = loader(path)
        except ParameterFileError as exc:
            message = str(exc)
            assert message.startswith(f"{path}: "), message
            assert "\n" not in message, message
            event("refused")
            return None
    event("accepted")
    return loaded


def _check_system_file(raw: bytes) -> None:
    system = _load_or_refuse(load_system, raw)
    if system is None:
        return
    A, Bc, Bl, C = system.matrices()
    assert all(np.all(np.isfinite(m)) for m in (A, Bc, Bl, C))
    Ad, Bd = zoh(A, np.hstack([Bc, Bl]), 0.01)                   # the plant's discretisation
    assert np.all(np.isfinite(Ad)) and np.all(np.isfinite(Bd))
    for area in system.areas:
        for key in AREA_KEYS[:-1]:
            assert getattr(area, key) in PARAMETER_RANGES[key]


@FAST
@given(system_files())
def test_generated_system_files(text):
    _check_system_file(text.encode())


@FAST
@given(st.data())
def test_mutated_system_files(data):
    _check_system_file(_mutate(SYSTEM_TEXT, data))


@SLOW
@given(st.binary(max_size=64))
def test_garbage_system_files(raw):
    _check_system_file(raw)


MACHINE_KEYS = [k for k in _MACHINE_CONSTRAINTS if k != "name"]


@st.composite
def machine_files(draw):
    good = {"terminal_voltage": 1.0, "synchronous_reactance": 1.6, "external_reactance": 0.4,
            "rated_apparent_power": 1.0, "rated_power_factor": 0.9, "prime_mover_limit": 0.9,
            "stability_margin": 0.1, "inertia_h": 5.0, "nominal_frequency": 50.0,
            "damping_coefficient": 10.0}
    table = {}
    for key in MACHINE_KEYS:
        if not rarely(draw, 60):
            table[key] = draw(one_of_good_or(st.just(good[key]), p_good=0.95))
    if rarely(draw, 15):
        table["inertia"] = 5.0
    return _toml({}, {"machine": table}, {})


def _check_machine_file(raw: bytes) -> None:
    machine = _load_or_refuse(load_machine, raw)
    if machine is None:
        return
    for key in MACHINE_KEYS:
        assert _MACHINE_CONSTRAINTS[key][0].is_satisfied_by(getattr(machine, key))


@FAST
@given(machine_files())
def test_generated_machine_files(text):
    _check_machine_file(text.encode())


@SLOW
@given(st.data())
def test_mutated_machine_files(data):
    _check_machine_file(_mutate(MACHINE_TEXT, data))


# ------------------------------------------------------------------ API arguments
AREA_GOOD = {"damping": st.floats(0, 0.05), "inertia_2h": st.floats(0.05, 0.5),
             "droop": st.floats(1.0, 5.0), "governor_time_constant": st.floats(0.03, 0.2),
             "turbine_time_constant": st.floats(0.1, 0.8), "bias": st.floats(0.1, 1.0)}


@FAST
@given(st.fixed_dictionaries({k: one_of_good_or(v, p_good=0.92) for k, v in AREA_GOOD.items()}))
def test_area_arguments(kwargs):
    try:
        area = Area(**kwargs)
    except ValueError as exc:
        _parameter_error(exc, "Area")
        return
    event("accepted")
    for key in AREA_KEYS[:-1]:
        assert isinstance(getattr(area, key), float)
        assert getattr(area, key) in PARAMETER_RANGES[key]
    assert math.isfinite(area.natural_bias)


TIES = hnp.arrays(float, st.sampled_from([(3, 3), (2, 2), (3, 3), (2, 3), (3,)]),
                  elements=one_of_good_or(st.floats(0, 1),
                                          st.sampled_from([math.nan, -0.1, 1e9]), 0.97))


@FAST
@given(one_of_good_or(TIES, st.one_of(st.lists(st.lists(ANY_SCALAR, max_size=3), max_size=3),
                                      BAD_SCALARS), 0.8),
       one_of_good_or(st.sampled_from(["published", "natural"])),
       one_of_good_or(st.floats(0.5, 10.0)), st.integers(2, 3))
def test_power_system_arguments(ties, ace_bias, scale, n):
    areas = [Area(0.01, 0.2, 3.0, 0.08, 0.4, bias=0.35, name=f"a{i}") for i in range(n)]
    if isinstance(ties, np.ndarray) and ties.ndim == 2 and ties.shape[0] == ties.shape[1]:
        ties = (ties + ties.T) / 2                    # mostly symmetric: reach the physics
        np.fill_diagonal(ties, 0.0)
    try:
        system = PowerSystem(areas, ties, ace_bias=ace_bias, tie_line_scale=scale)
    except ValueError as exc:
        _parameter_error(exc, "PowerSystem")
        return
    event("accepted")
    assert all(np.all(np.isfinite(m)) for m in system.matrices())
    steady = system.steady_state(np.full(n, 0.1))
    assert all(np.all(np.isfinite(v)) for v in steady.values())


GAIN = one_of_good_or(st.one_of(st.floats(-1, 1),
                                hnp.arrays(float, st.sampled_from([(3,), (3,), (2,), (3, 1)]),
                                           elements=st.floats(-1, 1))), p_good=0.85)


@FAST
@given(GAIN, GAIN, one_of_good_or(st.sampled_from([0.01, 0.1])))
def test_pi_arguments(ki, kp, ts):
    system = _three()
    try:
        pi = PI(system, integral_gain=ki, proportional_gain=kp, sample_time=ts)
    except ValueError as exc:
        _parameter_error(exc, "PI")
        return
    event("accepted")
    assert pi.integral_gain.shape == pi.proportional_gain.shape == (3,)
    assert np.all(np.isfinite(pi.integral_gain)) and np.all(np.isfinite(pi.proportional_gain))


_SYSTEM = []


def _three():
    if not _SYSTEM:
        _SYSTEM.append(lfc.load_system(ROOT / "data" / "systems" / "three_area.toml"))
    return _SYSTEM[0]


HORIZON = one_of_good_or(st.integers(1, 12), st.sampled_from([0, -1, 10**6, 2.5, "3", True]))
WEIGHT = one_of_good_or(st.floats(0.01, 10.0))
CONSTRAINT_VALUE = one_of_good_or(st.one_of(st.none(), st.floats(-1, 1)), p_good=0.95)


def _check_controller(make, owner):
    try:
        ctrl = make()
    except ValueError as exc:
        _parameter_error(exc, owner)
        return
    event("accepted")
    assert all(np.all(np.isfinite(k)) for k in ctrl.gains_)
    from lfc.sim.plant import Measurement
    zeros = np.zeros(3)
    u = ctrl.step(0.0, Measurement(zeros, zeros, np.full(3, 0.01), zeros, zeros, zeros))
    assert np.all(np.isfinite(u))


@SLOW
@given(HORIZON, HORIZON, WEIGHT, WEIGHT, one_of_good_or(st.booleans()),
       one_of_good_or(st.sampled_from(["velocity", "input"])))
def test_mpc_arguments(np_, nc, q, r, decentralised, augmentation):
    _check_controller(lambda: MPC(_three(), sample_time=0.1, prediction_horizon=np_,
                                  control_horizon=nc, output_weight=q, rate_weight=r,
                                  decentralised=decentralised, augmentation=augmentation), "MPC")


@SLOW
@given(one_of_good_or(st.floats(0, 0.99)), HORIZON, HORIZON, WEIGHT)
def test_laguerre_arguments(a, n, np_, r):
    _check_controller(lambda: LaguerreMPC(_three(), sample_time=0.1, a=a, N=n,
                                          prediction_horizon=np_, rate_weight=r),
                      "LaguerreMPC")


@FAST
@given(st.fixed_dictionaries({k: CONSTRAINT_VALUE for k in
                              ("du_min", "du_max", "u_min", "u_max", "y_min", "y_max")}),
       one_of_good_or(st.floats(1.0, 1e3)), HORIZON)
def test_constraints_arguments(bounds, slack, horizon):
    try:
        c = Constraints(**bounds, slack_weight=slack, input_horizon=horizon)
    except ValueError as exc:
        _parameter_error(exc, "Constraints")
        return
    event("accepted")
    u = c.clip_move(0.3, 0.0)                          # the fallback move stays feasible
    assert math.isfinite(u)
    assert (c.du_min is None or u >= c.du_min - 1e-12) and (c.du_max is None or u <= c.du_max + 1e-12)


TIMES = hnp.arrays(float, st.integers(0, 20), elements=st.floats(-10, 1e3))


@FAST
@given(st.sampled_from(["step", "sequence", "noise"]), one_of_good_or(st.floats(-5, 5)),
       one_of_good_or(hnp.arrays(float, st.sampled_from([(3,), (2, 3)]),
                                 elements=one_of_good_or(st.floats(0, 1), st.just(math.nan),
                                                         0.97))),
       one_of_good_or(st.floats(1e-3, 100)), one_of_good_or(st.integers(0, 2**32)), TIMES)
def test_disturbance_arguments(kind, t0, values, period, seed, t):
    owner = {"step": "step", "sequence": "sequence", "noise": "noise"}[kind]
    try:
        if kind == "step":
            d = ld.step(values, t0=t0)
        elif kind == "sequence":
            d = ld.sequence(values, period=period, t0=t0)
        else:
            d = ld.noise(values, seed=seed, n_areas=3, hold_time=period, t0=t0)
    except ValueError as exc:
        _parameter_error(exc, owner)
        return
    try:
        out = d.sample(t)
    except ValueError as exc:
        _parameter_error(exc, f"{owner}.sample")
        return
    event("accepted")
    assert out.shape == (len(t), d.n_areas) and np.all(np.isfinite(out))


SIGNAL = hnp.arrays(float, st.sampled_from([(0,), (1,), (12,), (12, 2), (5, 0), (2, 2, 2)]),
                    elements=st.one_of(st.floats(-1e3, 1e3), st.floats(allow_subnormal=False,
                                                                          width=64)))
METRICS = {
    "peaks": lambda t, y, p: metrics.peaks(t, y, min_fraction=p),
    "peak_deviation": lambda t, y, p: metrics.peak_deviation(t, y, reference=p),
    "rise_time": lambda t, y, p: metrics.rise_time(t, y, low=p, high=0.9),
    "settling_time": lambda t, y, p: metrics.settling_time(t, y, band=p),
    "overshoot": lambda t, y, p: metrics.overshoot(t, y),
    "peak_time": lambda t, y, p: metrics.peak_time(t, y),
    "iae": lambda t, y, p: metrics.iae(t, y),
    "ise": lambda t, y, p: metrics.ise(t, y),
    "itae": lambda t, y, p: metrics.itae(t, y, t0=p),
    "standard_deviation": lambda t, y, p: metrics.standard_deviation(y),
    "process_capability": lambda t, y, p: metrics.process_capability(y, 0.5, p),
}


def _values(out):
    items = out if isinstance(out, list) else [out]
    return [v for o in items for v in ((o.first, o.second, o.t_first, o.t_second)
                                       if isinstance(o, metrics.Peaks) else np.ravel(o))]


@FAST
@given(st.sampled_from(sorted(METRICS)), SIGNAL, st.one_of(st.floats(0, 0.5), BAD_SCALARS))
def test_metric_arguments(name, y, parameter):
    t = np.linspace(0.0, 1.0, len(y)) if y.ndim else np.zeros(0)
    try:
        out = METRICS[name](t, y, parameter)
    except ValueError as exc:
        _parameter_error(exc, name)
        return
    event("accepted")
    values = np.asarray(_values(out), dtype=float)
    if name == "settling_time":
        assert not np.any(np.isnan(values))           # inf: documented "never settles"
    else:
        assert np.all(np.isfinite(values)), (name, out)


@FAST
@given(one_of_good_or(hnp.arrays(float, st.integers(0, 8), elements=st.floats(width=64))),
       one_of_good_or(st.floats(0.5, 0.99)))
def test_stats_arguments(values, level):
    try:
        interval = stats.mean_interval(values, level=level)
    except ValueError as exc:
        _parameter_error(exc, "mean_interval")
        return
    event("accepted")
    assert np.isfinite([interval.low, interval.high]).all()
    assert interval.low <= interval.mean <= interval.high


# ------------------------------------------------------------------ nothing written on failure
@settings(SLOW, deadline=10_000)        # the first write starts rerun (about 2 s)
@given(st.sampled_from([(5, 2), (5, 1), (4, 2), (5,)]), st.booleans(),
       st.one_of(st.just("lfc"), BAD_SCALARS), st.sampled_from(["ok", "missing-dir"]))
def test_to_rerun_writes_all_or_nothing(shape, nan, application_id, where):
    t = np.arange(5) * 0.1
    signals = [np.zeros(shape) for _ in range(7)]
    if nan:
        signals[0] = np.full(shape, np.nan)
    trace = Trace(t, *signals)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / ("out.rrd" if where == "ok" else "missing/out.rrd")
        try:
            trace.to_rerun(path, application_id=application_id)
        except (TypeError, ValueError, FileNotFoundError) as exc:
            assert "\n" not in str(exc) and "parameter of write_rrd" in str(exc) or \
                "signal of the trace" in str(exc), str(exc)
            assert os.listdir(tmp) == []               # no partial or temporary file
            event("refused")
            return
        event("accepted")
        assert os.listdir(tmp) == ["out.rrd"] and path.stat().st_size > 0
