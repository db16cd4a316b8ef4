"""sus: suspension models for gravitational-wave detectors.

Load a model, find its equilibrium, list its normal modes, compute transfer functions
and thermal noise::

    import sus_cli
    model = sus_cli.load_model("quad")
    for mode in model.modes():
        print(mode.index, mode.frequency, mode.dominant())
    tf = model.transfer("x00", "x3")          # support x -> optic x, m/m
    noise = model.noise("x3")                  # .asd in m/√Hz, .contributions per element

The lower-level pieces are re-exported too: :class:`Dynamics`, :func:`frequencies`,
:func:`thermal_noise`, and the errors.
"""

import gc
import sys
from pathlib import Path


def _is_the_sus_command() -> bool:
    """Whether this process is the ``sus`` command: its console script or ``python -m sus_cli.cli``."""
    if sys.argv and Path(sys.argv[0]).name in ("sus", "sus.exe", "sus-script.py"):
        return True
    argv = getattr(sys, "orig_argv", [])
    return bool(sys.argv) and sys.argv[0] == "-m" and "-m" in argv and argv[argv.index("-m") + 1:][:1] == ["sus_cli.cli"]


# Importing numpy, scipy, pydantic-core and sus makes ~80 000 objects that live as long as the
# process, and almost no garbage; the cyclic collector would scan them again and again while
# they are made (~100 collections, a tenth of a command's start). It is paused for the import;
# the sus command then also leaves them out of every later collection (gc.freeze: new objects
# are collected as always). A program that imports sus_cli only has the pause.
_COLLECTING = gc.isenabled()
gc.disable()
try:
    from .api import Model, load_model, loads_model
    from .errors import EquilibriumError, ModelError, SusError, UsageError
    from .model.files import bundled_models
    from .version import __version__
finally:
    if _COLLECTING:
        if _is_the_sus_command():
            gc.freeze()
        gc.enable()

__all__ = ["Model", "load_model", "loads_model", "bundled_models", "Dynamics", "frequencies", "thermal_noise",
           "SusError", "ModelError", "EquilibriumError", "UsageError", "__version__"]


def __getattr__(name):  # the analyses load on first use, so `import sus_cli` stays light
    if name in ("Dynamics", "frequencies"):
        from .analysis import response

        return getattr(response, name)
    if name == "thermal_noise":
        from .analysis.noise import thermal_noise

        return thermal_noise
    raise AttributeError(f"module 'sus_cli' has no attribute {name!r}")
