"""The network behind MLPHeadRegressor: one hidden layer, its loss and gradient, scaling.

The numerics only (parameters packed in one vector for the optimizers, float32 matrix
products); the estimator and its training loop are in ``_mlp.py``.
"""

import numpy as np


# Activations and their derivatives expressed through the activation's output ``h``;
# all work in place when given ``out``.
def _tanh(z, out=None):
    return np.tanh(z, out=out)


def _tanh_derivative(h, out=None):
    out = np.multiply(h, h, out=out)
    return np.subtract(1.0, out, out=out)


def _logistic(z, out=None):
    out = np.multiply(z, 0.5, out=out)
    np.tanh(out, out=out)
    out += 1.0
    out *= 0.5
    return out


def _logistic_derivative(h, out=None):
    return np.multiply(h, np.subtract(1.0, h), out=out)


def _relu(z, out=None):
    return np.maximum(z, 0.0, out=out)


def _relu_derivative(h, out=None):
    mask = h > 0
    if out is None:
        return mask.astype(h.dtype)
    out[...] = mask
    return out


ACTIVATIONS = {
    "tanh": (_tanh, _tanh_derivative),
    "logistic": (_logistic, _logistic_derivative),
    "relu": (_relu, _relu_derivative),
}


# Frames per block in the gradient computation: a block's activations fit in cache.
_BLOCK_FRAMES = 4096


class Network:
    """One-hidden-layer perceptron with a flat parameter vector.

    The objective is ``0.5 * mean((out - Y) ** 2) + 0.5 * alpha * |W|^2 / n_frames``
    (the mean over frames and outputs, as scikit-learn's MLPRegressor), with weights, not
    biases, regularised. Arithmetic runs in the dtype of ``X`` (the regressor trains in
    float32, which halves the cost; the objective is accumulated in float64).
    """

    def __init__(self, n_in, n_hidden, n_out, activation, alpha):
        self.shapes = [(n_in, n_hidden), (n_hidden,), (n_hidden, n_out), (n_out,)]
        self.sizes = [int(np.prod(s)) for s in self.shapes]
        self.n_params = sum(self.sizes)
        self.activation, self.derivative = ACTIVATIONS[activation]  # module-level: picklable
        self.alpha = alpha

    def unpack(self, theta, dtype=np.float32):
        parts = np.split(np.asarray(theta), np.cumsum(self.sizes)[:-1])
        return [p.reshape(s).astype(dtype, copy=False) for p, s in zip(parts, self.shapes)]

    def pack(self, arrays):
        return np.concatenate([np.asarray(a, dtype=np.float64).ravel() for a in arrays])

    def init_params(self, random_state):
        """Glorot-uniform weights and biases, as scikit-learn's MLP."""
        n_in, n_hidden = self.shapes[0]
        n_out = self.shapes[3][0]
        arrays = []
        for fan_in, fan_out in [(n_in, n_hidden), (n_hidden, n_out)]:
            bound = np.sqrt(6.0 / (fan_in + fan_out))
            arrays.append(random_state.uniform(-bound, bound, (fan_in, fan_out)))
            arrays.append(random_state.uniform(-bound, bound, fan_out))
        return self.pack(arrays)

    def forward(self, theta, X):
        W1, b1, W2, b2 = self.unpack(theta, dtype=X.dtype)
        hidden = self.activation(X @ W1 + b1)
        return hidden, hidden @ W2 + b2

    def loss(self, theta, X, Y):
        _, out = self.forward(theta, X)
        return self._objective(theta, float(np.sum(np.square(out - Y, dtype=np.float64))), Y.size)

    def loss_and_grad(self, theta, X, Y):
        """Objective and gradient, computed in blocks of frames that stay in cache.

        A block's hidden activations (``_BLOCK_FRAMES x n_hidden``) are reused in place
        for the derivative, so memory beyond the data is one block, and each
        element-wise pass runs on cached data instead of streaming the whole set.
        """
        W1, b1, W2, b2 = self.unpack(theta, dtype=X.dtype)
        scale = X.dtype.type(1.0 / Y.size)  # d(0.5 mean(e^2)) / de = e / size
        grads = [np.zeros(shape) for shape in self.shapes]
        sse = 0.0
        for start in range(0, len(X), _BLOCK_FRAMES):
            xb, yb = X[start : start + _BLOCK_FRAMES], Y[start : start + _BLOCK_FRAMES]
            hidden = xb @ W1
            hidden += b1
            hidden = self.activation(hidden, out=hidden)
            error = hidden @ W2
            error += b2
            error -= yb
            sse += float(np.vdot(error, error))
            error *= scale  # now d_out
            grads[2] += hidden.T @ error
            grads[3] += error.sum(axis=0)
            d_hidden = error @ W2.T
            d_hidden *= self.derivative(hidden, out=hidden)
            grads[0] += xb.T @ d_hidden
            grads[1] += d_hidden.sum(axis=0)
        n = len(X)
        grads[0] += (self.alpha / n) * W1
        grads[2] += (self.alpha / n) * W2
        return self._objective(theta, sse, Y.size), self.pack(grads)

    def grad(self, theta, X, Y):
        return self.loss_and_grad(theta, X, Y)[1]

    def _objective(self, theta, sse, size):
        data = 0.5 * sse / size
        if self.alpha == 0:
            return data
        W1, _, W2, _ = self.unpack(theta, dtype=np.float64)
        n_frames = size // self.shapes[3][0]
        return data + 0.5 * self.alpha * (np.sum(W1 * W1) + np.sum(W2 * W2)) / n_frames


