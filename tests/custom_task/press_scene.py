"""The Press task in a simulated world, written against the backend boundary only.

A single finger above a rigid post closes on it under force control, is held (the creep
feed-forward keeps the force), and the contact the simulation reports gives the force at which
the task's contact law is read at the hold's age.
"""

from __future__ import annotations

import numpy as np

from visco_gym.sim.episode import GraspEpisode
from visco_gym.sim.gripper import FingerSpec
from visco_gym.sim.scene import Scene

POST_HALF = (0.02, 0.02, 0.02)  # m
GAP = 0.004  # m between the pad's tip and the post before closing


class PressScene(Scene):
    """One finger pressing a post, one decision per episode."""

    def reset(self, params: dict) -> None:
        """Take the episode; the world is built when the hold is known."""
        self.params = params
        self.steps = 0

    def play(self, decision: dict) -> dict:
        """Close, hold ``decision["hold"]`` s, and measure the contact."""
        sim, task = self.sim, self.task
        sim.reset_world()
        sim.add_ground()
        top = 2.0 * POST_HALF[2]
        post = sim.add_post("object", POST_HALF, (0.0, 0.0, POST_HALF[2]))
        finger = FingerSpec((0.0, 0.0, 0.0), (0.0, 0.0, -1.0))
        gripper = sim.build_gripper(
            (0.0, 0.0, top + GAP), [finger], pad_radius=task.config["fingertip_radius"]
        )
        sim.only_touch(gripper.body, gripper.pad_links, "object")
        law = task.contact_law(self.params)
        episode = GraspEpisode(
            sim, gripper, post, law, [task.config["force"]], 0.0, self.fast_forward
        )
        episode.close(0.05, 0.05)
        start = sim.time
        episode.hold(decision["hold"])
        force = sum(f for _, _, _, f in episode.contacts())
        stiffness = law(np.array([[max(force, 1e-9)]]), np.array([[sim.time - start]]), 0.0)
        k_n, k_t, k_m = (float(k[0, 0]) for k in stiffness)
        self.steps = episode.steps
        return {
            "G1": k_n,
            "G2": k_t,
            "G3": k_m,
            "dropped": force <= 0.0,
            "survived": force > 0.0,
            "contact_force": force,
            "physics_steps": episode.steps,
        }
