"""Frame-rate conversion of sequence collections."""

from fractions import Fraction
from numbers import Integral, Real

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import firwin, resample_poly
from sklearn.base import BaseEstimator, TransformerMixin

from .._compat import Interval, StrOptions, _fit_context, validate_params
from .._sequences import (
    SequenceEstimatorMixin,
    as_collection,
    check_label_sequences,
    check_output_size,
    check_sequences,
)

# Polyphase resampling needs the rate ratio as a fraction up/down with a small denominator.
_MAX_POLYPHASE_DENOMINATOR = 1000


@validate_params(
    {
        "n_frames": [Interval(Integral, 0, None, closed="left")],
        "source_rate": [Interval(Real, 0, None, closed="neither")],
        "target_rate": [Interval(Real, 0, None, closed="neither")],
    },
    prefer_skip_nested_validation=True,
)
def resampled_length(n_frames, source_rate, target_rate):
    """Number of frames after resampling ``n_frames`` frames.

    Frame ``i`` of a sequence at rate ``r`` lies at time ``i / r``. The output keeps every
    target-grid time inside the span of the input, ``[0, (n_frames - 1) / source_rate]``:
    ``floor((n_frames - 1) * target_rate / source_rate) + 1`` frames.

    Parameters
    ----------
    n_frames : int
        Input length.
    source_rate, target_rate : float
        Frame rates in frames per second.

    Returns
    -------
    int
        Output length.

    Examples
    --------
    >>> resampled_length(10, 25, 100), resampled_length(37, 100, 25)
    (37, 10)
    """
    # The small tolerance keeps e.g. 9 * 100 / 25 from flooring to 35.999... -> 35.
    return int(np.floor((n_frames - 1) * target_rate / source_rate + 1e-9)) + 1


def _dc_exact_filter(up, down):
    """scipy's default anti-aliasing filter for ``resample_poly``, with unit DC gain per phase.

    Each output sample is computed by one polyphase branch (the taps ``h[r::up]``); the
    ripple of the windowed sinc leaves their sums slightly different from one, which
    would turn a constant pose into a rippled one. Normalizing each branch keeps
    constants exact.
    """
    max_rate = max(up, down)
    h = firwin(2 * 10 * max_rate + 1, 1.0 / max_rate, window=("kaiser", 5.0))
    for r in range(up):
        h[r::up] /= h[r::up].sum() * up  # resample_poly multiplies the filter by up
    return h


