"""Durability of the world model: a journal of changes and Turtle snapshots, so that an acknowledged change
survives a crash (SIGKILL) of the server.

Every change of the scene (and of the ontology through the server) is appended to the current journal segment as
one JSON line and flushed to the operating system before the call returns, so before the service answers: a
killed process loses nothing the kernel has (``fsync=True`` also survives a power cut, at a cost measured in the
package README). Every ``compact_every`` records, after a reset or a load, and at a clean shutdown, the journal is
compacted: the scene is written as a Turtle snapshot (with the ontology changes and the properties without values
in its first comment line) and the segments it covers are deleted. The snapshot text is made under the store's lock;
writing and syncing it happens in a background thread, and the old segments are deleted only once the new snapshot
is in place, so a crash at any point leaves a snapshot plus the segments that follow it.

Files, in ``directory``, for a ``key`` (one per server and run, see :func:`journal_key`):

- ``<key>.snapshot.turtle``: the last snapshot; first line ``# skiros2-wm-snapshot {meta JSON}``;
- ``<key>.journal.<n>.jsonl``: segment n; records of segments ``>= meta["segment"]`` follow the snapshot.
"""

from __future__ import annotations

import glob
import json
import os
import queue
import re
import tempfile
import threading
import time

from rdflib.util import from_n3

import skiros2_common.tools.logger as log

__all__ = ["Journal", "JournalError", "apply_ontology_record", "journal_key", "ontology_record"]

_TAG = "Journal"
_MAGIC = "skiros2-wm-snapshot "
_SEGMENT = re.compile(r"\.journal\.(\d+)\.jsonl$")


class JournalError(Exception):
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


