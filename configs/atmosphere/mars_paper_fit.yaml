# A FIT, not a Mars model: the isothermal exponential that reproduces the paper's stagnation
# heating of Table 2 with Eq. 7 (including 1 - h_w/H) + Eq. 11 (docs/derivations.md §4).
# T = g0 H / R_gas = 3.7132 * 10770 / 191.09 makes the profile hydrostatic.
plugin: exponential
surface_density_kg_m3: 6.84e-3
scale_height_m: 10770.0
temperature_k: 209.28
composition_mole_fraction: {CO2: 0.953, N2: 0.027, Ar: 0.016}
