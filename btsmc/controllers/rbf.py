"""The RBF network of the BTSMC law and its adaptation law (Eq. 27, corrected sign; SPEC.md B§4).

One network per channel estimates the unknown drift f_i of Eq. 14:

    f_hat = W_hat^T S(Xi),      S_j(Xi) = exp(-||Xi - c_j||^2 / (2 b_j^2)),   j = 1..N
    dW_hat/dt = Gamma (s S(Xi) - sigma W_hat),   W_hat(0) = 0                    (Eq. 27)

The paper prints "+ sigma W_hat" (positive feedback on the weights); SPEC.md B§4 and erratum 15
give the sigma-modification sign used here. The input Xi = (e, e') and the layout (N = 5 nodes,
centres c_j = (c, c) with c evenly spaced in [-span, span], common width b) are SPEC.md B§4's
defaults; the paper gives none. Plain floats: this runs once per control step.
"""

from __future__ import annotations

import math


class RBFNetwork:
    """A Gaussian RBF network on a 2-D input, with the Eq. 27 weight update.

    Args:
        nodes: N, the number of basis functions (>= 1).
        span: the centres are (c_j, c_j), c_j evenly spaced in [-span, span] (units of Xi).
        width: b, the common width of the Gaussians (units of Xi).
        gamma: Gamma, the adaptation gain [1/s per unit of s].
        sigma: sigma, the leakage of the sigma-modification [dimensionless; Gamma sigma in 1/s].
    """

    def __init__(self, nodes: int, span: float, width: float, gamma: float, sigma: float) -> None:
        if nodes == 1:
            self.centres = [0.0]
        else:
            self.centres = [-span + 2.0 * span * j / (nodes - 1) for j in range(nodes)]
        self.nodes = nodes
        self._inv_two_b2 = 1.0 / (2.0 * width * width)
        self.gamma = gamma
        self.sigma = sigma
        self.weights = [0.0] * nodes

    def reset(self) -> None:
        """W_hat(0) = 0."""
        for j in range(self.nodes):
            self.weights[j] = 0.0

    def estimate_and_adapt(self, x1: float, x2: float, s: float, dt: float) -> tuple[float, float]:
        """f_hat = W_hat^T S(x1, x2) with the weights before this step, then one forward-Euler
        step of Eq. 27 over dt [s] (s does not depend on f_hat); returns (f_hat, ||W_hat|| after
        the step)."""
        k = self._inv_two_b2
        g = self.gamma * dt
        leak = self.sigma
        w = self.weights
        f = 0.0
        norm_sq = 0.0
        for j, c in enumerate(self.centres):
            d1 = x1 - c
            d2 = x2 - c
            sj = math.exp(-(d1 * d1 + d2 * d2) * k)
            wj = w[j]
            f += wj * sj
            wj += g * (s * sj - leak * wj)
            w[j] = wj
            norm_sq += wj * wj
        return f, math.sqrt(norm_sq)
