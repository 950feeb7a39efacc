"""Fuzzing the light skops reader (surrogate.persist.read_skops_light), kept because it is the only
way to meet the surrogate start-up target (docs/performance.md, "Hand copies of library code").

A seeded mutation loop over valid model files (a small WearSurrogate and a small gear surrogate,
saved by save_model / save_estimator): random byte flips of the file, truncations, byte flips
and truncations of one member re-packed with a valid CRC (so that they reach the JSON / npy
parsers rather than zipfile's CRC check), JSON-level edits of schema.json, and member swaps /
drops. Every input must end in InputError or in a correct model, never in another exception, in
bounded time and memory. "Correct": what skops' own reader (with its audit) builds from the same
bytes, attribute by attribute, and a query on it either answers or raises InputError.
"""
from __future__ import annotations

import io
import json
import time
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import pytest

from lifepredict.errors import InputError

#: per-input bounds: the small files read in ~5 ms; memory is the reader's tracemalloc peak
MAX_SECONDS = 5.0
MAX_PEAK_BYTES = 64 * 2**20
N_MUTANTS = 120   # per kind and file


def _small_gp(d, n=12, seed=0):
    from surrogate.gp import fit_gp

    rng = np.random.default_rng(seed)
    Z = rng.uniform(-1, 1, size=(n, d))
    return fit_gp(Z, np.sin(Z).sum(axis=1), n_restarts_optimizer=0)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """(kind, path) of two small valid files with every node kind the shipped files use."""
    from lifepredict.gears.surrogate_life import shipped_model
    from surrogate.build import DEFAULT_MODEL
    from surrogate.persist import read_skops_light, save_estimator, save_model

    tmp = tmp_path_factory.mktemp("fuzz")
    wear = read_skops_light(DEFAULT_MODEL)
    wear.gp_ = _small_gp(wear.gp_.X_train.shape[1])
    wear.provenance_ = {"versions": wear.provenance_.get("versions"), "note": "fuzz"}
    gear = shipped_model()
    import copy

    gear = copy.copy(gear)
    gear.gp_ = _small_gp(gear.gp_.X_train.shape[1], seed=1)
    gear.provenance_ = {"versions": gear.provenance_.get("versions"), "note": "fuzz"}
    out = [("wear", save_model(wear, tmp / "wear.skops")), ("gear", save_estimator(gear, tmp / "gear.skops"))]
    # fixed zip timestamps; the member names (object ids, as skops writes them) still differ between
    # runs, so a seeded flip lands on other fields in another run: the size fields, where CI found a
    # 2**29-byte read, are covered exhaustively below, whatever the layout
    for _, p in out:
        p.write_bytes(_pack(_members(p)))
    return out


def _loader(kind):
    from surrogate.gear_model import GearWearSurrogate
    from surrogate.persist import load_estimator, load_model

    return load_model if kind == "wear" else (lambda p: load_estimator(p, GearWearSurrogate))


def _skops_reference(kind, p):
    """skops' own reader on the same bytes (its audit with the same allow-list), or InputError."""
    from surrogate.gear_model import GearWearSurrogate
    from surrogate.persist import _load_with_skops, estimator_types

    return _load_with_skops(p, None if kind == "wear" else estimator_types(GearWearSurrogate))


def _query(kind, model):
    """A query's answer, which must be finite numbers (a NaN is a wrong answer, not a refusal)."""
    if kind == "wear":
        r = model.query(load_n=0.2, radius_mm=0.794, ec_mpa=161290.0, kd=13.5e-9, friction=0.0, cycles=[10.0, 1e3],
                        sliding_per_cycle_mm=18.85, velocity_mm_s=400.0, allow_extrapolation=True)
        out = [r.wear_depth_mm, r.wear_depth_lo_mm, r.wear_depth_hi_mm]
    else:
        groups = {"load_group": 1e-3, "z1": 20.0, "ratio": 2.0, "x1": 0.0, "x2": 0.0, "freq_ratio": 1.0, "nu": 0.3,
                  "internal": False, "wear_group": 0.01}
        desc = {"r0": 1.0, "edge_lo": 0.5, "edge_hi": 0.5, "peak_at": 0.5, "contact_ratio": 1.5,
                "elastic_at_peak": 1.2, "elastic_peak": 1.5}
        r = model.stage_life_tau(groups, (desc, desc))
        out = [r["mean"], r["lo"], r["hi"], r["other_flank_mean"]]
    flat = np.concatenate([np.ravel(np.asarray(x, dtype=float)) for x in out])
    assert np.isfinite(flat).all(), "a loaded model answered with non-finite numbers"


