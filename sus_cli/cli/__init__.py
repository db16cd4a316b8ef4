"""The `sus` command line: thin typer commands over the sus_cli API.

Options -> library calls -> renderers (report/tables.py for people, report/json.py for
``--json``, report/plots*.py and report/export.py for files). Results go to stdout,
diagnostics to stderr, so ``--json`` and ``--csv -`` pipe cleanly. Every user error is
one line ``error: ...`` on stderr and exit code 1 (``--debug`` shows the traceback).

Flag names, the same in every command (README.md, "Flags"):

* signals: ``--in`` (input) and ``--out`` (output) — tf, noise, export;
* files: ``--plot FILE`` (tf, noise), ``--csv FILE`` ('-' = stdout; modes, equilibrium,
  tf, noise), ``-o/--output FILE`` (plot, export), ``--animate FILE.gif`` (plot);
  ``--force`` overwrites an existing file (every command that writes one);
* ``--json``: always a flag, one JSON object to stdout.

Old spellings (export ``--inputs/--outputs/--matlab/--mat/--npz/--json FILE``, plot
``--out FILE``) still work for one release and print a one-line note on stderr.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
import typer.core

from . import coercion

coercion.install()   # typer's option conversion without pydantic's model machinery (~60 ms)


def _bundled_names() -> str:
    from ..model.files import bundled_models

    return ", ".join(bundled_models())


class _Group(typer.core.TyperGroup):
    """Command-line mistakes (an unknown option, a missing value, a bad number) are one line
    ``error: ...`` and exit code 1, like every other user error."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        from typer import _click

        args = sys.argv[1:] if args is None else list(args)
        if not standalone_mode or not args:      # `sus` alone prints the help
            return super().main(args=args, prog_name=prog_name, complete_var=complete_var,
                                standalone_mode=standalone_mode, **extra)
        try:
            rv = super().main(args=args, prog_name=prog_name, complete_var=complete_var,
                              standalone_mode=False, **extra)
            sys.stdout.flush()   # a closed pipe shows here, not as a traceback at exit
        except BrokenPipeError:
            _quiet_stdout()
            sys.exit(1)
        except _click.exceptions.NoArgsIsHelpError:
            raise
        except _click.exceptions.UsageError as exc:
            name = next((a for a in args if a in self.commands), None)
            _note(f"error: {exc.format_message()} (see sus {name + ' ' if name else ''}--help)")
            sys.exit(1)
        except _click.exceptions.ClickException as exc:
            _note(f"error: {exc.format_message()}")
            sys.exit(1)
        sys.exit(rv if isinstance(rv, int) else 0)


