"""Surrogate training data: LHS design, dimensionless realisation, simulators, cache/resume, provenance."""
import importlib.util
import json
import math

import numpy as np
import pandas as pd
import pytest

from lifepredict.physics import criterion
from lifepredict.errors import InputError
from lifepredict.physics.giwm import pin_wear
from surrogate.dataset import build_dataset, case_hash, load_dataset, table_hash
from surrogate.doe import DesignSpace, PhysicalCase, ReferenceScales, latin_hypercube, load_group, realise, sarkar_kd
from surrogate.simulators import SolverSettings, get_simulator, output_steps, run_fe_wear_processor, run_giwm

SMALL = SolverSettings(n_steps=400, n_outputs=6, output_span=20.0)


def test_lhs_is_seeded_stratified_and_in_range():
    space = DesignSpace()
    a = latin_hypercube(space, 16, seed=3)
    b = latin_hypercube(space, 16, seed=3)
    c = latin_hypercube(space, 16, seed=4)
    pd.testing.assert_frame_equal(a, b)
    assert not np.allclose(a["pi_s"], c["pi_s"])
    # Latin hypercube property: exactly one point in each of the n equal strata per dimension
    # (in the log coordinate for the log-uniform inputs).
    for col, (lo, hi), log in (("pi_s", space.pi_s, True), ("load_group", space.load_group, True),
                               ("friction", space.friction, False)):
        x = np.log(a[col]) if log else a[col]
        u = (x - (np.log(lo) if log else lo)) / ((np.log(hi) - np.log(lo)) if log else (hi - lo))
        assert sorted(np.floor(u * 16).astype(int)) == list(range(16)), col
    assert set(a["geometry"]) == {"sphere"} and np.all(a["kd_ratio"] == 0.0)


def test_realised_cases_have_the_designed_dimensionless_groups():
    design = latin_hypercube(DesignSpace(), 8, seed=0)
    scales = ReferenceScales()
    for (_, row), case in zip(design.iterrows(), realise(design, scales)):
        kd_eff = float(sarkar_kd(case.kd, case.friction))
        # Independent reference: criterion.pi_s (theory §4) with the Sarkar coefficient (eq. 2.36).
        ps = criterion.pi_s(case.load_n, case.radius_mm, case.ec_mpa, kd_eff, case.run_distance_mm)
        assert ps == pytest.approx(row["pi_s"], rel=1e-12)
        assert load_group(case.load_n, case.radius_mm, case.ec_mpa) == pytest.approx(row["load_group"], rel=1e-12)
        assert kd_eff / case.kd == pytest.approx(math.sqrt(1 + 3 * row["friction"] ** 2), rel=1e-12)


def test_giwm_simulator_samples_the_giwm_at_its_output_distances():
    case = realise(latin_hypercube(DesignSpace(), 1, seed=5), ReferenceScales())[0]
    rows = run_giwm(case, SMALL)
    assert len(rows) == len(output_steps(SMALL)) == 6
    assert rows["distance_mm"].iloc[-1] == pytest.approx(case.run_distance_mm, rel=1e-12)
    assert rows["distance_mm"].iloc[0] == pytest.approx(case.run_distance_mm / SMALL.output_span, rel=1e-12)
    kd_eff = float(sarkar_kd(case.kd, case.friction))
    for _, r in rows.iterrows():
        # Reference: a separate GIWM run that ends exactly at this distance (one step).
        ref = pin_wear(case.load_n, case.radius_mm, case.ec_mpa, kd_eff, r["distance_mm"],
                       step_mm=r["distance_mm"]).final()
        assert r["wear_depth_mm"] == pytest.approx(ref["wear_depth_mm"], rel=1e-9)  # interpolant accuracy ~1e-12
        assert r["mean_pressure_mpa"] == pytest.approx(ref["mean_pressure_mpa"], rel=1e-9)
    assert np.allclose(rows["cycles"] * case.sliding_per_cycle_mm, rows["distance_mm"], rtol=1e-14)


def test_giwm_refuses_what_it_cannot_model_and_unknown_simulators_are_refused():
    case = realise(latin_hypercube(DesignSpace(), 1, seed=5), ReferenceScales())[0]
    assert get_simulator("fe") is run_fe_wear_processor
    with pytest.raises(InputError, match="unknown simulator"):
        get_simulator("magic")
    cyl = PhysicalCase(**{**case.to_dict(), "geometry": "cylinder"})
    with pytest.raises(InputError, match="sphere"):
        run_giwm(cyl, SMALL)
    with pytest.raises(InputError, match="sphere"):
        run_fe_wear_processor(cyl, SMALL)
    soft_disc = PhysicalCase(**{**case.to_dict(), "kd_ratio": 0.5})
    with pytest.raises(InputError, match="kD ratio"):
        run_giwm(soft_disc, SMALL)


