"""``squeal contact``: creep forces of one contact patch, an adhesion curve, the exact
theory's traction picture, a creepage history, or every law against the exact one.

The plot modules are imported only with --plot: matplotlib takes about a second to load."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import click
import numpy as np

from squeal_cli.contact.compare import compare_harmonic, compare_steady, compare_step
from squeal_cli.contact.exact import (DEFAULT_GRID, ExactNotConverged, TransientExact,
                                      steady_rolling)
from squeal_cli.contact.friction import FrictionLaw
from squeal_cli.contact.hertz import HertzGeometry, shear_modulus
from squeal_cli.contact.tangential import (LAWS, ContactPatch, FastsimGrid, creep_forces,
                                           polach_spin_warning, transient_build_up)

EXAMPLE = """Example:

\b
  squeal contact --a-mm 4.1 --b-mm 3.2 --load-kN 25.9 --eta 0.05 --mu0 0.45
  squeal contact --wheel-radius-mm 340 --wheel-transverse-radius-mm 1080 \\
      --rail-transverse-radius-mm 300 --contact-angle-deg 2.5 --load-kN 25.9 --eta 0.05 --json
  squeal contact --a-mm 4.1 --b-mm 3.2 --load-kN 25.9 --sweep-creepage eta \\
      --sweep-max 0.02 --plot adhesion.png
  squeal contact --a-mm 4.1 --b-mm 3.2 --load-kN 25.9 --eta 0.003 --law exact \\
      --friction constant --json --plot traction.png
  squeal contact --a-mm 4.1 --b-mm 3.2 --load-kN 25.9 --eta 0.004 --compare
  squeal contact --a-mm 4.1 --b-mm 3.2 --load-kN 25.9 --eta 0.004 --compare \\
      --harmonic-hz 535,1600
  squeal contact --a-mm 4.1 --b-mm 3.2 --load-kN 25.9 --law exact-transient \\
      --step-history creepages.csv --json

