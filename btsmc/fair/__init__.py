"""Fair judgement of controllers: the shared draws evaluator, `btsmc bench` and `btsmc tune`.

`draws` flies controllers over Monte Carlo draws with common random numbers and seed streams
kept apart by purpose (tune or bench); `stats` holds the summary statistics (bootstrap
intervals, CVaR, Wilson intervals, paired differences); `bench` the bench file, its run and its
outputs. docs/fair.md describes the files and the numbers.
"""

from btsmc.fair.draws import DrawPlan, DrawRow, Entrant, evaluate, stream_seed

__all__ = ["DrawPlan", "DrawRow", "Entrant", "evaluate", "stream_seed"]
