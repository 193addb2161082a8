"""The network behind MLPHeadRegressor: one hidden layer, its loss and gradient, scaling.

The numerics only (parameters packed in one vector for the optimizers, float32 matrix
products); the estimator and its training loop are in ``_mlp.py``.
"""

import contextlib
import itertools
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .._buffers import frame_buffer, spilled_copy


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


# Frames per block in the gradient computation: at most 4096, and fewer for wide inputs,
# so that a block's inputs (at most _BLOCK_BYTES of float32) and activations stay in a
# core's cache (measured on 2 MB of L2: 1024 frames of 132 columns train 7% faster than
# 2048 and 25% faster than 4096). The blocks depend on the network's shape only, not on
# the number of threads, so neither does the sum over them.
_BLOCK_FRAMES = 4096
_BLOCK_BYTES = 4096 * 42 * 4


def block_frames(n_columns):
    """Frames per block for inputs of ``n_columns`` columns: a power of two, 256-4096."""
    fitting = _BLOCK_BYTES // (4 * max(1, n_columns))
    return int(min(_BLOCK_FRAMES, max(256, 2 ** int(np.log2(max(1, fitting))))))


# Each thread's block arrays, allocated once and reused: fresh ones for every block cost
# page faults, which serialise threads on the process's memory map.
_WORKSPACE = threading.local()


def _workspace(name, n_rows, n_columns, dtype):
    """This thread's reusable ``(n_rows, n_columns)`` array called ``name``."""
    buffers = _WORKSPACE.__dict__.setdefault("buffers", {})
    key = (name, n_columns, np.dtype(dtype))
    buffer = buffers.get(key)
    if buffer is None or len(buffer) < n_rows:
        buffer = buffers[key] = np.empty((n_rows, n_columns), dtype)
    return buffer[:n_rows]


