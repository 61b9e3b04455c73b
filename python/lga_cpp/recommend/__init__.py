"""The news-recommendation experiment (paper Sec. IV, Fig. 3): methods, replay evaluation (nCTR),
the batched greedy policy, Dask scale-out. See docs/recommend.md."""

from .evaluation import NCTR, PROTOCOLS, log_nctr, model_recommend, model_recommend_many, nctr, random_policy, split_log
from .log import ClickLog, concatenate
from .methods import METHODS, REFERENCES, AffinePolicy, LowRankFactors, RecommenderMethods, oracle_policy

__all__ = [
    "AffinePolicy",
    "ClickLog",
    "LowRankFactors",
    "METHODS",
    "NCTR",
    "PROTOCOLS",
    "REFERENCES",
    "RecommenderMethods",
    "concatenate",
    "log_nctr",
    "model_recommend",
    "model_recommend_many",
    "nctr",
    "oracle_policy",
    "random_policy",
    "split_log",
]
