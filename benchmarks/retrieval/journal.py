"""The retrieval benchmark's journal: `DIR/trials.jsonl`, one checked line per trial as it ends.

The header holds the seed and the config (less where the trials run: `bench.workers` and
`ray`, which change no record); a resumed run must match both. Each trial's line is `done`
with its record, `worker_lost` with a record of no attempts whose state says so, or
`interrupted` (the trial is run again on resume). Trial 0's picture (arrays, for the figure)
goes beside it as `DIR/picture.npz`, written before its line. Every record handed on is the
one read back from its line, so a run and its resumption account the very same data.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.longrun.journal import Journal, JournalError, decode, encode
from benchmarks.retrieval.config import RetrievalConfig
from benchmarks.retrieval.trial import TrialSpec, spec_record
from perception.files import atomic_path, json_plain

KIND = "retrieval trials"
FILE, PICTURE = "trials.jsonl", "picture.npz"
FINAL = ("done", "worker_lost")  # a trial with one of these is not run again
STATUSES = (*FINAL, "interrupted")
RECORD_KEYS = ("trial", "state", "reason", "sim_time_s", "wall_time_s", "cpu_time_s",
               "captures", "attempts", "severed")


def run_header(config: RetrievalConfig) -> dict[str, Any]:
    """What a resumed run must share with its journal: the seed and the config."""
    plain = config.to_dict()
    plain.pop("ray", None)
    plain["bench"].pop("workers", None)
    return {"seed": config.bench.seed, "config": plain}


def lost_record(config: RetrievalConfig, index: int, detail: str) -> dict[str, Any]:
    """The record of a trial whose worker processes died: no attempts, state `worker_lost`."""
    return {"trial": index, "spec": spec_record(TrialSpec.draw(config, index)),
            "state": "worker_lost", "reason": detail, "sim_time_s": 0.0, "build_s": 0.0,
            "wall_time_s": 0.0, "cpu_time_s": 0.0, "transitions": 0, "captures": [],
            "attempts": [], "severed": 0}


class TrialJournal:
    """The trials of one run: read from `DIR/trials.jsonl` on resume, appended as they end.

    Args:
        config: the run.
        folder: the output folder; None keeps the trials in memory only.
        resume: go on from the folder's journal (a fresh one when there is none).

    Raises:
        JournalError: the journal does not match `config`, or a line of it is bad.
    """

    def __init__(self, config: RetrievalConfig, folder: Path | None = None,
                 resume: bool = False) -> None:
        self.config, self.folder = config, folder
        self.records: dict[int, dict[str, Any]] = {}
        self.picture: dict[str, Any] | None = None
        self._journal: Journal | None = None
        if folder is None:
            return
        path = folder / FILE
        if resume and path.exists():
            self._journal, entries = Journal.resume(path, KIND, run_header(config))
            self._load(entries)
        else:
            self._journal = Journal.start(path, KIND, run_header(config))
            (folder / PICTURE).unlink(missing_ok=True)

    @property
    def path(self) -> Path | None:
        """The journal file, or None in memory."""
        return None if self._journal is None else self._journal.path

    def missing(self) -> list[int]:
        """The trials still to run, in order."""
        return [i for i in range(self.config.bench.trials) if i not in self.records]

    def finished(self, record: dict[str, Any]) -> dict[str, Any]:
        """Keeps a trial's record (its picture, if any, first, then its line); returns it kept."""
        record = dict(record)
        picture = record.pop("picture", None)
        if picture is not None and self.folder is not None:
            save_picture(self.folder / PICTURE, picture)
        entry = self._write({"trial": record["trial"], "status": "done",
                             "picture": picture is not None, "record": record})
        self.records[record["trial"]] = entry["record"]
        if picture is not None:
            self.picture = picture
        return entry["record"]

    def lost(self, index: int, detail: str, signal: str | None) -> dict[str, Any]:
        """Keeps a trial whose worker processes died, as `worker_lost`; returns its record."""
        entry = self._write({"trial": index, "status": "worker_lost", "signal": signal,
                             "record": lost_record(self.config, index, detail)})
        self.records[index] = entry["record"]
        return entry["record"]

    def interrupted(self, indices: list[int], signal: str) -> None:
        """Notes the trials a signal stopped (run again on resume)."""
        for index in indices:
            self._write({"trial": index, "status": "interrupted", "signal": signal})

    def trials(self) -> list[dict[str, Any]]:
        """The kept records in trial order, trial 0's with its picture as `run_trial` gives it."""
        records = [dict(self.records[i]) for i in sorted(self.records)]
        if self.picture is not None and records and records[0]["trial"] == 0:
            records[0]["picture"] = self.picture
        return records

    def close(self) -> None:
        """Closes the file."""
        if self._journal is not None:
            self._journal.close()

    def _write(self, entry: dict[str, Any]) -> dict[str, Any]:
        if self._journal is None:
            return decode(encode(entry), "memory")
        return self._journal.append(entry)

    def _load(self, entries: list[tuple[int, dict[str, Any]]]) -> None:
        assert self.folder is not None
        lines: dict[int, int] = {}
        for line, entry in entries:
            where = f"{self.path}:{line}"
            index = _check_entry(entry, self.config.bench.trials, where)
            if entry["status"] not in FINAL:
                continue
            if index in lines:
                raise JournalError(f"{where}: trial {index} is already recorded on line "
                                   f"{lines[index]}")
            lines[index] = line
            self.records[index] = entry["record"]
            if index == 0 and entry.get("picture"):
                self.picture = load_picture(self.folder / PICTURE, where)


