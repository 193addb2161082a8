"""Which speech files the package reads, for help texts and messages.

Kept apart from the reader (``_audio_files``) so that the command line's ``--help`` can
name the formats without importing the audio stack.
"""

__all__ = ["AUDIO_FORMATS", "VIDEO_SUFFIXES"]

#: Containers whose audio track is read through PyAV without trying libsndfile first.
VIDEO_SUFFIXES = (".mp4", ".mov", ".mkv", ".webm", ".avi", ".m4v")
#: What the speech files may be, for messages and help texts.
AUDIO_FORMATS = (
    "WAV, FLAC, OGG or MP3 (any sample rate; channels averaged to mono), or, with PyAV "
    "(pip install 'sklearn-headmotion[render]'), anything FFmpeg decodes: M4A, AAC, Opus, "
    "the audio of an MP4, MOV, MKV, WebM or AVI video"
)
