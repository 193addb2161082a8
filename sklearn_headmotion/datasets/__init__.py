"""Corpora: the synthetic talking-head corpus, and readers and writers for real recordings."""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        ".._sequences": [
            "LazyRecordings",
        ],
        "._avatar": [
            "head_quaternions",
            "vmc_quaternions",
            "write_gltf",
            "write_live_link_csv",
        ],
        "._bvh": [
            "read_bvh",
            "write_bvh",
        ],
        "._corpus": [
            "load_corpus",
        ],
        "._iemocap": [
            "load_iemocap",
            "read_iemocap_head",
        ],
        "._io": [
            "read_head_csv",
            "read_openface_csv",
            "write_head_csv",
        ],
        "._layouts": [
            "CORPUS_PRESETS",
        ],
        "._pose_formats": [
            "POSE_FORMATS",
            "PoseFormat",
            "read_pose",
            "write_pose",
        ],
        "._synthetic": [
            "make_talking_head_corpus",
        ],
        "._video": [
            "read_video",
        ],
        "._video_corpus": [
            "extract_corpus",
        ],
    },
)
