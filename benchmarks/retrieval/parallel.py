"""Where the trials run: this process, worker processes (`workers`), or Ray tasks.

Each trial depends only on the config and its index (`TrialSpec.draw`), so the three give the
same records whatever runs where; they are returned in trial order. Every finished trial goes
to the run's journal (`benchmarks.retrieval.journal`) as it ends, and only the trials missing
from it are run. SIGINT or SIGTERM stops the run (`benchmarks.longrun.stop`): the trials
running then are noted as interrupted and `Interrupted` is raised. A worker process that dies
has its trial retried once in a fresh one, then recorded as `worker_lost`; Ray retries its
tasks once the same way (`max_retries`).

Trials run elsewhere are handed out one at a time, the longest first by their estimates
(`benchmarks.retrieval.estimate`), so no worker is left with a long trial while the others
are idle; in this process they run in trial order (one worker's time is the same in any
order). The progress (`benchmarks.retrieval.progress`: a bar on a terminal, else a line per
finished trial on stderr) shows the trials done, the time left and the current stage.
"""

from __future__ import annotations

import queue as queue_module
from collections.abc import Callable, Iterable
from typing import Any

from benchmarks.longrun.pool import Lost, run_pool
from benchmarks.longrun.stop import caught, check, critical, reclaim, stop_signals
from benchmarks.retrieval.config import RetrievalConfig
from benchmarks.retrieval.estimate import estimates, longest_first
from benchmarks.retrieval.journal import TrialJournal
from benchmarks.retrieval.progress import Forecast, Progress, parallel
from benchmarks.retrieval.trial import run_trial
from control.sequencer import Observer

POLL_S = 0.2  # how often the loop reads Ray's progress queue and finished tasks [s]
RETRIES = 1  # fresh processes (or Ray workers) a trial gets after its first one died


def run_trials(config: RetrievalConfig, observers: Iterable[Observer] = (),
               journal: TrialJournal | None = None) -> list[dict]:
    """Runs the trials missing from `journal` where the config says; returns all in order.

    Args:
        config: the run.
        observers: watch trials run in this process (a viewer).
        journal: the run's trials so far, and where each new one goes (None: in memory).

    Raises:
        ValueError: observers (a viewer) with workers or Ray: they live in this process.
        Interrupted: SIGINT or SIGTERM; the finished trials are in the journal.
    """
    observers = list(observers)
    remote = bool(config.ray) or config.bench.workers > 1
    if observers and remote:
        raise ValueError("a viewer records in this process: run without --workers/--ray")
    journal = journal if journal is not None else TrialJournal(config)
    todo, running = journal.missing(), set[int]()
    costs = estimates(config, todo)
    order = longest_first(costs) if remote else todo
    forecast = Forecast(costs, parallel(config.bench.workers, config.ray) if remote else 1)
    with stop_signals(), Progress(config.bench.trials, forecast) as bar:
        try:
            if todo and config.ray:
                _ray(config, order, journal, bar, running)
            elif todo and config.bench.workers > 1:
                run_pool(_worker_trial, (run_trial, config), order, config.bench.workers,
                         _PoolSink(journal, bar), running, RETRIES)
            else:
                _serial(config, order, journal, bar, running, observers)
        except BaseException:
            stop = caught()  # the signal's exception, or what a library made of it
            if stop is None:
                raise
            journal.interrupted(sorted(running), stop.name)
            raise stop from None
    return journal.trials()


def _serial(config: RetrievalConfig, todo: list[int], journal: TrialJournal, bar: Progress,
            running: set[int], observers: list[Observer]) -> None:
    for index in todo:
        running.add(index)
        record = run_trial(config, index, _bar_sink(bar), observers)
        check()  # a trial that met the signal's exception (as its own error) is not kept
        with critical():  # kept and no longer running, both or neither
            kept = journal.finished(record)
            running.discard(index)
        bar.done(kept)


def _bar_sink(bar: Progress) -> Callable[[dict[str, Any]], None]:
    def show(message: dict[str, Any]) -> None:
        check()  # at every transition: a signal whose exception a library swallowed
        bar.show(message)  # redraws (tqdm rate-limits nothing here: ~100 per trial)
    return show