def _members(p):
    with zipfile.ZipFile(p) as zf:
        return [(i.filename, zf.read(i.filename)) for i in zf.infolist()]


def _pack(members) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in members:
            zf.writestr(zipfile.ZipInfo(name, date_time=(2026, 1, 1, 0, 0, 0)), data, zipfile.ZIP_DEFLATED)
    return buf.getvalue()


def _flip(rng, data: bytes, n_max=8) -> bytes:
    b = bytearray(data)
    for _ in range(int(rng.integers(1, n_max + 1))):
        b[int(rng.integers(len(b)))] ^= 1 << int(rng.integers(8))
    return bytes(b)


def _json_edit(rng, schema: dict) -> dict:
    """One structural edit of the schema tree: a node's loader, class, module, id, content or
    file replaced by another node's value, a random scalar, or deleted."""
    nodes = []

    def walk(x):
        if isinstance(x, dict):
            nodes.append(x)
            for v in x.values():
                walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)

    schema = json.loads(json.dumps(schema))
    walk(schema)
    node = nodes[int(rng.integers(len(nodes)))]
    keys = list(node)
    if not keys:
        return schema
    key = keys[int(rng.integers(len(keys)))]
    choice = int(rng.integers(5))
    if choice == 0:
        del node[key]
    elif choice == 1:
        other = nodes[int(rng.integers(len(nodes)))]
        node[key] = other.get(key, other.get(next(iter(other), ""), None))
    elif choice == 2:
        node[key] = [None, 0, -1, 2**63, 1e308, "", "x", [], {}, True, "ListNode", "../x.npy"][int(rng.integers(12))]
    elif choice == 3:
        node[key] = nodes[int(rng.integers(len(nodes)))]      # a node (a subtree) in the wrong place
    else:
        node[str(key) + "_"] = node.pop(key)
    return schema


def _mutants(kind, p, rng):
    raw = p.read_bytes()
    members = _members(p)
    names = [n for n, _ in members]
    schema = json.loads(dict(members)["schema.json"])
    for _ in range(N_MUTANTS):
        yield "flip", _flip(rng, raw)
        yield "truncate", raw[:int(rng.integers(len(raw)))]
        i = int(rng.integers(len(members)))
        name, data = members[i]
        if rng.random() < 0.5:
            data = _flip(rng, data)
        else:
            data = data[:int(rng.integers(len(data) + 1))]
        yield "member", _pack(members[:i] + [(name, data)] + members[i + 1:])
        try:
            text = json.dumps(_json_edit(rng, schema)).encode()
        except ValueError:   # the edit put a node inside itself: JSON cannot say that
            text = None
        if text is not None:
            yield "schema", _pack([(n, text if n == "schema.json" else d) for n, d in members])
        a, b = rng.choice(len(members), size=2, replace=False)
        swapped = list(members)
        swapped[a], swapped[b] = (names[a], members[b][1]), (names[b], members[a][1])
        yield "swap", _pack(swapped)
        yield "drop", _pack([m for j, m in enumerate(members) if j != a])


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["wear", "gear"])
def test_every_mutant_ends_in_input_error_or_the_model_skops_builds(files, kind, tmp_path):
    _fuzz(files, kind, tmp_path, query=False)


@pytest.mark.parametrize("kind", ["wear", "gear"])
def test_every_loaded_mutant_answers_a_query_or_refuses_it(files, kind, tmp_path):
    """A schema edit that renames a key of ``envelope_`` / ``design_space_`` (or changes another model
    attribute) loads in both skops readers; the estimator's ``_validate_loaded`` (surrogate.loaded,
    called by surrogate.persist after either reader) refuses it at load, so no query raises KeyError."""
    _fuzz(files, kind, tmp_path, query=True)


@pytest.mark.parametrize("kind", ["wear", "gear"])
def test_a_renamed_envelope_key_is_refused_at_load(files, kind, tmp_path):
    """The case the fuzz loop found: one key of the envelope renamed in schema.json."""
    members = _members(dict(files)[kind])
    schema = json.loads(dict(members)["schema.json"])
    attr = "envelope_" if kind == "wear" else "design_space_"
    node = schema["content"]["content"][attr]["content"]
    key = next(iter(node))
    node[key + "_"] = node.pop(key)
    p = tmp_path / "renamed.skops"
    p.write_bytes(_pack([(n, json.dumps(schema).encode() if n == "schema.json" else d) for n, d in members]))
    with pytest.raises(InputError, match="damaged"):
        _loader(kind)(p)


