"""Unit tests of skiros2_common.tools (plain Python, no ROS master)."""

import logging
import subprocess
import sys
import textwrap
import threading

import pytest

import skiros2_common.tools.logger as log
from skiros2_common.tools import time_keeper
from skiros2_common.tools.decorators import PrettyMetaClass, PrettyObject, abstractmethod, prevent
from skiros2_common.tools.dict_diff import DictDiffer
from skiros2_common.tools.id_generator import IdGen
from skiros2_common.tools.plugin_loader import PluginLoader
from skiros2_common.tools.time_keeper import TimeKeeper


@pytest.fixture
def logs(caplog):
    """Capture every record of the SkiROS2 logger, whatever level a previous test left."""
    previous = log.get_logger().level
    caplog.set_level(logging.DEBUG, logger=log.LOGGER_NAME)
    yield caplog
    log.get_logger().setLevel(previous)


def records(caplog):
    return [(r.levelno, r.getMessage()) for r in caplog.records if r.name == log.LOGGER_NAME]


# --------------------------------------------------------------------------------------------- package / imports

def test_tools_import_no_rospy():
    code = textwrap.dedent("""
        import sys
        import skiros2_common.tools
        import skiros2_common.tools.logger, skiros2_common.tools.id_generator, skiros2_common.tools.decorators
        import skiros2_common.tools.time_keeper, skiros2_common.tools.dict_diff, skiros2_common.tools.plugin_loader
        assert skiros2_common.tools.__doc__
        assert 'rospy' not in sys.modules, 'rospy imported'
    """)
    subprocess.run([sys.executable, "-c", code], check=True)


# ----------------------------------------------------------------------------------------------------- logger

@pytest.mark.parametrize("func, level", [
    (log.debug, logging.DEBUG),
    (log.info, logging.INFO),
    (log.ok, logging.INFO),
    (log.warn, logging.WARNING),
    (log.warning, logging.WARNING),
    (log.error, logging.ERROR),
    (log.fatal, logging.CRITICAL),
])
def test_log_functions_level_and_text(logs, func, level):
    func("MyTag", "hello world")
    assert records(logs) == [(level, "[MyTag] hello world")]
    assert logs.records[-1].funcName == "test_log_functions_level_and_text"  # points at the caller


def test_log_args_formatting(logs):
    log.info("T", "x=%d y=%s", 3, "a")
    log.warn("T", "100% literal")  # no args: '%' kept as is
    log.error("T", "bad %d format", "not-a-number")  # never raises
    log.info("T", 42)  # non-string message
    assert records(logs) == [
        (logging.INFO, "[T] x=3 y=a"),
        (logging.WARNING, "[T] 100% literal"),
        (logging.ERROR, "[T] bad %d format not-a-number"),
        (logging.INFO, "[T] 42"),
    ]


def test_log_no_colour_codes(logs):
    log.ok("T", "done")
    log.error("T", "broken")
    assert all("\x1b" not in r.getMessage() for r in logs.records)


def test_logger_name_and_propagation_to_rosout():
    logger = log.get_logger()
    assert isinstance(logger, logging.Logger)
    assert logger.name == "rosout.skiros2"
    rosout = logging.getLogger("rosout")  # created by rospy.init_node in a node; the child is re-parented to it
    assert logger.parent is rosout

    got = []

    class Handler(logging.Handler):  # stands in for rospy's RosOutHandler
        def emit(self, record):
            got.append((record.levelno, record.getMessage()))

    handler = Handler(logging.DEBUG)
    old_level = rosout.level
    rosout.addHandler(handler)
    rosout.setLevel(logging.DEBUG)
    try:
        log.info("Node", "reaches rosout")
    finally:
        rosout.removeHandler(handler)
        rosout.setLevel(old_level)
    assert got == [(logging.INFO, "[Node] reaches rosout")]


def test_set_level(logs):
    logger = log.get_logger()
    log.set_level("warn")
    assert logger.level == logging.WARNING
    log.debug("T", "hidden")
    log.info("T", "hidden")
    log.warn("T", "shown")
    assert records(logs) == [(logging.WARNING, "[T] shown")]

    log.set_level(logging.DEBUG)
    assert logger.level == logging.DEBUG
    log.set_level("FATAL")
    assert logger.level == logging.CRITICAL
    log.set_level("Error")
    assert logger.level == logging.ERROR
    log.set_level(" info ")
    assert logger.level == logging.INFO
    with pytest.raises(ValueError, match="verbose"):
        log.set_level("verbose")
    with pytest.raises(TypeError):
        log.set_level(None)
    assert logger.level == logging.INFO


