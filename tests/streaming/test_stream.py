"""HeadMotionStream: chunked equals chunked, equals offline where it can, on time."""

import numpy as np
import pytest

from sklearn_headmotion import HeadMotionStream, make_talking_head_corpus
from sklearn_headmotion.systems import train_system

#: Streamed poses of one recording agree to this (degrees) whatever the chunk sizes:
#: float32 spectra computed in batches of other sizes differ in the last bits.
CHUNK_TOLERANCE = 1e-4

STREAMING_SYSTEMS = (
    "natural",
    "natural-pauses",
    "energy-timed",
    "random-smooth",
    "mlp-paper",
    "mlp-context",
)


@pytest.fixture(scope="module")
def corpus():
    return make_talking_head_corpus(n_utterances=6, duration=(4, 5), random_state=2)


def _natural_with_pauses(corpus):
    """``natural`` whose intensity also reads the pause indicator (a streamed cue)."""
    from sklearn.base import clone

    from sklearn_headmotion import Resampler
    from sklearn_headmotion.systems import TrainedSystem

    pipeline = clone(train_system("natural", corpus, quick=True).pipeline)
    pipeline.set_params(model__intensity_cues=("pauses",))
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    pipeline.fit(corpus.audio, y)
    return TrainedSystem(pipeline, name="natural", sr=corpus.sr)


@pytest.fixture(scope="module")
def systems(corpus):
    named = {name: train_system(name, corpus, quick=True) for name in STREAMING_SYSTEMS[2:]}
    return {
        "natural": train_system("natural", corpus, quick=True),
        "natural-pauses": _natural_with_pauses(corpus),
        **named,
    }


def stream_in_chunks(stream, speech, sizes):
    """Push ``speech`` in chunks of the given sizes (cycled), then flush; all poses."""
    poses, start, k = [], 0, 0
    while start < len(speech):
        size = sizes[k % len(sizes)]
        poses.append(stream.push(speech[start : start + size]))
        start, k = start + size, k + 1
    poses.append(stream.flush())
    return np.vstack(poses), [len(p) for p in poses]


def offline(system, speech, seed):
    """What the stream reproduces: a sampling system's take, or the prediction."""
    if system.name in ("mlp-paper", "mlp-context"):
        return system.predict(speech)
    return system.sample(speech, random_state=seed)[0]


