"""What the reproduction compares: the paper's figures as printed, its Sim II unit, and the
columns of the report (planner and parameters per column)."""

__all__ = ["PAPER", "PAPER_UNIT", "VARIANTS", "SIM1_VARIANTS", "variants"]

#: The paper's figures, quoted: Sim I path (m) and safety (section 5.1); Sim II mean increase
#: over 620 px with the ROA / SDA figures it quotes (Tables 4-6; not rebuildable); Sim III the
#: mean increase of the cooperative path over the single-robot path (Table 8).
PAPER = {
    "sim1-dist": {"path": 19.75, "safety": 87.85},
    "sim1-safety": {"path": 22.09, "safety": 97.83},
    "sim2-2": {"increase": 1.7, "roa": 3.9, "sda": 3.4},
    "sim2-4": {"increase": 3.3, "roa": 6.6, "sda": 4.7},
    "sim2-8": {"increase": 5.7, "roa": 10.8, "sda": 5.2},
    "sim2-12": {"increase": 9.36, "roa": 15.0, "sda": 8.87},
    "sim3-1": {"increase": 1.15},
    "sim3-2": {"increase": 1.63},
    "sim3-3": {"increase": 2.0},
}
#: The paper's Sim II unit: every path's increase over 620 px (Table 4: 641.42 / 620 =
#: +3.5% for R1 of the 4-robot case, whose straight line is 622.25 px).
PAPER_UNIT = 620.0

#: Column label -> (planner, parameters). The first is ours by default.
VARIANTS = {
    "fahp-cgt (ours)": ("fahp-cgt", {}),
    "paper as printed": ("fahp-cgt", {"profile": "paper"}),
    "nash-bargaining": ("fahp-cgt", {"rule": "nash-bargaining"}),
    "nash-loss (eq. 21)": ("fahp-cgt", {"rule": "nash-loss"}),
    "fahp (no game)": ("fahp", {}),
    "orca": ("orca", {}),
    "hrvo": ("hrvo", {}),
}

#: Simulation I has one robot: no game; FAHP under both profiles and the baselines.
SIM1_VARIANTS = {
    "fahp-cgt (ours)": ("fahp", {}),
    "paper as printed": ("fahp", {"profile": "paper"}),
    "orca": ("orca", {}),
    "hrvo": ("hrvo", {}),
}


def variants(name: str) -> dict:
    """The columns of scenario ``name``: Sim I's (one robot, no game) or the others'."""
    return SIM1_VARIANTS if name.startswith("sim1") else VARIANTS