@pytest.mark.parametrize("func, level", [
    (log.assertInfo, logging.INFO),
    (log.assertOk, logging.INFO),
    (log.assertWarn, logging.WARNING),
    (log.assertError, logging.ERROR),
])
def test_asserts(logs, func, level):
    assert func(True, "A", "not logged") is True
    assert records(logs) == []
    assert func(False, "A", "failed %s", "check") is False
    assert func(0, "A", "zero") == 0  # the condition comes back unchanged
    assert records(logs) == [(level, "[A] failed check"), (level, "[A] zero")]


# ---------------------------------------------------------------------------------------------------- IdGen

def test_idgen_sequential_and_last():
    gen = IdGen()
    assert gen.getLastId() == -1
    assert len(gen) == 0
    assert [gen.getId() for _ in range(5)] == [0, 1, 2, 3, 4]
    assert gen.getLastId() == 4
    assert len(gen) == 5
    assert gen.hasId(3) and 3 in gen
    assert not gen.hasId(5)


def test_idgen_desired_and_colliding():
    gen = IdGen()
    assert gen.getId(7) == 7
    assert gen.getLastId() == 7
    assert gen.getId(7) == 0  # taken -> lowest free
    assert gen.getId() == 1
    assert gen.getId(2) == 2
    assert gen.getId(-1) == 3
    assert [gen.getId() for _ in range(4)] == [4, 5, 6, 8]  # skips the desired 7
    assert gen.getId(-5) == 9  # negative -> next free
    assert gen.getLastId() == 9
    assert gen.getId("12") == 12  # numeric strings accepted (ids parsed from element ids)


def test_idgen_remove_and_reuse():
    gen = IdGen()
    for _ in range(10):
        gen.getId()
    gen.removeId(3)
    gen.removeId(7)
    gen.removeId(42)  # unknown: ignored
    assert not gen.hasId(3)
    assert len(gen) == 8
    assert gen.getId() == 3
    assert gen.getId() == 7
    assert gen.getId() == 10
    gen.removeId(5)
    assert gen.getId(5) == 5  # a freed id can be asked for again
    assert gen.getId() == 11  # ... and is not handed out twice
    gen.removeId(2)
    gen.removeId(2)  # double remove
    assert gen.getId() == 2
    assert gen.getId() == 12
    gen.removeId(12)  # removing the highest keeps the last id
    assert gen.getLastId() == 12
    assert gen.getId() == 12


def test_idgen_clear():
    gen = IdGen()
    gen.getId(4)
    gen.getId()
    gen.clear()
    assert len(gen) == 0
    assert gen.getLastId() == -1
    assert gen.getId() == 0
    assert gen.getId(4) == 4