class Network:
    """One-hidden-layer perceptron with a flat parameter vector.

    The objective is ``0.5 * mean((out - Y) ** 2) + 0.5 * alpha * |W|^2 / n_frames``
    (the mean over frames and outputs, as scikit-learn's MLPRegressor), with weights, not
    biases, regularised. Arithmetic runs in the dtype of ``X`` (the regressor trains in
    float32, which halves the cost; the objective is accumulated in float64).

    The frames are processed in fixed blocks (:func:`block_frames`). Inside
    :meth:`threads`, the blocks run on a pool of threads (NumPy's products release the
    interpreter lock), each block's sums are kept, and they are added in block order:
    the loss and gradient are the same bits for any number of threads, as long as each
    product runs on one BLAS thread (the estimator's ``fit`` sees to that).
    """

    def __init__(self, n_in, n_hidden, n_out, activation, alpha):
        self.shapes = [(n_in, n_hidden), (n_hidden,), (n_hidden, n_out), (n_out,)]
        self.sizes = [int(np.prod(s)) for s in self.shapes]
        self.n_params = sum(self.sizes)
        ends = np.cumsum(self.sizes)
        self._bounds = [(int(end - size), int(end)) for end, size in zip(ends, self.sizes)]
        self.activation, self.derivative = ACTIVATIONS[activation]  # module-level: picklable
        self.alpha = alpha

    def unpack(self, theta, dtype=np.float32):
        theta = np.asarray(theta)
        return [part.astype(dtype, copy=False) for part in self._split(theta)]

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

    @contextlib.contextmanager
    def threads(self, n_threads):
        """Within the block, compute the blocks on ``n_threads`` threads (1: in turn)."""
        if n_threads <= 1:
            yield self
            return
        with ThreadPoolExecutor(max_workers=n_threads) as pool:
            self._pool, self._n_threads = pool, n_threads
            try:
                yield self
            finally:
                del self._pool, self._n_threads  # the fitted network is pickled

    def _map_blocks(self, function, X, spans=None):
        """``function(index, first, block)`` of every block of ``X``, listed in block order.

        ``spans`` are ``list(self._block_spans(X))`` when the caller has them already. On
        a pool, each thread takes the next block until none is left: one task per
        thread, not per block, and the calling thread waits, so that it takes no core
        (or interpreter lock) from the threads computing.
        """
        spans = list(self._block_spans(X)) if spans is None else spans

        def run(index):
            return function(index, *self._block_input(X, spans[index]))

        pool = getattr(self, "_pool", None)
        if pool is None or len(spans) < 2:
            return [run(index) for index in range(len(spans))]
        results = [None] * len(spans)
        next_block = itertools.count()  # next() is atomic: each block is taken once

        def take_blocks():
            for index in next_block:
                if index >= len(spans):
                    return
                results[index] = run(index)

        for task in [pool.submit(take_blocks) for _ in range(self._n_threads)]:
            task.result()
        return results

    def _block_spans(self, X):
        """What :meth:`_block_input` needs to build each block of ``X``, in order."""
        size = block_frames(self.shapes[0][0])
        return ((first, min(size, len(X) - first)) for first in range(0, len(X), size))

    def _block_input(self, X, span):
        """``(first, block)``: the network's inputs of frames ``first ..`` of one block."""
        first, n = span
        return first, X[first : first + n]

    def _input_layer(self, W1, b1, dtype):
        """The first layer's weights and bias as they act on the input blocks."""
        return W1, b1

    def _input_layer_grads(self, grad_W1, grad_b1):
        """Gradients of the first layer from those of :meth:`_input_layer`'s weights."""
        return grad_W1, grad_b1

    def forward(self, theta, X):
        """The network's outputs for the frames of ``X``."""
        W1, b1, W2, b2 = self.unpack(theta, dtype=X.dtype)
        W1, b1 = self._input_layer(W1, b1, X.dtype)
        out = np.empty((len(X), len(b2)), dtype=X.dtype)

        def block_output(index, first, xb):
            hidden = np.matmul(xb, W1, out=_workspace("hidden", len(xb), len(b1), xb.dtype))
            hidden += b1
            hidden = self.activation(hidden, out=hidden)
            np.matmul(hidden, W2, out=out[first : first + len(xb)])

        self._map_blocks(block_output, X)
        out += b2
        return out

    def loss(self, theta, X, Y):
        out = self.forward(theta, X)
        return self._objective(theta, float(np.sum(np.square(out - Y, dtype=np.float64))), Y.size)

    def loss_and_grad(self, theta, X, Y):
        """Objective and gradient, computed in blocks of frames that stay in cache.

        A block's hidden activations (``block_frames x n_hidden``) are reused in place
        for the derivative, and each element-wise pass runs on cached data instead of
        streaming the whole set. Each block writes its gradient to its own row, and
        the rows and the blocks' squared errors are added in block order.
        """
        W1, b1, W2, b2 = self.unpack(theta, dtype=X.dtype)
        W1x, b1x = self._input_layer(W1, b1, X.dtype)
        scale = X.dtype.type(1.0 / Y.size)  # d(0.5 mean(e^2)) / de = e / size
        spans = list(self._block_spans(X))
        # Fresh each time (not a workspace): nothing this size stays after the fit, and its
        # page faults cost nothing measurable beside the blocks.
        rows = np.empty((len(spans), self.n_params), dtype=X.dtype)

        def block_sums(index, first, xb):
            n, dtype = len(xb), xb.dtype
            grad_W1, grad_b1, grad_W2, grad_b2 = self._split(rows[index])
            hidden = np.matmul(xb, W1x, out=_workspace("hidden", n, len(b1x), dtype))
            hidden += b1x
            hidden = self.activation(hidden, out=hidden)
            error = np.matmul(hidden, W2, out=_workspace("error", n, len(b2), dtype))
            error += b2
            error -= Y[first : first + len(xb)]
            sse = float(np.vdot(error, error))
            error *= scale  # now d_out
            np.matmul(hidden.T, error, out=grad_W2)
            error.sum(axis=0, out=grad_b2)
            d_hidden = np.matmul(error, W2.T, out=_workspace("d_hidden", n, len(b1x), dtype))
            d_hidden *= self.derivative(hidden, out=hidden)
            np.matmul(xb.T, d_hidden, out=grad_W1)
            d_hidden.sum(axis=0, out=grad_b1)
            return sse

        sse = 0.0
        for block_sse in self._map_blocks(block_sums, X, spans):
            sse += block_sse
        total = np.zeros(self.n_params)
        for row in rows:
            total += row
        grads = self._split(total)
        grads[0], grads[1] = self._input_layer_grads(grads[0], grads[1])
        n = len(X)
        grads[0] += (self.alpha / n) * W1
        grads[2] += (self.alpha / n) * W2
        return self._objective(theta, sse, Y.size), self.pack(grads)

    def _split(self, flat):
        """Views of a flat vector laid out as the parameters: W1, b1, W2, b2."""
        return [
            flat[start:end].reshape(shape)
            for (start, end), shape in zip(self._bounds, self.shapes)
        ]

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
    out = frame_buffer((sum(len(part) for part in data), data[0].shape[1]), np.float32)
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
    (offsets)`` times wider) is never built for all frames. With evenly spaced offsets
    the stored frames are also kept a second time, grouped by phase (``phases``), from
    which a block's stacked context is copied fastest.

    Parameters
    ----------
    parts : list of ndarray of shape (n_frames_i, n_features_i)
        The utterances' frames, in order.
    offsets : ndarray of int
        The context offsets, in the order of the network's input blocks.
    transform : callable, default=None
        Applied to every part as it is stored (``transform(part) -> (n_frames_i,
        n_features)``), so that the transformed parts are never all held at once.
    dtype : dtype, default=None
        The stored frames' dtype; that of the (transformed) first part by default.
    """

    def __init__(self, parts, offsets, *, transform=None, dtype=None):
        self.offsets = np.asarray(offsets, dtype=np.intp)
        self.reach = int(np.max(np.abs(self.offsets))) if len(self.offsets) else 0
        self.lengths = np.array([len(part) for part in parts], dtype=np.intp)
        transform = transform if transform is not None else np.asarray
        first = transform(parts[0][:1])
        n_padded = int(self.lengths.sum()) + 2 * self.reach * len(parts)
        self.padded = frame_buffer((n_padded, first.shape[1]), dtype or first.dtype)
        self.starts = np.empty(len(parts), dtype=np.intp)  # first real frame of each
        row = 0
        for i, part in enumerate(parts):
            part = transform(part)
            self.padded[row : row + self.reach] = part[0]
            row += self.reach
            self.starts[i] = row
            self.padded[row : row + len(part)] = part
            row += len(part)
            self.padded[row : row + self.reach] = part[-1]
            row += self.reach
        self.dtype = self.padded.dtype
        steps = np.diff(self.offsets)
        even = len(steps) > 0 and steps[0] > 0 and np.all(steps == steps[0])
        self.step = int(steps[0]) if even else 0
        # With evenly spaced offsets, the stored rows of each phase (row index modulo
        # the step) are also kept together: a frame's whole context is then one
        # contiguous run of its phase's rows, and the contexts of every step-th frame
        # of a run are a strided view with contiguous rows, copied fast.
        self.phases = [spilled_copy(self.padded[p :: self.step]) for p in range(self.step)]
        # Per phase, the view whose row i is the phase's rows i .. of one frame's context.
        self.width = len(self.offsets) * self.padded.shape[1]  # of a frame's context
        self._phase_windows = [
            np.lib.stride_tricks.as_strided(
                phase,
                shape=(len(phase) - len(self.offsets) + 1, self.width),
                strides=phase.strides,
                writeable=False,
            )
            for phase in self.phases
        ]
        self._ends = np.cumsum(self.lengths)
        self._firsts = self._ends - self.lengths  # each utterance's first frame

    def _copy_runs(self, runs, out):
        """The stacked context of ``runs`` (as :meth:`blocks` gives) into ``out``'s rows.

        With evenly spaced offsets, each of a run's ``step`` interleaved sets of frames is
        copied in one call from its phase's rows (which leaves the interpreter lock to
        other threads); other offsets are copied one at a time.
        """
        n_offsets, n_features = len(self.offsets), self.padded.shape[1]
        row = 0
        for start, n in runs:
            target = out[row : row + n]
            if self.step:
                self._copy_phases(start + self.offsets[0], target)
            else:
                target = target.reshape(n, n_offsets, n_features)
                for k, offset in enumerate(self.offsets):
                    target[:, k] = self.padded[start + offset : start + offset + n]
            row += n
        return out[:row]

    def _copy_phases(self, first_row, target):
        """The contexts of frames whose first context row is ``first_row``, ``first_row
        + 1``, .. into ``target``'s rows, one strided copy per phase."""
        n, width = target.shape
        for j in range(min(self.step, n)):
            phase = self.phases[(first_row + j) % self.step]
            row_bytes = phase.strides[0]
            # The contexts of frames j, j + step, ..: rows of `width` values that start
            # one stored row apart (a buffer view, cheaper to make than as_strided).
            source = np.ndarray(
                (len(range(j, n, self.step)), width),
                phase.dtype,
                buffer=phase,
                offset=((first_row + j) // self.step) * row_bytes,
                strides=(row_bytes, phase.strides[1]),
            )
            np.copyto(target[j :: self.step], source)

    def __len__(self):
        return int(self.lengths.sum())

    def blocks(self, block_frames):
        """``(first, runs)``: frames ``first ..`` of the concatenation, ``block_frames`` at
        a time (the last block may be shorter), as runs ``(padded row, n)`` of ``n``
        frames within one utterance each.

        Blocks run across utterances: many short utterances make a few full blocks, so
        the per-block costs (Python, the threads' hand-over) stay few.
        """
        first, runs, size = 0, [], 0
        for start, length in zip(self.starts, self.lengths):
            step = 0
            while step < length:
                n = min(block_frames - size, length - step)
                runs.append((start + step, n))
                size, step = size + n, step + n
                if size == block_frames:
                    yield first, runs
                    first, runs, size = first + size, [], 0
        if runs:
            yield first, runs

    def __getitem__(self, frames):
        """The stacked context of some frames (indices into the concatenation)."""
        frames = np.asarray(frames, dtype=np.intp)
        utterance = np.searchsorted(self._ends, frames, side="right")
        rows = self.starts[utterance] + frames - self._firsts[utterance]
        if not self.step:
            return self.padded[rows[:, None] + self.offsets[None, :]].reshape(len(frames), -1)
        # A frame's context is a run of consecutive rows of one phase: copied as one row
        # of a windowed view of that phase, several times faster than row by row.
        first_rows = rows + self.offsets[0]
        phase_of, position = np.divmod(first_rows, self.step)[::-1]
        out = np.empty((len(frames), self.width), dtype=self.dtype)
        for p, windows in enumerate(self._phase_windows):
            chosen = np.flatnonzero(phase_of == p)
            if len(chosen):
                out[chosen] = windows[position[chosen]]
        return out


class ContextNetwork(Network):
    """:class:`Network` whose input is the context of every frame, stacked block by block.

    The inputs are :class:`ContextFrames`: the stacked context of a block of frames (as
    many as stay in cache) is copied together from the stored frames when the block is
    reached and dropped after it, so memory holds the frames once, and the first layer
    stays one matrix product per block. Each stacked column is scaled on the way
    (``scale`` and ``shift``, of shape (n_offsets, n_features): the column of offset
    ``k`` and feature ``j`` is ``scale[k, j] * x[t + offset_k, j] + shift[k, j]``), by
    folding the scaling into the first layer's weights. The parameters, their layout and
    the arithmetic are those of a :class:`Network` on the stacked, scaled columns, so both
    give the same loss and gradients to float tolerance. Given a stacked matrix
    (mini-batches, ``ContextFrames[rows]``), it reads it as such blocks.
    """

    def __init__(self, n_hidden, n_out, activation, alpha, scale, shift):
        self.scale = np.asarray(scale, dtype=np.float64).ravel()
        self.shift = np.asarray(shift, dtype=np.float64).ravel()
        super().__init__(len(self.scale), n_hidden, n_out, activation, alpha)

    def _block_spans(self, X):
        if not isinstance(X, ContextFrames):
            return super()._block_spans(X)
        return X.blocks(block_frames(len(self.scale)))

    def _block_input(self, X, span):
        if not isinstance(X, ContextFrames):
            return super()._block_input(X, span)
        first, runs = span
        n = sum(n for _, n in runs)
        # The thread's own block: blocks may be built on several threads at once.
        return first, X._copy_runs(runs, _workspace("context", n, len(self.scale), X.dtype))

    def _input_layer(self, W1, b1, dtype):
        W1 = np.asarray(W1, dtype=np.float64)
        weights = self.scale[:, None] * W1
        bias = b1 + self.shift @ W1
        return weights.astype(dtype), bias.astype(dtype)

    def _input_layer_grads(self, grad_W1, grad_b1):
        # Back through the scaling, and through the shift's share of the bias.
        return self.scale[:, None] * grad_W1 + self.shift[:, None] * grad_b1, grad_b1
