"""creep_force.law: exact-transient in the time domain (Kalker's exact transient theory in
the RK4 and exact-modal integrators, kernels.timedomain)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from squeal_cli.analysis.cea import complex_eigenvalue_analysis
from squeal_cli.analysis.limitcycle import analyse
from squeal_cli.analysis.model import build_point_model
from squeal_cli.analysis.timedomain import EXACT_TOLERANCE, simulate
from squeal_cli.cli import main
from squeal_cli.config import load_case, si_parameters
from squeal_cli.contact.exact import ExactGrid, TransientExact, steady_rolling
from squeal_cli.contact.tangential import ContactPatch
from squeal_cli.plan import build_plan
from tests.conftest import CASES

LAW = {"creep_force.law": ("exact-transient", "exact-transient")}


def point(case_file, index, sets=None):
    plan = build_plan(load_case(CASES / case_file, {**LAW, **(sets or {})}))
    p = plan.points[index]
    return p, build_point_model(plan.loaded, p.case)


def simulate_capturing(model, case, steps, **kwargs):
    """simulate() over ``steps`` time steps, and copies of the arguments it gave the RK4
    kernel taken before the kernel advanced the memory in place (the exact-transient
    tuple's arrays too)."""
    import squeal_cli.analysis.timedomain as td
    captured = {}
    original = td.kernel.integrate

    def copy(a):
        if isinstance(a, np.ndarray):
            return a.copy()
        if isinstance(a, tuple):
            return tuple(copy(b) for b in a)
        return a

    def spy(*args):
        captured["args"] = copy(args)
        return original(*args)
    td.kernel.integrate = spy
    try:
        trace = simulate(model, case, duration=steps * case.analysis.time_domain.dt_s, **kwargs)
    finally:
        td.kernel.integrate = original
    return trace, captured["args"]


def test_the_kernel_coupling_matches_transient_exact_stepped_by_hand():
    """Two contact points (case b, point 100: tread and flange back), 400 steps through the
    100 N perturbation: the wheel velocities and the creep forces of the RK4 kernel against
    a Python RK4 that steps ``TransientExact`` (its own friction law and Hertz patch) from
    the mid-step creepages with the patch at the step's end, from the same settled memory.
    The same solver in both, so they agree to its tolerance (EXACT_TOLERANCE, 1e-6 of the
    traction bound)."""
    from tests.reference.timedomain_numpy import rk4_exact
    p, model = point("paper_case_b.yaml", 100, {"creep_force.exact_grid": (16, "16")})
    assert len(model.contacts) == 2
    trace, args = simulate_capturing(model, p.case, 400)
    (omega, zeta, Crel, Cw, Cr, contact, law, friction, grid, spec, traction, slip, memory, dt,
     n_steps, decimation, perturb, per_step, runaway, traces, stop, shape, absorber,
     exact) = args
    assert shape is None and absorber is None
    cf = p.case.creep_force
    solvers = []
    for i, c in enumerate(model.contacts):
        solver = TransientExact(model.friction, model.V0, c.at_load.a, c.at_load.b,
                                n=cf.exact_grid, capacity=cf.exact_capacity,
                                tol=EXACT_TOLERANCE)
        solver.traction[...], solver.mu_memory[...], solver.increment[...] = (
            exact[6][i], exact[7][i], exact[8][i])
        solvers.append(solver)
    qd, forces = rk4_exact(omega, zeta, Crel, contact, solvers, model.nu, dt, n_steps, perturb)
    wheel = (Cw @ qd.T).T[::decimation]
    dynamic = forces[::decimation] - contact[:, 8:10]
    assert np.abs(dynamic).max() > 10.0                       # the perturbation moved them
    tolerance = 1e-6 * model.friction.mu0 * contact[:, 2].max()
    np.testing.assert_allclose(trace.contact_force[:, :, :2] - contact[:, 8:10], dynamic,
                               rtol=0, atol=tolerance)
    scale = np.abs(wheel).max()
    np.testing.assert_allclose(trace.wheel_velocity_all.reshape(len(wheel), -1), wheel,
                               rtol=0, atol=1e-6 * scale)


def test_at_rest_the_force_is_the_exact_steady_solution():
    """Without a perturbation the force stays at f0, the settled memory's mean, within the
    ripple of the adhesion edge on the fixed grid (``TransientExact.settle``; below
    0.1 % of mu0 F3 on 16^2). f0 equals the exact steady solution (Kalker's steady
    discretisation, rolled dx per step, on the same grid) to the difference of the two
    discretisations of the rolling, which is first order in dx and vanishes in full
    sliding (measured 1.9 % of mu0 F3 on 16^2, 2.4 % on 32^2, 1.2 % on 64^2): checked at
    a creepage short of saturation (0.003, a third of the patch in adhesion), where the
    two are distinct problems; deep in sliding (case a's 0.05) within 0.1 %."""
    for eta, within in ((0.003, 0.03), (0.05, 1e-3)):
        sets = {"contact.I.creepage_lat": (eta, str(eta)), "creep_force.exact_grid": (16, "16")}
        p, model = point("paper_case_a.yaml", 16, sets)
        dt = p.case.analysis.time_domain.dt_s
        trace = simulate(model, p.case, duration=400 * dt, perturbation_scale=0.0)
        F = trace.contact_force[:, 0, :2]
        c = model.contacts[0]
        muN = model.friction.mu0 * c.normal_load
        assert np.abs(F - F.mean(axis=0)).max() < 1e-3 * muN
        patch = ContactPatch(c.at_load.a, c.at_load.b, c.normal_load, model.G, model.nu)
        g = TransientExact(model.friction, model.V0, c.at_load.a, c.at_load.b, n=16,
                           capacity=p.case.creep_force.exact_capacity).grid
        steady = steady_rolling(patch, c.xi, c.eta, c.phi, model.friction, model.V0,
                                grid=ExactGrid(g.nx, g.ny, g.half_length, g.half_width))
        if eta < 0.01:
            assert 0.1 < steady.adhesion_fraction < 0.9
        assert np.abs(F.mean(axis=0) - [steady.F1, steady.F2]).max() < within * muN


@pytest.mark.slow
def test_the_force_converges_in_dt(monkeypatch):
    """Case a point 16 through the perturbation, 3 ms at dt = 10, 5 and 2.5 us: the lateral
    creep force at the common times. The difference to the finest falls at first order,
    (10 - 2.5) / (5 - 2.5) = 3 (second order would give 5): the coupling to RK4 is second
    order, as for transient FASTSIM, but Kalker's transient discretisation of the rolling
    itself is implicit (backward-Euler-like) in the rolled distance V0 dt per step. At 5 us
    the force is within 0.5 % of its dynamic range of the 2.5 us run's. The solver's
    tolerance 1e-8 (EXACT_TOLERANCE's 1e-6 adds a noise of about 0.01 N, a fifth of the
    5 us difference, that blurs the order)."""
    import squeal_cli.analysis.timedomain as td
    monkeypatch.setattr(td, "EXACT_TOLERANCE", 1e-8)
    forces = {}
    for dt in (10e-6, 5e-6, 2.5e-6):
        p, model = point("paper_case_a.yaml", 16, {"analysis.time_domain.dt_s": (dt, str(dt)),
                                                   "analysis.time_domain.decimation": (1, "1")})
        trace = simulate(model, p.case, duration=3e-3)
        common = np.abs(trace.time / 10e-6 - np.round(trace.time / 10e-6)) < 1e-6
        forces[dt] = trace.contact_force[common, 0, 1]
    n = min(len(v) for v in forces.values())
    f = {dt: v[:n] for dt, v in forces.items()}
    swing = np.ptp(f[2.5e-6])
    assert swing > 10.0
    e10 = np.abs(f[10e-6] - f[2.5e-6]).max()
    e5 = np.abs(f[5e-6] - f[2.5e-6]).max()
    assert e5 < 5e-3 * swing, (e5, swing)
    assert 2.5 < e10 / e5 < 3.5, (e10, e5)


@pytest.mark.slow
def test_limit_cycles_converge_in_dt():
    """The issue's target for the limit cycle: halving dt (5 -> 2.5 us) moves the dominant
    frequency by under 0.5 % and the levels by under 0.5 dB, though the force itself is
    first order in dt (above): case b point 100, two contacts, 12^2 (measured: 0.002 %,
    0.01-0.02 dB; at points 94 and 116 and case a point 16 at most 0.011 % and 0.23 dB,
    docs/dynamics.md). The grid part: docs/paper-comparison.md (12^2 -> 24^2: 0.45 Hz,
    0.15 dB)."""
    out = {}
    for dt in ("5e-6", "2.5e-6"):
        result = CliRunner().invoke(main, [
            "simulate", str(CASES / "paper_case_b.yaml"), "--point", "100", "--json",
            "--set", "creep_force.law=exact-transient", "--set", "creep_force.exact_grid=12",
            "--set", f"analysis.time_domain.dt_s={dt}"])
        assert result.exit_code == 0, result.output
        out[dt] = json.loads(result.stdout)
        assert out[dt]["stop_rule"] == "limit cycle"
    coarse, fine = out["5e-6"], out["2.5e-6"]
    assert fine["freq_hz"] == pytest.approx(coarse["freq_hz"], rel=5e-3)
    for level in ("axial_db", "radial_db"):
        assert abs(fine[level] - coarse[level]) < 0.5


@pytest.mark.slow
def test_near_saturation_the_parabolic_bound_s_limit_cycle_is_closer_to_exact_theory():
    """Case a point 10 (mu0 0.3) at lateral creepage 0.005, near saturation, 1.5 s: the
    axial limit-cycle level of transient FASTSIM with the parabolic traction bound within
    2 dB of exact transient theory's (16^2; measured -0.9 dB), with the default elliptic
    bound more than 4 dB above it (+5.3 dB; docs/dynamics.md, "Limit cycles near
    saturation", against 32^2)."""
    levels = {}
    for name, sets in (("exact", ["creep_force.law=exact-transient", "creep_force.exact_grid=16"]),
                       ("elliptic", []), ("parabolic", ["creep_force.traction_bound=parabolic"])):
        args = ["simulate", str(CASES / "paper_case_a.yaml"), "--point", "10", "--json"]
        for item in ["contact.I.creepage_lat=0.005", "analysis.time_domain.stop=full",
                     "analysis.time_domain.duration_s=1.5", *sets]:
            args += ["--set", item]
        result = CliRunner().invoke(main, args)
        assert result.exit_code == 0, result.output
        out = json.loads(result.stdout)
        assert out["status"] == "squeal"
        levels[name] = out["axial_db"]
    assert abs(levels["parabolic"] - levels["exact"]) < 2.0
    assert levels["elliptic"] - levels["exact"] > 4.0

@pytest.mark.slow
def test_the_exact_modal_integrator_agrees_with_rk4():
    """The same run with the exact-modal integrator (the memory advanced after its
    predictor; a different, also second-order, coupling): the lateral creep force over
    3 ms within 2 % of its dynamic range of RK4's (measured 1.05 %)."""
    forces = {}
    for integrator in ("rk4", "exact-modal"):
        p, model = point("paper_case_a.yaml", 16,
                         {"analysis.time_domain.integrator": (integrator, integrator)})
        forces[integrator] = simulate(model, p.case, duration=3e-3).contact_force[:, 0, 1]
    swing = np.ptp(forces["rk4"])
    assert swing > 10.0
    assert np.abs(forces["exact-modal"] - forces["rk4"]).max() < 0.02 * swing


@pytest.mark.parametrize("case_file, index, grid, duration, scale", [
    pytest.param("paper_case_a.yaml", 16, 32, 0.15, 0.01, marks=pytest.mark.slow),
    ("paper_case_b.yaml", 100, 12, 0.05, 1.0)])
def test_linear_growth_and_frequency_match_the_exact_cea(case_file, index, grid, duration,
                                                         scale):
    """The perturbed response grows at the rate of the CEA linearised with exact theory
    (within 5 %) and at its frequency (within 1 %), deep in sliding, where the transient
    patch follows its steady law at the squeal frequency: case a point 16 (one contact,
    the 535 Hz axial 2ND mode; measured 45.34 against 46.14 1/s, 534.65 against 534.71 Hz)
    and case b point 100 (tread and flange back, on 12^2, the 1605 Hz 3ND mode; measured
    90.06 against 92.22 1/s, 1604.5 against 1604.6 Hz; FASTSIM's slopes give 91.13 1/s)."""
    p, model = point(case_file, index, {"creep_force.exact_grid": (grid, str(grid))})
    cea = complex_eigenvalue_analysis(model, p.case.creep_force.cea_law,
                                      exact_grid=grid).eigenvalues[0]
    assert p.case.creep_force.cea_law == "exact" and cea.growth_rate > 10
    trace = simulate(model, p.case, duration=duration, perturbation_scale=scale)
    result = analyse(trace, model.V0, 0.001)
    assert result.status == "squeal"
    assert result.freq_hz == pytest.approx(cea.freq_hz, rel=0.01)
    assert result.growth_rate_per_s == pytest.approx(cea.growth_rate, rel=0.05)


def test_a_patch_outgrowing_its_grid_is_a_case_error():
    """exact_capacity 1 leaves the patch no room: the first load above the steady one
    (the vertical perturbation) stops the run with exit 2 naming the key."""
    result = CliRunner().invoke(main, [
        "simulate", str(CASES / "paper_case_a.yaml"), "--point", "16",
        "--set", "creep_force.law=exact-transient", "--set", "creep_force.exact_capacity=1",
        "--set", "analysis.time_domain.perturbation.direction=vertical",
        "--set", "analysis.time_domain.duration_s=0.002"])
    assert result.exit_code == 2, result.output
    assert "creep_force.exact_capacity" in result.output
    assert "outgrew" in result.output and "Traceback" not in result.output
    # what to set: the next capacity, with the grid (default 32) raised in proportion
    assert "e.g. to 1.4" in result.output and "to 45 (now 32)" in result.output


def test_the_outgrown_message_says_what_to_set():
    """The default 1.3 on 12^2 (the paper comparison's grid) -> 1.7 on 16^2, the steady
    patch on about as many elements; at the schema's largest capacity, no suggestion."""
    from squeal_cli.analysis.timedomain import _outgrown
    message = _outgrown(1.3, 12, 0.1)
    assert "passed 2.2 times the steady load" in message
    assert "e.g. to 1.7 (room for 4.91 times" in message and "to 16 (now 12)" in message
    assert "(9.4; now 9.2)" in message
    assert "largest exact_capacity" in _outgrown(3.0, 20, 0.1)
    assert "to 128 (now 110)" in _outgrown(1.3, 110, 0.1)          # the grid's largest


@pytest.mark.parametrize("key, value", [("creep_force.exact_capacity", "0.9"),
                                        ("creep_force.exact_grid", "4")])
def test_bad_exact_settings_are_case_errors(key, value):
    result = CliRunner().invoke(main, ["simulate", str(CASES / "paper_case_a.yaml"), "--point",
                                       "16", "--set", "creep_force.law=exact-transient",
                                       "--set", f"{key}={value}"])
    assert result.exit_code == 2, result.output
    assert key.split(".")[1] in result.output and "Traceback" not in result.output


def test_simulate_runs_with_local_falling_friction_and_ids_stay():
    """The local slip-velocity friction law runs (one short run), and the new keys at
    their defaults leave the ids of cases that do not use them unchanged."""
    result = CliRunner().invoke(main, [
        "simulate", str(CASES / "paper_case_a.yaml"), "--point", "16", "--json",
        "--set", "creep_force.law=exact-transient",
        "--set", "creep_force.friction_on=local-slip", "--set", "creep_force.exact_grid=16",
        "--set", "analysis.time_domain.duration_s=0.004"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.output[result.output.index("{"):])
    assert out["steps"] == 800
    loaded = load_case(CASES / "paper_case_a.yaml")
    params = si_parameters(loaded.case, loaded)["creep_force"]
    assert "exact_capacity" not in params and "exact_grid" not in params


def test_a_sweep_runs_exact_transient_points(tmp_path):
    """``squeal sweep`` with the law: one point with one contact (gauge 1445 mm) and one
    with two (1447 mm), stored with their time-domain results."""
    import h5py

    from tests.test_sweep import squeal
    out = tmp_path / "exact.h5"
    result = squeal("sweep", CASES.parent / "smoke.yaml", "-o", out, "--quiet", "-j", 1,
                    "--set", "creep_force.law=exact-transient",
                    "--set", "creep_force.exact_grid=12", "--set", "friction.mu0=0.6",
                    "--set", "contact.I.lateral_position_mm=20",
                    "--set", "analysis.time_domain.duration_s=0.01")
    assert result.returncode == 0, result.stderr
    with h5py.File(out) as f:
        status = [s.decode() for s in f["points"]["status"][()]]
        stopped = f["td"]["stop_time_s"][()]
    assert len(status) == 2 and "failed" not in status, status
    np.testing.assert_allclose(stopped, 0.01)


def test_the_stuck_bound_is_the_elastic_shift_spring_and_the_cea_is_exact():
    """The RK4 stability bound of an exact-transient contact stuck is a spring, the patch's
    shift stiffness 4 G sqrt(ab) / (2 - nu) (Mindlin's): silent at 5 us, a warning naming
    the spring far beyond; and the CEA of such a case linearises the exact steady law."""
    from squeal_cli.analysis.timedomain import _stuck, rk4_step_warning
    p, model = point("paper_case_a.yaml", 16)
    assert p.case.creep_force.cea_law == "exact"
    c = model.contacts[0].at_load
    spring = 4 * model.G * np.sqrt(c.a * c.b) / (2 - model.nu)
    gamma = _stuck(model, "exact-transient")
    fastsim = _stuck(model, "fastsim-transient")
    assert not np.allclose(gamma, fastsim)
    # the tangential rows: -spring times the relative displacements (rows 3, 4 of C,
    # after the three relative velocities)
    relative = model.coupled.relative_output()
    np.testing.assert_allclose(gamma[:2], -spring * relative[3:5], rtol=1e-12, atol=0)
    assert rk4_step_warning(model, 5e-6, law="exact-transient") is None
    warning = rk4_step_warning(model, 1e-3, law="exact-transient")
    assert warning is not None and "spring" in warning