def _fe_case(lam, ps_end, friction=0.0):
    design = pd.DataFrame({"pi_s": [ps_end], "load_group": [lam], "friction": [friction], "geometry": ["sphere"],
                           "kd_ratio": [0.0]})
    return realise(design, ReferenceScales())[0]


FE_FAST = SolverSettings(fe_mesh_size=0.1, fe_tolerance=0.03)


def test_fe_simulator_follows_hertz_when_elastic_and_the_giwm_when_wear_dominates():
    """Two independent references for the FE training data, at the two ends of the design.

    Elastic end (lambda 1e-7, Pi_s >= 0.03, zeta ~ 500): the wear is tiny next to the elastic
    approach, the contact stays Hertzian, so the central (maximum) wear is kD p_max s with
    p_max = 3 FN / (2 pi a0^2) (eq. 3.2). Tolerance 1.5 %: the fast FE's p_max is 0.2 % off
    Hertz at s = 0 and its wear 0.2-0.6 % off a 4x finer run here (docs/surrogate.md); the wear
    itself has lowered the pressure by < 1 % by the first output.
    Wear-dominated end (lambda 1e-4, Pi_s 1e-3 at the end, zeta 3e-3): theory §6.2, the FE pin wear
    follows the GIWM; FE/GIWM - 1 there is < 0.1 % at a converged FE (the elastic part is
    ~zeta of the depth), and the fast FE is within 1 % of a finer run: tolerance 1.5 %.
    """
    from joblib import Parallel, delayed

    from lifepredict.physics.hertz import sphere_on_flat

    elastic, worn = _fe_case(1e-7, 0.03), _fe_case(1e-4, 1e-3)
    rows, worn_rows = Parallel(n_jobs=2)(delayed(run_fe_wear_processor)(c, FE_FAST) for c in (elastic, worn))
    assert len(rows) == len(set(rows["distance_mm"])) == 11
    assert rows["distance_mm"].iloc[0] == pytest.approx(elastic.run_distance_mm / FE_FAST.output_span, rel=1e-9)
    assert rows["distance_mm"].iloc[-1] == pytest.approx(elastic.run_distance_mm, rel=1e-9)
    hz = sphere_on_flat(elastic.load_n, elastic.radius_mm, elastic.ec_mpa)
    first = rows.iloc[0]
    assert first["wear_depth_mm"] == pytest.approx(elastic.kd * hz.p_max_mpa * first["distance_mm"], rel=0.015)
    assert np.all(np.diff(rows["wear_depth_mm"]) > 0)
    assert np.allclose(rows["cycles"] * elastic.sliding_per_cycle_mm, rows["distance_mm"], rtol=1e-14)

    end = worn_rows.iloc[-1]
    ref = pin_wear(worn.load_n, worn.radius_mm, worn.ec_mpa, worn.kd, end["distance_mm"],
                   step_mm=end["distance_mm"] / 4000).final()
    assert end["wear_depth_mm"] == pytest.approx(ref["wear_depth_mm"], rel=0.015)
    # Archard on the worn cap: the contact radius of the FE agrees with the GIWM's within 3 %
    # (contact edge found to sub-element accuracy; the element is ~1/20 of a at fast settings).
    assert end["contact_radius_mm"] == pytest.approx(ref["contact_radius_mm"], rel=0.03)