@pytest.mark.parametrize("name", STREAMING_SYSTEMS)
def test_any_chunk_sizes_give_the_same_poses(systems, corpus, name):
    speech, sr = corpus.audio[0], corpus.sr
    reference, _ = stream_in_chunks(HeadMotionStream(systems[name], random_state=5), speech, [sr])
    assert reference.shape == (len(speech) // 160 + 1, 3)
    for sizes in ([sr // 100], [sr // 50], [sr * 160 // 1000], [7, 1500, 333, 1]):
        stream = HeadMotionStream(systems[name], random_state=5)
        poses, _ = stream_in_chunks(stream, speech, sizes)
        np.testing.assert_allclose(poses, reference, atol=CHUNK_TOLERANCE, rtol=0)


@pytest.mark.parametrize("name", STREAMING_SYSTEMS)
def test_with_the_whole_recording_ahead_a_stream_is_the_offline_system(systems, corpus, name):
    # All the differences from offline come from the look-ahead and the statistics of
    # what has been heard: with the whole recording ahead there are none.
    speech = corpus.audio[1]
    stream = HeadMotionStream(systems[name], lookahead=len(speech) / corpus.sr, random_state=9)
    poses, _ = stream_in_chunks(stream, speech, [320])
    # Fixed-lag MLPG over the last 2 s differs from MLPG over the whole recording by
    # about 2e-4 degrees (its solution at a frame barely depends on frames 2 s away).
    tolerance = 1e-3 if name == "mlp-context" else CHUNK_TOLERANCE
    np.testing.assert_allclose(poses, offline(systems[name], speech, 9), atol=tolerance, rtol=0)


@pytest.mark.parametrize(
    "name, bound",
    # Stated bounds at the default look-ahead (0.3 s): the RMS difference from the
    # offline poses over the test recordings, as a share of the poses' own spread.
    # Measured 0.35-0.5 (natural), 0.7-1.1 (networks: the voicing and MFCC floor of
    # the first seconds follow the loudest frame heard so far).
    [("natural", 0.7), ("mlp-paper", 1.5), ("mlp-context", 1.5), ("random-smooth", 1e-9)],
)
def test_at_the_default_lookahead_the_difference_from_offline_is_bounded(
    systems, corpus, name, bound
):
    ratios = []
    for k, speech in enumerate(corpus.audio[:4]):
        poses, _ = stream_in_chunks(HeadMotionStream(systems[name], random_state=k), speech, [320])
        reference = offline(systems[name], speech, k)
        spread = max(reference.std(axis=0).mean(), 1e-9)
        ratios.append(np.sqrt(np.mean((poses - reference) ** 2)) / spread)
    assert np.mean(ratios) <= bound


def test_no_step_at_chunk_joins_is_larger_than_inside_chunks(systems, corpus):
    stream = HeadMotionStream(systems["natural"], random_state=0)
    poses, counts = stream_in_chunks(stream, corpus.audio[2], [corpus.sr * 160 // 1000])
    steps = np.linalg.norm(np.diff(poses, axis=0), axis=1)
    joins = np.cumsum(counts)[:-1] - 1  # step from a chunk's last pose to the next's first
    joins = joins[(joins >= 0) & (joins < len(steps))]
    inside = np.delete(steps, joins)
    assert steps[joins].max() <= inside.max()


@pytest.mark.parametrize("lookahead", [0.0, 0.1, 0.3])
def test_each_pose_comes_out_lookahead_plus_one_frame_after_its_time(systems, corpus, lookahead):
    stream = HeadMotionStream(systems["mlp-paper"], lookahead=lookahead)
    assert stream.latency == pytest.approx(lookahead + 0.01)
    speech, emitted = corpus.audio[3][: corpus.sr], 0
    for start in range(0, len(speech), 40):
        emitted += len(stream.push(speech[start : start + 40]))
        heard = (start + len(speech[start : start + 40])) / corpus.sr
        # Every pose out is at least one latency old; the next one is not yet.
        if emitted:
            assert (emitted - 1) / 100 + stream.latency <= heard + 1e-9
        assert emitted / 100 + stream.latency > heard + 1e-9 - 40 / corpus.sr


def test_the_first_pose_that_depends_on_a_sound_comes_one_latency_after_it(systems, corpus):
    # natural: every pose standardizes the loudness by what has been heard, so the
    # first pose emitted after a click has been heard depends on it.
    system, sr, hop = systems["natural"], corpus.sr, 160
    quiet = 1e-3 * np.random.default_rng(0).standard_normal(sr).astype(np.float32)
    click = quiet.copy()
    at = 6000
    click[at : at + 80] = 0.8
    runs = []
    for speech in (quiet, click):
        stream = HeadMotionStream(system, lookahead=0.2, random_state=0)
        poses, emitted_at = [], []
        for start in range(0, len(speech), 16):  # 1 ms chunks
            out = stream.push(speech[start : start + 16])
            poses.extend(out)
            emitted_at.extend([start + 16] * len(out))
        runs.append((np.array(poses), np.array(emitted_at)))
    (before, _), (after, emitted_at) = runs
    changed = np.flatnonzero(np.abs(after - before).max(axis=1) > 1e-9)
    assert len(changed)
    first = changed[0]
    # It is emitted within one frame after the click is heard, and its own time lies
    # one latency before its emission.
    assert at < emitted_at[first] <= at + hop + 80
    assert emitted_at[first] / sr - first / 100 == pytest.approx(0.21, abs=1e-3)


def test_takes_are_reproducible_and_each_utterance_is_a_new_take(systems, corpus):
    speech = corpus.audio[0]
    first = [
        stream_in_chunks(HeadMotionStream(systems["natural"], random_state=3), speech, [320])[0]
    ]
    again = stream_in_chunks(HeadMotionStream(systems["natural"], random_state=3), speech, [320])[
        0
    ]
    other = stream_in_chunks(HeadMotionStream(systems["natural"], random_state=4), speech, [320])[
        0
    ]
    np.testing.assert_array_equal(first[0], again)
    assert np.abs(first[0] - other).max() > 0.1
    stream = HeadMotionStream(systems["natural"], random_state=3)
    one = stream_in_chunks(stream, speech, [320])[0]
    two = stream_in_chunks(stream, speech, [320])[0]
    assert stream.n_utterances == 2
    assert np.abs(one - two).max() > 0.1
    # The k-th utterance of a stream is the k-th recording's take of sample().
    takes = systems["natural"].sample([speech, speech], random_state=3, n_samples=1)
    streamed = HeadMotionStream(systems["natural"], random_state=3, lookahead=5.0)
    for take in takes:
        np.testing.assert_allclose(
            stream_in_chunks(streamed, speech, [320])[0], take[0], atol=1e-4
        )


def test_flush_without_audio_returns_nothing_and_keeps_the_utterance(systems):
    stream = HeadMotionStream(systems["natural"], random_state=0)
    assert stream.flush().shape == (0, 3)
    assert stream.n_utterances == 0


def test_bad_chunks_and_settings_are_named(systems, corpus):
    stream = HeadMotionStream(systems["natural"])
    stream.push(corpus.audio[0][:800])
    with pytest.raises(ValueError, match="chunk 1 of utterance 0 contains NaN"):
        stream.push(np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match="1-D mono"):
        stream.push(np.zeros((10, 2)))
    with pytest.raises(ValueError, match="within \\[-1, 1\\]"):
        stream.push(np.full(10, 300.0))
    pcm = (corpus.audio[0][:800] * 32767).astype(np.int16)
    assert stream.push(pcm).shape[1] == 3  # integer PCM is scaled
    with pytest.raises(ValueError, match="lookahead must be >= 0"):
        HeadMotionStream(systems["natural"], lookahead=-0.1)
    with pytest.raises(ValueError, match="give sr and frame_rate"):
        HeadMotionStream(systems["natural"].pipeline)
    with pytest.raises(ValueError, match="differs from the system's own"):
        HeadMotionStream(systems["natural"], sr=8000)


def test_a_pipeline_streams_with_its_rates(systems, corpus):
    system = systems["mlp-paper"]
    stream = HeadMotionStream(system.pipeline, sr=system.sr, frame_rate=system.frame_rate)
    poses, _ = stream_in_chunks(stream, corpus.audio[0], [320])
    reference, _ = stream_in_chunks(HeadMotionStream(system), corpus.audio[0], [320])
    np.testing.assert_allclose(poses, reference)


def test_systems_that_cannot_stream_say_so(corpus):
    system = train_system("hmm-graf4", corpus, quick=True)
    with pytest.raises(ValueError, match="TrajectoryHMMRegressor cannot stream"):
        HeadMotionStream(system)
