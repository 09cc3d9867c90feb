"""Time-domain simulation: kernel twin, agreement with the CEA, levels, commands."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from squeal_cli.analysis.cea import complex_eigenvalue_analysis
from squeal_cli.analysis.limitcycle import analyse
from squeal_cli.analysis.model import build_point_model
from squeal_cli.analysis.timedomain import simulate
from squeal_cli.cli import main
from squeal_cli.config import load_case
from squeal_cli.plan import build_plan
from tests.conftest import CASES

POLACH = {"creep_force.law": ("polach", "polach")}


def point(case_file, index, sets=None):
    plan = build_plan(load_case(CASES / case_file, {**POLACH, **(sets or {})}))
    p = plan.points[index]
    return p, build_point_model(plan.loaded, p.case)


def simulate_capturing(model, case, steps):
    """simulate() over ``steps`` time steps, and the arguments it gave the RK4 kernel
    (copies taken before the kernel advanced the patch memory in place)."""
    import squeal_cli.analysis.timedomain as td
    captured = {}
    original = td.kernel.integrate

    def spy(*args):
        captured["args"] = tuple(a.copy() if isinstance(a, np.ndarray) else a for a in args)
        return original(*args)
    td.kernel.integrate = spy
    try:
        trace = simulate(model, case, duration=steps * case.analysis.time_domain.dt_s)
    finally:
        td.kernel.integrate = original
    return trace, captured["args"]


@pytest.mark.parametrize("case_file, index", [("paper_case_a.yaml", 16),     # one contact
                                               ("paper_case_b.yaml", 100)])   # two
def test_kernel_matches_the_numpy_twin(case_file, index):
    from tests.reference.timedomain_numpy import rk4_polach
    p, model = point(case_file, index)
    trace, args = simulate_capturing(model, p.case, 300)
    (omega, zeta, Crel, Cw, Cr, contact, law, friction, grid, spec, traction, slip, memory, dt,
     n_steps, decimation, perturb, per_step, runaway, traces, stop) = args
    coeffs = law[:, 1:]
    qd = rk4_polach(omega, zeta, Crel, contact, coeffs, friction, dt, n_steps, perturb)
    wheel = (Cw @ qd.T).T[::decimation]
    np.testing.assert_allclose(trace.wheel_velocity_all.reshape(len(wheel), -1), wheel,
                               rtol=1e-9, atol=1e-15)
    assert trace.contact_force.shape == (len(wheel), len(model.contacts), 3)
    # at rest before the perturbation the forces are the steady ones
    np.testing.assert_allclose(trace.contact_force[0, :, 2], [c.normal_load for c in model.contacts],
                               rtol=1e-6)


@pytest.mark.parametrize("case_file, index, scale, law", [
    ("paper_case_a.yaml", 16, 0.01, "polach"), ("paper_case_b.yaml", 100, 1.0, "polach"),
    ("paper_case_a.yaml", 16, 0.01, "fastsim-transient"),
    ("paper_case_b.yaml", 100, 1.0, "fastsim-transient")])
def test_linear_growth_and_frequency_match_the_cea(case_file, index, scale, law):
    """Transient FASTSIM against the CEA of steady FASTSIM (its limit at constant
    creepage): case b at 5e-6 s grew 17 % too fast with the force held over the step."""
    p, model = point(case_file, index, {"creep_force.law": (law, law)})
    cea = complex_eigenvalue_analysis(model, law).eigenvalues[0]
    trace = simulate(model, p.case, duration=0.25 if scale == 1.0 else 0.15, perturbation_scale=scale)
    result = analyse(trace, model.V0, 0.001)
    assert result.status == "squeal"
    assert result.freq_hz == pytest.approx(cea.freq_hz, rel=0.01)
    assert result.growth_rate_per_s == pytest.approx(cea.growth_rate, rel=0.05)


@pytest.mark.parametrize("case_file, index", [("paper_case_a.yaml", 16),
                                               ("paper_case_b.yaml", 100)])
def test_transient_kernel_matches_the_numpy_twin(case_file, index):
    """RK4 with transient FASTSIM on one contact (case a) and two (case b): the memory
    advanced once per step from the mid-step creepage with the bound at the step's end,
    the creep forces F_n, (F_n + F_n+1) / 2, F_n+1 over the stages, as the twin writes it
    out."""
    from tests.reference.timedomain_numpy import rk4_transient
    law = "fastsim-transient"
    p, model = point(case_file, index, {"creep_force.law": (law, law)})
    trace, args = simulate_capturing(model, p.case, 400)
    (omega, zeta, Crel, Cw, Cr, contact, law_rows, friction, grid, spec, traction, slip, memory,
     dt, n_steps, decimation, perturb, per_step, runaway, traces, stop) = args
    qd, forces = rk4_transient(omega, zeta, Crel, contact, law_rows[:, 1:], friction, spec,
                               traction, slip, memory, dt, n_steps, perturb)
    wheel = (Cw @ qd.T).T[::decimation]
    np.testing.assert_allclose(trace.wheel_velocity_all.reshape(len(wheel), -1), wheel,
                               rtol=1e-9, atol=1e-15)
    dynamic = forces[::decimation] - contact[:, 8:10]
    assert np.abs(dynamic).max() > 10.0                       # the perturbation moved them
    np.testing.assert_allclose(trace.contact_force[:, :, :2] - contact[:, 8:10], dynamic,
                               rtol=1e-7, atol=1e-6)


def test_the_kernel_refuses_more_than_two_contact_points():
    from squeal_cli.kernels.timedomain import _contact_rows
    Crel = np.arange(24.0).reshape(6, 4)
    np.testing.assert_array_equal(_contact_rows(Crel), Crel)
    np.testing.assert_array_equal(_contact_rows(Crel[:3]), np.vstack([Crel[:3], np.zeros((3, 4))]))
    with pytest.raises(ValueError, match="at most two contact points"):
        _contact_rows(np.ones((9, 4)))


def test_a_point_the_cea_calls_stable_decays():
    p, model = point("paper_case_a.yaml", 16, {"friction.A": (1.0, "1")})
    assert not complex_eigenvalue_analysis(model, "polach").unstable
    result = analyse(simulate(model, p.case, duration=0.1), model.V0, 0.001)
    assert result.status == "stable" and result.growth_rate_per_s < 0


def test_axial_level_is_of_the_order_of_psi_v0():
    """The paper's rough estimate v_max ~ psi V0 for the single-contact case."""
    p, model = point("paper_case_a.yaml", 16)
    result = analyse(simulate(model, p.case, duration=0.3), model.V0, 0.001)
    psi_v0 = math.radians(2.9) * model.V0
    assert 0.3 * psi_v0 < result.axial_peak_m_s < 3 * psi_v0
    assert result.axial_rms_m_s > 5 * result.radial_rms_m_s        # axial squeal (Fig. 9)