def _check_entry(entry: dict[str, Any], trials: int, where: str) -> int:
    """The trial of a journal entry, its layout checked; raises JournalError naming the line."""
    index, status = entry.get("trial"), entry.get("status")
    if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < trials:
        raise JournalError(f"{where}: 'trial' must be a trial number 0..{trials - 1}, "
                           f"got {index!r}")
    if status not in STATUSES:
        raise JournalError(f"{where}: 'status' must be one of {list(STATUSES)}, got {status!r}")
    if status in FINAL:
        record = entry.get("record")
        if not isinstance(record, dict):
            raise JournalError(f"{where}: a {status} line needs its trial's 'record'")
        missing = [k for k in RECORD_KEYS if k not in record]
        if missing:
            raise JournalError(f"{where}: the trial's record lacks {missing}")
        if record["trial"] != index:
            raise JournalError(f"{where}: the record is of trial {record['trial']}, the line "
                               f"of trial {index}")
    return index


def save_picture(path: Path, picture: dict[str, Any]) -> None:
    """Writes trial 0's picture (arrays and its leaves) as one .npz, atomically."""
    arrays: dict[str, Any] = {k: np.asarray(picture[k]) for k in ("depth", "K",
                                                                  "T_base_camera")}
    if picture["rgb"] is not None:
        arrays["rgb"] = np.asarray(picture["rgb"])
    leaves = []
    for i, leaf in enumerate(picture["leaves"]):
        arrays[f"corners_{i}"] = np.asarray(leaf["corners_base"])
        if leaf["path_base"] is not None:
            arrays[f"path_{i}"] = np.asarray(leaf["path_base"])
        leaves.append({k: leaf[k] for k in ("order", "candidate", "outcome")})
    arrays["leaves"] = np.array(json.dumps(json_plain(leaves)))
    with atomic_path(path) as tmp, tmp.open("wb") as handle:
        np.savez_compressed(handle, **arrays)


def load_picture(path: Path, where: str) -> dict[str, Any]:
    """Reads a picture `save_picture` wrote; JournalError (naming `where`) if it cannot."""
    try:
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError) as error:
        raise JournalError(f"{where}: trial 0's picture {path} cannot be read ({error}); "
                           "delete that line to run trial 0 again") from None
    leaves = json.loads(str(arrays.pop("leaves")))
    for i, leaf in enumerate(leaves):
        leaf["corners_base"] = arrays.pop(f"corners_{i}")
        leaf["path_base"] = arrays.pop(f"path_{i}", None)
    return {"rgb": arrays.get("rgb"), "depth": arrays["depth"], "K": arrays["K"],
            "T_base_camera": arrays["T_base_camera"], "leaves": leaves}
