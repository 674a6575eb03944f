"""The plugins a ``plugin.xml`` exports, found by name the way ``rqt_gui -s NAME`` finds them.

rqt matches the ``-s`` argument, case-insensitively, as a substring of each plugin's id
(``<package>/<class name>``) and of its full name (the class type, e.g. ``skiros2_gui.gui.Skiros``), and
refuses a name that matches none or several. :func:`find_plugins` does the same, except that an exact
match of a class name or id wins over substring matches (``-s Skiros`` is the combined plugin, not
"ambiguous").
"""

from __future__ import annotations

import dataclasses
import importlib
import xml.etree.ElementTree as ET

__all__ = ["PluginDescriptor", "PluginNotFound", "find_plugins", "load_plugin_class", "read_plugin_xml"]


class PluginNotFound(LookupError):
    """No plugin, or more than one, matches a name (the message lists the plugins)."""


@dataclasses.dataclass(frozen=True)
class PluginDescriptor:
    package: str
    class_name: str       # the <class name=...>
    class_type: str       # the Python class, e.g. skiros2_gui.gui.Skiros
    label: str
    description: str
    icon: str

    @property
    def plugin_id(self):
        return f"{self.package}/{self.class_name}"

    @property
    def full_name(self):
        return self.class_type


def read_plugin_xml(path, package):
    """The descriptors of a plugin.xml (``<library><class name type base_class_type>...``)."""
    root = ET.parse(path).getroot()
    out = []
    for cls in root.iter("class"):
        qtgui = cls.find("qtgui")
        label = qtgui.findtext("label", "") if qtgui is not None else ""
        icon = qtgui.findtext("icon", "") if qtgui is not None else ""
        tip = qtgui.findtext("statustip", "") if qtgui is not None else ""
        out.append(PluginDescriptor(package, cls.get("name", ""), cls.get("type", ""), label,
                                    (cls.findtext("description", "") or tip).strip(), icon))
    return out


def find_plugins(descriptors, name):
    """The one descriptor ``name`` designates.

    Raises:
        PluginNotFound: none or several match.
    """
    lowered = name.lower()
    exact = [d for d in descriptors if lowered in (d.class_name.lower(), d.plugin_id.lower(), d.class_type.lower())]
    if len(exact) == 1:
        return exact[0]
    matches = [d for d in descriptors if lowered in d.plugin_id.lower() or lowered in d.full_name.lower()]
    listing = "\n".join(f"  {d.plugin_id}  ({d.class_type}): {d.label}" for d in descriptors)
    if not matches:
        raise PluginNotFound(f"No plugin matches '{name}'. The plugins are:\n{listing}")
    if len(matches) > 1:
        raise PluginNotFound(f"'{name}' matches several plugins ({', '.join(d.plugin_id for d in matches)}). "
                             f"The plugins are:\n{listing}")
    return matches[0]


def load_plugin_class(descriptor):
    """Imports the plugin's class."""
    module_name, _, class_name = descriptor.class_type.rpartition(".")
    module = importlib.import_module(module_name)
    return getattr(module, class_name)
