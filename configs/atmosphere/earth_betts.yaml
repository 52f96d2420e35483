# Betts' shuttle-reentry atmosphere (Practical Methods for Optimal Control, section 6.1):
# rho = 0.002378 slug/ft^3 exp(-h / 23 800 ft), in SI; isothermal, T = g H / R for air.
plugin: exponential
surface_density_kg_m3: 1.2255708
scale_height_m: 7254.24
temperature_k: 247.7
composition_mole_fraction: {N2: 0.7808, O2: 0.2095, Ar: 0.0093}
