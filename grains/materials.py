"""Contact materials: per-shape values that give the wanted per-contact values.

pymunk (Chipmunk) combines the friction and the elasticity of two touching
shapes by multiplying them. A per-contact friction ``mu`` and restitution ``e``
between two shapes of the same material therefore need per-shape values
``sqrt(mu)`` and ``sqrt(e)``. Grains, floor and walls all use the same material,
as in Staron & Hinch's simulations (section 2.3 of the paper).
"""

import math
from dataclasses import dataclass

#: Grain-grain (and grain-floor) Coulomb friction coefficient per contact.
CONTACT_FRICTION = 1.0
#: Coefficient of restitution per contact.
CONTACT_RESTITUTION = 0.5


@dataclass(frozen=True)
class Material:
    """Per-shape pymunk material values.

    Attributes
    ----------
    friction : float
        Per-shape friction (dimensionless); a contact gets the product of two.
    elasticity : float
        Per-shape elasticity (dimensionless); a contact gets the product of two.
    """

    friction: float
    elasticity: float

    def apply(self, shape) -> None:
        """Set ``shape.friction`` and ``shape.elasticity`` to this material."""
        shape.friction = self.friction
        shape.elasticity = self.elasticity


def material_for_contact(friction: float, restitution: float) -> Material:
    """Return the per-shape material whose self-contact has the given values.

    Parameters
    ----------
    friction : float
        Wanted per-contact friction coefficient (>= 0).
    restitution : float
        Wanted per-contact coefficient of restitution (0..1).
    """
    if not (friction >= 0 and math.isfinite(friction)):
        raise ValueError(f"friction must be finite and >= 0, got {friction!r}")
    if not (0 <= restitution <= 1):
        raise ValueError(f"restitution must be in [0, 1], got {restitution!r}")
    return Material(friction=math.sqrt(friction), elasticity=math.sqrt(restitution))


#: The material of grains, floor and walls: contact friction 1, restitution 0.5.
GRAIN_MATERIAL = material_for_contact(CONTACT_FRICTION, CONTACT_RESTITUTION)
