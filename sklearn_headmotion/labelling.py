"""Head motion split into classes: Graf et al.'s patterns, finer hand-label classes, K-means.

The trajectory-HMM method models each class of head motion with its own HMM, so the
training motion must first be labeled. Hand labels do not exist for new data; the two
hand-label schemes are therefore explicit rules, written down below, with thresholds
learned from the training motion.

Rules of the ``"graf4"`` and ``"fine6"`` schemes
-------------------------------------------------
1. Angular speed ``v[t] = |d theta / dt|`` in degrees per second over the three
   angles, from the derivative of a Gaussian of standard deviation 0.05 s (smoothing
   and differentiation at once, so that tracker noise does not count as motion).
2. Motion events by hysteresis: an event is a run of frames with ``v > low`` that
   contains a frame with ``v > high``. ``high`` is the ``speed_quantile`` quantile of
   the training speeds and ``low = high / 2``. Runs less than 0.08 s apart are merged
   (a movement that stops and turns back, like a nod, is one event); events shorter
   than 0.15 s are dropped.
3. Each event is described by its displacement from its first frame,
   ``d[t] = theta[t] - theta[start]``: the peak ``p`` (the frame of largest ``|d|``),
   its amplitude ``A = |d[p]|``, the return ratio ``1 - (d[end] . u) / A`` with
   ``u = d[p] / A``, and the overshoot ratio ``-min_{t > p}(d[t] . u) / A`` (how far the
   head swings past its starting pose, relative to the movement).
4. graf4 (classes V, S, /, P): an event with ``A < min_amplitude`` degrees is P; else
   it is "/" when its return ratio is below ``return_threshold``, S when it returned and
   its overshoot ratio is at least ``overshoot_threshold``, and V otherwise. Frames
   outside events are P.
5. fine6 (classes ZZ, UZ, ZU, DZ, UU, PA): an event with ``A < min_amplitude`` is
   treated as no event. Of the peak displacement, the nod part is ``|d_pitch|`` and the
   turn part ``|(d_yaw, d_roll)|``. When both parts are at least 40% of ``A`` (nod and
   turn together) the event is UU if ``A >= large_amplitude`` and PA otherwise; else
   the larger part decides: a nod is UZ if the head goes down (pitch increases) and DZ
   if it tilts back, a turn or tilt is ZU.
   Frames outside events are ZZ when every angle is within ``upright_tolerance``
   degrees of the neutral pose (the median training pose), PA otherwise.
6. For every scheme, runs shorter than ``min_segment_frames`` are merged into the longer
   neighboring run until none is left, so that a 7-state left-to-right HMM can be
   trained on every segment.

The ``"kmeans"`` scheme clusters the pose of every frame (optionally with its deltas)
with :class:`sklearn.cluster.KMeans`; clusters are numbered by increasing pitch of their
center, and step 6 applies.
"""

from numbers import Integral, Real

import numpy as np
from scipy.ndimage import gaussian_filter1d
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.cluster import KMeans
from sklearn.utils.validation import check_is_fitted

from ._compat import Interval, StrOptions, _fit_context, validate_params
from ._schemes import FINE6_CLASSES, GRAF4_CLASSES
from ._sequences import SequenceEstimatorMixin, concat_sequences, runs, validate_sequences
from .features._windows import HTS_WINDOWS, apply_window

__all__ = ["HeadMotionLabeller", "merge_short_runs"]

# Time constants of the event detector, in seconds.
_SPEED_SMOOTHING = 0.05
_MERGE_GAP = 0.08
_MIN_EVENT = 0.15
# Share of the amplitude from which a nod and a turn count as "together" (fine6).
_TOGETHER = 0.4