def fit_scaler(scaler, data):
    """Fit on a frame matrix, or utterance by utterance on a list (no concatenated copy)."""
    if isinstance(data, np.ndarray):
        return scaler.fit(data)
    for part in data:
        scaler.partial_fit(part)
    return scaler


def scaled(scaler, data):
    """The scaled frames as one float32 matrix, filled utterance by utterance for a list."""
    if isinstance(data, np.ndarray):
        return scaler.transform(data).astype(np.float32)
    out = np.empty((sum(len(part) for part in data), data[0].shape[1]), dtype=np.float32)
    start = 0
    for part in data:
        out[start : start + len(part)] = scaler.transform(part)
        start += len(part)
    return out


class ContextFrames:
    """Utterances' frames, each edge padded, so that every context offset is a view.

    The input a context network reads at frame ``t`` of an utterance is its frames
    ``t + offset`` for every offset, the first and last frames repeated outside it (as
    :class:`~sklearn_headmotion.ContextWindow` does). Here each utterance is stored once,
    with ``reach`` copies of its first and last frames around it, so that the frames at
    one offset for a run of consecutive frames are a slice: the stacked context (``len
    (offsets)`` times wider) is never built for all frames.

    Parameters
    ----------
    parts : list of ndarray of shape (n_frames_i, n_features)
        The utterances' frames, in order; their dtype is kept.
    offsets : ndarray of int
        The context offsets, in the order of the network's input blocks.
    """

    def __init__(self, parts, offsets):
        self.offsets = np.asarray(offsets, dtype=np.intp)
        self.reach = int(np.max(np.abs(self.offsets))) if len(self.offsets) else 0
        self.lengths = np.array([len(part) for part in parts], dtype=np.intp)
        n_padded = int(self.lengths.sum()) + 2 * self.reach * len(parts)
        self.padded = np.empty((n_padded, parts[0].shape[1]), dtype=parts[0].dtype)
        self.starts = np.empty(len(parts), dtype=np.intp)  # first real frame of each
        row = 0
        for i, part in enumerate(parts):
            self.padded[row : row + self.reach] = part[0]
            row += self.reach
            self.starts[i] = row
            self.padded[row : row + len(part)] = part
            row += len(part)
            self.padded[row : row + self.reach] = part[-1]
            row += self.reach
        self.dtype = self.padded.dtype

    def __len__(self):
        return int(self.lengths.sum())

    def blocks(self, block_frames):
        """``(first, start, n)``: frames ``first ..`` of the concatenation, padded row
        ``start``, ``n`` frames; no block crosses an utterance."""
        first = 0
        for start, length in zip(self.starts, self.lengths):
            for step in range(0, length, block_frames):
                n = min(block_frames, length - step)
                yield first + step, start + step, n
            first += length

    def __getitem__(self, frames):
        """The stacked context of some frames (indices into the concatenation)."""
        frames = np.asarray(frames, dtype=np.intp)
        ends = np.cumsum(self.lengths)
        utterance = np.searchsorted(ends, frames, side="right")
        rows = self.starts[utterance] + frames - (ends - self.lengths)[utterance]
        return self.padded[rows[:, None] + self.offsets[None, :]].reshape(len(frames), -1)


