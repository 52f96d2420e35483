# NASA Glenn curve-fit Mars atmosphere (plugin aga-studio-mars-glenn).
plugin: mars_glenn
max_altitude_m: 80000.0
composition_mole_fraction: {CO2: 0.953, N2: 0.027, Ar: 0.016}
