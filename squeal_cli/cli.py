"""The ``squeal`` command line: one click group; commands parse, call and print."""

from __future__ import annotations

import functools
import json
import math
import sys

import click

from squeal_cli import __version__
from squeal_cli.errors import EXIT_BAD_INPUT, CaseError
from squeal_cli.yamlsource import parse_scalar_text


def _reports_bad_input(func):
    """Turn a CaseError into its one-line messages on stderr and exit code 2."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except CaseError as exc:
            for problem in exc.problems:
                click.echo(f"error: {problem}", err=True)
            sys.exit(EXIT_BAD_INPUT)
    return wrapper


def _parse_sets(values: tuple[str, ...]) -> dict[str, object]:
    overrides = {}
    for item in values:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise CaseError.single("--set", f"expected KEY=VALUE, e.g. friction.mu0=0.3 "
                                            f"(got {item!r})")
        overrides[key.strip()] = (parse_scalar_text(text), text)
    return overrides


case_argument = click.argument("case")
set_option = click.option(
    "--set", "sets", multiple=True, metavar="KEY=VALUE",
    help="Override a case value by its dotted key, e.g. --set friction.mu0=0.3 (repeatable).")


def _load_plan(case: str, sets: tuple[str, ...]):
    from squeal_cli.config import load_case
    from squeal_cli.plan import build_plan
    return build_plan(load_case(case, _parse_sets(sets)))


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
             epilog="Example:\n\n\b\n  squeal validate configs/cases/paper_case_a.yaml\n"
                    "  squeal plan configs/cases/paper_case_b.yaml")
@click.version_option(__version__, "--version", prog_name="squeal")
def main():
    """Predict railway curve squeal: wheel/rail modal models, complex eigenvalue
    analysis and nonlinear time-domain simulation over parametric sweeps.

    A case file (YAML) describes the vehicle, track, wheel, contact points, friction and
    the sweep; see docs/case-files.md.
    """


@main.command(epilog="Example:\n\n\b\n  squeal validate configs/cases/paper_case_a.yaml\n"
                     "  squeal validate cases.yaml --set friction.mu0=0.3")
@case_argument
@set_option
@_reports_bad_input
def validate(case, sets):
    """Check a case file and every point of its sweep.

    Prints a one-line summary and exits 0, or prints each problem as
    FILE:LINE:COL: KEY: MESSAGE and exits 2.
    """
    plan = _load_plan(case, sets)
    click.echo(f"{case}: valid: {_case_summary(plan)}")


@main.command(epilog="Example:\n\n\b\n  squeal plan configs/cases/paper_case_b.yaml\n"
                     "  squeal plan configs/cases/paper_case_a.yaml --json > points.json")
@case_argument
@set_option
@click.option("--json", "as_json", is_flag=True, help="Print the points as JSON.")
@_reports_bad_input
def plan(case, sets, as_json):
    """Expand a case's sweep into points and print them with their ids.

    Each point shows the values of the sweep axes, the steady-state table entry it uses
    (* = friction coefficient not tabulated, nearest entry used), the number of active
    contact points and the normal loads.
    """
    the_plan = _load_plan(case, sets)
    if as_json:
        click.echo(json.dumps(_json_safe(_plan_json(the_plan)), indent=2, allow_nan=False))
        return
    click.echo(f"{the_plan.loaded.name}: {the_plan.describe()}")
    click.echo(_plan_table(the_plan))
    substituted = sorted({(p.case.friction.mu0, p.steady.table_mu0) for p in the_plan.points
                          if p.steady.mu0_substituted})
    if substituted:
        pairs = ", ".join(f"{mu:g} -> {table:g}" for mu, table in substituted)
        click.echo(f"* friction coefficient not in the steady-state table: nearest tabulated "
                   f"state used ({pairs}; steady_state.missing_mu0: nearest)")


def _case_summary(the_plan) -> str:
    case = the_plan.loaded.case
    analyses = []
    if case.analysis.cea.enabled:
        analyses.append("CEA")
    td = case.analysis.time_domain
    if td.enabled:
        analyses.append(f"time domain ({td.integrator}, dt {td.dt_s:g} s, {td.duration_s:g} s)")
    friction = case.friction
    law = (f"Polach falling friction (mu0 {friction.mu0:g}, A {friction.A:g}, "
           f"B {friction.B_s_per_m:g} s/m)" if friction.law == "polach"
           else f"constant friction (mu0 {friction.mu0:g})")
    return (f"{the_plan.loaded.name}: {case.wheel.side} wheel, {case.contact.n_points} contact "
            f"point{'s' if case.contact.n_points > 1 else ''}, {law}, {case.creep_force.law} "
            f"creep forces, {case.vehicle.speed_kmh:g} km/h; {the_plan.describe()}; analyses: "
            f"{', '.join(analyses) or 'none'}")


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _plan_table(the_plan) -> str:
    headers = ["#", "point_id", *[a.name for a in the_plan.axes], "steady state",
               "contacts", "F3 I [kN]", "F3 II [kN]"]
    rows = []
    for p in the_plan.points:
        contact = p.case.contact
        entry = p.steady.entry + ("*" if p.steady.mu0_substituted else "") or "-"
        rows.append([str(p.index), p.short_id, *[_fmt(p.overrides[a.name]) for a in the_plan.axes],
                     entry, str(contact.n_points), _fmt(contact.I.normal_load_kN),
                     _fmt(contact.II.normal_load_kN) if contact.II is not None else "-"])
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h)
              for i, h in enumerate(headers)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(headers, widths)).rstrip()]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    return "\n".join(lines)


def _json_safe(value):
    """Strict JSON: infinities as the strings "inf" / "-inf"."""
    if isinstance(value, float) and not math.isfinite(value):
        return "inf" if value > 0 else ("-inf" if value < 0 else "nan")
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _plan_json(the_plan) -> dict:
    points = []
    for p in the_plan.points:
        contact = p.case.contact.model_dump(exclude={"elastic"})
        points.append({
            "index": p.index,
            "point_id": p.point_id,
            "count": p.count,
            "overrides": p.overrides,
            "steady_state": {
                "entry": p.steady.entry or None,
                "table_mu0": p.steady.table_mu0,
                "mu0_substituted": p.steady.mu0_substituted,
                "contact_points_active": p.steady.contact_points_active,
                "from_table": list(p.steady.from_table),
                "notes": list(p.steady.notes),
            },
            "contact": contact,
        })
    return {
        "case": the_plan.loaded.path,
        "name": the_plan.loaded.name,
        "mode": the_plan.mode,
        "axes": [a.name for a in the_plan.axes],
        "count": len(the_plan.points),
        "merged_duplicates": the_plan.merged,
        "points": points,
    }


from squeal_cli.cli_contact import contact  # noqa: E402
from squeal_cli.cli_dynamics import rail_fit, wheel_import, wheel_modes  # noqa: E402

main.add_command(contact)
main.add_command(rail_fit)
main.add_command(wheel_modes)
main.add_command(wheel_import)

from squeal_cli.cli_cea import cea  # noqa: E402
from squeal_cli.cli_simulate import simulate  # noqa: E402

main.add_command(cea)
main.add_command(simulate)

from squeal_cli.cli_sweep import sweep, warmup  # noqa: E402

main.add_command(sweep)
main.add_command(warmup)

from squeal_cli.cli_report import report  # noqa: E402

main.add_command(report)

if __name__ == "__main__":  # pragma: no cover
    main()
