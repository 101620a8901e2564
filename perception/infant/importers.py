"""Import (and export) common annotation exports: CVAT for video 1.1 XML and COCO-style JSON.

CVAT: one XML per video; each `<track label=...>` holds `<box frame xtl ytl xbr ybr outside>`
rows (`outside="1"` is an absent row); reaches, if annotated, are `<tag label="onset|offset"
frame=...>` elements with an `<attribute name="hand">` (left, right or both), paired in frame
order. COCO-style (as COCO-VID/TAO): `images` carry `video_id` and `frame_id`, `videos` name them,
`annotations` have `bbox` [x, y, w, h]; an optional top-level `reaches` list holds
{video, reach, hand, onset, offset}. Errors name the file, the element and the problem.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

from perception.infant.formats import InfantFormatError, check_box, check_reach
from perception.infant.schema import HANDS, LABELS, InfantDataset, Reach, VideoBoxes

LABEL_ALIASES = {
    "left_hand": "left_hand",
    "left hand": "left_hand",
    "lefthand": "left_hand",
    "lh": "left_hand",
    "hand_left": "left_hand",
    "right_hand": "right_hand",
    "right hand": "right_hand",
    "righthand": "right_hand",
    "rh": "right_hand",
    "hand_right": "right_hand",
    "object": "object",
    "obj": "object",
    "toy": "object",
    "infant": "infant",
    "baby": "infant",
    "child": "infant",
}
"""Export label names (lower-cased) understood without a `label_map`."""


def _label(path: Path, where: str, name: str, label_map: dict[str, str] | None) -> str:
    mapped = (label_map or {}).get(name) or LABEL_ALIASES.get(name.strip().lower())
    if mapped not in LABELS:
        raise InfantFormatError(
            path,
            where,
            f"label {name!r} is not one of {list(LABELS)} nor a "
            f"known alias {sorted(LABEL_ALIASES)}; pass a label_map",
        )
    return mapped


def _float_attr(path: Path, where: str, element: ET.Element, name: str) -> float:
    try:
        return float(element.attrib[name])
    except (KeyError, ValueError):
        raise InfantFormatError(path, where, f"attribute {name} missing or not a number") from None


def _cvat_reaches(path: Path, root: ET.Element, video: str) -> tuple[Reach, ...]:
    """Pair onset and offset tags of the same hand in frame order."""
    tags = []
    for tag in root.iter("tag"):
        kind = tag.get("label", "").lower()
        if kind not in ("onset", "offset"):
            continue
        hand = next((a.text or "" for a in tag.iter("attribute") if a.get("name") == "hand"), "")
        where = f"tag {kind} at frame {tag.get('frame')}"
        if hand not in HANDS:
            raise InfantFormatError(
                path, where, f"hand attribute {hand!r} is not one of {list(HANDS)}"
            )
        tags.append((int(_float_attr(path, where, tag, "frame")), kind, hand, where))
    open_onsets: dict[str, tuple[int, str]] = {}
    reaches: list[tuple[str | int, Reach]] = []
    for frame, kind, hand, where in sorted(tags):
        if kind == "onset":
            if hand in open_onsets:
                raise InfantFormatError(path, where, f"second {hand} onset before an offset")
            open_onsets[hand] = (frame, where)
            continue
        if hand not in open_onsets:
            raise InfantFormatError(path, where, f"{hand} offset without an onset before it")
        onset, onset_where = open_onsets.pop(hand)
        reach = Reach(video, len(reaches), hand, onset, frame)
        check_reach(path, onset_where, reach, reaches)
        reaches.append((onset_where, reach))
    for hand, (_, where) in open_onsets.items():
        raise InfantFormatError(path, where, f"{hand} onset has no offset")
    return tuple(r for _, r in reaches)


def read_cvat_video(
    path: str | Path, video: str | None = None, label_map: dict[str, str] | None = None
) -> InfantDataset:
    """One video from a CVAT for video 1.1 XML export; the id defaults to the task name."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise InfantFormatError(path, "document", f"not readable XML: {e}") from None
    video = video or root.findtext("meta/task/name") or path.stem
    rows, seen = [], {}
    for track in root.iter("track"):
        where_track = f"track id={track.get('id')}"
        label = _label(path, where_track, track.get("label", ""), label_map)
        for box in track.iter("box"):
            where = f"{where_track} box frame={box.get('frame')}"
            if box.get("outside", "0") == "1":
                continue
            frame = int(_float_attr(path, where, box, "frame"))
            xyxy = tuple(_float_attr(path, where, box, k) for k in ("xtl", "ytl", "xbr", "ybr"))
            check_box(path, where, video, frame, label, xyxy, seen)
            rows.append((frame, label, xyxy))
    reaches = _cvat_reaches(path, root, video)
    return InfantDataset({video: VideoBoxes.from_rows(rows)}, {video: reaches} if reaches else {})


