"""Base class of reasoner plugins: code that owns some element properties and relations.

A reasoner is loaded by the world model server (from ``~reasoners_pkgs``) and, for data access
(``Element.getData``), in every process that handles elements. The server calls ``parse`` on every
add/update/remove, and ``execute`` starts ``run`` in a daemon thread.
"""

import threading

from skiros2_common.tools.decorators import abstractmethod


class DiscreteReasoner:
    """Plugin base: override the abstract methods; the class name is the reasoner's id."""

    def __init__(self):
        self._stop_requested = threading.Event()
        self._thread = None
        self._wmi = None

    # --- life cycle (server side) ---------------------------------------------------------------
    def init(self, wmi):
        """Called by the server with its dataset (or a world model interface)."""
        self._wmi = wmi

    def execute(self):
        """Starts ``run`` in a daemon thread."""
        self._stop_requested.clear()
        self._thread = threading.Thread(target=self.run, name=self.__class__.__name__, daemon=True)
        self._thread.start()

    def stop(self, timeout=1.0):
        """Asks ``run`` to end and waits up to ``timeout`` seconds."""
        self._stop_requested.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)
        self._thread = None

    @property
    def stopRequested(self):
        return self._stop_requested.is_set()

    def run(self):
        """The reasoner's background loop (default: none). Return when ``stopRequested``."""

    def parse(self, element, action):
        """Checks and completes an element before ``action`` (add, update, remove); False rejects it."""
        return True

    # --- element properties ---------------------------------------------------------------------
    def addProperties(self, element):
        """Tags the element with this reasoner and adds its default properties."""
        element._tag_reasoner(self.__class__.__name__)
        self.onAddProperties(element)

    def removeProperties(self, element):
        """Removes the tag and this reasoner's properties."""
        name = self.__class__.__name__
        if element.hasProperty("skiros:DiscreteReasoner", name):
            element.getProperty("skiros:DiscreteReasoner").removeValue(name)
        self.onRemoveProperties(element)

    def onAddProperties(self, element):
        """Adds the reasoner's properties to the element (default: none)."""

    def onRemoveProperties(self, element):
        """Removes the reasoner's properties from the element (default: none)."""

    @abstractmethod
    def hasData(self, element, get_code):
        """True if the element holds the data ``get_code``."""

    @abstractmethod
    def getData(self, element, get_code):
        """The data ``get_code`` of the element."""

    @abstractmethod
    def setData(self, element, data, set_code):
        """Writes the data ``set_code`` into the element's properties."""

    # --- what the reasoner owns -----------------------------------------------------------------
    def getAssociatedRelations(self):
        """Relation predicates the reasoner computes."""
        return []

    def getAssociatedProperties(self):
        """Property keys the reasoner owns."""
        return []

    def getAssociatedData(self):
        """Data codes for get/setData."""
        return []

    def computeRelations(self, sub, obj, with_metrics=False):
        """The associated relations true between two elements."""
        return []
