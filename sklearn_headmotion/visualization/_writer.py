"""Writing video files with PyAV (FFmpeg in its wheel): MP4 with a soundtrack, or GIF."""

import os
from numbers import Integral, Real

import numpy as np

from .._compat import HasMethods, Interval, validate_params
from .._files import atomic_output


def _av():
    try:
        import av
    except ImportError as err:
        raise ImportError(
            "Writing video needs PyAV: pip install 'sklearn-headmotion[render]' (PyAV and "
            "Pillow only; the 'video' extra adds the face tracker)."
        ) from err
    return av


@validate_params(
    {
        "path": [str, os.PathLike],
        "frames": ["array-like", HasMethods(["__iter__"])],
        "frame_rate": [Interval(Real, 0, 1000, closed="right")],
        "audio": ["array-like", None],
        "sr": [Interval(Integral, 1000, None, closed="left"), None],
        "overwrite": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def write_video(path, frames, frame_rate, *, audio=None, sr=None, overwrite=False):
    """Write RGB frames (and optionally a mono soundtrack) as MP4, or as GIF.

    The file is written whole or not at all: under a unique temporary name in the same
    folder first, then renamed.

    Parameters
    ----------
    path : str or path-like
        ``.mp4`` (H.264 video, AAC sound) or ``.gif`` (no sound).
    frames : iterable of ndarray of shape (height, width, 3), uint8
        The frames; even width and height for MP4.
    frame_rate : float
        Frames per second.
    audio : ndarray of shape (n_samples,), default=None
        Soundtrack in [-1, 1], sample 0 at the first frame; MP4 only.
    sr : int, default=None
        Sample rate of ``audio``.
    overwrite : bool, default=False
        Replace an existing file; without it an existing ``path`` is an error.

    Returns
    -------
    int
        Number of frames written.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion.visualization import head_motion_frames, write_video
    >>> nod = np.column_stack([10 * np.sin(np.linspace(0, 6, 50)), np.zeros((50, 2))])
    >>> frames = head_motion_frames([nod], titles=[""], size=64)
    >>> write_video("nod.mp4", frames, frame_rate=25)  # doctest: +SKIP
    """
    av = _av()
    path = os.fspath(path)
    gif = path.lower().endswith(".gif")
    if audio is not None and sr is None:
        raise ValueError(f"{path!r}: a soundtrack needs its sample rate sr.")
    if not (gif or path.lower().endswith(".mp4")):
        raise ValueError(f"{path!r}: the file name must end in .mp4 or .gif.")
    if gif and audio is not None:
        raise ValueError(f"{path!r}: a GIF has no sound; write an .mp4 for the soundtrack.")
    with (
        atomic_output(path, overwrite=overwrite) as temporary,
        av.open(temporary, mode="w", format="gif" if gif else "mp4") as container,
    ):
        n = _mux(av, container, frames, frame_rate, audio, sr, gif)
    return n


def _mux(av, container, frames, frame_rate, audio, sr, gif):
    from fractions import Fraction

    rate = Fraction(frame_rate).limit_denominator(1001)
    video = None
    n = 0
    for frame in frames:
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ValueError(
                f"frame {n}: expected an RGB uint8 array (height, width, 3), got "
                f"{frame.dtype} {frame.shape}."
            )
        if video is None:
            if not gif and (frame.shape[0] % 2 or frame.shape[1] % 2):
                raise ValueError(
                    f"frame 0 is {frame.shape[1]}x{frame.shape[0]} pixels; H.264 in MP4 "
                    "needs an even width and height (crop or pad a pixel, or write a .gif)."
                )
            video = container.add_stream("gif" if gif else "libx264", rate=rate)
            # Through the codec context: PyAV 14 and later deprecate the stream's own.
            codec = video.codec_context
            codec.height, codec.width = frame.shape[:2]
            codec.pix_fmt = "rgb8" if gif else "yuv420p"
            if not gif:
                codec.options = {"crf": "20", "preset": "veryfast"}
            sound = _audio_stream(container, audio, sr) if audio is not None else None
        elif frame.shape[:2] != (codec.height, codec.width):
            raise ValueError(
                f"frame {n}: size {frame.shape[:2]} differs from the first frame's "
                f"{(codec.height, codec.width)}."
            )
        packet_frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(frame), format="rgb24")
        container.mux(video.encode(packet_frame))
        n += 1
    if video is None:
        raise ValueError("No frame to write.")
    container.mux(video.encode(None))
    if sound is not None:
        _encode_audio(av, container, sound, audio, sr)
    return n


def _audio_stream(container, audio, sr):
    stream = container.add_stream("aac", rate=int(sr))
    stream.codec_context.layout = "mono"
    return stream


def _encode_audio(av, container, stream, audio, sr):
    samples = np.clip(np.asarray(audio, dtype=np.float32), -1.0, 1.0)
    chunk = 1024
    for start in range(0, len(samples), chunk):
        piece = samples[start : start + chunk][None, :]
        frame = av.AudioFrame.from_ndarray(piece, format="flt", layout="mono")
        frame.sample_rate = int(sr)
        frame.pts = start
        container.mux(stream.encode(frame))
    container.mux(stream.encode(None))
