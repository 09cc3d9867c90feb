"""``squeal cea``: complex eigenvalue analysis of the points of a case."""

from __future__ import annotations

import json

import click
import numpy as np

from squeal_cli.analysis.cea import complex_eigenvalue_analysis, track_eigenvalues
from squeal_cli.analysis.cea_dynamic import TRANSIENT_LAWS, transient_eigenvalues
from squeal_cli.analysis.model import build_point_model
from squeal_cli.cli.options import case_argument, json_safe, reports_bad_input, set_option
from squeal_cli.errors import CaseError
from squeal_cli.plan import find_point, load_plan
from squeal_cli.sweep.store import write_cea_results

EXAMPLE = """Example:

\b
  squeal cea configs/cases/paper_case_a.yaml --point 20
  squeal cea configs/cases/paper_case_b.yaml --set friction.mu0=0.6 --json > cea.json
  squeal cea configs/cases/paper_case_a.yaml --point 20 --export-matrices point20.npz
  squeal cea configs/cases/paper_case_a.yaml --point 10 --set contact.I.creepage_lat=0.005 \\
      --set creep_force.linearisation=exact --set creep_force.exact_grid=16 \\
      --transient-patch exact-transient
"""


@click.command("cea", epilog=EXAMPLE)
@case_argument
@set_option
@click.option("--point", "point_ref", help="One point: its index in the plan or a prefix of its id.")
@click.option("-n", "n_show", type=click.IntRange(1, 200), default=None,
              help="Eigenvalues to show per point (default: analysis.cea.n_eigenvalues).")
@click.option("--json", "as_json", is_flag=True, help="Print the results as JSON.")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Write the eigenvalues of every point to this HDF5 results file.")
@click.option("--export-matrices", type=click.Path(dir_okay=False),
              help="With one point: write A, B, Gamma, A_tilde and their ingredients (.npz).")
@click.option("--track", "track_axis", metavar="AXIS",
              help="Follow the eigenvalues along this sweep axis (by eigenvector correlation) "
                   "and print their loci; the other axes must have one value (use --set).")
@click.option("--transient-patch", type=click.Choice(TRANSIENT_LAWS), default=None,
              help="With one point: recompute the least stable eigenvalues with each "
                   "contact's transient response at the mode's frequency (this law, at the "
                   "case's dt_s; exact-transient on creep_force.exact_grid) instead of the "
                   "steady slopes (docs/dynamics.md).")
@reports_bad_input
def cea(case, sets, point_ref, n_show, as_json, export_matrices, track_axis, output,
        transient_patch):
    """Complex eigenvalue analysis (paper Eqs. 22-31): which wheel modes the contact
    makes unstable, at what frequency, for each point of the case's sweep.

    An eigenvalue with a positive real part (growth rate) means the wheel can squeal at
    its frequency. Each is attributed to the wheel modes that dominate it.
    """
    plan = load_plan(case, sets)
    points = [find_point(plan, point_ref)] if point_ref else list(plan.points)
    if export_matrices and len(points) != 1:
        raise CaseError.single("--export-matrices", "needs a single point: add --point")
    if transient_patch and len(points) != 1:
        raise CaseError.single("--transient-patch", "needs a single point: add --point (it "
                                                    "costs seconds to minutes per point)")
    results = []
    for p in points:
        model = build_point_model(plan.loaded, p.case)
        result = complex_eigenvalue_analysis(model, p.case.creep_force.cea_law,
                                             p.case.analysis.cea.max_freq_hz,
                                             p.case.creep_force.n_strips,
                                             p.case.creep_force.traction_bound,
                                             p.case.creep_force.exact_grid)
        results.append((p, model, result))
    shown = n_show or plan.loaded.case.analysis.cea.n_eigenvalues
    transient = []
    if transient_patch:
        p, model, r = results[0]
        cf = p.case.creep_force
        transient = transient_eigenvalues(model, r, transient_patch,
                                          p.case.analysis.time_domain.dt_s,
                                          modes=min(3, shown), exact_grid=cf.exact_grid,
                                          n_strips=cf.n_strips, bound=cf.traction_bound,
                                          n_elements=cf.n_elements)
    if output:
        write_cea_results(output, plan, [(p, r) for p, _, r in results])
        if not as_json:
            click.echo(f"eigenvalues of {len(results)} point(s) written to {output}")
    if track_axis:
        _print_loci(plan, results, track_axis, shown, as_json)
        return
    if export_matrices:
        p, model, r = results[0]
        c = model.coupled
        np.savez(export_matrices, A=r.A, B=r.B, Gamma=r.Gamma, A_tilde=r.A_tilde,
                 omega_w=c.omega_w, zeta_w=c.zeta_w, Phi_w=c.Phi_w, omega_r=c.omega_r,
                 zeta_r=c.zeta_r, Phi_r=c.Phi_r, theta=c.theta,
                 k_H=np.array([lin.k_H for lin in r.linearisations]),
                 alpha=np.array([lin.alpha for lin in r.linearisations]),
                 beta=np.array([lin.beta for lin in r.linearisations]),
                 f0=np.array([lin.f0 for lin in r.linearisations]), V0=model.V0)
    if as_json:
        click.echo(json.dumps(json_safe({"case": plan.loaded.path, "points": [
            {"index": p.index, "point_id": p.point_id, "overrides": p.overrides,
             "params": p.params, "unstable": bool(r.unstable),
             "eigenvalues": [{"freq_hz": e.freq_hz, "real_per_s": e.growth_rate,
                              "damping_ratio": e.damping_ratio, "label": e.label,
                              "participation": [list(x) for x in e.participation]}
                             for e in r.eigenvalues[:shown]],
             **({"transient_patch": {"law": transient_patch, "eigenvalues": [
                 {"steady_freq_hz": t.steady.imag / (2 * np.pi), "steady_real_per_s": t.steady.real,
                  "freq_hz": t.freq_hz, "real_per_s": t.growth_rate, "iterations": t.iterations,
                  "converged": t.converged} for t in transient]}} if transient_patch else {})}
            for p, _, r in results]}), indent=2, allow_nan=False))
        return
    if len(results) == 1:
        p, model, r = results[0]
        click.echo(f"{plan.loaded.name}, point {p.index} ({p.short_id}): "
                   + ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                               for k, v in p.overrides.items()))
        for contact, lin in zip(model.contacts, r.linearisations):
            click.echo(f"  contact {contact.name} ({contact.zone}): F3 {contact.normal_load / 1e3:.1f} kN, "
                       f"a {contact.at_load.a * 1e3:.2f} mm, b {contact.at_load.b * 1e3:.2f} mm, "
                       f"k_H {lin.k_H:.3g} N/m, f0 = ({round(lin.f0[0]) + 0:.0f}, {round(lin.f0[1]) + 0:.0f}) N")
        click.echo(f"{'freq [Hz]':>10} {'Re [1/s]':>10} {'damping':>9}  wheel mode")
        for e in r.eigenvalues[:shown]:
            flag = "  << unstable" if e.growth_rate > 0 else ""
            click.echo(f"{e.freq_hz:10.1f} {e.growth_rate:10.2f} {e.damping_ratio:9.5f}  {e.label}{flag}")
        verdict = (f"UNSTABLE: {len(r.unstable)} eigenvalue(s) with positive real part, the "
                   f"least stable at {r.unstable[0].freq_hz:.0f} Hz ({r.unstable[0].label})"
                   if r.unstable else "stable: every eigenvalue has a negative real part")
        click.echo(verdict)
        if transient_patch:
            _print_transient(p, transient_patch, transient)
        if export_matrices:
            click.echo(f"matrices written to {export_matrices}")
        return
    click.echo(f"{plan.loaded.name}: {len(results)} points; least stable eigenvalue of each")
    names = [a.name for a in plan.axes]
    widths = [max(len(n), 8) for n in names]
    header = "  ".join(f"{n:>{w}}" for n, w in zip(names, widths))
    click.echo(f"{'#':>4}  {header}  {'freq [Hz]':>9} {'Re [1/s]':>9}  wheel mode")
    for p, _, r in results:
        e = r.eigenvalues[0]
        values = "  ".join(f"{p.overrides[n]:>{w}g}" if isinstance(p.overrides[n], (int, float))
                           else f"{p.overrides[n]:>{w}}" for n, w in zip(names, widths))
        flag = "  unstable" if e.growth_rate > 0 else ""
        click.echo(f"{p.index:>4}  {values}  {e.freq_hz:9.1f} {e.growth_rate:9.2f}  {e.label}{flag}")
    n_unstable = sum(1 for _, _, r in results if r.unstable)
    click.echo(f"{n_unstable} of {len(results)} points unstable")