def test_fe_simulator_passes_its_inputs_through(monkeypatch):
    """Friction, track radius and FE settings reach fem.wear unchanged, the kD as Sarkar's kD_eff
    (eq. 2.36: the pin's local wear law at friction mu; the disc's is kD ratio x that); which FE
    model answers them, axisymmetric or the 3D frictional one, is fem's choice, and a refusal
    there is raised to the caller. fem.wear is replaced by a recorder: this is wiring only."""
    import fem.wear_scenes

    seen = {}

    def recorder(load_n, radius_mm, pin, disc, kd_pin, kd_disc, friction, distance_mm, n_out=11, **kw):
        seen.update(load_n=load_n, kd_pin=kd_pin, kd_disc=kd_disc, friction=friction, n_out=n_out, E=pin.e_mpa, **kw)
        s = np.linspace(0.0, distance_mm, n_out)
        return pd.DataFrame({"distance_mm": s, "pin_wear_mm": 1e-6 * (s + 1.0), "disc_wear_mm": 0.0,
                             "contact_radius_mm": 0.01, "max_pressure_mpa": 1.0})

    monkeypatch.setattr(fem.wear_scenes, "simulate_pin_wear", recorder)
    case = _fe_case(2e-6, 0.01, friction=0.5)
    case = PhysicalCase(**{**case.to_dict(), "kd_ratio": 0.25})
    rows = run_fe_wear_processor(case, FE_FAST)
    kd_eff = case.kd * math.sqrt(1 + 3 * 0.25)  # sqrt(1 + 3 mu^2) at mu = 0.5
    assert seen["friction"] == 0.5
    assert seen["kd_pin"] == pytest.approx(kd_eff, rel=1e-15)
    assert seen["kd_disc"] == pytest.approx(0.25 * kd_eff, rel=1e-15)
    assert seen["track_radius_mm"] == pytest.approx(case.sliding_per_cycle_mm / (2 * math.pi), rel=1e-15)
    assert seen["mesh_size"] == FE_FAST.fe_mesh_size and seen["tolerance"] == FE_FAST.fe_tolerance
    assert seen["E"] == pytest.approx(2 * (1 - FE_FAST.fe_poisson**2) * case.ec_mpa, rel=1e-15)  # eq. 3.1
    # Pi_s of the table uses Sarkar's kD_eff (eq. 2.36), as the DOE does.
    np.testing.assert_allclose(rows["pi_s"], np.sqrt(case.load_n / (case.ec_mpa**2 * case.radius_mm * case.kd
                                                                     * math.sqrt(1 + 3 * 0.25) * rows["distance_mm"])))

    def refusing(*a, **k):
        raise InputError("friction 0.5: not modelled")

    monkeypatch.setattr(fem.wear_scenes, "simulate_pin_wear", refusing)
    with pytest.raises(InputError, match="not modelled"):
        run_fe_wear_processor(case, FE_FAST)
    with pytest.raises(InputError, match="fe_mesh_size"):
        SolverSettings(fe_mesh_size=0.0)


def test_cache_hash_changes_with_every_input_and_setting():
    case = realise(latin_hypercube(DesignSpace(), 1, seed=5), ReferenceScales())[0]
    base = case_hash(case, "giwm", SMALL)
    assert base == case_hash(case, "giwm", SMALL)
    assert base != case_hash(case, "fe", SMALL)
    assert base != case_hash(case, "giwm", SolverSettings(n_steps=400, n_outputs=6, output_span=20.0,
                                                          pressure="max"))
    assert base != case_hash(case, "giwm", SolverSettings(n_steps=400, n_outputs=6, output_span=20.0,
                                                          fe_tolerance=0.02))
    for field in ("load_n", "kd", "friction", "run_distance_mm"):
        other = PhysicalCase(**{**case.to_dict(), field: getattr(case, field) * (1 + 1e-15) + 1e-300})
        assert case_hash(other, "giwm", SMALL) != base, field


def test_rerun_skips_finished_cases_and_records_provenance(tmp_path):
    first = build_dataset(tmp_path / "a", n_cases=6, seed=2, settings=SMALL)
    assert (first.n_run, first.n_cached) == (6, 0)
    again = build_dataset(tmp_path / "a", n_cases=6, seed=2, settings=SMALL)
    assert (again.n_run, again.n_cached) == (0, 6)
    assert table_hash(again.table) == table_hash(first.table) == again.provenance["training_hash"]
    # Tidy: one row per case and output distance, inputs repeated on every row.
    assert len(first.table) == 6 * len(output_steps(SMALL))
    assert first.table.groupby("case_id")["load_n"].nunique().eq(1).all()
    table, prov = load_dataset(tmp_path / "a")
    assert table_hash(table) == prov["training_hash"]
    assert prov["solver_settings"] == SMALL.to_dict()
    assert prov["design_space"] == DesignSpace().to_dict() and prov["seed"] == 2
    assert prov["code_version"]["lifepredict"] and "git_commit" in prov["code_version"]
    assert len(prov["case_hashes"]) == 6 and prov["simulator"] == "giwm"
    # Growing the design reuses the finished cases (same seed, LHS differs for another n,
    # so reuse a design table explicitly).
    design = latin_hypercube(DesignSpace(), 6, seed=2)
    more = pd.concat([design, latin_hypercube(DesignSpace(), 2, seed=9)], ignore_index=True)
    grown = build_dataset(tmp_path / "a", design=more, settings=SMALL)
    assert (grown.n_run, grown.n_cached) == (2, 6)


