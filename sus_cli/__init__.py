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

from .api import Model, load_model, loads_model
from .errors import EquilibriumError, ModelError, SusError, UsageError
from .model.files import bundled_models
from .version import __version__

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
