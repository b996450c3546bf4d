"""A task function for the harness tests: a few epochs of logistic regression on digits."""

from dataclasses import dataclass

import numpy as np


@dataclass
class Params:
    epochs: int = 3
    lr: float = 0.5
    fail: bool = False


def fit(ctx):
    from sklearn.datasets import load_digits

    p = ctx.params_obj
    if p.fail:
        raise ValueError("asked to fail")
    X, y = load_digits(return_X_y=True)
    pos, neg = ctx.dataset["pos"], ctx.dataset["neg"]
    keep = (y == pos) | (y == neg)
    X, y = X[keep] / 16.0, np.where(y[keep] == pos, 1.0, -1.0)
    rng = np.random.default_rng(ctx.seed)
    w = rng.normal(scale=0.01, size=X.shape[1])
    for epoch in range(p.epochs):
        margin = y * (X @ w)
        grad = -(X * (y / (1 + np.exp(margin)))[:, None]).mean(axis=0)
        w -= p.lr * grad
        ctx.log_row({"epoch": epoch + 1, "train_error": float(np.mean(np.sign(X @ w) != y))})
        ctx.progress(epoch + 1, p.epochs)
    return {"final_train_error": ctx.rows[-1]["train_error"]}


fit.params_class = Params
