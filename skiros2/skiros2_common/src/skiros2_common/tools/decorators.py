"""Small Python helpers for classes and methods (unrelated to behavior-tree decorators such as ``NoFail``)."""

import functools

__all__ = ["PrettyMetaClass", "PrettyObject", "abstractmethod", "prevent"]


class PrettyMetaClass(type):
    """A metaclass whose classes print as their bare name (``repr(cls) == cls.__name__``)."""

    def __repr__(cls):
        """Return the class name."""
        return cls.__name__


class PrettyObject(metaclass=PrettyMetaClass):
    """A base class whose classes and instances print as the class name."""

    @property
    def class_name(self):
        """str: the name of the object's class."""
        return type(self).__name__

    def __repr__(self):
        """Return the class name."""
        return self.class_name


def abstractmethod(method):
    """Mark a method that subclasses must override.

    Unlike :func:`abc.abstractmethod` it does not make the class abstract: the class can be instantiated, and
    calling the method raises.

    Args:
        method: the function to replace.

    Returns:
        a function with the same name and docstring that raises :class:`NotImplementedError` naming the class
        and the method.
    """

    @functools.wraps(method)
    def not_implemented(self, *args, **kwargs):
        owner = self.__name__ if isinstance(self, type) else type(self).__name__
        raise NotImplementedError(f"{owner}.{method.__name__}() is abstract: the class must implement it")

    return not_implemented


def prevent(**attrs):
    """Skip a method call while an instance attribute has a given value.

    Example::

        @prevent(_stopped=True)
        def tick(self): ...

    Args:
        **attrs: attribute name -> value; the call is skipped when any named attribute of the instance currently
            equals its value (a missing attribute never matches).

    Returns:
        a method decorator; the decorated method returns None when the call is skipped.
    """
    missing = object()

    def decorator(method):
        @functools.wraps(method)
        def wrapper(self, *args, **kwargs):
            for name, value in attrs.items():
                current = getattr(self, name, missing)
                if current is not missing and current == value:
                    return None
            return method(self, *args, **kwargs)

        return wrapper

    return decorator
