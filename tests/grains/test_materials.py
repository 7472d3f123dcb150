"""Contacts mean what they say: restitution 0.5 and friction 1 per contact."""

import math

import pymunk
import pytest

from grains.materials import GRAIN_MATERIAL, Material, material_for_contact
from grains.scene import Scene

DROP_HEIGHT = 5.0  # bottom of the disk above the floor [d]
RADIUS = 0.5


def test_per_shape_values_multiply_to_contact_values():
    assert GRAIN_MATERIAL.friction * GRAIN_MATERIAL.friction == pytest.approx(1.0)
    assert GRAIN_MATERIAL.elasticity ** 2 == pytest.approx(0.5)
    assert material_for_contact(0.64, 0.36) == Material(0.8, 0.6)
    with pytest.raises(ValueError, match="restitution"):
        material_for_contact(1.0, 1.5)


@pytest.mark.parametrize("dt", [0.02, 0.01])
def test_single_disk_drop_rebounds_with_restitution_half(dt):
    scene = Scene(iterations=10, collision_slop=0.01)
    scene.add_grains([0.0], [RADIUS + DROP_HEIGHT], [RADIUS])
    body = scene.bodies[0]
    bounced, apex = False, 0.0
    for _ in range(int(20 / dt)):
        scene.step(dt)
        vy = body.velocity.y
        if not bounced and vy > 0:
            bounced = True
        if bounced:
            apex = max(apex, body.position.y - RADIUS)
            if vy < 0:
                break
    assert bounced
    restitution = math.sqrt(apex / DROP_HEIGHT)
    assert restitution == pytest.approx(0.5, abs=0.02)


def test_sliding_block_decelerates_at_mu_g():
    # A disk whose rotation is locked (infinite moment) slides on the floor:
    # Coulomb friction 1 gives a deceleration of mu g = 1.
    dt = 0.01
    scene = Scene(iterations=10, collision_slop=0.01)
    body = pymunk.Body(math.pi * RADIUS ** 2, float("inf"))
    body.position = (0.0, RADIUS)
    shape = pymunk.Circle(body, RADIUS)
    GRAIN_MATERIAL.apply(shape)
    scene.space.add(body, shape)
    for _ in range(20):  # let the contact form at rest
        scene.space.step(dt)
    body.velocity = (3.0, 0.0)
    scene.space.step(dt)
    t1, v1 = 0.0, body.velocity.x
    steps = 150
    for _ in range(steps):
        scene.space.step(dt)
    v2 = body.velocity.x
    deceleration = (v1 - v2) / (steps * dt)
    assert v2 > 0.5  # still sliding
    assert deceleration == pytest.approx(1.0, rel=0.02)