class Resampler(
    SequenceEstimatorMixin, TransformerMixin, BaseEstimator, auto_wrap_output_keys=None
):
    """Change the frame rate of every sequence of a collection.

    Frame ``i`` of a sequence at rate ``r`` lies at time ``t = i / r``. Output frame ``j``
    lies at ``j / target_rate``; the output has
    ``floor((n_frames - 1) * target_rate / source_rate) + 1`` frames, so it never
    extrapolates past the last input frame (see :func:`resampled_length`). Upsampling and
    then downsampling by the same integer factor with ``kind="linear"`` returns the
    original frames.

    Parameters
    ----------
    source_rate : float
        Frame rate of the input, in frames per second.
    target_rate : float
        Frame rate of the output, in frames per second.
    kind : {"linear", "cubic", "nearest", "polyphase"}, default="linear"
        ``"linear"``: piecewise-linear interpolation. ``"cubic"``: a not-a-knot cubic
        spline (at least 4 input frames). ``"nearest"``: the closest input frame (ties go
        to the later frame); keeps the dtype, so it is the one for integer label
        sequences. ``"polyphase"``: :func:`scipy.signal.resample_poly` with an
        anti-aliasing filter and linear edge padding, for downsampling without aliasing;
        needs ``target_rate / source_rate`` to be a ratio of integers with denominator at
        most 1000.

    Attributes
    ----------
    n_features_in_ : int
        Number of columns of the sequences seen in ``fit`` (1 for 1-D label sequences).

    Notes
    -----
    The transformer is stateless: ``transform`` works without ``fit`` and accepts
    sequences of any number of columns, 1-D sequences included (returned 1-D).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import Resampler
    >>> head_25fps = [np.array([[0.0], [4.0], [8.0]])]
    >>> Resampler(source_rate=25, target_rate=100).fit_transform(head_25fps)[0].ravel()
    array([0., 1., 2., 3., 4., 5., 6., 7., 8.])
    >>> labels = [np.array([0, 1, 1])]
    >>> Resampler(source_rate=25, target_rate=100, kind="nearest").fit_transform(labels)[0]
    array([0, 0, 1, 1, 1, 1, 1, 1, 1])
    """

    _parameter_constraints = {
        "source_rate": [Interval(Real, 0, None, closed="neither")],
        "target_rate": [Interval(Real, 0, None, closed="neither")],
        "kind": [StrOptions({"linear", "cubic", "nearest", "polyphase"})],
    }

    def __init__(self, *, source_rate, target_rate, kind="linear"):
        self.source_rate = source_rate
        self.target_rate = target_rate
        self.kind = kind

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Check the parameters and the input; nothing is learned.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features) or (n_frames_i,)
            Sequences at ``source_rate``.
        y : None
            Ignored.

        Returns
        -------
        self : Resampler
            The transformer.
        """
        self._polyphase_factors()
        sequences = self._validate(X)
        self.n_features_in_ = 1 if sequences[0].ndim == 1 else sequences[0].shape[1]
        return self

    def transform(self, X):
        """Resample every sequence to ``target_rate``.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features) or (n_frames_i,)
            Sequences at ``source_rate``.

        Returns
        -------
        list of ndarray
            Sequences at ``target_rate``, of the input's dimensionality.
        """
        self._validate_params()
        factors = self._polyphase_factors()
        sequences = self._validate(X)
        for i, x in enumerate(sequences):
            n_out = resampled_length(len(x), self.source_rate, self.target_rate)
            check_output_size(
                np.size(x),
                n_out * np.size(x) // max(len(x), 1),
                f"X[{i}]",
                f"target_rate={self.target_rate} against source_rate={self.source_rate}",
            )
        return [self._resample_one(x, factors) for x in sequences]

    def _validate(self, X):
        min_frames = 4 if self.kind == "cubic" else 1
        elements = as_collection(X, "X")
        if elements and np.ndim(elements[0]) == 1:
            if self.kind == "nearest":
                return check_label_sequences(elements, input_name="X")
            sequences = check_sequences(
                [np.reshape(x, (-1, 1)) if np.ndim(x) == 1 else x for x in elements],
                min_frames=min_frames,
            )
            return [s[:, 0] for s in sequences]
        sequences = check_sequences(X, min_frames=min_frames, dtype=None)
        if self.kind != "nearest":
            sequences = [s.astype(np.float64, copy=False) for s in sequences]
        return sequences

    def _polyphase_factors(self):
        if self.kind != "polyphase":
            return None
        ratio = Fraction(self.target_rate / self.source_rate).limit_denominator(
            _MAX_POLYPHASE_DENOMINATOR
        )
        if not np.isclose(float(ratio), self.target_rate / self.source_rate, rtol=1e-9):
            raise ValueError(
                f"kind='polyphase' needs target_rate / source_rate as a ratio of small "
                f"integers; {self.target_rate} / {self.source_rate} is not. Use "
                "kind='linear' or 'cubic'."
            )
        return ratio.numerator, ratio.denominator

    def _resample_one(self, x, factors):
        n_out = resampled_length(len(x), self.source_rate, self.target_rate)
        # Positions of the output frames on the input's frame index axis.
        position = np.arange(n_out) * (self.source_rate / self.target_rate)
        position = np.minimum(position, len(x) - 1)
        if self.kind == "nearest":
            index = np.minimum(np.floor(position + 0.5).astype(np.int64), len(x) - 1)
            return x[index]
        if len(x) == 1:
            return np.repeat(x, n_out, axis=0)
        if self.kind == "linear":
            lower = np.floor(position).astype(np.int64)
            upper = np.minimum(lower + 1, len(x) - 1)
            frac = position - lower
            if x.ndim == 2:
                frac = frac[:, None]
            return (1.0 - frac) * x[lower] + frac * x[upper]
        if self.kind == "cubic":
            return CubicSpline(np.arange(len(x)), x, axis=0)(position)
        up, down = factors
        if up == down:
            return x.copy()
        return resample_poly(
            x, up, down, window=_dc_exact_filter(up, down), axis=0, padtype="line"
        )[:n_out]

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.requires_fit = False
        return tags