def _fuzz(files, kind, tmp_path, query):
    from test_startup import _same as same

    p0 = dict(files)[kind]
    load = _loader(kind)
    _query(kind, load(p0))          # the valid file loads and answers
    rng = np.random.default_rng(20261223 + (kind == "gear"))
    tally: dict = {}
    for i, (how, data) in enumerate(_mutants(kind, p0, rng)):
        p = tmp_path / f"m{i}.skops"
        p.write_bytes(data)
        tracemalloc.start()
        t0 = time.perf_counter()
        try:
            model = load(p)
        except InputError:
            model = None
        except Exception as exc:  # noqa: BLE001 - the point of the test
            raise AssertionError(f"{how} mutant {i}: {type(exc).__name__}: {exc}") from exc
        finally:
            seconds = time.perf_counter() - t0
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
        assert seconds <= MAX_SECONDS, (how, i, seconds)
        assert peak <= MAX_PEAK_BYTES, (how, i, peak)
        tally[(how, model is None)] = tally.get((how, model is None), 0) + 1
        if model is None:
            continue
        # accepted: exactly what skops' own reader builds from these bytes ...
        try:
            ref = _skops_reference(kind, p)
        except InputError as exc:
            raise AssertionError(f"{how} mutant {i}: the light reader accepted what skops refuses: {exc}") from None
        assert same(model, ref) == [], (how, i)
        # ... and usable: a query answers or refuses in one InputError
        if not query:
            p.unlink()
            continue
        try:
            _query(kind, model)
        except InputError:
            pass
        except Exception as exc:  # noqa: BLE001
            raise AssertionError(f"{how} mutant {i} loaded, then its query raised {type(exc).__name__}: {exc}") from exc
        p.unlink()
    refused = sum(v for (h, r), v in tally.items() if r)
    assert refused >= 0.5 * sum(tally.values()), tally   # the mutations do reach the checks


def test_the_shipped_gear_model_saved_under_the_old_class_path_loads_in_both_readers():
    """The gear surrogate shipped until 2026-12-24 (kept as tests/data/gear_surrogate_narrow.skops) names its
    class by the path before the move into surrogate/ (lifepredict.gears.surrogate_model.GearWearSurrogate,
    GearWearSurrogate.PERSIST_ALIASES): the light reader and skops' own reader both build the moved class
    from it."""
    from surrogate.gear_model import GearWearSurrogate
    from surrogate.persist import _load_with_skops, estimator_types, load_estimator

    p = Path(__file__).parent / "data" / "gear_surrogate_narrow.skops"
    with zipfile.ZipFile(p) as zf:
        assert json.loads(zf.read("schema.json"))["__module__"] == "lifepredict.gears.surrogate_model"
    light = load_estimator(p, GearWearSurrogate)
    ref = _load_with_skops(p, estimator_types(GearWearSurrogate))
    assert type(light) is type(ref) is GearWearSurrogate
    assert GearWearSurrogate.__module__ == "surrogate.gear_model"
    _query("gear", light)


@pytest.mark.parametrize("kind", ["wear", "gear"])
def test_every_flipped_size_bit_of_the_zip_directory_is_bounded(files, kind, tmp_path):
    """The case CI found (a run whose zip timestamps put one random flip there): a bit flipped in a
    central-directory size field. A compressed size of 2**29 made zipfile ask for 2**29 bytes in one
    read (566 MB traced) before noticing the file is 7 kB. Every bit of both size fields of every
    member, exhaustively: each load ends in InputError or a model, within the fuzz loop's bounds."""
    raw = dict(files)[kind].read_bytes()
    load = _loader(kind)
    starts = [i for i in range(len(raw)) if raw.startswith(b"PK\x01\x02", i)]
    assert len(starts) == len(_members(dict(files)[kind]))
    n = 0
    for start in starts:
        for field in (20, 24):                  # compressed size, uncompressed size (APPNOTE 4.3.12)
            for bit in range(32):
                b = bytearray(raw)
                b[start + field + bit // 8] ^= 1 << (bit % 8)
                p = tmp_path / "m.skops"
                p.write_bytes(bytes(b))
                tracemalloc.start()
                try:
                    load(p)
                except InputError:
                    pass
                finally:
                    peak = tracemalloc.get_traced_memory()[1]
                    tracemalloc.stop()
                assert peak <= MAX_PEAK_BYTES, (start, field, bit, peak)
                n += 1
    assert n == 64 * len(starts)
