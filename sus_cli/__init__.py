"""sus: suspension models for gravitational-wave detectors.

Load a model, find its equilibrium, list its normal modes::

    import sus_cli
    model = sus_cli.load_model("quad")
    for mode in model.modes():
        print(mode.index, mode.frequency, mode.dominant(model.coordinates))
"""

from .api import Model, bundled_models, load_model, loads_model
from .errors import EquilibriumError, ModelError, SusError, UsageError

__version__ = "0.1.0"
__all__ = ["Model", "load_model", "loads_model", "bundled_models", "SusError", "ModelError",
           "EquilibriumError", "UsageError", "__version__"]