def _quiet_stdout():
    """The reader of stdout went away (``sus modes quad --json | head``): send what is still
    buffered to /dev/null, so Python does not report the broken pipe again at exit."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):   # stdout without a file descriptor (tests)
        pass


app = typer.Typer(cls=_Group, add_completion=False, no_args_is_help=True, rich_markup_mode="rich",
                  help="Model the suspensions of gravitational-wave detectors from a YAML model: "
                       "equilibrium, normal modes, transfer functions, thermal noise, 3-D pictures "
                       "and state-space export.\n\n"
                       f"Bundled models: {_bundled_names()}.\n\n"
                       "Example: sus modes quad")


def _version(value: bool):
    if value:
        from ..version import __version__

        print(f"sus {__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: Annotated[Optional[bool], typer.Option("--version", callback=_version, is_eager=True,
                                                          help="Print the version and exit.")] = None):
    pass


ModelArg = Annotated[str, typer.Argument(
    help=f"Model file (.yaml, or .json saved by SUMCON) or bundled model name: {_bundled_names()}.",
    show_default=True)]
SetOpt = Annotated[Optional[list[str]], typer.Option(
    "--set", metavar="NAME=VALUE", help="Override a parameter (repeatable); dependants are re-evaluated.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object to stdout.")]
WithoutOpt = Annotated[Optional[list[str]], typer.Option(
    "--without", metavar="TERM", help="Switch off for this run: torsion, bending, losses, dampers, "
                                      "couplings or violin (the wires' mass) (repeatable).")]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show a traceback on errors.")]
ForceOpt = Annotated[bool, typer.Option("--force", help="Overwrite files that exist.")]
CsvOpt = Annotated[Optional[str], typer.Option("--csv", metavar="FILE",
                                               help="Write the table as CSV (units in the header); '-' for stdout.")]
PlotOpt = Annotated[Optional[Path], typer.Option("--plot", metavar="FILE", help="Write a plot (.png, .pdf or .svg).")]
FminOpt = Annotated[float, typer.Option("--fmin", help="Lowest frequency, Hz.")]
FmaxOpt = Annotated[float, typer.Option("--fmax", help="Highest frequency, Hz.")]
PointsOpt = Annotated[int, typer.Option("--points", help="Number of log-spaced frequencies.")]


def _stderr():
    from rich.console import Console

    return Console(stderr=True)


def _note(text: str):
    print(text, file=sys.stderr)


def _deprecated(old: str, new: str):
    _note(f"note: {old} is deprecated and will be removed in the next release: use {new}")


# Library messages name what was wrong ("input 'x9' ...", "fmin must be ..."); the CLI
# says which flag that was. Only whole words at the start of a message are translated.
_FLAGS = {"input": "--in", "inputs": "--in", "output": "--out", "outputs": "--out", "fmin": "--fmin",
          "fmax": "--fmax", "points": "--points", "damping": "--damping",
          "damping_frequency": "--damping-frequency", "damping-frequency": "--damping-frequency",
          "without": "--without", "temperature": "--temperature"}
_OLD_FLAGS = {"--inputs": "--in", "--outputs": "--out"}


def flag_names(text: str, located: bool = False) -> str:
    """A library message with the names of the flags that set what it names.

    A ``located`` message (one that starts with a file:line:column) is about the model file:
    only the phrases of a parameter override are translated, never its file name or keys.
    """
    text = re.sub(r"\boverride of unknown parameter\b", "--set names unknown parameter", text)
    text = re.sub(r"\boverride (\w+): ", r"--set \1: ", text)
    text = re.sub(r"^expected NAME=VALUE", "--set expects NAME=VALUE", text)
    if located:
        return text
    text = text.replace("overwrite it with force=True (--force)", "use --force to overwrite it")
    for old, new in _OLD_FLAGS.items():
        text = re.sub(rf"(?<![\w-]){re.escape(old)}(?![\w-])", new, text)
    m = re.match(r"(\w[\w-]*)\b", text)
    if m and m.group(1) in _FLAGS and not text.startswith(_FLAGS[m.group(1)]):
        text = _FLAGS[m.group(1)] + text[m.end():]
    for word in ("fmin", "fmax"):
        text = re.sub(rf"(?<![\w-]){word}\b", f"--{word}", text)
    return text


_LOADED: list = []   # the models this command loaded, for warnings found later (wire stresses)


def _run(debug: bool, job):
    from ..errors import SusError

    _LOADED.clear()
    try:
        job()
        for loaded, shown in _LOADED:
            for warning in loaded.warnings:
                if warning not in shown:
                    _note(f"warning: {warning}")
    except SusError as exc:
        if debug:
            raise
        _note(f"error: {flag_names(str(exc), located=getattr(exc, 'file', None) is not None)}")
        raise typer.Exit(1) from None


def _load(model: str, sets, without=None, temperature=None):
    from ..api import load_model
    from ..model.parameters import parse_assignments

    loaded = load_model(model, overrides=parse_assignments(sets or []), without=tuple(without or ()),
                        temperature=temperature)
    for warning in loaded.compiled.warnings:
        _note(f"warning: {warning}")
    _LOADED.append((loaded, list(loaded.compiled.warnings)))
    if loaded.compiled.unsupported:
        _note(f"warning: {loaded.compiled.file}: no elastic path to the support for bodies "
              f"{', '.join(loaded.compiled.unsupported)}: held at nominal; their modes are zero (free) modes")
    return loaded


def _print_json(data):
    import json

    from ..errors import SusError

    try:  # JSON has no NaN or infinity: a result that holds one is a failure, not output
        text = json.dumps(data, indent=2, allow_nan=False)
    except ValueError:
        raise SusError("a result is not a finite number (NaN or infinity): nothing printed; "
                       "please report the model that gives it") from None
    sys.stdout.write(text + "\n")


def _print(renderable):
    from ..report.text_table import TextTable, plain_console_width

    if isinstance(renderable, TextTable):   # plain output (a pipe, a file) without rich's import and layout
        width = plain_console_width()
        text = renderable.plain(width) if width is not None else None
        if text is not None:
            sys.stdout.write(text)
            return
        renderable = renderable.to_rich()
    from rich.console import Console

    Console().print(renderable)


def _print_noise(table_and_hidden):
    table, hidden = table_and_hidden
    _print(table)
    if hidden:
        _note(f"({hidden} smaller contributions not shown; --json lists all)")


def _check_files(force: bool, *paths):
    """Refuse a target that exists (without --force) or cannot be written, before any work."""
    from ..report.files import check_writable

    for path in paths:
        if path is not None and str(path) != "-":
            check_writable(Path(path), force)


def _check_plot_path(path, option="--plot"):
    from ..errors import UsageError

    if path is not None and Path(path).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise UsageError(f"{option} {path}: use a .png, .pdf or .svg file name")


def _one_stdout(json_: bool, csv):
    from ..errors import UsageError

    if json_ and csv == "-":
        raise UsageError("--json and --csv - both print to stdout: choose one")


def _write_csv(target: str, table, force: bool):
    from ..report import tables
    from ..report.files import write_atomic

    text = tables.csv_text(*table)
    if target == "-":
        sys.stdout.write(text)
        return
    write_atomic(Path(target), text, force=force)
    _note(f"wrote {target}")


def _show(json_: bool, csv, data, table):
    """Stdout gets exactly one of: the JSON (--json), the CSV (--csv -) or the table."""
    if json_:
        _print_json(data())
    elif csv != "-":
        table()


@app.command(epilog="Example: sus modes quad --set m3=40 --threshold 0.3\n\n"
                    "Example: sus modes quad --shape 1   # mode 1 per body and DOF\n\n"
                    "Example: sus modes quad --violin --violin-fmax 2000   # and each wire's own modes\n\n"
                    "Example: sus modes quad --csv modes.csv")
def modes(model: ModelArg = "quad", set_: SetOpt = None, without: WithoutOpt = None,
          threshold: Annotated[float, typer.Option(help="Show coordinates with |amplitude| above this "
                                                        "in the type column.")] = 0.3,
          shape: Annotated[Optional[int], typer.Option("--shape", help="Print mode N's shape as a "
              "body × DOF table (as in Barton's Mathematica toolkit, pretty[]).")] = None,
          body_fixed: Annotated[bool, typer.Option("--body-fixed", help="With --shape: rotations about "
              "each body's own axes (as in Barton's Mathematica toolkit, e2ni) instead of Euler-angle "
              "increments.")] = False,
          violin: Annotated[bool, typer.Option("--violin", help="Also list each wire's violin, longitudinal "
              "and torsion modes (both clamps held), with Q and dilution; JSON key \"violin\".")] = False,
          violin_fmax: Annotated[float, typer.Option("--violin-fmax", help="Highest wire-mode frequency, "
                                                                           "Hz.")] = 5000.0,
          json_: JsonOpt = False, csv: CsvOpt = None, force: ForceOpt = False, debug: DebugOpt = False):
    """Normal modes about the static equilibrium: frequency, Q, dilution and dominant coordinates."""
    from ..report import json as contracts, tables

    def job():
        from ..errors import UsageError

        _one_stdout(json_, csv)
        if csv is not None and shape is not None:
            raise UsageError("--csv writes the table of all modes: leave out --shape")
        _check_files(force, csv)
        loaded = _load(model, set_, without)
        result = loaded.modes()
        if shape is not None:
            if not 1 <= shape <= len(result):
                raise UsageError(f"--shape must be between 1 and {len(result)} (got {shape})")
            mode = result[shape - 1]
            _show(json_, None, lambda: contracts.shape_dict(loaded, mode, body_fixed),
                  lambda: _print(tables.shape_table(loaded, mode, body_fixed)))
            return
        if csv is not None:
            _write_csv(csv, tables.modes_csv(loaded, result), force)
        if violin:   # the wires' own modes (report/violin.py)
            from ..report.violin import violin_dict, violin_table

            wires = loaded.wire_modes(violin_fmax)
            _show(json_, csv, lambda: {**contracts.modes_dict(loaded, result, threshold),
                                       "violin": violin_dict(wires, violin_fmax)},
                  lambda: (_print(tables.modes_table(loaded, result, threshold)),
                           _print(violin_table(loaded, wires, violin_fmax))))
            return
        _show(json_, csv, lambda: contracts.modes_dict(loaded, result, threshold),
              lambda: _print(tables.modes_table(loaded, result, threshold)))

    _run(debug, job)


@app.command(epilog="Example: sus equilibrium quad --json\n\n"
                    "Example: sus equilibrium quad --csv -   # one row per coordinate, to stdout")
def equilibrium(model: ModelArg = "quad", set_: SetOpt = None, without: WithoutOpt = None,
                json_: JsonOpt = False, csv: CsvOpt = None, force: ForceOpt = False, debug: DebugOpt = False):
    """Static equilibrium: coordinates, float positions, wire tensions and residual forces."""
    from ..report import json as contracts, tables

    def job():
        _one_stdout(json_, csv)
        _check_files(force, csv)
        loaded = _load(model, set_, without)
        eq = loaded.equilibrium()
        if csv is not None:
            _write_csv(csv, tables.equilibrium_csv(loaded, eq), force)

        def table():
            parts, footer = tables.equilibrium_tables(loaded, eq)
            for part in parts:
                _print(part)
            _print(footer)

        _show(json_, csv, lambda: contracts.equilibrium_dict(loaded, eq), table)

    _run(debug, job)


@app.command(epilog="Example: sus validate docs/examples/tutorial.yaml")
def validate(model: ModelArg = "quad", set_: SetOpt = None, without: WithoutOpt = None, json_: JsonOpt = False,
             debug: DebugOpt = False):
    """Parse, validate and compile a model; print a one-screen summary or the error."""
    from ..report import json as contracts, tables

    def job():
        from ..errors import ModelError

        try:
            loaded = _load(model, set_, without)
        except ModelError as exc:
            if not exc.others:
                raise
            # every schema error, one line each, in file order
            for error in sorted([exc, *exc.others], key=lambda e: (e.line or 0, e.column or 0)):
                _note(f"error: {error}")
            raise typer.Exit(1) from None
        _show(json_, None, lambda: contracts.summary_dict(loaded), lambda: _print(tables.summary_table(loaded)))

    _run(debug, job)


@app.command(epilog="Example: sus tf quad --in x00 --out x3 --plot tf.png\n\n"
                    "Example: sus tf toy --in 'zIM - zIRM' --out zTM --out pitchTM --json\n\n"
                    "Example: sus tf quad --in F_x3 --out x3 --csv tf.csv")
def tf(model: ModelArg = "quad",
       inputs: Annotated[Optional[list[str]], typer.Option("--in", help="Input: a support coordinate "
           "(displacement), a force on a body coordinate (F_x3, or just x3), an actuator or a linear "
           "combination ('zIM - zIRM'). Repeatable.")] = None,
       outputs: Annotated[Optional[list[str]], typer.Option("--out", help="Output coordinate or linear "
           "combination, or a reaction force on the support (F_x00 ...). Repeatable.")] = None,
       fmin: FminOpt = 0.01, fmax: FmaxOpt = 100.0, points: PointsOpt = 1000,
       set_: SetOpt = None, without: WithoutOpt = None, json_: JsonOpt = False, csv: CsvOpt = None,
       plot: PlotOpt = None, force: ForceOpt = False, debug: DebugOpt = False):
    """Transfer functions from inputs to outputs, with every loss and damper (complex K(f))."""
    from ..report import json as contracts, tables

    def job():
        from ..errors import UsageError
        from ..analysis.response import Dynamics, frequencies

        if not inputs or not outputs:
            raise UsageError("give at least one --in and one --out (e.g. --in x00 --out x3)")
        _one_stdout(json_, csv)
        _check_plot_path(plot)
        _check_files(force, csv, plot)
        f = frequencies(fmin, fmax, points)
        loaded = _load(model, set_, without)
        dyn = Dynamics(loaded)
        ins = [dyn.input(t) for t in inputs]
        outs = [dyn.output(t) for t in outputs]
        with _progress(f"solving {points} frequencies"):
            H = dyn.transfer(ins, outs, f)
        responses = [{"input": i.label, "output": o.label, "unit": f"{o.unit}/{i.unit}",
                      "value": H[:, a, b]} for b, i in enumerate(ins) for a, o in enumerate(outs)]
        for r in responses:
            if not np.any(r["value"]):
                _note(f"warning: {r['input']} → {r['output']} is zero at every frequency: this input "
                      "does not reach this output in the model")
        if csv is not None:
            _write_csv(csv, tables.tf_csv(f, responses), force)
        if plot is not None:
            from ..report import plot_canvas, plots

            with plot_canvas.command_drawing():
                plots.bode(plot, f, responses, f"{loaded.name}: transfer functions", force=force)
            _note(f"wrote {plot}")
        _show(json_, csv, lambda: contracts.tf_dict(loaded, f, responses),
              lambda: _print(tables.tf_table(loaded, f, responses)))

    _run(debug, job)


@app.command(epilog="Example: sus noise quad --out x3 --budget --plot noise.png\n\n"
                    "Example: sus noise quad --out x3 --strain --arm-length 3995 --optics 4 --json\n\n"
                    "Example: sus noise quad --out x3 --temperature 123")
def noise(model: ModelArg = "quad",
          outputs: Annotated[Optional[list[str]], typer.Option("--out", help="Output coordinate or linear "
              "combination (e.g. x3); one per run.")] = None,
          fmin: FminOpt = 1.0, fmax: FmaxOpt = 1000.0, points: PointsOpt = 1000,
          budget: Annotated[bool, typer.Option("--budget", help="Show the contribution of each lossy "
              "element (their PSDs add up to the total).")] = False,
          by_element: Annotated[bool, typer.Option("--by-element", help="Budget per wire copy and part "
              "instead of per declared element.")] = False,
          strain: Annotated[bool, typer.Option("--strain", help="Scale to strain: sqrt(N) x / L.")] = False,
          arm_length: Annotated[float, typer.Option("--arm-length", help="Arm length L for --strain, m.")] = 3995.0,
          optics: Annotated[int, typer.Option("--optics", help="Number N of uncorrelated optics for --strain.")] = 4,
          temperature: Annotated[Optional[float], typer.Option("--temperature", metavar="K", help="Temperature "
              "of the model and every element, K (default: the model's).")] = None,
          set_: SetOpt = None, without: WithoutOpt = None, json_: JsonOpt = False, csv: CsvOpt = None,
          plot: PlotOpt = None, force: ForceOpt = False, debug: DebugOpt = False):
    """Suspension thermal noise (fluctuation–dissipation) at an output, with a budget per element."""
    from ..report import json as contracts, tables

    def job():
        from ..errors import UsageError
        from ..analysis.noise import thermal_noise
        from ..analysis.response import Dynamics, frequencies

        if not outputs:
            raise UsageError("give the output with --out (e.g. --out x3)")
        if len(outputs) > 1:
            raise UsageError(f"noise takes one --out per run (got {len(outputs)}: {', '.join(outputs)})")
        output = outputs[0]
        if strain and not (arm_length > 0 and optics >= 1):
            raise UsageError("--strain needs a positive --arm-length and --optics >= 1")
        if temperature is not None and not temperature > 0:
            raise UsageError(f"--temperature must be positive, K (got {temperature:g})")
        _one_stdout(json_, csv)
        _check_plot_path(plot)
        _check_files(force, csv, plot)
        f = frequencies(fmin, fmax, points)
        loaded = _load(model, set_, without, temperature=temperature)
        dyn = Dynamics(loaded)
        out = dyn.output(output)
        with _progress(f"thermal noise at {points} frequencies"):
            result = thermal_noise(dyn, out, f, group_by="element" if by_element else "group")
        if not result.contributions or not np.any(result.psd):
            _note(f"warning: {loaded.name} has no losses, so its thermal noise is zero (declare losses "
                  "and attach them to elements: docs/model-format.md, 'Losses')")
        scale2 = optics / arm_length**2 if strain else 1.0
        unit = "1/sqrt(Hz)" if strain else f"{out.unit}/sqrt(Hz)"
        asd = np.sqrt(result.psd * scale2)
        contributions = {k: np.sqrt(v * scale2) for k, v in result.contributions.items()}
        shown = contributions if budget else {}
        temps = list(result.temperatures.values())
        what = (f"strain for {optics} optics, {arm_length:g} m arms, from {output}" if strain else output)
        if csv is not None:
            _write_csv(csv, tables.noise_csv(f, asd, shown, unit), force)
        if plot is not None:
            from ..report import plot_canvas, plots

            with plot_canvas.command_drawing():
                plots.budget(plot, f, asd, shown, unit, f"{loaded.name}: suspension thermal noise, {what}",
                             force=force)
            _note(f"wrote {plot}")
        _show(json_, csv,
              lambda: contracts.noise_dict(loaded, output, f, asd, unit, temps, shown if budget else None,
                                           {"arm_length": arm_length, "optics": optics} if strain else None),
              lambda: _print_noise(tables.noise_table(loaded, f, asd, shown, unit, what, temps)))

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


@app.command(epilog="Example: sus plot quad --mode 1 -o mode1.png\n\n"
                    "Example: sus plot toy   # the model at equilibrium, labelled: writes toy.png\n\n"
                    "Example: sus plot quad --mode 3 --animate mode3.gif")
def plot(model: ModelArg = "quad",
         mode: Annotated[Optional[int], typer.Option("--mode", help="Mode number (as in `sus modes`); "
             "without it, the model at equilibrium.")] = None,
         amplitude: Annotated[Optional[float], typer.Option("--amplitude", help="Scale of the unit-norm "
             "mode shape (m, rad); default: the body point that moves most moves 4 % of the model's size.")] = None,
         output: Annotated[Optional[Path], typer.Option("-o", "--output", metavar="FILE", help="Picture file "
             "(.png, .pdf, .svg); default <model>.png or <model>_mode<N>.png here.")] = None,
         old_out: Annotated[Optional[Path], typer.Option("--out", hidden=True)] = None,
         view: Annotated[Optional[list[str]], typer.Option("--view", help="front, side, top, iso or "
             "ELEV,AZIM in degrees; repeatable (default: several views).")] = None,
         animate: Annotated[Optional[Path], typer.Option("--animate", metavar="FILE.gif", help="Also write "
             "an animated GIF of the mode oscillating.")] = None,
         set_: SetOpt = None, without: WithoutOpt = None,
         json_: Annotated[bool, typer.Option("--json", help="Print what was drawn (files, mode, "
             "frequency, amplitude) as JSON.")] = False,
         force: ForceOpt = False, debug: DebugOpt = False):
    """3-D picture of a model at equilibrium, or of a mode shape (faint: equilibrium, solid: displaced)."""
    from ..report import json as contracts

    def job():
        from ..errors import UsageError

        target = output
        if old_out is not None:
            _deprecated("sus plot --out FILE", "-o/--output FILE")
            if output is not None:
                raise UsageError("give the picture file once, with -o/--output")
            target = old_out
        if animate is not None and mode is None:
            raise UsageError("--animate needs --mode")
        if animate is not None and animate.suffix.lower() != ".gif":
            raise UsageError(f"--animate {animate}: use a .gif file name")
        _check_plot_path(target, "--output")
        views = [_view(v) for v in view] if view else None
        loaded = _load(model, set_, without)
        n_modes = len(loaded.coordinates)
        if mode is not None and not 1 <= mode <= n_modes:
            raise UsageError(f"--mode must be between 1 and {n_modes} (got {mode})")
        if target is None:   # a plain name here, whatever the model calls itself
            from ..report.files import safe_stem

            target = Path(f"{safe_stem(loaded.name)}{'' if mode is None else f'_mode{mode}'}.png")
        _check_files(force, target, animate)
        from ..report import plot_canvas, plots3d

        with _progress("drawing"), plot_canvas.command_drawing():
            scale = plots3d.plot(loaded, target, mode_index=mode, amplitude=amplitude, views=views, force=force)
        _note(f"wrote {target}")
        if animate is not None:
            with _progress("animating"):
                plots3d.animate(loaded, animate, mode, amplitude=amplitude, force=force)
            _note(f"wrote {animate}")
        if json_:
            files = [target] + ([animate] if animate else [])
            freq = loaded.modes()[mode - 1].frequency if mode is not None else None
            _print_json(contracts.plot_dict(loaded, files, mode, views, freq, scale))

    _run(debug, job)


def _view(text: str):
    from ..errors import UsageError
    from ..report.plots3d import VIEWS

    if text in VIEWS:
        return text
    try:
        elev, azim = (float(v) for v in text.split(","))
    except ValueError:
        raise UsageError(f"--view {text!r}: use one of {', '.join(VIEWS)} or ELEV,AZIM") from None
    return (elev, azim)


EXPORT_FORMATS = {"matlab": ".m", "mat": ".mat", "json": ".json", "npz": ".npz"}
_OLD_EXPORT = {"--matlab": "matlab", "--mat": "mat", "--npz": "npz"}


class _ExportCommand(typer.core.TyperCommand):
    """Keeps the old file options of ``sus export`` working for one release.

    ``--matlab [FILE.m]``, ``--mat [FILE.mat]``, ``--npz [FILE.npz]`` and ``--json FILE.json``
    took an optional file name (the next argument, if it ends in the format's extension).
    They become the hidden ``--old-format FORMAT=FILE`` (noted as deprecated when run); a
    bare ``--json`` is the print-to-stdout flag, as everywhere.
    """

    def parse_args(self, ctx, args):
        out, i = [], 0
        while i < len(args):
            arg = args[i]
            nxt = args[i + 1] if i + 1 < len(args) else None
            fmt = _OLD_EXPORT.get(arg) or ("json" if arg == "--json" else None)
            if fmt is None:
                out.append(arg)
            elif nxt is not None and nxt.lower().endswith(EXPORT_FORMATS[fmt]):
                out += ["--old-format", f"{arg}={nxt}"]
                i += 1
            elif fmt == "json":
                out.append(arg)
            else:
                out += ["--old-format", f"{arg}="]
            i += 1
        return super().parse_args(ctx, out)


@app.command(cls=_ExportCommand,
             epilog="Example: sus export --format matlab   # writes quad_ss.m here\n\n"
                    "Example: sus export quad -o qv.mat --violin 3   # + each wire's first 3 violin modes per plane\n\n"
                    "Example: sus export quad -o quad.mat --in x00 --in F_x3 --out x3\n\n"
                    "Example: sus export toy --json > toy_ss.json")
def export(model: ModelArg = "quad",
           output: Annotated[Optional[list[str]], typer.Option("-o", "--output", metavar="FILE",
               help="Write to FILE, in the format of its extension: .m (MATLAB/Octave script defining A, B, "
                    "C, D and sys = ss(...)), .mat (scipy.io.savemat: matrices, names, equilibrium, modes), "
                    ".json or .npz. Repeatable.")] = None,
           formats: Annotated[Optional[list[str]], typer.Option("--format", metavar="FORMAT",
               help="Write FORMAT (matlab, mat, json, npz) to the default file <model>_ss.<ext> here. "
                    "Repeatable.")] = None,
           json_: Annotated[bool, typer.Option("--json", help="Print the state space as one JSON object "
               "to stdout.")] = False,
           inputs: Annotated[Optional[list[str]], typer.Option("--in", help="Input (default: all support "
               "coordinates as displacements, forces on all body coordinates (F_x3 ...), actuators). "
               "Repeatable.")] = None,
           outputs: Annotated[Optional[list[str]], typer.Option("--out", help="Output (default: all "
               "body coordinates). Repeatable.")] = None,
           old_inputs: Annotated[Optional[list[str]], typer.Option("--inputs", hidden=True)] = None,
           old_outputs: Annotated[Optional[list[str]], typer.Option("--outputs", hidden=True)] = None,
           old_format: Annotated[Optional[list[str]], typer.Option("--old-format", hidden=True)] = None,
           reaction_forces: Annotated[bool, typer.Option("--reaction-forces", help="Add the forces of the "
               "suspension on the support as outputs (F_x00 ...).")] = False,
           damping: Annotated[str, typer.Option("--damping", help="Structural loss as viscous damping at "
               "--damping-frequency (viscous), per mode keeping each mode's Q (modal), or none.")] = "viscous",
           damping_frequency: Annotated[float, typer.Option("--damping-frequency", help="Hz.")] = 1.0,
           # --- violin states (vexport): two options, passed to build_state_space below ---
           violin: Annotated[int, typer.Option("--violin", metavar="N", help="Add the first N violin modes per "
               "bending plane of every wire with mass as states, with the wires' mass (docs/statespace.md).")] = 0,
           violin_kinds: Annotated[str, typer.Option("--violin-kinds", metavar="KINDS", help="With --violin: "
               "the kinds of wire modes kept, N of each (comma-separated: violin, longitudinal, torsion).")] = "violin",
           force: ForceOpt = False,
           set_: SetOpt = None, without: WithoutOpt = None, debug: DebugOpt = False):
    """State-space model (A, B, C, D with named states, inputs, outputs) for MATLAB, Octave, Python."""
    def job():
        from ..report import export as writers
        from ..errors import UsageError
        from ..analysis.statespace import build_state_space

        ins, outs = list(inputs or []), list(outputs or [])
        if old_inputs:
            _deprecated("sus export --inputs", "--in")
            ins += old_inputs
        if old_outputs:
            _deprecated("sus export --outputs", "--out")
            outs += old_outputs
        files = [(Path(p), None) for p in output or []]
        named = list(formats or [])
        for item in old_format or []:
            option, _, value = item.partition("=")
            fmt = _OLD_EXPORT.get(option, "json")
            _deprecated(f"sus export {option} [FILE]", f"-o FILE{EXPORT_FORMATS[fmt]} or --format {fmt}")
            if value:
                files.append((Path(value), None))
            else:
                named.append(fmt)
        for fmt in named:
            if fmt not in EXPORT_FORMATS:
                raise UsageError(f"--format {fmt}: choose matlab, mat, json or npz")
        by_ext = {ext: fmt for fmt, ext in EXPORT_FORMATS.items()}
        for path, _ in files:
            if path.suffix.lower() not in by_ext:
                raise UsageError(f"--output {path}: the file name must end in .m, .mat, .json or .npz")
        if not files and not named and not json_:
            raise UsageError("choose a format: -o FILE (.m, .mat, .json or .npz), --format matlab|mat|json|npz "
                             "(default file names) or --json (to stdout)")
        loaded = _load(model, set_, without)
        stem = writers.default_stem(loaded.name)
        files += [(Path(stem + EXPORT_FORMATS[fmt]), None) for fmt in named]
        _check_files(force, *(p for p, _ in files))
        ss = build_state_space(loaded, ins or None, outs or None, damping=damping,
                               damping_frequency=damping_frequency, reaction_forces=reaction_forces,
                               violin=violin, violin_kinds=[k.strip() for k in violin_kinds.split(",")])   # (vexport)
        writer = {"matlab": writers.write_matlab, "mat": writers.write_mat, "json": writers.write_json,
                  "npz": writers.write_npz}
        if json_:
            _print_json(writers.state_space_dict(ss, loaded))
        for path, _ in files:
            writer[by_ext[path.suffix.lower()]](path, ss, loaded, force=force)
            _note(f"wrote {path}: {ss.A.shape[0]} states, {len(ss.inputs)} inputs, {len(ss.outputs)} outputs")

    _run(debug, job)

# --- studies commands (sweep, mc, sensitivity; logic in sus_cli/studies/) ---

StudyOpt = Annotated[Optional[Path], typer.Option("--study", metavar="FILE",
    help="A study file (study.yaml) holding the model, variations, outputs and seed; the flags are a shorthand.")]
WhatOpt = Annotated[Optional[list[str]], typer.Option("--what", metavar="OUTPUT",
    help="modes (default), tf:IN:OUT@F, noise:OUT@F or coupling:IN:OUT/REF@F (repeatable).")]
WorkersOpt = Annotated[Optional[int], typer.Option("--workers", help="Local worker processes (default: the "
    "number of cores, or this process for fewer than 16 samples; 1 runs in this process).")]
SchedulerOpt = Annotated[Optional[str], typer.Option("--scheduler", metavar="ADDRESS",
    help="Run on an existing Dask distributed scheduler (tcp://host:8786).")]
StudyOutputOpt = Annotated[Optional[Path], typer.Option("-o", "--output", metavar="FILE",
    help="Write the tidy table (.csv, .parquet or .json); partial results are kept beside it while running.")]
BuildOpt = Annotated[Optional[bool], typer.Option("--as-built/--design",
    help="As built: every sample keeps the nominal design's unstretched wire lengths and blade preloads "
         "(default for mc); design: each is designed anew, its loaded lengths met (default for sweep).")]
ResumeOpt = Annotated[bool, typer.Option("--resume", help="Complete an interrupted study (with -o), without "
                                                          "redoing finished samples.")]


def _run_study(study, runner, workers, scheduler, output, resume, force, json_, histogram=None):
    from ..errors import UsageError
    from ..studies import results as res
    from ..studies.executors import executor
    from ..studies.study import output_keys, study_variants

    if resume and output is None:
        raise UsageError("--resume completes the study written with -o FILE: give -o")
    res.check_output_path(output, force or resume)
    variants = study_variants(study)
    if histogram is not None and histogram not in output_keys(study, variants):   # before the run, not after
        raise UsageError(f"--histogram {histogram}: unknown output (outputs: {', '.join(output_keys(study, variants))})")
    for warning in variants.nominal.compiled.warnings:
        _note(f"warning: {warning}")
    run = executor(workers, scheduler, study.size)
    with _study_progress(json_) as progress:
        result = runner(study, variants, executor=run, output=output, resume=resume, force=force,
                        progress=progress)
    if output is not None:
        res.write(result, output, force=force or resume)
        from ..studies.runner import finish

        finish(output)
        _note(f"wrote {output}: {result.n} samples, {int((~result.ok).sum())} failed")
    return variants, result


class _study_progress:
    """A rich progress bar with rate and ETA on stderr (a terminal only)."""

    def __init__(self, quiet):
        self.quiet = quiet or not sys.stderr.isatty()

    def __enter__(self):
        if self.quiet:
            return None
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                                   TimeRemainingColumn)

        self.bar = Progress(TextColumn("samples"), BarColumn(), MofNCompleteColumn(),
                            TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TextColumn("ETA"),
                            TimeRemainingColumn(), console=_stderr(), transient=True)
        self.bar.__enter__()
        self.task = None
        import time

        self.start, self.first = time.monotonic(), None

        def progress(done, total):
            now = time.monotonic()
            if self.task is None:
                self.task = self.bar.add_task("samples", total=total, completed=done, rate="")
                self.first = done
                return
            rate = (done - self.first) / max(now - self.start, 1e-9)
            self.bar.update(self.task, completed=done, rate=f"{rate:.1f}/s")

        return progress

    def __exit__(self, *exc):
        if not self.quiet:
            return self.bar.__exit__(*exc)
        return False


@app.command(epilog="Example: sus sweep quad --vary m3=30:50:3 --plot sweep.png\n\n"
                    "Example: sus sweep quad --vary l3=0.5:0.7:3 --what modes --what tf:x00:x3@1 -o sweep.csv\n\n"
                    "Run on a Dask cluster: sus sweep quad --vary m3=30:50:101 --scheduler tcp://HOST:8786")
def sweep(model: ModelArg = None, vary: Annotated[Optional[list[str]], typer.Option(
              "--vary", metavar="NAME=START:STOP:N", help="A parameter grid (repeatable: a grid over all).")] = None,
          log: Annotated[Optional[list[str]], typer.Option("--log", metavar="NAME",
              help="Log-spaced grid for this parameter.")] = None,
          what: WhatOpt = None, set_: SetOpt = None, without: WithoutOpt = None, study: StudyOpt = None,
          workers: WorkersOpt = None, scheduler: SchedulerOpt = None, output: StudyOutputOpt = None,
          plot: PlotOpt = None, resume: ResumeOpt = False, as_built: BuildOpt = None, json_: JsonOpt = False,
          force: ForceOpt = False, debug: DebugOpt = False):
    """Sweep parameters over a grid; modes are tracked through crossings by their shapes (MAC)."""

    def job():
        from ..errors import UsageError
        from ..studies import plots as study_plots
        from ..studies.study import study_from, sweep_study
        from ..studies.sweep import run_sweep
        from ..studies.tables import sweep_dict, sweep_table

        st = study_from("sweep", study, model, bool(vary or set_ or without or what or log or as_built is not None),
                        lambda name: sweep_study(name, vary, log, set_, without, what, as_built))
        _check_plot_path(plot)
        _check_files(force, plot)
        if plot is not None and len(st.vary) != 1:
            raise UsageError("--plot draws sweeps of one parameter")
        variants, result = _run_study(st, run_sweep, workers, scheduler, output, resume, force, json_)
        if plot is not None:
            study_plots.sweep(plot, result, f"{variants.nominal.name}: modes against {st.vary[0].name}",
                              log_x=st.vary[0].log, force=force)
            _note(f"wrote {plot}")
        _show(json_, None, lambda: sweep_dict(result), lambda: _print(sweep_table(result)))

    _run(debug, job)


@app.command(epilog="Example: sus mc quad --tolerance 'd0+=normal(0,1e-4)' --samples 4 --seed 1 "
                    "--what coupling:F_yaw3:pitch3/yaw3@1\n\n"
                    "Example: sus mc quad --tolerance 'm3@all=uniform(39,40)' --samples 4 --limit 'f1>0.33' -o mc.csv\n\n"
                    "Example: sus mc --study docs/examples/studies/mc.yaml --workers 1\n\n"
                    "Run on a Dask cluster: sus mc --study study.yaml --scheduler tcp://HOST:8786 -o mc.parquet")
def mc(model: ModelArg = None, tolerance: Annotated[Optional[list[str]], typer.Option(
           "--tolerance", metavar="NAME=DIST", help="NAME[@each|@all|@COPY]=normal(mu,sigma) | uniform(a,b) | "
           "triangular(a,c,b) | lognormal(mu,sigma); '+=' adds the draw to the nominal value (repeatable).")] = None,
       samples: Annotated[Optional[int], typer.Option("--samples", help="Number of samples.")] = None,
       seed: Annotated[int, typer.Option("--seed", help="Seed (same seed: bit-identical results).")] = 0,
       limit: Annotated[Optional[list[str]], typer.Option("--limit", metavar="OUTPUT<V",
           help="List the samples that break OUTPUT<V or OUTPUT>V (f3, tf:x00:x3@1, ...; repeatable).")] = None,
       histogram: Annotated[Optional[str], typer.Option("--histogram", metavar="OUTPUT",
           help="With --plot: the output whose histogram to draw (default f1).")] = None,
       what: WhatOpt = None, set_: SetOpt = None, without: WithoutOpt = None, study: StudyOpt = None,
       workers: WorkersOpt = None, scheduler: SchedulerOpt = None, output: StudyOutputOpt = None,
       plot: PlotOpt = None, resume: ResumeOpt = False, as_built: BuildOpt = None, json_: JsonOpt = False,
       force: ForceOpt = False, debug: DebugOpt = False):
    """Monte Carlo over build tolerances: mode spreads, TF/noise values and cross-couplings."""

    def job():
        from ..errors import UsageError
        from ..studies import plots as study_plots
        from ..studies.mc import broken, run_mc
        from ..studies.study import mc_study, study_from
        from ..studies.tables import mc_dict, mc_table

        st = study_from("mc", study, model, bool(tolerance or samples or set_ or without or what or limit or seed
                                                 or as_built is not None),
                        lambda name: mc_study(name, tolerance, samples, seed, limit, set_, without, what, as_built))
        _check_plot_path(plot)
        _check_files(force, plot)
        if histogram is not None and plot is None:
            raise UsageError("--histogram chooses what --plot FILE draws: give --plot")
        variants, result = _run_study(st, run_mc, workers, scheduler, output, resume, force, json_,
                                      histogram=(histogram or "f1") if plot is not None else None)
        for lim in st.limits:
            result.output(lim.output)   # an unknown output name is an error before anything is shown
        breaks = broken(result, st.limits)
        if plot is not None:
            key = histogram or "f1"
            study_plots.histogram(plot, result, key, f"{variants.nominal.name}: {key} over {result.n} samples",
                                  force=force)
            _note(f"wrote {plot}")
        _show(json_, None, lambda: mc_dict(result, breaks), lambda: _print(mc_table(result, breaks)))

    _run(debug, job)


@app.command(epilog="Example: sus sensitivity quad --params m3 --params l3\n\n"
                    "Example: sus sensitivity quad --params d0 --what tf:x00:x3@1 --json")
def sensitivity(model: ModelArg = None, params: Annotated[Optional[list[str]], typer.Option(
                    "--params", metavar="NAME", help="Parameters (repeatable; default: all).")] = None,
                step: Annotated[float, typer.Option("--step", help="Relative central-difference step.")] = 1e-4,
                what: WhatOpt = None, set_: SetOpt = None, without: WithoutOpt = None, study: StudyOpt = None,
                json_: JsonOpt = False, debug: DebugOpt = False):
    """Normalised sensitivities p/f · ∂f/∂p of every mode (and chosen outputs), by two methods."""

    def job():
        from ..studies.sensitivity import sensitivities
        from ..studies.study import sensitivity_study, study_from, study_variants
        from ..studies.tables import sensitivity_dict, sensitivity_table

        st = study_from("sensitivity", study, model, bool(params or set_ or without or what or step != 1e-4),
                        lambda name: sensitivity_study(name, params, step, set_, without, what))
        variants = study_variants(st)
        with _progress("sensitivities"):
            result = sensitivities(variants, st.params, st.what, st.step)
        _show(json_, None, lambda: sensitivity_dict(result, st.record()), lambda: _print(sensitivity_table(result)))

    _run(debug, job)


# --- SUMCON import commands ---
import_app = typer.Typer(no_args_is_help=True, rich_markup_mode="rich",
                         help="Import models saved by other tools (SUMCON's .m save files).",
                         epilog="Example: sus import sumcon tests/data/sumcon/fabian_test.m.gz -o fabian.yaml")
app.add_typer(import_app, name="import")


@import_app.command("sumcon", epilog="Example: sus import sumcon tests/data/sumcon/170704_TypeBpPR3.m.gz -o pr3.yaml\n\n"
                                     "Example: sus import sumcon tests/data/sumcon/ETMX_wHL200707.m.gz --check --json\n\n"
                                     "Example: sus modes tests/data/sumcon/ETMX_wHL200707.m.gz\n\n"
                                     "Over a directory of save files: sus import sumcon save/*.m --check")
def import_sumcon(files: Annotated[list[str], typer.Argument(metavar="FILE.m ...",
                      help="SUMCON save files (.m or .m.gz).")],
                  output: Annotated[Optional[str], typer.Option("-o", "--output", metavar="FILE.yaml",
                      help="Write the model as sus YAML (one input file).")] = None,
                  check: Annotated[bool, typer.Option("--check", help="Compare sus's rebuild with the results "
                      "each file stores: reproduced to X, stale (residual force at the stored equilibrium) "
                      "or what differs.")] = False,
                  json_: JsonOpt = False, force: ForceOpt = False, debug: DebugOpt = False):
    """A SUMCON save file as a sus model (YAML), or its check against SUMCON's stored results.

    Without -o or --check the YAML goes to stdout. Every other command also reads a save
    file directly (sus modes FILE.m).
    """
    def job():
        from ..errors import UsageError
        from ..model import sumcon_save

        for name in files:
            if not sumcon_save.is_save_file(name):
                raise UsageError(f"{name}: a SUMCON save file ends in .m or .m.gz")
        if output is not None and len(files) != 1:
            raise UsageError("-o/--output takes one input file")
        if output is not None and Path(output).suffix.lower() not in (".yaml", ".yml"):
            raise UsageError(f"-o {output}: the model is written as YAML: give a .yaml file name")
        if output is not None:
            _check_files(force, output)
        if check:
            _import_check(files, json_)
        if output is not None or not check:
            _import_yaml(files[0], output, json_ and not check, force)

    _run(debug, job)


def _import_check(files, json_):
    from ..report.sumcon_table import check_table, notes
    from ..studies.sumcon_check import check as check_file

    rows = []
    with _progress(f"checking {len(files)} SUMCON file(s)"):
        for name in files:
            rows.append(check_file(name).as_dict() if len(files) == 1 else _check_or_error(check_file, name))
    if json_:
        _print_json({"files": rows})
    else:
        _print(check_table(rows))
        for line in notes(rows):
            _note(line)
    if any(r["status"] == "error" for r in rows):
        raise typer.Exit(1)


def _check_or_error(check_file, name) -> dict:
    from ..errors import SusError

    try:
        return check_file(name).as_dict()
    except SusError as exc:   # one bad file of many: a row, the others still checked
        return {"file": name, "status": "error", "message": str(exc), "not_rebuilt": []}


def _import_yaml(name, output, json_, force):
    from ..model import sumcon_save
    from ..model.sumcon_yaml import model_yaml
    from ..report.files import write_atomic

    stem = Path(name).name.removesuffix(".gz").removesuffix(".m")
    text = model_yaml(sumcon_save.load(name), stem)
    if output is None:
        sys.stdout.write(text)
        return
    write_atomic(Path(output), text, force=force)
    if json_:
        _print_json({"file": name, "wrote": output})
    _note(f"wrote {output}")


# --- models against measurements commands ---
MeasuredOpt = Annotated[Optional[list[str]], typer.Option(
    "--measured", metavar="FILE", help="A measurement: transfer-function CSV, mode list (CSV or YAML) or DTT "
                                      "XML (diaggui). Repeatable.")]
MapOpt = Annotated[Optional[Path], typer.Option("--map", metavar="MAP.yaml", help="Channel map: measured channel "
                                                "names -> model signals, gains and signs (docs/fitting.md).")]
MeasuredInOpt = Annotated[Optional[str], typer.Option("--in", help="Model input of a single measured TF whose "
                                                      "file does not name it (F_pitch0, x00, an actuator).")]
MeasuredOutOpt = Annotated[Optional[str], typer.Option("--out", help="Model output of a single measured TF "
                                                       "whose file does not name it.")]
BandMinOpt = Annotated[Optional[float], typer.Option("--fmin", help="Use only measured points at or above this, Hz.")]
BandMaxOpt = Annotated[Optional[float], typer.Option("--fmax", help="Use only measured points at or below this, Hz.")]


@app.command(epilog="Example: sus compare quad --measured docs/measurements/quad_modes.yaml\n\n"
                    "Example: sus compare tests/data/quad_damped.yaml --measured docs/measurements/quad_top_pitch.csv "
                    "--plot compare.png\n\n"
                    "Example: sus compare tests/data/quad_damped.yaml --measured tests/data/quad_top_pitch_dtt.xml "
                    "--map tests/data/quad_top_dtt_map.yaml --json")
def compare(model: ModelArg = "quad", measured: MeasuredOpt = None, map_: MapOpt = None,
            input_: MeasuredInOpt = None, output_: MeasuredOutOpt = None, fmin: BandMinOpt = None,
            fmax: BandMaxOpt = None, set_: SetOpt = None, plot: PlotOpt = None, force: ForceOpt = False,
            json_: JsonOpt = False, debug: DebugOpt = False):
    """A model against measurements: Bode plots with ratio and coherence, measured peaks beside the modes."""
    def job():
        from ..errors import UsageError
        from ..studies import compare as cmp
        from ..studies.tables import comparison_tables

        if not measured:
            raise UsageError("give at least one --measured FILE (a transfer function or a mode list)")
        _check_plot_path(plot)
        _check_files(force, plot)
        loaded = _load(model, set_)
        bounds, mode_lists = cmp.gather(loaded, measured, map_, input_, output_, fmin, fmax)
        modes = loaded.modes()
        with _progress("computing the model's transfer functions"):
            tfs = [cmp.compare_tf(loaded, b, modes) for b in bounds]
        mls = [cmp.compare_modes(modes, ml) for ml in mode_lists]
        if plot is not None:
            from ..studies import figures

            figures.bode_against(plot, f"{loaded.name} against measurements", *cmp.figure_panels(loaded, tfs, mls),
                                 force=force)
            _note(f"wrote {plot}")
        if json_:
            _print_json(cmp.comparison_dict(loaded, tfs, mls))
        else:
            for table in comparison_tables(loaded, tfs, mls):
                _print(table)

    _run(debug, job)


@app.command(epilog="Example: sus fit quad --measured docs/measurements/quad_modes.yaml --free m3=35:45 "
                    "-o fitted.yaml\n\n"
                    "Example: sus fit tests/data/quad_damped.yaml --measured tests/data/quad_top_pitch_dtt.xml "
                    "--map tests/data/quad_top_dtt_map.yaml --free I1y --plot fit.png\n\n"
                    "Example: sus fit tests/data/quad_damped.yaml --measured tests/data/quad_top_pitch_dtt.xml "
                    "--map tests/data/quad_top_dtt_map.yaml --free I1y --free-gain X1:SUS-QUAD_M0_DAMP_P_IN1")
def fit(model: ModelArg = "quad", measured: MeasuredOpt = None, map_: MapOpt = None,
        free: Annotated[Optional[list[str]], typer.Option("--free", metavar="NAME[=LO:HI]", help="A model "
            "parameter to fit, with optional bounds (either may be empty). Repeatable.")] = None,
        free_gain: Annotated[Optional[list[str]], typer.Option("--free-gain", metavar="CHANNEL[=LO:HI]", help="A "
            "calibration gain of the --map file to fit as well, from the map's value. Repeatable.")] = None,
        output: Annotated[Optional[Path], typer.Option("-o", "--output", metavar="FILE.yaml", help="Write the "
            "fitted model: extends the original, overrides only the fitted parameters.")] = None,
        input_: MeasuredInOpt = None, output_: MeasuredOutOpt = None, fmin: BandMinOpt = None,
        fmax: BandMaxOpt = None,
        max_evaluations: Annotated[int, typer.Option("--max-evaluations", help="Give up after this many "
            "model evaluations (the best point is kept; exit code 1).")] = 200,
        set_: SetOpt = None, plot: PlotOpt = None, force: ForceOpt = False, json_: JsonOpt = False,
        debug: DebugOpt = False):
    """Fit model parameters to measured TFs and mode lists: values with 1σ, correlations, χ²/dof."""
    def job():
        from ..errors import SusError, UsageError
        from ..model.parameters import parse_assignments
        from ..studies import compare as cmp, fit as fitting
        from ..studies.tables import fit_tables
        from ..version import __version__

        if not measured:
            raise UsageError("give at least one --measured FILE (a transfer function or a mode list)")
        if max_evaluations < 1:
            raise UsageError("--max-evaluations must be positive")
        _check_plot_path(plot)
        if output is not None and output.suffix not in (".yaml", ".yml"):
            raise UsageError(f"-o {output}: the fitted model is a .yaml file")
        _check_files(force, output, plot)
        loaded = _load(model, set_)
        params = fitting.parse_free(free or [], loaded.compiled.parameters, required=not free_gain)
        extends = fitting.extends_name(model, output) if output is not None else None
        bounds, mode_lists = cmp.gather(loaded, measured, map_, input_, output_, fmin, fmax)
        params += fitting.parse_free_gains(free_gain or [], bounds)
        problem = fitting.Problem(bounds, mode_lists)
        evaluate = fitting.variants(model, parse_assignments(set_ or []))
        with _fit_progress() as progress:
            result = fitting.fit(evaluate, problem, params, max_evaluations=max_evaluations, progress=progress)
        if output is not None:
            from ..report.files import write_atomic

            write_atomic(output, fitting.fitted_yaml(result, extends, list(measured), __version__,
                                                     held=parse_assignments(set_ or [])), force=force)
            _note(f"wrote {output}")
        if plot is not None:
            from ..studies import figures

            figures.bode_against(plot, f"{loaded.name}: before and after the fit",
                                 *fitting.figure_panels(loaded, evaluate(result.model_values), problem, result.gains),
                                 force=force)
            _note(f"wrote {plot}")
        if json_:
            _print_json(fitting.fit_dict(result, list(measured)))
        else:
            tables, notes = fit_tables(result)
            for table in tables:
                _print(table)
            for line in notes:
                _note(line)
        if not result.converged:
            raise SusError(f"the fit {result.message}: the best point is kept"
                           + (f" (written to {output})" if output is not None else ""))

    _run(debug, job)


class _fit_progress:
    """A live line 'evaluation N, chi2 X' on a terminal; nothing otherwise."""

    def __enter__(self):
        if not sys.stderr.isatty():
            return None
        from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

        self.p = Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                          console=_stderr(), transient=True)
        self.p.__enter__()
        task = self.p.add_task("fitting", total=None)
        return lambda n, chi2: self.p.update(task, description=f"fitting: evaluation {n}, chi2 {chi2:.6g}")

    def __exit__(self, *exc):
        if hasattr(self, "p"):
            return self.p.__exit__(*exc)
        return None


def main():  # pragma: no cover - console-script entry point (and python -m sus_cli.cli)
    from .lazy import narrowed

    narrowed(app, sys.argv[1:])()   # only the command that runs is built (~30 ms)
