"""The ship's motion: sea states and spectra, the hull's response, irregular synthesis, motion records.

The pipeline from a sea state to the motion of the crane ship:

1. :mod:`~crane_rl.physics.sea.spectrum`: WMO sea-state code -> Hs, Tp (DNV-RP-C205) -> JONSWAP spectrum;
2. :mod:`~crane_rl.physics.sea.hull`: closed-form RAOs of a box-like hull for heave, roll and pitch;
3. :mod:`~crane_rl.physics.sea.synthesis`: random-phase superposition through the RAOs;
4. :mod:`~crane_rl.physics.sea.records`: the resulting six-DOF motion record on its own time grid
   (also read from a measured CSV), which the scenes interpolate.
"""

from crane_rl.physics.sea.hull import ShipHull, heave_rao, pitch_rao, roll_effective_slope, roll_rao
from crane_rl.physics.sea.records import MotionRecord
from crane_rl.physics.sea.spectrum import (
    JONSWAP_SIGMA_A,
    JONSWAP_SIGMA_B,
    SYNTHESIS_BAND,
    WMO_SEA_STATES,
    dnv_peak_enhancement,
    jonswap_band_fraction,
    jonswap_spectrum,
    peak_period_range,
    sample_sea,
    sea_state_hs_range,
)
from crane_rl.physics.sea.synthesis import WaveComponents, irregular_ship_motion, wave_elevation_components

__all__ = [
    "JONSWAP_SIGMA_A",
    "JONSWAP_SIGMA_B",
    "SYNTHESIS_BAND",
    "WMO_SEA_STATES",
    "MotionRecord",
    "ShipHull",
    "WaveComponents",
    "dnv_peak_enhancement",
    "heave_rao",
    "irregular_ship_motion",
    "jonswap_band_fraction",
    "jonswap_spectrum",
    "peak_period_range",
    "pitch_rao",
    "roll_effective_slope",
    "roll_rao",
    "sample_sea",
    "sea_state_hs_range",
    "wave_elevation_components",
]
