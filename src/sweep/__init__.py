"""sweep: reproduce Beckers & Eldredge's deep-RL airfoil pitch control study.

Layers (dependencies point one way): ``flow`` (viscous solver) and ``aero`` (Wagner model)
→ ``envs`` → ``controllers`` / ``evaluation`` → ``training`` / ``launch``.
"""

__version__ = "0.1.0"
