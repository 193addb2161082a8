"""A synthetic talking-head corpus: speech-like audio and prosody-driven head motion.

The generative process, utterance by utterance:

1. Prosodic structure. Phrases of 1.5-3.5 s separated by pauses of 0.2-0.6 s (with
   silence before the first and after the last). Each phrase is a run of syllables whose
   durations follow a gamma distribution around the speaker's syllable rate (3-7 Hz).
   A syllable is an optional unvoiced onset (a noise burst) and a voiced nucleus. About
   a quarter of the syllables carry a pitch accent of strength ``s`` in (0, 1).
2. Audio. The voiced source is a pulse train on an F0 contour: the speaker's base F0,
   a declination of 15% over each phrase, and a raised-cosine bump of up to +35% at
   every accent, scaled by ``s``. The pulses pass a glottal low-pass and a cascade of
   three formant resonators whose frequencies are those of a vowel drawn per syllable
   (scaled per speaker). Onsets are noise through a high-frequency resonance. The
   amplitude rises and falls within each syllable, is up to 6 dB higher on accents and
   declines over the phrase. A faint noise floor fills the pauses.
3. Head motion at ``frame_rate``, in degrees ([pitch, yaw, roll]; pitch > 0 nose down, yaw > 0
   nose to the subject's left, roll > 0 top of the head to the subject's right):

   - speech-driven events: an accent triggers a head movement with probability
     ``reactivity * (0.35 + 0.6 s)``. Its pattern is one of Graf et al.'s: V (fast move
     and quick return), S (move, return and overshoot past the start), / (move without
     return: a new posture); strong accents favor S and /. Its axes: a nod (pitch
     down), a backward tilt (pitch up), a turn or tilt (yaw and/or roll), or a nod with
     a turn. The amplitude grows with ``s`` (2-10 degrees times the speaker's gain, a
     log-normal factor and a gain per angle) and the movement peaks about 220 ms before
     the accent (the head leads the voice; the lead varies per speaker);
   - continuous prosodic coupling: the pitch (and, with a speaker-specific side, the
     yaw) follows every F0 accent, by 1.5-3 degrees at full strength, with the same lead;
   - timed by the speech, not directed by it: small movements whose speed follows the
     syllables' loudness 220 ms ahead, in random directions;
   - not predictable from the speech: spontaneous movements (0.08 per second of
     speech), a smooth random drift of the posture (damped while the head is "silent",
     which starts and ends 220 ms before the voice), the decay of new postures back to
     neutral (time constant 2.5 s), a per-utterance offset (the camera), and white
     tracker noise of 0.15 degrees.

   The amplitudes, speeds, drift and speech-to-motion timing are calibrated to the
   real development clips: ``benchmarks/bench_corpus.py`` prints both side by side.

Every frame's true pattern is recorded for the graf4 and fine6 schemes. The mapping
from speech to motion is many-to-many: the audio shows when accents happen and how
strong they are, but whether a movement follows, its pattern, direction and size are
random. ``head_from_speech`` holds the speech-driven events alone; a model that
predicted them exactly would reach the scores of predicting ``head`` with that component
(see the user guide), which is an upper bound no model reaches.
"""

from numbers import Integral

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import lfilter
from sklearn.utils import Bunch, check_random_state

from .._compat import Interval, validate_params
from .._schemes import FINE6_CLASSES, GRAF4_CLASSES

# Formants (Hz) of five vowels: a, e, i, o, u.
_VOWEL_FORMANTS = np.array(
    [[730, 1090, 2440], [530, 1840, 2480], [270, 2290, 3010], [570, 840, 2410], [300, 870, 2240]],
    dtype=float,
)
_FORMANT_BANDWIDTHS = np.array([90.0, 110.0, 170.0])
_GRAF4 = {name: i for i, name in enumerate(GRAF4_CLASSES)}
_FINE6 = {name: i for i, name in enumerate(FINE6_CLASSES)}
# Largest absolute angle (degrees) of an "upright" pose (fine6 ZZ) away from neutral.
_UPRIGHT_DEG = 3.0
# Combined amplitude (degrees) above which a nod with a turn is "large" (fine6 UU).
_LARGE_DEG = 6.0

