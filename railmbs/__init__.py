"""railmbs: railway vehicle dynamics on Exudyn — wheel-rail contact, hunting and critical speeds.

SI units everywhere inside (m, s, kg, N, rad; speeds in m/s). Profile files are in mm.
"""

import importlib.machinery
import importlib.util
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

try:
    __version__ = version("railmbs")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"


def _vehicle_library_from_source_tree() -> None:
    """An installation maps the builder scripts of ``vehicles/`` to ``railmbs.vehicles``. Run from a
    source checkout (e.g. the tests, with the repository first on the path), ``railmbs`` is this
    directory, which has no ``vehicles`` subpackage: register the checkout's ``vehicles/`` under
    that name so library names resolve the same way."""
    if importlib.machinery.PathFinder.find_spec("vehicles", __path__) is not None:
        return
    folder = Path(__file__).resolve().parents[1] / "vehicles"
    if not (folder / "__init__.py").is_file() or f"{__name__}.vehicles" in sys.modules:
        return
    spec = importlib.util.spec_from_file_location(f"{__name__}.vehicles", folder / "__init__.py",
                                                  submodule_search_locations=[str(folder)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    globals()["vehicles"] = module  # as the import system binds a loaded subpackage to its parent


_vehicle_library_from_source_tree()

__all__ = ["__version__"]
