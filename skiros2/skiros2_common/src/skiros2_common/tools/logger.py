"""The SkiROS2 log API: ``import skiros2_common.tools.logger as log; log.info(tag, msg)``.

Every function writes the line ``"[tag] msg"`` through the standard :mod:`logging` module on the logger named
``rosout.skiros2`` (see :data:`LOGGER_NAME`). This module never imports rospy: once a node has called
``rospy.init_node``, rospy has attached its /rosout and terminal handlers to the ``rosout`` logger, and the records
reach them by propagation. Without rospy (plain-Python code, tests) the records propagate to the root logger,
where pytest's ``caplog`` sees them.

The message text carries no colour codes: rospy colours its terminal output by level itself.

Note that ``rospy.init_node`` (re)configures logging and resets the level of child loggers of ``rosout``, so call
:func:`set_level` after it when a node wants a level other than rospy's.
"""

import logging

__all__ = [
    "LOGGER_NAME",
    "assertError",
    "assertInfo",
    "assertOk",
    "assertWarn",
    "debug",
    "error",
    "fatal",
    "get_logger",
    "info",
    "ok",
    "set_level",
    "warn",
    "warning",
]

LOGGER_NAME = "rosout.skiros2"
"""Name of the :class:`logging.Logger` every function of this module writes to (a child of rospy's ``rosout``)."""

_logger = logging.getLogger(LOGGER_NAME)
# rosgraph's RospyLogger (the logger class once rospy is imported) ignores ``stacklevel`` and names the outermost
# frame as the caller; this logger always uses the standard lookup, so records point at the caller of info() etc.
_logger.findCaller = logging.Logger.findCaller.__get__(_logger)

_LEVEL_NAMES = {
    "debug": logging.DEBUG,
    "info": logging.INFO,
    "ok": logging.INFO,
    "warn": logging.WARNING,
    "warning": logging.WARNING,
    "error": logging.ERROR,
    "fatal": logging.CRITICAL,
    "critical": logging.CRITICAL,
    "notset": logging.NOTSET,
}


def get_logger():
    """Return the :class:`logging.Logger` this module writes to.

    Returns:
        logging.Logger: the logger named :data:`LOGGER_NAME`.
    """
    return _logger


def set_level(level):
    """Set the minimum level of the SkiROS2 logger.

    Args:
        level: a :mod:`logging` level (``logging.DEBUG``, 10, ...) or a level name, case-insensitive
            (``"debug"``, ``"info"``, ``"ok"``, ``"warn"``/``"warning"``, ``"error"``, ``"fatal"``/``"critical"``,
            ``"notset"``).

    Raises:
        ValueError: the name is not a known level.
        TypeError: ``level`` is neither an int nor a str.
    """
    if isinstance(level, str):
        try:
            value = _LEVEL_NAMES[level.strip().lower()]
        except KeyError:
            raise ValueError(f"Unknown log level name {level!r}; known: {sorted(_LEVEL_NAMES)}") from None
    elif isinstance(level, int) and not isinstance(level, bool):
        value = level
    else:
        raise TypeError(f"Log level must be an int or a level name, got {level!r}")
    _logger.setLevel(value)


def _format(msg, args):
    text = msg if isinstance(msg, str) else str(msg)
    if args:
        try:
            text = text % args
        except (TypeError, ValueError, KeyError):
            # Never raise out of a log call: show the arguments after the message instead.
            text = "{} {}".format(text, " ".join(str(a) for a in args))
    return text


def _emit(level, tag, msg, args):
    if _logger.isEnabledFor(level):
        # stacklevel 3: the record points at the caller of debug()/info()/..., not at this module.
        _logger.log(level, "[%s] %s", tag, _format(msg, args), stacklevel=3)


def debug(tag, msg, *args):
    """Log ``"[tag] msg"`` at DEBUG level; ``args``, when given, are %-formatted into ``msg``."""
    _emit(logging.DEBUG, tag, msg, args)


def info(tag, msg, *args):
    """Log ``"[tag] msg"`` at INFO level; ``args``, when given, are %-formatted into ``msg``."""
    _emit(logging.INFO, tag, msg, args)


def ok(tag, msg, *args):
    """Log a success message ``"[tag] msg"`` (INFO level); ``args``, when given, are %-formatted into ``msg``."""
    _emit(logging.INFO, tag, msg, args)


def warn(tag, msg, *args):
    """Log ``"[tag] msg"`` at WARNING level; ``args``, when given, are %-formatted into ``msg``."""
    _emit(logging.WARNING, tag, msg, args)


warning = warn
"""Alias of :func:`warn`."""


def error(tag, msg, *args):
    """Log ``"[tag] msg"`` at ERROR level; ``args``, when given, are %-formatted into ``msg``."""
    _emit(logging.ERROR, tag, msg, args)


def fatal(tag, msg, *args):
    """Log ``"[tag] msg"`` at CRITICAL level (rospy's FATAL); ``args``, when given, are %-formatted into ``msg``."""
    _emit(logging.CRITICAL, tag, msg, args)


def _assert(level, condition, tag, msg, args):
    if not condition and _logger.isEnabledFor(level):
        _logger.log(level, "[%s] %s", tag, _format(msg, args), stacklevel=3)
    return condition


def assertInfo(condition, tag, msg, *args):
    """Log ``"[tag] msg"`` at INFO level when ``condition`` is false.

    Returns:
        the ``condition`` it was given, unchanged.
    """
    return _assert(logging.INFO, condition, tag, msg, args)


def assertOk(condition, tag, msg, *args):
    """Log the success message ``"[tag] msg"`` (INFO level) when ``condition`` is false.

    Returns:
        the ``condition`` it was given, unchanged.
    """
    return _assert(logging.INFO, condition, tag, msg, args)


def assertWarn(condition, tag, msg, *args):
    """Log ``"[tag] msg"`` at WARNING level when ``condition`` is false.

    Returns:
        the ``condition`` it was given, unchanged.
    """
    return _assert(logging.WARNING, condition, tag, msg, args)


def assertError(condition, tag, msg, *args):
    """Log ``"[tag] msg"`` at ERROR level when ``condition`` is false.

    Returns:
        the ``condition`` it was given, unchanged.
    """
    return _assert(logging.ERROR, condition, tag, msg, args)