# Calibrated to the real development clips (benchmarks/bench_corpus.py prints both):
# how far (s) a speech-driven movement peaks before its accent (the head leads the
# voice), the posture drift per angle (degrees), the roll of a turn relative to its size,
# a gain per angle on every movement's size,
# the tracker's white noise (degrees).
_HEAD_LEAD = -0.22
_DRIFT_STD = np.array([0.6, 2.2, 1.3])
_TILT_SHARE = (0.2, 0.8)
_EVENT_GAIN = np.array([1.1, 1.6, 1.4])
# Typical speed (degrees/s) of the small speech-timed movements at full loudness.
_MICRO_SPEED = 12.0
_TRACKER_NOISE = 0.15
# Time constant (s) of the drift, and its shocks' share while the speaker is silent.
_DRIFT_TIME = 1.0
_PAUSE_DAMPING = 0.3


def _speaker_style(rng, index):
    """Random speaking and moving style of one speaker."""
    female = rng.random() < 0.5
    return {
        "id": f"spk{index}",
        "f0": rng.uniform(180, 230) if female else rng.uniform(95, 130),
        "formant_scale": rng.uniform(1.05, 1.15) if female else rng.uniform(0.92, 1.0),
        "syllable_rate": rng.uniform(4.0, 5.5),
        "reactivity": rng.uniform(0.75, 0.95),
        "gain": rng.uniform(0.8, 1.25),
        # Probabilities of nod, backward tilt, turn/tilt, nod with turn.
        "axes": rng.dirichlet(60.0 * np.array([0.38, 0.14, 0.28, 0.20])),
        "lag": rng.normal(_HEAD_LEAD, 0.04),  # seconds; negative: the head leads
        # Degrees of pitch and yaw per unit accent strength that follow the F0 accents
        # continuously (the yaw side is the speaker's habit).
        "coupling": np.array(
            [rng.uniform(1.5, 3.0), rng.choice([-1, 1]) * rng.uniform(0.5, 1.5), 0.0]
        ),
        "drift_std": _DRIFT_STD * rng.uniform(0.7, 1.3),
        "neutral": rng.normal(0.0, [2.0, 3.0, 1.5]),
    }


def _prosody(rng, style, seconds):
    """Phrases and syllables: lists of dicts with times in seconds."""
    syllables, phrases = [], []
    t = rng.uniform(0.25, 0.45)
    tail = rng.uniform(0.3, 0.5)
    while t < seconds - tail - 0.6:
        end = min(t + rng.uniform(1.5, 3.5), seconds - tail)
        phrases.append((t, end))
        s = t
        mean = 1.0 / style["syllable_rate"]
        while s < end - 0.1:
            duration = float(np.clip(rng.gamma(6.0, mean / 6.0), 0.1, 0.4))
            accent = float(rng.beta(2.0, 2.0)) if rng.random() < 0.25 else 0.0
            duration *= 1.0 + 0.3 * accent
            duration = min(duration, end - s)
            onset = rng.uniform(0.03, 0.08) if rng.random() < 0.6 else 0.0
            syllables.append(
                {
                    "start": s,
                    "duration": duration,
                    "onset": min(onset, 0.4 * duration),
                    "accent": accent,
                    "vowel": int(rng.integers(len(_VOWEL_FORMANTS))),
                    "phrase": len(phrases) - 1,
                    "progress": (s - t) / max(end - t, 1e-9),
                }
            )
            s += duration
        t = end + rng.uniform(0.2, 0.6)
    return phrases, syllables


def _resonator_cascade(frequencies, bandwidths, sr):
    """Denominator of a cascade of two-pole resonators."""
    denominator = np.array([1.0])
    for f, bw in zip(frequencies, bandwidths):
        r = np.exp(-np.pi * bw / sr)
        denominator = np.convolve(denominator, [1.0, -2.0 * r * np.cos(2 * np.pi * f / sr), r * r])
    return denominator