@validate_params(
    {"labels": ["array-like"], "min_length": [Interval(Integral, 1, None, closed="left")]},
    prefer_skip_nested_validation=True,
)
def merge_short_runs(labels, min_length):
    """Relabel runs shorter than ``min_length`` with their longer neighbor's label.

    The shortest run is merged first, into whichever neighbor is longer (the earlier
    one on a tie), until every run has at least ``min_length`` frames or only one run is
    left.

    Parameters
    ----------
    labels : ndarray of shape (n_frames,)
        Integer labels.
    min_length : int
        Minimum run length.

    Returns
    -------
    ndarray of shape (n_frames,)
        Labels whose runs are all long enough.

    Examples
    --------
    >>> import numpy as np
    >>> merge_short_runs(np.array([0, 0, 0, 1, 0, 0, 2, 2, 2, 2]), 3).tolist()
    [0, 0, 0, 0, 0, 0, 2, 2, 2, 2]
    """
    labels = np.array(labels, copy=True)
    table = [list(r) for r in runs(labels)]
    while len(table) > 1:
        lengths = [end - start for start, end, _ in table]
        k = int(np.argmin(lengths))
        if lengths[k] >= min_length:
            break
        left = lengths[k - 1] if k > 0 else -1
        right = lengths[k + 1] if k + 1 < len(table) else -1
        into = k - 1 if left >= right else k + 1
        table[k][2] = table[into][2]
        # Re-join the now-equal neighbors into one run.
        merged = []
        for start, end, label in table:
            if merged and merged[-1][2] == label:
                merged[-1][1] = end
            else:
                merged.append([start, end, label])
        table = merged
    for start, end, label in table:
        labels[start:end] = label
    return labels