def test_contact_update_per_stage_or_per_step_agree_within_one_percent():
    p, model = point("paper_case_a.yaml", 16)
    stage = analyse(simulate(model, p.case, duration=0.3), model.V0, 0.001)
    step_case = p.case.model_copy(update={"analysis": p.case.analysis.model_copy(update={
        "time_domain": p.case.analysis.time_domain.model_copy(update={"contact_update": "step"})})})
    step = analyse(simulate(model, step_case, duration=0.3), model.V0, 0.001)
    assert step.freq_hz == pytest.approx(stage.freq_hz, rel=0.01)
    assert step.axial_rms_m_s == pytest.approx(stage.axial_rms_m_s, rel=0.01)


def test_simulate_command_json_trace_and_plot(tmp_path):
    out, png = tmp_path / "t.h5", tmp_path / "f.png"
    result = CliRunner().invoke(main, ["simulate", str(CASES / "paper_case_a.yaml"), "--point", "16",
                                       "--set", "analysis.time_domain.duration_s=0.2",
                                       "--set", "analysis.time_domain.stop=full", "--json",
                                       "-o", str(out), "--plot", str(png)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)           # a warning, if any, goes to stderr
    for key in ("status", "reason", "freq_hz", "growth_rate_per_s", "axial_rms_m_s",
                "radial_rms_m_s", "axial_db", "radial_db", "wall_s", "steps"):
        assert key in data
    assert data["status"] == "squeal" and data["steps"] == 40000
    import h5py
    with h5py.File(out) as f:
        assert f["trace"]["wheel_axial"].attrs["units"] == "m/s" and f.attrs["status"] == "squeal"
    assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 50_000
    result = CliRunner().invoke(main, ["simulate", str(CASES / "paper_case_a.yaml")])
    assert result.exit_code == 2 and "choose one with --point" in result.output


def test_simulate_command_says_a_stable_points_frequency_is_no_squeal():
    """A stable point (case b point 13 decays by 0.05 s) still has a dominant frequency in
    its record; the summary says it is not a squeal frequency."""
    result = CliRunner().invoke(main, ["simulate", str(CASES / "paper_case_b.yaml"),
                                       "--point", "13"])
    assert result.exit_code == 0, result.output
    assert "STABLE" in result.output
    line = next(x for x in result.output.splitlines() if x.strip().startswith("frequency"))
    assert line.endswith("Hz (the record's dominant one: no squeal)")


def test_full_rate_channels_hold_every_step_of_the_decimated_trace(tmp_path):
    sets = {"analysis.time_domain.duration_s": (0.02, "0.02")}
    p, model = point("paper_case_b.yaml", 100, sets)           # two contact points
    plain = simulate(model, p.case)
    td = p.case.analysis.time_domain
    full_case = p.case.model_copy(update={"analysis": p.case.analysis.model_copy(update={
        "time_domain": td.model_copy(update={"full_rate_channels": ["creepage", "normal_force"]})})})
    full = simulate(model, full_case)
    assert set(full.full_rate) == {"time", "creepage", "normal_force"} and not plain.full_rate
    assert len(full.full_rate["time"]) == full.steps == 4000        # after each step
    np.testing.assert_allclose(full.full_rate["time"], td.dt_s * np.arange(1, 4001), rtol=1e-9)
    for name in ("creepage", "normal_force"):
        assert full.full_rate[name].shape[1] == 2
        np.testing.assert_array_equal(full.full_rate[name][::td.decimation], getattr(plain, name))
    np.testing.assert_array_equal(full.wheel_velocity_all, plain.wheel_velocity_all)
    # through the command: --set takes the list, the trace file has them with units
    out = tmp_path / "t.h5"
    result = CliRunner().invoke(main, ["simulate", str(CASES / "paper_case_b.yaml"), "--point",
                                       "100", "--set", "analysis.time_domain.duration_s=0.02",
                                       "--set", "analysis.time_domain.full_rate_channels=[penetration]",
                                       "-o", str(out)])
    assert result.exit_code == 0, result.output
    import h5py
    with h5py.File(out) as f:
        g = f["trace"]["full_rate"]
        assert set(g) == {"time", "penetration"} and g["penetration"].attrs["units"] == "m"
        assert g["penetration"].shape == (4000, 2)
        np.testing.assert_array_equal(g["penetration"][::td.decimation], f["trace"]["penetration"])
    bad = CliRunner().invoke(main, ["simulate", str(CASES / "paper_case_b.yaml"), "--point", "100",
                                    "--set", "analysis.time_domain.full_rate_channels=[speed]"])
    assert bad.exit_code == 2 and "full_rate_channels" in bad.output


@pytest.mark.slow
def test_halving_the_time_step_changes_the_limit_cycle_little():
    p, model = point("paper_case_a.yaml", 16)
    coarse = analyse(simulate(model, p.case, duration=0.3), model.V0, 0.001)
    fine_case = p.case.model_copy(update={"analysis": p.case.analysis.model_copy(update={
        "time_domain": p.case.analysis.time_domain.model_copy(update={"dt_s": 2.5e-6})})})
    fine = analyse(simulate(model, fine_case, duration=0.3), model.V0, 0.001)
    assert fine.freq_hz == pytest.approx(coarse.freq_hz, rel=0.002)
    assert fine.axial_rms_m_s == pytest.approx(coarse.axial_rms_m_s, rel=0.02)


@pytest.mark.parametrize("integrator", ["rk4", "exact-modal"])
def test_halving_the_time_step_changes_the_transient_limit_cycle_little(integrator):
    """Transient FASTSIM, advanced once per step with the mid-step creepage and the bound
    at the step's end, is coupled to second order in dt (a small first-order term of the
    law remains, docs/dynamics.md): on case b at the paper's 5e-6 s, dt / 2
    changes the frequency by < 0.2 % and the levels by < 2 % (measured 0.005 % and 0.2 %;
    with the force held over the step 0.05 % and 3.5 %)."""
    def run(dt):
        p, model = point("paper_case_b.yaml", 100, {
            "creep_force.law": ("fastsim-transient", "fastsim-transient"),
            "analysis.time_domain.integrator": (integrator, integrator),
            "analysis.time_domain.dt_s": (dt, str(dt))})
        return analyse(simulate(model, p.case, duration=0.3), model.V0, 0.001)
    coarse, fine = run(5e-6), run(2.5e-6)
    assert coarse.status == fine.status == "squeal"
    assert fine.freq_hz == pytest.approx(coarse.freq_hz, rel=0.002)
    assert fine.axial_rms_m_s == pytest.approx(coarse.axial_rms_m_s, rel=0.02)
    assert fine.radial_rms_m_s == pytest.approx(coarse.radial_rms_m_s, rel=0.02)


@pytest.mark.parametrize("case_file, index, reference_dt", [("paper_case_a.yaml", 16, 5e-6),
                                                           ("paper_case_b.yaml", 100, 2.5e-6)])
def test_exact_modal_reproduces_the_rk4_limit_cycle(case_file, index, reference_dt):
    """Frequency within 0.5 %, amplitude within 1 % of RK4 (on case b RK4 at dt/2: with the
    unbounded rail fit its radial amplitude was 27 % low at 5e-6 s; now dt and dt/2 agree
    to four digits)."""
    def run(integrator, dt):
        p, model = point(case_file, index, {"analysis.time_domain.integrator": (integrator, integrator),
                                            "analysis.time_domain.dt_s": (dt, str(dt))})
        return analyse(simulate(model, p.case, duration=0.3), model.V0, 0.001)
    rk4, exact = run("rk4", reference_dt), run("exact-modal", 5e-6)
    assert exact.freq_hz == pytest.approx(rk4.freq_hz, rel=0.005)
    assert exact.axial_rms_m_s == pytest.approx(rk4.axial_rms_m_s, rel=0.01)
    assert exact.radial_rms_m_s == pytest.approx(rk4.radial_rms_m_s, rel=0.01)


@pytest.mark.parametrize("law, case_file, index, bound", [
    ("polach", "paper_case_a.yaml", 16, "elliptic"), ("polach", "paper_case_b.yaml", 100, "elliptic"),
    ("fastsim", "paper_case_a.yaml", 16, "parabolic"), ("fastsim", "paper_case_b.yaml", 100, "elliptic")])
def test_time_domain_jacobian_at_rest_is_the_cea_matrix(law, case_file, index, bound):
    """The CEA must be the linearisation of the time-domain model: the Jacobian of the
    right-hand side at the steady state (finite differences of the nonlinear contact
    forces) equals A~ = A + B Gamma."""
    from squeal_cli.kernels import timedomain as kernel
    sets = {"creep_force.law": (law, law), "creep_force.n_elements": (400, "400"),
            "creep_force.traction_bound": (bound, bound)}
    plan = build_plan(load_case(CASES / case_file, sets))
    p = plan.points[index]
    model = build_point_model(plan.loaded, p.case)
    cea = complex_eigenvalue_analysis(model, law, bound=bound)
    _, args = simulate_capturing(model, p.case, 2)
    (omega, zeta, Crel, _, _, contact, law_rows, friction, grid, *_rest) = args
    n = len(omega)
    nc = contact.shape[0]

    def rhs(q, qd):
        f, aux = np.zeros(3 * nc), np.zeros((nc, 6))
        work = np.zeros((grid[0].shape[0], grid[2].shape[0], 3))
        kernel.contact_forces(q, qd, Crel, contact, law_rows, friction, grid, work, f, aux)
        return -2 * zeta * omega * qd - omega ** 2 * q + Crel.T @ f
    nw = model.coupled.n_wheel
    # CEA state order [q'_w, q_w, q'_r, q_r] -> (velocity or coordinate, mode index)
    order = ([("v", m) for m in range(nw)] + [("q", m) for m in range(nw)]
             + [("v", m) for m in range(nw, n)] + [("q", m) for m in range(nw, n)])
    J = np.zeros((2 * n, 2 * n))
    for col, (kind, m) in enumerate(order):
        h = 1e-9 if kind == "q" else 1e-7
        dq, dv = np.zeros(n), np.zeros(n)
        (dq if kind == "q" else dv)[m] = h
        acc = (rhs(dq, dv) - rhs(-dq, -dv)) / (2 * h)
        vel = (dv - (-dv)) / (2 * h)
        for row, (rkind, rm) in enumerate(order):
            J[row, col] = acc[rm] if rkind == "v" else vel[rm]
    scale = np.abs(cea.A_tilde).max()
    np.testing.assert_allclose(J, cea.A_tilde, atol=2e-6 * scale)


def _synthetic(envelope, freq=800.0, duration=0.5, dt=5e-5):
    from squeal_cli.analysis.timedomain import Trace
    t = np.arange(1, int(duration / dt) + 1) * dt
    axial = envelope(t) * np.sin(2 * np.pi * freq * t)
    v = np.column_stack([np.zeros_like(t), axial, np.zeros_like(t)])
    zeros = np.zeros((len(t), 1))
    return Trace(t, v, v * 0, zeros, np.zeros((len(t), 1, 2)), zeros, np.zeros((len(t), 1, 3)),
                 v[:, None, :], v[:, None, :] * 0, 0, len(t), dt, 0.0)


@pytest.mark.parametrize("name, envelope, status, reason, rate", [
    ("decay", lambda t: 1e-3 * np.exp(-20 * t), "stable", "decays", -20.0),
    ("growth to a limit", lambda t: 0.1 / np.sqrt(1 + (0.1 / 1e-4) ** 2 * np.exp(-2 * 60 * t)),
     "squeal", "limit cycle", 60.0),
    ("slow growth", lambda t: 1e-4 * np.exp(2 * t), "squeal", "growing", 2.0),
])
def test_limit_cycle_analysis_of_closed_form_signals(name, envelope, status, reason, rate):
    result = analyse(_synthetic(envelope), 2.78, 0.001)
    assert result.status == status and reason in result.reason
    assert result.freq_hz == pytest.approx(800.0, rel=1e-3)
    assert result.growth_rate_per_s == pytest.approx(rate, rel=0.1)
    assert (result.time_to_limit_cycle_s is not None) == (reason == "limit cycle")


def test_limit_cycle_analysis_of_a_very_short_trace_does_not_crash():
    result = analyse(_synthetic(lambda t: 1e-3 * np.ones_like(t), duration=3e-4), 2.78, 0.0)
    assert result.status in ("stable", "squeal")


def test_the_cheap_stability_bound_bounds_the_eigenvalues():
    """rk4_step_warning first tries a norm bound of |lambda| (no eigenvalue problem): it
    must lie above the largest |lambda| of A + B Gamma for every law's stuck contact, and
    for transient FASTSIM on the paper's cases be tight enough to settle 5e-6 s alone."""
    from squeal_cli.analysis.timedomain import RK4_LIMIT, _fastest, _fastest_bound, _stuck
    for case, index in (("paper_case_a.yaml", 16), ("paper_case_b.yaml", 100)):
        p, model = point(case, index)
        for law in ("polach", "fastsim-transient", "exact-transient"):
            gamma = _stuck(model, law)
            assert _fastest_bound(model, gamma) >= _fastest(model, gamma)
        assert _fastest_bound(model, _stuck(model, "fastsim-transient")) * 5e-6 <= RK4_LIMIT


def test_rk4_step_warning():
    """With the contact stuck, Kalker's creep slopes as a damper put the paper's 5e-6 s
    beyond RK4's limit on case b (|lambda| dt = 3.9; a small enough step is not), but a
    run never comes near sticking there (its stiffest linearisation: 0.9) and dt / 2
    changes its limit cycle in the fifth digit: no warning. At 3e-5 s the run does reach
    states beyond the limit (and its levels are 8 % low): warned. Transient FASTSIM
    stuck is a spring (its memory): inside the limit up to about 7e-5 s."""
    from squeal_cli.analysis.timedomain import rk4_step_warning
    p, model = point("paper_case_b.yaml", 100)
    assert "beyond its stability limit" in rk4_step_warning(model, 5e-6)
    assert rk4_step_warning(model, 1e-7) is None
    assert rk4_step_warning(model, 5e-6, law="fastsim-transient") is None
    assert "a spring" in rk4_step_warning(model, 1e-4, law="fastsim-transient")

    def run(dt):
        p, model = point("paper_case_b.yaml", 100, {"analysis.time_domain.dt_s": (dt, str(dt))})
        return simulate(model, p.case, duration=0.15)
    assert run(5e-6).warning is None
    assert "at the stiffest contact state of this run" in run(3e-5).warning


def test_transient_kernel_matches_the_numpy_twin_through_loss_of_contact():
    """The kernel works only on the lattice positions touching each strip: a patch that
    shrinks faster than it rolls, collapses (loss of contact) and regrows must still
    leave no traction outside it, as the twin (which visits every position) says."""
    from squeal_cli.contact.friction import FrictionLaw
    from squeal_cli.contact.hertz import shear_modulus
    from squeal_cli.contact.tangential import ContactPatch, FastsimGrid, TransientFastsim
    from tests.reference.contact_numpy import TransientFastsimNumpy
    G, V0 = shear_modulus(210e9, 0.28), 10 / 3.6
    ref = ContactPatch(4.1e-3, 3.2e-3, 25.9e3, G, 0.28)
    c = ref.coefficients
    contact = TransientFastsim(FastsimGrid(12, 16), FrictionLaw("falling-local", 0.45, 0.4, 0.6),
                               V0, ref.a)
    twin = TransientFastsimNumpy(12, contact.slip.shape[1], contact.spacing)
    lost = 0
    for step in range(600):
        if step < 300:                         # the patch shrinks to 0.37 a and regrows
            load = ref.F3 * (0.525 + 0.475 * math.cos(step / 3))   # |da/dt| up to ~4 V0
        else:                                  # and collapses: loss of contact
            load = ref.F3 * max(0.0, 1.0 + 1.3 * math.sin(step / 7))
        lost += load == 0.0
        s = (load / ref.F3) ** (1 / 3)
        patch = ContactPatch(ref.a * max(s, 1e-3), ref.b * max(s, 1e-3), max(load, 1e-9), G, 0.28)
        eta = 0.003 + 0.01 * math.sin(step / 5)
        if load > 0.0:
            got = contact.step(patch, 2e-4, eta, 0.5, 2e-5)
            want = twin.step(patch.a, patch.b, load, G, c.C11, c.C22, c.C23, 2e-4, eta, 0.5, 2,
                             0.45, 0.4, 0.6, V0, 2e-5)
            assert (got.F1, got.F2, got.M3) == pytest.approx(want, rel=1e-9, abs=1e-6)
        else:                                  # no contact: the memory is cleared
            from squeal_cli.kernels.fastsim import fastsim_transient_forces
            fastsim_transient_forces(0.0, 0.0, 0.0, G, c.C11, c.C22, c.C23, 0.0, 0.0, 0.0, 2,
                                     contact.friction.curve, V0, contact.grid.yn, False,
                                     contact.spacing, 2e-5, contact.traction, contact.slip,
                                     contact.memory)
            twin = TransientFastsimNumpy(12, contact.slip.shape[1], contact.spacing)
            twin.shift, twin.previous_integral = contact.memory[0], contact.memory[2]
            assert not contact.traction.any() and not contact.slip.any()
    assert lost > 20


def test_transient_midpoint_law_matches_the_numpy_twin_through_loss_of_contact():
    """The memory advanced with the traction rate of the patch at mid-step and the bound
    of the patch at the step's end (as the time-domain kernels call it), through a patch
    that shrinks faster than it rolls, collapses and regrows, and a mid-step without
    contact, as the twin says; with one patch for both it is the held-input law, bit for
    bit."""
    from squeal_cli.contact.friction import FrictionLaw
    from squeal_cli.contact.hertz import shear_modulus
    from squeal_cli.contact.tangential import ContactPatch, FastsimGrid, TransientFastsim
    from squeal_cli.kernels.fastsim import fastsim_transient_forces, fastsim_transient_midpoint
    from tests.reference.contact_numpy import TransientFastsimNumpy
    G, V0, dt = shear_modulus(210e9, 0.28), 10 / 3.6, 2e-5
    ref = ContactPatch(4.1e-3, 3.2e-3, 25.9e3, G, 0.28)
    c = ref.coefficients
    friction = FrictionLaw("falling-local", 0.45, 0.4, 0.6)
    split, held, same = (TransientFastsim(FastsimGrid(12, 16), friction, V0, ref.a)
                         for _ in range(3))
    twin = TransientFastsimNumpy(12, split.slip.shape[1], split.spacing)

    def patch(step):                           # (a, b, F3, xi, eta) at a (half) step
        if step < 300:                         # the patch shrinks to 0.37 a and regrows
            load = ref.F3 * (0.525 + 0.475 * math.cos(step / 3))
        else:                                  # and collapses: loss of contact
            load = ref.F3 * max(0.0, 1.0 + 1.3 * math.sin(step / 7))
        s = (load / ref.F3) ** (1 / 3)
        return ref.a * s, ref.b * s, load, 2e-4 + 1e-3 * math.cos(step / 4), \
            0.003 + 0.01 * math.sin(step / 5)

    args = (G, c.C11, c.C22, c.C23, 0.5, 2, friction.curve, V0)
    numpy_args = (G, c.C11, c.C22, c.C23, 0.5, 2, 0.45, 0.4, 0.6, V0)
    lost = no_mid = 0
    for step in range(600):
        end, mid = patch(step), patch(step - 0.5)
        lost += end[2] == 0.0
        no_mid += mid[2] == 0.0 < end[2]
        got = fastsim_transient_midpoint(*end, *mid, *args, split.grid.yn, False, split.spacing,
                                         dt, split.traction, split.slip, split.memory)
        want = twin.step_midpoint(end, mid, *numpy_args, dt)
        assert got == pytest.approx(want, rel=1e-9, abs=1e-6)
        if end[2] == 0.0:
            assert not split.traction.any() and not split.slip.any()
        a, b, F3, xi, eta = end                # one patch for both: the held-input law
        forces = fastsim_transient_forces(a, b, F3, G, c.C11, c.C22, c.C23, xi, eta,
                                          *args[4:], held.grid.yn, False, held.spacing, dt,
                                          held.traction, held.slip, held.memory)
        again = fastsim_transient_midpoint(*end, *end, *args, same.grid.yn, False,
                                           same.spacing, dt, same.traction, same.slip,
                                           same.memory)
        assert forces == again
    assert lost > 20 and no_mid > 0


def test_numba_cache_is_dropped_when_any_kernel_source_changes(tmp_path):
    """Numba's cache follows only the compiled function's own file: a kernel calling into
    an edited module must be recompiled, so every kernel cache goes when any source does."""
    from squeal_cli.kernels import _drop_stale_cache
    (tmp_path / "a.py").write_text("x = 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    (cache / "a.f-1.py311.nbi").write_text("old")
    _drop_stale_cache(tmp_path)
    assert not (cache / "a.f-1.py311.nbi").exists()       # no stamp yet: not trusted
    (cache / "a.f-1.py311.nbi").write_text("new")
    (cache / "a.f-1.py311.1.nbc").write_text("new")
    _drop_stale_cache(tmp_path)
    assert (cache / "a.f-1.py311.nbi").exists()           # sources unchanged: kept
    (tmp_path / "b.py").write_text("y = 2\n")               # another module changes
    _drop_stale_cache(tmp_path)
    assert not list(cache.glob("*.nb?"))