def _samples_around(t, start, end):
    """A slice of the sorted times ``t`` holding every time in [start, end], a sample
    wider on each side, so that a mask of that interval computed on the slice is the
    mask computed on all of ``t``, without a pass over the whole utterance."""
    lo = max(int(np.searchsorted(t, start)) - 1, 0)
    return slice(lo, int(np.searchsorted(t, end, side="right")) + 1)


def _audio(rng, style, phrases, syllables, n_samples, sr):
    """Synthesise the waveform of one utterance."""
    t = np.arange(n_samples) / sr
    # F0 contour: base, declination over each phrase, accent bumps.
    f0 = np.full(n_samples, style["f0"])
    for start, end in phrases:
        span = _samples_around(t, start, end)
        inside = (t[span] >= start) & (t[span] < end)
        f0[span][inside] *= 1.0 - 0.15 * (t[span][inside] - start) / (end - start)
    for syl in syllables:
        if syl["accent"] > 0:
            centre = syl["start"] + 0.6 * syl["duration"]
            width = 0.12 + 0.1 * syl["accent"]
            span = _samples_around(t, centre - width, centre + width)
            near = np.abs(t[span] - centre) < width
            bump = 0.5 * (1 + np.cos(np.pi * (t[span][near] - centre) / width))
            f0[span][near] *= 1.0 + 0.35 * syl["accent"] * bump
    f0 *= np.exp(0.01 * np.cumsum(rng.normal(size=n_samples)) / np.sqrt(sr))  # slow jitter

    pulses = np.diff(np.floor(np.cumsum(f0 / sr)), prepend=0.0)
    glottal = lfilter([1.0], [1.0, -1.9, 0.9025], pulses)  # double pole at 0.95: tilt
    noise = rng.standard_normal(n_samples)
    out = 1e-4 * rng.standard_normal(n_samples)  # noise floor
    vowel_state = np.zeros(6)
    fricative = _resonator_cascade([4500.0], [2000.0], sr)
    for syl in syllables:
        a = int(syl["start"] * sr)
        c = int((syl["start"] + syl["onset"]) * sr)
        b = min(int((syl["start"] + syl["duration"]) * sr), n_samples)
        level = (1.0 + syl["accent"]) * (1.0 - 0.3 * syl["progress"])
        if c > a:
            burst = lfilter([1.0], fricative, noise[a:c])
            out[a:c] += 0.02 * level * burst * np.hanning(c - a)
        if b > c:
            formants = _VOWEL_FORMANTS[syl["vowel"]] * style["formant_scale"]
            denominator = _resonator_cascade(formants, _FORMANT_BANDWIDTHS, sr)
            voiced, vowel_state = lfilter([1.0], denominator, glottal[c:b], zi=vowel_state)
            envelope = np.sin(np.pi * np.linspace(0, 1, b - c)) ** 0.5
            out[c:b] += 1e-3 * level * voiced * envelope
    out /= np.max(np.abs(out)) / 0.7
    return out.astype(np.float32)


def _event_shape(pattern, u):
    """Normalized trajectory of a movement over its duration, u in [0, 1]."""
    if pattern == "V":
        return np.sin(np.pi * u) ** 2
    if pattern == "S":
        shape = np.sin(2 * np.pi * u) * (1.0 - 0.35 * u)
        return shape / np.max(shape)
    return 0.5 * (1.0 - np.cos(np.pi * u))  # "/": a smooth step to a new posture


