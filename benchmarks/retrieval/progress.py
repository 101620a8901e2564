"""What a long run says: the plan at its start, then trials done and the time left.

With a terminal a progress bar (tqdm on stderr) shows the trials done, the expected time left
and the current trial's stage; without one (a log file, a batch job) the bar stays off and one
line per finished trial on stderr says the same. The time left comes from each trial's
estimate (`benchmarks.retrieval.estimate`), corrected as trials finish by the ratio of their
measured wall time to their estimates, and shared over the workers longest first.
"""

from __future__ import annotations

import os
import sys
from typing import Any, TextIO

from tqdm import tqdm

from benchmarks.retrieval.estimate import makespan


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _minutes(seconds: float) -> str:
    minutes = seconds / 60.0
    return "under 1 min" if minutes < 1.0 else f"about {round(minutes)} min"


def parallel(workers: int, ray: str) -> int:
    """Trials that run at once: the workers, at most the machine's cores (Ray: its cores)."""
    cores = os.cpu_count() or 1
    return cores if ray else max(1, min(workers, cores))


def plan_line(trials: int, costs: dict[int, float], workers: int, ray: str, preset: str,
              approach: str) -> str:
    """The run's plan in one line: trials, where they run, the method, the time it may take.

    Args:
        trials: the run's trials.
        costs: the estimated CPU time of each one still to run [s].
        workers: worker processes (1: this process).
        ray: the Ray address, or empty.
        preset: its name.
        approach: the retrieval method.
    """
    todo = len(costs)
    where = f"as Ray tasks on {ray!r}" if ray else (
        f"on {workers} worker processes" if workers > 1 else "in this process")
    done = trials - todo
    kept = f" ({done} already finished)" if done else ""
    seconds = makespan(list(costs.values()), parallel(workers, ray))
    return (f"leaftwin bench: {_plural(todo, 'trial')} of {preset}{kept} {where}, method "
            f"{approach}; {_minutes(seconds)} on a machine like the 2-core one the estimate "
            "was measured on")


class Forecast:
    """The time left of a run, from the trials' estimates and the ones finished so far.

    Args:
        costs: the estimated CPU time of each trial still to run [s].
        at_once: trials that run at the same time.
    """

    def __init__(self, costs: dict[int, float], at_once: int) -> None:
        self.costs, self.at_once = dict(costs), at_once
        self.measured_s = self.estimated_s = 0.0

    def finished(self, index: int, wall_s: float) -> None:
        """A trial ended after `wall_s` [s]; the estimates of the others scale with it."""
        estimate = self.costs.pop(index, None)
        if estimate is not None and wall_s > 0.0:
            self.measured_s += wall_s
            self.estimated_s += estimate

    def left_s(self) -> float:
        """The expected wall time until the last trial ends [s]."""
        scale = self.measured_s / self.estimated_s if self.estimated_s > 0.0 else 1.0
        return scale * makespan(list(self.costs.values()), self.at_once)

    def left(self) -> str:
        """The time left in words ('about 12 min left')."""
        return "done" if not self.costs else f"{_minutes(self.left_s())} left"


class Progress:
    """Trials done and the time left: on the bar with a terminal, one line per trial without.

    Args:
        trials: the run's trials. forecast: the time left of those still to run.
        stream: where it goes (stderr).
    """

    def __init__(self, trials: int, forecast: Forecast, stream: TextIO | None = None) -> None:
        self.trials, self.forecast = trials, forecast
        self.stream = stream or sys.stderr
        self.finished = trials - len(forecast.costs)
        self.stage, self.stage_trial = "", None
        self.bar = tqdm(total=trials, initial=self.finished, desc="trials", unit="trial",
                        file=self.stream, disable=not _is_terminal(self.stream),
                        bar_format="{desc}: {n_fmt}/{total_fmt} |{bar}| {elapsed} elapsed"
                                   "{postfix}")  # tqdm puts ', ' before the postfix
        self._show()

    def show(self, message: dict[str, Any]) -> None:
        """A running trial's stage ('trial 3: approach, leaves 2/5')."""
        words = [str(message["stage"])] if "stage" in message else []
        words += [f"{k} {v}" for k, v in message.items() if k not in ("trial", "stage")]
        self.stage_trial = message.get("trial")
        self.stage = f"trial {self.stage_trial}: {', '.join(words)}"
        self._show()

    def done(self, record: dict[str, Any]) -> None:
        """A trial ended (its record as journaled): counted, announced, the time left anew."""
        self.finished += 1
        self.forecast.finished(record["trial"], float(record.get("wall_time_s", 0.0)))
        if record["trial"] == self.stage_trial:  # its last stage is over
            self.stage, self.stage_trial = "", None
        announce(record, self.finished, self.trials, self.forecast.left(), self.stream)
        self.bar.update()
        self._show()

    def close(self) -> None:
        """Ends the bar."""
        self.bar.close()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _show(self) -> None:
        left = self.forecast.left()
        self.bar.set_postfix_str(f"{left}; {self.stage}" if self.stage else left)


def _is_terminal(stream: TextIO) -> bool:
    isatty = getattr(stream, "isatty", None)
    return bool(callable(isatty) and isatty())


def announce(record: dict[str, Any], finished: int, trials: int, left: str,
             stream: TextIO | None = None) -> None:
    """One line per finished trial on stderr when it is no terminal (the bar is off then)."""
    stream = stream or sys.stderr
    if _is_terminal(stream):
        return
    detections = record.get("attempts", [])  # one record per detected leaf, attempted or not
    viable = sum(bool(a.get("viable")) for a in detections)
    captured = sum(bool(a.get("captured")) for a in detections)
    print(f"trial {record.get('trial')} {record.get('state', '?')}: "
          f"{_plural(len(detections), 'detection')}, {viable} viable, {captured} captured, "
          f"{record.get('sim_time_s', 0.0):.1f} s simulated ({finished} of {trials} trials, "
          f"{left})", file=stream, flush=True)
