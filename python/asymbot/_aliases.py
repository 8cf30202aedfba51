"""The documented top-level paths of the modules that live in a layer now (``asymbot.plan`` is
:mod:`asymbot.planning.plan`, ...): importing the old path gives the module itself, so that its
names, private ones and monkeypatching included, are the layer module's. Installed on import,
before ``asymbot/__init__.py`` imports any of them."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from types import ModuleType

#: documented path -> the module it is
MOVED = {
    "asymbot.animation": "asymbot.reports.animation",
    "asymbot.control": "asymbot.controllers.computed_torque",
    "asymbot.errors": "asymbot.robot.errors",
    "asymbot.limits": "asymbot.robot.limits",
    "asymbot.mechanism": "asymbot.robot.mechanism",
    "asymbot.mpc": "asymbot.controllers.mpc",
    "asymbot.multibody": "asymbot.robot.multibody",
    "asymbot.optimize": "asymbot.planning.optimize",
    "asymbot.paper": "asymbot.motion.paper",
    "asymbot.params": "asymbot.robot.params",
    "asymbot.paths": "asymbot.planning.paths",
    "asymbot.pinocchio_model": "asymbot.analysis.pinocchio_model",
    "asymbot.plan": "asymbot.planning.plan",
    "asymbot.plan_figures": "asymbot.reports.plan_figures",
    "asymbot.plots": "asymbot.reports.plots",
    "asymbot.reproduce": "asymbot.reports.reproduce",
    "asymbot.trajectories": "asymbot.motion.trajectories",
    "asymbot.trajectory_csv": "asymbot.motion.trajectory_csv",
    "asymbot.types": "asymbot.robot.types",
    "asymbot.validate": "asymbot.analysis.validate",
    "asymbot.workspace": "asymbot.analysis.workspace",
}


class DocumentedPaths(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds the paths of :data:`MOVED`; loading one puts the module it is in its place."""

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        return importlib.util.spec_from_loader(fullname, self) if fullname in MOVED else None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> None:
        return None  # a placeholder, replaced by exec_module

    def exec_module(self, module: ModuleType) -> None:
        sys.modules[module.__name__] = importlib.import_module(MOVED[module.__name__])


if not any(isinstance(f, DocumentedPaths) for f in sys.meta_path):
    sys.meta_path.append(DocumentedPaths())