def _draw_event(rng, style, strength):
    """Pattern, axes, amplitude vector (degrees) and duration of one movement."""
    p = np.array([0.55 - 0.25 * strength, 0.2 + 0.15 * strength, 0.25 + 0.1 * strength])
    pattern = ("V", "S", "/")[rng.choice(3, p=p / p.sum())]
    axes = ("nod", "back", "turn", "nod+turn")[rng.choice(4, p=style["axes"])]
    size = style["gain"] * (2.0 + 8.0 * strength) * rng.lognormal(0.0, 0.3)
    amplitude = np.zeros(3)
    if axes in ("nod", "nod+turn"):
        amplitude[0] = size
    if axes == "back":
        amplitude[0] = -0.8 * size
    if axes in ("turn", "nod+turn"):
        turn = rng.choice([-1.0, 1.0]) * size * rng.uniform(0.6, 1.2)
        tilt = rng.choice([-1.0, 1.0]) * size * rng.uniform(*_TILT_SHARE)
        amplitude[1:] = [turn, tilt] if rng.random() < 0.75 else [0.3 * turn, 2.0 * tilt]
    duration = {"V": rng.uniform(0.3, 0.5), "S": rng.uniform(0.5, 0.8), "/": rng.uniform(0.3, 0.5)}
    return pattern, axes, amplitude * _EVENT_GAIN, duration[pattern]


def _speech_timed_motion(rng, syllables, t, frame_rate):
    """Small movements whose speed follows the loudness just ahead; random directions.

    The syllables' loudness envelope, moved ``_HEAD_LEAD`` earlier, scales a smooth
    random velocity (Gaussian noise smoothed over 60 ms), which the head integrates with
    a pull back to its posture (time constant 0.3 s).
    """
    envelope = np.zeros(len(t))
    for syl in syllables:
        start = syl["start"] + _HEAD_LEAD
        inside = (t >= start) & (t < start + syl["duration"])
        u = (t[inside] - start) / syl["duration"]
        level = 1.0 + syl["accent"]  # accents, not the phrase's declination
        envelope[inside] = np.maximum(envelope[inside], level * np.sin(np.pi * u))
    noise = gaussian_filter1d(rng.normal(size=(len(t), 3)), 0.06 * frame_rate, axis=0)
    noise /= max(noise.std(), 1e-12)
    velocity = _MICRO_SPEED / frame_rate * (0.2 + envelope)[:, None] * noise
    pull = np.exp(-1.0 / (0.3 * frame_rate))
    return lfilter([1.0], [1.0, -pull], velocity, axis=0)


def _fine6_label(axes, amplitude):
    if axes == "nod":
        return "UZ"
    if axes == "back":
        return "DZ"
    if axes == "turn":
        return "ZU"
    return "UU" if np.linalg.norm(amplitude) >= _LARGE_DEG else "PA"