def _close_gap(track: ET.Element, previous: tuple[int, dict] | None, frame: int | None) -> None:
    """Mark the track outside after its previous box when the next box skips frames.

    CVAT does the same, so that it does not interpolate across a missed detection.
    """
    if previous is not None and (frame is None or frame > previous[0] + 1):
        ET.SubElement(
            track,
            "box",
            frame=str(previous[0] + 1),
            outside="1",
            occluded="0",
            keyframe="1",
            **previous[1],
        )


def write_cvat_video(dataset: InfantDataset, video: str, path: str | Path) -> None:
    """Export one video as CVAT for video 1.1 XML.

    One track per label (the k-th object box of a frame goes to the k-th object track), every
    box a keyframe, reaches as onset/offset tags.
    """
    root = ET.Element("annotations")
    ET.SubElement(root, "version").text = "1.1"
    ET.SubElement(ET.SubElement(ET.SubElement(root, "meta"), "task"), "name").text = video
    boxes = dataset.boxes.get(video, VideoBoxes.empty())
    tracks: dict[tuple[str, int], ET.Element] = {}
    slot: dict[tuple[int, str], int] = {}
    last: dict[tuple[str, int], tuple[int, dict]] = {}
    for frame, label_i, xyxy in zip(boxes.frame.tolist(), boxes.label, boxes.xyxy_px, strict=True):
        label = LABELS[label_i]
        k = slot.get((frame, label), 0)
        slot[(frame, label)] = k + 1
        if (label, k) not in tracks:
            tracks[(label, k)] = ET.SubElement(root, "track", id=str(len(tracks)), label=label)
        corners = {
            n: repr(float(v)) for n, v in zip(("xtl", "ytl", "xbr", "ybr"), xyxy, strict=True)
        }
        _close_gap(tracks[(label, k)], last.get((label, k)), frame)
        ET.SubElement(
            tracks[(label, k)],
            "box",
            frame=str(frame),
            outside="0",
            occluded="0",
            keyframe="1",
            **corners,
        )
        last[(label, k)] = (frame, corners)
    for key, previous in last.items():
        _close_gap(tracks[key], previous, None)
    for r in dataset.reaches.get(video, ()):
        for kind, frame in (("onset", r.onset), ("offset", r.offset)):
            tag = ET.SubElement(root, "tag", label=kind, frame=str(frame), source="manual")
            ET.SubElement(tag, "attribute", name="hand").text = r.hand
    ET.ElementTree(root).write(Path(path), encoding="utf-8", xml_declaration=True)


def _coco_frame(path: Path, i: int, image: dict, video_names: dict) -> tuple[str, int]:
    where = f"images[{i}]"
    if "video_id" in image and "frame_id" in image:
        video = video_names.get(image["video_id"], str(image["video_id"]))
        return video, int(image["frame_id"])
    name = Path(str(image.get("file_name", "")))
    if name.parent.name and name.stem.isdigit():
        return name.parent.name, int(name.stem)
    raise InfantFormatError(
        path,
        where,
        "needs video_id and frame_id, or a file_name VIDEO/FRAME.ext with a numeric frame",
    )


