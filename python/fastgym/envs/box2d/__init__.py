"""Box2D: Gymnasium's physics-engine tasks, on a Rust port of Box2D 2.3 (no Box2D needed)."""

from fastgym.envs.box2d.lunar_lander import LunarLander

__all__ = ["LunarLander"]