def _head(rng, style, phrases, syllables, n_frames, frame_rate):
    """Head motion, its speech-driven part and the true patterns of one utterance."""
    t = np.arange(n_frames) / frame_rate
    speaking = np.zeros(n_frames, dtype=bool)  # the head's speaking time: it leads
    for start, end in phrases:
        speaking |= (t >= start + _HEAD_LEAD) & (t < end + _HEAD_LEAD)

    # Movements: triggered by accents, or spontaneous during speech.
    triggers = []
    for syl in syllables:
        if syl["accent"] > 0:
            p = min(style["reactivity"] * (0.35 + 0.6 * syl["accent"]), 0.95)
            if rng.random() < p:
                peak = syl["start"] + 0.6 * syl["duration"] + style["lag"] + rng.normal(0, 0.05)
                triggers.append((peak, syl["accent"], True))
    speech_time = sum(end - start for start, end in phrases)
    for _ in range(rng.poisson(0.08 * speech_time)):
        start, end = phrases[rng.integers(len(phrases))]
        triggers.append((rng.uniform(start, end), rng.beta(2.0, 3.0), False))
    triggers.sort()

    from_speech = np.zeros((n_frames, 3))
    other = np.zeros((n_frames, 3))
    graf4 = np.full(n_frames, _GRAF4["P"])
    fine6 = np.full(n_frames, -1)
    busy_until = -np.inf
    for peak, strength, driven in triggers:
        pattern, axes, amplitude, duration = _draw_event(rng, style, strength)
        start = peak - 0.4 * duration
        if start < busy_until + 0.1 or start < 0 or start + duration > t[-1]:
            continue  # movements do not overlap
        busy_until = start + duration
        inside = (t >= start) & (t < start + duration)
        u = (t[inside] - start) / duration
        target = from_speech if driven else other
        if pattern == "/":
            # The new posture is held, then relaxes back to neutral (time constant 2.5 s).
            level = np.where(t >= start, 1.0, 0.0)
            level[inside] = _event_shape("/", u)
            settled = start + duration
            level *= np.where(t > settled, np.exp(-(t - settled) / 2.5), 1.0)
            target += level[:, None] * amplitude
        else:
            target[inside] += _event_shape(pattern, u)[:, None] * amplitude
        graf4[inside] = _GRAF4[pattern]
        fine6[inside] = _FINE6[_fine6_label(axes, amplitude)]

    # Continuous prosodic coupling: the head follows each F0 accent bump a little.
    for syl in syllables:
        if syl["accent"] > 0:
            centre = syl["start"] + 0.6 * syl["duration"] + style["lag"]
            width = 0.2 + 0.1 * syl["accent"]
            near = np.abs(t - centre) < width
            bump = 0.5 * (1 + np.cos(np.pi * (t[near] - centre) / width))
            from_speech[near] += syl["accent"] * bump[:, None] * style["coupling"]

    # Slow drift, damped in pauses (the head is still while the speaker is silent): a
    # second-order process (an AR(1) filter applied twice), which moves the posture
    # smoothly instead of adding frame-to-frame jitter.
    a = np.exp(-1.0 / (_DRIFT_TIME * frame_rate))
    unit = np.sqrt((1 - a * a) ** 3 / (1 + a * a))  # the twice-filtered shocks' std is 1
    burn_in = int(5 * _DRIFT_TIME * frame_rate)  # dropped: the drift starts stationary
    shocks = rng.normal(size=(burn_in + n_frames, 3)) * style["drift_std"] * unit
    shocks[burn_in:][~speaking] *= _PAUSE_DAMPING
    drift = lfilter([1.0], [1.0, -a], lfilter([1.0], [1.0, -a], shocks, axis=0), axis=0)
    drift = drift[burn_in:]
    other += _speech_timed_motion(rng, syllables, t, frame_rate)
    offset = style["neutral"] + rng.normal(0.0, 1.0, size=3)
    other += drift + offset + rng.normal(0.0, _TRACKER_NOISE, size=(n_frames, 3))
    head = from_speech + other

    still = fine6 < 0
    upright = np.all(np.abs(head - style["neutral"]) < _UPRIGHT_DEG, axis=1)
    fine6[still & upright] = _FINE6["ZZ"]
    fine6[still & ~upright] = _FINE6["PA"]
    return head, from_speech, graf4, fine6


