"""Durability of the world model: a journal of changes and checksummed Turtle snapshots, so that an acknowledged
change of any context (the scene, memory contexts) survives a crash (SIGKILL) of the server, and damaged files
never cost more than what they held.

Every change is appended to the current journal segment as one JSON line and flushed to the operating system
*before* it is applied (so before the service answers; ``fsync=True`` also survives a power cut, at a cost
measured in the package README). A change the journal cannot write is refused: the store stays as it was. Every
``compact_every`` records, after a reset or a load, and at a clean shutdown, the journal is compacted: all contexts
are written into one snapshot file, and the segments that neither it nor the previous snapshot needs are deleted.
The copy of the contexts is taken under the store's lock; the text is made and written by a background thread.

Files, in ``directory``, for a ``key`` (one per server and run, see :func:`journal_key`):

- ``<key>.snapshot.turtle``: the last snapshot; ``<key>.snapshot.prev.turtle``: the one before it. First line
  ``# skiros2-wm-snapshot {meta JSON}`` (the segment it precedes, ontology changes, per context its element count,
  highest id number and properties without values, and the SHA-256 of the rest); then per context a line
  ``# skiros2-wm-context <id>`` followed by the context as Turtle;
- ``<key>.journal.<n>.jsonl``: segment n; the records of segments ``>= meta["segment"]`` follow a snapshot.
  Records of contexts other than the scene carry ``"c": <context id>``.

Resuming never discards: a snapshot that does not match its checksum or element counts (emptied, truncated, edited)
is skipped for the previous one, and the journal from there is replayed; without a readable snapshot the journal
alone is replayed. Whenever something could not be read or applied, a copy of every file of the key as it was found
is kept in ``damaged/<key>-<time>/`` and :class:`ResumeReport` says what was lost.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import queue
import re
import shutil
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from rdflib.util import from_n3

import skiros2_common.tools.logger as log

from .errors import WorldModelError
from .turtle_io import parse_turtle

__all__ = ["Journal", "JournalError", "ResumeReport", "apply_ontology_record", "journal_key", "ontology_record"]

_TAG = "Journal"
_MAGIC = "skiros2-wm-snapshot "
_SECTION = "# skiros2-wm-context "
_SCENE = "scene"
_FILE = re.compile(r"^(?P<key>.+?)\.(?:snapshot(?:\.prev)?\.turtle|journal\.(?P<n>\d+)\.jsonl)$")
_VERSION = 2


class JournalError(WorldModelError):
    """A journal directory or file that cannot be used."""


def journal_key(node_name: str, run_id: str, persistent: bool = False) -> str:
    """The file-name key of a server's journal: its node name and the roslaunch run id (or ``persistent``)."""
    raw = f"{node_name.strip('/') or 'wm'}--{'persistent' if persistent else (run_id or 'norun')}"
    return re.sub(r"[^A-Za-z0-9_.\-]", "_", raw.replace("/", "."))


def ontology_record(context: str, statements) -> dict:
    """The record of an ontology change: ``statements`` are ``(value, s, p, o)`` with rdflib terms, applied in
    order (value True adds the triple, False removes it)."""
    return {"op": "onto", "ctx": context, "st": [[bool(v), s.n3(), p.n3(), o.n3()] for v, s, p, o in statements]}


def apply_ontology_record(ontology, entry: dict):
    """Apply an ontology record (:func:`ontology_record`, or ``{"op": "onto_load", "ctx", "path"}``)."""
    if entry.get("op") == "onto_load":
        ontology.load_file(entry["path"], entry.get("ctx") or None)
        return
    ctx = entry.get("ctx", "")
    for value, s, p, o in entry.get("st", []):
        triple = (from_n3(s), from_n3(p), from_n3(o))
        if value:
            ontology.add_triples([triple], ctx)
        else:
            ontology.remove_triples([triple], ctx)