def test_idgen_many_is_fast():
    gen = IdGen()
    n = 20000
    assert [gen.getId() for _ in range(n)] == list(range(n))
    for i in range(0, n, 2):
        gen.removeId(i)
    assert [gen.getId() for _ in range(n // 2)] == list(range(0, n, 2))
    assert gen.getId() == n


def test_idgen_thread_safety():
    gen = IdGen()
    threads_n, per_thread = 8, 500
    results = [[] for _ in range(threads_n)]
    barrier = threading.Barrier(threads_n)

    def work(out):
        barrier.wait()
        for i in range(per_thread):
            out.append(gen.getId())
            if i % 5 == 4:  # give some back and take again
                gen.removeId(out.pop())
                out.append(gen.getId())

    threads = [threading.Thread(target=work, args=(results[i],)) for i in range(threads_n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    ids = [i for r in results for i in r]
    assert len(ids) == threads_n * per_thread
    assert len(set(ids)) == len(ids)
    assert set(ids) == set(range(len(ids)))
    assert len(gen) == len(ids)


# ----------------------------------------------------------------------------------------------- decorators

def test_pretty_objects():
    class Meta(metaclass=PrettyMetaClass):
        pass

    class Thing(PrettyObject):
        pass

    assert repr(Meta) == "Meta"
    assert repr(Thing) == "Thing"
    assert isinstance(Thing, PrettyMetaClass)
    t = Thing()
    assert t.class_name == "Thing"
    assert repr(t) == "Thing"
    assert str(t) == "Thing"
    assert repr([t]) == "[Thing]"


def test_abstractmethod():
    class Base:
        @abstractmethod
        def execute(self, x):
            """Do it."""

    class Impl(Base):
        def execute(self, x):
            return x * 2

    class Lazy(Base):
        pass

    assert Base.execute.__name__ == "execute"
    assert Base.execute.__doc__ == "Do it."
    assert Impl().execute(2) == 4
    lazy = Lazy()  # the class is not made abstract
    with pytest.raises(NotImplementedError, match=r"Lazy\.execute"):
        lazy.execute(1)


def test_prevent():
    class Runner:
        def __init__(self):
            self._stopped = False
            self.mode = "idle"
            self.calls = 0

        @prevent(_stopped=True)
        def tick(self, inc=1):
            """Tick."""
            self.calls += inc
            return self.calls

        @prevent(_stopped=True, mode="busy")
        def start(self):
            return "started"

        @prevent(not_there=None)
        def other(self):
            return "ran"

    r = Runner()
    assert r.tick() == 1
    assert r.tick(inc=2) == 3
    assert Runner.tick.__name__ == "tick" and Runner.tick.__doc__ == "Tick."
    r._stopped = True
    assert r.tick() is None
    assert r.calls == 3
    assert r.start() is None
    r._stopped = False
    assert r.start() == "started"
    r.mode = "busy"
    assert r.start() is None  # any matching attribute prevents the call
    assert r.other() == "ran"  # a missing attribute never matches


# ---------------------------------------------------------------------------------------------- TimeKeeper

@pytest.fixture
def clock(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(time_keeper, "monotonic", lambda: now[0])
    return now


def test_time_keeper(clock, logs):
    tk = TimeKeeper("Timer")
    assert tk.get_avg_time() == 0.0
    clock[0] += 1.0
    assert tk.time_from_start() == pytest.approx(1.0)
    tk.tic()
    clock[0] += 0.5
    assert tk.toc() == pytest.approx(0.5)
    clock[0] += 0.5
    assert tk.toc() == pytest.approx(1.0)  # toc does not restart the interval
    for d in (0.1, 0.2, 0.3):
        tk.tic()
        clock[0] += d
        tk.toc()
    assert tk.get_avg_time(3) == pytest.approx(0.2)
    assert tk.get_avg_time(2) == pytest.approx(0.25)
    assert tk.get_avg_time() == pytest.approx((0.5 + 1.0 + 0.6) / 5)  # fewer than n recorded
    assert tk.get_avg_time(0) == 0.0
    assert tk.time_from_start() == pytest.approx(2.6)

    tk.tic()
    clock[0] += 0.25
    assert tk.print_elapsed("step") == pytest.approx(0.25)
    assert records(logs) == [(logging.INFO, "[Timer] step: 0.250000 s")]
    assert tk.get_avg_time(1) == pytest.approx(0.3)  # print_elapsed does not record

    tk.reset()
    assert tk.get_avg_time() == 0.0
    assert tk.time_from_start() == 0.0
    clock[0] += 2.0
    assert tk.toc() == pytest.approx(2.0)


def test_time_keeper_history_bound(clock):
    tk = TimeKeeper(history=3)
    for d in (10.0, 1.0, 2.0, 3.0):
        tk.tic()
        clock[0] += d
        tk.toc()
    assert tk.get_avg_time(10) == pytest.approx(2.0)


def test_time_keeper_real_clock(logs):
    tk = TimeKeeper()
    tk.tic()
    assert tk.toc() >= 0.0
    tk.print_elapsed("x")
    assert records(logs)[0][1].startswith("[TimeKeeper] x: ")


# ---------------------------------------------------------------------------------------------- DictDiffer

def test_dict_differ():
    past = {"a": 1, "b": 2, "c": [1], "d": 4}
    current = {"a": 1, "b": 3, "c": [1], "e": 5}
    d = DictDiffer(current, past)
    assert d.added() == {"e"}
    assert d.removed() == {"d"}
    assert d.changed() == {"b"}
    assert d.unchanged() == {"a", "c"}
    empty = DictDiffer({}, {})
    assert empty.added() == empty.removed() == empty.changed() == empty.unchanged() == set()


# -------------------------------------------------------------------------------------------- PluginLoader

PLUGIN_FILES = {
    "__init__.py": '"""Throwaway plugin package."""\n',
    "base.py": """
        class Base:
            pass

        class Unrelated:
            pass
    """,
    "helpers.py": """
        from .base import Base

        class Helper(Base):          # has a subclass in impl.py: never registered
            pass
    """,
    "impl.py": """
        from .base import Base
        from .helpers import Helper

        class Leaf(Helper):
            pass

        class Dup(Base):
            pass

        class NotAPlugin:
            pass
    """,
    "other.py": """
        from .base import Base
        from .impl import Leaf       # imported, not defined here: not registered again

        class Dup(Base):             # same name as impl.Dup
            pass
    """,
    "broken.py": """
        import skiros2_no_such_module_xyz  # noqa: F401

        from .base import Base

        class Hidden(Base):
            pass
    """,
    "raises.py": """
        raise RuntimeError("boom at import")
    """,
    "sub/__init__.py": "",
    "sub/deep.py": """
        from ..base import Base

        class Deep(Base):
            pass
    """,
    "brokensub/__init__.py": "import skiros2_no_such_module_abc  # noqa: F401\n",
    "brokensub/inner.py": "",
}


@pytest.fixture
def plugin_pkg(tmp_path, monkeypatch):
    name = "skiros2_tools_test_plugins"
    for rel, text in PLUGIN_FILES.items():
        path = tmp_path / name / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield name
    for mod in [m for m in sys.modules if m == name or m.startswith(name + ".")]:
        del sys.modules[mod]


def test_plugin_loader(plugin_pkg, logs):
    loader = PluginLoader()
    assert len(loader) == 0
    base = __import__(plugin_pkg + ".base", fromlist=["Base"]).Base

    new = loader.load(plugin_pkg, base)
    names = sorted(f"{c.__module__.split('.', 1)[1]}.{c.__name__}" for c in new)
    assert names == ["impl.Dup", "impl.Leaf", "other.Dup", "sub.deep.Deep"]
    assert len(loader) == 4
    assert list(loader) == new == loader.plugins
    assert all(issubclass(c, base) and c is not base for c in loader)
    assert not loader.hasPlugin("Helper")  # has a subclass
    assert not loader.hasPlugin("Base")
    assert not loader.hasPlugin("Hidden")  # its module failed
    assert not loader.hasPlugin("NotAPlugin")

    warnings = [m for lvl, m in records(logs) if lvl == logging.WARNING]
    assert any(f"{plugin_pkg}.broken" in m and "skiros2_no_such_module_xyz" in m for m in warnings)
    assert any(f"{plugin_pkg}.raises" in m and "boom at import" in m for m in warnings)
    assert any(f"{plugin_pkg}.brokensub" in m and "skiros2_no_such_module_abc" in m for m in warnings)
    assert all(m.startswith("[PluginLoader] ") for m in warnings)

    assert loader.hasPlugin("Leaf")
    assert loader.getPluginByName("Leaf").__module__ == plugin_pkg + ".impl"
    assert loader.getPluginByName("Deep").__name__ == "Deep"

    logs.clear()
    dup = loader.getPluginByName("Dup")
    assert dup is new[[c.__name__ for c in new].index("Dup")]  # the first registered
    assert any(lvl == logging.WARNING and "Dup" in m for lvl, m in records(logs))

    with pytest.raises(KeyError, match="Nope") as err:
        loader.getPluginByName("Nope")
    assert "Leaf" in str(err.value) and "Deep" in str(err.value)

    # loading again registers nothing new
    assert loader.load(plugin_pkg, base) == []
    assert len(loader) == 4


def test_plugin_loader_other_base_and_single_module(plugin_pkg):
    loader = PluginLoader()
    unrelated = __import__(plugin_pkg + ".base", fromlist=["Unrelated"]).Unrelated
    assert loader.load(plugin_pkg, unrelated) == []
    assert loader.load(plugin_pkg + ".base", object) != []  # a plain module: its own classes
    assert {c.__name__ for c in loader} == {"Unrelated"}  # Base has subclasses


def test_plugin_loader_unknown_package(plugin_pkg):
    loader = PluginLoader()
    with pytest.raises(ImportError, match="skiros2_no_such_package_q.*not found"):
        loader.load("skiros2_no_such_package_q", object)
    with pytest.raises(ImportError, match="not found"):
        loader.load(plugin_pkg + ".missing", object)
    with pytest.raises(ImportError, match="brokensub.*failed to import"):
        loader.load(plugin_pkg + ".brokensub", object)
    assert len(loader) == 0
    with pytest.raises(KeyError, match="none"):
        loader.getPluginByName("X")


def test_records_point_at_the_caller_when_rospy_was_imported_first():
    import subprocess
    import sys

    script = ("import rospy, logging\n"  # rospy first: loggers made afterwards are rosgraph's RospyLogger
              "import skiros2_common.tools.logger as log\n"
              "records = []\n"
              "handler = logging.Handler(); handler.emit = records.append\n"
              "log.get_logger().addHandler(handler); log.set_level('info')\n"
              "def my_caller():\n    log.info('T', 'x')\n"
              "my_caller(); print(records[-1].funcName)\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["my_caller"]