\b
--step-history FILE.csv: one row per time step, header dt_s,xi,eta,spin_per_m and
optionally load_kN (the normal load at the end of that step; default --load-kN).
"""

EXACT_LAWS = ("exact", "exact-transient")
HISTORY_COLUMNS = ("dt_s", "xi", "eta", "spin_per_m")

_CREEPAGES = {"xi": "xi", "eta": "eta", "spin": "phi"}


def _frequencies(ctx, param, value):
    """A comma-separated list of frequencies > 0 [Hz], or None."""
    if value is None:
        return None
    try:
        out = tuple(float(v) for v in value.split(","))
    except ValueError:
        raise click.BadParameter(f"expected frequencies in Hz separated by commas, not "
                                 f"{value!r}") from None
    if not out or not all(f > 0 and math.isfinite(f) for f in out):
        raise click.BadParameter(f"frequencies must be > 0 Hz, not {value!r}")
    return out


def _positive(ctx, param, value):
    if value is not None and not value > 0:
        raise click.BadParameter(f"must be > 0 (got {value:g})")
    return value


@click.command("contact", epilog=EXAMPLE)
@click.option("--a-mm", type=float, callback=_positive, help="Semi-axis along rolling [mm].")
@click.option("--b-mm", type=float, callback=_positive, help="Semi-axis across rolling [mm].")
@click.option("--wheel-radius-mm", type=float, callback=_positive,
              help="Wheel rolling radius [mm] (instead of --a-mm/--b-mm).")
@click.option("--wheel-transverse-radius-mm", type=float, default=math.inf, show_default=True,
              help="Wheel profile radius [mm]; convex > 0, concave < 0, inf straight.")
@click.option("--rail-transverse-radius-mm", type=float, help="Rail profile radius [mm].")
@click.option("--contact-angle-deg", type=float, default=0.0, show_default=True)
@click.option("--load-kN", "load_kN", type=float, required=True, callback=_positive,
              help="Normal load F3 [kN].")
@click.option("--E-GPa", "E_GPa", type=float, default=210.0, show_default=True, callback=_positive)
@click.option("--nu", type=click.FloatRange(0.0, 0.5, max_open=True), default=0.28,
              show_default=True, help="Poisson's ratio.")
@click.option("--xi", type=float, default=0.0, show_default=True, help="Longitudinal creepage.")
@click.option("--eta", type=float, default=0.0, show_default=True, help="Transverse creepage.")
@click.option("--spin-per-m", type=float, default=0.0, show_default=True, help="Spin [1/m].")
@click.option("--mu0", type=click.FloatRange(0.0, 2.0, min_open=True), default=0.45,
              show_default=True)
@click.option("--friction", type=click.Choice(["constant", "falling", "falling-local"]),
              default="falling", show_default=True, help="Friction law (Eq. 21).")
@click.option("--A", "A", type=click.FloatRange(0.0, 5.0), default=0.4, show_default=True,
              help="mu_inf / mu0 (> 1: rising friction, e.g. a friction modifier).")
@click.option("--B", "B", type=click.FloatRange(0.0), default=0.6, show_default=True,
              help="[s/m]")
@click.option("--speed-kmh", type=float, default=10.0, show_default=True, callback=_positive)
@click.option("--law", type=click.Choice((*LAWS, *EXACT_LAWS)),
              default="fastsim", show_default=True)
@click.option("--grid", type=click.IntRange(2, 400), default=None,
              help="FASTSIM: elements per strip and strips (default 25); exact: elements "
                   f"along each axis of the ellipse's bounding box (default {DEFAULT_GRID}).")
@click.option("--step-history", type=click.Path(exists=True, dir_okay=False),
              help="exact-transient: CSV of creepages per time step (see below).")
@click.option("--compare", is_flag=True,
              help="Every law on this patch with its error against the exact theory.")
@click.option("--harmonic-hz", "harmonic_hz", callback=_frequencies, metavar="F1,F2,...",
              help="With --compare: also the dynamic response at these frequencies [Hz], "
                   "transient FASTSIM against exact transient theory, to a sinusoidal "
                   "creepage (5 %) and normal load (5 %) about this state.")
@click.option("--sweep-creepage", type=click.Choice(sorted(_CREEPAGES)),
              help="Print an adhesion curve over this creepage (others held).")
@click.option("--sweep-max", type=float, default=0.02, show_default=True,
              help="Largest value of the swept creepage (from 0).")
@click.option("--sweep-points", type=click.IntRange(2, 2000), default=41, show_default=True)
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False),
              help="Write a PNG: the adhesion curve (--sweep-creepage), the laws' errors "
                   "(--compare --sweep-creepage) or the exact traction picture (--law exact).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def contact(a_mm, b_mm, wheel_radius_mm, wheel_transverse_radius_mm, rail_transverse_radius_mm,
            contact_angle_deg, load_kN, E_GPa, nu, xi, eta, spin_per_m, mu0, friction, A, B,
            speed_kmh, law, grid, step_history, compare, harmonic_hz, sweep_creepage, sweep_max,
            sweep_points, plot_path, as_json):
    """Creep forces on the wheel for one contact patch (creepage = (wheel - rail
    velocity) / V0, Eq. 19), or an adhesion curve like the paper's Fig. 6.

    Give the ellipse as --a-mm/--b-mm, or the radii (then a, b, C_H and k_H are
    computed by Hertz). fastsim-transient starts from a traction-free patch, rolls three
    patch lengths and reports the forces and the distance to 95 % of them; so does
    exact-transient, one element length per step, unless --step-history gives the steps.
    exact is Kalker's exact theory (the reference for the others).
    """
    E, F3, V0 = E_GPa * 1e9, load_kN * 1e3, speed_kmh / 3.6
    by_radii = wheel_radius_mm is not None
    if by_radii == (a_mm is not None or b_mm is not None):
        raise click.UsageError("give either --a-mm and --b-mm, or --wheel-radius-mm with "
                               "--rail-transverse-radius-mm")
    result: dict = {}
    if by_radii:
        if rail_transverse_radius_mm is None:
            raise click.UsageError("--wheel-radius-mm needs --rail-transverse-radius-mm")
        try:
            geometry = HertzGeometry.from_radii(
                wheel_radius_mm * 1e-3, wheel_transverse_radius_mm * 1e-3,
                rail_transverse_radius_mm * 1e-3, math.radians(contact_angle_deg), E, nu)
        except ValueError as exc:
            raise click.UsageError(str(exc)) from None
        hertz = geometry.at_load(F3)
        a, b = hertz.a, hertz.b
        result.update(a_m=a, b_m=b, C_H=hertz.C_H, k_H=hertz.k_H, approach_m=hertz.approach,
                      max_pressure_Pa=hertz.max_pressure)
    else:
        if a_mm is None or b_mm is None:
            raise click.UsageError("give both --a-mm and --b-mm")
        a, b = a_mm * 1e-3, b_mm * 1e-3
        hertz = HertzGeometry.from_semi_axes(a, b, F3, E, nu).at_load(F3)
        result.update(a_m=a, b_m=b, C_H=hertz.C_H, k_H=hertz.k_H, approach_m=hertz.approach,
                      max_pressure_Pa=hertz.max_pressure)
    G = shear_modulus(E, nu)
    patch = ContactPatch(a, b, F3, G, nu)
    coeff = patch.coefficients
    mesh = FastsimGrid(grid or 25, grid or 25)
    n_exact = grid or DEFAULT_GRID
    if step_history and law != "exact-transient":
        raise click.UsageError("--step-history needs --law exact-transient")
    if sweep_creepage and law == "exact-transient":
        raise click.UsageError("--sweep-creepage with exact-transient: the steady curve is "
                               "--law exact")
    if law == "polach" and friction == "falling-local":
        raise click.UsageError("--friction falling-local needs a FASTSIM law (Polach has no "
                               "elements)")
    law_friction = FrictionLaw(friction, mu0, A, B)
    if harmonic_hz and (not compare or sweep_creepage):
        raise click.UsageError("--harmonic-hz needs --compare (one state, no --sweep-creepage)")
    if compare:
        try:
            _compare(patch, xi, eta, spin_per_m, law_friction, V0, n_exact, mesh, sweep_creepage,
                     sweep_max, sweep_points, plot_path, as_json, result, harmonic_hz or ())
        except ExactNotConverged as exc:
            raise click.ClickException(str(exc)) from None
        return
    if step_history:
        _history(Path(step_history), patch, law_friction, V0, n_exact, as_json, result)
        return

    def forces(fr, x, e, p):
        if law == "fastsim-transient":
            f, distance = transient_build_up(patch, x, e, p, fr, V0, mesh)
            return f, distance
        if law == "exact":
            return _exact(patch, x, e, p, fr, V0, n_exact), None
        if law == "exact-transient":
            response = compare_step(patch, x, e, p, fr, V0, 2 * patch.a / n_exact, n_exact,
                                    rolled_lengths=3.0)[1]
            distance, F1, F2 = response.history
            return _Forces(F1[-1], F2[-1], None), response.distance_95
        return creep_forces(law, patch, x, e, p, fr, V0, mesh), None

    result.update(law=law, friction=friction, F3_N=F3, mu0=mu0, V0_m_per_s=V0,
                  C11=coeff.C11, C22=coeff.C22, C23=coeff.C23)
    if law == "polach":
        warning = polach_spin_warning(patch, xi, eta, spin_per_m)
        if warning:
            click.echo(f"warning: {warning}", err=True)
    if sweep_creepage is None:
        try:
            f, distance = forces(law_friction, xi, eta, spin_per_m)
        except ExactNotConverged as exc:
            raise click.ClickException(str(exc)) from None
        mu = law_friction.coefficient(V0 * math.hypot(xi, eta))
        result.update(xi=xi, eta=eta, spin_per_m=spin_per_m, F1_N=f.F1, F2_N=f.F2,
                      M3_Nm=f.M3, mu=mu, F_over_muF3=math.hypot(f.F1, f.F2) / (mu * F3))
        if distance is not None:
            result["build_up_distance_m"] = distance
        solution = getattr(f, "solution", None)
        if solution is not None:
            result.update(grid=n_exact, adhesion_fraction=solution.adhesion_fraction,
                          iterations=solution.iterations,
                          linear_iterations=solution.linear_iterations,
                          residual=solution.residual)
            if plot_path:
                from squeal_cli.report.traction import plot_traction
                plot_traction(plot_path, solution, "bound mu p_n",
                              f"exact: a = {a * 1e3:.2f} mm, b = {b * 1e3:.2f} mm, F3 = "
                              f"{load_kN:g} kN, xi = {xi:g}, eta = {eta:g}, spin = "
                              f"{spin_per_m:g} 1/m, {friction} mu0 = {mu0:g}")
        elif plot_path:
            raise click.UsageError("--plot needs --sweep-creepage, --compare --sweep-creepage "
                                   "or --law exact")
        if as_json:
            click.echo(json.dumps(result, indent=2))
            return
        _print_single(result)
        if solution is not None and plot_path:
            click.echo(f"plot written to {plot_path}")
        return

    values = np.linspace(0.0, sweep_max, sweep_points)
    laws = {"constant friction": FrictionLaw("constant", mu0)}
    if friction != "constant":
        laws[f"{friction} friction (A={A:g}, B={B:g} s/m)"] = law_friction
    curves = {}
    for name, fr in laws.items():
        f1, f2 = [], []
        for v in values:
            args = {"xi": xi, "eta": eta, "phi": spin_per_m}
            args[_CREEPAGES[sweep_creepage]] = v
            try:
                f, _ = forces(fr, args["xi"], args["eta"], args["phi"])
            except ExactNotConverged as exc:
                raise click.ClickException(str(exc)) from None
            f1.append(f.F1 / F3)
            f2.append(f.F2 / F3)
        curves[name] = (np.array(f1), np.array(f2))
    if plot_path:
        from squeal_cli.report.adhesion import plot_adhesion_curve
        title = (f"{law}: a = {a * 1e3:.2f} mm, b = {b * 1e3:.2f} mm, F3 = {load_kN:g} kN\n"
                 f"mu0 = {mu0:g}, V0 = {speed_kmh:g} km/h, "
                 f"{held_creepages(sweep_creepage, xi, eta, spin_per_m)}")
        plot_adhesion_curve(plot_path, sweep_creepage, values, curves, title)
    if as_json:
        result["sweep"] = {"creepage": sweep_creepage, "values": values.tolist(),
                           "curves": {k: {"F1_over_F3": v[0].tolist(), "F2_over_F3": v[1].tolist()}
                                      for k, v in curves.items()}}
        click.echo(json.dumps(result, indent=2))
        return
    names = list(curves)
    header = f"{sweep_creepage:>10}" + "".join(f"  {'F1/F3':>9} {'F2/F3':>9}" for _ in names)
    click.echo(f"{law}: a = {a * 1e3:.3f} mm, b = {b * 1e3:.3f} mm, F3 = {load_kN:g} kN")
    click.echo("columns: " + "; ".join(f"{i + 1}: {n}" for i, n in enumerate(names)))
    click.echo(header)
    for i, v in enumerate(values):
        row = f"{v:10.5g}" + "".join(f"  {curves[n][0][i]:9.4f} {curves[n][1][i]:9.4f}"
                                     for n in names)
        click.echo(row)
    if plot_path:
        click.echo(f"plot written to {plot_path}")


def held_creepages(swept: str, xi: float, eta: float, spin_per_m: float) -> str:
    """'held: xi = 0, spin = -0.07 1/m': the creepages an adhesion curve holds (not the
    swept one)."""
    values = {"xi": f"xi = {xi:g}", "eta": f"eta = {eta:g}", "spin": f"spin = {spin_per_m:g} 1/m"}
    return "held: " + ", ".join(v for k, v in values.items() if k != swept)


def _print_single(r: dict) -> None:
    click.echo(f"contact patch: a = {r['a_m'] * 1e3:.3f} mm (rolling), b = {r['b_m'] * 1e3:.3f} mm,"
               f" F3 = {r['F3_N'] / 1e3:g} kN")
    if "approach_m" in r:
        click.echo(f"Hertz: approach {r['approach_m'] * 1e6:.2f} um, C_H = {r['C_H']:.4g} N/m^1.5,"
                   f" k_H = {r['k_H']:.4g} N/m, p0 = {r['max_pressure_Pa'] / 1e6:.0f} MPa")
    click.echo(f"Kalker: C11 = {r['C11']:.3f}, C22 = {r['C22']:.3f}, C23 = {r['C23']:.3f}")
    click.echo(f"creepages: xi = {r['xi']:g}, eta = {r['eta']:g}, spin = {r['spin_per_m']:g} 1/m;"
               f" {r['friction']} friction, mu = {r['mu']:.4f}")
    click.echo(f"{r['law']}: F1 = {r['F1_N']:.1f} N, F2 = {r['F2_N']:.1f} N "
               f"(F1/F3 = {r['F1_N'] / r['F3_N']:.4f}, F2/F3 = {r['F2_N'] / r['F3_N']:.4f}, "
               f"|F|/(mu F3) = {r['F_over_muF3']:.4f})")
    if r.get("M3_Nm") is not None:
        click.echo(f"spin moment M3 = {r['M3_Nm']:.3f} N m")
    if "adhesion_fraction" in r:
        click.echo(f"exact ({r['grid']} x {r['grid']}): adhesion {100 * r['adhesion_fraction']:.1f} %"
                   f" of the contact, {r['iterations']} Newton / {r['linear_iterations']} GMRES "
                   f"iterations, residual {r['residual']:.1e}")
    if "build_up_distance_m" in r:
        click.echo(f"transient: 95 % of the force after rolling {r['build_up_distance_m'] * 1e3:.2f} mm"
                   f" (patch length 2a = {2 * r['a_m'] * 1e3:.2f} mm)")


class _Forces:
    """Forces of the exact law with its solution attached (for --json and --plot)."""

    def __init__(self, F1, F2, M3, solution=None):
        self.F1, self.F2, self.M3, self.solution = float(F1), float(F2), M3, solution


def _exact(patch, xi, eta, phi, friction, V0, n):
    try:
        s = steady_rolling(patch, xi, eta, phi, friction, V0, n=n)
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    return _Forces(s.F1, s.F2, s.M3, s)


def _read_history(path: Path, default_load_kN: float):
    """Rows (dt [s], xi, eta, spin [1/m], load [N]) of a --step-history CSV."""
    with path.open(newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in HISTORY_COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise click.UsageError(f"{path}: missing column(s) {', '.join(missing)}; expected "
                                   f"a header {','.join(HISTORY_COLUMNS)}[,load_kN]")
        rows = []
        for line, row in enumerate(reader, start=2):
            try:
                values = [float(row[c]) for c in HISTORY_COLUMNS]
                load = float(row["load_kN"]) if row.get("load_kN") not in (None, "") \
                    else default_load_kN
            except (TypeError, ValueError):
                raise click.UsageError(f"{path}:{line}: expected numbers in "
                                       f"{','.join(HISTORY_COLUMNS)}[,load_kN]") from None
            if not values[0] > 0 or not load > 0:
                raise click.UsageError(f"{path}:{line}: dt_s and load_kN must be > 0")
            rows.append((*values, load * 1e3))
    if not rows:
        raise click.UsageError(f"{path}: no steps")
    return rows


def _history(path, patch, friction, V0, n, as_json, result):
    """exact-transient through the steps of a CSV; the force history."""
    rows = _read_history(path, patch.F3 / 1e3)
    capacity = max(1.0, max(r[4] for r in rows) / patch.F3) ** (1.0 / 3.0) * (1 + 1e-9)
    contact = TransientExact(friction, V0, patch.a, patch.b, n=n, capacity=capacity)
    history = []
    t = 0.0
    for dt, x, e, p, load in rows:
        try:
            s = contact.step(patch.at_load(load), x, e, p, dt)
        except ExactNotConverged as exc:
            raise click.ClickException(f"{path}: step at t = {t + dt:g} s: {exc}") from None
        except ValueError as exc:
            raise click.UsageError(f"{path}: {exc}") from None
        t += dt
        history.append({"t_s": t, "xi": x, "eta": e, "spin_per_m": p, "load_N": load,
                        "F1_N": s.F1, "F2_N": s.F2, "M3_Nm": s.M3,
                        "adhesion_fraction": s.adhesion_fraction, "iterations": s.iterations,
                        "residual": s.residual})
    result.update(law="exact-transient", grid=n, history=history)
    if as_json:
        click.echo(json.dumps(result, indent=2))
        return
    click.echo(f"exact-transient ({n} x {n}), {len(history)} steps from {path}:")
    click.echo(f"{'t [s]':>12} {'xi':>9} {'eta':>9} {'spin':>8} {'F3 [kN]':>8} {'F1 [N]':>10} "
               f"{'F2 [N]':>10} {'adhesion':>9}")
    for h in history:
        click.echo(f"{h['t_s']:12.6g} {h['xi']:9.4g} {h['eta']:9.4g} {h['spin_per_m']:8.3g} "
                   f"{h['load_N'] / 1e3:8.3g} {h['F1_N']:10.1f} {h['F2_N']:10.1f} "
                   f"{h['adhesion_fraction']:9.3f}")


def _compare(patch, xi, eta, phi, friction, V0, n, mesh, sweep_creepage, sweep_max,
             sweep_points, plot_path, as_json, result, frequencies=()):
    """Every law against the exact one: one patch (a step of its creepage, and the dynamic
    response at ``frequencies``), or a sweep."""
    mu_f3 = friction.coefficient(V0 * math.hypot(xi, eta)) * patch.F3
    if sweep_creepage is None:
        exact, rows = compare_steady(patch, xi, eta, phi, friction, V0, n, mesh)
        steps = compare_step(patch, xi, eta, phi, friction, V0, 2 * patch.a / n, n, mesh)
        creepage = "eta" if eta != 0.0 or xi == 0.0 else "xi"
        dynamic = [(signal, compare_harmonic(patch, xi, eta, phi, friction, V0, f, signal,
                                             n_exact=n, fastsim_grid=mesh))
                   for signal in (creepage, "load") for f in frequencies]
        result.update(xi=xi, eta=eta, spin_per_m=phi, grid=n,
                      adhesion_fraction=exact.adhesion_fraction,
                      laws=[{"law": r.law, "F1_N": r.F1, "F2_N": r.F2,
                             "error_over_muF3": r.error_over_muF3,
                             "magnitude_error": r.magnitude_error} for r in rows],
                      step_response={"rolled_per_step_m": 2 * patch.a / n,
                                     "laws": [{"law": r.law, "first_step_N": r.first_step,
                                               "final_N": r.final,
                                               "distance_95_m": r.distance_95}
                                              for r in steps]})
        if dynamic:
            result["dynamic_response"] = [
                {"input": signal, "frequency_Hz": c.fast.frequency,
                 "fastsim_transient": [c.fast.transfer.real, c.fast.transfer.imag],
                 "exact_transient": [c.exact.transfer.real, c.exact.transfer.imag],
                 "amplitude_error": c.amplitude_error, "phase_error_deg": c.phase_error_deg,
                 "scale_error": c.scale_error}
                for signal, c in dynamic]
        if plot_path:
            raise click.UsageError("--compare --plot needs --sweep-creepage")
        if as_json:
            click.echo(json.dumps(result, indent=2))
            return
        click.echo(f"patch a = {patch.a * 1e3:.3f} mm, b = {patch.b * 1e3:.3f} mm, F3 = "
                   f"{patch.F3 / 1e3:g} kN; xi = {xi:g}, eta = {eta:g}, spin = {phi:g} 1/m; "
                   f"{friction.kind} friction; exact on {n} x {n}, adhesion "
                   f"{100 * exact.adhesion_fraction:.1f} %")
        click.echo(f"{'law':<20}{'F1 [N]':>10}{'F2 [N]':>10}{'|F|/muF3':>10}"
                   f"{'error/muF3':>12}{'|F| error':>11}")
        for r in rows:
            if r.F1 is None:
                click.echo(f"{r.law:<20}{'(not for local friction)':>53}")
                continue
            click.echo(f"{r.law:<20}{r.F1:10.1f}{r.F2:10.1f}{math.hypot(r.F1, r.F2) / mu_f3:10.4f}"
                       f"{r.error_over_muF3:12.4f}{100 * r.magnitude_error:10.1f}%")
        click.echo(f"step of the creepage from a traction-free patch, rolling "
                   f"{2 * patch.a / n * 1e3:.4g} mm per step:")
        for r in steps:
            click.echo(f"  {r.law:<18} first step {r.first_step:9.1f} N, final {r.final:9.1f} N, "
                       f"95 % after {r.distance_95 / patch.a:.2f} a")
        if dynamic:
            column = "F1" if creepage == "xi" else "F2"
            click.echo(f"dynamic response of {column} to a sinusoidal {creepage} (5 %) and of F2 "
                       f"to the load (5 %), transient FASTSIM against exact transient (dt 5 us; "
                       f"|H| per unit input; error on the scale muF3/{creepage} or muF3):")
            click.echo(f"  {'input':<6}{'f [Hz]':>8}{'|H| fast':>12}{'|H| exact':>12}"
                       f"{'amplitude':>11}{'phase':>9}{'on scale':>10}")
            for signal, c in dynamic:
                click.echo(f"  {signal:<6}{c.fast.frequency:8.0f}{abs(c.fast.transfer):12.4g}"
                           f"{abs(c.exact.transfer):12.4g}{100 * c.amplitude_error:+10.1f}%"
                           f"{c.phase_error_deg:+8.1f}°{c.scale_error:10.3f}")
        return
    values = np.linspace(0.0, sweep_max, sweep_points)
    forces = {}
    for v in values:
        args = {"xi": xi, "eta": eta, "spin": phi}
        args[sweep_creepage] = v
        _, rows = compare_steady(patch, args["xi"], args["eta"], args["spin"], friction, V0, n,
                                 mesh)
        for r in rows:
            if r.F1 is not None:
                forces.setdefault(r.law, ([], []))
                forces[r.law][0].append(r.F1)
                forces[r.law][1].append(r.F2)
    result.update(grid=n, sweep={"creepage": sweep_creepage, "values": values.tolist(),
                                 "laws": {k: {"F1_N": v[0], "F2_N": v[1]}
                                          for k, v in forces.items()}})
    if plot_path:
        from squeal_cli.report.traction import plot_law_comparison
        plot_law_comparison(plot_path, sweep_creepage, values, forces, "exact", mu_f3,
                            f"a = {patch.a * 1e3:.2f} mm, b = {patch.b * 1e3:.2f} mm, F3 = "
                            f"{patch.F3 / 1e3:g} kN, {friction.kind} friction, exact on {n} x {n}")
    if as_json:
        click.echo(json.dumps(result, indent=2))
        return
    names = [k for k in forces if k != "exact"]
    ref = np.hypot(*np.asarray(forces["exact"]))
    click.echo(f"|F|/(mu F3) of each law and its error |F - F_exact|/(mu F3) over "
               f"{sweep_creepage}")
    click.echo(f"{sweep_creepage:>10}{'exact':>9}" + "".join(f"{k:>22}" for k in names))
    for i, v in enumerate(values):
        cells = ""
        for k in names:
            F1, F2 = forces[k][0][i], forces[k][1][i]
            err = math.hypot(F1 - forces["exact"][0][i], F2 - forces["exact"][1][i]) / mu_f3
            cells += f"{math.hypot(F1, F2) / mu_f3:12.4f} ({err:6.4f})"
        click.echo(f"{v:10.5g}{ref[i] / mu_f3:9.4f}{cells}")
    if plot_path:
        click.echo(f"plot written to {plot_path}")
