"""Infant reaching-action recognition from hand and object boxes (the seed's Chapter 2).

Data format, importers, features, a generator, BabyNet / E-BabyNet and baselines, training,
keyframes and metrics. Needs no MuJoCo; the models and training need PyTorch (the "infant" extra)
and live in `models`, `train`, `recogniser` and `pipeline`, imported on first use.
"""

from perception.infant.decode import DecodeConfig, PredictedReach, decode_video
from perception.infant.evaluate import VideoScores, evaluate
from perception.infant.features import FeatureConfig, HandFeatures, video_features
from perception.infant.formats import InfantFormatError, load_dataset, write_dataset
from perception.infant.importers import read_coco, read_cvat_video, write_coco, write_cvat_video
from perception.infant.keyframes import KeyframeConfig, track_reaches
from perception.infant.labels import PHASES, FrameTargets, frame_targets
from perception.infant.schema import HANDS, LABELS, InfantDataset, Reach, VideoBoxes, VideoInfo
from perception.infant.splits import SplitConfig, split_videos
from perception.infant.summary import dataset_summary, subject_table
from perception.infant.synth import SynthConfig, generate_dataset

__all__ = [
    "HANDS",
    "LABELS",
    "PHASES",
    "DecodeConfig",
    "FeatureConfig",
    "FrameTargets",
    "HandFeatures",
    "InfantDataset",
    "InfantFormatError",
    "KeyframeConfig",
    "PredictedReach",
    "Reach",
    "SplitConfig",
    "SynthConfig",
    "VideoBoxes",
    "VideoInfo",
    "VideoScores",
    "dataset_summary",
    "decode_video",
    "evaluate",
    "frame_targets",
    "generate_dataset",
    "load_dataset",
    "read_coco",
    "read_cvat_video",
    "split_videos",
    "subject_table",
    "track_reaches",
    "video_features",
    "write_coco",
    "write_cvat_video",
    "write_dataset",
]
