"""Speech as a stream comes: chunks of samples from a file, raw PCM or a microphone.

Each source yields ``(samples, dropped)`` pairs: a chunk of mono samples and how many
chunks the capture lost since the last (a microphone's overflows; 0 elsewhere), which
is what :class:`~sklearn_headmotion.streaming.HeadMotionStream` and the ``headmotion
stream`` command consume.
"""

import queue
import signal
import sys

import numpy as np

__all__ = ["RAW_FORMATS", "file_chunks", "microphone_chunks", "raw_chunks", "resampled_chunks"]

#: Sample formats of raw PCM on standard input.
RAW_FORMATS = {"s16le": np.dtype("<i2"), "f32le": np.dtype("<f4")}


def file_chunks(path, sr, chunk):
    """A speech file, read and resampled to ``sr``, in chunks of ``chunk`` samples."""
    from ..features import read_audio

    speech = read_audio(path, sr)
    for start in range(0, len(speech), chunk):
        yield speech[start : start + chunk], 0


def raw_chunks(stream, dtype, chunk):
    """Raw mono PCM read from a binary stream until it ends, ``chunk`` samples at a time."""
    size = chunk * dtype.itemsize
    pending = b""
    while True:
        data = stream.read(size - len(pending))
        if not data:
            break
        pending += data
        whole = len(pending) - len(pending) % dtype.itemsize
        if whole == size:
            yield np.frombuffer(pending[:whole], dtype=dtype), 0
            pending = pending[whole:]
    whole = len(pending) - len(pending) % dtype.itemsize
    if whole:
        yield np.frombuffer(pending[:whole], dtype=dtype), 0


def resampled_chunks(chunks, source_rate, target_rate):
    """Chunks of PCM at ``source_rate`` as float32 at ``target_rate`` (soxr, streaming)."""
    if source_rate == target_rate:
        yield from chunks
        return
    import soxr

    resampler = soxr.ResampleStream(source_rate, target_rate, 1, dtype="float32")
    for samples, dropped in chunks:
        if samples.dtype.kind == "i":
            samples = samples.astype(np.float32) / np.float32(2 ** (8 * samples.itemsize - 1))
        yield resampler.resample_chunk(samples.astype(np.float32), last=False), dropped
    yield resampler.resample_chunk(np.zeros(0, np.float32), last=True), 0


def microphone_chunks(sr, chunk):
    """Chunks from the default microphone, with the number of overflows since the last.

    Ctrl-C stops the capture between two chunks rather than inside one, and the audio
    captured before it is still yielded: every word heard gets its poses.
    """
    try:
        import sounddevice
    except (ImportError, OSError) as err:  # OSError: the PortAudio library is missing
        raise ImportError(
            f"the microphone needs sounddevice and PortAudio: pip install "
            f"'sklearn-headmotion[microphone]' ({err})"
        ) from err
    blocks = queue.Queue()

    def heard(data, frames, when, status):
        blocks.put((data[:, 0].copy(), int(bool(status.input_overflow))))

    with (
        _CtrlC() as ctrl_c,
        sounddevice.InputStream(
            samplerate=sr, channels=1, dtype="float32", blocksize=chunk, callback=heard
        ),
    ):
        print("listening: Ctrl-C ends the utterance and the stream", file=sys.stderr)
        while not ctrl_c.pressed:
            try:
                yield blocks.get(timeout=0.05)
            except queue.Empty:
                continue
    while not blocks.empty():  # captured before the capture stopped
        yield blocks.get_nowait()


class _CtrlC:
    """Ctrl-C (SIGINT) as a flag, unless the process was started with SIGINT ignored."""

    def __enter__(self):
        self.pressed = False
        self.previous = signal.getsignal(signal.SIGINT)
        if self.previous is not signal.SIG_IGN:
            signal.signal(signal.SIGINT, self._press)
        return self

    def _press(self, signum, frame):
        self.pressed = True

    def __exit__(self, *exc):
        if self.previous is not signal.SIG_IGN:
            signal.signal(signal.SIGINT, self.previous)