class _PoolSink:
    """The worker pool's news into the journal and the progress."""

    def __init__(self, journal: TrialJournal, bar: Progress) -> None:
        self.journal, self.bar = journal, bar

    def progress(self, message: dict[str, Any]) -> None:
        self.bar.show(message)

    def done(self, index: int, record: dict[str, Any]) -> None:
        self.bar.done(self.journal.finished(record))

    def lost(self, lost: Lost) -> None:
        self.bar.done(self.journal.lost(lost.index, lost.detail, lost.signal))


def _worker_trial(payload: tuple[Callable, RetrievalConfig], index: int,
                  post: Callable[[dict[str, Any]], None]) -> dict:
    """A trial away from this process (a worker or a Ray task), posting its progress."""
    from benchmarks.retrieval.logs import kept_log

    runner, config = payload
    post({"trial": index, "stage": "build"})
    with kept_log() as log:  # the worker's warnings go to the results' log, not the terminal
        record = runner(config, index, post)
    if log:
        record["log"] = [*record.get("log", []), *log]
    return record


def _ray_trial(payload: tuple[Callable, RetrievalConfig], index: int, messages: Any) -> dict:
    return _worker_trial(payload, index, messages.put_nowait)


def _drain(messages: Any, bar: Progress, started: set[int], pending: set[int]) -> None:
    """Shows Ray's progress messages; a trial that posts one has started."""
    while True:
        try:
            message = messages.get_nowait()
        except (queue_module.Empty, EOFError):
            break
        except Exception as error:  # noqa: BLE001 (ray.util.queue.Empty is no queue.Empty)
            if type(error).__name__ == "Empty":
                break
            raise
        bar.show(message)
        if message.get("trial") in pending:
            started.add(message["trial"])


def _ray(config: RetrievalConfig, todo: list[int], journal: TrialJournal, bar: Progress,
         running: set[int]) -> None:
    try:
        import ray
        from ray.util.queue import Queue
    except ImportError:
        raise ValueError("--ray needs Ray: pip install 'ray>=2.9'") from None
    started = _ray_init(ray, config.ray)
    reclaim()  # Ray's core aborts the process on SIGTERM: the run's handlers take it back
    try:
        messages = Queue()
        task = ray.remote(num_cpus=1, max_retries=RETRIES)(_ray_trial)
        refs = {task.remote((run_trial, config), i, messages): i for i in todo}
        try:
            _ray_collect(ray, refs, messages, journal, bar, running)
        except KeyboardInterrupt:
            for ref in refs:
                ray.cancel(ref, force=True)
            raise
        messages.shutdown()
    finally:
        if started:
            ray.shutdown()


def _ray_collect(ray: Any, refs: dict[Any, int], messages: Any, journal: TrialJournal,
                 bar: Progress, running: set[int]) -> None:
    """Journals each Ray task's record as it finishes; a task whose workers died is lost."""
    while refs:
        check()  # a signal whose exception was swallowed (raised in a weakref callback)
        done, _ = ray.wait(list(refs), num_returns=len(refs), timeout=POLL_S)
        _drain(messages, bar, running, set(refs.values()))
        for ref in done:
            index = refs.pop(ref)
            try:
                record = ray.get(ref)
            except ray.exceptions.RayTaskError:
                raise  # the trial's own error
            except ray.exceptions.RayError as error:  # its worker died, RETRIES + 1 times
                first = "".join(str(error).strip().splitlines()[:1])
                with critical():
                    kept = journal.lost(index, f"Ray worker lost, {RETRIES + 1} time(s): "
                                               f"{type(error).__name__}: {first}", None)
                    running.discard(index)
            else:
                with critical():
                    kept = journal.finished(record)
                    running.discard(index)
            bar.done(kept)


def _ray_init(ray: Any, address: str) -> bool:
    """Connects to `address` ('auto' falls back to a new local instance); True if started here."""
    if ray.is_initialized():
        return False
    try:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    except ConnectionError:
        if address != "auto":
            raise ValueError(f"--ray {address}: no Ray cluster answers there") from None
        ray.init(include_dashboard=False, log_to_driver=False)
    return True
