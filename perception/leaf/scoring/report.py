"""Summaries of scored frames and their tables beside the dissertation's published numbers."""

from __future__ import annotations

import numpy as np

from perception.leaf.scoring.calibration import expected_calibration_error, reliability
from perception.leaf.scoring.cutter import summarize_cutter
from perception.leaf.scoring.metrics import FrameScore

# The dissertation's figures (Tables 3.1 and 3.2): detection rate indoors / outdoors, centre
# error per axis [mm] and orientation error [deg], mean and standard deviation.
DISSERTATION = {
    "detection_rate": {"indoor": 0.800, "outdoor": 0.798},
    "mean": {"dx": 8.28, "dy": 14.38, "dz": 15.54, "orientation": 5.3},
    "std": {"dx": 7.46, "dy": 5.46, "dz": 6.69, "orientation": 15.5},
}
CONFIDENT = 0.6  # detections at least this sure of their stem side
# Targets less confident are skipped. Chosen on the calibration views (indoor, 40 frames, seed
# 1) with the confidence's weights of that seed: the targets' blade-base error p90 was 15.8 mm at
# 0.7, 12.0 at 0.75 and 8.6 at 0.8 (242, 208, 174 targets); 0.8 is the first step with a margin
# under the 12 mm the cutter allows.
SKIP_BELOW = 0.8
ERROR_KEYS = ("dx", "dy", "dz", "orientation", "midrib", "normal", "stem", "tip", "length",
              "width")


def _rate(num: int, den: int) -> float | None:
    return num / den if den else None


def summarize(scores: list[FrameScore]) -> dict[str, object]:
    """Totals, rates and error statistics over frames.

    Returns:
        JSON-ready dict: counts; detection_rate (leaves >= 60 % visible), facing_rate (those
        seen within 70° of face-on), touching_rate
        (leaves touching others of their whorl), false_positive_rate (share of detections);
        per error key mean, std, median and mean_abs (mm or deg); stem_tip_ok and
        upper_side_ok shares, and stem_tip_ok among the detections with score >= 0.6.
    """
    total = {k: int(sum(getattr(s, k) for s in scores)) for k in (
        "eligible", "detected", "facing_eligible", "facing_detected", "touching_eligible",
        "touching_detected", "detections", "false_positives", "discoloured_passed",
        "partial_detected")}
    errors = [e for s in scores for e in s.errors]
    out: dict[str, object] = {
        "frames": len(scores), **total,
        "detection_rate": _rate(total["detected"], total["eligible"]),
        "facing_rate": _rate(total["facing_detected"], total["facing_eligible"]),
        "touching_rate": _rate(total["touching_detected"], total["touching_eligible"]),
        "false_positive_rate": _rate(total["false_positives"], total["detections"]),
        "matched": len(errors),
    }
    stats: dict[str, dict[str, float]] = {}
    for key in ERROR_KEYS:
        values = np.array([e[key] for e in errors]) if errors else np.zeros(0)
        stats[key] = {
            "mean": float(values.mean()) if len(values) else float("nan"),
            "std": float(values.std()) if len(values) else float("nan"),
            "median": float(np.median(values)) if len(values) else float("nan"),
            "mean_abs": float(np.abs(values).mean()) if len(values) else float("nan"),
        }
    out["errors"] = stats
    for key in ("stem_tip_ok", "upper_side_ok"):
        out[key] = float(np.mean([e[key] for e in errors])) if errors else None
    sure = [e for e in errors if e.get("score", 0.0) >= CONFIDENT]
    out["confident_share"] = len(sure) / len(errors) if errors else None
    sure_ok = [e["stem_tip_ok"] for e in sure]
    out["stem_tip_ok_confident"] = float(np.mean(sure_ok)) if sure else None
    rows = [r for s in scores for r in s.cutter]
    if rows:
        out["cutter"] = cutter_groups(scores)
        out["reliability"] = reliability_tables(scores)
    return out