def _fsync_dir(path):
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@dataclass
class ResumeReport:
    """What :meth:`Journal.resume` restored and what it could not."""

    snapshot: str | None = None
    """The snapshot file the state was restored from (None: from the journal alone)."""
    records: int = 0
    """Journal records replayed."""
    failed: list[str] = field(default_factory=list)
    """Records that could not be read or applied: ``file:line: why``."""
    damaged: list[str] = field(default_factory=list)
    """Snapshots that could not be used: ``file: why``."""
    kept_at: str | None = None
    """The folder with a copy of every file as it was found (only when something was wrong)."""

    @property
    def ok(self) -> bool:
        return not self.failed and not self.damaged

    def summary(self) -> str:
        """One paragraph for the log: what was restored, and what was lost and where the files are."""
        source = f"the snapshot {self.snapshot}" if self.snapshot else "the journal alone (no usable snapshot)"
        text = f"restored from {source} and {self.records} journal records"
        if self.ok:
            return text
        lost = [f"damaged snapshot {d}" for d in self.damaged] + [f"record {f}" for f in self.failed[:10]]
        more = f" (and {len(self.failed) - 10} more records)" if len(self.failed) > 10 else ""
        return (f"{text}; NOT restored: " + "; ".join(lost) + more +
                (f"; the files as found are kept in {self.kept_at}" if self.kept_at else ""))