class ContextNetwork(Network):
    """:class:`Network` whose input is the context of every frame, never stacked.

    The first layer is a sum over offsets of the frames at that offset times the
    offset's block of weights, with each input column scaled on the way (``scale`` and
    ``shift``, of shape (n_offsets, n_features): the stacked column of offset ``k`` and
    feature ``j`` is ``scale[k, j] * x[t + offset_k, j] + shift[k, j]``). The parameters,
    their layout and the arithmetic are those of a :class:`Network` on the stacked,
    scaled columns, so both give the same loss and gradients to float tolerance. Given a
    stacked matrix (mini-batches, ``ContextFrames[rows]``) it works as that Network.
    """

    def __init__(self, n_features, n_hidden, n_out, activation, alpha, scale, shift):
        self.scale, self.shift = np.asarray(scale), np.asarray(shift)
        self.n_offsets = len(self.scale)
        super().__init__(self.n_offsets * n_features, n_hidden, n_out, activation, alpha)

    def _first_layer(self, W1, b1, dtype):
        """Per-offset weights acting on the unscaled frames, and the bias they add."""
        blocks = W1.reshape(self.n_offsets, -1, W1.shape[1])
        weights = (self.scale[:, :, None] * blocks).astype(dtype)
        bias = (b1 + np.einsum("kj,kjh->h", self.shift, blocks)).astype(dtype)
        return weights, bias

    def _stacked(self, X):
        """The scaled stacked columns of rows gathered from ContextFrames."""
        return (X * self.scale.ravel() + self.shift.ravel()).astype(X.dtype)

    def _hidden(self, weights, bias, X, start, n):
        hidden = np.empty((n, weights.shape[2]), dtype=X.dtype)
        hidden[:] = bias
        for k, offset in enumerate(X.offsets):
            hidden += X.padded[start + offset : start + offset + n] @ weights[k]
        return hidden

    def forward(self, theta, X):
        if not isinstance(X, ContextFrames):
            return super().forward(theta, self._stacked(X))
        W1, b1, W2, b2 = self.unpack(theta, dtype=np.float64)
        weights, bias = self._first_layer(W1, b1, X.dtype)
        hidden = np.empty((len(X), W1.shape[1]), dtype=X.dtype)
        for first, start, n in X.blocks(_BLOCK_FRAMES):
            block = self._hidden(weights, bias, X, start, n)
            hidden[first : first + n] = self.activation(block, out=block)
        return hidden, hidden @ W2.astype(X.dtype) + b2.astype(X.dtype)

    def loss_and_grad(self, theta, X, Y):
        if not isinstance(X, ContextFrames):
            return super().loss_and_grad(theta, self._stacked(X), Y)
        W1, b1, W2, b2 = self.unpack(theta, dtype=np.float64)
        weights, bias = self._first_layer(W1, b1, X.dtype)
        W2 = W2.astype(X.dtype)
        b2 = b2.astype(X.dtype)
        scale = X.dtype.type(1.0 / Y.size)
        weight_grads = np.zeros(weights.shape)
        bias_grad, grad_W2, grad_b2 = np.zeros(len(b1)), np.zeros(W2.shape), np.zeros(len(b2))
        sse = 0.0
        for first, start, n in X.blocks(_BLOCK_FRAMES):
            hidden = self._hidden(weights, bias, X, start, n)
            hidden = self.activation(hidden, out=hidden)
            error = hidden @ W2
            error += b2
            error -= Y[first : first + n]
            sse += float(np.vdot(error, error))
            error *= scale  # now d_out
            grad_W2 += hidden.T @ error
            grad_b2 += error.sum(axis=0)
            d_hidden = error @ W2.T
            d_hidden *= self.derivative(hidden, out=hidden)
            for k, offset in enumerate(X.offsets):
                weight_grads[k] += X.padded[start + offset : start + offset + n].T @ d_hidden
            bias_grad += d_hidden.sum(axis=0)
        # Back through the scaling: d(scale * W) / dW and the shift's share of the bias.
        grad_W1 = self.scale[:, :, None] * weight_grads + self.shift[:, :, None] * bias_grad
        n = len(X)
        grads = [
            grad_W1.reshape(W1.shape) + (self.alpha / n) * W1,
            bias_grad,
            grad_W2 + (self.alpha / n) * W2,
            grad_b2,
        ]
        return self._objective(theta, sse, Y.size), self.pack(grads)