def is_confident(row: dict[str, float]) -> bool:
    """A detection that calls itself a target, at least SKIP_BELOW confident."""
    return bool(row.get("target") and row.get("confidence", 0.0) >= SKIP_BELOW)


def is_target(row: dict[str, float]) -> bool:
    """A candidate the detection calls a target, at least SKIP_BELOW confident."""
    return bool(row.get("candidate")) and is_confident(row)


def cutter_groups(scores: list[FrameScore]) -> dict[str, dict[str, object]]:
    """The cutter figures of every matched detection, of the queued ones and of the targets.

    "all": every match on a healthy leaf; "candidates": those the sequencer would queue;
    "targets": the candidates the detections call targets at least SKIP_BELOW confident;
    "confident": every such detection, in the arm's reach or not.
    """
    rows = [r for s in scores for r in s.cutter]
    queued = [r for r in rows if r.get("candidate")]
    chosen = [o for s in scores for o in s.outcomes if is_target(o)]
    sure = [o for s in scores for o in s.outcomes if is_confident(o)]
    return {
        "all": summarize_cutter(rows, sum(s.detections for s in scores),
                                sum(s.false_positives for s in scores)),
        "candidates": summarize_cutter(queued, sum(s.candidates for s in scores),
                                       sum(s.candidate_false_positives for s in scores)),
        "targets": summarize_cutter([r for r in queued if is_target(r)], len(chosen),
                                    sum(not o["matched"] for o in chosen)),
        "confident": summarize_cutter([r for r in rows if is_confident(r)], len(sure),
                                      sum(not o["matched"] for o in sure)),
    }


def reliability_tables(scores: list[FrameScore]) -> dict[str, object]:
    """Predicted confidence against the observed usable-target rate, all and queued."""
    out: dict[str, object] = {}
    for name, keep in (("all", lambda o: True), ("candidates", lambda o: o["candidate"])):
        chosen = [o for s in scores for o in s.outcomes if keep(o)]
        table = reliability(np.array([o["confidence"] for o in chosen]),
                            np.array([o["usable"] for o in chosen]))
        out[name] = {"bins": table, "calibration_error": expected_calibration_error(table)}
    return out


def _pct(value: object) -> str:
    return "n/a" if value is None else f"{100 * float(value):.1f}%"  # type: ignore[arg-type]


def format_report(summary: dict[str, object], setting: str = "indoor") -> str:
    """The summary as text: detection counts (Table 3.1) and pose errors (Table 3.2 layout).

    Args:
        summary: output of `summarize`.
        setting: "indoor" or "outdoor", which of the dissertation's detection rates to show.
    """
    e = summary["errors"]
    assert isinstance(e, dict)
    rates = DISSERTATION["detection_rate"]
    theirs = rates.get(setting, rates["indoor"])
    lines = [
        f"frames {summary['frames']}, detections {summary['detections']}, matched leaves "
        f"{summary['matched']}",
        "",
        f"{'':34}{'this':>10}{'dissertation':>14}",
        f"{'detection (>= 60% visible)':34}{_pct(summary['detection_rate']):>10}"
        f"{_pct(theirs):>14}   ({summary['detected']}/{summary['eligible']})",
        f"{'  of those within 70° of face-on':34}{_pct(summary['facing_rate']):>10}{'':>14}"
        f"   ({summary['facing_detected']}/{summary['facing_eligible']})",
        f"{'detection, touching whorl leaves':34}{_pct(summary['touching_rate']):>10}{'':>14}"
        f"   ({summary['touching_detected']}/{summary['touching_eligible']})",
        f"{'false positives / detections':34}{_pct(summary['false_positive_rate']):>10}"
        f"{'':>14}   ({summary['false_positives']})",
        f"{'discoloured leaves passed':34}{summary['discoloured_passed']:>10}",
        f"{'stem and tip the right way round':34}{_pct(summary['stem_tip_ok']):>10}",
        f"{'  of those with score >= 0.6':34}{_pct(summary['stem_tip_ok_confident']):>10}"
        f"{'':>14}   ({_pct(summary['confident_share'])} of detections)",
        f"{'normal on the upper side':34}{_pct(summary['upper_side_ok']):>10}",
        "",
        f"{'error':14}{'Δx mm':>9}{'Δy mm':>9}{'Δz mm':>9}{'orient °':>10}{'midrib °':>10}"
        f"{'normal °':>10}",
    ]
    lines += _error_rows(e)
    if "cutter" in summary:
        lines += ["", *cutter_rows(summary["cutter"])]  # type: ignore[arg-type]
    if "reliability" in summary:
        lines += ["", *reliability_rows(summary["reliability"])]  # type: ignore[arg-type]
    return "\n".join(lines)