@validate_params(
    {
        "n_utterances": [Interval(Integral, 1, None, closed="left")],
        "n_speakers": [Interval(Integral, 1, None, closed="left")],
        "duration": [tuple, list],
        "sr": [Interval(Integral, 1000, None, closed="left")],
        "frame_rate": [Interval(Integral, 1, None, closed="left")],
        "random_state": ["random_state"],
    },
    prefer_skip_nested_validation=True,
)
def make_talking_head_corpus(
    n_utterances=163,
    n_speakers=1,
    duration=(10.0, 15.0),
    sr=16000,
    frame_rate=25,
    random_state=None,
):
    """Generate a synthetic corpus of speech and the speaker's head motion.

    The default mirrors the paper's corpus: 163 sentences of 10-15 s from one speaker,
    head pose at 25 frames per second. The generative process (prosody, source-filter
    audio, prosody-driven head movements after Graf et al.'s patterns, and motion that
    speech cannot predict) is described in :mod:`sklearn_headmotion.datasets._synthetic`
    and in the user guide.

    Parameters
    ----------
    n_utterances : int, default=163
        Number of utterances.
    n_speakers : int, default=1
        Number of speakers, each with its own voice and style of moving; utterances are
        assigned to speakers in turn.
    duration : (float, float), default=(10.0, 15.0)
        Range of utterance durations in seconds (uniform).
    sr : int, default=16000
        Audio sampling rate; must be a multiple of ``frame_rate``.
    frame_rate : int, default=25
        Head-motion frame rate.
    random_state : int, RandomState instance or None, default=None
        Seed; the corpus is a deterministic function of it.

    Returns
    -------
    corpus : sklearn.utils.Bunch
        - ``audio``: list of float32 waveforms at ``sr``; utterance ``i`` lasts exactly
          ``(len(head[i]) - 1) / frame_rate`` seconds, so its features at 100 frames/s and its
          head motion resampled to 100 frames/s have the same number of frames.
        - ``sr``, ``frame_rate``: the rates.
        - ``head``: list of (n_frames_i, 3) arrays, degrees, [pitch, yaw, roll].
        - ``head_from_speech``: the speech-driven part of ``head`` (same shapes).
        - ``speakers``: array of speaker ids, one per utterance.
        - ``utterance_ids``: array of ids ``"utt000"``, ...
        - ``patterns``: Bunch with ``graf4`` and ``fine6``, each a Bunch of ``labels``
          (per-frame integer labels at ``frame_rate``) and ``classes`` (their names).
        - ``DESCR``: a description.

    Examples
    --------
    >>> from sklearn_headmotion.datasets import make_talking_head_corpus
    >>> corpus = make_talking_head_corpus(n_utterances=2, duration=(2, 3), random_state=0)
    >>> len(corpus.audio), corpus.head[0].shape[1], corpus.patterns.graf4.classes
    (2, 3, ('V', 'S', '/', 'P'))
    """
    if not (isinstance(n_utterances, (int, np.integer)) and n_utterances >= 1):
        raise ValueError(f"n_utterances must be a positive integer, got {n_utterances!r}.")
    if not (isinstance(n_speakers, (int, np.integer)) and 1 <= n_speakers <= n_utterances):
        raise ValueError(
            f"n_speakers must be an integer between 1 and n_utterances={n_utterances}, "
            f"got {n_speakers!r}."
        )
    low, high = duration
    if not 2.0 <= low <= high:
        raise ValueError(f"duration must be (low, high) with 2 <= low <= high, got {duration}.")
    if sr % frame_rate:
        raise ValueError(f"sr={sr} must be a multiple of frame_rate={frame_rate}.")
    rng = check_random_state(random_state)
    gen = np.random.default_rng(rng.randint(2**31 - 1))
    styles = [_speaker_style(gen, k) for k in range(n_speakers)]

    audio, head, from_speech, speakers, graf4, fine6 = [], [], [], [], [], []
    for i in range(n_utterances):
        style = styles[i % n_speakers]
        n_frames = int(round(gen.uniform(low, high) * frame_rate)) + 1
        seconds = (n_frames - 1) / frame_rate
        phrases, syllables = _prosody(gen, style, seconds)
        audio.append(
            _audio(gen, style, phrases, syllables, (n_frames - 1) * (sr // frame_rate), sr)
        )
        h, hs, g4, f6 = _head(gen, style, phrases, syllables, n_frames, frame_rate)
        head.append(h)
        from_speech.append(hs)
        graf4.append(g4)
        fine6.append(f6)
        speakers.append(style["id"])

    return Bunch(
        audio=audio,
        sr=sr,
        head=head,
        head_from_speech=from_speech,
        frame_rate=frame_rate,
        speakers=np.array(speakers),
        utterance_ids=np.array([f"utt{i:03d}" for i in range(n_utterances)]),
        patterns=Bunch(
            graf4=Bunch(labels=graf4, classes=GRAF4_CLASSES),
            fine6=Bunch(labels=fine6, classes=FINE6_CLASSES),
        ),
        DESCR=__doc__,
    )
