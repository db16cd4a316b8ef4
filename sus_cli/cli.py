"""The `sus` command line: thin typer commands over the sus_cli API.

Results go to stdout, diagnostics to stderr, so ``--json`` output pipes cleanly.
Every user error is one line on stderr and exit code 1 (``--debug`` shows the
traceback).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
import typer.core

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode="rich",
                  help="Model the suspensions of gravitational-wave detectors from a YAML model: "
                       "equilibrium, normal modes, transfer functions, thermal noise, 3-D pictures "
                       "and state-space export.\n\n"
                       "Example: [bold]sus modes quad[/bold]")

ModelArg = Annotated[str, typer.Argument(help="Model file (.yaml) or bundled model name (quad, toy).",
                                         show_default=True)]
SetOpt = Annotated[Optional[list[str]], typer.Option(
    "--set", metavar="NAME=VALUE", help="Override a parameter (repeatable); dependants are re-evaluated.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object to stdout.")]
WithoutOpt = Annotated[Optional[list[str]], typer.Option(
    "--without", metavar="TERM", help="Switch off for this run: torsion, bending, losses, dampers or "
                                      "couplings (repeatable).")]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show a traceback on errors.")]


def _stderr():
    from rich.console import Console

    return Console(stderr=True)


def _run(debug: bool, job):
    from .errors import SusError

    try:
        return job()
    except SusError as exc:
        if debug:
            raise
        print(f"error: {exc}", file=sys.stderr)
        raise typer.Exit(1) from None


def _load(model: str, sets, without=None):
    from .api import load_model
    from .model.parameters import parse_assignments

    loaded = load_model(model, overrides=parse_assignments(sets or []), without=tuple(without or ()))
    if loaded.compiled.unsupported:
        print(f"warning: {loaded.compiled.file}: no elastic path to the support for bodies "
              f"{', '.join(loaded.compiled.unsupported)}: held at nominal; their modes are zero (free) modes",
              file=sys.stderr)
    return loaded


def _print_json(data):
    sys.stdout.write(json.dumps(data, indent=2) + "\n")


@app.command(epilog="Example: sus modes quad --set m3=40 --threshold 0.3\n\n"
                    "Example: sus modes quad --shape 1   (mode 1 per body and DOF)")
def modes(model: ModelArg = "quad", set_: SetOpt = None, without: WithoutOpt = None,
          threshold: Annotated[float, typer.Option(help="Show coordinates with |amplitude| above this "
                                                        "in the type column.")] = 0.3,
          shape: Annotated[Optional[int], typer.Option("--shape", help="Print mode N's shape as a "
              "body × DOF table (seed 000's pretty[]).")] = None,
          body_fixed: Annotated[bool, typer.Option("--body-fixed", help="With --shape: rotations about "
              "each body's own axes (seed 001's e2ni) instead of Euler-angle increments.")] = False,
          json_: JsonOpt = False, debug: DebugOpt = False):
    """Normal modes about the static equilibrium: frequency, Q, dilution and dominant coordinates."""
    from .report import tables

    def job():
        from .errors import UsageError

        loaded = _load(model, set_, without)
        result = loaded.modes()
        if shape is not None:
            if not 1 <= shape <= len(result):
                raise UsageError(f"--shape must be between 1 and {len(result)} (got {shape})")
            if json_:
                _print_json(tables.shape_dict(loaded, result[shape - 1], body_fixed))
            else:
                from rich.console import Console

                Console().print(tables.shape_table(loaded, result[shape - 1], body_fixed))
            return
        if json_:
            _print_json(tables.modes_dict(loaded, result, threshold))
        else:
            from rich.console import Console

            Console().print(tables.modes_table(loaded, result, threshold))

    _run(debug, job)


@app.command(epilog="Example: sus equilibrium quad --json")
def equilibrium(model: ModelArg = "quad", set_: SetOpt = None, without: WithoutOpt = None, json_: JsonOpt = False, debug: DebugOpt = False):
    """Static equilibrium: coordinates, float positions, wire tensions and residual forces."""
    from .report import tables

    def job():
        loaded = _load(model, set_, without)
        eq = loaded.equilibrium()
        if json_:
            _print_json(tables.equilibrium_dict(loaded, eq))
        else:
            from rich.console import Console

            console = Console()
            parts, footer = tables.equilibrium_tables(loaded, eq)
            for part in parts:
                console.print(part)
            console.print(footer)

    _run(debug, job)


@app.command(epilog="Example: sus validate models/quad.yaml")
def validate(model: ModelArg = "quad", set_: SetOpt = None, without: WithoutOpt = None, json_: JsonOpt = False, debug: DebugOpt = False):
    """Parse, validate and compile a model; print a one-screen summary or the error."""
    from .report import tables

    def job():
        from .errors import ModelError

        try:
            loaded = _load(model, set_, without)
        except ModelError as exc:
            if not exc.others:
                raise
            # every schema error, one line each, in file order
            for error in sorted([exc, *exc.others], key=lambda e: (e.line or 0, e.column or 0)):
                print(f"error: {error}", file=sys.stderr)
            raise typer.Exit(1) from None
        data, rows = tables.summary(loaded)
        if json_:
            _print_json(data)
            return
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"{data['model']} ({data['file']}): valid", show_header=False)
        table.add_column(style="bold")
        table.add_column()
        for key, value in rows:
            table.add_row(key, value)
        Console().print(table)

    _run(debug, job)


FminOpt = Annotated[float, typer.Option("--fmin", help="Lowest frequency, Hz.")]
FmaxOpt = Annotated[float, typer.Option("--fmax", help="Highest frequency, Hz.")]
PointsOpt = Annotated[int, typer.Option("--points", help="Number of log-spaced frequencies.")]
CsvOpt = Annotated[Optional[Path], typer.Option("--csv", help="Write one row per frequency to this CSV file.")]
PlotOpt = Annotated[Optional[Path], typer.Option("--plot", help="Write a plot (.png or .pdf).")]


def _check_plot_path(path):
    from .errors import UsageError

    if path is not None and path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise UsageError(f"--plot {path}: use a .png, .pdf or .svg file name")


@app.command(epilog="Example: sus tf quad --in x00 --out x3 --plot tf.png\n\n"
                    "Example: sus tf toy --in 'zU - zL' --out zL --out pitchL --json")
def tf(model: ModelArg = "quad",
       inputs: Annotated[Optional[list[str]], typer.Option("--in", help="Input: a support coordinate "
           "(displacement), a body coordinate (force/torque), an actuator or a linear combination "
           "('zIM - zIRM'). Repeatable.")] = None,
       outputs: Annotated[Optional[list[str]], typer.Option("--out", help="Output coordinate or linear "
           "combination, or a reaction force on the support (F_x00 ...). Repeatable.")] = None,
       fmin: FminOpt = 0.01, fmax: FmaxOpt = 100.0, points: PointsOpt = 1000,
       set_: SetOpt = None, without: WithoutOpt = None, json_: JsonOpt = False, csv: CsvOpt = None, plot: PlotOpt = None,
       debug: DebugOpt = False):
    """Transfer functions from inputs to outputs, with every loss and damper (complex K(f))."""
    def job():
        from .errors import UsageError
        from .analysis.response import Dynamics, frequencies

        if not inputs or not outputs:
            raise UsageError("give at least one --in and one --out (e.g. --in x00 --out x3)")
        _check_plot_path(plot)
        f = frequencies(fmin, fmax, points)
        loaded = _load(model, set_, without)
        dyn = Dynamics(loaded)
        ins = [dyn.input(t) for t in inputs]
        outs = [dyn.output(t) for t in outputs]
        with _progress(f"solving {points} frequencies"):
            H = dyn.transfer(ins, outs, f)
        responses = [{"input": i.label, "output": o.label, "unit": f"{o.unit}/{i.unit}",
                      "value": H[:, a, b]} for b, i in enumerate(ins) for a, o in enumerate(outs)]
        if csv is not None:
            header = ["frequency_Hz"]
            cols = [f]
            for r in responses:
                name = f"{r['input']}->{r['output']}"
                header += [f"{name} magnitude ({r['unit']})", f"{name} phase (deg)"]
                cols += [np.abs(r["value"]), np.degrees(np.angle(r["value"]))]
            _write_csv(csv, header, cols)
        if plot is not None:
            from .report import plots

            plots.bode(plot, f, responses, f"{loaded.name}: transfer functions")
            print(f"wrote {plot}", file=sys.stderr)
        if json_:
            _print_json({"model": loaded.name, "frequency": f.tolist(), "responses": [
                {"input": r["input"], "output": r["output"], "unit": r["unit"],
                 "magnitude": np.abs(r["value"]).tolist(), "phase": np.degrees(np.angle(r["value"])).tolist(),
                 "real": r["value"].real.tolist(), "imag": r["value"].imag.tolist()} for r in responses]})
        elif csv is None and plot is None:
            _print_tf_table(loaded, f, responses)

    _run(debug, job)


@app.command(epilog="Example: sus noise quad --out x3 --budget --plot noise.png\n\n"
                    "Example: sus noise quad --out x3 --strain --arm-length 3995 --optics 4 --json")
def noise(model: ModelArg = "quad",
          output: Annotated[Optional[str], typer.Option("--out", help="Output coordinate or linear "
              "combination (e.g. x3).")] = None,
          fmin: FminOpt = 1.0, fmax: FmaxOpt = 1000.0, points: PointsOpt = 1000,
          budget: Annotated[bool, typer.Option("--budget", help="Show the contribution of each lossy "
              "element (their PSDs add up to the total).")] = False,
          by_element: Annotated[bool, typer.Option("--by-element", help="Budget per wire copy and part "
              "instead of per declared element.")] = False,
          strain: Annotated[bool, typer.Option("--strain", help="Scale to strain: sqrt(N) x / L.")] = False,
          arm_length: Annotated[float, typer.Option("--arm-length", help="Arm length L for --strain, m.")] = 3995.0,
          optics: Annotated[int, typer.Option("--optics", help="Number N of uncorrelated optics for --strain.")] = 4,
          set_: SetOpt = None, without: WithoutOpt = None, json_: JsonOpt = False, csv: CsvOpt = None, plot: PlotOpt = None,
          debug: DebugOpt = False):
    """Suspension thermal noise (fluctuation–dissipation) at an output, with a budget per element."""
    def job():
        from .errors import UsageError
        from .analysis.noise import thermal_noise
        from .analysis.response import Dynamics, frequencies

        if not output:
            raise UsageError("give the output with --out (e.g. --out x3)")
        if strain and not (arm_length > 0 and optics >= 1):
            raise UsageError("--strain needs a positive --arm-length and --optics >= 1")
        _check_plot_path(plot)
        f = frequencies(fmin, fmax, points)
        loaded = _load(model, set_, without)
        dyn = Dynamics(loaded)
        out = dyn.output(output)
        with _progress(f"thermal noise at {points} frequencies"):
            result = thermal_noise(dyn, out, f, group_by="element" if by_element else "group")
        scale2 = optics / arm_length**2 if strain else 1.0
        unit = "1/sqrt(Hz)" if strain else f"{out.unit}/sqrt(Hz)"
        asd = np.sqrt(result.psd * scale2)
        contributions = {k: np.sqrt(v * scale2) for k, v in result.contributions.items()}
        temps = sorted(set(result.temperatures.values()))
        if csv is not None:
            names = list(contributions) if budget else []
            _write_csv(csv, ["frequency_Hz", f"total ({unit})"] + names,
                       [f, asd] + [contributions[n] for n in names])
        if plot is not None:
            from .report import plots

            what = "strain" if strain else output
            plots.budget(plot, f, asd, contributions if budget else {}, unit,
                         f"{loaded.name}: suspension thermal noise, {what}")
            print(f"wrote {plot}", file=sys.stderr)
        if json_:
            data = {"model": loaded.name, "output": output, "frequency": f.tolist(), "asd": asd.tolist(),
                    "unit": unit, "temperature": temps[0] if len(temps) == 1 else temps}
            if budget:
                data["contributions"] = {k: v.tolist() for k, v in contributions.items()}
            _print_json(data)
        elif csv is None and plot is None:
            _print_noise_table(loaded, f, asd, contributions if budget else {}, unit)

    _run(debug, job)


def _progress(description):
    from contextlib import nullcontext

    if not sys.stderr.isatty():
        return nullcontext()
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    class _Spinner:
        def __enter__(self):
            self.p = Progress(SpinnerColumn(), TextColumn(description), TimeElapsedColumn(),
                              console=_stderr(), transient=True)
            self.p.__enter__()
            self.p.add_task(description, total=None)

        def __exit__(self, *exc):
            return self.p.__exit__(*exc)

    return _Spinner()


def _write_csv(path, header, columns):
    """Write atomically (temp file + rename)."""
    import csv as csvlib
    import os

    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="") as fh:
        writer = csvlib.writer(fh)
        writer.writerow(header)
        for row in zip(*columns):
            writer.writerow([f"{v:.10g}" for v in row])
    os.replace(tmp, path)
    print(f"wrote {path}", file=sys.stderr)


def _decades(f):
    """Indices of frequencies near each decade (and the ends), for a compact table."""
    marks = 10.0 ** np.arange(np.floor(np.log10(f[0])), np.ceil(np.log10(f[-1])) + 1)
    picks = {0, f.size - 1}
    for m in marks:
        for factor in (1, 3):
            t = m * factor
            if f[0] <= t <= f[-1]:
                picks.add(int(np.argmin(np.abs(np.log(f) - np.log(t)))))
    return sorted(picks)


def _print_tf_table(loaded, f, responses):
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"Transfer functions of {loaded.name} (use --plot, --csv or --json for all points)")
    table.add_column("f (Hz)", justify="right")
    for r in responses:
        table.add_column(f"|{r['input']} → {r['output']}| ({r['unit']})", justify="right")
        table.add_column("phase (°)", justify="right")
    for i in _decades(f):
        row = [f"{f[i]:.4g}"]
        for r in responses:
            row += [f"{abs(r['value'][i]):.4g}", f"{np.degrees(np.angle(r['value'][i])):.1f}"]
        table.add_row(*row)
    Console().print(table)


def _print_noise_table(loaded, f, asd, contributions, unit):
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"Suspension thermal noise of {loaded.name}, ASD in {unit}")
    table.add_column("f (Hz)", justify="right")
    table.add_column("total", justify="right", style="bold")
    # the contributions that matter most somewhere in the band
    share = {k: np.max(v / np.maximum(asd, 1e-300)) for k, v in contributions.items()}
    ranked = sorted(contributions, key=lambda k: -share[k])[:4]
    for name in ranked:
        table.add_column(name, justify="right")
    for i in _decades(f):
        table.add_row(f"{f[i]:.4g}", f"{asd[i]:.3g}", *[f"{contributions[n][i]:.3g}" for n in ranked])
    Console().print(table)
    if len(contributions) > len(ranked):
        print(f"({len(contributions) - len(ranked)} smaller contributions not shown; --json lists all)",
              file=sys.stderr)


@app.command(epilog="Example: sus plot quad --mode 1 --out mode1.png\n\n"
                    "Example: sus plot toy   (the model at equilibrium, labelled)\n\n"
                    "Example: sus plot quad --mode 3 --animate mode3.gif")
def plot(model: ModelArg = "quad",
         mode: Annotated[Optional[int], typer.Option("--mode", help="Mode number (as in `sus modes`); "
             "without it, the model at equilibrium.")] = None,
         amplitude: Annotated[Optional[float], typer.Option("--amplitude", help="Scale of the unit-norm "
             "mode shape (m, rad); default: the body point that moves most moves 4 % of the model's size.")] = None,
         out: Annotated[Optional[Path], typer.Option("--out", help="Picture file (.png, .pdf, .svg); default "
             "<model>.png or <model>_mode<N>.png here.")] = None,
         view: Annotated[Optional[list[str]], typer.Option("--view", help="front, side, top, iso or "
             "ELEV,AZIM in degrees; repeatable (default: several views).")] = None,
         animate: Annotated[Optional[Path], typer.Option("--animate", help="Also write an animated GIF of "
             "the mode oscillating.")] = None,
         set_: SetOpt = None, without: WithoutOpt = None,
         json_: Annotated[bool, typer.Option("--json", help="Print what was drawn (files, mode, "
             "frequency, amplitude) as JSON.")] = False,
         debug: DebugOpt = False):
    """3-D picture of a model at equilibrium, or of a mode shape (faint: equilibrium, solid: displaced)."""
    def job():
        from .errors import UsageError

        loaded = _load(model, set_, without)
        n_modes = len(loaded.coordinates)
        if mode is not None and not 1 <= mode <= n_modes:
            raise UsageError(f"--mode must be between 1 and {n_modes} (got {mode})")
        if animate is not None and mode is None:
            raise UsageError("--animate needs --mode")
        if animate is not None and animate.suffix.lower() != ".gif":
            raise UsageError(f"--animate {animate}: use a .gif file name")
        views = [_view(v) for v in view] if view else None
        target = out or Path(f"{loaded.name}{'' if mode is None else f'_mode{mode}'}.png")
        _check_plot_path(target)
        from .report import plots3d

        with _progress("drawing"):
            scale = plots3d.plot(loaded, target, mode_index=mode, amplitude=amplitude, views=views)
        print(f"wrote {target}", file=sys.stderr)
        if animate is not None:
            with _progress("animating"):
                plots3d.animate(loaded, animate, mode, amplitude=amplitude)
            print(f"wrote {animate}", file=sys.stderr)
        if json_:
            data = {"model": loaded.name, "files": [str(target)] + ([str(animate)] if animate else []),
                    "mode": mode, "views": [v if isinstance(v, str) else list(v) for v in views] if views else None}
            if mode is not None:
                data.update(frequency=loaded.modes()[mode - 1].frequency, amplitude=scale)
            _print_json(data)

    _run(debug, job)


def _view(text: str):
    from .errors import UsageError
    from .report.plots3d import VIEWS

    if text in VIEWS:
        return text
    try:
        elev, azim = (float(v) for v in text.split(","))
    except ValueError:
        raise UsageError(f"--view {text!r}: use one of {', '.join(VIEWS)} or ELEV,AZIM") from None
    return (elev, azim)


EXPORT_FORMATS = {"--matlab": ".m", "--mat": ".mat", "--json": ".json", "--npz": ".npz"}


class _ExportCommand(typer.core.TyperCommand):
    """Lets --matlab, --mat, --json and --npz go without a file name.

    Such an option takes the next argument as its file only if it ends in the format's
    extension (so `sus export quad --matlab` and `sus export --matlab quad.m` both work);
    otherwise the model's default name is used (quad_ss.m, ...). A bare --json prints to stdout.
    """

    def parse_args(self, ctx, args):
        out = []
        for i, arg in enumerate(args):
            out.append(arg)
            if arg in EXPORT_FORMATS:
                nxt = args[i + 1] if i + 1 < len(args) else None
                if nxt is None or not nxt.lower().endswith(EXPORT_FORMATS[arg]):
                    out.append("")
        return super().parse_args(ctx, out)


@app.command(cls=_ExportCommand,
             epilog="Example: sus export --matlab   (writes quad_ss.m here)\n\n"
                    "Example: sus export quad --mat quad.mat --inputs x00 --inputs F_x0 --outputs x3\n\n"
                    "Example: sus export toy --json > toy_ss.json")
def export(model: ModelArg = "quad",
           matlab: Annotated[Optional[str], typer.Option("--matlab", metavar="[FILE.m]",
               help="MATLAB/Octave script defining A, B, C, D and sys = ss(...).")] = None,
           mat: Annotated[Optional[str], typer.Option("--mat", metavar="[FILE.mat]",
               help="MATLAB .mat file (scipy.io.savemat) with the matrices, names, equilibrium and modes.")] = None,
           json_file: Annotated[Optional[str], typer.Option("--json", metavar="[FILE.json]",
               help="The same as JSON (to stdout without a file name).")] = None,
           npz: Annotated[Optional[str], typer.Option("--npz", metavar="[FILE.npz]",
               help="The same as a numpy .npz archive.")] = None,
           inputs: Annotated[Optional[list[str]], typer.Option("--inputs", help="Inputs (default: all "
               "support coordinates, their velocities, forces on all body coordinates, actuators). Repeatable.")] = None,
           outputs: Annotated[Optional[list[str]], typer.Option("--outputs", help="Outputs (default: all "
               "body coordinates). Repeatable.")] = None,
           reaction_forces: Annotated[bool, typer.Option("--reaction-forces", help="Add the forces of the "
               "suspension on the support as outputs (F_x00 ...).")] = False,
           damping: Annotated[str, typer.Option("--damping", help="Structural loss as viscous damping at "
               "--damping-frequency (viscous), per mode keeping each mode's Q (modal), or none.")] = "viscous",
           damping_frequency: Annotated[float, typer.Option("--damping-frequency", help="Hz.")] = 1.0,
           force: Annotated[bool, typer.Option("--force", help="Overwrite existing files.")] = False,
           set_: SetOpt = None, without: WithoutOpt = None, debug: DebugOpt = False):
    """State-space model (A, B, C, D with named states, inputs, outputs) for MATLAB, Octave, Python."""
    def job():
        from .report import export as writers
        from .errors import UsageError
        from .analysis.statespace import build_state_space

        if matlab is None and mat is None and json_file is None and npz is None:
            raise UsageError("choose a format: --matlab [FILE.m], --mat [FILE.mat], --json [FILE.json] "
                             "or --npz [FILE.npz]")
        for option, value in (("--matlab", matlab), ("--mat", mat), ("--json", json_file), ("--npz", npz)):
            if value and not value.lower().endswith(EXPORT_FORMATS[option]):
                raise UsageError(f"{option} {value}: the file name must end in {EXPORT_FORMATS[option]}")
        loaded = _load(model, set_, without)
        ss = build_state_space(loaded, inputs, outputs, damping=damping, damping_frequency=damping_frequency,
                               reaction_forces=reaction_forces)
        stem = loaded.name.replace(" ", "_") + "_ss"
        jobs = [(matlab, ".m", writers.write_matlab), (mat, ".mat", writers.write_mat),
                (npz, ".npz", writers.write_npz)]
        if json_file == "":
            _print_json(writers.state_space_dict(ss, loaded))
        elif json_file is not None:
            jobs.append((json_file, ".json", writers.write_json))
        for value, ext, writer in jobs:
            if value is None:
                continue
            path = Path(value or stem + ext)
            writer(path, ss, loaded, force=force)
            print(f"wrote {path}: {ss.A.shape[0]} states, {len(ss.inputs)} inputs, {len(ss.outputs)} outputs",
                  file=sys.stderr)

    _run(debug, job)


def main():  # pragma: no cover - console-script entry point
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
