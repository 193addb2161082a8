"""Adam (Kingma & Ba 2015) over mini-batches of frames, for the network's flat parameters."""

import numpy as np


class Adam:
    """Adam's state: first and second moment estimates and the step count.

    Parameters
    ----------
    n_params : int
        Length of the parameter vector.
    learning_rate : float
        Step size.
    beta_1, beta_2, epsilon : float
        Adam's decay rates and its guard against division by zero (the paper's defaults).
    """

    def __init__(self, n_params, learning_rate, beta_1=0.9, beta_2=0.999, epsilon=1e-8):
        self.learning_rate = learning_rate
        self.beta_1, self.beta_2, self.epsilon = beta_1, beta_2, epsilon
        self.first = np.zeros(n_params)
        self.second = np.zeros(n_params)
        self.n_steps = 0

    def step(self, theta, grad):
        """Update ``theta`` in place along one mini-batch gradient."""
        self.n_steps += 1
        self.first *= self.beta_1
        self.first += (1 - self.beta_1) * grad
        self.second *= self.beta_2
        self.second += (1 - self.beta_2) * grad * grad
        rate = (
            self.learning_rate
            * np.sqrt(1 - self.beta_2**self.n_steps)
            / (1 - self.beta_1**self.n_steps)
        )
        theta -= rate * self.first / (np.sqrt(self.second) + self.epsilon)


def adam_epoch(loss_and_grad, theta, X, Y, optimizer, batch_size, rng):
    """One pass over the frames in a random order, one Adam step per mini-batch.

    Parameters
    ----------
    loss_and_grad : callable
        ``loss_and_grad(theta, X_batch, Y_batch) -> (loss, grad)``.
    theta : ndarray
        Parameters, updated in place.
    X, Y : ndarray
        Training frames and targets.
    optimizer : Adam
        The optimizer's state, carried across epochs (and ``partial_fit`` calls).
    batch_size : int
        Frames per mini-batch (the last one may be smaller).
    rng : numpy.random.RandomState
        Shuffles the frames.

    Returns
    -------
    float
        The mean of the mini-batch losses, weighted by their sizes.
    """
    order = rng.permutation(len(X))
    total = 0.0
    for start in range(0, len(X), batch_size):
        batch = np.sort(order[start : start + batch_size])  # sorted: faster gathers
        loss, grad = loss_and_grad(theta, X[batch], Y[batch])
        optimizer.step(theta, grad)
        total += loss * len(batch)
    return total / len(X)