def test_interrupted_sweep_resumes(tmp_path):
    reference = build_dataset(tmp_path / "ref", n_cases=5, seed=7, settings=SMALL)
    seen = []

    def stop_after_two(i, n, key):
        seen.append(key)
        if i == 2:
            raise KeyboardInterrupt  # what Ctrl-C does in the parent

    with pytest.raises(KeyboardInterrupt):
        build_dataset(tmp_path / "cut", n_cases=5, seed=7, settings=SMALL, on_case=stop_after_two)
    assert len(list((tmp_path / "cut" / "cases").glob("*.parquet"))) == 2
    assert not list((tmp_path / "cut" / "cases").glob("*.tmp*"))  # no half-written case
    resumed = build_dataset(tmp_path / "cut", n_cases=5, seed=7, settings=SMALL)
    assert (resumed.n_run, resumed.n_cached) == (3, 2)
    assert table_hash(resumed.table) == table_hash(reference.table)


def test_parallel_jobs_and_csv_give_the_same_table(tmp_path):
    serial = build_dataset(tmp_path / "s", n_cases=4, seed=1, settings=SMALL, n_jobs=1)
    para = build_dataset(tmp_path / "p", n_cases=4, seed=1, settings=SMALL, n_jobs=2, fmt="csv")
    assert para.path.suffix == ".csv"
    table, prov = load_dataset(tmp_path / "p")
    cols = ["case_id", "distance_mm", "wear_depth_mm", "load_n", "kd"]
    np.testing.assert_allclose(table[cols].to_numpy(float), serial.table[cols].to_numpy(float), rtol=1e-15)
    assert prov["build"]["n_jobs"] == 2
    assert json.loads((tmp_path / "p" / "provenance.json").read_text())["n_rows"] == len(table)


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None,
                    reason="optional extra dask[distributed] not installed")
def test_dask_backend_on_a_local_cluster(tmp_path):
    from dask.distributed import LocalCluster

    serial = build_dataset(tmp_path / "s", n_cases=4, seed=1, settings=SMALL)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        dist = build_dataset(tmp_path / "d", n_cases=4, seed=1, settings=SMALL, backend="dask",
                             dask_address=cluster.scheduler_address)
    assert dist.n_run == 4 and dist.provenance["build"]["backend"] == "dask"
    assert table_hash(dist.table) == table_hash(serial.table)


def test_stacked_friction_design_keeps_the_first_block_and_spans_friction():
    """The default build's design (surrogate.build.stacked_design): the frictionless LHS block is the
    plain LHS of its seed (so its cached FE cases keep their keys), the friction block is a seeded LHS
    with friction stratified over [0, 1], and the recorded space is their union."""
    from surrogate.build import stacked_design

    space = DesignSpace(friction=(0.0, 0.0))
    design, union, parts = stacked_design(space, 8, 0, 10, 2, (0.0, 1.0))
    pd.testing.assert_frame_equal(design.iloc[:8].reset_index(drop=True), latin_hypercube(space, 8, 0))
    mu = design["friction"].to_numpy()[8:]
    # LHS: one friction value per tenth of [0, 1], at the top of its tenth (so mu = 1 is trained)
    np.testing.assert_allclose(np.sort(mu), np.arange(1, 11) / 10, rtol=1e-15)
    assert union.friction == (0.0, 1.0) and union.pi_s == space.pi_s
    assert [p["seed"] for p in parts] == [0, 2] and parts[1]["design_space"]["friction"] == [0.0, 1.0]
    with pytest.raises(InputError, match="friction block"):
        stacked_design(space, 8, 0, 10, 2, (0.0, 1.5))


def test_frictional_fe_wears_by_sarkar_alone_for_one_material():
    """The FE simulator at friction > 0 (the 3D half model with Coulomb friction, fem.wear_scenes):
    two cases at mu 0.3 and 0.9 realised at the same Pi_s (so the same Sarkar kD_eff, eq. 2.36,
    and a base kD 1.6x apart). Reference, theory §6.3: for two bodies of one material the Dundurs
    parameter beta is 0, the tangential traction does not couple into the normal pressure, so the
    wear is that of kD_eff at any mu: equal to round-off (1e-9; the two runs solve the same
    condensed model). Had the FE been given the base kD, the depths would differ by ~
    (1.852/1.127)^(1/2) - 1 = 28 % (h ~ sqrt(kD), eq. 3.14)."""
    a, b = _fe_case(2e-6, 0.01, friction=0.3), _fe_case(2e-6, 0.01, friction=0.9)
    assert a.load_n == b.load_n and b.kd < a.kd / 1.5  # same load, base kD far apart
    ha = run_fe_wear_processor(a, FE_FAST)["wear_depth_mm"].to_numpy()
    hb = run_fe_wear_processor(b, FE_FAST)["wear_depth_mm"].to_numpy()
    np.testing.assert_allclose(ha, hb, rtol=1e-9)