class Journal:
    """The journal and snapshots of one world model.

    Args:
        directory: where the files live (created).
        key: file-name key (:func:`journal_key`).
        fsync: fsync every record (survives power loss; costs a disk sync per change).
        compact_every: records per segment before a compaction, at least twice the scene size, so that the
            cost of snapshots stays constant per change (0: only at reset, load and shutdown).
    """

    def __init__(self, directory: str, key: str, fsync: bool = False, compact_every: int = 1000):
        self.directory = os.path.abspath(os.path.expanduser(directory))
        self.key = key
        self.fsync = fsync
        self.compact_every = compact_every
        try:
            os.makedirs(self.directory, exist_ok=True)
        except OSError as e:
            raise JournalError(f"cannot create the journal directory {self.directory}: {e}") from e
        self._wm = None
        self._file = None
        self._segment = 0
        self._count = 0
        self._ontology_records: list = []
        self._jobs: queue.Queue = queue.Queue()
        self._writer = None
        self._failed = None
        self.replayed = 0
        self.replay_errors = 0

    # --- files ----------------------------------------------------------------------------------------------------

    @property
    def snapshot_path(self) -> str:
        return os.path.join(self.directory, f"{self.key}.snapshot.turtle")

    def _segment_path(self, n: int) -> str:
        return os.path.join(self.directory, f"{self.key}.journal.{n:06d}.jsonl")

    def _segments(self) -> list[tuple[int, str]]:
        found = []
        for path in glob.glob(os.path.join(glob.escape(self.directory), glob.escape(self.key) + ".journal.*.jsonl")):
            m = _SEGMENT.search(path)
            if m and os.path.basename(path)[: -len(m.group(0))] == self.key:
                found.append((int(m.group(1)), path))
        return sorted(found)

    @staticmethod
    def read_meta(path: str) -> dict | None:
        """The meta data of a snapshot file, or None (no file, or not a snapshot)."""
        try:
            with open(path, encoding="utf-8") as f:
                first = f.readline()
        except OSError:
            return None
        if not first.startswith("# " + _MAGIC):
            return None
        try:
            return json.loads(first[2 + len(_MAGIC):])
        except ValueError:
            return None

    def has_state(self) -> bool:
        """Whether a snapshot or a segment of this key exists."""
        return os.path.exists(self.snapshot_path) or bool(self._segments())

    def is_closed(self) -> bool:
        """Whether the state was left by a clean shutdown (a snapshot marked closed, no segment after it)."""
        meta = self.read_meta(self.snapshot_path)
        if not meta or not meta.get("closed"):
            return False
        return not any(n >= meta.get("segment", 0) for n, _ in self._segments())

    def discard(self):
        """Delete the files of this key."""
        for _, path in self._segments():
            os.unlink(path)
        if os.path.exists(self.snapshot_path):
            os.unlink(self.snapshot_path)

    def cleanup_others(self, max_age_s: float = 86400.0) -> int:
        """Delete the files of other keys that will never be resumed: cleanly closed ones, and ones untouched for
        ``max_age_s`` (persistent keys are kept). Returns the number of files deleted."""
        keys = set()
        for path in glob.glob(os.path.join(glob.escape(self.directory), "*.snapshot.turtle")):
            keys.add(os.path.basename(path)[: -len(".snapshot.turtle")])
        for path in glob.glob(os.path.join(glob.escape(self.directory), "*.journal.*.jsonl")):
            m = _SEGMENT.search(path)
            if m:
                keys.add(os.path.basename(path)[: -len(m.group(0))])
        deleted = 0
        now = time.time()
        for key in keys - {self.key}:
            if key.endswith("--persistent"):
                continue
            other = Journal.__new__(Journal)
            other.directory, other.key = self.directory, key
            files = [p for _, p in other._segments()] + ([other.snapshot_path] if os.path.exists(
                other.snapshot_path) else [])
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

    # --- resume ---------------------------------------------------------------------------------------------------

    def resume(self, wm, ontology) -> int:
        """Rebuild the state: ontology changes, the snapshot, then the records of the following segments.

        A record that cannot be applied (or a torn last line) is logged and skipped. Returns the number of records
        replayed (:attr:`replay_errors` counts the skipped ones)."""
        meta = self.read_meta(self.snapshot_path)
        first_segment = 0
        self._ontology_records = []
        if meta is not None:
            for entry in meta.get("onto", []):
                self._apply_ontology(ontology, entry)
            wm.ontology_changed()
            wm.load(self.snapshot_path, empty_properties=meta.get("empty", {}))
            first_segment = int(meta.get("segment", 0))
        else:
            wm.reset()
        self.replayed = self.replay_errors = 0
        for n, path in self._segments():
            if n < first_segment:
                continue
            with open(path, encoding="utf-8") as f:
                lines = f.readlines()
            for i, line in enumerate(lines):
                if not line.strip():
                    continue
                try:
                    entry = json.loads(line)
                except ValueError:
                    torn = i == len(lines) - 1 and not line.endswith("\n")
                    if not torn:
                        self.replay_errors += 1
                    log.warn(_TAG, f"{path}:{i + 1}: {'torn last record' if torn else 'unreadable record'} skipped")
                    continue
                try:
                    if entry.get("op", "").startswith("onto"):
                        self._apply_ontology(ontology, entry)
                        wm.ontology_changed()
                    else:
                        wm.apply_record(entry)
                    self.replayed += 1
                except Exception as e:
                    self.replay_errors += 1
                    log.error(_TAG, f"{path}:{i + 1}: record {entry.get('op')!r} not replayed: {e}")
        return self.replayed

    def _apply_ontology(self, ontology, entry):
        try:
            apply_ontology_record(ontology, entry)
        except Exception as e:
            log.error(_TAG, f"ontology record {entry.get('op')!r} in context {entry.get('ctx')!r} not replayed: {e}")
            return
        self._ontology_records.append(entry)

    # --- recording ------------------------------------------------------------------------------------------------

    def attach(self, wm):
        """Start recording the changes of ``wm`` (sets its recorder) after writing a snapshot of its state."""
        self._wm = wm
        existing = self._segments()
        self._segment = (existing[-1][0] if existing else 0)
        self.compact(wait=True)
        wm.recorder = self.record

    def record(self, entry: dict):
        """Append a scene record (called by the world model inside its lock); compacts when due.

        A failed write is logged, not raised: the change is already applied and visible."""
        try:
            self._write(entry)
            if entry.get("op") in ("reset", "load") or (
                    self.compact_every and self._count >= max(self.compact_every, 2 * len(self._wm))):
                self.compact()
        except (OSError, JournalError) as e:
            self._failed = f"journal write failed, changes are not durable: {e}"
            log.error(_TAG, self._failed)

    def record_ontology(self, entry: dict):
        """Append an ontology record (kept through compactions: the snapshot carries them all)."""
        with self._wm.lock:
            self._write(entry)
            self._ontology_records.append(entry)

    def _write(self, entry):
        if self._file is None:
            raise JournalError("the journal is not open")
        self._file.write(json.dumps(entry, separators=(",", ":"), ensure_ascii=False) + "\n")
        self._file.flush()
        if self.fsync:
            os.fdatasync(self._file.fileno())
        self._count += 1

    def compact(self, wait: bool = False, closed: bool = False):
        """Snapshot the scene and start a new segment; the old segments are deleted once the snapshot is written.

        Only the copy of the scene and the switch to a new segment hold the store's lock; the snapshot text is
        made and written by a background thread."""
        wm = self._wm
        with wm.lock:
            self._segment += 1
            state = wm.capture()
            meta = {"version": 1, "key": self.key, "segment": self._segment, "closed": closed, "time": time.time(),
                    "elements": len(wm), "last_id": wm.last_id, "onto": list(self._ontology_records)}
            old = self._file
            self._file = None if closed else open(self._segment_path(self._segment), "a", encoding="utf-8")
            self._count = 0
            if old is not None:
                old.close()
        done = threading.Event()
        self._jobs.put((wm, state, meta, self._segment, done))
        if self._writer is None or not self._writer.is_alive():
            self._writer = threading.Thread(target=self._write_snapshots, name="wm-journal-snapshots", daemon=True)
            self._writer.start()
        if wait:
            done.wait()
            if self._failed:
                raise JournalError(self._failed)

    def _write_snapshots(self):
        while True:
            wm, state, meta, segment, done = self._jobs.get()
            try:
                meta["empty"] = wm.empty_properties(state)
                text = wm.to_turtle(_MAGIC + json.dumps(meta, separators=(",", ":"), ensure_ascii=False), state)
                fd, tmp = tempfile.mkstemp(prefix=f".{self.key}.", suffix=".tmp", dir=self.directory)
                with os.fdopen(fd, "w", encoding="utf-8") as f:
                    f.write(text)
                    f.flush()
                    os.fsync(f.fileno())
                os.chmod(tmp, 0o644)
                os.replace(tmp, self.snapshot_path)
                _fsync_dir(self.directory)
                for n, path in self._segments():
                    if n < segment:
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
        persistent), then stop recording."""
        if self._wm is None:
            return
        if self._wm.recorder == self.record:
            self._wm.recorder = None
        self.compact(wait=True, closed=clean)
        if self._file is not None:
            self._file.close()
            self._file = None
        self._wm = None
