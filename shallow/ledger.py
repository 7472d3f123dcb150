"""Named slots of the per-run ledger accumulated by the kernel.

All quantities are volume integrals (per unit width planar, per radian
axisymmetric) in the scene's units.
"""
MASS_OUT = 0      # volume that left through open boundaries
RAIN_VOLUME = 1   # volume added by the rain
CLIPPED = 2       # volume added by clipping negative depths to zero (should stay 0)
E_RAIN = 3        # E_q: potential energy brought by the rain
D_RAIN = 4        # D_q: kinetic energy lost mixing zero-momentum rain into the flow
D_FRICTION = 5    # D_mu: kinetic energy removed by the friction projection
ENERGY_OUT = 6    # energy carried out through open boundaries (upwind estimate)
FALLBACKS = 7     # faces where Roe fell back to HLLE
SOURCE_VOLUME = 8 # volume added by an external (manufactured) source
W_SLOPE = 9       # W_g: kinetic energy the along-slope gravity adds (its work; 0 on a flat bed)
SIZE = 10

NAMES = {
    MASS_OUT: "mass_out", RAIN_VOLUME: "rain_volume", CLIPPED: "clipped_volume",
    E_RAIN: "E_q", D_RAIN: "D_q", D_FRICTION: "D_mu", ENERGY_OUT: "energy_out",
    FALLBACKS: "hlle_fallback_faces", SOURCE_VOLUME: "source_volume", W_SLOPE: "W_g",
}
