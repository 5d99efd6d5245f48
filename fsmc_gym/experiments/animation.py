"""``fsmc-gym render AGENT --out FILE.gif``: an animation of one episode of an agent."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

import agents


def render_episode(agent_name: str, out: Path, scenario: str = "paper", backend: str = "analytic",
                   horizon: float = 2.0, seed: int = 0, path: str | None = None, fps: int = 25) -> Path:
    """Run ``agent_name`` for ``horizon`` s and write a GIF of the arm, the path and the trace at ``fps``."""
    from PIL import Image  # deferred on purpose: Pillow comes with the optional plots extra

    out = Path(out)
    if out.suffix.lower() != ".gif":
        raise ValueError(f"render --out {str(out)!r}: only .gif animations are written")
    env = gym.make("TaskSpaceTwoLink-v0", scenario=scenario, backend=backend, horizon=horizon,
                   render_mode="rgb_array")
    policy = agents.make(agent_name, env, **({"path": path} if path else {}))
    every = max(1, round(1.0 / (fps * env.unwrapped.dt)))
    obs, _ = env.reset(seed=seed)
    frames, k, done = [env.render()], 0, False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        done = terminated or truncated
        k += 1
        if k % every == 0 or done:
            frames.append(env.render())
    env.close()
    images = [Image.fromarray(np.asarray(f)) for f in frames]
    out.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(out, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    print(f"{len(images)} frames of {agent_name} on {scenario} written to {out}")
    return out
