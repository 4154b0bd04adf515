"""``fahpnav.env``: the robots of a scenario as a PettingZoo parallel environment (extra
``[rl]``: pettingzoo, gymnasium). ``parallel_env(scenario=..., **kw)`` makes one."""

from .parallel import FahpnavParallelEnv, RewardWeights, parallel_env

__all__ = ["FahpnavParallelEnv", "RewardWeights", "parallel_env"]