def _mm(spread: object, digits: int = 1) -> str:
    s = spread if isinstance(spread, dict) else {}
    if s.get("median") is None:
        return "n/a"
    return f"{s['median']:.{digits}f} / {s['p90']:.{digits}f}"


def cutter_rows(groups: dict[str, dict]) -> list[str]:
    """What the cutter gets, for every matched detection and for the queued ones."""
    names = ("all", "candidates", "targets", "confident")
    rows = [f"{'for the cutter (median / p90)':34}" + "".join(f"{n:>16}" for n in names)]
    for key, label, digits in (("blade_base_error_mm", "blade base error mm", 1),
                               ("petiole_point_error_mm", "cut point error mm", 1),
                               ("tip_error_mm", "tip error mm", 1),
                               ("length_ratio", "length ratio", 2),
                               ("width_ratio", "width ratio", 2)):
        rows.append(f"{label:34}" + "".join(f"{_mm(groups[n][key], digits):>16}"
                                            for n in names))
    for key, label in (("stem_tip_correct", "stem and tip right"),
                       ("cut_point_inside", "true cut point in the opening")):
        rows.append(f"{label:34}" + "".join(f"{_pct(groups[n][key]):>16}" for n in names))
    counts = [f"{groups[n]['n']}/{groups[n]['detections']}/{groups[n]['false_positives']}"
              for n in names]
    rows.append(f"{'matched/detections/false pos.':34}" + "".join(f"{c:>16}" for c in counts))
    return rows


def _error_rows(e: dict) -> list[str]:
    """Table 3.2's rows: this run's error statistics, then the dissertation's."""
    rows = []
    for stat, label in (("mean", "mean"), ("std", "std dev"), ("mean_abs", "mean |Δ|"),
                        ("median", "median")):
        row = "".join(f"{e[k][stat]:>9.2f}" for k in ("dx", "dy", "dz"))
        row += "".join(f"{e[k][stat]:>10.2f}" for k in ("orientation", "midrib", "normal"))
        rows.append(f"{label:14}{row}")
    for stat in ("mean", "std"):
        theirs = DISSERTATION[stat]
        row = "".join(f"{theirs[k]:>9.2f}" for k in ("dx", "dy", "dz"))
        rows.append(f"{'diss. ' + stat:14}{row}{theirs['orientation']:>10.2f}")
    return rows


def reliability_rows(tables: dict[str, dict]) -> list[str]:
    """The confidence's reliability: per bin, detections and predicted / observed usable rate."""
    rows = [f"{'confidence: predicted / observed':34}" + "".join(f"{n:>22}" for n in tables)]
    bins = next(iter(tables.values()))["bins"]
    for b, row in enumerate(bins):
        cells = []
        for table in tables.values():
            r = table["bins"][b]
            cells.append(f"{r['predicted']:.2f} / {r['observed']:.2f} ({r['n']})" if r["n"]
                         else "n/a")
        label = f"  {row['low']:.1f}-{row['high']:.1f}"
        rows.append(f"{label:34}" + "".join(f"{c:>22}" for c in cells))
    errors = [t["calibration_error"] for t in tables.values()]
    rows.append(f"{'  mean |predicted - observed|':34}" + "".join(
        f"{e:>22.3f}" if e is not None else f"{'n/a':>22}" for e in errors))
    return rows