def read_coco(path: str | Path, label_map: dict[str, str] | None = None) -> InfantDataset:
    """Videos from a COCO-style JSON with video_id/frame_id images (COCO-VID, TAO style)."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        names = {v["id"]: str(v.get("name", v["id"])) for v in doc.get("videos", [])}
        cats = {c["id"]: c["name"] for c in doc["categories"]}
        images = {im["id"]: _coco_frame(path, i, im, names) for i, im in enumerate(doc["images"])}
    except (OSError, json.JSONDecodeError, KeyError, TypeError) as e:
        raise InfantFormatError(path, "document", f"not a COCO-style JSON ({e!r})") from None
    rows: dict[str, list] = {}
    seen: dict = {}
    for i, ann in enumerate(doc.get("annotations", [])):
        where = f"annotations[{i}]"
        if ann.get("image_id") not in images or ann.get("category_id") not in cats:
            raise InfantFormatError(path, where, "image_id or category_id not defined in the file")
        video, frame = images[ann["image_id"]]
        label = _label(path, where, cats[ann["category_id"]], label_map)
        try:
            x, y, w, h = (float(v) for v in ann["bbox"])
        except (KeyError, ValueError, TypeError):
            raise InfantFormatError(path, where, "bbox must be [x, y, width, height]") from None
        check_box(path, where, video, frame, label, (x, y, x + w, y + h), seen)
        rows.setdefault(video, []).append((frame, label, (x, y, x + w, y + h)))
    reaches: dict[str, list[tuple[str | int, Reach]]] = {}
    for i, r in enumerate(doc.get("reaches", [])):
        where = f"reaches[{i}]"
        try:
            reach = Reach(
                str(r["video"]), int(r["reach"]), str(r["hand"]), int(r["onset"]), int(r["offset"])
            )
        except (KeyError, ValueError, TypeError):
            raise InfantFormatError(
                path, where, "needs video, reach, hand, onset, offset"
            ) from None
        if reach.hand not in HANDS:
            raise InfantFormatError(path, where, f"hand {reach.hand!r} is not one of {list(HANDS)}")
        check_reach(path, where, reach, reaches.setdefault(reach.video, []))
        reaches[reach.video].append((where, reach))
    boxes = {v: VideoBoxes.from_rows(rs) for v, rs in rows.items()}
    return InfantDataset(
        boxes,
        {v: tuple(sorted((r for _, r in rs), key=lambda r: r.onset)) for v, rs in reaches.items()},
    )


def write_coco(dataset: InfantDataset, path: str | Path) -> None:
    """Export a dataset as COCO-style JSON (videos, images per frame with boxes, reaches)."""
    doc: dict = {
        "videos": [],
        "images": [],
        "annotations": [],
        "categories": [{"id": i + 1, "name": n} for i, n in enumerate(LABELS)],
    }
    image_ids: dict[tuple[str, int], int] = {}
    for vi, video in enumerate(dataset.video_ids, 1):
        doc["videos"].append({"id": vi, "name": video})
        b = dataset.boxes.get(video, VideoBoxes.empty())
        for frame, label, (x1, y1, x2, y2) in zip(
            b.frame.tolist(), b.label.tolist(), b.xyxy_px.tolist(), strict=True
        ):
            if (video, frame) not in image_ids:
                image_ids[(video, frame)] = len(image_ids) + 1
                doc["images"].append(
                    {
                        "id": image_ids[(video, frame)],
                        "video_id": vi,
                        "frame_id": frame,
                        "file_name": f"{video}/{frame:06d}.jpg",
                    }
                )
            doc["annotations"].append(
                {
                    "id": len(doc["annotations"]) + 1,
                    "image_id": image_ids[(video, frame)],
                    "category_id": label + 1,
                    "bbox": [x1, y1, x2 - x1, y2 - y1],
                }
            )
    doc["reaches"] = [
        {"video": r.video, "reach": r.reach, "hand": r.hand, "onset": r.onset, "offset": r.offset}
        for r in dataset.all_reaches()
    ]
    Path(path).write_text(json.dumps(doc), encoding="utf-8")