def _print_transient(point, law, transient) -> None:
    """The least stable eigenvalues recomputed with the transient patch's response."""
    cf = point.case.creep_force
    where = (f"{cf.exact_grid}^2" if law == "exact-transient"
             else f"{cf.n_strips} x {cf.n_elements}")
    click.echo(f"with the transient patch ({law}, {where}, dt {point.case.analysis.time_domain.dt_s:g} s) "
               f"at each mode's frequency, from the steady CEA ({cf.cea_law} slopes):")
    click.echo(f"{'steady: freq [Hz]':>18} {'Re [1/s]':>9}  ->  {'freq [Hz]':>9} {'Re [1/s]':>9}")
    for t in transient:
        note = "" if t.converged else f"  (not converged in {t.iterations} iterations)"
        flag = "  << unstable" if t.growth_rate > 0 else ""
        click.echo(f"{t.steady.imag / (2 * np.pi):18.1f} {t.steady.real:9.2f}  ->  "
                   f"{t.freq_hz:9.1f} {t.growth_rate:9.2f}{flag}{note}")


def _print_loci(plan, results, axis, shown, as_json):
    names = [a.name for a in plan.axes]
    if axis not in names:
        raise CaseError.single("--track", f"'{axis}' is not a sweep axis of the case "
                                          f"({', '.join(names) or 'none'})")
    others = {n for n in names if n != axis
              and len({p.overrides[n] for p, _, _ in results}) > 1}
    if others:
        raise CaseError.single("--track", f"the axes {sorted(others)} have several values: fix "
                                          f"them with --set or --point to track along '{axis}'")
    ordered = sorted(results, key=lambda item: item[0].overrides[axis])
    values = [p.overrides[axis] for p, _, _ in ordered]
    loci = track_eigenvalues(values, [r for _, _, r in ordered])[:shown]
    if as_json:
        click.echo(json.dumps({"axis": axis, "values": values, "loci": [
            {"freq_hz": [v.imag / (2 * np.pi) for v in locus.eigenvalues],
             "real_per_s": [v.real for v in locus.eigenvalues], "labels": list(locus.labels)}
            for locus in loci]}, indent=2))
        return
    click.echo(f"{plan.loaded.name}: eigenvalue loci along {axis} (Re lambda [1/s], frequency "
               f"[Hz]), tracked by eigenvector correlation")
    click.echo(f"{axis:>30}  " + "  ".join(f"{v:>16g}" for v in values))
    for locus in loci:
        label = locus.labels[int(np.argmax([v.real for v in locus.eigenvalues]))]
        click.echo(f"{label[:30]:>30}  " + "  ".join(
            f"{v.real:>8.1f} {v.imag / (2 * np.pi):>7.0f}" for v in locus.eigenvalues))
