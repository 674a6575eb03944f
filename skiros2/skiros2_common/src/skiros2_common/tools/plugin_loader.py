"""Discover and register the plugin classes (skills, reasoners, ...) defined in a Python package."""

import importlib
import inspect
import pkgutil

from . import logger as log

__all__ = ["PluginLoader"]

_TAG = "PluginLoader"


class PluginLoader:
    """Imports packages and registers the leaf subclasses of a base class that their modules define.

    A class is registered when it is defined in one of the loaded modules (``cls.__module__`` is the module's
    name), subclasses the base class, is not the base class itself and has no subclass (``cls.__subclasses__()``
    is empty once every module of the package is imported). So an abstract helper base that has subclasses is
    never registered, only its leaves: skill libraries rely on this rule of the original SkiROS2.
    """

    def __init__(self):
        """Create a loader with no plugin."""
        self._plugins = []
        self._registered = set()

    @property
    def plugins(self):
        """list: the registered classes, in registration order (a copy)."""
        return list(self._plugins)

    def load(self, package, base_class):
        """Import ``package`` and every module below it, and register the leaf subclasses of ``base_class``.

        A module that fails to import is skipped with a warning naming it and the error.

        Args:
            package (str): the dotted name of a package (or of a single module).
            base_class (type): the class the plugins derive from.

        Returns:
            list: the classes registered by this call (classes already registered are not repeated).

        Raises:
            ImportError: the package cannot be found or its own ``__init__`` fails to import.
        """
        modules = [self._import_root(package)]
        root = modules[0]
        failed = set()
        path = getattr(root, "__path__", None)
        if path is not None:
            for info in pkgutil.walk_packages(path, prefix=root.__name__ + ".", onerror=failed.add):
                try:
                    modules.append(importlib.import_module(info.name))
                except Exception as e:
                    failed.add(info.name)
                    log.warn(_TAG, f"Skipping module '{info.name}' of package '{root.__name__}': "
                                   f"{type(e).__name__}: {e}")
        new = []
        for module in modules:
            for cls in self._defined_classes(module):
                if cls is base_class or not issubclass(cls, base_class) or cls.__subclasses__():
                    continue
                if cls in self._registered:
                    continue
                self._registered.add(cls)
                self._plugins.append(cls)
                new.append(cls)
        return new

    @staticmethod
    def _import_root(package):
        try:
            return importlib.import_module(package)
        except ModuleNotFoundError as e:
            if e.name is not None and (package == e.name or package.startswith(e.name + ".")):
                raise ImportError(f"PluginLoader: package '{package}' not found (is it built and on the Python path?)",
                                  name=package) from e
            raise ImportError(f"PluginLoader: package '{package}' failed to import: {e}", name=package) from e
        except Exception as e:
            raise ImportError(f"PluginLoader: package '{package}' failed to import: {type(e).__name__}: {e}",
                              name=package) from e

    @staticmethod
    def _defined_classes(module):
        name = module.__name__
        return [obj for obj in vars(module).values() if inspect.isclass(obj) and obj.__module__ == name]

    def getPluginByName(self, name):
        """Return the registered class whose ``__name__`` is ``name``.

        When several registered classes have that name, a warning is logged and the first registered is returned.

        Args:
            name (str): the class name.

        Raises:
            KeyError: no registered class has that name (the message lists the registered ones).
        """
        matches = [cls for cls in self._plugins if cls.__name__ == name]
        if not matches:
            loaded = ", ".join(f"{c.__module__}.{c.__qualname__}" for c in self._plugins) or "none"
            raise KeyError(f"PluginLoader: no plugin named '{name}'. Loaded: {loaded}")
        if len(matches) > 1:
            where = ", ".join(c.__module__ for c in matches)
            log.warn(_TAG, f"Several plugins are named '{name}' ({where}); using {matches[0].__module__}.{name}")
        return matches[0]

    def hasPlugin(self, name):
        """Return True when a registered class is named ``name``."""
        return any(cls.__name__ == name for cls in self._plugins)

    def __iter__(self):
        """Iterate over the registered classes in registration order."""
        return iter(list(self._plugins))

    def __len__(self):
        """Return the number of registered classes."""
        return len(self._plugins)
