"""``flexwing statics``: static equilibrium of the outer wing under its constant loads."""

from __future__ import annotations

import math

import click

from ..config import ConfigError, load_config
from . import echo_json, main, user_errors


def _pair(text: str, name: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 2 or not all(math.isfinite(v) for v in values):
        raise ConfigError(f"{name} = {text!r}: expected two finite numbers FX,FY in N, e.g. 0,-2.5")
    return values


@main.command(short_help="Static equilibrium of the outer wing under constant loads.")
@click.argument("model")
@click.option("--tip-force", default="0,0", show_default=True, metavar="FX,FY",
              help="dead force at the tip T [N], in the flapping plane (x span, y up)")
@click.option("--theta-deg", type=float, default=0.0, show_default=True,
              help="flapping angle at which the inner wing is held [deg]")
@click.option("--steps", type=int, default=10, show_default=True, help="load increments")
@click.option("--elements", type=int, help="override mesh.elements")
@click.option("--elastic", help="override simulation.elastic (paper | exact)")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE", help="override a config key")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object on stdout")
@user_errors
def statics(model, tip_force, theta_deg, steps, elements, elastic, sets, as_json):
    """Static equilibrium of MODEL's outer wing, clamped at the end of the inner wing, under
    gravity ([gravity]), the weight of its point masses, an optional tip force and, with
    [aero], the air of steady forward flight (the flapping stopped)."""
    from ..statics import StaticSolveError, static_solution

    fx, fy = _pair(tip_force, "--tip-force")
    if not math.isfinite(theta_deg):
        raise ConfigError(f"--theta-deg = {theta_deg}: must be a finite angle in degrees")
    if steps < 1:
        raise ConfigError(f"--steps = {steps}: must be an integer >= 1")
    overrides = list(sets)
    if elements is not None:
        overrides.append(f"mesh.elements={elements}")
    if elastic is not None:
        overrides.append(f"simulation.elastic={elastic}")
    config = load_config(model, overrides)
    wing = config.wing_model()
    theta = math.radians(theta_deg)
    try:
        sol = static_solution(wing, (fx, fy), steps=steps, gravity=config.gravity_field(),
                              theta=theta, aero=config.aero.resolve())
    except StaticSolveError as exc:
        click.echo(f"flexwing: error: {exc}", err=True)
        raise SystemExit(1) from None
    x0 = wing.span * math.cos(theta)
    y0 = wing.span * math.sin(theta)
    out = {
        "model": config.name,
        "elements": wing.elements,
        "elastic": wing.elastic,
        "theta_deg": theta_deg,
        "tip_force": [fx, fy],
        "gravity": config.gravity.acceleration,
        "tip_x": sol.tip_x,
        "tip_y": sol.tip_y,
        "tip_slope_rad": sol.tip_slope_rad,
        "tip_displacement_x": sol.tip_x - x0,
        "tip_displacement_y": sol.tip_y - y0,
        "iterations": sol.iterations,
    }
    air = config.aero.resolve()
    if air.active:
        out["air_force"] = list(sol.air_force)
    if as_json:
        echo_json(out)
        return
    click.echo(f"{config.name}: n_e = {wing.elements}, elastic = {wing.elastic}, "
               f"theta = {theta_deg:g} deg, tip force = ({fx:g}, {fy:g}) N, "
               f"gravity = {config.gravity.acceleration:g} m/s^2")
    click.echo(f"  tip      x = {sol.tip_x:.9g} m   y = {sol.tip_y:.9g} m   "
               f"slope = {sol.tip_slope_rad:.9g} rad")
    click.echo(f"  moved   dx = {out['tip_displacement_x']:.6g} m  dy = "
               f"{out['tip_displacement_y']:.6g} m   ({sol.iterations} Newton iterations)")
    if air.active:
        click.echo(f"  air at U = {air.forward_speed:g} m/s on the outer wing: "
                   f"F = ({sol.air_force[0]:.6g}, {sol.air_force[1]:.6g}) N")
