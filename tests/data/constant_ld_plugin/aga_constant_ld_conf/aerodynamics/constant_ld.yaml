# constant L/D aerodynamics (test fixture)
plugin: constant_ld
l_over_d: 2.5
cl_zero: 0.05
cl_per_rad: 2.0
