"""The type names of the wire formats: which Python type each name in a message stands for.

Messages name the type of the values they carry: a Property message's ``dataType``, the ``"type"`` of a Param's
JSON and of each property inside an Element's JSON. A name is looked up in this registry and nowhere else: it is
never imported, evaluated or searched for in a module, so no message can make a process import a module (and run
its top-level code). Known are

- the builtin types the serializer writes: ``str``, ``float``, ``int``, ``bool``, ``dict``, ``list``, ``tuple``,
  ``NoneType`` (and ``unicode``, ``long``, the names clients on Python 2 write);
- the stack's own classes: ``skiros_wm::Element``, ``skiros_wm::Param``, ``skiros_wm::Property`` (also readable
  as ``Element``, ``Param``, ``Property``), registered by ``skiros2_common.ros.utils``;
- what a process registers: ``skiros2_common.ros.utils.registerClass(name, cls, encoder, decoder)`` or
  ``registerCtype(name, cls)`` (``SkillHolder`` is registered by ``skiros2_skill.ros.utils``).

An unknown name raises :class:`DeserializationError`, which names it and says how to register a type.
"""

import skiros2_common.tools.logger as log

__all__ = ["DeserializationError", "TypeRegistry", "types"]

_TAG = "TypeRegistry"
_BUILTIN_TYPES = {"str": str, "float": float, "int": int, "bool": bool, "dict": dict, "list": list, "tuple": tuple,
                  "NoneType": type(None)}
_PYTHON2_ALIASES = {"unicode": str, "long": int}
_SHOWN_CHARS = 80


class DeserializationError(ValueError):
    """A JSON text or message that does not decode into params, properties or elements."""


def _shown(name):
    """``name`` as it may appear in a log line: quoted, escaped and cut (a name is client input)."""
    text = repr(name)
    return text if len(text) <= _SHOWN_CHARS else text[:_SHOWN_CHARS] + f"... ({len(name)} characters)"


class TypeRegistry:
    """Type names <-> Python types, with the encoders and decoders of the registered classes.

    Registration is first come, first kept (as the original's): registering a name or a class again with
    something else logs a warning and changes nothing.
    """

    def __init__(self):
        self._types = {**_BUILTIN_TYPES, **_PYTHON2_ALIASES}
        self._names = {cls: name for name, cls in _BUILTIN_TYPES.items()}
        self._encoders = {}
        self._decoders = {}

    # --- registration ---------------------------------------------------------------------------
    def bind(self, name, cls, shared_name=False):
        """Makes ``name`` the wire name of ``cls`` and ``cls`` the type that ``name`` decodes to.

        What is bound already stays: a class keeps its first wire name (builtins keep theirs), a name keeps the
        class it first stood for. Each conflict is logged as a warning, except, with ``shared_name``, a name
        that already stands for another class (``registerCtype``: two classes sent under one name).

        Raises:
            TypeError: ``name`` is not a non-empty string or ``cls`` not a class.
        """
        if not isinstance(name, str) or not name:
            raise TypeError(f"a type name is a non-empty string, got {name!r}")
        if not isinstance(cls, type):
            raise TypeError(f"type name '{name}': {cls!r} is not a class")
        sent_as = self._names.setdefault(cls, name)
        if sent_as != name:
            log.warn(_TAG, f"{cls.__qualname__} is already sent as '{sent_as}'; '{name}' is not its wire name")
        stands_for = self._types.setdefault(name, cls)
        if stands_for is not cls and not shared_name:
            log.warn(_TAG, f"type name '{name}' already stands for {stands_for.__module__}."
                           f"{stands_for.__qualname__}; {cls.__module__}.{cls.__qualname__} is not registered")

    def alias(self, name, cls):
        """Makes ``name`` decode to ``cls`` too (the class keeps its wire name)."""
        stands_for = self._types.setdefault(name, cls)
        if stands_for is not cls:
            log.warn(_TAG, f"type name '{name}' already stands for {stands_for.__qualname__}; not an alias of "
                           f"{cls.__qualname__}")

    def add_encoder(self, cls, encoder):
        """``encoder(json_encoder, obj)`` turns an instance of ``cls`` into JSON-able data."""
        kept = self._encoders.setdefault(cls, encoder)
        if kept is not encoder:
            log.warn(_TAG, f"{cls.__qualname__} already has an encoder; the new one is ignored")

    def add_decoder(self, name, decoder):
        """``decoder(data)`` rebuilds an object from the JSON data of a value of type ``name``."""
        kept = self._decoders.setdefault(name, decoder)
        if kept is not decoder:
            log.warn(_TAG, f"type name '{name}' already has a decoder; the new one is ignored")

    # --- lookup ---------------------------------------------------------------------------------
    def _registered_base(self, cls, table):
        for base in cls.__mro__:
            if base in table:
                return base
        return None

    def name_of(self, cls):
        """The wire name of ``cls``: its registered name, else that of its nearest registered or builtin base
        (a numpy float64 is sent as ``float``), else its ``__name__`` (which no receiver decodes)."""
        name = self._names.get(cls)
        if name is not None:
            return name
        base = self._registered_base(cls, self._names)
        return self._names[base] if base is not None else cls.__name__

    def type_of(self, name):
        """The type that the wire name ``name`` stands for.

        Raises:
            DeserializationError: ``name`` is not a registered type name (nothing is imported to find it).
        """
        if not isinstance(name, str):
            raise DeserializationError(f"a type name must be a string, got {_shown(name)}")
        cls = self._types.get(name)
        if cls is None:
            raise DeserializationError(
                f"unknown type name {_shown(name)}: type names are looked up, never imported "
                f"(known: {', '.join(sorted(self._types))}). A skill library that sends values of its own class "
                "registers it in every process that decodes them, with "
                "skiros2_common.ros.utils.registerClass(name, cls, encoder, decoder) or registerCtype(name, cls)")
        return cls

    def encoder_for(self, cls):
        """The encoder of ``cls`` or of its nearest base that has one, or None."""
        encoder = self._encoders.get(cls)
        if encoder is not None:
            return encoder
        base = self._registered_base(cls, self._encoders)
        return self._encoders[base] if base is not None else None

    def decoder_for(self, name):
        """The decoder registered for the wire name ``name`` (or for the wire name of the class an alias stands
        for), or None."""
        decoder = self._decoders.get(name)
        if decoder is None and name in self._types:
            decoder = self._decoders.get(self._names.get(self._types[name]))
        return decoder

    def known_names(self):
        """Every type name this registry decodes, sorted."""
        return sorted(self._types)


types = TypeRegistry()
"""The registry of this process (the serialization functions of ``skiros2_common.ros.utils`` use it)."""
