"""The report's section "The plant's friction: the LuGre validation experiments": the four
phenomena of Canudas de Wit, Olsson, Åström & Lischinsky (IEEE TAC 40(3), 1995) on the presets of
configs/lugre-1995/ with the 1995 parameter set, each judged by the stated criterion of
frictionlab.studies.lugre1995; the same experiments on every other friction model of the plant;
and the integrator and step each experiment needs, from the change of its measured quantity as
the step is halved.

The step rule, stated before the runs: an experiment's step is converged when halving it changes
the measured quantity by less than CONVERGED (relative); the table gives, per integrator, the
largest step studied from which on that holds.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from frictionlab.figures.friction import convergence_figure, critical_figure, validation_figure
from frictionlab.loop.run import Run
from frictionlab.model.registry import FRICTIONS
from frictionlab.report.context import Context
from frictionlab.report.markdown import code, num, table
from frictionlab.studies import lugre1995 as L

CONVERGED = 1e-4
INTEGRATORS = ("rk4", "heun", "euler")
# the step studies: experiment → (its preset's overrides, the steps [s], how they are set)
STEP_STUDIES = {
    "presliding": ((), (1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5), "substeps"),
    "frictional_lag": (L.lag_overrides(25.0), (1e-4, 5e-5, 2.5e-5, 1.25e-5), "substeps"),
    "breakaway": (L.ramp_overrides(50.0), (8e-5, 4e-5, 2e-5, 1e-5, 5e-6), "sample_time"),
    "stick_slip": ((), (1e-4, 5e-5, 2.5e-5, 1.25e-5, 6.25e-6), "substeps"),
}
QUANTITY = {
    "presliding": "tangent stiffness",
    "frictional_lag": "loop area at 25 rad/s",
    "breakaway": "break-away force at 50 N/s",
    "stick_slip": "peak sliding velocity in stick-slip",
}
PULL_BRACKET = (0.05, 1.0)  # [m/s] where v_crit is looked for
PULL_CHECKS = (0.5, 1.5)  # × v_crit: sticks below, slides above


def runner(ctx: Context, *model: str) -> Callable[..., Run]:
    """ctx.run on an experiment's preset with the plant's model replaced by `model` overrides."""
    return lambda key, *extra: ctx.run(L.PRESETS[key], *model, *extra)


def suite(ctx: Context, run: Callable[..., Run], plant_input_ok: bool, bisect: bool) -> dict:
    """The four experiments on one model: measures, verdicts, and what the figures draw."""
    out: dict = {}
    e1 = run("presliding")
    out["presliding"] = (L.presliding_verdict(e1), e1)
    if plant_input_ok:
        loops = [L.lag_loop(run("frictional_lag", *L.lag_overrides(w)), w) for w in L.OMEGAS]
        out["frictional_lag"] = (L.lag_verdict(loops), loops)
    forces = {r: L.breakaway_force(run("breakaway", *L.ramp_overrides(r))) for r in L.WIDE_RATES}
    out["breakaway"] = (L.breakaway_verdict(L.RATES, [forces[r] for r in L.RATES]), forces)
    e4 = run("stick_slip")
    if bisect and L.sticks(e4):
        pulls: dict[float, Run] = {}

        def at(velocity: float) -> Run:
            pulls[velocity] = run("stick_slip", *L.pull_overrides(velocity))
            return pulls[velocity]

        try:
            bracket = L.critical_velocity(at, *PULL_BRACKET)
        except ValueError:
            bracket = (math.nan, math.nan)
        crit = math.sqrt(bracket[0] * bracket[1])
        checks = {f: L.sticks(at(f * crit)) for f in PULL_CHECKS} if math.isfinite(crit) else {}
        out["stick_slip"] = (L.stick_slip_verdict(e4, bracket, checks), e4, pulls, crit)
    else:
        m = L.stick_slip(e4)
        verdict = L.Verdict(
            "stick-slip",
            "stick phases at the preset's v_p",
            f"{m.sticks} stick phases",
            False,
            {"sticks": m.sticks},
        )
        out["stick_slip"] = (verdict, e4, {}, math.nan)
    return out


def step_study(ctx: Context) -> dict[str, dict[str, tuple[list[float], list[float]]]]:
    """experiment → integrator → (steps, the measured quantity at each)."""
    measure = {
        "presliding": lambda r: L.presliding(r).stiffness,
        "frictional_lag": lambda r: L.lag_loop(r, 25.0).area,
        "breakaway": L.breakaway_force,
        "stick_slip": lambda r: L.stick_slip(r).peak_velocity,
    }
    out: dict[str, dict[str, tuple[list[float], list[float]]]] = {}
    for key, (extra, steps, how) in STEP_STUDIES.items():
        ts = ctx.scenario(L.PRESETS[key]).simulation.sample_time
        out[key] = {}
        for integrator in INTEGRATORS:
            values = []
            for h in steps:
                if how == "substeps":
                    setting = L.step_overrides(integrator, h, ts)
                else:  # the force ramp: the step is the sample, the force held over it
                    setting = (
                        f"simulation.integrator={integrator}",
                        f"simulation.sample_time={h!r}",
                    )
                run = ctx.run(L.PRESETS[key], *extra, *setting)
                values.append(measure[key](run) if not run.diverged else math.nan)
            out[key][integrator] = (list(steps), values)
    return out


def converged_from(steps: list[float], values: list[float]) -> str:
    """The largest step from which on every halving changes the quantity by < CONVERGED."""
    changes = L.changes(values)
    largest = "—"
    for i in range(len(changes) - 1, -1, -1):
        if not (math.isfinite(changes[i]) and changes[i] < CONVERGED):
            break
        largest = f"{steps[i]:.3g} s"
    return largest


def section(ctx: Context) -> str:
    lugre = suite(ctx, runner(ctx), True, True)
    base = ctx.scenario(L.PRESETS["presliding"]).plant.friction.model_dump()
    others = {}
    for kind in sorted(FRICTIONS):
        if kind == "lugre":
            continue
        model = FRICTIONS.get(kind)
        velocity_ok = not model.needs_force
        others[kind] = suite(ctx, runner(ctx, L.model_override(kind, base)), velocity_ok, True)
    steps = step_study(ctx)

    rows = []
    for key, name in (
        ("presliding", "presliding displacement"),
        ("frictional_lag", "frictional lag"),
        ("breakaway", "varying break-away force"),
        ("stick_slip", "stick-slip"),
    ):
        v = lugre[key][0]
        rows.append([name, v.claim, v.criterion, v.measured, f"**{v.word}**"])

    e1 = lugre["presliding"][1].signals
    loops = lugre["frictional_lag"][1]
    e4 = lugre["stick_slip"][1].signals
    late = e4["time"] >= 0.5 * e4["time"][-1]
    forces = lugre["breakaway"][1]
    fig1 = ctx.figure(
        "lugre-1995",
        validation_figure(
            {"LuGre": (e1["position"], e1["control"])},
            {f"{lp.omega:g} rad/s": (lp.velocity, lp.force) for lp in loops},
            {"LuGre": (list(forces), list(forces.values()))},
            {"LuGre": (e4["time"][late], e4["velocity"][late])},
            L.RATES,
        ),
    )
    all_models = {"lugre": lugre, **others}
    series = {}
    for kind, res in all_models.items():
        s1, s4 = res["presliding"][1].signals, res["stick_slip"][1].signals
        w = s4["time"] >= 0.5 * s4["time"][-1]
        lag = res.get("frictional_lag")
        series[kind] = (
            (s1["position"], s1["control"]),
            (lag[1][-1].velocity, lag[1][-1].force) if lag else None,
            (list(res["breakaway"][1]), list(res["breakaway"][1].values())),
            (s4["time"][w], s4["velocity"][w]),
        )
    fig2 = ctx.figure(
        "lugre-1995-models",
        validation_figure(
            {k: s[0] for k, s in series.items()},
            {f"{k} (25 rad/s)": s[1] for k, s in series.items() if s[1] is not None},
            {k: s[2] for k, s in series.items()},
            {k: s[3] for k, s in series.items()},
            L.RATES,
            reach=2.5 * lugre["presliding"][0].numbers["reach"],
        ),
    )
    pulls, crit = lugre["stick_slip"][2], lugre["stick_slip"][3]
    fig3 = (
        ctx.figure(
            "lugre-1995-vcrit",
            critical_figure(
                sorted(pulls), [L.stick_slip(pulls[p]).sticks for p in sorted(pulls)], crit
            ),
        )
        if pulls
        else None
    )
    fig4 = ctx.figure(
        "lugre-1995-steps",
        convergence_figure({QUANTITY[k]: v for k, v in steps.items()}),
    )

    model_rows = []
    for kind, res in all_models.items():
        p = res["presliding"][0].numbers
        equivalent = res["presliding"][1].scenario.plant.friction.lugre_equivalent()["sigma0"]
        ratio = p["stiffness"] / equivalent if equivalent else math.nan
        lag = res.get("frictional_lag")
        f = res["breakaway"][1]
        st = res["stick_slip"]
        model_rows.append(
            [
                code(kind),
                f"{num(ratio, 4)} × σ0; |y| ≤ {num(1e6 * p['reach'])} µm; {res['presliding'][0].word}",
                (
                    ", ".join(num(a) for a in lag[0].numbers["areas"]) + f"; {lag[0].word}"
                    if lag
                    else "— (a velocity drive has no applied force for its stick band)"
                ),
                ", ".join(num(f[r], 4) for r in (1.0, 10.0, 50.0, 1000.0))
                + f"; {res['breakaway'][0].word}",
                f"{st[0].numbers.get('sticks', 0)} sticks; v_crit "
                + (f"{num(st[3], 4)} m/s" if math.isfinite(st[3]) else "—")
                + f"; {st[0].word}",
            ]
        )

    step_rows = []
    for key, lines in steps.items():
        ts = ctx.scenario(L.PRESETS[key]).simulation
        preset = f"{ts.integrator} h = {ts.sample_time / ts.steps_per_sample:.3g} s"
        cells = [QUANTITY[key], preset]
        for integrator in INTEGRATORS:
            s, values = lines[integrator]
            changes = L.changes(values)
            cells.append(
                converged_from(s, values)
                + " ("
                + ", ".join("div." if not math.isfinite(c) else f"{c:.1e}" for c in changes)
                + ")"
            )
        step_rows.append(cells)

    wide = lugre["breakaway"][1]
    rising = [r for r in L.WIDE_RATES if r > max(L.RATES)]
    top = wide[max(L.RATES)]
    beyond = [wide[r] for r in rising]
    if all(f > top for f in beyond):
        trend = (
            "Beyond the 1995 range of force rates the break-away force rises again (the mass's "
            "inertia and the σ1 z' term take over once the presliding velocity γ/σ0 nears vs): "
        )
    elif all(f < top for f in beyond):
        trend = "Beyond the 1995 range of force rates the break-away force keeps falling: "
    else:
        trend = "Beyond the 1995 range of force rates the break-away force is not monotone: "
    # the plant vector's head [M, σ0, σ1, σ2, fc, fs, vs] (frictionlab.model.component.Friction)
    _, sigma0, _, _, fc, fs, vs = ctx.scenario(L.PRESETS["stick_slip"]).plant.friction.vector(1.0)[
        :7
    ]
    lag_drive = ctx.scenario(L.PRESETS["frictional_lag"]).controller.model_dump()
    lag_top = abs(lag_drive["points"][0][1]) + abs(lag_drive["amplitude"])  # [m/s]
    peak = L.stick_slip(lugre["stick_slip"][1]).peak_velocity  # [m/s]

    def relaxation(v: float) -> float:
        """λ = σ0 |v| / g(v) [1/s], the bristle's relaxation rate sliding at v."""
        return sigma0 * abs(v) / (fc + (fs - fc) * math.exp(-((v / vs) ** 2)))

    lam = relaxation(peak)
    parts = [
        "## The plant's friction: the LuGre validation experiments",
        "Canudas de Wit, Olsson, Åström & Lischinsky (IEEE TAC 40(3), 1995) chose the LuGre model for "
        "four phenomena and showed each on a unit mass with σ0 = 1e5 N/m, σ1 = √1e5 N s/m, "
        "σ2 = 0.4 N s/m, fc = 1 N, fs = 1.5 N, vs = 1 mm/s. The presets "
        + ", ".join(code(ctx.shown(ctx.preset(p))) for p in L.PRESETS.values())
        + " are those experiments as the open-loop drives of the plant (docs/model.md §11); the "
        "input laws are read from a public reconstruction of the paper, not from its figures "
        "(docs/friction.md says what is and is not verified). Each claim below is judged by the "
        "criterion beside it (frictionlab.studies.lugre1995), fixed before the runs.",
        table(
            ["phenomenon", "claim (1995)", "criterion", "measured (LuGre)", "verdict"],
            rows,
            "lllll",
        ),
        f"![the four phenomena on the LuGre plant]({fig1})",
        (
            trend
            + ", ".join(f"{num(wide[r], 4)} N at {r:g} N/s" for r in rising)
            + f" (against {num(top, 4)} N at {max(L.RATES):g} N/s); below that range, "
            + ", ".join(
                f"{num(wide[r], 4)} N at {r:g} N/s" for r in L.WIDE_RATES if r < min(L.RATES)
            )
            + "."
        ),
        "<br>".join(
            code(ctx.command(L.PRESETS[k], *extra))
            for k, extra in (
                ("presliding", ()),
                ("frictional_lag", L.lag_overrides(1.0)),
                ("breakaway", L.ramp_overrides(1.0)),
                ("stick_slip", ()),
            )
        ),
        "### Every friction model on the four experiments",
        "The same inputs and steps on each model of the plant (docs/model.md §10), its section "
        "built from the 1995 set (the keys it has; the elasto-plastic z_ba = fc/(2σ0), GMS with "
        "its 6 default elements and C = σ0 vs, Dahl α = 1, the static curve's ε = vs/100, "
        "Karnopp's band vs/10). Presliding: the tangent stiffness over the model's LuGre σ0 "
        "(Σ k_i for GMS) and |y|; lag: the loop areas at 1, 10, 25 rad/s [N m/s]; break-away: the "
        "force at 1, 10, 50 and 1000 N/s [N]; stick-slip: stick phases at 0.1 m/s and v_crit.",
        table(
            ["model", "presliding", "frictional lag", "break-away", "stick-slip"],
            model_rows,
            "lllll",
        ),
        f"![the four experiments on every friction model]({fig2})",
    ]
    if fig3:
        parts.append(f"![stick phases against the pull velocity, LuGre]({fig3})")
    parts += [
        "### Integrator and step",
        f"The 1995 stiffness σ0 = {sigma0:g} N/m makes the bristle relax at "
        f"λ = σ0|v|/g(v): {relaxation(lag_top):.2g} 1/s at the lag experiment's "
        f"{1e3 * lag_top:g} mm/s, {lam:.2g} 1/s at the stick-slip's peak speed "
        f"({num(peak, 3)} m/s, measured), so an explicit step must stay below 2/λ = "
        f"{2 / lam:.2g} s (Euler, Heun) or 2.785/λ = {2.785 / lam:.2g} s (RK4) once the mass "
        "slides. Each experiment's quantity at halved steps, "
        "per integrator (the step is the plant's h = Ts/substeps at the preset's Ts; for the force "
        f"ramp Ts = h itself, the force held over it). A step is converged from the largest h on "
        f"which every further halving changes the quantity by less than {CONVERGED:g}; the "
        "changes per halving are in brackets (div.: the run diverged).",
        table(["quantity", "preset"] + list(INTEGRATORS), step_rows, "llrrr"),
        f"![the change of each experiment's quantity as the step is halved]({fig4})",
    ]
    return "\n\n".join(parts)