class Journal:
    """The journal and snapshots of the contexts of one world-model server.

    Args:
        directory: where the files live (created; must be writable, else JournalError).
        key: file-name key (:func:`journal_key`).
        fsync: fsync every record (survives power loss; costs a disk sync per change).
        compact_every: records per segment before a compaction, at least twice the number of elements, so that
            the cost of snapshots stays constant per change (0: only at reset, load and shutdown).
    """

    def __init__(self, directory: str, key: str, fsync: bool = False, compact_every: int = 1000):
        self.directory = os.path.abspath(os.path.expanduser(directory))
        self.key = key
        self.fsync = fsync
        self.compact_every = compact_every
        try:
            os.makedirs(self.directory, exist_ok=True)
            with tempfile.TemporaryFile(dir=self.directory) as probe:
                probe.write(b"x")
                probe.flush()
        except OSError as e:
            raise JournalError(f"the journal directory {self.directory} cannot be written: {e}") from e
        self._stores: dict = {}
        self._lock = None
        self._file = None
        self._closed = False
        self._segment = 0
        self._count = 0
        self._ontology_records: list = []
        self._jobs: queue.Queue = queue.Queue()
        self._writer = None
        self._failed = None

    # --- files ----------------------------------------------------------------------------------------------------

    @property
    def snapshot_path(self) -> str:
        return os.path.join(self.directory, f"{self.key}.snapshot.turtle")

    @property
    def previous_snapshot_path(self) -> str:
        return os.path.join(self.directory, f"{self.key}.snapshot.prev.turtle")

    def _segment_path(self, n: int) -> str:
        return os.path.join(self.directory, f"{self.key}.journal.{n:06d}.jsonl")

    def _files_of(self, key) -> list[tuple[int | None, str]]:
        """(segment number or None for snapshots, path) of every file of ``key``."""
        found = []
        for path in glob.glob(os.path.join(glob.escape(self.directory), glob.escape(key) + ".*")):
            m = _FILE.match(os.path.basename(path))
            if m and m.group("key") == key:
                found.append((int(m.group("n")) if m.group("n") else None, path))
        return found

    def _segments(self) -> list[tuple[int, str]]:
        return sorted((n, p) for n, p in self._files_of(self.key) if n is not None)

    @staticmethod
    def read_meta(path: str) -> dict | None:
        """The meta data of a snapshot file, or None (no file, or not a snapshot)."""
        try:
            with open(path, "rb") as f:
                first = f.readline().decode("utf-8", "replace")
        except OSError:
            return None
        if not first.startswith("# " + _MAGIC):
            return None
        try:
            meta = json.loads(first[2 + len(_MAGIC):])
        except ValueError:
            return None
        return meta if isinstance(meta, dict) else None

    def has_state(self) -> bool:
        """Whether a snapshot or a segment of this key exists."""
        return bool(self._files_of(self.key))

    def is_closed(self) -> bool:
        """Whether the state was left by a clean shutdown (a snapshot marked closed, no segment after it)."""
        meta = self.read_meta(self.snapshot_path)
        if not meta or not meta.get("closed"):
            return False
        return not any(n >= meta.get("segment", 0) for n, _ in self._segments())

    def discard(self):
        """Delete the files of this key (a state that must not be resumed: the previous run ended cleanly)."""
        for _, path in self._files_of(self.key):
            os.unlink(path)

    def keep_aside(self, reason: str = "") -> str:
        """Copy every file of this key into ``damaged/<key>-<time>/`` (with a README saying why); returns the
        folder."""
        folder = os.path.join(self.directory, "damaged", f"{self.key}-{time.strftime('%Y%m%d-%H%M%S')}")
        n = 1
        while os.path.exists(folder):
            n += 1
            folder = f"{folder.rsplit('~', 1)[0]}~{n}"
        os.makedirs(folder)
        for _, path in self._files_of(self.key):
            if os.path.islink(path):
                shutil.copy2(path, folder, follow_symlinks=False)  # a link is kept as a link
            elif os.path.isdir(path):
                shutil.copytree(path, os.path.join(folder, os.path.basename(path)), symlinks=True)
            elif os.path.isfile(path):
                shutil.copy2(path, folder)
        with open(os.path.join(folder, "README.txt"), "w", encoding="utf-8") as f:
            f.write(f"World-model journal files of {self.key} as found at {time.ctime()}.\n{reason}\n")
        return folder

    def cleanup_others(self, max_age_s: float = 86400.0) -> int:
        """Delete the files of other keys that will never be resumed: cleanly closed ones, and ones untouched for
        ``max_age_s`` (persistent keys are kept). Returns the number of files deleted."""
        keys = set()
        for path in glob.glob(os.path.join(glob.escape(self.directory), "*")):
            m = _FILE.match(os.path.basename(path))
            if m:
                keys.add(m.group("key"))
        deleted = 0
        now = time.time()
        for key in keys - {self.key}:
            if key.endswith("--persistent"):
                continue
            other = Journal.__new__(Journal)
            other.directory, other.key = self.directory, key
            files = [p for _, p in other._files_of(key)]
            try:
                newest = max(os.path.getmtime(p) for p in files)
            except (OSError, ValueError):
                continue
            if other.is_closed() or now - newest > max_age_s:
                for p in files:
                    try:
                        os.unlink(p)
                        deleted += 1
                    except OSError:
                        pass
        return deleted

    # --- snapshots ------------------------------------------------------------------------------------------------

    @staticmethod
    def read_snapshot(path: str) -> tuple[dict, dict]:
        """The meta data and the Turtle text of each context of a snapshot file, checked against its checksum.
        Raises JournalError saying what is wrong (not a snapshot, unreadable header, damaged or truncated)."""
        if not os.path.isfile(path):
            raise JournalError("it is not a regular file")
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as e:
            raise JournalError(f"cannot read it: {e}") from None
        first, _, body = data.partition(b"\n")
        try:
            header = first.decode("utf-8")
        except UnicodeDecodeError:
            raise JournalError("its first line is not text (not a snapshot, or damaged)") from None
        if not header.startswith("# " + _MAGIC):
            raise JournalError("no snapshot header on its first line" + (" (the file is empty)" if not data else ""))
        try:
            meta = json.loads(header[2 + len(_MAGIC):])
            if not isinstance(meta, dict):
                raise ValueError("not an object")
        except ValueError as e:
            raise JournalError(f"its header is damaged ({e})") from None
        if meta.get("version", 1) < 2:  # snapshots of the first format: the scene only, no checksum
            return meta, {_SCENE: body.decode("utf-8", "replace")}
        if hashlib.sha256(body).hexdigest() != meta.get("sha256"):
            raise JournalError("its content does not match its checksum (damaged or truncated)")
        sections, name, lines = {}, None, []
        for line in body.decode("utf-8").splitlines(keepends=True):
            if line.startswith(_SECTION):
                if name is not None:
                    sections[name] = "".join(lines)
                name, lines = line[len(_SECTION):].strip(), []
            else:
                lines.append(line)
        if name is not None:
            sections[name] = "".join(lines)
        wanted = set(meta.get("contexts", {}))
        if set(sections) != wanted:
            raise JournalError(f"it holds the contexts {sorted(sections)}, its header lists {sorted(wanted)}")
        return meta, sections

    def _restore_snapshot(self, path, ontology, stores, make_context, report):
        """Load a snapshot into the stores (ontology records first). Raises JournalError: unusable snapshot."""
        meta, sections = self.read_snapshot(path)
        graphs = {}
        for ctx, text in sections.items():
            try:
                graphs[ctx] = parse_turtle(text=text, where=f"{path} (context {ctx})")
            except WorldModelError as e:
                raise JournalError(str(e)) from None
        self._ontology_records = []
        for entry in meta.get("onto", []):
            self._apply_ontology(ontology, entry, report, f"{path}: ontology record")
        for wm in stores.values():
            wm.ontology_changed()
        info = meta.get("contexts") or {_SCENE: {"elements": meta.get("elements"), "last_id": meta.get("last_id"),
                                                 "empty": meta.get("empty", {})}}
        for ctx, graph in graphs.items():
            wm = self._store(ctx, stores, make_context)
            details = info.get(ctx, {})
            try:
                n = wm.load(None, graph=graph, where=f"{path} (context {ctx})", empty_properties=details.get("empty"))
            except WorldModelError as e:
                raise JournalError(str(e)) from None
            expected = details.get("elements")
            if expected is not None and n != expected:
                raise JournalError(f"context {ctx} holds {n} elements, its header says {expected} (damaged)")
            if details.get("last_id") is not None:
                wm.advance_ids(int(details["last_id"]))
        return int(meta.get("segment", 0))

    @staticmethod
    def _store(ctx, stores, make_context):
        wm = stores.get(ctx)
        if wm is None:
            if make_context is None:
                raise JournalError(f"context {ctx!r} cannot be restored here")
            wm = stores[ctx] = make_context(ctx)
        return wm

    # --- resume ---------------------------------------------------------------------------------------------------

    def resume(self, stores, ontology, make_context: Callable | None = None) -> ResumeReport:
        """Rebuild the state: the newest usable snapshot (ontology changes first), then the records that follow.

        Args:
            stores: ``{context id: WorldModel}`` (the scene at least), or the scene's WorldModel.
            ontology: the Ontology to apply ontology records to.
            make_context: ``make_context(id) -> WorldModel`` for contexts found in the files (None: scene only).

        Never raises for what is in the files: what cannot be used is reported (see the module doc)."""
        if not isinstance(stores, dict):
            stores = {_SCENE: stores}
        report = ResumeReport()
        first_segment, damaged = None, []
        for path in (self.snapshot_path, self.previous_snapshot_path):
            if not os.path.exists(path):
                continue
            try:
                first_segment = self._restore_snapshot(path, ontology, stores, make_context, report)
                report.snapshot = path
                break
            except JournalError as e:
                report.damaged.append(f"{path}: {e}")
                damaged.append(path)
                log.error(_TAG, f"snapshot {path} not usable: {e}")
                for wm in stores.values():  # a snapshot may fail after some of its contexts were loaded
                    wm.reset()
        if first_segment is None:
            first_segment = 0
            for wm in stores.values():
                wm.reset()
        for n, path in self._segments():
            if n >= first_segment:
                self._replay_segment(path, stores, ontology, make_context, report)
        if not report.ok:
            try:
                report.kept_at = self.keep_aside("\n".join(report.damaged + report.failed))
            except OSError as e:
                log.error(_TAG, f"cannot keep a copy of the damaged journal files: {e}; they are left in place")
                return report
            for path in damaged:  # a damaged snapshot (kept aside) must not be taken for a good one again
                if os.path.isdir(path) and not os.path.islink(path):
                    shutil.rmtree(path)
                else:
                    os.unlink(path)
        return report

    def _replay_segment(self, path, stores, ontology, make_context, report):
        if not os.path.isfile(path):
            report.failed.append(f"{path}: not a regular file (a device or a folder): not read")
            return
        try:
            with open(path, "rb") as f:
                raw = f.read()
        except OSError as e:
            report.failed.append(f"{path}: cannot read the segment: {e}")
            return
        lines = raw.split(b"\n")
        for i, line in enumerate(lines):
            if not line.strip():
                continue
            where = f"{path}:{i + 1}"
            try:
                entry = json.loads(line.decode("utf-8"))
                if not isinstance(entry, dict):
                    raise ValueError("not a record")
            except ValueError:
                if i == len(lines) - 1:  # the last line has no newline: a write the crash cut short
                    log.warn(_TAG, f"{where}: torn last record skipped")
                else:
                    report.failed.append(f"{where}: unreadable record")
                continue
            try:
                if str(entry.get("op", "")).startswith("onto"):
                    self._apply_ontology(ontology, entry, report, where)
                    for wm in stores.values():
                        wm.ontology_changed()
                else:
                    lost = self._store(entry.get("c", _SCENE), stores, make_context).apply_record(entry)
                    report.failed.extend(f"{where}: {entry.get('op')!r}: {what} (not restored)" for what in lost)
                report.records += 1
            except Exception as e:  # a record that cannot be applied is reported, the next ones still are
                report.failed.append(f"{where}: {entry.get('op')!r} not applied: {type(e).__name__}: {e}")

    def _apply_ontology(self, ontology, entry, report, where):
        try:
            apply_ontology_record(ontology, entry)
        except Exception as e:
            report.failed.append(f"{where}: ontology change in context {entry.get('ctx')!r} not applied: {e}")
            return
        self._ontology_records.append(entry)

    # --- recording ------------------------------------------------------------------------------------------------

    def attach(self, stores):
        """Write a snapshot of the stores (``{context id: WorldModel}`` or the scene's WorldModel) and record their
        changes from now on. Raises JournalError: the snapshot cannot be written."""
        if not isinstance(stores, dict):
            stores = {_SCENE: stores}
        self._stores = dict(stores)
        self._lock = next(iter(stores.values())).lock
        existing = self._segments()
        self._segment = existing[-1][0] if existing else 0
        self.compact(wait=True)
        for wm in self._stores.values():
            wm.recorder = self

    def attach_context(self, wm):
        """Record the changes of a context created after :meth:`attach` (its records recreate it on replay)."""
        with self._lock:
            self._stores[wm.context_id] = wm
            wm.recorder = self

    def write(self, context_id: str, entry: dict):
        """Append a record before its change is applied (called by the world model inside its lock). Raises
        JournalError when it cannot be written: the world model then refuses the change."""
        if context_id != _SCENE:
            entry = {**entry, "c": context_id}
        self._append(json.dumps(entry, separators=(",", ":"), ensure_ascii=False) + "\n")

    def applied(self, context_id: str, entry: dict):
        """The change of a record is applied: compact when due (after a reset or a load, or enough records)."""
        total = sum(len(wm) for wm in self._stores.values())
        if entry.get("op") in ("reset", "load") or (
                self.compact_every and self._count >= max(self.compact_every, 2 * total)):
            try:
                self.compact()
            except (OSError, JournalError) as e:  # the change is journaled: the next snapshot will cover it
                log.error(_TAG, f"compaction failed: {e}")

    def record_ontology(self, entry: dict):
        """Append an ontology record (kept through compactions: the snapshot carries them all). Raises
        JournalError."""
        with self._lock:
            self._append(json.dumps(entry, separators=(",", ":"), ensure_ascii=False) + "\n")
            self._ontology_records.append(entry)

    def _append(self, line: str):
        if self._closed:
            raise JournalError("the journal is closed (the server is shutting down)")
        if self._file is None:  # a failed write closed the segment: try a new one
            try:
                self._open_next_segment()
            except OSError as e:
                raise JournalError(f"cannot open a journal segment in {self.directory}: {e}") from None
        try:
            self._file.write(line)
            self._file.flush()
            if self.fsync:
                os.fdatasync(self._file.fileno())
        except (OSError, ValueError) as e:
            # the line may be half written: it stays the last line of its segment (a torn record, skipped), and
            # the next record goes to a new segment
            try:
                self._file.close()
            except OSError:
                pass
            self._file = None
            raise JournalError(f"cannot write the journal in {self.directory}: {e}") from None
        self._count += 1

    def _open_next_segment(self):
        self._segment += 1
        self._file = open(self._segment_path(self._segment), "a", encoding="utf-8")

    def compact(self, wait: bool = False, closed: bool = False):
        """Snapshot every context and start a new segment; old segments are deleted once the snapshot is written.

        Only the copy of the contexts and the switch to a new segment hold the store's lock; the snapshot text is
        made and written by a background thread. With ``wait``, raises JournalError when it cannot be written."""
        with self._lock:
            old = self._file
            self._file = None
            if old is not None:
                old.close()
            self._segment += 1
            segment = self._segment
            states = {ctx: (wm, wm.capture()) for ctx, wm in self._stores.items()}
            meta = {"version": _VERSION, "key": self.key, "segment": segment, "closed": closed, "time": time.time(),
                    "onto": list(self._ontology_records),
                    "contexts": {ctx: {"elements": len(wm), "last_id": wm.last_id} for ctx, wm in self._stores.items()}}
            self._count = 0
            if closed:
                self._closed = True
            else:
                try:
                    self._file = open(self._segment_path(segment), "a", encoding="utf-8")
                except OSError as e:
                    log.error(_TAG, f"cannot open a journal segment: {e}; the next change will try again")
        done = threading.Event()
        self._jobs.put((states, meta, segment, done))
        if self._writer is None or not self._writer.is_alive():
            self._writer = threading.Thread(target=self._write_snapshots, name="wm-journal-snapshots", daemon=True)
            self._writer.start()
        if wait:
            done.wait()
            if self._failed:
                raise JournalError(self._failed)

    def _write_snapshots(self):
        while True:
            states, meta, segment, done = self._jobs.get()
            try:
                body = "".join(_SECTION + ctx + "\n" + wm.to_turtle("", state) for ctx, (wm, state) in states.items())
                data = body.encode("utf-8")
                for ctx, (wm, state) in states.items():
                    meta["contexts"][ctx]["empty"] = wm.empty_properties(state)
                meta["sha256"] = hashlib.sha256(data).hexdigest()
                header = ("# " + _MAGIC + json.dumps(meta, separators=(",", ":"), ensure_ascii=False) + "\n")
                fd, tmp = tempfile.mkstemp(prefix=f".{self.key}.", suffix=".tmp", dir=self.directory)
                with os.fdopen(fd, "wb") as f:
                    f.write(header.encode("utf-8"))
                    f.write(data)
                    f.flush()
                    os.fsync(f.fileno())
                os.chmod(tmp, 0o644)
                keep_from = segment
                if os.path.exists(self.snapshot_path):
                    previous = self.read_meta(self.snapshot_path)
                    keep_from = int(previous.get("segment", 0)) if previous else 0
                    os.replace(self.snapshot_path, self.previous_snapshot_path)
                os.replace(tmp, self.snapshot_path)
                _fsync_dir(self.directory)
                for n, path in self._segments():
                    if n < keep_from:
                        os.unlink(path)
                self._failed = None
            except Exception as e:  # the writer thread must survive to serve the next snapshot
                self._failed = f"cannot write the snapshot {self.snapshot_path}: {type(e).__name__}: {e}"
                log.error(_TAG, self._failed)
            finally:
                done.set()
                self._jobs.task_done()

    def wait_for_snapshots(self):
        """Blocks until every snapshot handed to the background writer is on disk (and its segments deleted)."""
        self._jobs.join()

    def close(self, clean: bool = True):
        """Final compaction (marked closed when ``clean``: the next start of this key begins afresh unless
        persistent), then stop recording: later changes are refused."""
        if not self._stores or self._closed:
            return
        try:
            self.compact(wait=True, closed=clean)
        finally:
            with self._lock:
                self._closed = True
                if self._file is not None:
                    self._file.close()
                    self._file = None