class HeadMotionLabeller(
    SequenceEstimatorMixin, TransformerMixin, BaseEstimator, auto_wrap_output_keys=None
):
    """Label every frame of head motion with a motion class.

    The rules of the ``"graf4"`` and ``"fine6"`` schemes and the ``"kmeans"`` scheme
    are described in :mod:`sklearn_headmotion.labelling`; ``fit`` learns the
    data-relative thresholds (speed quantiles, neutral pose) or the cluster centers.

    Parameters
    ----------
    scheme : {"graf4", "fine6", "kmeans"}, default="graf4"
        Labelling scheme.
    n_clusters : int, default=8
        Number of K-means clusters (``"kmeans"`` only).
    frame_rate : float, default=100.0
        Frame rate of the head motion, for the time constants of the rules.
    min_segment_frames : int, default=None
        Minimum length of a labeled segment; None is ``max(7, round(0.1 *
        frame_rate))``.
    speed_quantile : float, default=0.85
        Quantile of the training angular speeds that starts a motion event.
    min_amplitude : float, default=1.0
        Smallest event amplitude in degrees.
    return_threshold : float, default=0.5
        Return ratio below which an event is "/" (graf4).
    overshoot_threshold : float, default=0.2
        Overshoot ratio from which a returned event is S (graf4).
    large_amplitude : float, default=6.0
        Amplitude in degrees from which a nod with a turn is UU (fine6).
    upright_tolerance : float, default=3.0
        Largest deviation in degrees from the neutral pose of an upright frame (fine6).
    kmeans_features : {"pose", "pose+delta"}, default="pose"
        What K-means clusters: the angles, or the angles with their deltas (scaled to
        the angles' spread).
    random_state : int, RandomState instance or None, default=None
        Seeds K-means.

    Attributes
    ----------
    classes_ : ndarray of str
        Class names, indexed by label.
    speed_thresholds_ : tuple of float
        ``(low, high)`` speeds in degrees per second (rule schemes).
    neutral_pose_ : ndarray of shape (n_features,)
        Median training pose.
    cluster_centers_ : ndarray of shape (n_clusters, n_kmeans_features)
        K-means centers, in label order (``"kmeans"`` only).
    min_segment_frames_ : int
        The minimum segment length used.
    n_features_in_ : int
        Number of angles per frame.

    References
    ----------
    .. [1] H. P. Graf, E. Cosatto, V. Strom and F. J. Huang, "Visual prosody: facial
           movements accompanying speech", IEEE FG 2002.
    .. [2] "Head motion generation for speech-driven talking avatar", Journal of
           Tsinghua University (Science and Technology) 53(6), 2013.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import HeadMotionLabeller
    >>> t = np.arange(300) / 100
    >>> nod = np.zeros((300, 3))
    >>> nod[100:150, 0] = 10 * np.sin(np.pi * np.arange(50) / 50) ** 2
    >>> labeller = HeadMotionLabeller(scheme="graf4").fit([nod])
    >>> labels = labeller.transform([nod])[0]
    >>> labeller.classes_[labels[125]], labeller.classes_[labels[10]]
    ('V', 'P')
    """

    _parameter_constraints = {
        "scheme": [StrOptions({"graf4", "fine6", "kmeans"})],
        "n_clusters": [Interval(Integral, 1, None, closed="left")],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "min_segment_frames": [Interval(Integral, 1, None, closed="left"), None],
        "speed_quantile": [Interval(Real, 0, 1, closed="neither")],
        "min_amplitude": [Interval(Real, 0, None, closed="left")],
        "return_threshold": [Interval(Real, 0, 1, closed="both")],
        "overshoot_threshold": [Interval(Real, 0, None, closed="left")],
        "large_amplitude": [Interval(Real, 0, None, closed="left")],
        "upright_tolerance": [Interval(Real, 0, None, closed="left")],
        "kmeans_features": [StrOptions({"pose", "pose+delta"})],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        *,
        scheme="graf4",
        n_clusters=8,
        frame_rate=100.0,
        min_segment_frames=None,
        speed_quantile=0.85,
        min_amplitude=1.0,
        return_threshold=0.5,
        overshoot_threshold=0.2,
        large_amplitude=6.0,
        upright_tolerance=3.0,
        kmeans_features="pose",
        random_state=None,
    ):
        self.scheme = scheme
        self.n_clusters = n_clusters
        self.frame_rate = frame_rate
        self.min_segment_frames = min_segment_frames
        self.speed_quantile = speed_quantile
        self.min_amplitude = min_amplitude
        self.return_threshold = return_threshold
        self.overshoot_threshold = overshoot_threshold
        self.large_amplitude = large_amplitude
        self.upright_tolerance = upright_tolerance
        self.kmeans_features = kmeans_features
        self.random_state = random_state

    def _min_frames(self):
        if self.min_segment_frames is not None:
            return self.min_segment_frames
        return max(7, int(round(0.1 * self.frame_rate)))

    def _validate(self, X, reset):
        X = validate_sequences(self, X, reset=reset, input_name="X", min_frames=self._min_frames())
        if X[0].shape[1] != 3:
            what = "postures" if self.scheme == "kmeans" else "rules"
            raise ValueError(
                f"The {self.scheme} {what} need [pitch, yaw, roll] per frame; X[0] has "
                f"{X[0].shape[1]} columns."
            )
        return X

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Learn the thresholds (rule schemes) or the clusters (``"kmeans"``).

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, 3)
            Training head motion in degrees, [pitch, yaw, roll].
        y : None
            Ignored.

        Returns
        -------
        self : HeadMotionLabeller
            The fitted labeller.
        """
        X = self._validate(X, reset=True)
        self.min_segment_frames_ = self._min_frames()
        frames, _ = concat_sequences(X)
        self.neutral_pose_ = np.median(frames, axis=0)
        if self.scheme == "kmeans":
            self._fit_kmeans(X)
        else:
            speeds = np.concatenate([self._speed(x) for x in X])
            high = float(np.quantile(speeds, self.speed_quantile))
            self.speed_thresholds_ = (high / 2.0, high)
            self.classes_ = np.array(
                GRAF4_CLASSES if self.scheme == "graf4" else FINE6_CLASSES, dtype=object
            )
        return self

    def _kmeans_input(self, X, fit=False):
        frames = concat_sequences(X)[0]
        if self.kmeans_features == "pose":
            return frames
        deltas = concat_sequences([apply_window(x, HTS_WINDOWS[0]) for x in X])[0]
        if fit:
            # Deltas scaled to the spread of the angles, so that both count alike.
            spread = max(deltas.std(axis=0).mean(), 1e-12)
            self.delta_scale_ = frames.std(axis=0).mean() / spread
        return np.hstack([frames, deltas * self.delta_scale_])

    def _fit_kmeans(self, X):
        data = self._kmeans_input(X, fit=True)
        if len(data) < self.n_clusters:
            raise ValueError(
                f"K-means with n_clusters={self.n_clusters} needs at least as many frames; "
                f"X has {len(data)}."
            )
        kmeans = KMeans(n_clusters=self.n_clusters, n_init=10, random_state=self.random_state)
        kmeans.fit(data)
        order = np.argsort(kmeans.cluster_centers_[:, 0], kind="stable")
        self.kmeans_ = kmeans
        self.relabel_ = np.argsort(order)  # KMeans label -> label ordered by pitch
        self.cluster_centers_ = kmeans.cluster_centers_[order]
        self.classes_ = np.array([f"K{k}" for k in range(self.n_clusters)], dtype=object)

    def transform(self, X):
        """Label every frame.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, 3)
            Head motion in degrees.

        Returns
        -------
        list of ndarray of shape (n_frames_i,) and dtype int64
            Per-frame labels, indices into ``classes_``.
        """
        check_is_fitted(self)
        X = self._validate(X, reset=False)
        if self.scheme == "kmeans":
            raw = [self.relabel_[self.kmeans_.predict(self._kmeans_input([x]))] for x in X]
        else:
            raw = [self._rule_labels(x) for x in X]
        return [merge_short_runs(r, self.min_segment_frames_).astype(np.int64) for r in raw]

    def segments(self, X):
        """Labeled segments of every utterance.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, 3)
            Head motion in degrees, as :meth:`transform` takes it.

        Returns
        -------
        list of ndarray of shape (n_segments_i, 3)
            ``(start, end, label)`` rows per utterance, ``end`` exclusive.
        """
        return [runs(labels) for labels in self.transform(X)]

    def _speed(self, y):
        # Derivative of a Gaussian: smoothing and differentiation in one step, so that
        # tracker noise does not pass for motion.
        sigma = _SPEED_SMOOTHING * self.frame_rate
        velocity = gaussian_filter1d(y, sigma, axis=0, order=1, mode="nearest")
        return np.linalg.norm(velocity, axis=1) * self.frame_rate

    def _events(self, y):
        """(start, end) frames of the motion events of one utterance."""
        low, high = self.speed_thresholds_
        speed = self._speed(y)
        candidates = [(a, b) for a, b, on in runs(speed > low) if on]
        merged = []
        for a, b in candidates:
            if merged and a - merged[-1][1] < _MERGE_GAP * self.frame_rate:
                merged[-1] = (merged[-1][0], b)
            else:
                merged.append((a, b))
        min_length = _MIN_EVENT * self.frame_rate
        return [(a, b) for a, b in merged if b - a >= min_length and speed[a:b].max() > high]

    def _describe(self, y, start, end):
        """Peak displacement, amplitude, return ratio and overshoot ratio of an event."""
        d = y[start:end] - y[start]
        peak = int(np.argmax(np.linalg.norm(d, axis=1)))
        amplitude = float(np.linalg.norm(d[peak]))
        if amplitude == 0:
            return d[peak], 0.0, 1.0, 0.0
        u = d[peak] / amplitude
        along = d @ u
        return_ratio = 1.0 - along[-1] / amplitude
        overshoot = max(0.0, -along[peak:].min() / amplitude)
        return d[peak], amplitude, return_ratio, overshoot

    def _rule_labels(self, y):
        graf4 = self.scheme == "graf4"
        names = GRAF4_CLASSES if graf4 else FINE6_CLASSES
        index = {name: i for i, name in enumerate(names)}
        if graf4:
            labels = np.full(len(y), index["P"])
        else:
            upright = np.all(np.abs(y - self.neutral_pose_) <= self.upright_tolerance, axis=1)
            labels = np.where(upright, index["ZZ"], index["PA"])
        for start, end in self._events(y):
            peak, amplitude, return_ratio, overshoot = self._describe(y, start, end)
            if amplitude < self.min_amplitude:
                continue
            if graf4:
                if return_ratio < self.return_threshold:
                    name = "/"
                elif overshoot >= self.overshoot_threshold:
                    name = "S"
                else:
                    name = "V"
            else:
                nod, turn = abs(peak[0]), float(np.linalg.norm(peak[1:]))
                if min(nod, turn) >= _TOGETHER * amplitude:
                    name = "UU" if amplitude >= self.large_amplitude else "PA"
                elif nod > turn:
                    name = "UZ" if peak[0] > 0 else "DZ"
                else:
                    name = "ZU"
            labels[start:end] = index[name]
        return labels
